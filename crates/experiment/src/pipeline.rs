//! The composition of the crates: log → windows → feature vectors → dataset → model, with
//! the feature specification that a model file carries.

use std::path::PathBuf;

use motordiag_classify::{ClassifierConfig, ClassifierKind, Dataset};
use motordiag_diagnose::{DiagnosisModel, FeatureSpec, ModelMeta};
use motordiag_features::{FeatureConfig, FeatureExtractor, FeatureSet, WindowFeatures};
use motordiag_log::CurrentLog;
use rayon::prelude::*;

use crate::error::{invalid, Context, Result};
use crate::manifest::Manifest;
use crate::stream::read_log;
use crate::{ExperimentError, Progress};

/// The feature extractor for logs at `sample_rate_hz`.
fn extractor(config: &FeatureConfig, sample_rate_hz: f64) -> Result<FeatureExtractor> {
    FeatureExtractor::new(config, sample_rate_hz).context_with(|| {
        format!("setting up feature extraction at {sample_rate_hz} Hz sample rate")
    })
}

/// The feature sets and their command-line names (`ami` is the paper's).
pub const FEATURE_SETS: [(FeatureSet, &str); 4] = [
    (FeatureSet::Ami, "ami"),
    (FeatureSet::AmiRipple, "ami+ripple"),
    (FeatureSet::Physics, "physics"),
    (FeatureSet::All, "all"),
];

/// The name of a feature set, as in [`FEATURE_SETS`].
pub fn feature_set_name(set: FeatureSet) -> &'static str {
    FEATURE_SETS
        .iter()
        .find(|(s, _)| *s == set)
        .map_or("ami", |(_, n)| n)
}

/// Features of every window of a log.
pub fn log_windows(log: &CurrentLog, config: &FeatureConfig) -> Result<Vec<WindowFeatures>> {
    let ex = extractor(config, log.sample_rate_hz)?;
    let windows = ex
        .windows([&log.ia, &log.ib, &log.ic])
        .context("extracting features")?;
    if windows.is_empty() {
        return Err(too_short(
            log.len() as u64,
            log.sample_rate_hz,
            ex.window_len(),
        ));
    }
    Ok(windows)
}

/// The error of a log of `samples` at `fs` shorter than one window of `window_len` samples.
pub fn too_short(samples: u64, fs: f64, window_len: usize) -> ExperimentError {
    ExperimentError::Invalid(format!(
        "the log holds {samples} samples ({:.3} s), shorter than one feature window of {window_len} samples ({:.3} s); give a shorter --window-s",
        samples as f64 / fs,
        window_len as f64 / fs
    ))
}

/// The per-window features of one log.
pub type LogFeatures = Vec<WindowFeatures>;

/// Reads every log of a manifest and extracts its windows, in parallel; `progress` hears of
/// each log as it is done. Element `i` holds the windows of manifest entry `i`.
pub fn manifest_windows(
    manifest: &Manifest,
    config: &FeatureConfig,
    progress: &dyn Progress,
) -> Result<Vec<LogFeatures>> {
    Ok(manifest_windows_rates(manifest, config, progress)?.0)
}

/// [`manifest_windows`], and the sample rate of each log.
pub fn manifest_windows_rates(
    manifest: &Manifest,
    config: &FeatureConfig,
    progress: &dyn Progress,
) -> Result<(Vec<LogFeatures>, Vec<f64>)> {
    progress.start("features", manifest.entries.len() as u64);
    let out = manifest
        .entries
        .par_iter()
        .map(|e| -> Result<(LogFeatures, f64)> {
            let path = manifest.resolve(e);
            let log = read_log(&path)?;
            let windows = log_windows(&log.log, config)
                .context_with(|| format!("extracting features of {}", path.display()))?;
            progress.inc();
            Ok((windows, log.log.sample_rate_hz))
        })
        .collect::<Result<Vec<_>>>();
    progress.finish();
    Ok(out?.into_iter().unzip())
}

/// One row of a dataset: which log and window it came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowOrigin {
    /// Manifest entry.
    pub entry: usize,
    /// Window within the log.
    pub window: usize,
}

