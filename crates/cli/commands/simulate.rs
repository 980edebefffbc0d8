//! `motordiag simulate`: run the motor twin and write its phase currents.

use std::path::PathBuf;

use anyhow::{bail, Context as _};
use motordiag_log::{Compression, Layout};

use motordiag_experiment::{voltage_noise_pct, Condition, McapTarget, MotorSpec, Noise};

/// Arguments of `simulate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    about = "Run the motor twin (healthy or with a stator inter-turn fault) and write its phase currents",
    after_help = "Examples:\n  \
        motordiag simulate -o healthy.mcap\n  \
        motordiag simulate -o fault.mcap --fault-fraction 0.05 --fault-resistance-ohm 0.2 \\\n      \
        --supply-hz 30 --noise-pct 0.5 --seed 7\n  \
        motordiag simulate --csv abb.csv --motor abb-2k2 --load const:10\n\n\
        MCAP: topic /motor/currents, one CDR message per sample (--encoding cdr, opens in \
        Foxglove), json, or block; the motor parameters and the condition (supply, load, mu, \
        r_f, noise, seed, software version) are stored as Metadata records. \
        CSV columns: t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a (,va,vb,vc with \
        --with-voltages; SI units; floats written so they read back bit-exact). The run starts in the equivalent-circuit \
        steady state, so every sample is steady state. Outputs appear only when complete."
)]
pub struct Args {
    /// Write the currents to this MCAP file.
    #[arg(short, long, value_name = "OUT.mcap")]
    pub output: Option<PathBuf>,
    /// Write all outputs (currents, speed, torque, fault current) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    pub csv: Option<PathBuf>,
    /// MCAP message layout: cdr (one message per sample), json, or block.
    #[arg(long, default_value = "cdr")]
    pub encoding: Layout,
    /// MCAP chunk compression: zstd, or none (1.5× larger, ~2× faster to write and read).
    #[arg(long, default_value = "zstd", value_name = "zstd|none")]
    pub compression: Compression,
    /// Motor: a preset (`paper-500w`, `abb-2k2`), a .toml/.json file of motor parameters, or
    /// a motor profile from `motordiag calibrate` (its motor's circuit; the supply, load and
    /// noise are still these flags').
    #[arg(long, default_value = "paper-500w", value_name = "PRESET|FILE")]
    pub motor: String,
    /// Supply frequency (Hz); the voltage follows the motor's rated V/f ratio.
    #[arg(long, default_value_t = 50.0, value_name = "HZ")]
    pub supply_hz: f64,
    /// Recorded duration (s).
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub duration_s: f64,
    /// Load: `fan` (the motor preset's fan: k = 1/400 N·m·s/rad for paper-500w, rated
    /// 14.6 N·m at 1436 rpm for abb-2k2), `fan:K` (T = K·ω_m, K in N·m·s/rad) or `const:T`
    /// (T in N·m).
    #[arg(long, default_value = "fan", value_name = "fan|fan:K|const:T")]
    pub load: String,
    /// Fraction μ of the faulted phase's turns shorted, 0..1 (0 = healthy).
    #[arg(long, default_value_t = 0.0, value_name = "MU")]
    pub fault_fraction: f64,
    /// Resistance of the inter-turn short r_f (Ω).
    #[arg(long, default_value_t = 0.2, value_name = "OHM")]
    pub fault_resistance_ohm: f64,
    /// The faulted phase (default: a, unnamed in the label).
    #[arg(long, value_name = "a|b|c")]
    pub fault_phase: Option<motordiag_diagnose::Phase>,
    /// When the fault switches in (s from the first sample; default: from the start).
    #[arg(long, value_name = "S")]
    pub fault_onset_s: Option<f64>,
    /// Standard deviation of the sensor's Gaussian noise on each phase current (A).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "A",
        conflicts_with = "noise_pct"
    )]
    pub noise_std_a: f64,
    /// Sensor noise as a percentage of the healthy motor's peak current at this supply and
    /// load (instead of --noise-std-a).
    #[arg(long, value_name = "PCT")]
    pub noise_pct: Option<f64>,
    /// Supply voltage unbalance |V-|/|V+| (%).
    #[arg(long, default_value_t = 0.0, value_name = "PCT")]
    pub unbalance_pct: f64,
    /// Angle of the negative-sequence voltage relative to the positive sequence (degrees).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    pub unbalance_angle_deg: f64,
    /// ADC step of the current sensor (A); 0 = no quantisation.
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    pub adc_lsb_a: f64,
    /// Output sample rate (Hz).
    #[arg(long, default_value_t = 10_000.0, value_name = "HZ")]
    pub sample_rate_hz: f64,
    /// Seed of the sensor noise (same seed, same bytes).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Record the terminal phase voltages va, vb, vc too (cdr layout; CSV columns va,vb,vc).
    #[arg(long)]
    pub with_voltages: bool,
    /// Voltage sensor noise, % of the phase voltage peak (default 0.5 with --with-voltages).
    #[arg(long, value_name = "PCT", requires = "with_voltages")]
    pub voltage_noise_pct: Option<f64>,
}

