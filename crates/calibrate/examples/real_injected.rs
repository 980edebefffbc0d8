//! The real motor of `tests/data/real/` with faults injected: calibrated on two of its
//! healthy recordings, its model then diagnoses the third recording as it is, and the same
//! recording with a twin fault added for part of it. The fault's currents are the calibrated
//! twin's, faulty minus healthy (sensor gains and scale included), turned to the recording's
//! fundamental phase, so that the fault sits on the real interference, drift and sensors.
//! This is not a recorded fault: it measures the diagnosis on real healthy currents, with the
//! twin's idea of what a fault adds.
//!
//! ```sh
//! cargo run --release -p motordiag-calibrate --example real_injected [RESISTANCE_REL]
//! ```
//!
//! `RESISTANCE_REL` is the fault resistance in multiples of the stator resistance (default
//! 0.1: a near-bolted short). For each left-out recording, each phase and μ = 10, 20, 30,
//! 40 %, the fault is on for 1.5, 2.5 and 3.5 s from a start spread over the 5 s log.

use std::path::Path;

use motordiag_calibrate::{
    calibrate_with_holdout, train_for_motor, CalibrationConfig, HealthyLog, MotorTraining,
};
use motordiag_diagnose::{Diagnoser, Verdict};
use motordiag_twin::{Connection, Fault, MotorParams, Nameplate, Phase};

fn read_csv(path: &Path) -> [Vec<f64>; 3] {
    let text = std::fs::read_to_string(path).expect("the recording reads");
    let mut out: [Vec<f64>; 3] = Default::default();
    for line in text.lines() {
        for (k, v) in line.split(',').enumerate().take(3) {
            out[k].push(v.trim().parse().expect("a number"));
        }
    }
    out
}

fn main() {
    let rf_rel: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0.1);
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/real");
    let logs: Vec<[Vec<f64>; 3]> = ["healthy_001", "healthy_002", "healthy_003"]
        .iter()
        .map(|n| read_csv(&data.join(format!("{n}.csv"))))
        .collect();
    let plate = Nameplate {
        power_kw: 0.56,
        voltage_v: 230.0,
        current_a: 3.0,
        speed_rpm: 1725.0,
        supply_hz: 60.0,
        poles: Some(4),
        connection: Connection::Star,
        power_factor: None,
        efficiency: None,
        inertia_kg_m2: None,
    };
    let motor = MotorParams::from_nameplate(&plate).expect("a valid plate");
    let fs = 1000.0;
    let training = MotorTraining::default();
    let (mut healthy_ok, mut healthy_n) = (0, 0);
    let (mut tp, mut n_faults, mut phase_ok) = (0, 0, 0);
    let mut by_mu = [(0usize, 0usize); 4];
    for left in 0..3 {
        let cal: Vec<HealthyLog<'_>> = (0..3)
            .filter(|&i| i != left)
            .map(|i| HealthyLog {
                sample_rate_hz: fs,
                phases: [&logs[i][0][..], &logs[i][1][..], &logs[i][2][..]],
            })
            .collect();
        let profile =
            calibrate_with_holdout(&motor, &cal, &CalibrationConfig::default(), &training)
                .expect("calibrates");
        let model = train_for_motor(&profile, &training).expect("trains");
        let diagnose = |x: &[Vec<f64>; 3]| {
            let mut d = Diagnoser::new(&model, fs).expect("a diagnoser");
            d.push(&x[0], &x[1], &x[2]).expect("equal lengths");
            d.finish()
        };
        let base = &logs[left];
        let v = diagnose(base);
        healthy_n += 1;
        healthy_ok += usize::from(v.verdict.is_fault() == Some(false) && v.fault_windows == 0);
        println!(
            "left out {left}: as recorded {} ({} of {} windows fault), threshold {:.3}",
            v.verdict.class().unwrap_or("cannot tell"),
            v.fault_windows,
            v.decided,
            profile.fault_probability.unwrap_or(f64::NAN)
        );
        let n = base[0].len();
        let phase0 = motordiag_features::fit_tone(&base[0][..1000], fs, profile.supply_hz)
            .expect("a tone")
            .phase_rad;
        let rs = profile.motor.stator_resistance_ohm;
        let mut k = 0usize;
        for (pi, phase) in [Phase::A, Phase::B, Phase::C].into_iter().enumerate() {
            for (mi, mu) in [0.1, 0.2, 0.3, 0.4].into_iter().enumerate() {
                for on_for in [1.5, 2.5, 3.5] {
                    k += 1;
                    let start = (5.0 - on_for) * ((k as f64 * 0.618_033_988_75).fract());
                    let delta = profile
                        .fault_added_currents(
                            Fault::on(phase, mu, rf_rel * rs),
                            (start, start + on_for),
                            n,
                            phase0,
                        )
                        .expect("the twin runs");
                    let x: [Vec<f64>; 3] = std::array::from_fn(|c| {
                        base[c].iter().zip(&delta[c]).map(|(a, b)| a + b).collect()
                    });
                    let v = diagnose(&x);
                    if std::env::var_os("REAL_INJECTED_MISSES").is_some()
                        && v.verdict.is_fault() != Some(true)
                    {
                        let marks: String = v
                            .per_window
                            .iter()
                            .map(|w| match w.verdict.is_fault() {
                                Some(true) => 'F',
                                Some(false) => '.',
                                None => '?',
                            })
                            .collect();
                        println!(
                            "  missed {phase:?} mu {mu} on {start:.2}-{:.2} s: {marks}",
                            start + on_for
                        );
                    }
                    n_faults += 1;
                    by_mu[mi].1 += 1;
                    if v.verdict.is_fault() == Some(true) {
                        tp += 1;
                        by_mu[mi].0 += 1;
                        if let Verdict::Fault { phase: Some(p), .. } = &v.verdict {
                            let right = p.name() == ["a", "b", "c"][pi];
                            phase_ok += usize::from(right);
                            if !right && std::env::var_os("REAL_INJECTED_MISSES").is_some() {
                                println!(
                                    "  phase {phase:?} mu {mu} on {start:.2}-{:.2} s read as {}",
                                    start + on_for,
                                    p.name()
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    println!(
        "healthy recordings left out: {healthy_ok}/{healthy_n} healthy with no fault window; injected faults (r_f = {rf_rel} Rs, on 1.5-3.5 s of 5 s): {tp}/{n_faults} flagged, phase right in {phase_ok}/{tp}; by mu 10/20/30/40 %: {}",
        by_mu
            .iter()
            .map(|(a, b)| format!("{a}/{b}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
