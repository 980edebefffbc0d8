//! A file in, a verdict out: the diagnosis of an MCAP log (`docs/design.md` §8.1), as
//! `motordiag diagnose`, `report` and every embedder run it.
//!
//! [`diagnose_file`] streams the log through a [`Diagnoser`] when it declares its sample rate
//! (the reader on this thread, the diagnosis on a second one when there is a core for it), so
//! that memory does not grow with its length; a log that does not declare its rate is read
//! whole ([`read_log`]). Either way the same refusals stand before any verdict:
//!
//! - the reader's own findings (NaN, a gap, a time going backwards, a bad message);
//! - a sample rate outside [`crate::ANALYSIS_RATE_HZ`];
//! - a rate that changes within the file, or a declared rate its timestamps contradict
//!   ([`check_steady_rate`]): every frequency found at one rate would be wrong;
//! - currents or voltages too large to analyse ([`crate::check_magnitudes`], which the
//!   [`Diagnoser`] applies to whatever is pushed into it).
//!
//! [`stream_batches`] is the same streamed pass with its checks for other work on a log's
//! samples (the feature windows of `motordiag features`).

use std::io::Cursor;
use std::path::Path;

use motordiag_log::{LogError, ReadConfig, ReadOutcome, StreamOutcome, ValidReadConfig, Warning};
use serde::{Deserialize, Serialize};

use crate::{DiagnoseError, Diagnoser, DiagnoserConfig, DiagnosisModel, LogVerdict};

/// The verdict of one file: its path and the [`LogVerdict`], as `diagnose --json` prints it
/// (the verdict's fields beside `path`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileVerdict {
    /// The file, as given.
    pub path: String,
    /// The verdict over the file, with its windows'.
    #[serde(flatten)]
    pub verdict: LogVerdict,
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

/// The reader's settings: its defaults, which cannot be out of range.
fn read_config(path: &Path) -> Result<ValidReadConfig, DiagnoseError> {
    ReadConfig::default()
        .check()
        .map_err(|source| read_error(path, source))
}

fn read_error(path: &Path, source: LogError) -> DiagnoseError {
    DiagnoseError::ReadLog {
        path: path.to_path_buf(),
        source,
    }
}

fn analysing(path: &Path, source: DiagnoseError) -> DiagnoseError {
    DiagnoseError::Analysing {
        path: path.to_path_buf(),
        source: Box::new(source),
    }
}

/// Reads the currents (and voltages) of the MCAP log at `path` whole, with the refusals of a
/// log read whole ([`check_log`]).
pub fn read_log(path: &Path) -> Result<ReadOutcome, DiagnoseError> {
    let cfg = read_config(path)?;
    let read =
        motordiag_log::read_currents_file(path, &cfg).map_err(|source| read_error(path, source))?;
    check_log(path, &read)?;
    Ok(read)
}

/// The refusals of a log read whole: its rate must stay steady ([`check_steady_rate`]) and lie
/// in [`crate::ANALYSIS_RATE_HZ`], its currents and voltages must be small enough to analyse
/// ([`crate::check_magnitudes`]). `path` names the log.
pub fn check_log(path: &Path, read: &ReadOutcome) -> Result<(), DiagnoseError> {
    check_steady_rate(path, &read.warnings)?;
    crate::check_analysis_rate(&path.display().to_string(), read.log.sample_rate_hz)?;
    let log = &read.log;
    crate::check_magnitudes(
        0,
        [&log.ia, &log.ib, &log.ic],
        read.voltages.as_ref().map(|[a, b, c]| [a.as_slice(), b, c]),
    )
    .map_err(|e| analysing(path, e))
}

/// Refuses a log whose rate changes ([`DiagnoseError::RateChanges`]) or whose declared rate
/// its timestamps contradict ([`DiagnoseError::DeclaredRateDisagrees`]), from the reader's
/// warnings: every frequency computed from it at one rate (the supply frequency, the
/// harmonics) would be wrong over part of it or all of it, so it is not diagnosed at all.
pub fn check_steady_rate(path: &Path, warnings: &[Warning]) -> Result<(), DiagnoseError> {
    for w in warnings {
        if let Warning::RateChanges {
            first_hz,
            at_index,
            then_hz,
            ..
        } = w
        {
            return Err(DiagnoseError::RateChanges {
                path: path.to_path_buf(),
                first_hz: *first_hz,
                at_index: *at_index,
                then_hz: *then_hz,
            });
        }
    }
    for w in warnings {
        if let Warning::DeclaredRateDisagrees {
            declared_hz,
            measured_hz,
        } = w
        {
            return Err(DiagnoseError::DeclaredRateDisagrees {
                path: path.to_path_buf(),
                declared_hz: *declared_hz,
                measured_hz: *measured_hz,
            });
        }
    }
    Ok(())
}

