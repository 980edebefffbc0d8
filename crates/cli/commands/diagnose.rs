//! `motordiag diagnose`: per window and per file, a verdict a maintenance engineer can read.

use std::path::PathBuf;

use anyhow::Result;

use motordiag_diagnose::FileVerdict;

use crate::commands::Outcome;
use crate::pipeline;

/// Arguments of `diagnose`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag diagnose motor.mcap
  motordiag diagnose logs/*.mcap --model model.json --json

Without --model: the built-in model (the paper's 500 W twin, 20-60 Hz, sampled at 1-10 kHz,
0.1-1 % noise). A window is \"cannot tell\" when unreadable (a dead motor; logs with NaN or
gaps are refused whole), when its supply lies outside the training range or on the search
edge, when the log's sample rate lies outside the training rates, or when more than 10 % of
the fundamental is left after it and its harmonics; outside the model's supply or rate,
calibrate a model for the motor (motordiag calibrate, then motordiag train --motor).
3 consecutive fault windows (or most windows) flag a log, from the onset of that run.

A model of one motor (train --motor) brings its own rules: 1 s windows 0.25 s apart, cannot
tell when a window's fit residual is well beyond what the motor's healthy logs showed, a
window is a fault above the fault probability its healthy logs set, and a log is flagged
when consecutive fault windows stand for 0.75 s of fault, with the onset and (when the fault
goes away) the end. Probabilities are calibrated; the class is the training fault that
looks alike (the 2f ripple is the severity the currents tell).

Exit status (for scripts, as grep's): 0 every file reads healthy, 3 some file reads a fault,
4 no file reads a fault and some cannot tell, 1 an error (a file or the model could not be
read; the verdicts of the others are still printed), 2 bad usage."
)]
pub struct Args {
    /// MCAP logs of three-phase currents.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Model file from `motordiag train` (default: the built-in model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Search the supply over LO:HI Hz instead of the model's own search range.
    #[arg(long, value_parser = pipeline::parse_supply_range)]
    pub supply_range_hz: Option<(f64, f64)>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// Runs `diagnose`; the outcome is the worst file verdict (fault, then cannot tell).
pub fn run(args: Args) -> Result<Outcome> {
    let model = pipeline::load_model(args.model.as_deref(), args.supply_range_hz)?;
    // Every file gets its verdict; those that cannot be read are named together at the end,
    // each with its causes.
    let mut verdicts = Vec::new();
    let mut failed = Vec::new();
    for f in &args.files {
        match motordiag_diagnose::diagnose_file(f, &model) {
            Ok(v) => verdicts.push(v),
            Err(e) => failed.push(format!("{:#}", anyhow::Error::from(e))),
        }
    }
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&verdicts)?)?;
    } else {
        crate::out::out!("{}", crate::text::render_verdicts(&verdicts))?;
    }
    match (failed.len(), args.files.len()) {
        (0, _) => {}
        (_, 1) => anyhow::bail!("{}", failed[0]),
        (n, m) => anyhow::bail!("{n} of {m} files not diagnosed: {}", failed.join("; ")),
    }
    Ok(outcome(&verdicts))
}

/// Fault if any file reads a fault, else cannot tell if any file cannot tell, else success.
fn outcome(verdicts: &[FileVerdict]) -> Outcome {
    let kinds: Vec<Option<bool>> = verdicts
        .iter()
        .map(|v| v.verdict.verdict.is_fault())
        .collect();
    if kinds.contains(&Some(true)) {
        Outcome::Fault
    } else if kinds.contains(&None) {
        Outcome::CannotTell
    } else {
        Outcome::Success
    }
}
