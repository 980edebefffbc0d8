//! Classifier selection, trained models, evaluation over folds, and the versioned model file.

use std::fmt;
use std::io::{Read, Write};
use std::str::FromStr;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::Fold;
use crate::dataset::{Dataset, Scaler};
use crate::error::{ClassifyError, Result};
use crate::knn::{KnnConfig, KnnModel};
use crate::lda::{LdaConfig, LdaModel};
use crate::metrics::{detection_at_false_alarm, ConfusionMatrix, Detection, Metrics};
use crate::nn::{NnConfig, NnModel};
use crate::svm::{SvmConfig, SvmModel, TrainView};
use crate::tree::{TreeConfig, TreeModel};

/// The classifiers of Table 1, selectable by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClassifierKind {
    /// One-vs-one Gaussian SVM with a (C, γ) grid search (`svm`).
    Svm,
    /// Wide neural network: 100 ReLU units, L-BFGS, penalty by grouped CV (`nn`).
    Nn,
    /// Cosine k nearest neighbours (`knn`).
    Knn,
    /// Linear discriminant with shrinkage (`lda`).
    Lda,
    /// CART decision tree (`tree`).
    Tree,
}

impl ClassifierKind {
    /// All kinds, in Table-1 order.
    pub const ALL: [ClassifierKind; 5] = [Self::Svm, Self::Nn, Self::Knn, Self::Lda, Self::Tree];

    /// The short name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Svm => "svm",
            Self::Nn => "nn",
            Self::Knn => "knn",
            Self::Lda => "lda",
            Self::Tree => "tree",
        }
    }
}

impl fmt::Display for ClassifierKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ClassifierKind {
    type Err = ClassifyError;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ClassifyError::UnknownClassifier {
                name: s.to_string(),
            })
    }
}

/// A classifier and its hyper-parameters, not yet checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ClassifierConfig {
    /// See [`SvmConfig`].
    Svm(SvmConfig),
    /// See [`NnConfig`].
    Nn(NnConfig),
    /// See [`KnnConfig`].
    Knn(KnnConfig),
    /// See [`LdaConfig`].
    Lda(LdaConfig),
    /// See [`TreeConfig`].
    Tree(TreeConfig),
}

impl ClassifierConfig {
    /// The default hyper-parameters of a kind.
    pub fn default_for(kind: ClassifierKind) -> Self {
        match kind {
            ClassifierKind::Svm => Self::Svm(SvmConfig::default()),
            ClassifierKind::Nn => Self::Nn(NnConfig::default()),
            ClassifierKind::Knn => Self::Knn(KnnConfig::default()),
            ClassifierKind::Lda => Self::Lda(LdaConfig::default()),
            ClassifierKind::Tree => Self::Tree(TreeConfig::default()),
        }
    }

    /// Defaults for a name (`svm`, `nn`, `knn`, `lda`, `tree`).
    pub fn from_name(name: &str) -> Result<Self> {
        Ok(Self::default_for(name.parse()?))
    }

    /// Which classifier this is.
    pub fn kind(&self) -> ClassifierKind {
        match self {
            Self::Svm(_) => ClassifierKind::Svm,
            Self::Nn(_) => ClassifierKind::Nn,
            Self::Knn(_) => ClassifierKind::Knn,
            Self::Lda(_) => ClassifierKind::Lda,
            Self::Tree(_) => ClassifierKind::Tree,
        }
    }

    /// Checks every hyper-parameter, so that no fit starts on bad ones.
    pub fn check(self) -> Result<ValidClassifierConfig> {
        match &self {
            Self::Svm(c) => c.check()?,
            Self::Nn(c) => c.check()?,
            Self::Knn(c) => c.check()?,
            Self::Lda(c) => c.check()?,
            Self::Tree(c) => c.check()?,
        }
        Ok(ValidClassifierConfig(self))
    }

    /// Shorthand for `self.clone().check()?.fit(data)`.
    pub fn fit(&self, data: &Dataset) -> Result<Model> {
        self.clone().check()?.fit(data)
    }
}

/// A [`ClassifierConfig`] whose hyper-parameters passed [`ClassifierConfig::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidClassifierConfig(ClassifierConfig);

impl ValidClassifierConfig {
    /// The checked configuration.
    pub fn config(&self) -> &ClassifierConfig {
        &self.0
    }

