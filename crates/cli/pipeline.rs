//! The composition of the crates: log → windows → feature vectors → dataset, with the
//! feature specification that a model file carries.

use std::path::Path;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use motordiag_classify::Dataset;
use motordiag_diagnose::{
    Diagnoser, DiagnoserConfig, DiagnosisModel, FeatureSpec, LogVerdict, ModelMeta, Verdict,
};
use motordiag_features::{FeatureConfig, FeatureExtractor, FeatureSet, WindowFeatures};
use motordiag_log::{CurrentLog, LogError, ReadConfig, ReadOutcome};
use rayon::prelude::*;
use serde::Serialize;

use crate::manifest::Manifest;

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

/// Parses `--supply-range-hz LO:HI` (Hz): both finite, 0 < LO < HI.
pub fn parse_supply_range(text: &str) -> std::result::Result<(f64, f64), String> {
    let (lo, hi) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?} is not LO:HI in Hz (e.g. 5:120)"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s:?} in {text:?} is not a finite number of Hz"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo > 0.0 && lo < hi) {
        return Err(format!("{text:?}: the range needs 0 < LO < HI"));
    }
    Ok((lo, hi))
}

/// Reads the currents of an MCAP log with the default reader settings.
pub fn read_log(path: &Path) -> Result<ReadOutcome> {
    let cfg = ReadConfig::default().check()?;
    motordiag_log::read_currents_file(path, &cfg)
        .with_context(|| format!("reading currents from {}", path.display()))
}

/// What [`stream_batches`] read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Streamed {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per phase.
    pub samples: u64,
}

/// Streams the currents of the log at `path`: `on_batch` gets each batch of samples with the
/// sample rate, in order, on a second thread while this one decodes the next samples, so
/// memory does not grow with the length of the log. `Ok(None)` when the file does not
/// declare its sample rate (known then only from all its timestamps): read it whole.
///
/// Errors: the reader's finding on the file (NaN, a gap, a bad message) comes first; an
/// `on_batch` error after it.
pub fn stream_batches(
    path: &Path,
    mut on_batch: impl FnMut(f64, [&[f64]; 3]) -> Result<()> + Send,
) -> Result<Option<Streamed>> {
    /// Batches in flight between the reader and the worker thread.
    const QUEUE: usize = 2;
    let cfg = ReadConfig::default().check()?;
    let (outcome, undeclared, worked) = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<(f64, [Vec<f64>; 3])>(QUEUE);
        let worker = scope.spawn(move || -> Result<()> {
            for (fs, [a, b, c]) in rx {
                on_batch(fs, [&a, &b, &c])?;
            }
            Ok(())
        });
        let mut undeclared = false;
        let outcome = motordiag_log::stream_currents_file(path, &cfg, |batch| {
            let Some(fs) = batch.declared_rate_hz else {
                undeclared = true;
                return Err(LogError::sink("the sample rate is not declared"));
            };
            let phases = [batch.ia.to_vec(), batch.ib.to_vec(), batch.ic.to_vec()];
            // A closed queue means the worker failed (its error is reported below); the pass
            // goes on, so that the reader's own finding on the file (NaN, a bad message) is
            // the one reported when there is one.
            let _ = tx.send((fs, phases));
            Ok(())
        });
        drop(tx);
        let worked = worker
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("the worker thread panicked")));
        (outcome, undeclared, worked)
    });
    if undeclared {
        return Ok(None);
    }
    let outcome = outcome.with_context(|| format!("reading currents from {}", path.display()))?;
    worked.with_context(|| format!("analysing {}", path.display()))?;
    Ok(Some(Streamed {
        sample_rate_hz: outcome.sample_rate_hz,
        samples: outcome.samples,
    }))
}

/// A model file given, or the built-in model.
pub fn load_model(path: Option<&Path>) -> Result<DiagnosisModel> {
    Ok(match path {
        Some(p) => DiagnosisModel::from_path(p)?,
        None => DiagnosisModel::builtin(),
    })
}

