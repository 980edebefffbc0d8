//! Output files appear whole or not at all, and never replace an input: every command writes
//! through here, that is through `motordiag-output`.
//!
//! A command that writes files calls [`check_distinct`] with all its inputs and outputs
//! before creating any output; `main` alone calls
//! [`install_cleanup_on_signal`](motordiag_output::install_cleanup_on_signal), once, so that
//! Ctrl-C leaves no temporary file behind (see [`AtomicFile`] for devices, FIFOs, `-` and
//! symbolic links). The errors name the path as given.

/// Refuses an output that is one of the inputs, or two outputs that are one file (device and
/// inode, after following links; `-` skipped); opens an output ([`AtomicFile::create`]);
/// writes a whole output from memory through a temporary file renamed into place only when
/// complete ([`write_atomic`]).
pub use motordiag_output::{check_distinct, write_atomic, AtomicFile};
