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
    /// The log's sample rate does not suit the model.
    #[error("{0}")]
    SampleRate(String),
    /// The sample rate lies outside [`crate::ANALYSIS_RATE_HZ`].
    #[error("sample rate {} Hz: motordiag analyses 100 Hz to 1 MHz (resample the samples)", shown(.sample_rate_hz))]
    RateOutOfRange {
        /// The rate given (Hz).
        sample_rate_hz: f64,
    },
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

/// [`motordiag_features::readable`] of a field, in the messages above.
fn shown(x: &f64) -> String {
    motordiag_features::readable(*x)
}
