//! A twin run written as it is simulated: piece by piece into its MCAP log and its CSV, so
//! that memory stays at one piece whatever the duration (`simulate --duration-s 3600`).

use std::io::Write;
use std::path::Path;

use motordiag_log::{Compression, CurrentWriter, Layout, WriterConfig};
use motordiag_output::AtomicFile;
use motordiag_twin::SimOutput;

use crate::condition::{write_sim_csv_header, write_sim_csv_rows, Condition};
use crate::error::Result;
use crate::ExperimentError;

/// Output samples per piece of a run written with [`simulate_to_files`] (≈ 0.8 MB of samples
/// and outputs, about the samples of one 1 MiB chunk of per-sample records): small enough
/// that little writing is left once the twin has made the last piece.
pub const SIM_CHUNK_SAMPLES: usize = 1 << 14;

/// Where [`simulate_to_files`] writes an MCAP log.
#[derive(Debug, Clone, Copy)]
pub struct McapTarget<'a> {
    /// The file.
    pub path: &'a Path,
    /// Message layout.
    pub layout: Layout,
    /// Chunk compression.
    pub compression: Compression,
}

/// Simulates `condition` and writes its samples, piece by piece as
/// [`Simulation::chunks`](motordiag_twin::Simulation::chunks) makes them, to an MCAP log
/// (the bytes [`Condition::write_mcap`] writes for the whole run) and/or a CSV (the bytes of
/// [`write_sim_csv`](crate::write_sim_csv)); each output appears only when complete.
/// Returns the number of samples.
///
/// The twin runs on a thread of its own, a piece or two ahead of the writing, and the MCAP
/// writer compresses its chunks on a third
/// ([`WriterConfig::background_compression`]): on two cores the run costs about the slower
/// of simulating and writing instead of their sum, with the same bytes (docs/design.md §8,
/// "Writing").
///
/// # Errors
/// The twin's (an invalid condition, a run that diverges), a layout that cannot hold the
/// voltages, or a failed write (naming the file).
pub fn simulate_to_files(
    condition: &Condition,
    mcap: Option<McapTarget<'_>>,
    csv: Option<&Path>,
) -> Result<u64> {
    simulate_to_files_with(condition, mcap, csv, None)
}

/// What [`simulate_to_files_with`] adds to each piece of a run before writing it: called with
/// the index of the piece's first sample in the run and the piece (a calibrated motor's
/// recorded interference, replayed in its phase to the fundamental).
pub type AddToPiece<'a> = &'a mut dyn FnMut(usize, &mut SimOutput) -> Result<()>;

/// [`simulate_to_files`] with `add` applied to each piece of the run as it is made.
///
/// # Errors
/// Those of [`simulate_to_files`], and those of `add`.
pub fn simulate_to_files_with(
    condition: &Condition,
    mcap: Option<McapTarget<'_>>,
    csv: Option<&Path>,
    mut add: Option<AddToPiece<'_>>,
) -> Result<u64> {
    if let Some(t) = &mcap {
        condition.check_layout(t.layout)?;
    }
    let named = mcap.map(|t| t.path).or(csv).unwrap_or(Path::new("-"));
    let twin_error = |source| ExperimentError::Simulate {
        path: named.to_path_buf(),
        source,
    };
    let cfg = condition.sim_config()?;
    let sim = motordiag_twin::Simulation::new(&cfg).map_err(twin_error)?;
    let voltages = cfg.record_voltages;
    let (samples, log, table) = std::thread::scope(|scope| -> Result<_> {
        // Two pieces in the queue: the twin runs ahead while the writer catches up, and
        // memory stays at a few pieces.
        let (pieces, arrived) = std::sync::mpsc::sync_channel(2);
        // Written pieces go back to the twin, which fills them again: a fixed set of
        // buffers, no fresh memory per piece on either thread.
        let (spent, returned) = std::sync::mpsc::channel::<SimOutput>();
        scope.spawn(move || {
            let mut chunks = sim.chunks(SIM_CHUNK_SAMPLES);
            loop {
                if let Ok(out) = returned.try_recv() {
                    chunks.recycle(out);
                }
                let Some(piece) = chunks.next() else { break };
                let failed = piece.is_err();
                // A writer that failed has hung up: stop simulating.
                if pieces.send(piece).is_err() || failed {
                    break;
                }
            }
        });
        // The outputs open while the twin makes its first piece (an error here hangs up on
        // the twin, which then stops).
        let mut log = match mcap {
            Some(t) => Some(open_mcap(condition, t, voltages)?),
            None => None,
        };
        let mut table = match csv {
            Some(path) => {
                let mut file =
                    AtomicFile::create(path).map_err(|source| ExperimentError::Create {
                        path: path.to_path_buf(),
                        source,
                    })?;
                let mut w = std::io::BufWriter::with_capacity(1 << 20, file.file().try_clone()?);
                write_sim_csv_header(voltages, &mut w)?;
                Some((path, file, w))
            }
            None => None,
        };
        let mut start_s = None;
        let mut samples = 0u64;
        for piece in arrived {
            let mut piece = piece.map_err(twin_error)?;
            if let Some(add) = add.as_mut() {
                add(piece.first_index, &mut piece.output)?;
            }
            let out = &piece.output;
            let t0 = *start_s.get_or_insert(out.start_time_s);
            if let Some(((path, _), writer)) = &mut log {
                push_samples(writer, out, 0..out.len()).map_err(write_currents(path))?;
            }
            if let Some((path, _, w)) = &mut table {
                // Sample times as the whole run's SimOutput::time_s gives them.
                let time_s = |k: usize| t0 + (piece.first_index + k) as f64 / out.sample_rate_hz;
                write_sim_csv_rows(out, time_s, w).map_err(write_csv(path))?;
            }
            samples += out.len() as u64;
            // The twin may have finished: then the piece is simply dropped.
            let _ = spent.send(piece.output);
        }
        Ok((samples, log, table))
    })?;
    // Both files written to the end before either is put in place: a write that fails
    // (a full disk) leaves neither of the pair behind, as the temporary files are removed.
    let table = match table {
        Some((path, mut file, w)) => {
            w.into_inner()
                .map_err(|e| write_csv(path)(e.into_error()))?;
            file.file().flush().map_err(write_csv(path))?;
            Some((path, file))
        }
        None => None,
    };
    let log = match log {
        Some((target, writer)) => Some(finish_mcap(target, writer)?),
        None => None,
    };
    if let Some((path, file)) = table {
        file.commit().map_err(|source| ExperimentError::Commit {
            path: path.to_path_buf(),
            source,
        })?;
    }
    if let Some(file) = log {
        file.commit()?;
    }
    Ok(samples)
}

