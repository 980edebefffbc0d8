//! # motordiag-classify: telling healthy motors from stator faults, from feature vectors
//!
//! This crate knows feature matrices and labels, nothing about motors. It provides the
//! classifiers of the paper's Table 1, the metrics it reports (and a few it should have),
//! cross-validation that respects groups, and a versioned model file.
//!
//! ## Data
//!
//! A [`Dataset`] holds `n` feature vectors `x_i ∈ ℝ^d`, a class label `y_i ∈ {0..K}`, and a
//! *group* `g_i` per sample: windows cut from one log share a group, so they must never be
//! split between training and testing (adjacent windows of one run are nearly identical, and
//! a split that straddles them measures memory, not generalisation).
//!
//! Every classifier first standardises: `z_j = (x_j − m_j) / s_j` with mean `m_j` and
//! population standard deviation `s_j` of feature `j` over the **training** samples only
//! ([`Scaler`]); the scaler is stored in the model and applied at prediction time.
//!
//! ## Classifiers
//!
//! * **SVM** ([`SvmConfig`]): C-SVC with the Gaussian kernel `K(x, y) = exp(−γ‖x − y‖²)`,
//!   solved per class pair by LIBSVM's SMO (second-order working-set selection) on a
//!   kernel matrix computed once per γ for all training rows (bit-reproducible) and
//!   sliced for every pair, fold and C (tests check it against linfa-svm's solver and the
//!   KKT conditions). Multi-class by **one-vs-one**: `K(K−1)/2`
//!   machines `f_ab(z) = Σ_j α_j y_j K(z_j, z) − ρ_ab`, each votes, the most votes win. OvO is
//!   LIBSVM's choice and ours: each machine trains on two classes only (total cost lower than
//!   one-vs-rest's `K` machines on all data, since SMO costs grow faster than linearly), the
//!   classes are balanced per machine, and the support vectors are shared between machines
//!   at prediction time. The per-class score is the soft vote
//!   `s_c = Σ_{d≠c} σ(f_cd) / (K(K−1)/2)` with the logistic `σ`, a monotone confidence (not a
//!   calibrated probability). `(C, γ)` is chosen on a grid by the balanced accuracy of a
//!   grouped k-fold cross-validation on the training data (deterministic under a seed).
//!   **Probabilities** (LIBSVM's `-b 1`, on by default): each machine also gets Platt's
//!   sigmoid `P(c | f_cd) = 1 / (1 + exp(A f_cd + B))`, fitted ([`PlattSigmoid::fit`]) on
//!   decision values of an internal grouped 5-fold cross-validation, and a prediction couples
//!   the pairwise probabilities into class probabilities ([`couple_pairwise`], Wu, Lin &
//!   Weng's method 2). The predicted class is then the most probable one;
//!   [`Prediction::vote_class`] keeps the vote.
//! * **Wide neural network** ([`NnConfig`], the paper's "WideNN", MATLAB `fitcnet`-like):
//!   one fully connected hidden layer of 100 ReLU units and a softmax output,
//!   `p = softmax(W₂ max(W₁z + b₁, 0) + b₂)`, trained by L-BFGS (argmin; at most 1000
//!   iterations, stop on the gradient norm or the loss change, `fitcnet`'s defaults) on the
//!   mean cross-entropy plus `(λ/2)‖W‖²`, from
//!   a seeded He/Glorot initialisation; `λ` is chosen on a grid by grouped cross-validation.
//!   Scores and probabilities are the softmax outputs.
//! * **Cosine kNN** ([`KnnConfig`]): majority vote of the `k` training vectors with the
//!   largest `⟨z, z_i⟩ / (‖z‖‖z_i‖)`; scores and probabilities are the vote fractions (not
//!   calibrated).
//! * **Linear discriminant** ([`LdaConfig`]): Gaussian classes with a shared covariance,
//!   shrunk towards a multiple of the identity, `Σ' = (1−λ)Σ + λ (tr Σ / d) I`;
//!   `δ_c(z) = zᵀΣ'⁻¹μ_c − ½ μ_cᵀΣ'⁻¹μ_c + ln π_c`, scores are `softmax(δ)`, the class
//!   posteriors of the model (so they are also its probabilities).
//! * **Decision tree** ([`TreeConfig`]): CART with Gini impurity (linfa-trees); scores are
//!   the class fractions in the leaf (probabilities likewise, not calibrated).
//!
//! ## Metrics
//!
//! From the confusion matrix `C[t][p]` ([`ConfusionMatrix`], [`Metrics`]): accuracy
//! `Σ_c C[c][c] / n`; per class precision `C[c][c] / Σ_t C[t][c]`, recall
//! `C[c][c] / Σ_p C[c][p]`, F1 their harmonic mean; macro averages; balanced accuracy, the
//! mean recall (robust to unbalanced classes). For maintenance the question is often only
//! "healthy or not": [`detection_at_false_alarm`] fixes a threshold on the healthy samples'
//! fault scores (`1 − s_healthy`) so that at most a given fraction of them raise an alarm,
//! and reports the fraction of faulty samples above it.
//!
//! ## Splits
//!
//! [`group_k_fold`] deals whole groups to folds, stratified by class; [`leave_one_key_out`]
//! holds out each value of any per-sample key (log, supply frequency, fault resistance,
//! noise level); [`hold_out_keys`] holds out chosen values. [`evaluate_folds`] trains on
//! each train side and pools the test predictions into a Table-1 [`Report`].
//!
//! ## Model files
//!
//! [`ModelFile`] is JSON: `format_version` ([`MODEL_FORMAT_VERSION`]), the caller's feature
//! configuration (opaque), and the [`Model`] (scaler, class and feature names, classifier).
//! Another version, an inconsistent or truncated file, or a feature vector of the wrong
//! length at prediction time are typed errors ([`ClassifyError`]).
//!
//! ## Example
//!
//! ```
//! use motordiag_classify::{
//!     evaluate_folds, group_k_fold, ClassifierConfig, Dataset, EvaluationOptions, ModelFile,
//! };
//! # fn main() -> Result<(), motordiag_classify::ClassifyError> {
//! // Two classes, ten "runs" of four windows each, far apart in feature space.
//! let (mut x, mut y, mut g) = (vec![], vec![], vec![]);
//! for run in 0..10 {
//!     let class = run % 2;
//!     for w in 0..4 {
//!         let jitter = 0.01 * (w as f64 - 1.5) + 0.003 * run as f64;
//!         x.push(vec![class as f64 * 3.0 + jitter, 1.0 - jitter, -(class as f64)]);
//!         y.push(class);
//!         g.push(format!("run{run}"));
//!     }
//! }
//! let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
//! let data = Dataset::new(x, y, names(&["healthy", "fault"]), g, names(&["a", "b", "c"]))?;
//!
//! // Cross-validate the SVM with whole runs held out.
//! let folds = group_k_fold(data.labels(), data.groups(), 5, 42)?;
//! let svm = ClassifierConfig::from_name("svm")?.check()?;
//! let cv = evaluate_folds(&svm, &data, &folds, &EvaluationOptions::default())?;
//! assert_eq!(cv.report.metrics.accuracy, 1.0);
//!
//! // Train on everything, save, load, predict.
//! let model = svm.fit(&data)?;
//! let file = ModelFile::new(model, serde_json::json!({ "features": "demo" }));
//! let loaded = ModelFile::from_json(&file.to_json()?)?;
//! let p = loaded.model.predict(&[3.0, 1.0, -1.0])?;
//! assert_eq!(loaded.model.class_names()[p.class], "fault");
//! assert!(loaded.model.predict(&[3.0, 1.0]).is_err()); // wrong feature length
//! # Ok(())
//! # }
//! ```

mod calibration;
mod cv;
mod dataset;
mod error;
mod kernel;
mod knn;
mod lda;
mod metrics;
mod model;
mod nn;
mod smo;
mod svm;
mod tree;

pub use calibration::{couple_pairwise, PlattSigmoid};
pub use cv::{group_k_fold, hold_out_keys, leave_one_key_out, Fold};
pub use dataset::{Dataset, Scaler};
pub use error::{ClassifyError, Result};
pub use knn::{KnnConfig, KnnModel};
pub use lda::{LdaConfig, LdaModel};
pub use metrics::{detection_at_false_alarm, ClassMetrics, ConfusionMatrix, Detection, Metrics};
pub use model::{
    evaluate_folds, evaluate_train_test, score_predictions, ClassifierConfig, ClassifierKind,
    CrossValidation, EvaluationOptions, Model, ModelFile, Prediction, Report, SamplePrediction,
    TrainedClassifier, ValidClassifierConfig, MODEL_FORMAT_VERSION,
};
pub use nn::{LambdaPoint, NnConfig, NnModel};
pub use svm::{GridPoint, SvmConfig, SvmModel};
pub use tree::{TreeConfig, TreeModel};
