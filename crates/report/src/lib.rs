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
mod error;
mod figures;
mod files;
mod html;
mod pages;
mod phasors;

pub use data::{
    AmiCurve, Confusion, FaultRegion, HeatMap, LocusData, MetricsRow, Series, TimeSeries, Verdict,
    VerdictLevel,
};
pub use error::ReportError;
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
