//! Logs in, verdicts and windows out: the streaming reader with its worker thread, the
//! diagnosis of a file, the feature windows of a file.

use std::path::Path;

use motordiag_diagnose::{
    Diagnoser, DiagnoserConfig, DiagnosisModel, FeatureSpec, LogVerdict, Verdict,
};
use motordiag_features::{WindowFeatures, WindowStream};
use motordiag_log::{
    CurrentLog, LogError, ReadConfig, ReadOutcome, StreamOutcome, ValidReadConfig,
};
use serde::Serialize;

use crate::error::{Context, Result};
use crate::pipeline::{log_windows, too_short};
use crate::ExperimentError;

/// Reads the currents of an MCAP log with the default reader settings.
pub fn read_log(path: &Path) -> Result<ReadOutcome> {
    let cfg = ReadConfig::default().check()?;
    let read = motordiag_log::read_currents_file(path, &cfg)
        .context_with(|| format!("reading currents from {}", path.display()))?;
    crate::checks::whole_log(path, &read)?;
    Ok(read)
}

/// What [`stream_batches`] read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Streamed {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per phase.
    pub samples: u64,
    /// Whether the log has phase voltages.
    pub has_voltages: bool,
}

/// Streams the currents of the log at `path`: `on_batch` gets each batch of samples with the
/// sample rate, in order, so memory does not grow with the length of the log. With more
/// than one core available it runs on a second thread while this one decodes the next
/// samples (the batches are copied into buffers that go back and forth); on one core it
/// runs on this thread, on the reader's own buffers. `Ok(None)` when the file does not
/// declare its sample rate (known then only from all its timestamps): read it whole.
///
/// Errors: the reader's finding on the file (NaN, a gap, a bad message) comes first; an
/// `on_batch` error after it.
pub fn stream_batches(
    path: &Path,
    mut on_batch: impl FnMut(f64, [&[f64]; 3]) -> Result<()> + Send,
) -> Result<Option<Streamed>> {
    stream_batches_with_voltages(path, |fs, currents, _| on_batch(fs, currents))
}

/// [`stream_batches`] with the phase voltages `va, vb, vc` of each batch beside its
/// currents, when the log has them (`None` for a current-only log; see
/// [`motordiag_log::SampleBatch::voltages`]).
pub fn stream_batches_with_voltages(
    path: &Path,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<()> + Send,
) -> Result<Option<Streamed>> {
    let cfg = ReadConfig::default().check()?;
    // Each batch's checks, then `on_batch`.
    let mut first = 0u64;
    let checked = move |fs: f64, currents: [&[f64]; 3], volts: Option<[&[f64]; 3]>| {
        if first == 0 {
            crate::checks::analysis_rate(path, fs)?;
        }
        crate::checks::magnitudes(first, currents, volts)?;
        first += currents[0].len() as u64;
        on_batch(fs, currents, volts)
    };
    let (outcome, undeclared, worked) = if several_cores() {
        stream_threaded(path, &cfg, checked)
    } else {
        stream_inline(path, &cfg, checked)
    };
    if undeclared {
        return Ok(None);
    }
    let outcome = outcome.context_with(|| format!("reading currents from {}", path.display()))?;
    crate::checks::steady_rate(path, &outcome.warnings)?;
    crate::checks::analysis_rate(path, outcome.sample_rate_hz)?;
    worked.context_with(|| format!("analysing {}", path.display()))?;
    Ok(Some(Streamed {
        sample_rate_hz: outcome.sample_rate_hz,
        samples: outcome.samples,
        has_voltages: outcome.has_voltages,
    }))
}

/// Whether this process may run on more than one core (`taskset` and cgroup limits count).
fn several_cores() -> bool {
    std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
}

/// What a streaming pass gives [`stream_batches`]: the reader's outcome, whether the rate
/// was undeclared, and the outcome of the batches' work.
type Pass = (
    std::result::Result<StreamOutcome, LogError>,
    bool,
    Result<()>,
);

/// [`stream_batches_with_voltages`] on this thread.
fn stream_inline(
    path: &Path,
    cfg: &ValidReadConfig,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<()>,
) -> Pass {
    let mut undeclared = false;
    let mut worked = Ok(());
    let outcome = motordiag_log::stream_currents_file(path, cfg, |batch| {
        let Some(fs) = batch.declared_rate_hz else {
            undeclared = true;
            return Err(LogError::sink("the sample rate is not declared"));
        };
        // After a failed batch the pass goes on, so that the reader's own finding on the
        // file (NaN, a bad message) is the one reported when there is one.
        if worked.is_ok() {
            worked = on_batch(fs, [batch.ia, batch.ib, batch.ic], batch.voltages);
        }
        Ok(())
    });
    (outcome, undeclared, worked)
}

