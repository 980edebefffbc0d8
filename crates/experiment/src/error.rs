//! The one error type of the crate.
//!
//! Each cause has its own variant with the values that tell it apart (mcap's
//! `BadChunkCrc { saved, calculated }`), its library cause kept as the `source()`; the
//! messages say what happened and what to try, the path last. A library error with nothing
//! to add is carried as it is (`transparent`).

use std::path::PathBuf;

use motordiag_classify::{ClassifierKind, ClassifyError};
use motordiag_diagnose::DiagnoseError;
use motordiag_features::{FeatureError, WindowIssue};
use motordiag_log::{Layout, LogError};
use motordiag_twin::TwinError;

use crate::condition::MotorSpec;
use crate::evaluate::Split;

/// What went wrong in an experiment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    // --- A motor, a load, a condition (`Condition`, `MotorSpec`, `LoadSpec`) ---
    /// A motor that is neither a preset nor a regular parameter file of at most 1 MiB.
    #[error("the motor {path} is not a motor parameter file (a preset: {}, or a .toml/.json file of at most 1 MiB)", MotorSpec::PRESETS.join(", "))]
    NotMotorFile {
        /// The motor as given.
        path: String,
    },
    /// A motor parameter file that cannot be read.
    #[error("reading motor parameters (give a preset: {} or a .toml/.json file) from {path}", MotorSpec::PRESETS.join(", "))]
    ReadMotor {
        /// The file as given.
        path: String,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A motor parameter file that does not parse or holds parameters out of range.
    #[error("parsing motor parameters from {path}")]
    ParseMotor {
        /// The file as given.
        path: String,
        /// What the twin's parser found.
        #[source]
        source: TwinError,
    },
    /// A load that is not `fan`, `fan:K` or `const:T`.
    #[error("load {given:?}: write fan, fan:K (N·m·s/rad) or const:T (N·m)")]
    LoadSyntax {
        /// The load as given.
        given: String,
    },
    /// A load whose value is not a number.
    #[error("load {given:?}: {value:?} is not a number")]
    LoadNumber {
        /// The load as given.
        given: String,
        /// Its value.
        value: String,
        /// Why it does not parse.
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A load whose value is negative or not finite.
    #[error("load {given:?}: the value must be finite and >= 0")]
    LoadValue {
        /// The load as given.
        given: String,
    },
    /// A load of an unknown kind.
    #[error("load {given:?}: unknown kind {kind:?}; use fan, fan:K or const:T")]
    LoadKind {
        /// The load as given.
        given: String,
        /// The kind before the `:`.
        kind: String,
    },
    /// The motor parameters of a condition are out of range.
    #[error("checking the motor parameters")]
    MotorCheck(#[source] TwinError),
    /// The equivalent circuit has no operating point at this supply and load.
    #[error("solving the operating point at {supply_hz} Hz")]
    OperatingPoint {
        /// The supply frequency (Hz).
        supply_hz: f64,
        /// What the twin found.
        #[source]
        source: TwinError,
    },
    /// A current noise outside 0 to 100 % of the peak current.
    #[error("noise {pct:e} % of the peak current: give 0 to 100 (--noise-pct)")]
    NoisePct {
        /// The noise given (%).
        pct: f64,
    },
    /// A current noise in amperes that is negative or not finite.
    #[error("noise {std_a:e} A: give a finite, non-negative standard deviation (--noise-std-a)")]
    NoiseStd {
        /// The standard deviation given (A).
        std_a: f64,
    },
    /// A voltage noise outside 0 to 100 % of the peak voltage.
    #[error("voltage noise {pct:e} % of the peak voltage: give 0 to 100 (--voltage-noise-pct)")]
    VoltageNoisePct {
        /// The noise given (%).
        pct: f64,
    },
    /// A run that records voltages, to be written in a layout that holds currents only.
    #[error("the {layout} layout holds currents only: the voltages (--with-voltages) need --encoding cdr")]
    VoltagesNeedCdr {
        /// The layout asked for.
        layout: Layout,
    },

    // --- The grid of a dataset (`plan`, `generate`, `check_kept_log`) ---
    /// A seed count outside 1 to 10 000.
    #[error(
        "--seeds {seeds} : give 1 to {} seeds per condition",
        crate::dataset::MAX_SEEDS
    )]
    Seeds {
        /// The count given.
        seeds: u64,
    },
    /// A supply frequency outside (0, 1000] Hz.
    #[error("--supply-hz {hz}: supply frequencies must be above 0 and at most 1000 Hz")]
    SupplyHz {
        /// The frequency given (Hz).
        hz: f64,
    },
    /// A grid without supply frequencies or without fault fractions.
    #[error("give at least one supply frequency and one fault fraction")]
    EmptyGrid,
    /// A grid without sample rates.
    #[error("--sample-rate-hz: give at least one sample rate")]
    NoSampleRate,
    /// A grid without loads.
    #[error("--loads: give at least one load (fan, fan:K or const:T)")]
    NoLoads,
    /// An empty entry in the list of loads.
    #[error("--loads {given:?}: an empty load; write fan, fan:K or const:T")]
    EmptyLoad {
        /// The entry as given.
        given: String,
    },
    /// A first seed so large that the grid's last seed would not be a `u64`.
    #[error(
        "--seed-offset {offset}: the last seed of the grid would pass {} (give a smaller offset)",
        u64::MAX
    )]
    SeedOffset {
        /// The offset given.
        offset: u64,
    },
    /// The twin run of a log failed.
    #[error("simulating {}", path.display())]
    Simulate {
        /// The log it was for.
        path: PathBuf,
        /// What the twin found.
        #[source]
        source: TwinError,
    },
    /// A log kept from an earlier run carries another condition's Metadata record.
    #[error("its `{record}` metadata is not the requested one")]
    KeptRecord {
        /// The record (`condition` or `motor`).
        record: &'static str,
    },
    /// A log kept from an earlier run holds another length or rate.
    #[error("it holds {samples} samples at {rate_hz} Hz, not {want_samples} at {want_rate_hz} Hz")]
    KeptLength {
        /// Samples per phase in the log.
        samples: usize,
        /// Its rate (Hz).
        rate_hz: f64,
        /// The samples the condition makes.
        want_samples: f64,
        /// The condition's rate (Hz).
        want_rate_hz: f64,
    },
    /// The output folder cannot be created.
    #[error("creating the output folder {}", path.display())]
    CreateFolder {
        /// The folder.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },

    // --- Manifests ---
    /// A manifest that cannot be read.
    #[error("reading the manifest {}", path.display())]
    ReadManifest {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A manifest that does not parse.
    #[error("parsing the manifest {}", path.display())]
    ParseManifest {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        #[source]
        source: ManifestError,
    },
    /// A manifest in memory that is not a valid one (see [`ManifestError`]).
    #[error(transparent)]
    Manifest(#[from] ManifestError),

    // --- Evaluation ---
    /// The training or the test side of a train/test split is empty.
    #[error("the training or the test manifest yields no windows")]
    EmptySplit,
    /// The detectability map without healthy logs.
    #[error("no healthy class: the detectability map needs healthy logs")]
    NoHealthyClass,
    /// An evaluation without classifiers or without feature sets.
    #[error("give at least one classifier and one feature set")]
    NothingToEvaluate,
    /// A classifier could not be evaluated on a split.
    #[error("evaluating {classifier} on split {split} with {features} features")]
    Evaluate {
        /// The classifier.
        classifier: ClassifierKind,
        /// The split.
        split: Split,
        /// The feature set's name.
        features: &'static str,
        /// What the evaluation found.
        #[source]
        source: ClassifyError,
    },

    // --- Reading logs, writing outputs ---
    /// The currents of a log cannot be read.
    #[error("reading currents from {}", path.display())]
    ReadCurrents {
        /// The log.
        path: PathBuf,
        /// What the reader found.
        #[source]
        source: LogError,
    },
    /// A log's samples fail a check of the analysis (rate, magnitudes).
    #[error("analysing {}", path.display())]
    Analyse {
        /// The log.
        path: PathBuf,
        /// What the check found.
        #[source]
        source: Box<ExperimentError>,
    },
    /// The twin refused its configuration or a run diverged.
    #[error("running the motor twin")]
    RunTwin(#[source] TwinError),
    /// An output cannot be created (see [`motordiag_output::AtomicFile::create`]).
    #[error("creating {}", path.display())]
    Create {
        /// The output as given.
        path: PathBuf,
        /// What the output layer found.
        #[source]
        source: motordiag_output::OutputError,
    },
    /// Writing the bytes of an output failed.
    #[error("writing {}", path.display())]
    Write {
        /// The output as given.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A complete output could not be put in place (synced and renamed, or flushed).
    #[error("writing {}", path.display())]
    Commit {
        /// The output as given.
        path: PathBuf,
        /// What the output layer found.
        #[source]
        source: motordiag_output::OutputError,
    },
    /// Writing an MCAP log of currents failed.
    #[error("writing currents to {}", path.display())]
    WriteCurrents {
        /// The log.
        path: PathBuf,
        /// What the writer found.
        #[source]
        source: LogError,
    },

    // --- Library errors carried as they are ---
    /// From the log reader or writer.
    #[error(transparent)]
    Log(#[from] LogError),
    /// Creating or writing an output file (the message names it).
    #[error(transparent)]
    Output(#[from] motordiag_output::OutputError),
    /// From the motor twin.
    #[error(transparent)]
    Twin(#[from] TwinError),
    /// From feature extraction.
    #[error(transparent)]
    Features(#[from] FeatureError),
    /// A window of a stream that could not be analysed.
    #[error(transparent)]
    Window(#[from] WindowIssue),
    /// A number that does not parse.
    #[error(transparent)]
    Number(#[from] std::num::ParseFloatError),
    /// From a classifier or the evaluation.
    #[error(transparent)]
    Classify(#[from] ClassifyError),
    /// From the diagnosis library.
    #[error(transparent)]
    Diagnose(#[from] DiagnoseError),
    /// Reading or writing a file.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// Reading or writing CSV.
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// Encoding JSON (metadata).
    #[error(transparent)]
    Json(#[from] serde_json::Error),

    // --- Refusals of the feature pipeline ---
    /// A log without the `motor` Metadata record the voltage features need.
    #[error("{} has no `{record}` Metadata record: the voltage features need the motor's equivalent circuit (logs written by simulate or dataset carry it)", path.display())]
    NoMotorRecord {
        /// The log.
        path: PathBuf,
        /// The record's name.
        record: &'static str,
    },
    /// A log without phase voltages given to the voltage features.
    #[error("{} has no phase voltages: the voltage features need va, vb, vc beside the currents (dataset --with-voltages)", path.display())]
    NoVoltages {
        /// The log.
        path: PathBuf,
    },
    /// A feature window that is not a positive length up to the longest analysed.
    #[error("--window-s must be a positive number of seconds, at most {max_s}, not {window_s}")]
    WindowLength {
        /// The length given (s).
        window_s: f64,
        /// The longest window analysed (s).
        max_s: f64,
    },
    /// A log shorter than one feature window.
    #[error("the log holds {samples} samples ({:.3} s), shorter than one feature window of {window_len} samples ({:.3} s); give a shorter --window-s", *samples as f64 / sample_rate_hz, *window_len as f64 / sample_rate_hz)]
    TooShort {
        /// Samples per phase in the log.
        samples: u64,
        /// Its sample rate (Hz).
        sample_rate_hz: f64,
        /// Samples of one window.
        window_len: usize,
    },
    /// A manifest that lists no logs where a model needs at least one.
    #[error("the manifest {} lists no logs", path.display())]
    NoLogsListed {
        /// The manifest.
        path: PathBuf,
    },
    /// Voltage logs of two motors (or loads) given to one voltage model.
    #[error("{} and {} were recorded on different motors (or loads): a voltage model carries one motor's circuit; train one model per motor", first.display(), other.display())]
    DifferentMotors {
        /// The first log.
        first: PathBuf,
        /// A log of another motor.
        other: PathBuf,
    },
    /// A manifest entry whose label is not among the dataset's classes (an internal
    /// inconsistency, reported rather than panicking).
    #[error("the label `{label}` is missing from the class list")]
    LabelMissing {
        /// The label.
        label: String,
    },
    // --- Steps of the feature pipeline, each naming its log where it has one ---
    /// The feature extractor refuses a sample rate (a window too short for it, a supply
    /// range it cannot resolve).
    #[error("setting up feature extraction at {sample_rate_hz} Hz sample rate")]
    Extractor {
        /// The log's sample rate (Hz).
        sample_rate_hz: f64,
        /// What the feature crate found.
        #[source]
        source: FeatureError,
    },
    /// A log's `motor` Metadata record does not hold the twin's motor parameters.
    #[error("reading the motor parameters of {}", path.display())]
    LogMotorParams {
        /// The log.
        path: PathBuf,
        /// Why the record does not parse as parameters.
        #[source]
        source: serde_json::Error,
    },
    /// The `load` of a log's `condition` Metadata record is not a load.
    #[error("reading the load of {}", path.display())]
    LogLoad {
        /// The log.
        path: PathBuf,
        /// Why it is not a load (a [`LoadSpec`](crate::LoadSpec) refusal).
        #[source]
        source: Box<ExperimentError>,
    },
    /// The motor of a log's Metadata records is out of the twin's range.
    #[error("the motor of {}", path.display())]
    LogMotor {
        /// The log.
        path: PathBuf,
        /// What the twin's check found.
        #[source]
        source: TwinError,
    },
    /// The feature windows of a log could not be extracted (an extractor refusal, a failed
    /// window, a log shorter than one window).
    #[error("extracting features of {}", path.display())]
    ExtractFeatures {
        /// The log.
        path: PathBuf,
        /// Why.
        #[source]
        source: Box<ExperimentError>,
    },
    /// A window of a streamed log could not be analysed (the log is named by the
    /// [`Analyse`](ExperimentError::Analyse) around it).
    #[error("window at sample {start_sample}")]
    WindowAt {
        /// Its first sample, counted from the log's first.
        start_sample: u64,
        /// What the window's analysis found.
        #[source]
        source: WindowIssue,
    },
    /// The classifier's dataset could not be assembled from the windows.
    #[error("assembling the feature dataset")]
    Dataset(#[source] ClassifyError),
    /// The classifier could not be trained.
    #[error("training the classifier")]
    Train(#[source] ClassifyError),
    /// The trained classifier and its metadata do not make a model.
    #[error("checking the trained model")]
    CheckModel(#[source] DiagnoseError),
}

/// Why a manifest is not a valid one ([`Manifest::parse`](crate::Manifest::parse),
/// [`Manifest::to_csv`](crate::Manifest::to_csv)). Rows count the file's lines from 1, the
/// header being row 1.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ManifestError {
    /// The header row does not parse.
    #[error("reading the header row")]
    Header(#[source] csv::Error),
    /// A required column is missing.
    #[error("no `{column}` column (need path,label[,group,...])")]
    MissingColumn {
        /// `path` or `label`.
        column: &'static str,
    },
    /// A row does not parse.
    #[error("row {row}")]
    Row {
        /// The row.
        row: usize,
        /// What the CSV reader found.
        #[source]
        source: csv::Error,
    },
    /// A row with an empty path or label.
    #[error("row {row}: empty path or label")]
    EmptyCell {
        /// The row.
        row: usize,
    },
    /// No row at all.
    #[error("the manifest lists no logs")]
    NoLogs,
    /// The manifest could not be written as CSV.
    #[error("writing the manifest as CSV")]
    Write(#[source] csv::Error),
}

/// Results of this crate.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;
