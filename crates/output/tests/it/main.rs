//! Integration tests of motordiag-output.

#[cfg(unix)]
mod output;

#[path = "../../../../tests/support/environment.rs"]
mod environment;
pub use environment::missing_environment;
