//! Standard output that fails like a tool should: a closed pipe ends the program quietly
//! (`main`), any other failure (a full disk) is an `error:`; never a panic, as `print!`'s.

use std::io::Write;

/// A write to standard output that failed; `main` exits quietly on a closed pipe.
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

impl StdoutError {
    /// Whether the reader went away (a closed pipe).
    pub fn is_closed_pipe(&self) -> bool {
        self.0.kind() == std::io::ErrorKind::BrokenPipe
    }
}

/// Writes formatted text to standard output and flushes it.
pub fn write_fmt(args: std::fmt::Arguments<'_>) -> Result<(), StdoutError> {
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    lock.write_fmt(args).map_err(StdoutError)?;
    lock.flush().map_err(StdoutError)
}

/// `print!` returning an error instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write_fmt(format_args!($($arg)*))
    };
}

/// `println!` returning an error instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::write_fmt(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {out, outln};