/// The verdict of one file: its path and the library's [`LogVerdict`], as `diagnose --json`
/// prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileVerdict {
    /// The file.
    pub path: String,
    /// The verdict over the file, with its windows'.
    #[serde(flatten)]
    pub verdict: LogVerdict,
}

fn diagnoser_config() -> DiagnoserConfig {
    // One file's windows are extracted in parallel (the reader runs on a thread of its own).
    DiagnoserConfig {
        parallel: true,
        ..DiagnoserConfig::default()
    }
}

/// Diagnoses the log at `path`: streamed when it declares its sample rate (our files do), so
/// that memory does not grow with the length of the log; read whole otherwise.
pub fn diagnose_file(model: &DiagnosisModel, path: &Path) -> Result<FileVerdict> {
    let name = path.display().to_string();
    let mut diag: Option<Diagnoser> = None;
    let streamed = stream_batches(path, |fs, [a, b, c]| {
        let d = match &mut diag {
            Some(d) => d,
            None => diag.insert(Diagnoser::with_config(model, fs, diagnoser_config())?),
        };
        d.push(a, b, c)?;
        Ok(())
    })?;
    let Some(s) = streamed else {
        let read = read_log(path)?;
        return diagnose_log(model, &read.log, &name);
    };
    let diag = match diag {
        Some(d) => d,
        // No sample at all: the empty log's verdict.
        None => Diagnoser::with_config(model, s.sample_rate_hz, diagnoser_config())
            .with_context(|| format!("diagnosing {name}"))?,
    };
    Ok(FileVerdict {
        path: name,
        verdict: diag.finish(),
    })
}

/// Diagnoses a log already in memory; `name` names it in the verdict.
pub fn diagnose_log(model: &DiagnosisModel, log: &CurrentLog, name: &str) -> Result<FileVerdict> {
    let mut d = Diagnoser::with_config(model, log.sample_rate_hz, diagnoser_config())
        .with_context(|| format!("diagnosing {name}"))?;
    d.push(&log.ia, &log.ib, &log.ic)?;
    Ok(FileVerdict {
        path: name.to_string(),
        verdict: d.finish(),
    })
}

/// The verdicts as text: per file its verdict and sentence, then one line per window.
pub fn render_verdicts(verdicts: &[FileVerdict]) -> String {
    let mut s = String::new();
    for v in verdicts {
        let head = v.verdict.verdict.class().unwrap_or("cannot tell");
        s.push_str(&format!("{}: {}\n  {}\n", v.path, head, v.verdict.sentence));
        for w in &v.verdict.per_window {
            let what = match &w.verdict {
                Verdict::CannotTell { message, .. } => format!("{:<12} {message}", "cannot tell"),
                other => format!(
                    "{:<12} probability {:.2}",
                    other.class().unwrap_or_default(),
                    other.probability()
                ),
            };
            let f = w
                .supply_hz
                .map(|f| format!("{f:>6.2} Hz"))
                .unwrap_or_else(|| "     - Hz".into());
            s.push_str(&format!("    t={:>7.2} s  f={f}  {what}\n", w.start_s));
        }
    }
    s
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
    Ok(manifest_windows_rates(manifest, config, quiet)?.0)
}

/// [`manifest_windows`], and the sample rate of each log.
pub fn manifest_windows_rates(
    manifest: &Manifest,
    config: &FeatureConfig,
    quiet: bool,
) -> Result<(Vec<LogFeatures>, Vec<f64>)> {
    let bar = progress(manifest.entries.len() as u64, "features", quiet);
    let out = manifest
        .entries
        .par_iter()
        .map(|e| -> Result<(LogFeatures, f64)> {
            let path = manifest.resolve(e);
            let log = read_log(&path)?;
            let windows = log_windows(&log.log, config)
                .with_context(|| format!("extracting features of {}", path.display()))?;
            bar.inc(1);
            Ok((windows, log.log.sample_rate_hz))
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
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
