//! `motordiag simulate`: run the motor twin and write its phase currents.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use motordiag_twin::{Fault, Load, MotorParams, SensorModel, SimConfig, SimOutput, Supply};

/// Arguments of `simulate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    about = "Run the motor twin (healthy or with a stator inter-turn fault) and write its phase currents",
    after_help = "Examples:\n  \
        motordiag simulate --csv healthy.csv\n  \
        motordiag simulate --csv fault.csv --fault-fraction 0.05 --fault-resistance-ohm 0.2 \\\n      \
        --supply-hz 30 --noise-std-a 0.005 --seed 7\n  \
        motordiag simulate --csv abb.csv --motor abb-2k2 --load const:10\n\n\
        CSV columns: t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a (SI units; floats \
        written so they read back bit-exact). The run starts in the equivalent-circuit \
        steady state, so every sample is steady state."
)]
pub struct Args {
    /// Write the samples to this CSV file (written to OUT.tmp, renamed on success).
    #[arg(long, value_name = "OUT.csv")]
    pub csv: Option<PathBuf>,
    /// Motor: a preset (`paper-500w`, `abb-2k2`) or a .toml/.json file of motor parameters.
    #[arg(long, default_value = "paper-500w", value_name = "PRESET|FILE")]
    pub motor: String,
    /// Supply frequency (Hz); the voltage follows the motor's rated V/f ratio.
    #[arg(long, default_value_t = 50.0, value_name = "HZ")]
    pub supply_hz: f64,
    /// Recorded duration (s).
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub duration_s: f64,
    /// Load: `preset` (the motor preset's fan: k = 1/400 N·m·s/rad for paper-500w, rated
    /// 14.6 N·m at 1436 rpm for abb-2k2), `fan:K` (T = K·ω_m, K in N·m·s/rad) or `const:T`
    /// (T in N·m).
    #[arg(long, default_value = "preset", value_name = "preset|fan:K|const:T")]
    pub load: String,
    /// Fraction μ of phase a's turns shorted, 0..1 (0 = healthy).
    #[arg(long, default_value_t = 0.0, value_name = "MU")]
    pub fault_fraction: f64,
    /// Resistance of the inter-turn short r_f (Ω).
    #[arg(long, default_value_t = 0.2, value_name = "OHM")]
    pub fault_resistance_ohm: f64,
    /// Standard deviation of the sensor's Gaussian noise on each phase current (A).
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    pub noise_std_a: f64,
    /// ADC step of the current sensor (A); 0 = no quantisation.
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    pub adc_lsb_a: f64,
    /// Output sample rate (Hz).
    #[arg(long, default_value_t = 10_000.0, value_name = "HZ")]
    pub sample_rate_hz: f64,
    /// Seed of the sensor noise (same seed, same bytes).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// The motor named by `--motor` and the load its preset implies.
fn motor_and_preset_load(spec: &str) -> anyhow::Result<(MotorParams, Load)> {
    match spec {
        "paper-500w" => Ok((MotorParams::paper_500w(), Load::default())),
        "abb-2k2" => Ok((MotorParams::abb_2k2(), Load::abb_2k2_rated_fan())),
        path => {
            let p = Path::new(path);
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            if ext != "toml" && ext != "json" {
                bail!(
                    "unknown motor `{path}`: use a preset (paper-500w, abb-2k2) or a .toml/.json \
                     file of motor parameters"
                );
            }
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading motor parameters from {path}"))?;
            let motor = if ext == "toml" {
                MotorParams::from_toml_str(&text)
            } else {
                MotorParams::from_json_str(&text)
            }
            .with_context(|| format!("reading motor parameters from {path}"))?;
            Ok((motor, Load::default()))
        }
    }
}

/// Parses `--load`.
fn parse_load(spec: &str, preset: Load) -> anyhow::Result<Load> {
    let number = |v: &str| {
        v.parse::<f64>()
            .with_context(|| format!("`--load {spec}`: `{v}` is not a number"))
    };
    match spec.split_once(':') {
        None if spec == "preset" || spec == "fan" => Ok(preset),
        Some(("fan", k)) => Ok(Load::Fan {
            coefficient_nm_s_per_rad: number(k)?,
        }),
        Some(("const", t)) => Ok(Load::Constant {
            torque_nm: number(t)?,
        }),
        _ => bail!("`--load {spec}`: expected `preset`, `fan:K` (N·m·s/rad) or `const:T` (N·m)"),
    }
}

/// Builds the twin configuration from the command line (reused by other outputs).
pub fn build_config(args: &Args) -> anyhow::Result<SimConfig> {
    let (motor, preset_load) = motor_and_preset_load(&args.motor)?;
    Ok(SimConfig {
        motor,
        supply: Supply {
            frequency_hz: args.supply_hz,
            ..Supply::default()
        },
        load: parse_load(&args.load, preset_load)?,
        fault: Fault {
            fraction: args.fault_fraction,
            resistance_ohm: args.fault_resistance_ohm,
        },
        sensor: SensorModel {
            noise_std_a: args.noise_std_a,
            adc_lsb_a: args.adc_lsb_a,
            seed: args.seed,
        },
        duration_s: args.duration_s,
        sample_rate_hz: args.sample_rate_hz,
        ..SimConfig::default()
    })
}

/// Renders the samples as CSV (header plus one row per sample; `{}` of an f64 is the
/// shortest text that parses back to the same bits).
fn write_csv(out: &SimOutput, w: &mut impl Write) -> std::io::Result<()> {
    writeln!(w, "t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a")?;
    for k in 0..out.len() {
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            out.time_s(k),
            out.ia[k],
            out.ib[k],
            out.ic[k],
            out.speed_rad_s[k],
            out.torque_nm[k],
            out.fault_current_a[k]
        )?;
    }
    Ok(())
}

