//! # motordiag-diagnose: stator inter-turn fault diagnosis as a library
//!
//! Composes `motordiag-features` (Park's vector, the supply-frequency estimate, AMI and the
//! physics features of each window) and `motordiag-classify` (the trained classifier) into a
//! diagnosis that a service can embed: a monitoring daemon that receives current samples
//! from a DAQ or a socket pushes them into a [`Diagnoser`] in chunks of any size and gets a
//! [`WindowVerdict`] as each analysis window completes, a rolling verdict over the last
//! windows, and a [`LogVerdict`] over everything pushed.
//!
//! - [`DiagnosisModel`]: a model file, typed and checked on loading (feature set and window,
//!   the supply range and sample rates it was trained on, classes with a [`ClassLabel`],
//!   feature names equal to those its feature set produces). [`DiagnosisModel::builtin`] is
//!   the model trained on the paper's twin (`models/README.md`).
//! - [`Verdict`]: healthy, a fault with its class (severity and phase where the class states
//!   them), or cannot tell with a typed [`CannotTell`] reason. A window is "cannot tell" when
//!   it cannot be read (a non-finite sample, a gap, a dead motor), when its supply frequency
//!   lies outside the model's training range or on the edge of the searched range, when the
//!   log's sample rate lies outside the training logs' rates, or when the currents are too
//!   distorted for the fit.
//! - [`DiagnoserConfig`]: every threshold (the supply margin, the sample-rate tolerance, the
//!   distortion gate, a fault-probability threshold, the log rule [`AggregateRule`]: a log is
//!   flagged faulty when a sustained run of fault windows appears, so a fault switched in
//!   partway through a recording is found with its onset, or when fault windows are the
//!   majority), checked before a diagnoser runs on it.
//! - [`file`](mod@file) (cargo feature `mcap`, on by default): a file in, a verdict out.
//!   [`diagnose_file`] reads an MCAP log streamed, with the refusals `motordiag diagnose`
//!   gives (a rate out of range, one that changes or contradicts its declaration, samples too
//!   large to analyse); the [`Diagnoser`] itself refuses the last two kinds whatever the
//!   samples come from. Without the feature the crate builds no log reader (and no C code).
//!
//! The JSON of [`WindowVerdict`] and [`LogVerdict`] (serde) is what `motordiag diagnose
//! --json` prints.
//!
//! ## Example
//!
//! ```
//! use motordiag_diagnose::{DiagnosisModel, Diagnoser, Verdict};
//!
//! // 3 s of a balanced 47 Hz supply's currents at 10 kHz, 1 % negative sequence, and the
//! // sensor's noise (uniform, 0.3 % RMS, from a seeded generator: a sensor always leaves some).
//! let fs = 10_000.0;
//! let w = 2.0 * std::f64::consts::PI * 47.0 / fs;
//! let mut state = 7u64;
//! let mut noise = move || {
//!     state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.03
//! };
//! let mut phase = |k: f64| -> Vec<f64> {
//!     let third = 2.0 * std::f64::consts::PI / 3.0;
//!     (0..30_000).map(|i| {
//!         let t = w * i as f64;
//!         3.0 * (t - k * third).sin() + 0.03 * (t + k * third + 0.3).sin() + noise()
//!     }).collect()
//! };
//! let (ia, ib, ic) = (phase(0.0), phase(1.0), phase(2.0));
//!
//! let model = DiagnosisModel::builtin();              // or DiagnosisModel::from_path(p)?
//! let mut diag = Diagnoser::new(&model, fs)?;         // sample rate in Hz
//! let mut windows = Vec::new();
//! for chunk in (0..ia.len()).collect::<Vec<_>>().chunks(4321) {
//!     let (a, b) = (chunk[0], chunk[chunk.len() - 1] + 1);
//!     for v in diag.push(&ia[a..b], &ib[a..b], &ic[a..b])? {
//!         windows.push(v);                            // a WindowVerdict per window
//!     }
//! }
//! assert_eq!(windows.len(), 3);
//! let verdict = diag.finish();                        // LogVerdict over everything pushed
//! assert_eq!(verdict.windows, 3);
//! assert!(!matches!(verdict.verdict, Verdict::CannotTell { .. }));
//! # Ok::<(), motordiag_diagnose::DiagnoseError>(())
//! ```

pub mod channels;
mod checks;
mod diagnoser;
mod error;
#[cfg(feature = "mcap")]
pub mod file;
mod label;
mod model;
mod motor;
mod verdict;

pub use checks::{
    check_analysis_rate, check_magnitudes, ANALYSIS_RATE_HZ, MAX_CURRENT_A, MAX_VOLTAGE_V,
};
pub use diagnoser::{window_residual_rel, Diagnoser, DiagnoserConfig};
pub use error::DiagnoseError;
#[cfg(feature = "mcap")]
pub use file::{diagnose_bytes, diagnose_file, diagnose_file_with, read_log, FileVerdict};
pub use label::{ClassLabel, Phase};
pub use model::{
    DiagnosisModel, FeatureSpec, ModelMeta, MotorDecision, BUILTIN_MODEL_JSON,
    DEFAULT_SUPPLY_RANGE_HZ, MAX_WINDOW_S, MAX_WINDOW_SAMPLES,
};
pub use motor::{Baseline, FeatureStats, MotorRecord};
pub use verdict::{AggregateRule, CannotTell, LogVerdict, Verdict, WindowVerdict};

/// The types of the crates below that this crate's API names, so that one dependency is
/// enough: the classifier inside a model ([`Model`]), the feature configuration and the
/// features of a window, the motor circuit of the voltage features, a mean with its standard
/// error (in a [`LogVerdict`]), and the number formatting of the messages.
pub use motordiag_classify::{ClassifyError, Model};
pub use motordiag_features::{
    readable, FeatureConfig, FeatureError, FeatureSet, MeanSe, NegativeSequenceCircuit,
    WindowFeatures,
};
/// The log reader's types that [`file`](mod@file) names: what a log read whole holds, the reader's
/// error and its warnings.
#[cfg(feature = "mcap")]
pub use motordiag_log::{CurrentLog, LogError, ReadOutcome, Warning};

/// The README's Rust snippets, compiled and run as doctests so that they stay true (its
/// command lines are fenced `sh`, its other blocks `text`: rustdoc skips those).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send<T: Send>() {}

    #[test]
    fn the_diagnoser_is_send_and_the_builtin_model_loads() {
        assert_send::<Diagnoser<'static>>();
        assert_send::<DiagnosisModel>();
        let m = DiagnosisModel::builtin();
        assert_eq!(m.source(), "(built-in)");
        assert!(m.classes()[m.healthy_class()].is_healthy());
        assert_eq!(m.feature_names(), m.features().feature_names().as_slice());
    }
}
