//! The crate's error type.

use std::path::{Path, PathBuf};

/// What can go wrong while checking, creating or writing an output (or checking an input).
///
/// Every variant about a file names it as it was given (a symbolic link's resolved target
/// where the failure happened there), so callers need not add the path again.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// An operating-system call on a file failed (the system's reason is the `source()`).
    #[error("{action} {}", path.display())]
    Io {
        /// What was being done, worded to be followed by the path, e.g. "writing".
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Standard output could not be opened for writing (`-` as an output).
    #[error("opening standard output")]
    Stdout {
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The signal handler or its thread could not be installed.
    #[error("installing the cleanup of temporary files on SIGINT/SIGTERM")]
    Signals {
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An output is the same file as an input: writing it would destroy the input.
    #[error("the output {} is the same file as the input {}; write to another path", output.display(), input.display())]
    OutputIsInput {
        /// The input, as given.
        input: PathBuf,
        /// The output, as given.
        output: PathBuf,
    },
    /// Two outputs are the same file: one would overwrite the other.
    #[error("the outputs {} and {} are the same file; give each output its own path", first.display(), second.display())]
    SameOutputTwice {
        /// The first output, as given.
        first: PathBuf,
        /// The second output, as given.
        second: PathBuf,
    },
    /// The folder an output goes into is missing (or is not a folder).
    #[error("the folder {} {reason}; create it or write elsewhere", folder.display())]
    OutputFolderMissing {
        /// The folder, as given in the output path.
        folder: PathBuf,
        /// `does not exist` or `is not a folder`.
        reason: &'static str,
    },
    /// The output path is a folder.
    #[error("the output {} is a folder; give a file name", path.display())]
    OutputIsFolder {
        /// The output, as given.
        path: PathBuf,
    },
    /// Symbolic links loop (or nest deeper than 40).
    #[error("the output {} is a loop of symbolic links", path.display())]
    LinkLoop {
        /// The output, as given.
        path: PathBuf,
    },
    /// A temporary folder to create exists already (only a folder this process made is ever
    /// removed, so another is not taken over).
    #[error("the temporary folder {} exists already; remove it", path.display())]
    TempFolderExists {
        /// The folder, as given.
        path: PathBuf,
    },
    /// An input that is not a regular file (a FIFO, a device, a folder, a socket): the
    /// readers need a file they can read from its start more than once, or seek in.
    #[error("{} is {kind}, not a regular file; give the file itself", path.display())]
    InputNotFile {
        /// The input, as given.
        path: PathBuf,
        /// What it is instead ("a FIFO", "a folder", ...).
        kind: &'static str,
    },
}

impl OutputError {
    pub(crate) fn io(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }
}
