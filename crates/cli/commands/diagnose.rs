//! `motordiag diagnose`: per window and per file, a verdict a maintenance engineer can read.

use std::path::PathBuf;

use anyhow::Result;

use motordiag_experiment::{diagnose_file, render_verdicts, FileVerdict};

use crate::pipeline;

/// Arguments of `diagnose`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag diagnose motor.mcap
  motordiag diagnose logs/*.mcap --model model.json --json

Without --model the built-in model is used (trained on the paper's 500 W twin, 20-50 Hz,
0.5 % noise; see crates/diagnose/models/README.md). A window gets no verdict (\"cannot
tell\") when it cannot be read (a non-finite sample, a dead motor), when its estimated supply
frequency lies outside the model's training range or on the edge of the searched range, or
when the currents are too noisy or distorted for the fit (residual above 10 % of the
fundamental). A log is flagged faulty when 3 consecutive windows (or most windows) say fault;
its onset is the start of that run. The probability is the classifier's probability of the
verdict class, averaged over the windows of that class. The relative 2f ripple of the Park
modulus is the severity the currents identify; the class names the training fault that looks
alike."
)]
pub struct Args {
    /// MCAP logs of three-phase currents.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Model file from `motordiag train` (default: the built-in model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// Runs `diagnose`.
pub fn run(args: Args) -> Result<()> {
    let model = pipeline::load_model(args.model.as_deref())?;
    let verdicts: Vec<FileVerdict> = args
        .files
        .iter()
        .map(|f| diagnose_file(&model, f))
        .collect::<Result<_, _>>()?;
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&verdicts)?)?;
    } else {
        crate::out::out!("{}", render_verdicts(&verdicts))?;
    }
    Ok(())
}
