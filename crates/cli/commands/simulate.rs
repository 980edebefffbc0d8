//! `motordiag simulate`: run the motor twin and write its phase currents.

use std::path::PathBuf;

use anyhow::{bail, Context as _};
use motordiag_calibrate::MotorProfile;
use motordiag_log::{Compression, Layout};

use motordiag_experiment::{
    voltage_noise_pct, Condition, Installation, LoadSpec, McapTarget, MotorSpec, Noise,
};

/// Arguments of `simulate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    about = "Run the motor twin (healthy or with a stator inter-turn fault) and write its phase currents",
    after_help = "Examples:\n  \
        motordiag simulate -o healthy.mcap\n  \
        motordiag simulate -o fault.mcap --fault-fraction 0.05 --fault-resistance-ohm 0.2 \\\n      \
        --supply-hz 30 --noise-pct 0.5 --seed 7\n  \
        motordiag simulate --csv abb.csv --motor abb-2k2 --load const:10\n  \
        motordiag simulate -o twin.mcap --motor my-motor.toml --duration-s 10\n\n\
        With --motor PROFILE (from `motordiag calibrate`) the run is that motor at its \
        calibrated operating point: supply frequency, sample rate, load, common unbalance, \
        sensor gains and scale, offsets and noise from the profile, and its recorded \
        interference replayed onto the twin (--no-interference: the twin alone with its supply \
        harmonics); each of these flags given explicitly wins.\n\n\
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
    /// a motor profile from `motordiag calibrate`. A profile brings its motor's operating
    /// point: the calibrated circuit, the mean fitted load (`const:T`), the sensors' gains
    /// (the current scale included: the currents come out in the recordings' units) and
    /// offsets, the common supply unbalance, the supply frequency and sample rate of its
    /// logs, its sensor noise, and its recorded interference replayed in its phase to the
    /// fundamental (in place of the supply harmonics, which it holds; at the recordings'
    /// rate only, else the harmonics). Flags given explicitly win.
    #[arg(long, default_value = "paper-500w", value_name = "PRESET|FILE")]
    pub motor: String,
    /// Supply frequency (Hz; default 50, or the profile's); the voltage follows the motor's
    /// rated V/f ratio.
    #[arg(long, value_name = "HZ")]
    pub supply_hz: Option<f64>,
    /// Recorded duration (s).
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub duration_s: f64,
    /// Load: `fan` (the motor preset's fan: k = 1/400 N·m·s/rad for paper-500w, rated
    /// 14.6 N·m at 1436 rpm for abb-2k2), `fan:K` (T = K·ω_m, K in N·m·s/rad) or `const:T`
    /// (T in N·m). Default `fan`, or the profile's fitted load.
    #[arg(long, value_name = "fan|fan:K|const:T")]
    pub load: Option<String>,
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
    /// Standard deviation of the sensor's Gaussian noise on each phase current (A; default
    /// 0, or the profile's, in the recordings' units).
    #[arg(long, value_name = "A", conflicts_with = "noise_pct")]
    pub noise_std_a: Option<f64>,
    /// Sensor noise as a percentage of the healthy motor's peak current at this supply and
    /// load (instead of --noise-std-a; with a profile, of the peak its sensors record).
    #[arg(long, value_name = "PCT")]
    pub noise_pct: Option<f64>,
    /// Supply voltage unbalance |V-|/|V+| (%; default 0, or the profile's common unbalance
    /// with its angle).
    #[arg(long, value_name = "PCT")]
    pub unbalance_pct: Option<f64>,
    /// Angle of the negative-sequence voltage relative to the positive sequence (degrees;
    /// default 0, or the profile's).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub unbalance_angle_deg: Option<f64>,
    /// ADC step of the current sensor (A); 0 = no quantisation.
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    pub adc_lsb_a: f64,
    /// Output sample rate (Hz; default 10000, or the profile's).
    #[arg(long, value_name = "HZ")]
    pub sample_rate_hz: Option<f64>,
    /// With a profile: the twin alone, with its supply harmonics, without the recorded
    /// interference (noiseless unless --noise-pct or --noise-std-a is given, which
    /// `diagnose` cannot tell; and not what a model from `train --motor` has seen, which may
    /// read it as a fault).
    #[arg(long)]
    pub no_interference: bool,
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

/// The motor of `--motor`: a preset or a parameter file, or a motor profile from
/// `motordiag calibrate` (then also returned, for its operating point).
fn motor(spec: &str) -> anyhow::Result<(MotorSpec, Option<MotorProfile>)> {
    let err = match MotorSpec::resolve(spec) {
        Ok(m) => return Ok((m, None)),
        Err(e) => e,
    };
    // Only a regular file of a profile's size is read again (never a FIFO or a device).
    let path = std::path::Path::new(spec);
    let small_file = std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() <= 64 << 20);
    let text = small_file
        .then(|| std::fs::read_to_string(path).ok())
        .flatten();
    match text {
        Some(t) if t.lines().any(|l| l.trim_start().starts_with("[baseline")) => {
            let profile = crate::pipeline::read_profile(path)?;
            let spec = MotorSpec {
                name: spec.to_string(),
                params: profile.motor.clone(),
                installation: Some(Installation {
                    sensor_gain: profile.sensor.gain,
                    sensor_offset: profile.sensor.offset_a,
                    harmonics: profile.harmonics.clone(),
                    added: None,
                }),
            };
            Ok((spec, Some(profile)))
        }
        _ => Err(err.into()),
    }
}

