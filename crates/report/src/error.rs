//! The crate's error type: each cause its own variant, naming what was being drawn, computed
//! or written (and the file where there is one), its library cause kept as the `source()`,
//! reported once; a library error with nothing to add is carried as it is (`transparent`).

use std::path::PathBuf;

use motordiag_diagnose::DiagnoseError;
use motordiag_experiment::ExperimentError;
use motordiag_features::FeatureError;
use motordiag_output::OutputError;
use motordiag_twin::TwinError;

/// What went wrong while building, rendering or writing a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    // --- The data of a figure ---
    /// Two sequences that must pair up element by element differ in length.
    #[error("{what}: sequences of different lengths ({expected} and {found}); pass one value per sample in each")]
    LengthMismatch {
        /// What was being drawn.
        what: &'static str,
        /// Length of the first sequence (time, `I_d`, lags, class names...).
        expected: usize,
        /// Length of the sequence that does not match it.
        found: usize,
    },
    /// Too few points to draw or to fit.
    #[error("{what}: {found} points, at least {needed} needed; pass a longer excerpt")]
    TooFewPoints {
        /// What was being drawn.
        what: &'static str,
        /// Minimum number of points.
        needed: usize,
        /// Number of points given.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error(
        "{what}: value {index} is NaN or infinite; check the log for gaps or a failed estimate"
    )]
    NonFinite {
        /// What was being drawn.
        what: &'static str,
        /// Index of the first bad sample.
        index: usize,
    },
    /// Times or lags that should increase go backwards.
    #[error("{what}: value {index} is smaller than the one before it; pass times and lags in increasing order")]
    NotIncreasing {
        /// What was being drawn.
        what: &'static str,
        /// Index of the first value smaller than the one before it.
        index: usize,
    },
    /// The locus has no area (all points on a line or at one point): no ellipse to fit.
    #[error("{what}: the points lie on a line or at one point, so there is no ellipse; check that all three phase currents were read")]
    DegenerateLocus {
        /// What was being drawn.
        what: &'static str,
    },
    /// A row of a matrix (confusion counts, heat-map values) has the wrong length.
    #[error("{what}: row {row} has {found} values but there are {expected} column labels; give every row one value per column")]
    RaggedRow {
        /// What was being drawn.
        what: &'static str,
        /// Index of the row.
        row: usize,
        /// Expected row length (number of column labels).
        expected: usize,
        /// Actual row length.
        found: usize,
    },
    /// The plotting library failed to draw (should not happen with an in-memory SVG).
    #[error("{what}: drawing failed: {message}")]
    Draw {
        /// What was being drawn.
        what: &'static str,
        /// The library's message.
        message: String,
    },

    // --- The figure folder ---
    /// A figure file name is not a plain `[A-Za-z0-9_-]+` stem.
    #[error(
        "figure name {name:?} is not a plain file stem; use letters, digits, '_' and '-' only"
    )]
    BadFileName {
        /// The name given.
        name: String,
    },
    /// Two figures to write have the same file name.
    #[error("two figures are named {name:?}; give each figure its own name")]
    DuplicateFileName {
        /// The name given twice.
        name: String,
    },
    /// A figure would replace a file in the figure folder that motordiag did not write (one
    /// without [`FIGURE_MARK`](crate::FIGURE_MARK)), or something that is not a file.
    #[error("{} is {found}: a figure folder's files are replaced only when motordiag wrote them; move it away or give --svg another folder", path.display())]
    NotOurFigure {
        /// The file in the way.
        path: PathBuf,
        /// What it is ("a file motordiag did not write", "a folder", ...).
        found: &'static str,
    },
    /// The figure folder cannot be created.
    #[error("creating the figure directory {}", path.display())]
    CreateFigureFolder {
        /// The folder.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The file a figure would replace cannot be looked at.
    #[error("looking at {}", path.display())]
    LookAtFigure {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// The file a figure would replace cannot be read (for its mark).
    #[error("reading {}", path.display())]
    ReadFigure {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A figure's file cannot be created, or put in place once written (the output error
    /// says which step; it names the folder, or a link's target, where that failed).
    #[error("writing figure {}", path.display())]
    PlaceFigure {
        /// The figure's file.
        path: PathBuf,
        /// What the output layer found.
        #[source]
        source: OutputError,
    },
    /// Writing the bytes of a figure failed.
    #[error("writing figure {}", path.display())]
    WriteFigure {
        /// The figure's file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// An earlier figure this page does not draw cannot be removed.
    #[error("removing the earlier figure {}", path.display())]
    RemoveFigure {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },

    // --- The page ---
    /// The page's file cannot be created (its folder is missing, it is an input, ...).
    #[error("creating {}", path.display())]
    CreatePage {
        /// The page's file.
        path: PathBuf,
        /// What the output layer found.
        #[source]
        source: OutputError,
    },
    /// Writing the bytes of the page failed.
    #[error("writing {}", path.display())]
    WritePage {
        /// The page's file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },

    // --- The analysis behind the diagnosis page ---
    /// The first window of the log does not analyse (too short for the slowest supply
    /// frequency searched).
    #[error("analysing the first {samples} samples ({duration_s:.3} s) of {} for the figures; the log must hold at least one period of the slowest supply frequency searched", path.display())]
    AnalyseLog {
        /// The log.
        path: PathBuf,
        /// Samples of the window analysed.
        samples: usize,
        /// Their duration (s).
        duration_s: f64,
        /// What the feature extraction found.
        #[source]
        source: FeatureError,
    },
    /// The Park's vector of a set of currents.
    #[error("computing the Park's vector")]
    Park(#[source] FeatureError),
    /// The Park modulus of a set of currents.
    #[error("computing the Park modulus")]
    ParkModulus(#[source] FeatureError),
    /// The auto mutual information of the Park modulus.
    #[error("computing the auto mutual information of the Park modulus")]
    Ami(#[source] FeatureError),
    /// The healthy twin reference does not run.
    #[error("simulating the healthy twin reference")]
    SimulateReference(#[source] TwinError),
    /// The healthy twin on the log's measured supply unbalance does not run.
    #[error("simulating the healthy twin on the measured unbalance")]
    SimulateUnbalance(#[source] TwinError),
    /// The healthy twin reference's currents do not analyse.
    #[error("analysing the healthy twin reference")]
    AnalyseReference(#[source] FeatureError),
    /// The least-squares sequence fit of a set of voltages or currents.
    #[error("fitting the sequence phasors of the {whose} {signals}")]
    SequenceFit {
        /// Whose: "log's" or "healthy twin's".
        whose: &'static str,
        /// "voltages" or "currents".
        signals: &'static str,
        /// What the fit found.
        #[source]
        source: FeatureError,
    },
    /// The log's phase voltages have no positive-sequence fundamental above their noise
    /// (dead channels); the report then leaves them out.
    #[error("the voltages have no positive-sequence fundamental at the supply frequency above their noise (|V+| = {magnitude_v:.3e} V ± {se_v:.1e}); check the channels")]
    NoPositiveSequence {
        /// The fitted `|V₊|` (V).
        magnitude_v: f64,
        /// Its standard error (V).
        se_v: f64,
    },
    /// The log's phase voltages are unbalanced beyond any supply (swapped channels); the
    /// report then leaves them out.
    #[error("the voltages' unbalance |V-|/|V+| is {pct:.1} %, above the {max_pct} % of any supply a motor runs on; check the order of the channels (a b c)")]
    Unbalanced {
        /// `|V₋|/|V₊|` (%).
        pct: f64,
        /// The largest a supply is taken to have (%).
        max_pct: f64,
    },

    // --- Library errors carried as they are ---
    /// Reading the log, resolving a motor or a condition (the message names the step).
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// Diagnosing the log (the message names the file).
    #[error(transparent)]
    Diagnose(#[from] DiagnoseError),
    /// Checking, creating or committing an output (the message names the file and the step).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Encoding the verdict as JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}
