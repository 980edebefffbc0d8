//! Standard output that fails like a tool should: a closed pipe ends the program quietly
//! (`main`), any other failure (a full disk) is an `error:`; never a panic, as `print!`'s.

use std::io::Write;

/// A write to standard output that failed (its cause the I/O error; `main` exits quietly on
/// a closed pipe).
#[derive(Debug, thiserror::Error)]
#[error("writing to standard output")]
pub struct StdoutError(#[source] pub std::io::Error);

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
