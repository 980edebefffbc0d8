//! The one error type of the crate.

use motordiag_classify::ClassifyError;
use motordiag_diagnose::DiagnoseError;
use motordiag_features::{FeatureError, WindowIssue};
use motordiag_log::LogError;
use motordiag_twin::TwinError;

/// What went wrong in an experiment. A library error is carried as it is
/// (`transparent`: its message and its source); [`ExperimentError::Context`] says what was
/// being done (which file, which run) and has the cause as its `source()`.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Bad input: a manifest, a load or motor specification, a configuration value.
    #[error("{0}")]
    Invalid(String),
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
    /// Reading or writing CSV (the manifest).
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// Encoding JSON (metadata).
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// What was being done when `source` happened.
    #[error("{context}")]
    Context {
        /// What was being done.
        context: String,
        /// Why it failed.
        #[source]
        source: Box<ExperimentError>,
    },
}

/// Results of this crate.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;

/// `with_context` for results whose error converts into [`ExperimentError`] (and for
/// options: `None` becomes [`ExperimentError::Invalid`]).
pub trait Context<T> {
    /// Wraps the error with what was being done.
    fn context_with<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T>;
    /// Wraps the error with a fixed description.
    fn context(self, context: &str) -> Result<T>;
}

impl<T, E: Into<ExperimentError>> Context<T> for std::result::Result<T, E> {
    fn context_with<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| ExperimentError::Context {
            context: f().into(),
            source: Box::new(e.into()),
        })
    }
    fn context(self, context: &str) -> Result<T> {
        self.context_with(|| context)
    }
}

/// An [`ExperimentError::Invalid`] from format arguments, returned early.
macro_rules! invalid {
    ($($arg:tt)*) => {
        return Err($crate::ExperimentError::Invalid(format!($($arg)*)))
    };
}
pub(crate) use invalid;

impl<T> Context<T> for Option<T> {
    fn context_with<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.ok_or_else(|| ExperimentError::Invalid(f().into()))
    }
    fn context(self, context: &str) -> Result<T> {
        self.context_with(|| context)
    }
}
