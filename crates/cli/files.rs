//! Output files appear whole or not at all: every command writes through here.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use motordiag_log::AtomicFile;

/// Writes `bytes` to `path` through a temporary file in the same folder, renamed into place
/// only when complete (see [`AtomicFile`]); on error no output is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file =
        AtomicFile::create(path).with_context(|| format!("creating {}", path.display()))?;
    file.file()
        .write_all(bytes)
        .with_context(|| format!("writing {}", path.display()))?;
    file.commit()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
