//! `motordiag demo`: the whole paper in one command on built-in defaults.

use std::io::Write;
use std::path::PathBuf;

use crate::pipeline::Bar;
use anyhow::Result;
use motordiag_experiment::{DemoStage, DemoStep};

/// Arguments of `demo`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Runs, on the paper's 500 W twin at 0.5 % sensor noise (of the healthy peak current):
  1. dataset   healthy and mu = 0.5 %, 5 %, 10 % at r_f = 0.2, 1, 5 ohm, 20/30/40/50 Hz
  2. evaluate  SVM, cosine kNN, LDA, tree on the paper's AMI features and on the physics
               features; grouped CV over logs and leave-one-supply-frequency-out
  3. train     an SVM on the physics features
  4. diagnose  two new logs (other seeds, 45 Hz: a frequency not in the training grid):
               healthy, and mu = 5 % through 0.5 ohm
The logs and the model go to a fresh folder under the system's temporary folder ($TMPDIR),
removed at the end, after an error and after Ctrl-C (about 50 MB); with --keep DIR they go to
DIR and stay there."
)]
pub struct Args {
    /// Keep the logs and the model in this folder (created if missing) instead of a
    /// temporary folder removed at the end (also after an error or Ctrl-C).
    #[arg(long, visible_alias = "dir", value_name = "DIR")]
    pub keep: Option<PathBuf>,
    /// Noise seeds per condition in the dataset.
    #[arg(long, default_value_t = 2)]
    pub seeds: u64,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `demo`.
pub fn run(args: Args) -> Result<()> {
    let Some(dir) = &args.keep else {
        // A folder of our own under the temporary folder: removed at the end whether the demo
        // succeeded or not, and on Ctrl-C (SIGINT, SIGTERM) by main's signal cleanup.
        let path = std::env::temp_dir().join(format!("motordiag-demo-{}", std::process::id()));
        let folder = motordiag_output::TempFolder::create(&path).map_err(|e| match e {
            motordiag_output::OutputError::TempFolderExists { .. } => anyhow::anyhow!(
                "the demo's temporary folder {} exists already; remove it, or give --keep DIR",
                path.display()
            ),
            // The error names the folder.
            other => anyhow::Error::new(other),
        })?;
        let result = demo(folder.path(), &args);
        let removed = folder.remove();
        result?;
        removed?;
        crate::out::outln!(
            "\nremoved the demo's folder {} (--keep DIR keeps the logs and the model)",
            path.display()
        )?;
        return Ok(());
    };
    demo(dir, &args)?;
    crate::out::outln!("\nthe logs and the model are in {}", dir.display())?;
    Ok(())
}

fn demo(dir: &std::path::Path, args: &Args) -> Result<()> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut account = |step: DemoStep<'_>| tell(&mut out, step);
    motordiag_experiment::run_demo(dir, args.seeds, &Bar::new(args.quiet), &mut account)?;
    Ok(())
}

/// The demo's account of one step.
fn tell(out: &mut impl Write, step: DemoStep<'_>) -> std::io::Result<()> {
    match step {
        DemoStep::Start { dir } => writeln!(out, "motordiag demo: working in {}\n", dir.display()),
        DemoStep::Begin(stage) => writeln!(out, "{}", heading(stage)),
        DemoStep::Dataset { config, summary } => writeln!(
            out,
            "   {} logs of {} s at {} Hz in {}\n",
            summary.written + summary.kept,
            config.duration_s,
            config
                .sample_rate_hz
                .iter()
                .map(|&fs| motordiag_features::trim_float(fs))
                .collect::<Vec<_>>()
                .join(", "),
            config.output.display()
        ),
        DemoStep::Evaluation(ev) => {
            let text = crate::text::render_evaluation(ev);
            // The tables and the detectability maps; the confusion matrices stay in `evaluate`.
            for block in text.split("\n\n") {
                if !block.starts_with("Confusion") {
                    writeln!(out, "{block}\n")?;
                }
            }
            Ok(())
        }
        DemoStep::Model { path } => writeln!(out, "   model {}\n", path.display()),
        DemoStep::Verdicts(verdicts) => write!(out, "{}", crate::text::render_verdicts(verdicts)),
        // A step this binary does not know of yet says nothing.
        _ => Ok(()),
    }
}

/// The line that opens a stage.
fn heading(stage: DemoStage) -> &'static str {
    match stage {
        DemoStage::Dataset => "1. Dataset from the twin (0.5 % noise, balanced supply) ...",
        DemoStage::Evaluation => "2. Evaluation (Table 1 of this run) ...",
        DemoStage::Training => "3. Training an SVM on the physics features ...",
        DemoStage::Diagnosis => {
            "4. Diagnosis of two new logs at 45 Hz (not in the training grid) ..."
        }
        _ => "",
    }
}