type McapWriter = CurrentWriter<std::io::BufWriter<std::fs::File>>;

// The MCAP writing of a condition's run lives here, beside the streamed writing it shares,
// so that `condition` does not reach into this module (which builds on `condition`).
impl Condition {
    /// Writes the currents (and the voltages, when the run recorded them) of a run of this
    /// condition to an MCAP log at `path` (atomically), with the condition, motor and software
    /// Metadata records.
    pub fn write_mcap(
        &self,
        out: SimOutput,
        path: &Path,
        layout: Layout,
        compression: Compression,
    ) -> Result<()> {
        let voltages = !out.va.is_empty();
        if voltages && layout != Layout::Cdr {
            return Err(ExperimentError::VoltagesNeedCdr { layout });
        }
        let target = McapTarget {
            path,
            layout,
            compression,
        };
        write_run_mcap(self, &out, target)
    }
}

/// Writes a whole run already in memory to the MCAP log `t` in pieces of
/// [`SIM_CHUNK_SAMPLES`], the bytes [`simulate_to_files`] writes for it
/// ([`Condition::write_mcap`]).
pub(crate) fn write_run_mcap(
    condition: &Condition,
    out: &SimOutput,
    t: McapTarget<'_>,
) -> Result<()> {
    let voltages = !out.va.is_empty();
    let ((path, file), mut writer) = open_mcap(condition, t, voltages)?;
    for start in (0..out.len()).step_by(SIM_CHUNK_SAMPLES) {
        push_samples(
            &mut writer,
            out,
            start..(start + SIM_CHUNK_SAMPLES).min(out.len()),
        )
        .map_err(write_currents(path))?;
    }
    finish_mcap((path, file), writer)?.commit()?;
    Ok(())
}

/// [`ExperimentError::WriteCurrents`] of the MCAP log at `path`.
fn write_currents(path: &Path) -> impl Fn(motordiag_log::LogError) -> ExperimentError + '_ {
    move |source| ExperimentError::WriteCurrents {
        path: path.to_path_buf(),
        source,
    }
}

/// [`ExperimentError::Write`] of the CSV at `path`.
fn write_csv(path: &Path) -> impl Fn(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Appends samples `r` of `out`, with their voltages when the run recorded them.
fn push_samples(
    w: &mut McapWriter,
    out: &SimOutput,
    r: std::ops::Range<usize>,
) -> std::result::Result<(), motordiag_log::LogError> {
    if out.va.is_empty() {
        return w.push(&out.ia[r.clone()], &out.ib[r.clone()], &out.ic[r]);
    }
    w.push_with_voltages(
        &out.ia[r.clone()],
        &out.ib[r.clone()],
        &out.ic[r.clone()],
        &out.va[r.clone()],
        &out.vb[r.clone()],
        &out.vc[r],
    )
}

/// Opens the MCAP output: its writer on a temporary file, the condition's metadata written.
fn open_mcap<'a>(
    condition: &Condition,
    t: McapTarget<'a>,
    voltages: bool,
) -> Result<((&'a Path, AtomicFile), McapWriter)> {
    let context = write_currents(t.path);
    let cfg = WriterConfig {
        layout: t.layout,
        compression: t.compression,
        voltages,
        // The chunks compress while the twin (or the caller) makes the next samples.
        background_compression: true,
        ..WriterConfig::default()
    };
    let mut file = AtomicFile::create(t.path)?;
    let sink = std::io::BufWriter::new(file.file().try_clone()?);
    let mut w = CurrentWriter::new(sink, &cfg, condition.sample_rate_hz, 0).map_err(&context)?;
    for record in &condition.metadata()? {
        w.write_metadata(record).map_err(&context)?;
    }
    Ok(((t.path, file), w))
}

/// Writes the MCAP file to its end (summary, footer, the last buffered bytes); the caller
/// puts it in place.
fn finish_mcap((path, file): (&Path, AtomicFile), writer: McapWriter) -> Result<AtomicFile> {
    let context = write_currents(path);
    let (sink, _) = writer.finish().map_err(&context)?;
    // The last buffered bytes: the system's error, as the writer's own are.
    sink.into_inner().map_err(|e| {
        context(motordiag_log::LogError::Io {
            action: "writing the MCAP file",
            source: e.into_error(),
        })
    })?;
    Ok(file)
}
