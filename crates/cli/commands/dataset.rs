//! `motordiag dataset`: a grid of labelled twin runs written as MCAP logs plus `manifest.csv`.

use std::path::PathBuf;

use anyhow::Result;
use motordiag_experiment::{voltage_noise_pct, DatasetConfig};
use motordiag_log::Layout;

use crate::pipeline::Bar;

/// Arguments of `dataset`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag dataset -o data/                       # the paper's grid at 0.5 % noise
  motordiag dataset -o data/ --fault-resistances-ohm 0.2 --noise-pct 0.1
  motordiag dataset -o data/ --unbalance-pct 0,1 --seeds 5
  motordiag dataset -o data/ --supply-hz 50,60 --sample-rate-hz 1000,2000,5000,10000

Healthy runs are repeated once per fault resistance so that classes stay balanced. Each run
is one MCAP log named after its condition; an interrupted run continues where it stopped
(a log there is kept when it reads whole and holds the requested condition, else redone)."
)]
pub struct Args {
    /// Output folder (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Motor preset (paper-500w, abb-2k2) or a .toml/.json parameter file.
    #[arg(long, default_value = "paper-500w")]
    pub motor: String,
    /// Supply frequencies (Hz), V/f.
    #[arg(long, value_delimiter = ',', default_value = "20,30,40,50")]
    pub supply_hz: Vec<f64>,
    /// Fault fractions μ (0 = healthy).
    #[arg(long, value_delimiter = ',', default_value = "0,0.005,0.05,0.1")]
    pub fault_fractions: Vec<f64>,
    /// Fault resistances r_f (Ω).
    #[arg(long, value_delimiter = ',', default_value = "0.2,1,5")]
    pub fault_resistances_ohm: Vec<f64>,
    /// Faulted phases, e.g. a,b,c (default: phase a, unnamed in the labels); given, labels
    /// carry the phase (b:mu5).
    #[arg(long, value_delimiter = ',')]
    pub fault_phases: Vec<motordiag_diagnose::Phase>,
    /// Loads: fan (the motor's default), fan:K or const:T.
    #[arg(long, value_delimiter = ',', default_value = "fan")]
    pub loads: Vec<String>,
    /// Sensor noise levels, % of the healthy peak current.
    #[arg(long, value_delimiter = ',', default_value = "0.5")]
    pub noise_pct: Vec<f64>,
    /// Supply voltage unbalance levels |V-|/|V+| (%).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub unbalance_pct: Vec<f64>,
    /// Number of noise seeds per condition (seeds 0..N, offset by --seed-offset).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// First seed.
    #[arg(long, default_value_t = 0)]
    pub seed_offset: u64,
    /// Duration of each run (s).
    #[arg(long, default_value_t = 2.0)]
    pub duration_s: f64,
    /// Output sample rates (Hz), a grid axis like --supply-hz; logs at a rate other than
    /// 10000 carry it in their names (_fs1000).
    #[arg(
        long,
        visible_alias = "sample-rates-hz",
        value_delimiter = ',',
        default_value = "10000"
    )]
    pub sample_rate_hz: Vec<f64>,
    /// Message layout of the logs [default: block (most compact and fastest); cdr with
    /// --with-voltages, the only layout that holds them].
    #[arg(long)]
    pub encoding: Option<Layout>,
    /// Record the terminal phase voltages va, vb, vc too.
    #[arg(long)]
    pub with_voltages: bool,
    /// Voltage sensor noise, % of the phase voltage peak (default 0.5 with --with-voltages).
    #[arg(long, value_name = "PCT", requires = "with_voltages")]
    pub voltage_noise_pct: Option<f64>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Machine-readable output: the summary (logs written, kept, redone) and the manifest,
    /// as JSON.
    #[arg(long)]
    pub json: bool,
}

impl Args {
    /// The library's configuration of this grid.
    pub fn config(&self) -> DatasetConfig {
        DatasetConfig {
            output: self.output.clone(),
            motor: self.motor.clone(),
            supply_hz: self.supply_hz.clone(),
            fault_fractions: self.fault_fractions.clone(),
            fault_resistances_ohm: self.fault_resistances_ohm.clone(),
            fault_phases: self.fault_phases.clone(),
            loads: self.loads.clone(),
            noise_pct: self.noise_pct.clone(),
            unbalance_pct: self.unbalance_pct.clone(),
            seeds: self.seeds,
            seed_offset: self.seed_offset,
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz.clone(),
            encoding: (self.encoding).unwrap_or(DatasetConfig::default_layout(self.with_voltages)),
            voltage_noise_pct: voltage_noise_pct(self.with_voltages, self.voltage_noise_pct),
        }
    }
}

/// Runs `dataset`.
pub fn run(args: Args) -> Result<()> {
    let (manifest, summary) =
        motordiag_experiment::generate(&args.config(), &Bar::new(args.quiet))?;
    if args.json {
        let report = serde_json::json!({
            "logs": summary.written + summary.kept,
            "new": summary.written - summary.redone,
            "kept": summary.kept,
            "redone": summary.redone,
            "manifest": manifest.display().to_string(),
        });
        crate::out::outln!("{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        crate::out::outln!(
            "dataset: {}; manifest {}",
            crate::text::dataset_summary(&summary),
            manifest.display()
        )?;
    }
    Ok(())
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

    #[test]
    fn command_line_defaults_are_the_librarys() {
        let args = Wrap::try_parse_from(["dataset", "-o", "data"])
            .expect("parses")
            .args;
        let want = DatasetConfig {
            output: PathBuf::from("data"),
            ..DatasetConfig::default()
        };
        assert_eq!(args.config(), want);
    }
}
