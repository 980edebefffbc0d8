//! The nameplate → calibrate → train → diagnose flow measured on twin logs made to look real:
//! for each motor, known only by its nameplate, four healthy logs → [`calibrate`] →
//! [`train_for_motor`] → diagnose held-out logs (healthy ones, and faults of 10–40 % of a
//! random phase's turns switched on at a random time).
//!
//! The "real" motors differ from their nameplate twins: magnetising inductance and
//! resistances off by up to ±15 %, per-phase sensor gains off by 1.5–4 %, stator leakage
//! and resistance mismatch of up to 14 %, a 6–10 % 5th and a 0.5–1.5 % 7th supply harmonic, 1 % sensor noise (of
//! the peak current), 60 Hz, 1 kHz. Nothing of this is told to the calibration.
//!
//! ```sh
//! cargo run --release -p motordiag-calibrate --example realistic [LOGS_PER_CLASS]
//! ```

use motordiag_calibrate::{calibrate, train_for_motor, CalibrationConfig, MotorTraining};
use motordiag_diagnose::{Diagnoser, Verdict};
use motordiag_twin::{
    simulate, Connection, Fault, Harmonic, Load, MotorParams, Nameplate, Phase, SensorModel,
    SimConfig, SimOutput, StatorAsymmetry, Supply,
};

/// A small deterministic generator (SplitMix64), so that the example needs no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn plates() -> Vec<Nameplate> {
    let p = |power_kw, voltage_v, current_a, speed_rpm, pf, eta| Nameplate {
        power_kw,
        voltage_v,
        current_a,
        speed_rpm,
        supply_hz: 60.0,
        poles: Some(4),
        connection: Connection::Star,
        power_factor: Some(pf),
        efficiency: Some(eta),
        inertia_kg_m2: None,
    };
    vec![
        p(0.37, 230.0, 1.6, 1720.0, 0.70, 0.80),
        p(0.75, 460.0, 1.5, 1740.0, 0.74, 0.855),
        p(2.2, 460.0, 3.8, 1755.0, 0.80, 0.895),
    ]
}

/// One motor as it really is, unknown to the calibration.
struct RealMotor {
    params: MotorParams,
    gain: [f64; 3],
    torque_nm: f64,
    harmonics: Vec<Harmonic>,
}

impl RealMotor {
    fn run(&self, fault: Fault, seed: u64, duration_s: f64, fs: f64) -> SimOutput {
        let cfg = SimConfig {
            motor: self.params.clone(),
            supply: Supply {
                frequency_hz: 60.0,
                harmonics: self.harmonics.clone(),
                ..Supply::default()
            },
            load: Load::Constant {
                torque_nm: self.torque_nm,
            },
            fault,
            sensor: SensorModel {
                gain: self.gain,
                seed,
                ..SensorModel::default()
            },
            duration_s,
            sample_rate_hz: fs,
            ..SimConfig::default()
        };
        // 1 % noise of this motor's peak current.
        let clean = simulate(&cfg).expect("the twin runs");
        let peak = clean.ia.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let cfg = SimConfig {
            sensor: SensorModel {
                noise_std_a: 0.01 * peak,
                ..cfg.sensor
            },
            ..cfg
        };
        simulate(&cfg).expect("the twin runs")
    }
}

