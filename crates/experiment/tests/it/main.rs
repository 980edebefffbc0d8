//! Tests of motordiag-experiment: conditions and labels, manifests, logs streamed through the
//! diagnosis and the features.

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

/// The verdict of `log` pushed whole into a diagnoser (the windows extracted in parallel, as
/// `diagnose_file` does), named `name`: the reference a streamed diagnosis must equal.
pub fn whole(
    model: &motordiag_diagnose::DiagnosisModel,
    log: &motordiag_log::CurrentLog,
    name: &str,
) -> motordiag_diagnose::FileVerdict {
    let cfg = motordiag_diagnose::DiagnoserConfig {
        parallel: true,
        ..Default::default()
    };
    let mut d = motordiag_diagnose::Diagnoser::with_config(model, log.sample_rate_hz, cfg).unwrap();
    d.push(&log.ia, &log.ib, &log.ic).unwrap();
    motordiag_diagnose::FileVerdict {
        path: name.to_string(),
        verdict: d.finish(),
    }
}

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
