//! The composition of the crates: log → windows → feature vectors → dataset, with the
//! feature specification that a model file carries.

use std::path::Path;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use motordiag_classify::Dataset;
use motordiag_features::{
    FeatureConfig, FeatureExtractor, FeatureSet, WindowFeatures, WindowStream,
};
use motordiag_log::{CurrentLog, LogError, ReadConfig, ReadOutcome};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::manifest::Manifest;

/// What turns a log into feature vectors; stored in the model file as its feature
/// configuration, so that prediction rebuilds exactly the training features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// Windowing, frequency estimator, AMI estimator, fault window.
    pub config: FeatureConfig,
    /// Which features form the vector.
    pub set: FeatureSet,
}

impl FeatureSpec {
    /// The extractor for logs at `sample_rate_hz`.
    pub fn extractor(&self, sample_rate_hz: f64) -> Result<FeatureExtractor> {
        extractor(&self.config, sample_rate_hz)
    }
}

/// The feature extractor for logs at `sample_rate_hz`.
fn extractor(config: &FeatureConfig, sample_rate_hz: f64) -> Result<FeatureExtractor> {
    FeatureExtractor::new(config, sample_rate_hz).with_context(|| {
        format!("setting up feature extraction at {sample_rate_hz} Hz sample rate")
    })
}

/// Parses a feature-set name: `ami` (the paper's), `ami+ripple`, `physics`, `all`.
pub fn parse_feature_set(name: &str) -> Result<FeatureSet> {
    Ok(match name.trim() {
        "ami" => FeatureSet::Ami,
        "ami+ripple" | "ami-ripple" => FeatureSet::AmiRipple,
        "physics" => FeatureSet::Physics,
        "all" => FeatureSet::All,
        other => bail!("unknown feature set {other:?}; use ami, ami+ripple, physics or all"),
    })
}

/// The command-line name of a feature set.
pub fn feature_set_name(set: FeatureSet) -> &'static str {
    match set {
        FeatureSet::Ami => "ami",
        FeatureSet::AmiRipple => "ami+ripple",
        FeatureSet::Physics => "physics",
        FeatureSet::All => "all",
    }
}

/// Reads the currents of an MCAP log with the default reader settings.
pub fn read_log(path: &Path) -> Result<ReadOutcome> {
    let cfg = ReadConfig::default().check()?;
    motordiag_log::read_currents_file(path, &cfg)
        .with_context(|| format!("reading currents from {}", path.display()))
}

/// What [`stream_windows`] read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Streamed {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per phase.
    pub samples: u64,
    /// Window length, samples.
    pub window_len: usize,
}

/// Streams the log at `path` through feature extraction: `on_window` gets each window, in
/// order, with the sample rate, on a second thread while this one decodes the next samples,
/// so memory does not grow with the length of the log. `Ok(None)` when the file does not
/// declare its sample rate (known then only from all its timestamps): read it whole.
///
/// Errors: the reader's finding on the file (NaN, a gap, a bad message) comes first; a
/// feature or `on_window` error after it.
pub fn stream_windows(
    path: &Path,
    config: &FeatureConfig,
    set: FeatureSet,
    mut on_window: impl FnMut(WindowFeatures, f64) -> Result<()> + Send,
) -> Result<Option<Streamed>> {
    /// Batches in flight between the reader and the feature thread.
    const QUEUE: usize = 2;
    let cfg = ReadConfig::default().check()?;
    let (outcome, undeclared, features) = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<(f64, [Vec<f64>; 3])>(QUEUE);
        let worker = scope.spawn(move || -> Result<Option<usize>> {
            let mut stream: Option<WindowStream> = None;
            for (fs, [a, b, c]) in rx {
                let s = match &mut stream {
                    Some(s) => s,
                    None => stream.insert(extractor(config, fs)?.stream(set).parallel(true)),
                };
                for w in s.push([&a, &b, &c])? {
                    on_window(w.outcome?, fs)?;
                }
            }
            Ok(stream.map(|s| s.extractor().window_len()))
        });
        let mut undeclared = false;
        let outcome = motordiag_log::stream_currents_file(path, &cfg, |batch| {
            let Some(fs) = batch.declared_rate_hz else {
                undeclared = true;
                return Err(LogError::sink("the sample rate is not declared"));
            };
            let phases = [batch.ia.to_vec(), batch.ib.to_vec(), batch.ic.to_vec()];
            // A closed queue means the feature thread failed (its error is reported below);
            // the pass goes on, so that the reader's own finding on the file (NaN, a bad
            // message) is the one reported when there is one.
            let _ = tx.send((fs, phases));
            Ok(())
        });
        drop(tx);
        let features = worker
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("the feature thread panicked")));
        (outcome, undeclared, features)
    });
    if undeclared {
        return Ok(None);
    }
    let outcome = outcome.with_context(|| format!("reading currents from {}", path.display()))?;
    let window_len =
        features.with_context(|| format!("extracting features of {}", path.display()))?;
    let fs = outcome.sample_rate_hz;
    let window_len = match window_len {
        Some(n) => n,
        None => extractor(config, fs)?.window_len(),
    };
    Ok(Some(Streamed {
        sample_rate_hz: fs,
        samples: outcome.samples,
        window_len,
    }))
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
pub fn too_short(samples: u64, fs: f64, window_len: usize) -> anyhow::Error {
    anyhow::anyhow!(
        "the log holds {samples} samples ({:.3} s), shorter than one feature window of {window_len} samples ({:.3} s); give a shorter --window-s",
        samples as f64 / fs,
        window_len as f64 / fs
    )
}