fn main() {
    let per_class: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let fs = 1000.0;
    let mut rng = Rng(7);
    let (mut tp, mut faults, mut fp, mut healthy, mut phase_ok) = (0, 0, 0, 0, 0);
    let mut onset_err = Vec::new();
    for (m, plate) in plates().iter().enumerate() {
        let nominal = MotorParams::from_nameplate(plate).expect("a valid plate");
        let rated = plate.rated_torque_nm().expect("rated torque");
        let mut params = nominal.clone();
        params.magnetizing_h *= rng.uniform(0.85, 1.15);
        params.stator_resistance_ohm *= rng.uniform(0.85, 1.15);
        params.rotor_resistance_ohm *= rng.uniform(0.85, 1.15);
        params.asymmetry = StatorAsymmetry {
            resistance_rel: [0.05, -0.01, -0.04],
            leakage_rel: [-0.12, 0.14, -0.02],
        };
        let real = RealMotor {
            params,
            gain: [
                1.0 + rng.uniform(0.015, 0.04),
                1.0 - rng.uniform(0.015, 0.04),
                1.0 + rng.uniform(-0.01, 0.01),
            ],
            torque_nm: rng.uniform(0.3, 0.9) * rated,
            harmonics: vec![
                Harmonic {
                    order: 5,
                    fraction: rng.uniform(0.06, 0.10),
                    phase_rad: rng.uniform(-3.0, 3.0),
                },
                Harmonic {
                    order: 7,
                    fraction: rng.uniform(0.005, 0.015),
                    phase_rad: rng.uniform(-3.0, 3.0),
                },
            ],
        };
        // Four healthy logs of 5 s: the calibration's only input besides the nameplate.
        let logs: Vec<SimOutput> = (0..4)
            .map(|s| real.run(Fault::healthy(), 100 * m as u64 + s, 5.0, fs))
            .collect();
        let slices: Vec<(f64, [&[f64]; 3])> = logs
            .iter()
            .map(|o| (fs, [&o.ia[..], &o.ib[..], &o.ic[..]]))
            .collect();
        let profile =
            calibrate(&nominal, &slices, &CalibrationConfig::default()).expect("calibrates");
        let model = train_for_motor(&profile, &MotorTraining::default()).expect("trains");
        let fifth = motordiag_calibrate::measure_log(slices[0].1, fs, (5.0, 120.0), 0)
            .ok()
            .and_then(|m| m.harmonics.iter().find(|h| h.0 == 5).map(|h| h.1))
            .unwrap_or(f64::NAN);
        println!(
            "motor {m}: {} kW; healthy negative sequence {:.2} % (calibrated twin {:.2} %), 5th harmonic current {:.1} % of the fundamental, load {:.2} N·m (true {:.2}), {} harmonics fitted",
            plate.power_kw,
            100.0 * profile.fit.measured_negative_sequence,
            100.0 * profile.fit.fitted_negative_sequence,
            100.0 * fifth,
            profile.load_torque_nm.iter().sum::<f64>() / 4.0,
            real.torque_nm,
            profile.harmonics.len()
        );
        let rs = real.params.stator_resistance_ohm;
        for k in 0..2 * per_class {
            let faulty = k % 2 == 1;
            let (fault, onset, phase) = if faulty {
                let phase = [Phase::A, Phase::B, Phase::C][(rng.next() * 3.0) as usize % 3];
                let onset = rng.uniform(2.0, 8.0);
                let fault = Fault {
                    onset_s: Some(onset),
                    ..Fault::on(phase, rng.uniform(0.10, 0.40), rng.uniform(0.1, 1.0) * rs)
                };
                (fault, onset, Some(phase))
            } else {
                (Fault::healthy(), 0.0, None)
            };
            let out = real.run(fault, 10_000 + 1000 * m as u64 + k as u64, 12.0, fs);
            let mut d = Diagnoser::new(&model, fs).expect("a diagnoser");
            d.push(&out.ia, &out.ib, &out.ic).expect("equal lengths");
            let v = d.finish();
            let flagged = v.verdict.is_fault() == Some(true);
            if !faulty {
                healthy += 1;
                fp += usize::from(flagged);
                continue;
            }
            faults += 1;
            if !flagged {
                continue;
            }
            tp += 1;
            if let (Verdict::Fault { phase: Some(p), .. }, Some(want)) = (&v.verdict, phase) {
                if p.name() == ["a", "b", "c"][want.index()] {
                    phase_ok += 1;
                }
            }
            if let Some(t) = v.onset_s {
                onset_err.push(t - onset);
            }
        }
    }
    let mean_onset = onset_err.iter().sum::<f64>() / onset_err.len().max(1) as f64;
    println!(
        "per log: detection {tp}/{faults} = {:.1} %, false alarms {fp}/{healthy} = {:.1} %, phase right in {phase_ok}/{tp} = {:.1} % of flagged faults, onset reported {mean_onset:+.2} s after the switch-in on average",
        100.0 * tp as f64 / faults.max(1) as f64,
        100.0 * fp as f64 / healthy.max(1) as f64,
        100.0 * phase_ok as f64 / tp.max(1) as f64,
    );
}
