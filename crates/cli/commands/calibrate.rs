//! `motordiag calibrate`: a twin of this motor from its healthy logs.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_calibrate::{calibrate_with_holdout, CalibrationConfig, LogFile, MotorTraining};

use crate::pipeline;

/// Arguments of `calibrate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag motor --power-kw 0.75 --voltage-v 460 --current-a 1.5 --speed-rpm 1740 --supply-hz 60 -o motor.toml
  motordiag calibrate healthy1.mcap healthy2.mcap --motor motor.toml -o my-motor.toml
  motordiag calibrate healthy*.mcap --motor motor.toml --load-nm 0 -o my-motor.toml
  motordiag train --motor my-motor.toml -o model.json

Fits what healthy currents can tell and holds what they cannot, and prints the fit report:
- per-phase sensor gains, from the zero sequence (the line currents of a three-wire motor sum
  to zero, so what does not is the sensors');
- the current scale and each log's load: with --load-nm (0 = unloaded) the scale is fitted;
  with --current-scale the load follows from the current; with neither the recording is taken
  in amperes unless that would put the motor above its rating, and then the scale is fitted
  with the motor held unloaded (a warning says so);
- each log's negative sequence as an equivalent supply unbalance (winding asymmetry and mains
  unbalance draw the same I- at one load point: one combined term; its drift between logs is
  the floor a fault must rise above); supply harmonics; offsets;
- the interference the twin does not model (slot and eccentricity lines, aliasing, noise),
  recorded from the logs for train --motor to add to the twin's runs;
- the healthy baseline and, with two or more logs, each log left out in turn (calibrated and
  trained on the others, then diagnosed): the fault-probability threshold is set above what
  those healthy logs reached."
)]
pub struct Args {
    /// Healthy MCAP logs of the motor (one sample rate).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The motor's parameters (TOML from `motordiag motor`, or a preset).
    #[arg(long)]
    pub motor: String,
    /// The load the logs were recorded at (N·m; 0 = unloaded), when known: the current scale
    /// is then fitted.
    #[arg(long)]
    pub load_nm: Option<f64>,
    /// Recording units per ampere (e.g. volts per ampere of a current clamp), when known.
    #[arg(long)]
    pub current_scale: Option<f64>,
    /// Machine-readable output: the fit report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Supply frequencies searched, LO:HI in Hz.
    #[arg(long, default_value = "5:120", value_parser = pipeline::parse_supply_range)]
    pub supply_range_hz: (f64, f64),
    /// Output motor profile (TOML), for `train --motor`.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs `calibrate`.
pub fn run(args: Args) -> Result<()> {
    let mut inputs: Vec<&std::path::Path> = args.files.iter().map(|p| p.as_path()).collect();
    let motor_file = std::path::Path::new(&args.motor);
    if motor_file.exists() {
        inputs.push(motor_file);
    }
    crate::files::check_distinct(&inputs, &[args.output.as_path()])?;
    let motor = motordiag_experiment::MotorSpec::resolve(&args.motor)?.params;
    // Read piece by piece as the calibration goes: no log is held whole.
    let logs: Vec<LogFile> = args.files.iter().map(LogFile::new).collect();
    let cfg = CalibrationConfig {
        supply_range_hz: args.supply_range_hz,
        load_torque_nm: args.load_nm,
        current_scale: args.current_scale,
        ..CalibrationConfig::default()
    };
    let names: Vec<String> = args.files.iter().map(|p| p.display().to_string()).collect();
    let training = MotorTraining::default();
    let profile = calibrate_with_holdout(&motor, &logs, &cfg, &training).with_context(|| {
        format!(
            "calibrating the motor from {} (logs numbered from 0 in this order)",
            names.join(", ")
        )
    })?;
    let text = profile.to_toml_string()?;
    crate::files::write_atomic(&args.output, text.as_bytes())?;
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&profile.fit)?)?;
    } else {
        let names: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("  log {i}: {n}"))
            .collect();
        crate::out::out!("{}{}\n", profile.report(), names.join("\n"))?;
        crate::out::outln!("profile {}", args.output.display())?;
    }
    Ok(())
}
