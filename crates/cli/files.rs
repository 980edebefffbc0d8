//! Output files appear whole or not at all, and never replace an input: every command writes
//! through here.
//!
//! A command that writes files calls [`check_distinct`] with all its inputs and outputs
//! before creating any output, and `main` calls [`install_cleanup_on_signal`] once, so that
//! Ctrl-C leaves no temporary file behind (see [`AtomicFile`] for devices, FIFOs, `-` and
//! symbolic links).

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use motordiag_log::AtomicFile;

/// Writes `bytes` to `path` through a temporary file in the same folder, renamed into place
/// only when complete (see [`AtomicFile`]); on error no output is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file = create(path)?;
    file.file()
        .write_all(bytes)
        .with_context(|| format!("writing {}", path.display()))?;
    file.commit()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Opens an output (see [`AtomicFile::create`]); the error names `path` as given once.
pub fn create(path: &Path) -> Result<AtomicFile> {
    AtomicFile::create(path).map_err(|e| match e {
        // These already name the path or its folder.
        motordiag_log::LogError::OutputFolderMissing { .. }
        | motordiag_log::LogError::OutputIsFolder { .. }
        | motordiag_log::LogError::LinkLoop { .. } => anyhow::Error::new(e),
        other => anyhow::Error::new(other).context(format!("creating {}", path.display())),
    })
}

/// Refuses an output that is one of the inputs, or two outputs that are one file (device and
/// inode, after following links; `-` skipped); removes unfinished outputs' temporary files on
/// SIGINT/SIGTERM.
pub use motordiag_log::{check_distinct, install_cleanup_on_signal};