/// [`stream_batches_with_voltages`] with `on_batch` on a worker thread.
fn stream_threaded(
    path: &Path,
    cfg: &ValidReadConfig,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<()> + Send,
) -> Pass {
    /// Batches in flight between the reader and the worker thread.
    const QUEUE: usize = 2;
    /// One batch's currents and, when the log has them, voltages.
    type Buffers = ([Vec<f64>; 3], Option<[Vec<f64>; 3]>);
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<(f64, Buffers)>(QUEUE);
        // The worker hands each batch's buffers back for the reader to refill.
        let (back, spare) = std::sync::mpsc::channel::<Buffers>();
        let worker = scope.spawn(move || -> Result<()> {
            for (fs, buffers) in rx {
                let ([a, b, c], volts) = &buffers;
                let v = volts.as_ref().map(|[va, vb, vc]| [&va[..], vb, vc]);
                on_batch(fs, [a, b, c], v)?;
                let _ = back.send(buffers);
            }
            Ok(())
        });
        let mut undeclared = false;
        let outcome = motordiag_log::stream_currents_file(path, cfg, |batch| {
            let Some(fs) = batch.declared_rate_hz else {
                undeclared = true;
                return Err(LogError::sink("the sample rate is not declared"));
            };
            let (mut phases, mut volts): Buffers = spare.try_recv().unwrap_or_default();
            let refill = |to: &mut [Vec<f64>; 3], from: [&[f64]; 3]| {
                for (to, from) in to.iter_mut().zip(from) {
                    to.clear();
                    to.extend_from_slice(from);
                }
            };
            refill(&mut phases, [batch.ia, batch.ib, batch.ic]);
            volts = batch.voltages.map(|v| {
                let mut to = volts.take().unwrap_or_default();
                refill(&mut to, v);
                to
            });
            // A closed queue means the worker failed (its error is reported below); the pass
            // goes on, so that the reader's own finding on the file (NaN, a bad message) is
            // the one reported when there is one.
            let _ = tx.send((fs, (phases, volts)));
            Ok(())
        });
        drop(tx);
        let worked = worker.join().unwrap_or_else(|_| {
            Err(ExperimentError::Invalid(
                "the worker thread panicked".into(),
            ))
        });
        (outcome, undeclared, worked)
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
    // One file's windows are extracted in parallel (the reader runs on a thread of its own
    // when there are cores for both). On one core too: the extraction then runs on the one
    // pool thread, whose allocator arena keeps the windows' buffers between windows, where
    // the main thread's trims and regrows its heap per window (measured: 7 % slower).
    DiagnoserConfig {
        parallel: true,
        ..DiagnoserConfig::default()
    }
}

/// Diagnoses the log at `path`: streamed when it declares its sample rate (our files do), so
/// that memory does not grow with the length of the log; read whole otherwise.
pub fn diagnose_file(model: &DiagnosisModel, path: &Path) -> Result<FileVerdict> {
    let name = path.display().to_string();
    let uses_voltages = model.features().set.uses_voltages();
    let mut diag: Option<Diagnoser> = None;
    let streamed = stream_batches_with_voltages(path, |fs, [a, b, c], volts| {
        let d = match &mut diag {
            Some(d) => d,
            None => diag.insert(Diagnoser::with_config(model, fs, diagnoser_config())?),
        };
        match volts {
            Some(v) if uses_voltages => d.push_with_voltages([a, b, c], v)?,
            _ => d.push(a, b, c)?,
        };
        Ok(())
    })?;
    let Some(s) = streamed else {
        let read = read_log(path)?;
        if uses_voltages {
            return crate::pipeline::diagnose_with_voltages(model, &read, &name);
        }
        return diagnose_log(model, &read.log, &name);
    };
    let diag = match diag {
        Some(d) => d,
        // No sample at all: the empty log's verdict.
        None => Diagnoser::with_config(model, s.sample_rate_hz, diagnoser_config())
            .context_with(|| format!("diagnosing {name}"))?,
    };
    Ok(FileVerdict {
        path: name,
        verdict: diag.finish(),
    })
}

/// Diagnoses a log already in memory; `name` names it in the verdict.
pub fn diagnose_log(model: &DiagnosisModel, log: &CurrentLog, name: &str) -> Result<FileVerdict> {
    let mut d = Diagnoser::with_config(model, log.sample_rate_hz, diagnoser_config())
        .context_with(|| format!("diagnosing {name}"))?;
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

/// The feature windows of the log at `path` with `spec`, and its sample rate: streamed when
/// the log declares its rate, read whole otherwise.
///
/// # Errors
/// An unreadable log, a failed window (with its start sample), a log shorter than a window.
pub fn file_windows(path: &Path, spec: &FeatureSpec) -> Result<(Vec<WindowFeatures>, f64)> {
    let mut windows = Vec::new();
    let mut stream: Option<WindowStream> = None;
    let streamed = stream_batches(path, |fs, phases| {
        let s = match &mut stream {
            Some(s) => s,
            None => stream.insert(spec.extractor(fs)?.stream(spec.set).parallel(true)),
        };
        for w in s.push(phases)? {
            windows.push(w.outcome.context_with(|| {
                format!("window at sample {} of {}", w.start_sample, path.display())
            })?);
        }
        Ok(())
    })?;
    match streamed {
        Some(s) if windows.is_empty() => {
            let window_len = spec.extractor(s.sample_rate_hz)?.window_len();
            Err(too_short(s.samples, s.sample_rate_hz, window_len))
        }
        Some(s) => Ok((windows, s.sample_rate_hz)),
        None => {
            let read = read_log(path)?;
            let windows = log_windows(&read.log, &spec.config)?;
            Ok((windows, read.log.sample_rate_hz))
        }
    }
}

/// Diagnoses every file: the verdicts of those that could be read, in order, and for each
/// of the others its path and why (one text each, causes chained).
pub fn diagnose_files(
    model: &DiagnosisModel,
    files: &[std::path::PathBuf],
) -> (Vec<FileVerdict>, Vec<String>) {
    let mut verdicts = Vec::new();
    let mut failed = Vec::new();
    for f in files {
        match diagnose_file(model, f) {
            Ok(v) => verdicts.push(v),
            Err(e) => {
                let mut text = e.to_string();
                let mut src = std::error::Error::source(&e);
                while let Some(c) = src {
                    text.push_str(": ");
                    text.push_str(&c.to_string());
                    src = c.source();
                }
                failed.push(text);
            }
        }
    }
    (verdicts, failed)
}
