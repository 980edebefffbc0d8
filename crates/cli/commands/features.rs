//! `motordiag features`: per window, the estimated supply, the per-phase fits, the Park
//! modulus statistics, the physics features and the fault-region AMI window.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use motordiag_experiment::{feature_spec, file_windows};
use motordiag_features::{FeatureSet, WindowFeatures};
use serde::Serialize;

use crate::pipeline;

/// Arguments of `features`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag features motor.mcap
  motordiag features motor.mcap --window-s 0.5 --json | jq '.windows[].supply.frequency_hz'

The AMI window holds the auto mutual information of the Park modulus (nats) at lags
location-50 ..= location+50, location = Fs / (2 f), one period of the 2f ripple (paper eq. 10)."
)]
pub struct Args {
    /// MCAP log of three-phase currents.
    pub file: PathBuf,
    /// Window length and hop (s).
    #[arg(long, default_value_t = 1.0)]
    pub window_s: f64,
    /// Supply frequencies searched, LO:HI in Hz (covers 50/60 Hz mains and V/f drives).
    #[arg(long, default_value = "5:120", value_parser = pipeline::parse_supply_range)]
    pub supply_range_hz: (f64, f64),
    /// Machine-readable output (every field of every window).
    #[arg(long)]
    pub json: bool,
}

/// What `features --json` prints.
#[derive(Debug, Serialize)]
pub struct Output {
    /// The file.
    pub path: String,
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Names of the physics features, in [`WindowFeatures::physics`] order.
    pub physics_names: Vec<String>,
    /// Per-window features.
    pub windows: Vec<WindowFeatures>,
}

/// Renders the windows as text.
pub fn render(out: &Output) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} windows at {} Hz",
        out.path,
        out.windows.len(),
        out.sample_rate_hz
    );
    for w in &out.windows {
        let t = w.start_sample as f64 / out.sample_rate_hz;
        let p = &w.supply.phases;
        let _ = writeln!(
            s,
            "\nwindow t = {t:.3} s ({} samples): f = {:.4} Hz",
            w.len_samples, w.supply.frequency_hz
        );
        for (name, ph) in ["a", "b", "c"].iter().zip(p) {
            let _ = writeln!(
                s,
                "  phase {name}: peak {:.5} A, phase {:+.4} rad, offset {:+.5} A, residual rms {:.5} A",
                ph.amplitude, ph.phase_rad, ph.offset, ph.residual_rms
            );
        }
        let m = &w.modulus;
        let _ = writeln!(
            s,
            "  Park modulus: mean {:.5} A, std {:.5} A, min {:.5} A, max {:.5} A",
            m.mean, m.std, m.min, m.max
        );
        for (name, v) in out.physics_names.iter().zip(w.physics()) {
            let _ = writeln!(s, "  {name:<14} {v:.6}");
        }
        let a = &w.ami;
        let _ = writeln!(
            s,
            "  AMI window: location {:.2} lags, lags {:.1}..={:.1}, AMI min {:.4} / max {:.4} nats",
            a.location_lags,
            a.lags.first().copied().unwrap_or(f64::NAN),
            a.lags.last().copied().unwrap_or(f64::NAN),
            a.values.iter().copied().fold(f64::INFINITY, f64::min),
            a.values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
    }
    s
}

/// Runs `features`.
pub fn run(args: Args) -> Result<()> {
    let spec =
        feature_spec(FeatureSet::Ami, args.window_s)?.with_supply_range(args.supply_range_hz);
    let (windows, sample_rate_hz) = file_windows(&args.file, &spec)?;
    let out = Output {
        path: args.file.display().to_string(),
        sample_rate_hz,
        physics_names: FeatureSet::Physics.names(0),
        windows,
    };
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&out)?)?;
    } else {
        crate::out::out!("{}", render(&out))?;
    }
    Ok(())
}
