//! `motordiag report`: the diagnosis report of one log as a self-contained HTML page (see
//! [`motordiag_report::diagnosis_report`]).

use std::path::PathBuf;

use anyhow::{bail, Result};

use crate::pipeline::load_model;

/// Arguments of `report`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag report motor.mcap -o motor.html
  motordiag report motor.mcap -o motor.html --model model.json --svg figures/
  motordiag report today.mcap -o today.html --model model.json --motor my-motor.toml

The verdict at the top is exactly `diagnose`'s for the same file and model (its JSON is in
the page). The figures show the first feature window of the log (1 s with the built-in
model) beside a healthy twin run at the log's estimated supply frequency. That twin is,
first found: the calibrated motor of --motor PROFILE; the motor a model from
`train --motor` was trained for (the model records it); the motor, load and sensor noise of
the log's `condition` metadata; else the default motor (paper-500w) with its fan load and no
noise. A calibrated motor runs at its calibrated operating point (circuit, load, sensor
gains and current scale, common supply unbalance, harmonics), and the page sets each
feature beside the motor's healthy baseline (mean and spread of its healthy windows). The
twin's noise seed is fixed; the sources table at the bottom says what the twin ran and
why. A log with phase voltages also gets the sequence phasors (V+, V-, I+, I-, the twin's
expected I- on the log's measured unbalance, the residual)."
)]
pub struct Args {
    /// MCAP log of three-phase currents.
    pub file: PathBuf,
    /// The HTML report to write.
    #[arg(short, long, value_name = "REPORT.html")]
    pub output: PathBuf,
    /// Model file from `motordiag train` (default: the built-in model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Draw this calibrated motor as the healthy twin: a profile from `motordiag calibrate`
    /// (default: the motor the model was trained for, else the log's, else paper-500w).
    #[arg(long, value_name = "PROFILE.toml")]
    pub motor: Option<PathBuf>,
    /// Also write each figure as its own SVG file into this folder (DIR/locus.svg, ...). A
    /// file there is replaced only if motordiag wrote it; any other file under a figure's
    /// name is an error, and a figure this log does not draw is removed only if ours.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
    /// Length of the phase-current excerpt (s).
    #[arg(long, default_value_t = 0.1)]
    pub excerpt_s: f64,
    /// Search the supply over LO:HI Hz instead of the model's own search range.
    #[arg(long, value_parser = crate::pipeline::parse_supply_range)]
    pub supply_range_hz: Option<(f64, f64)>,
}

/// Runs `report`.
pub fn run(args: Args) -> Result<()> {
    if !(args.excerpt_s.is_finite() && args.excerpt_s > 0.0) {
        bail!(
            "--excerpt-s must be a positive number of seconds, not {}",
            args.excerpt_s
        );
    }
    let inputs: Vec<_> = std::iter::once(args.file.as_path())
        .chain(args.model.as_deref())
        .chain(args.motor.as_deref())
        .collect();
    crate::files::check_distinct(&inputs, &[args.output.as_path()])?;
    let model = load_model(args.model.as_deref(), args.supply_range_hz)?;
    let model_name = match &args.model {
        Some(p) => p.display().to_string(),
        None => "built-in".to_string(),
    };
    let motor = match &args.motor {
        Some(p) => Some(crate::pipeline::read_profile(p)?.record(Some(&p.display().to_string()))),
        None => None,
    };
    let (built, numbers) = motordiag_report::diagnosis_report(
        &model,
        &model_name,
        motor.as_ref(),
        &args.file,
        args.excerpt_s,
    )?;
    // Every figure path too: a figure or an earlier one removed may be an input.
    built.write(&inputs, &args.output, args.svg.as_deref())?;
    crate::out::outln!(
        "report: {} (locus axis ratio {:.4}, healthy twin {:.4})",
        args.output.display(),
        numbers.axis_ratio,
        numbers.reference_axis_ratio
    )?;
    Ok(())
}
