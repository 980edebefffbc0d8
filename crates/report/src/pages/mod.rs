//! The pages: the diagnosis report of one log (the verdict of `diagnose` first, then the
//! phase currents, the Park's vector locus, the Park modulus and the auto mutual
//! information, each beside a healthy twin reference), and the evaluation report (Table 1,
//! confusion matrices, detectability heat maps).
//!
//! The page builders are pure functions of their inputs ([`diagnosis_report`] reads the log
//! and runs the twin, [`evaluation_report`] only formats an
//! [`Evaluation`](motordiag_experiment::Evaluation));
//! [`BuiltReport::write`] writes the page and every figure as its own file, each atomically.
//! The diagnosis page lives in `diagnosis` (its healthy twin reference in `reference`), the
//! evaluation page in `evaluation`.

mod diagnosis;
mod evaluation;
mod reference;

use std::io::Write as _;
use std::path::Path;

use crate::{Block, ReportError, Svg};

pub use diagnosis::diagnosis_report;
pub use evaluation::evaluation_report;

type Result<T, E = ReportError> = std::result::Result<T, E>;

/// Noise seed of the healthy twin reference (fixed, so a report is reproducible).
pub const REFERENCE_SEED: u64 = 1;

/// A page and its figures, ready to write.
#[derive(Debug, Clone)]
pub struct BuiltReport {
    /// The page.
    pub page: crate::Report,
    /// Every figure with its file stem for `--svg DIR`, in page order.
    pub figures: Vec<(String, Svg)>,
    /// Stems of figures this kind of page draws for some logs but not for this one (the
    /// phasor diagram of a log without voltages): `write` removes an old `DIR/<stem>.svg`
    /// that motordiag wrote, so that the folder never holds figures of two logs.
    pub not_drawn: Vec<String>,
}

/// The numbers of a diagnosis report that tests and callers may want without parsing HTML.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnosisFigures {
    /// Axis ratio (≥ 1) of the log's Park's vector locus over the analysed window.
    pub axis_ratio: f64,
    /// The same for the healthy twin reference.
    pub reference_axis_ratio: f64,
    /// Estimated supply frequency of the analysed window (Hz).
    pub supply_hz: f64,
    /// The log's positive-sequence fundamental over the analysed window (peak, its units).
    pub current_peak: f64,
    /// The same for the healthy twin reference.
    pub reference_current_peak: f64,
    /// The sequence components of the analysed window and the healthy twin's expectation,
    /// when the log has phase voltages (then the page has the phasor diagram).
    pub sequences: Option<crate::SequenceComponents>,
}

impl BuiltReport {
    /// Writes the figures into `svg_dir` (when given) and then the page to `html`, each
    /// through a temporary file renamed into place.
    ///
    /// Nothing it writes or removes may be one of `inputs` (the log, the model, the
    /// manifest), nor two of its outputs one file (the page and a figure). In the figure
    /// folder it replaces only figures motordiag wrote, and of the figures this page does
    /// not draw ([`BuiltReport::not_drawn`]) it removes only those (see
    /// [`crate::FIGURE_MARK`]).
    ///
    /// # Errors
    /// A figure name that is not a plain file stem, an output that is an input or another
    /// output, a file in the figure folder that motordiag did not write
    /// ([`ReportError::NotOurFigure`]), or an I/O failure (with the path).
    pub fn write(&self, inputs: &[&Path], html: &Path, svg_dir: Option<&Path>) -> Result<()> {
        // Every file is written whole before any is renamed into place: a failure while
        // writing (a full disk) leaves none of them, and no folder made for them. The renames
        // come last, one by one; a rename that fails (rare: the folder vanished) can leave
        // the figures renamed before it.
        let staged = match svg_dir {
            Some(dir) => {
                let named: Vec<(&str, &Svg)> =
                    self.figures.iter().map(|(n, s)| (n.as_str(), s)).collect();
                let stale: Vec<&str> = self.not_drawn.iter().map(String::as_str).collect();
                Some(crate::files::stage_beside(
                    dir,
                    &named,
                    &stale,
                    inputs,
                    &[html],
                )?)
            }
            None => {
                motordiag_output::check_distinct(inputs, &[html])?;
                None
            }
        };
        let mut file = motordiag_output::AtomicFile::create(html).map_err(|source| {
            ReportError::CreatePage {
                path: html.to_path_buf(),
                source,
            }
        })?;
        file.file()
            .write_all(crate::render_html(&self.page).as_bytes())
            .map_err(|source| ReportError::WritePage {
                path: html.to_path_buf(),
                source,
            })?;
        if let Some(staged) = staged {
            staged.commit()?;
        }
        // The output error names the page and the step (syncing, renaming).
        file.commit()?;
        Ok(())
    }
}

/// A figure block with its caption.
fn figure(svg: &Svg, caption: impl Into<String>) -> Block {
    Block::Figure {
        svg: svg.clone(),
        caption: caption.into(),
    }
}
