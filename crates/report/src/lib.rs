//! Pictures and pages: the SVG figures and the HTML of `motordiag report` and
//! `motordiag evaluate --report`.
//!
//! The figures ([`locus_svg`], [`ami_svg`], ...) and [`render_html`] turn plain data into a
//! `String` (SVG or HTML). [`diagnosis_report`] also reads the log it is given (the streamed
//! diagnosis and the first window) and simulates the healthy twin reference;
//! [`evaluation_report`] lays out an [`Evaluation`](motordiag_experiment::Evaluation);
//! [`write_svg_files`] and [`stage_svg_files`] write figures into a folder for `--svg DIR`.
//! The same input gives the same bytes: no clocks, no unseeded random numbers (the twin
//! reference runs at [`REFERENCE_SEED`]), no hash-map order.
//!
//! # The figures (after the paper's Figures 4, 6, 7 and 8)
//!
//! 1. [`phase_currents_titled_svg`]: `i_a, i_b, i_c` \[A\] over time \[ms\], a short excerpt.
//! 2. [`locus_svg`]: the Park's vector locus `I_q` over `I_d` \[A\] with equal aspect, so that a
//!    healthy motor draws a circle and a faulty one an ellipse. With the Park transform of
//!    eq. (1),
//!
//!    ```text
//!    I_d = sqrt(2/3) i_a - i_b/sqrt(6) - i_c/sqrt(6),   I_q = i_b/sqrt(2) - i_c/sqrt(2),
//!    ```
//!
//!    a balanced set of currents of amplitude `i_M` gives a circle of radius
//!    `sqrt(3/2) i_M`; an inter-turn fault adds a negative sequence `I_n` to the positive one
//!    `I_p` and the locus becomes an ellipse with semi-axes `I_p + I_n` and `I_p - I_n`. The
//!    figure states the axis ratio of that ellipse, computed from the plotted points by PCA
//!    (see [`axis_ratio`]), and returns it as a number: about 1 when healthy, growing with
//!    the fault's severity.
//! 3. [`modulus_svg`]: the Park modulus `|I| = sqrt(I_d² + I_q²)` \[A\] over time \[s\], eq. (3):
//!    flat when healthy, rippling at twice the supply frequency when faulty.
//! 4. [`ami_svg`]: the auto mutual information \[nats\] of the modulus over lag \[samples\],
//!    eq. (4), with the fault region of eq. (10): location = Fs / (2 f̂) lags (one period of
//!    the 2f ripple) as a vertical line and the ±50-lag window shaded.
//! 5. [`confusion_svg`]: a confusion matrix as a labelled grid of counts and row-normalised
//!    percentages (rows: true class, columns: predicted class).
//! 6. [`phasor_svg`]: for a log with phase voltages, the positive and negative sequence
//!    phasors `V₊, V₋, I₊, I₋`, the healthy twin's expected `I₋ = Y₋ V₋` and the residual
//!    `ΔI₋` ([`SequenceComponents`]), angles relative to `V₊`.
//! 7. [`heat_map_svg`]: a heat map with a colour scale and the value written in every cell,
//!    used for the detectability map (detection rate over μ × r_f).
//!
//! Every figure has a title, axis titles with units, and a legend where two curves are
//! overlaid (the log in blue, the healthy twin reference at the same supply frequency and
//! load in orange: a calibrated motor's own twin when [`diagnosis_report`] is given one or
//! the model records one, `docs/design.md` §10.8). Long series are thinned for drawing by min/max decimation (see
//! [`decimate_min_max`]), which keeps each bucket's extremes, so ripples and spikes stay
//! visible.
//!
//! # The page
//!
//! [`render_html`] builds one self-contained HTML file from a [`Report`]: the [`Verdict`] at
//! the top, then [`Section`]s of [`Block`]s (paragraphs, figures, key/value lists and a
//! Table-1 style metrics table from [`MetricsRow`]s). The SVG is inlined, the CSS is inline,
//! there is no script and no network reference, and every piece of text is escaped
//! ([`escape`]). The page is also well-formed XML, so tests can parse it.
//!
//! # Example
//!
//! ```text
//! let locus = report::locus_svg(&log_locus, Some(&twin_locus))?;
//! let page = report::Report {
//!     title: "motordiag report: run.mcap".into(),
//!     verdict: Some(verdict),
//!     sections: vec![report::Section {
//!         heading: "Park's vector locus".into(),
//!         blocks: vec![report::Block::Figure { svg: locus.svg.clone(), caption: "...".into() }],
//!     }],
//!     ..Default::default()
//! };
//! std::fs::write(out, report::render_html(&page))?;
//! report::write_svg_files(dir, &[("locus", &locus.svg)])?;
//! ```

mod data;
mod ellipse;
mod figures;
mod files;
mod html;
mod pages;
mod phasors;

