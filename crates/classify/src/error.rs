//! The crate's one error type.

use thiserror::Error;

/// Everything that can go wrong in `motordiag-classify`.
///
/// Messages say what happened and what to try; fields carry the numbers.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ClassifyError {
    /// A dataset (or a training subset) has no samples.
    #[error("the dataset has no samples: supply at least one feature vector per class")]
    EmptyDataset,
    /// Two per-sample or per-feature lists differ in length.
    #[error("{what}: expected {expected} entries, found {found}")]
    LengthMismatch {
        /// Which list is wrong (for example `"labels"`).
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// A feature row has the wrong number of values.
    #[error("feature row {row} has {found} values but the dataset has {expected} features")]
    RaggedRow {
        /// Index of the row.
        row: usize,
        /// Number of features of the dataset.
        expected: usize,
        /// Number of values in this row.
        found: usize,
    },
    /// A feature value is NaN or infinite.
    #[error(
        "feature {column} of sample {row} is not finite ({value}): check the feature extraction"
    )]
    NonFinite {
        /// Sample index.
        row: usize,
        /// Feature index.
        column: usize,
        /// The offending value.
        value: f64,
    },
    /// Fewer than two classes.
    #[error("{found} class(es) given, at least 2 are needed to classify")]
    TooFewClasses {
        /// Number of classes found.
        found: usize,
    },
    /// A label does not index into the class names.
    #[error("label {label} of sample {row} is out of range: there are {n_classes} class names")]
    LabelOutOfRange {
        /// Sample index.
        row: usize,
        /// The label.
        label: usize,
        /// Number of class names.
        n_classes: usize,
    },
    /// A hyper-parameter is out of its domain; caught before any fitting starts.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name (for example `"svm.c"`).
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// Not enough distinct groups for the requested folds.
    #[error("{groups} distinct group(s) cannot fill {folds} folds: use fewer folds or more runs")]
    TooFewGroups {
        /// Distinct groups available.
        groups: usize,
        /// Folds requested.
        folds: usize,
    },
    /// A split leaves the training or test side empty.
    #[error("split {fold}: the {side} side is empty; check the group key and held-out values")]
    EmptySplitSide {
        /// Fold index.
        fold: usize,
        /// `"train"` or `"test"`.
        side: &'static str,
    },
    /// A fold of the SVM's inner grid-search cross-validation (whole groups held out) leaves
    /// fewer than two classes to train on: some class has all its rows in one group.
    #[error("the SVM's (C, γ) search holds out whole groups of logs in turn, and its fold {fold} leaves {found} class(es) to train on ({groups} groups in all): give every class logs in at least two groups (more seeds or conditions)")]
    InnerFoldTooFewClasses {
        /// Fold index (from 0).
        fold: usize,
        /// Classes on its training side.
        found: usize,
        /// Groups in the training data.
        groups: usize,
    },
    /// Training data of a fold hold fewer than two classes.
    #[error("the training data hold {found} class(es); at least 2 are needed")]
    TooFewTrainingClasses {
        /// Classes present.
        found: usize,
    },
    /// A feature vector of the wrong length was given to a trained model.
    #[error("the model expects {expected} features per window but got {found}: the feature configuration differs from the one the model was trained with")]
    FeatureLength {
        /// Length the model was trained on.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A feature vector given for prediction has a NaN or infinite value.
    #[error("feature {column} of the input is not finite ({value})")]
    NonFiniteInput {
        /// Feature index.
        column: usize,
        /// The offending value.
        value: f64,
    },
    /// An unknown classifier name.
    #[error("unknown classifier {name:?}: choose one of svm, nn, knn, lda, tree")]
    UnknownClassifier {
        /// The name given.
        name: String,
    },
    /// linfa-trees failed (the cause is the source).
    #[error("decision tree training failed")]
    Tree(#[from] linfa::Error),
    /// The neural network's optimiser failed (the cause is the source).
    #[error("neural-network training failed")]
    Network {
        /// What the optimiser (argmin's L-BFGS) reported.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The pooled covariance of the linear discriminant is not positive definite.
    #[error("the pooled covariance is singular at shrinkage {shrinkage}: raise lda.shrinkage (in (0, 1])")]
    SingularCovariance {
        /// Shrinkage used.
        shrinkage: f64,
    },
    /// Detection rate asked for without healthy or without faulty samples.
    #[error("detection rate needs both healthy and faulty samples (healthy: {healthy}, faulty: {faulty})")]
    DetectionNeedsBoth {
        /// Healthy samples.
        healthy: usize,
        /// Faulty samples.
        faulty: usize,
    },
    /// A model file is not valid JSON or does not match the schema.
    #[error("the model file is corrupted or not a motordiag model")]
    ModelJson(#[from] serde_json::Error),
    /// A model file of another format version.
    #[error("model file format version {found} is not supported (this build reads version {supported}): retrain the model with this version of motordiag")]
    UnsupportedModelVersion {
        /// Version in the file.
        found: u64,
        /// Version this build reads.
        supported: u64,
    },
    /// A model file parses but its parts do not fit together.
    #[error("the model file is corrupted: {reason}")]
    CorruptModel {
        /// What is inconsistent.
        reason: String,
    },
    /// Reading or writing a model stream failed.
    #[error("model I/O failed")]
    Io(#[from] std::io::Error),
}

/// Shorthand for results of this crate.
pub type Result<T, E = ClassifyError> = std::result::Result<T, E>;