/// The twin run described by the command line, and the profile of `--motor` if it is one:
/// its operating point fills every flag not given.
pub fn condition(args: &Args) -> anyhow::Result<(Condition, Option<MotorProfile>)> {
    let (motor, profile) = motor(&args.motor)?;
    let p = profile.as_ref();
    let load = match (&args.load, p) {
        (Some(l), _) => l.parse()?,
        (None, Some(p)) => LoadSpec::Given(p.load()),
        (None, None) => LoadSpec::DefaultFan,
    };
    let [u, angle] = p.map_or([0.0, 0.0], |p| p.fit.common_unbalance);
    let noise = match (args.noise_pct, args.noise_std_a) {
        (Some(pct), _) => Noise::PercentOfPeak(pct),
        (None, Some(a)) => Noise::Amperes(a),
        (None, None) => Noise::Amperes(p.map_or(0.0, |p| p.sensor.noise_std_a)),
    };
    let condition = Condition {
        motor,
        supply_hz: args.supply_hz.or(p.map(|p| p.supply_hz)).unwrap_or(50.0),
        load,
        fault_fraction: args.fault_fraction,
        fault_resistance_ohm: args.fault_resistance_ohm,
        fault_phase: args.fault_phase,
        fault_onset_s: args.fault_onset_s,
        noise,
        unbalance_pct: args.unbalance_pct.unwrap_or(100.0 * u),
        unbalance_angle_deg: args.unbalance_angle_deg.unwrap_or(angle.to_degrees()),
        adc_lsb_a: args.adc_lsb_a,
        voltage_noise_pct: voltage_noise_pct(args.with_voltages, args.voltage_noise_pct),
        duration_s: args.duration_s,
        sample_rate_hz: args
            .sample_rate_hz
            .or(p.map(|p| p.sample_rate_hz))
            .unwrap_or(10_000.0),
        seed: args.seed,
    };
    Ok((condition, profile))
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
    let (mut condition, profile) = condition(&args)?;
    // Written piece by piece as the twin makes them: memory does not grow with the duration
    // (the layout is checked before anything is simulated).
    let mcap = args.output.as_deref().map(|path| McapTarget {
        path,
        layout: args.encoding,
        compression: args.compression,
    });
    let replay = match &profile {
        Some(p) if !args.no_interference => {
            // The run's own errors (a zero duration, say) are the flags', reported as
            // without a profile, before the replay measures the twin.
            let cfg = condition.sim_config()?;
            let named = outputs
                .first()
                .copied()
                .unwrap_or(std::path::Path::new("-"));
            motordiag_twin::Simulation::new(&cfg)
                .with_context(|| format!("simulating {}", named.display()))?;
            let replay = p.interference_replay(&cfg).with_context(|| {
                format!("replaying the recorded interference of {}", args.motor)
            })?;
            if replay.is_none() {
                let why = if p.interference.is_empty() {
                    "the profile records no interference".to_string()
                } else if cfg.sample_rate_hz != p.interference.sample_rate_hz {
                    format!(
                        "its interference was recorded at {} Hz, not {} Hz",
                        p.interference.sample_rate_hz, cfg.sample_rate_hz
                    )
                } else {
                    format!(
                        "a run of {} s is too short to align its interference on",
                        cfg.duration_s
                    )
                };
                eprintln!(
                    "warning: {}: {why}; the run is the twin alone, which a model trained for this motor may read as a fault",
                    args.motor
                );
            }
            replay
        }
        _ => None,
    };
    let Some(replay) = replay else {
        motordiag_experiment::simulate_to_files(&condition, mcap, args.csv.as_deref())?;
        return Ok(());
    };
    // The recording holds the supply's harmonics already: the twin's are left out.
    if let Some(inst) = condition.motor.installation.as_mut() {
        inst.harmonics.clear();
        inst.added = Some(format!(
            "the recorded interference of the profile's log 0, in its phase to the fundamental ({})",
            args.motor
        ));
    }
    let mut add =
        |first: usize, out: &mut motordiag_twin::SimOutput| -> motordiag_experiment::Result<()> {
            let [ia, ib, ic] = [&mut out.ia, &mut out.ib, &mut out.ic].map(Vec::as_mut_slice);
            replay.add_to(first, [ia, ib, ic]);
            Ok(())
        };
    motordiag_experiment::simulate_to_files_with(
        &condition,
        mcap,
        args.csv.as_deref(),
        Some(&mut add),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use motordiag_twin::{Load, MotorParams, SimConfig};

    fn build_config(args: &Args) -> anyhow::Result<SimConfig> {
        Ok(condition(args)?.0.sim_config()?)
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

    /// `Condition::new` documents itself as simulate's defaults: a run given no flag is it.
    #[test]
    fn no_flags_give_the_library_default_condition() {
        let (c, profile) = condition(&parse(&["--csv", "x.csv"])).expect("builds");
        assert!(profile.is_none());
        let motor = motordiag_experiment::MotorSpec::resolve("paper-500w").expect("preset");
        assert_eq!(c, Condition::new(motor));
    }
}
