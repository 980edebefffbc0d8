//! The error type of the crate.

use motordiag_classify::ClassifyError;
use motordiag_features::FeatureError;

/// Everything that can go wrong when loading a model or diagnosing.
///
/// A window that cannot be read is not an error: it becomes a verdict that says "cannot
/// tell" and why ([`crate::CannotTell`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DiagnoseError {
    /// The model file is not JSON, or not a model this version reads.
    #[error("the model {source_name} is not a motordiag model file")]
    ModelFile {
        /// Where the model came from (a path, or "(built-in)").
        source_name: String,
        /// What the model-file reader found.
        #[source]
        source: ClassifyError,
    },
    /// The model's metadata (its feature configuration) does not parse.
    #[error(
        "the model {source_name}: its feature configuration is not one this motordiag understands"
    )]
    ModelMeta {
        /// Where the model came from.
        source_name: String,
        /// What the parser found.
        #[source]
        source: serde_json::Error,
    },
    /// The model parses but a field is wrong.
    #[error("the model {source_name}: field `{field}` {reason}")]
    BadModel {
        /// Where the model came from.
        source_name: String,
        /// The offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The model file holds a key that nothing reads (a misspelt field name).
    #[error("the model {source_name}: unknown key `{key}`; correct or remove it")]
    UnknownKey {
        /// Where the model came from.
        source_name: String,
        /// The key, as a dotted path (`model.classifier.foo`; array positions as numbers).
        key: String,
    },
    /// Reading a model file failed.
    #[error("reading the model {path}")]
    ReadModel {
        /// The path as given.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A class label is not one of the known forms.
    #[error("class label {label:?}: {reason}")]
    BadLabel {
        /// The label as given.
        label: String,
        /// The accepted forms.
        reason: &'static str,
    },
    /// The features cannot be set up for this log (sample rate, window).
    #[error("setting up feature extraction at {sample_rate_hz} Hz sample rate")]
    Setup {
        /// The log's sample rate.
        sample_rate_hz: f64,
        /// What the feature extractor found.
        #[source]
        source: FeatureError,
    },
    /// A window of the model holds more samples at this rate than a window may
    /// ([`crate::MAX_WINDOW_SAMPLES`]).
    #[error("a window of the model {source_name} holds {samples} samples at {} Hz, more than the {max} a window may hold; is the sample rate right?", shown(.sample_rate_hz))]
    WindowTooLong {
        /// Where the model came from.
        source_name: String,
        /// Samples per window at this rate.
        samples: usize,
        /// The rate (Hz).
        sample_rate_hz: f64,
        /// The most a window may hold.
        max: usize,
    },
    /// The sample rate lies outside [`crate::ANALYSIS_RATE_HZ`].
    #[error("{}", rate_message(.what.as_deref(), *.sample_rate_hz))]
    RateOutOfRange {
        /// Where the rate came from (a flag, a file), when it came from one; `None` for the
        /// rate given to a [`crate::Diagnoser`].
        what: Option<String>,
        /// The rate given (Hz).
        sample_rate_hz: f64,
    },
    /// A sample too large to analyse ([`crate::MAX_CURRENT_A`], [`crate::MAX_VOLTAGE_V`]):
    /// its squares and sums would overflow.
    #[error("{signal} sample {sample} is {value:e} {unit}: too large to analyse (at most {limit:e} {unit}); check the units of the log")]
    TooLarge {
        /// The signal (`ia` ... `vc`).
        signal: &'static str,
        /// Index of the sample in the stream.
        sample: u64,
        /// Its value.
        value: f64,
        /// The largest magnitude analysed.
        limit: f64,
        /// `A` or `V`.
        unit: &'static str,
    },
    /// A [`crate::DiagnoserConfig`] field out of its range ([`crate::DiagnoserConfig::check`]).
    #[error("DiagnoserConfig.{field} is {value}; it must be {expected}")]
    BadConfig {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// Reading a log file failed (the reader's finding: NaN, a gap, a bad message...).
    #[cfg(feature = "mcap")]
    #[error("reading currents from {}", path.display())]
    ReadLog {
        /// The log.
        path: std::path::PathBuf,
        /// What the reader found.
        #[source]
        source: motordiag_log::LogError,
    },
    /// The sample rate changes within the log: every frequency computed from it at one rate
    /// would be wrong over part of it.
    #[error("{}: not analysed: the sample rate changes within the file (the timestamps give {first_hz:.3} Hz at first, {then_hz:.3} Hz from sample {at_index} on); split the log where its rate changes", path.display())]
    RateChanges {
        /// The log.
        path: std::path::PathBuf,
        /// The rate of its first stretch (Hz).
        first_hz: f64,
        /// The first sample of the stretch at another rate.
        at_index: u64,
        /// That stretch's rate (Hz).
        then_hz: f64,
    },
    /// The log's declared sample rate is not the one its timestamps give.
    #[error("{}: not analysed: it declares a sample rate of {declared_hz} Hz but its timestamps give {measured_hz:.3} Hz; fix the declared rate (`import --sample-rate-hz`)", path.display())]
    DeclaredRateDisagrees {
        /// The log.
        path: std::path::PathBuf,
        /// The declared rate (Hz).
        declared_hz: f64,
        /// The rate of its timestamps (Hz).
        measured_hz: f64,
    },
    /// The samples of a log could not be analysed (`source` says why).
    #[error("analysing {}", path.display())]
    Analysing {
        /// The log.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: Box<DiagnoseError>,
    },
    /// A diagnoser could not be set up for a log (`source` says why).
    #[error("diagnosing {name}")]
    Diagnosing {
        /// The log, as named in its verdict.
        name: String,
        /// Why.
        #[source]
        source: Box<DiagnoseError>,
    },
    /// The thread that analysed a log's batches panicked (a bug).
    #[error("the worker thread panicked")]
    WorkerPanicked,
    /// The model uses the voltage features and the samples came without phase voltages.
    #[error("the model {source_name} uses the voltage features; this log has no phase voltages (va, vb, vc): record them beside the currents, or use a current-only model")]
    NoVoltages {
        /// Where the model came from.
        source_name: String,
    },
    /// The three phases pushed differ in length.
    #[error("pushing samples")]
    Push(#[source] FeatureError),
    /// The classifier failed on a feature vector (a bug or a corrupt model).
    #[error("classifying a window")]
    Classify(#[source] ClassifyError),
}

/// The message of [`DiagnoseError::RateOutOfRange`]: of a file or a flag, with its name; of
/// the rate given to a diagnoser, on its own.
fn rate_message(what: Option<&str>, sample_rate_hz: f64) -> String {
    let rate = motordiag_features::readable(sample_rate_hz);
    match what {
        Some(w) => {
            format!(
                "{w}: sample rate {rate} Hz; motordiag takes 100 Hz to 1 MHz (resample the log)"
            )
        }
        None => format!(
            "sample rate {rate} Hz: motordiag analyses 100 Hz to 1 MHz (resample the samples)"
        ),
    }
}

/// [`motordiag_features::readable`] of a field, in the messages above.
fn shown(x: &f64) -> String {
    motordiag_features::readable(*x)
}
