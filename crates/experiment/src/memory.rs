//! The diagnosis of a log held in memory: the path `diagnose` takes for a file (the reader,
//! its checks, the refusals of [`crate::checks`], the diagnoser), without a file, so that a
//! fuzzer and tests can drive it with any bytes.

use std::io::Cursor;
use std::path::Path;

use motordiag_diagnose::DiagnosisModel;
use motordiag_log::ReadConfig;

use crate::error::{Context, Result};
use crate::stream::{diagnose_log, FileVerdict};

/// Diagnoses the MCAP file in `bytes` as [`diagnose_file`](crate::diagnose_file) diagnoses
/// a file: the same reader checks, the same refusals (a rate out of range, one that changes
/// or contradicts its declaration, currents too large), the same verdict; `name` names it in
/// the verdict and the errors.
///
/// # Errors
/// Whatever the reader finds wrong with the bytes, and the refusals above.
pub fn diagnose_bytes(model: &DiagnosisModel, bytes: &[u8], name: &str) -> Result<FileVerdict> {
    let cfg = ReadConfig::default().check()?;
    let read = motordiag_log::read_currents_seekable(Cursor::new(bytes), &cfg)
        .context_with(|| format!("reading currents from {name}"))?;
    crate::checks::whole_log(Path::new(name), &read)?;
    diagnose_log(model, &read.log, name)
}