/// Streams the currents of the log at `path`: `on_batch` gets each batch of samples with the
/// sample rate, in order, so memory does not grow with the length of the log. With more
/// than one core available it runs on a second thread while this one decodes the next
/// samples (the batches are copied into buffers that go back and forth); on one core it
/// runs on this thread, on the reader's own buffers. `Ok(None)` when the file does not
/// declare its sample rate (known then only from all its timestamps): read it whole
/// ([`read_log`]).
///
/// Errors: the reader's finding on the file (NaN, a gap, a bad message) comes first, then the
/// refusals of the module page (as [`DiagnoseError`], converted into `E`), then `on_batch`'s
/// own error, as it returned it.
pub fn stream_batches<E: From<DiagnoseError> + Send>(
    path: &Path,
    mut on_batch: impl FnMut(f64, [&[f64]; 3]) -> Result<(), E> + Send,
) -> Result<Option<Streamed>, E> {
    stream_batches_with_voltages(path, |fs, currents, _| on_batch(fs, currents))
}

/// [`stream_batches`] with the phase voltages `va, vb, vc` of each batch beside its
/// currents, when the log has them (`None` for a current-only log; see
/// [`motordiag_log::SampleBatch::voltages`]).
pub fn stream_batches_with_voltages<E: From<DiagnoseError> + Send>(
    path: &Path,
    on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<(), E> + Send,
) -> Result<Option<Streamed>, E> {
    stream_pass(path, true, on_batch)
}

