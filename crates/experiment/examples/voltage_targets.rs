//! Issue 14's targets for the voltage features, measured on twin data.
//!
//! Twin logs of the paper's 500 W motor: supply 30, 35, 40, 45, 50 Hz; unbalance 0, 0.5, 1,
//! 2 % at angles spread by the golden ratio of the seed; 0.5 % current noise and 0.5 % voltage
//! noise (of the peaks); healthy, and μ = 0.5 % and 5 % at r_f = 0.2 and 2 Ω on phases a, b,
//! c; 1 s windows. Prints two measurements:
//!
//! 1. the physics rule without a classifier: a window is faulty when the residual's
//!    significance `dneg_z` exceeds the 99th percentile of the unbalanced healthy windows
//!    (1 % false alarms), the faulted phase from the residual's angle;
//! 2. with `--evaluate`: `evaluate` (grouped 5-fold CV over logs, 1 % false alarms) of the
//!    `physics` (currents only) and `voltage` feature sets on the same logs, written with a
//!    manifest under the output directory.
//!
//! Run: `cargo run -p motordiag-experiment --example voltage_targets -- [OUT_DIR] [--evaluate]
//! [--window-s S] [--fault-s D] [--average-windows K] [--skip-windows J]` (the physics rule on
//! windows of S seconds, default 1; the healthy logs are 10 s and the faulty ones D s long,
//! default 4, so S ≤ D; the unbalance factor averaged over K windows, default 8, 1 for every
//! window on its own; the first J windows of every log left out of the counts, default 0,
//! to count only windows whose average has filled).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use motordiag_classify::ClassifierKind;
use motordiag_diagnose::{FeatureSpec, Phase};
use motordiag_experiment::{
    evaluate, motor_circuit, unbalance_angle_deg, Condition, EvaluateConfig, MotorSpec, NoProgress,
    Noise, Split,
};
use motordiag_features::trim_float;
use motordiag_features::FeatureSet;
use motordiag_log::{Compression, Layout};

const FREQS: [f64; 5] = [30.0, 35.0, 40.0, 45.0, 50.0];
const UNBALANCE: [f64; 4] = [0.0, 0.5, 1.0, 2.0];

/// (μ %, r_f Ω, unbalance %) of a cell of the map.
type CellKey = (String, String, String);
/// (windows, flagged by dneg_z, phase right, flagged by the directional rule).
type CellCount = (usize, usize, usize, usize);

struct Run {
    condition: Condition,
    file: String,
}

fn runs(fault_s: f64) -> Vec<Run> {
    let motor = MotorSpec::resolve("paper-500w").expect("preset");
    let mut out = Vec::new();
    let mut seed = 0u64;
    let mut push = |mu: f64, rf: f64, phase: Option<Phase>, f: f64, u: f64, dur: f64| {
        seed += 1;
        let condition = Condition {
            supply_hz: f,
            fault_fraction: mu,
            fault_resistance_ohm: rf,
            fault_phase: phase,
            noise: Noise::PercentOfPeak(0.5),
            unbalance_pct: u,
            unbalance_angle_deg: unbalance_angle_deg(seed, u),
            voltage_noise_pct: Some(0.5),
            duration_s: dur,
            seed,
            ..Condition::new(motor.clone())
        };
        let file = format!("{}_s{seed}.mcap", condition.label().replace(':', "-"));
        out.push(Run { condition, file });
    };
    for &f in &FREQS {
        for &u in &UNBALANCE {
            for _ in 0..3 {
                push(0.0, 0.2, None, f, u, fault_s.max(10.0));
            }
            for mu in [0.005, 0.05] {
                for rf in [0.2, 2.0] {
                    for ph in [Phase::A, Phase::B, Phase::C] {
                        push(mu, rf, Some(ph), f, u, fault_s);
                    }
                }
            }
        }
    }
    out
}