/// The per-window features of one log.
pub type LogFeatures = Vec<WindowFeatures>;

/// Reads every log of a manifest and extracts its windows, in parallel, with a progress bar
/// on standard error (hidden when `quiet`). Element `i` holds the windows of manifest entry
/// `i`.
pub fn manifest_windows(
    manifest: &Manifest,
    config: &FeatureConfig,
    quiet: bool,
) -> Result<Vec<LogFeatures>> {
    let bar = progress(manifest.entries.len() as u64, "features", quiet);
    let out = manifest
        .entries
        .par_iter()
        .map(|e| -> Result<LogFeatures> {
            let path = manifest.resolve(e);
            let log = read_log(&path)?;
            let windows = log_windows(&log.log, config)
                .with_context(|| format!("extracting features of {}", path.display()))?;
            bar.inc(1);
            Ok(windows)
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
    out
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

/// A progress bar on standard error; hidden when `quiet` or when stderr is not a terminal.
pub fn progress(len: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} ({eta})")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feature_set_names_round_trip() {
        for set in [
            FeatureSet::Ami,
            FeatureSet::AmiRipple,
            FeatureSet::Physics,
            FeatureSet::All,
        ] {
            assert_eq!(parse_feature_set(feature_set_name(set)).unwrap(), set);
        }
        assert!(parse_feature_set("fft").is_err());
    }
}

/// What the CLI stores in a model file beside the model: the feature specification and the
/// range of conditions seen in training (a verdict outside it is "cannot tell").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    /// How feature vectors are built.
    pub features: FeatureSpec,
    /// Lowest estimated supply frequency among the training windows (Hz).
    pub supply_hz_min: f64,
    /// Highest estimated supply frequency among the training windows (Hz).
    pub supply_hz_max: f64,
    /// Label of the healthy class, if the model has one.
    pub healthy_label: Option<String>,
}

impl ModelMeta {
    /// The metadata of a model trained on `logs` with `features`.
    pub fn from_training(
        features: FeatureSpec,
        logs: &[LogFeatures],
        class_names: &[String],
    ) -> Self {
        let freqs = logs
            .iter()
            .flat_map(|l| l.iter().map(|w| w.supply.frequency_hz));
        let (lo, hi) = freqs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
            (a.min(f), b.max(f))
        });
        Self {
            features,
            supply_hz_min: lo,
            supply_hz_max: hi,
            healthy_label: class_names.iter().find(|c| *c == "healthy").cloned(),
        }
    }
}

/// A model file as the CLI uses it.
pub struct LoadedModel {
    /// The model file.
    pub file: motordiag_classify::ModelFile,
    /// Its metadata.
    pub meta: ModelMeta,
}

impl LoadedModel {
    /// Parses model-file JSON (`source` names it in errors).
    pub fn from_json(text: &str, source: &str) -> Result<Self> {
        let file = motordiag_classify::ModelFile::from_json(text)
            .with_context(|| format!("loading the model {source}"))?;
        let meta: ModelMeta = serde_json::from_value(file.feature_config.clone())
            .with_context(|| {
                format!("loading the model {source}: its feature configuration is not one this motordiag understands")
            })?;
        Ok(Self { file, meta })
    }

    /// Reads a model file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the model {}", path.display()))?;
        Self::from_json(&text, &path.display().to_string())
    }
}
