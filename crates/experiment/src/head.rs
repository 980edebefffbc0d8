//! The head of a log: its first samples and everything the reader found over the whole file,
//! in one streamed pass, so that a report of a log of hours holds one window, not the log.

use std::path::Path;

use motordiag_log::{CurrentLog, ReadConfig, ReadOutcome};

use crate::error::Result;
use crate::ExperimentError;

/// The first samples of a log (see [`read_head`]) and the length of the whole log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHead {
    /// The reader's outcome with `log`, `time_ns` and `voltages` cut to the head; the
    /// metadata, topic, layout, message count, timing and warnings are those of the whole
    /// file.
    pub read: ReadOutcome,
    /// Samples per phase in the whole log.
    pub total_samples: u64,
}

impl LogHead {
    /// Duration of the whole log, s.
    pub fn total_duration_s(&self) -> f64 {
        self.total_samples as f64 / self.read.log.sample_rate_hz
    }
}

/// Reads the first `head(sample_rate_hz)` samples of the log at `path` (currents, their
/// times and the voltages when it has them), passing over the rest with the reader's checks
/// (NaN, gaps, a second channel, rate changes) as [`motordiag_diagnose::read_log`] does, but keeping
/// only the head: memory is the head plus one chunk, whatever the length of the log. A log
/// that does not declare its rate is read whole and then cut (its rate is known only from
/// all its timestamps).
pub fn read_head(path: &Path, head: impl Fn(f64) -> Result<usize>) -> Result<LogHead> {
    let cfg = ReadConfig::default().check()?;
    let mut keep: Option<usize> = None;
    let mut log = CurrentLog::default();
    let mut time_ns = Vec::new();
    let mut volts: Option<[Vec<f64>; 3]> = None;
    let mut failed: Option<ExperimentError> = None;
    let mut undeclared = false;
    let outcome = motordiag_log::stream_currents_file(path, &cfg, |batch| {
        let Some(fs) = batch.declared_rate_hz else {
            undeclared = true;
            return Err(motordiag_log::LogError::sink(
                "the sample rate is not declared",
            ));
        };
        let want = match keep {
            Some(k) => k,
            None => match motordiag_diagnose::check_analysis_rate(&path.display().to_string(), fs)
                .map_err(crate::ExperimentError::from)
                .and_then(|()| head(fs))
            {
                Ok(k) => *keep.insert(k),
                Err(e) => {
                    failed = Some(e);
                    return Err(motordiag_log::LogError::sink("the head length"));
                }
            },
        };
        let have = log.ia.len();
        if have < want {
            let take = (want - have).min(batch.ia.len());
            log.ia.extend_from_slice(&batch.ia[..take]);
            log.ib.extend_from_slice(&batch.ib[..take]);
            log.ic.extend_from_slice(&batch.ic[..take]);
            time_ns.extend_from_slice(&batch.time_ns[..take.min(batch.time_ns.len())]);
            if let Some(v) = batch.voltages {
                let dst = volts.get_or_insert_with(Default::default);
                for (d, s) in dst.iter_mut().zip(v) {
                    d.extend_from_slice(&s[..take]);
                }
            }
        }
        Ok(())
    });
    if let Some(e) = failed {
        return Err(e);
    }
    if undeclared {
        let mut read = motordiag_diagnose::read_log(path)?;
        let total_samples = read.log.len() as u64;
        let n = head(read.log.sample_rate_hz)?.min(read.log.len());
        let l = &mut read.log;
        for p in [&mut l.ia, &mut l.ib, &mut l.ic] {
            p.truncate(n);
        }
        read.time_ns.truncate(n);
        if let Some(v) = read.voltages.as_mut() {
            for p in v {
                p.truncate(n);
            }
        }
        return Ok(LogHead {
            read,
            total_samples,
        });
    }
    let outcome = outcome.map_err(|source| ExperimentError::ReadCurrents {
        path: path.to_path_buf(),
        source,
    })?;
    motordiag_diagnose::file::check_steady_rate(path, &outcome.warnings)?;
    motordiag_diagnose::check_analysis_rate(&path.display().to_string(), outcome.sample_rate_hz)?;
    motordiag_diagnose::check_magnitudes(
        0,
        [&log.ia, &log.ib, &log.ic],
        volts.as_ref().map(|[a, b, c]| [a.as_slice(), b, c]),
    )
    .map_err(|e| ExperimentError::Analyse {
        path: path.to_path_buf(),
        source: Box::new(ExperimentError::Diagnose(e)),
    })?;
    log.sample_rate_hz = outcome.sample_rate_hz;
    log.start_time_ns = outcome.start_time_ns;
    log.metadata = outcome.metadata;
    Ok(LogHead {
        read: ReadOutcome {
            log,
            time_ns,
            topic: outcome.topic,
            layout: outcome.layout,
            message_count: outcome.message_count,
            timing: outcome.timing,
            warnings: outcome.warnings,
            voltages: volts,
        },
        total_samples: outcome.samples,
    })
}