/// Per window: (run index, dneg_z, the directional statistic, faulted phase from the angle).
fn physics(
    runs: &[Run],
    dir: &std::path::Path,
    write: bool,
    window_s: f64,
    average: usize,
) -> Vec<(usize, f64, f64, usize)> {
    let mut spec = FeatureSpec::new(FeatureSet::Voltage, window_s).with_supply_range((20.0, 60.0));
    spec.config.voltage.average_windows = average;
    let ex = spec.extractor(10_000.0).expect("extractor");
    let mut rows = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let c = &r.condition;
        let circuit = motor_circuit(&c.motor.params, &c.load.resolve(&c.motor)).expect("motor");
        let out = motordiag_twin::simulate(&c.sim_config().expect("config")).expect("simulates");
        let w = ex
            .windows_with_voltages(
                [&out.ia, &out.ib, &out.ic],
                [&out.va, &out.vb, &out.vc],
                &circuit,
                FeatureSet::Voltage,
            )
            .expect("features");
        for w in &w {
            let v = w.voltage.as_ref().expect("voltage features");
            // The largest projection of the normalised residual on the three fault
            // directions 0°, +120°, −120° from V₊ (docs/design.md §9.2).
            let x = v.vector();
            let directional = [0.0f64, 120.0, -120.0]
                .iter()
                .map(|d| {
                    let (s, c) = d.to_radians().sin_cos();
                    x[4] * c + x[5] * s
                })
                .fold(f64::NEG_INFINITY, f64::max);
            rows.push((k, v.residual_z, directional, v.faulted_phase()));
        }
        if write {
            c.write_mcap(out, &dir.join(&r.file), Layout::Cdr, Compression::Zstd)
                .expect("written");
        }
    }
    rows
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let run_eval = args.iter().any(|a| a == "--evaluate");
    let dir = PathBuf::from(
        args.iter()
            .find(|a| !a.starts_with("--") && a.parse::<f64>().is_err())
            .cloned()
            .unwrap_or_else(|| "scratch/voltage_targets".into()),
    );
    std::fs::create_dir_all(&dir).expect("output directory");
    let value = |flag: &str, default: f64| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |w| w.parse().expect("a number after the flag"))
    };
    let window_s = value("--window-s", 1.0);
    let average = value("--average-windows", 8.0) as usize;
    let skip = value("--skip-windows", 0.0) as usize;
    let runs = runs(value("--fault-s", 4.0));
    let mut index = 0;
    let mut last = usize::MAX;
    // (row, window index in its log)
    let indexed: Vec<_> = physics(&runs, &dir, run_eval, window_s, average)
        .into_iter()
        .map(|r| {
            index = if r.0 == last { index + 1 } else { 0 };
            last = r.0;
            (r, index)
        })
        .collect();
    let rows: Vec<_> = indexed
        .iter()
        .filter(|(_, i)| *i >= skip)
        .map(|(r, _)| *r)
        .collect();

    // 1 % false alarms on the unbalanced healthy windows.
    let quantile = |pick: fn(&(usize, f64, f64, usize)) -> f64| {
        let mut healthy: Vec<f64> = rows
            .iter()
            .filter(|(k, ..)| {
                let c = &runs[*k].condition;
                c.fault_fraction == 0.0 && c.unbalance_pct > 0.0
            })
            .map(pick)
            .collect();
        healthy.sort_by(f64::total_cmp);
        let i = ((0.99 * healthy.len() as f64).ceil() as usize).min(healthy.len() - 1);
        (healthy[i], healthy.len())
    };
    let (threshold, n_healthy) = quantile(|r| r.1);
    let (threshold_d, _) = quantile(|r| r.2);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "physics rules at the 99th percentile of {n_healthy} unbalanced healthy windows: dneg_z > {threshold:.3} (flagged), directional > {threshold_d:.3} (flagged_dir)",
    );
    let mut cells: BTreeMap<CellKey, CellCount> = BTreeMap::new();
    for &(k, z, d, ph) in &rows {
        let c = &runs[k].condition;
        let key = (
            trim_float(100.0 * c.fault_fraction),
            if c.fault_fraction == 0.0 {
                "-".into()
            } else {
                trim_float(c.fault_resistance_ohm)
            },
            trim_float(c.unbalance_pct),
        );
        let e = cells.entry(key).or_default();
        e.0 += 1;
        if z > threshold {
            e.1 += 1;
        }
        if d > threshold_d {
            e.3 += 1;
        }
        if c.fault_phase.map(Phase::index) == Some(ph) {
            e.2 += 1;
        }
    }
    let _ = writeln!(
        s,
        "mu_% rf_ohm unbalance_% windows flagged flagged_dir phase_right"
    );
    for ((mu, rf, u), (n, flagged, right, flagged_d)) in &cells {
        let phase = if mu == "0" {
            "-".to_string()
        } else {
            format!("{:.3}", *right as f64 / *n as f64)
        };
        let _ = writeln!(
            s,
            "{mu:>4} {rf:>6} {u:>11} {n:>7} {:>7.3} {:>11.3} {phase:>11}",
            *flagged as f64 / *n as f64,
            *flagged_d as f64 / *n as f64
        );
    }
    // Per window index: μ = 0.5 %, r_f = 0.2 Ω flagged, and healthy (unbalanced) flagged.
    let _ = writeln!(
        s,
        "window_index mu0.5_rf0.2_windows flagged flagged_dir healthy_unbalanced_flagged"
    );
    let mut by_index: BTreeMap<usize, [usize; 5]> = BTreeMap::new();
    for &((k, z, d, _), i) in &indexed {
        let c = &runs[k].condition;
        let e = by_index.entry(i).or_default();
        if c.fault_fraction == 0.005 && c.fault_resistance_ohm == 0.2 {
            e[0] += 1;
            e[1] += usize::from(z > threshold);
            e[2] += usize::from(d > threshold_d);
        } else if c.fault_fraction == 0.0 && c.unbalance_pct > 0.0 {
            e[3] += 1;
            e[4] += usize::from(z > threshold);
        }
    }
    for (i, e) in &by_index {
        let r = |a: usize, b: usize| a as f64 / b.max(1) as f64;
        let _ = writeln!(
            s,
            "{i:>12} {:>18} {:>7.3} {:>11.3} {:>26.3}",
            e[0],
            r(e[1], e[0]),
            r(e[2], e[0]),
            r(e[4], e[3])
        );
    }
    print!("{s}");

    if run_eval {
        let mut csv = String::from(
            "path,label,group,supply_hz,fault_fraction,fault_resistance_ohm,noise_pct,unbalance_pct,unbalance_angle_deg,seed\n",
        );
        for r in &runs {
            let c = &r.condition;
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},0.5,{},{},{}",
                r.file,
                c.label(),
                r.file,
                trim_float(c.supply_hz),
                trim_float(c.fault_fraction),
                if c.fault_fraction == 0.0 {
                    String::new()
                } else {
                    trim_float(c.fault_resistance_ohm)
                },
                trim_float(c.unbalance_pct),
                trim_float(c.unbalance_angle_deg),
                c.seed
            );
        }
        let manifest = dir.join("manifest.csv");
        std::fs::write(&manifest, csv).expect("manifest");
        let ev = evaluate(
            &EvaluateConfig {
                manifest,
                test: None,
                cv: 5,
                splits: vec![Split::Cv],
                classifiers: vec![ClassifierKind::Svm],
                features: vec![FeatureSet::Physics, FeatureSet::Voltage],
                window_s: 1.0,
                supply_range_hz: (20.0, 60.0),
                false_alarm: 0.01,
                seed: 1,
            },
            &NoProgress,
        )
        .expect("evaluates");
        // Table 1 of the run (the binary's `evaluate` prints it in full).
        for r in &ev.rows {
            let m = &r.report.metrics;
            println!(
                "{} on {} features, split {}: accuracy {:.2} %, balanced accuracy {:.2} %",
                r.report.classifier.name(),
                r.features,
                r.split,
                100.0 * m.accuracy,
                100.0 * m.balanced_accuracy
            );
        }
    }
}
