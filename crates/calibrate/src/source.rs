//! Where a healthy log's samples come from: held in memory ([`HealthyLog`]), read from an
//! MCAP file piece by piece ([`LogFile`]), or anything else that can hand its samples over
//! in order ([`LogSource`]), so that a calibration never needs a whole log in memory
//! (`docs/design.md` §10).

use std::path::{Path, PathBuf};

use crate::fit::HealthyLog;

/// What a [`LogSource`]'s reader may fail with (its own error, kept as the source of
/// [`crate::CalibrateError::Read`]).
pub type SourceError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// The sink a [`LogSource`] hands its samples to: the sample rate (Hz) and the next samples
/// of phases a, b and c (equal lengths, any length).
pub type Sink<'a> = dyn FnMut(f64, [&[f64]; 3]) + Send + 'a;

/// A healthy log that can be read from its first sample to its last, as often as asked:
/// [`crate::calibrate`] reads each log once to measure it, window by window, and
/// [`crate::calibrate_with_holdout`] once more to diagnose it when it is left out. Neither
/// holds more of a log than a window and what its profile keeps.
///
/// ```
/// use motordiag_calibrate::{LogSource, Sink, SourceError};
///
/// /// A log of 1 kHz samples generated on the fly, one 100-sample piece at a time.
/// struct Generated;
///
/// impl LogSource for Generated {
///     fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
///         let phase = |k: f64, i: usize| {
///             (std::f64::consts::TAU * (50.0 * i as f64 / 1000.0 - k / 3.0)).cos()
///         };
///         for piece in 0..30 {
///             let idx = piece * 100..(piece + 1) * 100;
///             let [a, b, c]: [Vec<f64>; 3] =
///                 [0.0, 1.0, 2.0].map(|k| idx.clone().map(|i| phase(k, i)).collect());
///             sink(1000.0, [&a, &b, &c]);
///         }
///         Ok(1000.0)
///     }
/// }
///
/// let mut samples = 0;
/// let rate = Generated.read(&mut |_, [a, _, _]| samples += a.len())?;
/// assert_eq!((rate, samples), (1000.0, 3000));
/// # Ok::<(), SourceError>(())
/// ```
pub trait LogSource: Sync {
    /// Hands the log's samples to `sink` in order, in pieces of any length, and returns its
    /// sample rate (Hz; also for a log without samples). Each call reads the log from its
    /// first sample.
    ///
    /// # Errors
    /// Whatever keeps the log from being read (a file that does not open or parse, a record
    /// with a gap): the calibration stops there with [`crate::CalibrateError::Read`].
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError>;
}

/// A log in memory is handed over in one piece.
impl LogSource for HealthyLog<'_> {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        sink(self.sample_rate_hz, self.phases);
        Ok(self.sample_rate_hz)
    }
}

/// A healthy MCAP log on disk, read as `motordiag diagnose` reads one
/// ([`motordiag_diagnose::file::stream_batches`]): piece by piece when it declares its sample rate
/// (memory does not grow with its length), whole otherwise, with the same refusals (the
/// reader's findings, a rate outside [`motordiag_diagnose::ANALYSIS_RATE_HZ`] or not steady,
/// currents too large to analyse).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogFile {
    path: PathBuf,
}

impl LogFile {
    /// The log at `path` (opened at each read).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        LogFile { path: path.into() }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl LogSource for LogFile {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        let streamed = motordiag_diagnose::file::stream_batches(&self.path, |fs, phases| {
            sink(fs, phases);
            Ok::<(), motordiag_diagnose::DiagnoseError>(())
        })?;
        if let Some(s) = streamed {
            return Ok(s.sample_rate_hz);
        }
        // No declared rate: known only from all the timestamps.
        let read = motordiag_diagnose::read_log(&self.path)?;
        let l = &read.log;
        sink(l.sample_rate_hz, [&l.ia, &l.ib, &l.ic]);
        Ok(l.sample_rate_hz)
    }
}
