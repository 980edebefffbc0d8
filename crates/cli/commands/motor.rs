//! `motordiag motor`: a motor's equivalent-circuit parameters from its nameplate.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_twin::{Connection, MotorParams, Nameplate, KW_PER_HP};

/// Arguments of `motor`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag motor --power-kw 0.75 --voltage-v 460 --current-a 1.5 --speed-rpm 1740 --supply-hz 60 -o motor.toml
  motordiag motor --power-kw 4 --voltage-v 400 --current-a 8.1 --speed-rpm 1440 --supply-hz 50 --connection delta --power-factor 0.82 -o motor.toml
  motordiag motor --power-hp 0.75 --voltage-v 230 --current-a 3 --speed-rpm 1725 --supply-hz 60 --poles 4 -o motor.toml

The parameters come from the rated point (input power P/eta, power factor, rated slip) with the
leakage split of a NEMA design B machine (see the twin crate's Nameplate docs). Without
--efficiency the efficiency is the IE3 minimum for the power, or what --power-factor implies;
the power factor and efficiency used are printed. A plate whose numbers cannot belong to one
motor is refused, naming them: a power factor or efficiency below 0.3, the power more than 1.5
times off sqrt(3)*V*I*pf*eta, a rated slip outside 0.1-15 % or a speed at or above synchronous.
The file is the twin's motor parameters (TOML): give it to simulate, dataset and calibrate as
--motor."
)]
pub struct Args {
    /// Rated output power (kW).
    #[arg(
        long,
        required_unless_present = "power_hp",
        conflicts_with = "power_hp"
    )]
    pub power_kw: Option<f64>,
    /// Rated output power (hp, as US plates give it: 1 hp = 0.7457 kW).
    #[arg(long)]
    pub power_hp: Option<f64>,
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
    /// Winding connection: star or delta. The plate's line voltage and current are what the
    /// twin uses either way (a delta winding becomes the star with the same line quantities),
    /// so the file is the same; on a delta motor a shorted winding sits between two lines, and
    /// the faulted phase a diagnosis names is a line of the equivalent star: check the two
    /// windings connected to that line.
    #[arg(long, default_value = "star", value_parser = ["star", "delta"])]
    pub connection: String,
    /// Rated power factor (used without --efficiency; default: implied by the efficiency).
    #[arg(long)]
    pub power_factor: Option<f64>,
    /// Rated efficiency, 0-1 (default: IE3 for the power).
    #[arg(long)]
    pub efficiency: Option<f64>,
    /// Output motor file (TOML).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Machine-readable output: the parameters, the power factor and efficiency used (and
    /// whether they are the plate's) and the file, as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What `motor --json` prints.
#[derive(serde::Serialize)]
struct Report<'a> {
    motor: &'a MotorParams,
    power_kw: f64,
    power_factor: f64,
    power_factor_from_plate: bool,
    efficiency: f64,
    efficiency_from_plate: bool,
    output: String,
}

/// Runs `motor`.
pub fn run(args: Args) -> Result<()> {
    let power_kw = match (args.power_kw, args.power_hp) {
        (Some(kw), _) => kw,
        (None, Some(hp)) => hp * KW_PER_HP,
        (None, None) => anyhow::bail!("give the rated power: --power-kw or --power-hp"),
    };
    let plate = Nameplate {
        power_kw,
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
    // The twin's errors name the nameplate and its fields.
    let params = MotorParams::from_nameplate(&plate)?;
    let text = toml::to_string(&params).context("writing the motor parameters as TOML")?;
    let pf = plate.rated_power_factor()?;
    let eta = plate.rated_efficiency()?;
    // With an efficiency given the circuit takes it, and the power factor follows from it.
    let pf_from_plate = args.power_factor.is_some() && args.efficiency.is_none();
    let eta_from_plate = args.efficiency.is_some();
    crate::files::write_atomic(&args.output, text.as_bytes())?;
    if args.json {
        let report = Report {
            motor: &params,
            power_kw,
            power_factor: pf,
            power_factor_from_plate: pf_from_plate,
            efficiency: eta,
            efficiency_from_plate: eta_from_plate,
            output: args.output.display().to_string(),
        };
        crate::out::outln!("{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(());
    }
    let eta_note = match (args.efficiency, args.power_factor) {
        (Some(_), _) => "given".to_string(),
        (None, Some(_)) => "implied by the power factor".to_string(),
        (None, None) => format!("assumed: the IE3 minimum for {power_kw:.3} kW"),
    };
    let pf_note = match (args.efficiency, args.power_factor) {
        (None, Some(_)) => "given",
        (Some(_), Some(_)) => "implied by the efficiency; the plate's is not used",
        _ => "implied by the power, voltage, current and efficiency",
    };
    crate::out::outln!(
        "rated point: {power_kw:.3} kW, efficiency {eta:.3} ({eta_note}), power factor {pf:.3} ({pf_note})"
    )?;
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