    /// Standardises `data` (statistics from `data` only) and trains the classifier on it.
    pub fn fit(&self, data: &Dataset) -> Result<Model> {
        let scaler = Scaler::fit(data);
        let x = scaler.transform_dataset(data);
        let d = data.n_features();
        let k = data.n_classes();
        let present = data.class_counts().iter().filter(|&&c| c > 0).count();
        if present < 2 {
            return Err(ClassifyError::TooFewTrainingClasses { found: present });
        }
        let classifier = match &self.0 {
            ClassifierConfig::Svm(cfg) => {
                let view = TrainView {
                    x: &x,
                    d,
                    labels: data.labels(),
                    groups: data.groups(),
                    n_classes: k,
                };
                TrainedClassifier::Svm(SvmModel::fit(cfg, &view)?)
            }
            ClassifierConfig::Nn(cfg) => {
                TrainedClassifier::Nn(NnModel::fit(cfg, &x, d, data.labels(), data.groups(), k)?)
            }
            ClassifierConfig::Knn(cfg) => {
                TrainedClassifier::Knn(KnnModel::fit(cfg, &x, d, data.labels()))
            }
            ClassifierConfig::Lda(cfg) => {
                TrainedClassifier::Lda(LdaModel::fit(cfg, &x, d, data.labels(), k)?)
            }
            ClassifierConfig::Tree(cfg) => {
                TrainedClassifier::Tree(TreeModel::fit(cfg, &x, d, data.labels(), k)?)
            }
        };
        Ok(Model {
            scaler,
            class_names: data.class_names().to_vec(),
            feature_names: data.feature_names().to_vec(),
            training_class_counts: data.class_counts(),
            classifier,
        })
    }
}

/// The trained classifier inside a [`Model`] (on standardised features).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TrainedClassifier {
    /// One-vs-one Gaussian SVM.
    Svm(SvmModel),
    /// Wide neural network.
    Nn(NnModel),
    /// Cosine kNN.
    Knn(KnnModel),
    /// Linear discriminant.
    Lda(LdaModel),
    /// Decision tree.
    Tree(TreeModel),
}

/// The verdict for one feature vector.
///
/// `class` is the argmax of `probabilities` (ties to the lower index) when the model is
/// calibrated (an SVM trained with [`SvmConfig::probability`]), else the classifier's own
/// decision, `vote_class`. For every other model the two agree and `probabilities` equals
/// `scores`: LDA's scores are already its Gaussian posteriors, kNN's and the tree's are vote
/// and leaf fractions (not calibrated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Predicted class index.
    pub class: usize,
    /// The classifier's own decision: for the SVM the one-vs-one majority vote, for kNN the
    /// neighbour vote, for the tree the leaf's class, for LDA and the network the argmax of
    /// the posterior.
    #[serde(default)]
    pub vote_class: usize,
    /// One score per class in [0, 1], summing to 1 (vote fractions, soft votes or posteriors
    /// depending on the classifier; see each model). Higher means more likely.
    pub scores: Vec<f64>,
    /// Class probabilities, summing to 1: calibrated for a calibrated SVM (Platt sigmoids
    /// coupled by Wu, Lin & Weng), the posteriors of LDA and the network, and the same as
    /// `scores` for kNN, the tree and SVM models without sigmoids.
    #[serde(default)]
    pub probabilities: Vec<f64>,
}

impl Prediction {
    /// Builds a prediction from the classifier's decision and scores and, when calibrated,
    /// its probabilities (then `class` is their argmax).
    pub(crate) fn from_parts(
        vote_class: usize,
        scores: Vec<f64>,
        calibrated: Option<Vec<f64>>,
    ) -> Self {
        match calibrated {
            Some(p) => Self {
                class: argmax(&p),
                vote_class,
                scores,
                probabilities: p,
            },
            None => Self {
                class: vote_class,
                vote_class,
                probabilities: scores.clone(),
                scores,
            },
        }
    }

    /// The per-class probabilities: `probabilities`, or `scores` where a deserialised
    /// prediction has none.
    fn probs(&self) -> &[f64] {
        if self.probabilities.is_empty() {
            &self.scores
        } else {
            &self.probabilities
        }
    }

    /// The probability of the predicted class (calibrated where the model is).
    pub fn confidence(&self) -> f64 {
        self.probs().get(self.class).copied().unwrap_or(0.0)
    }

    /// Fault score for healthy-vs-any-fault detection: `1 − probability[healthy_class]`.
    pub fn fault_score(&self, healthy_class: usize) -> f64 {
        1.0 - self.probs().get(healthy_class).copied().unwrap_or(0.0)
    }
}