/// The motor of `--motor`: a preset or a parameter file, or the calibrated motor of a profile
/// from `motordiag calibrate` (its circuit; supply, load and noise stay the flags').
fn motor(spec: &str) -> anyhow::Result<MotorSpec> {
    let err = match MotorSpec::resolve(spec) {
        Ok(m) => return Ok(m),
        Err(e) => e,
    };
    // Only a regular file of a profile's size is read again (never a FIFO or a device).
    let path = std::path::Path::new(spec);
    let small_file = std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() <= 16 << 20);
    let text = small_file
        .then(|| std::fs::read_to_string(path).ok())
        .flatten();
    match text {
        Some(t) if t.lines().any(|l| l.trim_start().starts_with("[baseline")) => {
            let profile = motordiag_calibrate::MotorProfile::from_toml_str(&t)
                .with_context(|| format!("reading the motor profile {spec}"))?;
            Ok(MotorSpec {
                name: spec.to_string(),
                params: profile.motor,
            })
        }
        _ => Err(err.into()),
    }
}

/// The twin run described by the command line.
pub fn condition(args: &Args) -> anyhow::Result<Condition> {
    Ok(Condition {
        motor: motor(&args.motor)?,
        supply_hz: args.supply_hz,
        load: args.load.parse()?,
        fault_fraction: args.fault_fraction,
        fault_resistance_ohm: args.fault_resistance_ohm,
        fault_phase: args.fault_phase,
        fault_onset_s: args.fault_onset_s,
        noise: match args.noise_pct {
            Some(p) => Noise::PercentOfPeak(p),
            None => Noise::Amperes(args.noise_std_a),
        },
        unbalance_pct: args.unbalance_pct,
        unbalance_angle_deg: args.unbalance_angle_deg,
        adc_lsb_a: args.adc_lsb_a,
        voltage_noise_pct: voltage_noise_pct(args.with_voltages, args.voltage_noise_pct),
        duration_s: args.duration_s,
        sample_rate_hz: args.sample_rate_hz,
        seed: args.seed,
    })
}

/// Runs `simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.output.is_none() && args.csv.is_none() {
        bail!("nothing to write: give -o OUT.mcap and/or --csv OUT.csv");
    }
    let motor = std::path::Path::new(&args.motor);
    let inputs: Vec<&std::path::Path> = Some(motor).filter(|p| p.exists()).into_iter().collect();
    let outputs: Vec<&std::path::Path> = args
        .output
        .iter()
        .chain(&args.csv)
        .map(PathBuf::as_path)
        .collect();
    crate::files::check_distinct(&inputs, &outputs)?;
    let condition = condition(&args)?;
    // Written piece by piece as the twin makes them: memory does not grow with the duration
    // (the layout is checked before anything is simulated).
    let mcap = args.output.as_deref().map(|path| McapTarget {
        path,
        layout: args.encoding,
        compression: args.compression,
    });
    motordiag_experiment::simulate_to_files(&condition, mcap, args.csv.as_deref())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use motordiag_twin::{Load, MotorParams, SimConfig};

    fn build_config(args: &Args) -> anyhow::Result<SimConfig> {
        Ok(condition(args)?.sim_config()?)
    }

    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        args: Args,
    }

    fn parse(argv: &[&str]) -> Args {
        Wrap::try_parse_from(std::iter::once("simulate").chain(argv.iter().copied()))
            .expect("parses")
            .args
    }

    #[test]
    fn defaults_are_the_papers_twin() {
        let cfg = build_config(&parse(&["--csv", "x.csv"])).expect("builds");
        assert_eq!(cfg.motor, MotorParams::paper_500w());
        assert_eq!(cfg.load, Load::default());
        assert_eq!(cfg.supply.frequency_hz, 50.0);
        assert_eq!(cfg.sample_rate_hz, 10_000.0);
        assert!(cfg.fault.is_healthy());
    }
}