pub use data::{
    AmiCurve, Confusion, FaultRegion, HeatMap, LocusData, MetricsRow, Series, TimeSeries, Verdict,
    VerdictLevel,
};
pub use figures::{
    ami_svg, confusion_svg, heat_map_svg, locus_svg, modulus_svg, phase_currents_titled_svg, Svg,
};
pub use files::{stage_svg_files, write_svg_files, StagedSvgFiles, FIGURE_MARK};
pub use html::{render_html, Block, Report, Section};
pub use pages::{
    diagnosis_report, evaluation_report, BuiltReport, DiagnosisFigures, REFERENCE_SEED,
};
pub use phasors::{phasor_svg, SequenceComponents};
// The helpers the figures are built on.
pub use {
    ellipse::axis_ratio,
    figures::{decimate_min_max, LocusFigure},
    html::escape,
};

use motordiag_experiment::ExperimentError;

/// What went wrong while building, rendering or writing a report.
#[derive(Debug)]
pub enum ReportError {
    /// Two sequences that must pair up element by element differ in length.
    LengthMismatch {
        /// What was being drawn.
        what: &'static str,
        /// Length of the first sequence (time, `I_d`, lags, class names...).
        expected: usize,
        /// Length of the sequence that does not match it.
        found: usize,
    },
    /// Too few points to draw or to fit.
    TooFewPoints {
        /// What was being drawn.
        what: &'static str,
        /// Minimum number of points.
        needed: usize,
        /// Number of points given.
        found: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// What was being drawn.
        what: &'static str,
        /// Index of the first bad sample.
        index: usize,
    },
    /// Times or lags that should increase go backwards.
    NotIncreasing {
        /// What was being drawn.
        what: &'static str,
        /// Index of the first value smaller than the one before it.
        index: usize,
    },
    /// The locus has no area (all points on a line or at one point): no ellipse to fit.
    DegenerateLocus {
        /// What was being drawn.
        what: &'static str,
    },
    /// A row of a matrix (confusion counts, heat-map values) has the wrong length.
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
    /// A figure file name is not a plain `[A-Za-z0-9_-]+` stem.
    BadFileName {
        /// The name given.
        name: String,
    },
    /// The plotting library failed to draw (should not happen with an in-memory SVG).
    Draw {
        /// What was being drawn.
        what: &'static str,
        /// The library's message.
        message: String,
    },
    /// Two figures to write have the same file name.
    DuplicateFileName {
        /// The name given twice.
        name: String,
    },
    /// A figure would replace a file in the figure folder that motordiag did not write (one
    /// without [`FIGURE_MARK`]), or something that is not a file.
    NotOurFigure {
        /// The file in the way.
        path: std::path::PathBuf,
        /// What it is ("a file motordiag did not write", "a folder", ...).
        found: &'static str,
    },
    /// The log's phase voltages give no supply to drive the twin with (dead or swapped
    /// channels); the report then leaves them out.
    UnusableVoltages {
        /// Why, with the measured values.
        reason: String,
    },
    /// Reading, diagnosing or simulating for the report (the log, the model, the twin).
    Experiment(ExperimentError),
    /// Writing a file.
    Io {
        /// Which file, doing what.
        context: String,
        /// Why it failed.
        source: std::io::Error,
    },
}

impl From<ExperimentError> for ReportError {
    fn from(e: ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

impl From<motordiag_diagnose::DiagnoseError> for ReportError {
    fn from(e: motordiag_diagnose::DiagnoseError) -> Self {
        Self::Experiment(e.into())
    }
}

impl From<serde_json::Error> for ReportError {
    fn from(e: serde_json::Error) -> Self {
        Self::Experiment(e.into())
    }
}

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LengthMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what}: sequences of different lengths ({expected} and {found}); pass one \
                 value per sample in each"
            ),
            Self::TooFewPoints {
                what,
                needed,
                found,
            } => write!(
                f,
                "{what}: {found} points, at least {needed} needed; pass a longer excerpt"
            ),
            Self::NonFinite { what, index } => write!(
                f,
                "{what}: value {index} is NaN or infinite; check the log for gaps or a failed \
                 estimate"
            ),
            Self::NotIncreasing { what, index } => write!(
                f,
                "{what}: value {index} is smaller than the one before it; pass times and lags \
                 in increasing order"
            ),
            Self::DegenerateLocus { what } => write!(
                f,
                "{what}: the points lie on a line or at one point, so there is no ellipse; \
                 check that all three phase currents were read"
            ),
            Self::RaggedRow {
                what,
                row,
                expected,
                found,
            } => write!(
                f,
                "{what}: row {row} has {found} values but there are {expected} column labels; \
                 give every row one value per column"
            ),
            Self::BadFileName { name } => write!(
                f,
                "figure name {name:?} is not a plain file stem; use letters, digits, '_' \
                 and '-' only"
            ),
            Self::Draw { what, message } => write!(f, "{what}: drawing failed: {message}"),
            Self::DuplicateFileName { name } => write!(
                f,
                "two figures are named {name:?}; give each figure its own name"
            ),
            Self::NotOurFigure { path, found } => write!(
                f,
                "{} is {found}: a figure folder's files are replaced only when motordiag \
                 wrote them; move it away or give --svg another folder",
                path.display()
            ),
            Self::UnusableVoltages { reason } => f.write_str(reason),
            Self::Experiment(e) => e.fmt(f),
            Self::Io { context, .. } => f.write_str(context),
        }
    }
}

impl std::error::Error for ReportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            // Transparent: the experiment error's own message is this one's.
            Self::Experiment(e) => e.source(),
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