/// The streamed pass, checking the magnitudes of every batch when `magnitudes` (a
/// [`Diagnoser`] checks its own).
fn stream_pass<E: From<DiagnoseError> + Send>(
    path: &Path,
    magnitudes: bool,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<(), E> + Send,
) -> Result<Option<Streamed>, E> {
    let cfg = read_config(path)?;
    // Each batch's checks, then `on_batch`.
    let mut first = 0u64;
    let checked = move |fs: f64, currents: [&[f64]; 3], volts: Option<[&[f64]; 3]>| {
        if first == 0 {
            crate::check_analysis_rate(&path.display().to_string(), fs)?;
        }
        if magnitudes {
            crate::check_magnitudes(first, currents, volts).map_err(|e| analysing(path, e))?;
        }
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
    let outcome = outcome.map_err(|source| read_error(path, source))?;
    check_steady_rate(path, &outcome.warnings)?;
    crate::check_analysis_rate(&path.display().to_string(), outcome.sample_rate_hz)?;
    worked?;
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

/// What a streaming pass gives [`stream_pass`]: the reader's outcome, whether the rate was
/// undeclared, and the outcome of the batches' work.
type Pass<E> = (Result<StreamOutcome, LogError>, bool, Result<(), E>);

/// [`stream_pass`] on this thread.
fn stream_inline<E>(
    path: &Path,
    cfg: &ValidReadConfig,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<(), E>,
) -> Pass<E> {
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

/// [`stream_pass`] with `on_batch` on a worker thread.
fn stream_threaded<E: From<DiagnoseError> + Send>(
    path: &Path,
    cfg: &ValidReadConfig,
    mut on_batch: impl FnMut(f64, [&[f64]; 3], Option<[&[f64]; 3]>) -> Result<(), E> + Send,
) -> Pass<E> {
    /// Batches in flight between the reader and the worker thread.
    const QUEUE: usize = 2;
    /// One batch's currents and, when the log has them, voltages.
    type Buffers = ([Vec<f64>; 3], Option<[Vec<f64>; 3]>);
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<(f64, Buffers)>(QUEUE);
        // The worker hands each batch's buffers back for the reader to refill.
        let (back, spare) = std::sync::mpsc::channel::<Buffers>();
        let worker = scope.spawn(move || -> Result<(), E> {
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
        let worked = worker
            .join()
            .unwrap_or_else(|_| Err(DiagnoseError::WorkerPanicked.into()));
        (outcome, undeclared, worked)
    })
}

/// The settings `diagnose_file` runs a [`Diagnoser`] with: `cfg`, its windows extracted in
/// parallel.
fn file_config(cfg: DiagnoserConfig) -> DiagnoserConfig {
    // One file's windows are extracted in parallel (the reader runs on a thread of its own
    // when there are cores for both). On one core too: the extraction then runs on the one
    // pool thread, whose allocator arena keeps the windows' buffers between windows, where
    // the main thread's trims and regrows its heap per window (measured: 7 % slower).
    DiagnoserConfig {
        parallel: true,
        ..cfg
    }
}

/// Diagnoses the MCAP log at `path` with `model` and the default settings: streamed when it
/// declares its sample rate (our files do), so that memory does not grow with the length of
/// the log; read whole otherwise. The phase voltages go to the diagnoser when the log has
/// them.
///
/// # Errors
/// The refusals of the module page, and a [`Diagnoser`]'s errors (a model that needs the
/// phase voltages on a log without them, features that cannot be computed at the log's rate).
///
/// ```no_run
/// use motordiag_diagnose::{diagnose_file, DiagnosisModel};
///
/// let v = diagnose_file("motor.mcap", &DiagnosisModel::builtin())?;
/// println!("{}: {}", v.path, v.verdict.sentence);
/// # Ok::<(), motordiag_diagnose::DiagnoseError>(())
/// ```
pub fn diagnose_file(
    path: impl AsRef<Path>,
    model: &DiagnosisModel,
) -> Result<FileVerdict, DiagnoseError> {
    diagnose_file_with(path, model, DiagnoserConfig::default())
}

/// [`diagnose_file`] with explicit settings (`cfg.parallel` is set: a file's windows are
/// extracted on rayon's pool). Refuses a config out of range before reading the file.
pub fn diagnose_file_with(
    path: impl AsRef<Path>,
    model: &DiagnosisModel,
    cfg: DiagnoserConfig,
) -> Result<FileVerdict, DiagnoseError> {
    let path = path.as_ref();
    let cfg = file_config(cfg);
    cfg.check()?;
    let name = path.display().to_string();
    let mut diag: Option<Diagnoser> = None;
    let streamed = stream_pass(path, false, |fs, [a, b, c], volts| {
        let d = match &mut diag {
            Some(d) => d,
            None => {
                diag.insert(Diagnoser::with_config(model, fs, cfg).map_err(|e| analysing(path, e))?)
            }
        };
        match volts {
            Some(v) => d.push_with_voltages([a, b, c], v),
            None => d.push(a, b, c),
        }
        .map_err(|e| analysing(path, e))?;
        Ok::<(), DiagnoseError>(())
    })?;
    let Some(s) = streamed else {
        let read = read_log(path)?;
        return diagnose_read(&read, &name, model, cfg);
    };
    let diag = match diag {
        Some(d) => d,
        // No sample at all: the empty log's verdict.
        None => Diagnoser::with_config(model, s.sample_rate_hz, cfg).map_err(|e| {
            DiagnoseError::Diagnosing {
                name: name.clone(),
                source: Box::new(e),
            }
        })?,
    };
    Ok(FileVerdict {
        path: name,
        verdict: diag.finish(),
    })
}

/// Diagnoses a log already read whole (with its voltages when it has them); `name` names it
/// in the verdict. The caller has applied the file's refusals ([`check_log`]).
fn diagnose_read(
    read: &ReadOutcome,
    name: &str,
    model: &DiagnosisModel,
    cfg: DiagnoserConfig,
) -> Result<FileVerdict, DiagnoseError> {
    let log = &read.log;
    let mut d = Diagnoser::with_config(model, log.sample_rate_hz, cfg).map_err(|e| {
        DiagnoseError::Diagnosing {
            name: name.to_string(),
            source: Box::new(e),
        }
    })?;
    let currents = [&log.ia[..], &log.ib[..], &log.ic[..]];
    match &read.voltages {
        Some([va, vb, vc]) => d.push_with_voltages(currents, [va, vb, vc])?,
        None => d.push(&log.ia, &log.ib, &log.ic)?,
    };
    Ok(FileVerdict {
        path: name.to_string(),
        verdict: d.finish(),
    })
}

/// Diagnoses the MCAP file in `bytes` as [`diagnose_file`] diagnoses a file: the same reader
/// checks, the same refusals, the same verdict; `name` names it in the verdict and the
/// errors. No file is involved, so that a fuzzer and tests can drive it with any bytes.
pub fn diagnose_bytes(
    bytes: &[u8],
    name: &str,
    model: &DiagnosisModel,
) -> Result<FileVerdict, DiagnoseError> {
    let path = Path::new(name);
    let cfg = read_config(path)?;
    let read = motordiag_log::read_currents_seekable(Cursor::new(bytes), &cfg)
        .map_err(|source| read_error(path, source))?;
    check_log(path, &read)?;
    diagnose_read(&read, name, model, file_config(DiagnoserConfig::default()))
}
