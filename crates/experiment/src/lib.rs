//! The experiments of motordiag as a library: what the `simulate`, `dataset`, `train`,
//! `evaluate` and `diagnose` commands compute, without their command line.
//!
//! - [`Condition`]: one operating condition of the twin, its class label and the MCAP
//!   Metadata records that keep the label with the log.
//! - [`Manifest`]: the list of logs of a dataset (`manifest.csv`), with labels, groups and
//!   conditions.
//! - [`generate`]: a grid of labelled twin runs ([`DatasetConfig`]) written as logs plus the
//!   manifest.
//! - [`manifest_windows`], [`build_dataset`], [`train`]: logs → feature windows → dataset →
//!   [`motordiag_diagnose::DiagnosisModel`].
//! - [`evaluate`]: Table 1 of a run ([`EvaluateConfig`]), confusion matrices and the
//!   detectability map, on grouped splits.
//! - [`file_windows`]: one log streamed through the feature extraction, so that memory does
//!   not grow with its length (the diagnosis of a file is
//!   [`motordiag_diagnose::diagnose_file`], with the same refusals).
//!
//! Long loops report through a [`Progress`] (a progress bar lives in the caller);
//! [`NoProgress`] ignores it. The results are data: their terminal text (Table 1, the
//! verdicts, the demo's account) is the binary's (`crates/cli/text.rs`).

mod condition;
mod dataset;
mod demo;
mod error;
mod evaluate;
mod head;
mod manifest;
mod pipeline;
mod simwrite;

pub use condition::{
    software_record, voltage_noise_pct, write_sim_csv, Condition, Installation, LoadSpec,
    MotorSpec, Noise, CONDITION_RECORD, DEFAULT_VOLTAGE_NOISE_PCT, MOTOR_RECORD, SOFTWARE_RECORD,
};
pub use dataset::{
    check_kept_log, generate, plan, unbalance_angle_deg, write_run, DatasetConfig, Planned,
    Summary, DEFAULT_SAMPLE_RATE_HZ, VOLTAGE_COLUMN,
};
pub use demo::{run_demo, DemoStage, DemoStep};
pub use error::{ExperimentError, ManifestError, Result};
pub use evaluate::{
    detection_defined, evaluate, Cell, Detectability, EvaluateConfig, Evaluation, Row, Split,
};
pub use head::{read_head, LogHead};
pub use manifest::{Entry, Manifest, CONDITION_COLUMNS};
pub use pipeline::{
    build_dataset, classifier_config, feature_set_name, feature_spec, file_windows, log_circuit,
    log_windows, log_windows_with_voltages, manifest_windows, manifest_windows_rates,
    manifest_windows_voltages, model_meta, motor_circuit, too_short, train, LogFeatures, RowOrigin,
    TrainConfig, FEATURE_SETS,
};
pub use simwrite::{
    simulate_to_files, simulate_to_files_with, AddToPiece, McapTarget, SIM_CHUNK_SAMPLES,
};

/// Hears of the progress of a long loop (over runs or logs); called from worker threads.
pub trait Progress: Sync {
    /// A loop of `total` steps, named `what`, begins.
    fn start(&self, what: &str, total: u64) {
        let _ = (what, total);
    }
    /// One step is done.
    fn inc(&self) {}
    /// The loop is over (also after an error).
    fn finish(&self) {}
}

/// A [`Progress`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}