/// Index of the largest value, the lower index on ties.
pub(crate) fn argmax(v: &[f64]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

/// Everything needed to predict: standardiser, names, and the trained classifier.
///
/// A deserialised `Model` has been checked for internal consistency (lengths, indices,
/// finiteness), so prediction cannot index out of bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawModel")]
pub struct Model {
    scaler: Scaler,
    class_names: Vec<String>,
    feature_names: Vec<String>,
    training_class_counts: Vec<usize>,
    classifier: TrainedClassifier,
}

#[derive(Deserialize)]
struct RawModel {
    scaler: Scaler,
    class_names: Vec<String>,
    feature_names: Vec<String>,
    training_class_counts: Vec<usize>,
    classifier: TrainedClassifier,
}

impl TryFrom<RawModel> for Model {
    type Error = ClassifyError;
    fn try_from(r: RawModel) -> Result<Self> {
        let d = r.feature_names.len();
        let k = r.class_names.len();
        let bad = |reason: &str| {
            Err(ClassifyError::CorruptModel {
                reason: reason.to_string(),
            })
        };
        if d == 0 || r.scaler.mean.len() != d || r.scaler.std.len() != d {
            return bad("scaler length differs from the number of features");
        }
        if r.scaler.mean.iter().any(|m| !m.is_finite())
            || r.scaler.std.iter().any(|s| !(s.is_finite() && *s > 0.0))
        {
            return bad("scaler holds non-finite or non-positive values");
        }
        if k < 2 || r.training_class_counts.len() != k {
            return bad("class names and class counts do not fit together");
        }
        match &r.classifier {
            TrainedClassifier::Svm(m) => m.validate(d, k)?,
            TrainedClassifier::Nn(m) => m.validate(d, k)?,
            TrainedClassifier::Knn(m) => m.validate(d, k)?,
            TrainedClassifier::Lda(m) => m.validate(d, k)?,
            TrainedClassifier::Tree(m) => m.validate(d, k)?,
        }
        Ok(Model {
            scaler: r.scaler,
            class_names: r.class_names,
            feature_names: r.feature_names,
            training_class_counts: r.training_class_counts,
            classifier: r.classifier,
        })
    }
}

impl Model {
    /// Predicts the class of one raw (unstandardised) feature vector.
    ///
    /// Errors if `x` does not have [`Model::n_features`] values or holds a NaN or infinity.
    pub fn predict(&self, x: &[f64]) -> Result<Prediction> {
        let mut z = vec![0.0; self.n_features()];
        let mut kbuf = Vec::new();
        self.predict_with(x, &mut z, &mut kbuf)
    }

    fn predict_with(&self, x: &[f64], z: &mut [f64], kbuf: &mut Vec<f64>) -> Result<Prediction> {
        if x.len() != self.n_features() {
            return Err(ClassifyError::FeatureLength {
                expected: self.n_features(),
                found: x.len(),
            });
        }
        if let Some((column, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ClassifyError::NonFiniteInput { column, value });
        }
        self.scaler.transform_into(x, z);
        let k = self.class_names.len();
        let plain = |(class, scores): (usize, Vec<f64>)| (class, scores, None);
        let (class, scores, calibrated) = match &self.classifier {
            TrainedClassifier::Svm(m) => m.predict_full(z, k, kbuf),
            TrainedClassifier::Nn(m) => plain(m.predict_std(z)),
            TrainedClassifier::Knn(m) => plain(m.predict_std(z, k)),
            TrainedClassifier::Lda(m) => plain(m.predict_std(z)),
            TrainedClassifier::Tree(m) => plain(m.predict_std(z)),
        };
        Ok(Prediction::from_parts(class, scores, calibrated))
    }

    /// Predicts every row of `data` (in parallel; the result is in row order).
    pub fn predict_dataset(&self, data: &Dataset) -> Result<Vec<Prediction>> {
        if data.n_features() != self.n_features() {
            return Err(ClassifyError::FeatureLength {
                expected: self.n_features(),
                found: data.n_features(),
            });
        }
        (0..data.len())
            .into_par_iter()
            .map_init(
                || (vec![0.0; self.n_features()], Vec::new()),
                |(z, kbuf), i| self.predict_with(data.row(i), z, kbuf),
            )
            .collect()
    }

    /// Which classifier this is.
    pub fn kind(&self) -> ClassifierKind {
        match self.classifier {
            TrainedClassifier::Svm(_) => ClassifierKind::Svm,
            TrainedClassifier::Nn(_) => ClassifierKind::Nn,
            TrainedClassifier::Knn(_) => ClassifierKind::Knn,
            TrainedClassifier::Lda(_) => ClassifierKind::Lda,
            TrainedClassifier::Tree(_) => ClassifierKind::Tree,
        }
    }

    /// The trained classifier (for example the SVM's chosen C, γ and grid scores).
    pub fn classifier(&self) -> &TrainedClassifier {
        &self.classifier
    }

    /// The standardiser fitted on the training data.
    pub fn scaler(&self) -> &Scaler {
        &self.scaler
    }

    /// Number of features the model expects.
    pub fn n_features(&self) -> usize {
        self.feature_names.len()
    }

    /// Class names; [`Prediction::class`] indexes into them.
    pub fn class_names(&self) -> &[String] {
        &self.class_names
    }

    /// Feature names, in input order.
    pub fn feature_names(&self) -> &[String] {
        &self.feature_names
    }

    /// Number of training samples per class.
    pub fn training_class_counts(&self) -> &[usize] {
        &self.training_class_counts
    }
}

/// The model file format version this build writes and reads.
pub const MODEL_FORMAT_VERSION: u64 = 1;

/// A model file: format version, the caller's feature configuration, and the model.
///
/// `feature_config` is opaque here: the caller (the CLI) stores whatever it needs to rebuild
/// the same feature vectors, and compares it on load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// Always [`MODEL_FORMAT_VERSION`] for files this build reads.
    pub format_version: u64,
    /// The feature extraction settings the model was trained with.
    pub feature_config: serde_json::Value,
    /// The model.
    pub model: Model,
}

