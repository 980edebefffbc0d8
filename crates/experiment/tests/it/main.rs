//! Tests of motordiag-experiment: conditions and labels, manifests, the streamed diagnosis.

#![allow(clippy::unwrap_used)]

mod condition;
mod errors;
mod fuzz_diagnose;
mod manifest;
mod rates;
mod resume;
mod simwrite;
mod stream;
mod voltage;
mod voltages;

/// An error and its sources, `: `-separated (as the CLI prints them).
pub fn chain(err: &dyn std::error::Error) -> String {
    let mut s = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

#[path = "../../../../tests/support/environment.rs"]
mod environment;
pub use environment::missing_environment;