/// Writes to `path` + `.tmp` in the same folder, then renames onto `path`.
fn write_atomically(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = (|| -> std::io::Result<()> {
        let mut w = BufWriter::new(std::fs::File::create(&tmp)?);
        f(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    Ok(())
}

/// Runs `simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Some(csv) = &args.csv else {
        bail!("nothing to write: give `--csv OUT.csv`");
    };
    let cfg = build_config(&args)?;
    let out = motordiag_twin::simulate(&cfg).context("running the motor twin")?;
    write_atomically(csv, |w| write_csv(&out, w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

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

    #[test]
    fn loads_and_motors_parse() {
        let a = parse(&[
            "--motor",
            "abb-2k2",
            "--load",
            "const:5",
            "--fault-fraction",
            "0.05",
        ]);
        let cfg = build_config(&a).expect("builds");
        assert_eq!(cfg.load, Load::Constant { torque_nm: 5.0 });
        assert_eq!(cfg.motor, MotorParams::abb_2k2());
        assert_eq!(cfg.fault.fraction, 0.05);
        let preset = build_config(&parse(&["--motor", "abb-2k2"])).expect("builds");
        assert_eq!(preset.load, Load::abb_2k2_rated_fan());
        let fan = parse_load("fan:0.0025", Load::default()).expect("parses");
        assert_eq!(
            fan,
            Load::Fan {
                coefficient_nm_s_per_rad: 0.0025
            }
        );
        let e = parse_load("spring:3", Load::default()).expect_err("unknown kind");
        assert!(e.to_string().contains("fan:K"), "{e}");
        let e = parse_load("fan:abc", Load::default()).expect_err("not a number");
        assert!(e.to_string().contains("abc"), "{e}");
        let e = build_config(&parse(&["--motor", "nope"])).expect_err("unknown motor");
        assert!(e.to_string().contains("paper-500w"), "{e}");
    }

    #[test]
    fn csv_round_trips_floats_exactly() {
        let cfg = SimConfig {
            duration_s: 0.002,
            ..SimConfig::default()
        };
        let out = motordiag_twin::simulate(&cfg).expect("runs");
        let mut buf = Vec::new();
        write_csv(&out, &mut buf).expect("writes");
        let text = String::from_utf8(buf).expect("utf8");
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a")
        );
        for (k, line) in lines.enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("float")).collect();
            assert_eq!(v[1].to_bits(), out.ia[k].to_bits());
            assert_eq!(v[4].to_bits(), out.speed_rad_s[k].to_bits());
        }
    }
}
