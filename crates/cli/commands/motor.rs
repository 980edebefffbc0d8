//! `motordiag motor`: a motor's equivalent-circuit parameters from its nameplate.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_twin::{Connection, MotorParams, Nameplate};

/// Arguments of `motor`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag motor --power-kw 0.75 --voltage-v 460 --current-a 1.5 --speed-rpm 1740 --supply-hz 60 -o motor.toml
  motordiag motor --power-kw 4 --voltage-v 400 --current-a 8.1 --speed-rpm 1440 --supply-hz 50 --connection delta --power-factor 0.82 -o motor.toml

The parameters come from the rated point (input power P/eta, power factor, rated slip) with the
leakage split of a NEMA design B machine (see the twin crate's Nameplate docs). Missing power
factor or efficiency take typical IE3 values for the power. The file is the twin's motor
parameters (TOML): give it to simulate, dataset and calibrate as --motor."
)]
pub struct Args {
    /// Rated output power (kW).
    #[arg(long)]
    pub power_kw: f64,
    /// Rated line-to-line voltage (V, RMS).
    #[arg(long)]
    pub voltage_v: f64,
    /// Rated line current (A, RMS).
    #[arg(long)]
    pub current_a: f64,
    /// Rated speed (rpm).
    #[arg(long)]
    pub speed_rpm: f64,
    /// Rated supply frequency (Hz).
    #[arg(long)]
    pub supply_hz: f64,
    /// Poles (default: from the rated speed).
    #[arg(long)]
    pub poles: Option<u32>,
    /// Winding connection: star or delta.
    #[arg(long, default_value = "star", value_parser = ["star", "delta"])]
    pub connection: String,
    /// Rated power factor (default: typical for the power).
    #[arg(long)]
    pub power_factor: Option<f64>,
    /// Rated efficiency, 0-1 (default: IE3 for the power).
    #[arg(long)]
    pub efficiency: Option<f64>,
    /// Output motor file (TOML).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs `motor`.
pub fn run(args: Args) -> Result<()> {
    let plate = Nameplate {
        power_kw: args.power_kw,
        voltage_v: args.voltage_v,
        current_a: args.current_a,
        speed_rpm: args.speed_rpm,
        supply_hz: args.supply_hz,
        poles: args.poles,
        connection: if args.connection == "delta" {
            Connection::Delta
        } else {
            Connection::Star
        },
        power_factor: args.power_factor,
        efficiency: args.efficiency,
        inertia_kg_m2: None,
    };
    let params =
        MotorParams::from_nameplate(&plate).context("deriving the motor from its nameplate")?;
    let text = toml::to_string(&params).context("writing the motor parameters as TOML")?;
    crate::files::write_atomic(&args.output, text.as_bytes())?;
    crate::out::outln!(
        "motor: {} pole pairs, Rs {:.4} ohm, Rr {:.4} ohm, Lls {:.5} H, Llr {:.5} H, Lm {:.4} H; {}",
        params.pole_pairs,
        params.stator_resistance_ohm,
        params.rotor_resistance_ohm,
        params.stator_leakage_h,
        params.rotor_leakage_h,
        params.magnetizing_h,
        args.output.display()
    )?;
    Ok(())
}
