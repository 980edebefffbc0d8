//! `motordiag calibrate`: a twin of this motor from its healthy logs.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_calibrate::{calibrate, CalibrationConfig};

use crate::pipeline;

/// Arguments of `calibrate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag motor --power-kw 0.75 --voltage-v 460 --current-a 1.5 --speed-rpm 1740 --supply-hz 60 -o motor.toml
  motordiag calibrate healthy1.mcap healthy2.mcap --motor motor.toml -o my-motor.toml
  motordiag train --motor my-motor.toml -o model.json

Fits what healthy currents can tell: the load point (or the magnetising current of an unloaded
motor), per-phase sensor gains and the motor's inherent stator asymmetry (together: its healthy
negative sequence), supply harmonics, sensor offsets and noise; and records the healthy
baseline (the physics features of its own windows). From one load point, sensor gains and
winding asymmetry are not separable; logs at several loads separate them."
)]
pub struct Args {
    /// Healthy MCAP logs of the motor (one sample rate).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The motor's parameters (TOML from `motordiag motor`, or a preset).
    #[arg(long)]
    pub motor: String,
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
    let logs: Vec<_> = args
        .files
        .iter()
        .map(|p| motordiag_experiment::read_log(p))
        .collect::<Result<_, _>>()?;
    let slices: Vec<(f64, [&[f64]; 3])> = logs
        .iter()
        .map(|r| {
            let l = &r.log;
            (l.sample_rate_hz, [&l.ia[..], &l.ib[..], &l.ic[..]])
        })
        .collect();
    let cfg = CalibrationConfig {
        supply_range_hz: args.supply_range_hz,
        ..CalibrationConfig::default()
    };
    let names: Vec<String> = args.files.iter().map(|p| p.display().to_string()).collect();
    let profile = calibrate(&motor, &slices, &cfg).with_context(|| {
        format!(
            "calibrating the motor from {} (logs numbered from 0 in this order)",
            names.join(", ")
        )
    })?;
    let text = profile.to_toml_string()?;
    crate::files::write_atomic(&args.output, text.as_bytes())?;
    let f = &profile.fit;
    crate::out::outln!(
        "calibrated on {} healthy windows at {:.2} Hz: load {:.3} N·m, negative sequence {:.2} % (twin {:.2} %), noise {:.4} A, {} harmonics, residual {:.2} %; {}",
        profile.baseline.windows,
        profile.supply_hz,
        profile.load().torque_nm(0.0),
        100.0 * f.measured_negative_sequence,
        100.0 * f.fitted_negative_sequence,
        profile.sensor.noise_std_a,
        profile.harmonics.len(),
        100.0 * f.residual_rel,
        args.output.display()
    )?;
    Ok(())
}