impl ModelFile {
    /// Wraps a model and its feature configuration at the current format version.
    pub fn new(model: Model, feature_config: serde_json::Value) -> Self {
        Self {
            format_version: MODEL_FORMAT_VERSION,
            feature_config,
            model,
        }
    }

    /// Serialises to pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Parses a model file, checking the version first and the model's consistency after.
    pub fn from_json(text: &str) -> Result<Self> {
        let value: serde_json::Value = serde_json::from_str(text)?;
        let Some(version) = value.get("format_version") else {
            return Err(ClassifyError::CorruptModel {
                reason: "no format_version field".into(),
            });
        };
        match version.as_u64() {
            Some(MODEL_FORMAT_VERSION) => Ok(serde_json::from_value(value)?),
            Some(found) => Err(ClassifyError::UnsupportedModelVersion {
                found,
                supported: MODEL_FORMAT_VERSION,
            }),
            None => Err(ClassifyError::CorruptModel {
                reason: format!(
                    "format_version is {version}, not a version number (this motordiag reads \
                     version {MODEL_FORMAT_VERSION})"
                ),
            }),
        }
    }

    /// Writes pretty JSON to `w`.
    pub fn write_to<W: Write>(&self, mut w: W) -> Result<()> {
        w.write_all(self.to_json()?.as_bytes())?;
        w.flush()?;
        Ok(())
    }

    /// Reads a model file from `r`.
    pub fn read_from<R: Read>(mut r: R) -> Result<Self> {
        let mut text = String::new();
        r.read_to_string(&mut text)?;
        Self::from_json(&text)
    }
}

/// How [`evaluate_folds`] scores predictions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EvaluationOptions {
    /// Index of the healthy class; `None` skips the detection metric.
    pub healthy_class: Option<usize>,
    /// False-alarm rate at which the detection rate is reported, in [0, 1).
    pub false_alarm_rate: f64,
}

impl Default for EvaluationOptions {
    fn default() -> Self {
        Self {
            healthy_class: Some(0),
            false_alarm_rate: 0.01,
        }
    }
}

/// One row of Table 1: a classifier's pooled scores over the test sides of all folds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Classifier name.
    pub classifier: ClassifierKind,
    /// Number of folds.
    pub n_folds: usize,
    /// Number of test predictions pooled.
    pub n_test: usize,
    /// Accuracy, macro precision/recall/F1, balanced accuracy.
    pub metrics: Metrics,
    /// Pooled confusion matrix.
    pub confusion: ConfusionMatrix,
    /// Healthy vs any fault at the requested false-alarm rate (`None` when disabled or when
    /// the tests lack healthy or faulty samples).
    pub detection: Option<Detection>,
    /// Accuracy on each fold's test side, with the fold name.
    pub per_fold_accuracy: Vec<(String, f64)>,
}

/// A test-side prediction of one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplePrediction {
    /// Sample index in the dataset.
    pub index: usize,
    /// Fold that tested it.
    pub fold: usize,
    /// The prediction.
    pub prediction: Prediction,
}

/// A report plus every test prediction, for per-condition breakdowns (detectability maps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossValidation {
    /// The pooled report.
    pub report: Report,
    /// Every test prediction, fold by fold, in test-index order.
    pub predictions: Vec<SamplePrediction>,
}