/// Builds the classifier's dataset from extracted windows: one row per window, label and
/// group from the manifest, classes in [`Manifest::class_names`] order.
pub fn build_dataset(
    manifest: &Manifest,
    logs: &[LogFeatures],
    set: FeatureSet,
) -> Result<(Dataset, Vec<RowOrigin>)> {
    let class_names = manifest.class_names();
    let mut features = Vec::new();
    let mut labels = Vec::new();
    let mut groups = Vec::new();
    let mut origins = Vec::new();
    let mut names = None;
    for (entry, windows) in logs.iter().enumerate() {
        let e = &manifest.entries[entry];
        let label = class_names
            .iter()
            .position(|c| *c == e.label)
            .context("label missing from class list")?;
        for (window, win) in windows.iter().enumerate() {
            if names.is_none() {
                names = Some(set.names(win.ami.values.len()));
            }
            features.push(win.vector(set));
            labels.push(label);
            groups.push(e.group.clone());
            origins.push(RowOrigin { entry, window });
        }
    }
    let data = Dataset::new(
        features,
        labels,
        class_names,
        groups,
        names.unwrap_or_default(),
    )
    .context("assembling the feature dataset")?;
    Ok((data, origins))
}

/// The metadata of a model trained on `logs` (windows of logs sampled at `sample_rates_hz`)
/// with `features`: the supply frequencies and sample rates seen.
pub fn model_meta(
    features: FeatureSpec,
    logs: &[LogFeatures],
    sample_rates_hz: &[f64],
    class_names: &[String],
) -> ModelMeta {
    let range = |x: &mut dyn Iterator<Item = f64>| {
        x.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
            (a.min(f), b.max(f))
        })
    };
    let (lo, hi) = range(
        &mut logs
            .iter()
            .flat_map(|l| l.iter().map(|w| w.supply.frequency_hz)),
    );
    let (flo, fhi) = range(&mut sample_rates_hz.iter().copied());
    ModelMeta {
        features,
        supply_hz_min: lo,
        supply_hz_max: hi,
        healthy_label: class_names.iter().find(|c| *c == "healthy").cloned(),
        sample_rate_hz: (flo <= fhi).then_some([flo, fhi]),
        baseline: None,
    }
}

/// The feature specification for a set and window length, checked.
pub fn feature_spec(set: FeatureSet, window_s: f64) -> Result<FeatureSpec> {
    if !(window_s.is_finite() && window_s > 0.0 && window_s <= motordiag_diagnose::MAX_WINDOW_S) {
        invalid!(
            "--window-s must be a positive number of seconds, at most {}, not {window_s}",
            motordiag_diagnose::MAX_WINDOW_S
        );
    }
    Ok(FeatureSpec::new(set, window_s))
}

/// The default configuration of a classifier, seeded.
pub fn classifier_config(kind: ClassifierKind, seed: u64) -> ClassifierConfig {
    let mut cfg = ClassifierConfig::default_for(kind);
    if let ClassifierConfig::Svm(svm) = &mut cfg {
        svm.seed = seed;
    }
    cfg
}

/// What to train: one classifier on the logs of a manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainConfig {
    /// The dataset's manifest.csv (path,label[,group,...]).
    pub manifest: PathBuf,
    /// Feature set.
    pub features: FeatureSet,
    /// Classifier.
    pub classifier: ClassifierKind,
    /// Window length and hop (s).
    pub window_s: f64,
    /// Supply frequencies searched, (LO, HI) in Hz.
    pub supply_range_hz: (f64, f64),
    /// Seed of the inner cross-validation.
    pub seed: u64,
}

/// Trains a model from a manifest; `progress` hears of each log's features.
///
/// # Errors
/// An unreadable manifest or log, a log too short for a window, a classifier that fails.
pub fn train(args: &TrainConfig, progress: &dyn Progress) -> Result<DiagnosisModel> {
    let manifest = Manifest::read(&args.manifest)?;
    let spec = feature_spec(args.features, args.window_s)?.with_supply_range(args.supply_range_hz);
    let (logs, rates) = manifest_windows_rates(&manifest, &spec.config, progress)?;
    let (data, _) = build_dataset(&manifest, &logs, spec.set)?;
    let model = classifier_config(args.classifier, args.seed)
        .fit(&data)
        .context("training the classifier")?;
    let meta = model_meta(spec, &logs, &rates, data.class_names());
    DiagnosisModel::new(model, meta).context("checking the trained model")
}