/// Scores predictions against the truth: metrics, confusion matrix and detection.
pub fn score_predictions(
    class_names: &[String],
    truth: &[usize],
    predictions: &[Prediction],
    options: &EvaluationOptions,
) -> Result<(Metrics, ConfusionMatrix, Option<Detection>)> {
    let pred: Vec<usize> = predictions.iter().map(|p| p.class).collect();
    let cm = ConfusionMatrix::new(class_names, truth, &pred)?;
    let metrics = Metrics::from_confusion(&cm);
    let detection = match options.healthy_class {
        None => None,
        Some(h) => {
            if h >= class_names.len() {
                return Err(ClassifyError::InvalidParameter {
                    name: "healthy_class",
                    value: h.to_string(),
                    reason: "must index a class name",
                });
            }
            let (mut healthy, mut faulty) = (Vec::new(), Vec::new());
            for (&t, p) in truth.iter().zip(predictions) {
                if t == h {
                    healthy.push(p.fault_score(h));
                } else {
                    faulty.push(p.fault_score(h));
                }
            }
            match detection_at_false_alarm(&healthy, &faulty, options.false_alarm_rate) {
                Ok(d) => Some(d),
                Err(ClassifyError::DetectionNeedsBoth { .. }) => None,
                Err(e) => return Err(e),
            }
        }
    };
    Ok((metrics, cm, detection))
}

/// Trains on each fold's train side, predicts its test side, and pools the scores.
///
/// Folds run in parallel; the result does not depend on the thread count.
pub fn evaluate_folds(
    config: &ValidClassifierConfig,
    data: &Dataset,
    folds: &[Fold],
    options: &EvaluationOptions,
) -> Result<CrossValidation> {
    if !(0.0..1.0).contains(&options.false_alarm_rate) {
        return Err(ClassifyError::InvalidParameter {
            name: "false_alarm_rate",
            value: options.false_alarm_rate.to_string(),
            reason: "must be in [0, 1)",
        });
    }
    let per_fold: Vec<Vec<SamplePrediction>> = folds
        .par_iter()
        .enumerate()
        .map(|(f, fold)| -> Result<Vec<SamplePrediction>> {
            let model = config.fit(&data.subset(&fold.train)?)?;
            let preds = model.predict_dataset(&data.subset(&fold.test)?)?;
            Ok(fold
                .test
                .iter()
                .zip(preds)
                .map(|(&index, prediction)| SamplePrediction {
                    index,
                    fold: f,
                    prediction,
                })
                .collect())
        })
        .collect::<Result<_>>()?;
    let per_fold_accuracy = folds
        .iter()
        .zip(&per_fold)
        .map(|(fold, p)| {
            let hits = p
                .iter()
                .filter(|s| s.prediction.class == data.labels()[s.index])
                .count();
            (fold.name.clone(), hits as f64 / p.len().max(1) as f64)
        })
        .collect();
    let predictions: Vec<SamplePrediction> = per_fold.into_iter().flatten().collect();
    let truth: Vec<usize> = predictions.iter().map(|s| data.labels()[s.index]).collect();
    let preds: Vec<Prediction> = predictions.iter().map(|s| s.prediction.clone()).collect();
    let (metrics, confusion, detection) =
        score_predictions(data.class_names(), &truth, &preds, options)?;
    Ok(CrossValidation {
        report: Report {
            classifier: config.config().kind(),
            n_folds: folds.len(),
            n_test: predictions.len(),
            metrics,
            confusion,
            detection,
            per_fold_accuracy,
        },
        predictions,
    })
}

/// Trains on `train` and tests on `test` (one fold): `evaluate --test OTHER.csv`.
///
/// Both datasets must have the same class names and number of features.
pub fn evaluate_train_test(
    config: &ValidClassifierConfig,
    train: &Dataset,
    test: &Dataset,
    options: &EvaluationOptions,
) -> Result<Report> {
    if train.class_names() != test.class_names() {
        return Err(ClassifyError::InvalidParameter {
            name: "test.class_names",
            value: test.class_names().join(","),
            reason: "the test set must use the training set's class names, in the same order",
        });
    }
    let model = config.fit(train)?;
    let preds = model.predict_dataset(test)?;
    let (metrics, confusion, detection) =
        score_predictions(test.class_names(), test.labels(), &preds, options)?;
    Ok(Report {
        classifier: config.config().kind(),
        n_folds: 1,
        n_test: test.len(),
        per_fold_accuracy: vec![("test".into(), metrics.accuracy)],
        metrics,
        confusion,
        detection,
    })
}
