//! The nameplate → calibrate → train → diagnose flow measured on twin logs made to look like
//! a real test bench's: for each motor, known only by its nameplate and the load it was
//! recorded at, three healthy 5 s logs → [`calibrate_with_holdout`] → [`train_for_motor`] →
//! diagnose held-out 5 s logs (healthy ones, and faults of 10–40 % of a random phase's turns
//! switched on for 1.5–3.5 s of the log).
//!
//! The "real" motors differ from their nameplate twins (nothing of this is told to the
//! calibration):
//! - magnetising inductance and resistances off by up to ±15 %;
//! - per-phase sensor gains off by 1.5–4 % (and moved by up to 1 % between recordings), an
//!   unknown current scale of 0.5–2 recording units per ampere;
//! - interference the d-q twin cannot make: 6–9 discrete lines at frequencies that are not
//!   harmonics of the supply, 15 Hz or more from the nearest (among them a pair f_x ± f, a modulation locked to the
//!   fundamental, and lines above Nyquist folded back as a DAQ without anti-alias filter
//!   does), summing to 30–50 % of the fundamental (RMS·√2), their amplitudes moving by
//!   ±10 % between recordings; a 6–10 % 5th and a 0.5–1.5 % 7th supply harmonic; 1 %
//!   sensor noise;
//! - a supply unbalance that changes between recordings: each recording's own, moving the
//!   healthy I−/I+ by 1–4 % of I+ from the motor's common value;
//! - 60 Hz, 1 kHz; motors unloaded (as the shared real bench) or at 30–90 % of rated torque,
//!   stated to the calibration as a user of a test bench knows it.
//!
//! The fault's switch-off is made by joining the faulty run to the healthy one of the same
//! seed at the end time (the loop's current stops at once; a real switch opens within a
//! cycle).
//!
//! ```sh
//! cargo run --release -p motordiag-calibrate --example realistic [LOGS_PER_CLASS [SEED]]
//! ```

use motordiag_calibrate::{
    calibrate_with_holdout, fault_signature, healthy_drift_floor, train_for_motor,
    CalibrationConfig, HealthyLog, MotorTraining,
};
use motordiag_diagnose::{Diagnoser, LogVerdict, Verdict};
use motordiag_twin::{
    negative_sequence_admittance, operating_point, simulate, Connection, Fault, Harmonic, Load,
    MotorParams, Nameplate, Phase, SensorModel, SimConfig, Supply,
};

// The motors' and recordings' draws are splitmix64's, as `docs/results.md` section M's figures
// were measured on them (see the file for why not rand_chacha).
#[path = "../../../benches/common/splitmix64.rs"]
mod splitmix64;

/// Uniform draws for the example, on [`splitmix64::SplitMix64`].
struct Rng(splitmix64::SplitMix64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0.next_f64()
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
        p(0.56, 230.0, 3.0, 1725.0, 0.72, 0.82),
        p(2.2, 460.0, 3.8, 1755.0, 0.80, 0.895),
    ]
}

/// One interference line: frequency (Hz, may lie above Nyquist and fold), amplitude relative
/// to the fundamental, sequence (+1, −1 or 0: how its phase turns from phase to phase),
/// phase, and per-phase amplitude spread.
#[derive(Clone, Copy)]
struct Line {
    hz: f64,
    rel: f64,
    sequence: f64,
    phase: f64,
    spread: [f64; 3],
    /// Locked to the fundamental: its phase moves with the fundamental's (a sideband of a
    /// modulation), with this sign.
    locked: f64,
}

/// One motor as it really is, unknown to the calibration.
struct RealMotor {
    params: MotorParams,
    gain: [f64; 3],
    scale: f64,
    torque_nm: f64,
    harmonics: Vec<Harmonic>,
    lines: Vec<Line>,
    /// The common equivalent unbalance V−/V+ (fraction, angle).
    unbalance: (f64, f64),
    /// |Y+/Y−| at the operating point: V− that moves I−/I+ by x moves it by x·this.
    v_per_i: f64,
}

/// One recording's conditions.
struct Recording {
    unbalance: (f64, f64),
    gain: [f64; 3],
    line_gain: Vec<f64>,
    line_phase: Vec<f64>,
    seed: u64,
}

impl RealMotor {
    fn recording(&self, rng: &mut Rng, seed: u64) -> Recording {
        // The healthy I−/I+ moves by 1–4 % of I+: the supply's V−/V+ by that over |Y−/Y+|.
        let di = rng.uniform(0.01, 0.04);
        let ang = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let (u, a) = self.unbalance;
        let (re, im) = (
            u * a.cos() + di / self.v_per_i * ang.cos(),
            u * a.sin() + di / self.v_per_i * ang.sin(),
        );
        Recording {
            unbalance: (re.hypot(im), im.atan2(re)),
            gain: std::array::from_fn(|k| self.gain[k] * (1.0 + rng.uniform(-0.01, 0.01))),
            line_gain: self.lines.iter().map(|_| rng.uniform(0.9, 1.1)).collect(),
            line_phase: self
                .lines
                .iter()
                .map(|_| rng.uniform(0.0, std::f64::consts::TAU))
                .collect(),
            seed,
        }
    }

    fn config(&self, rec: &Recording, fault: Fault, duration_s: f64, fs: f64) -> SimConfig {
        SimConfig {
            motor: self.params.clone(),
            supply: Supply {
                frequency_hz: 60.0,
                harmonics: self.harmonics.clone(),
                negative_sequence_fraction: rec.unbalance.0,
                negative_sequence_angle_rad: rec.unbalance.1,
                ..Supply::default()
            },
            load: Load::Constant {
                torque_nm: self.torque_nm,
            },
            fault,
            sensor: SensorModel {
                gain: rec.gain.map(|g| g * self.scale),
                seed: rec.seed,
                ..SensorModel::default()
            },
            duration_s,
            sample_rate_hz: fs,
            ..SimConfig::default()
        }
    }

    /// A recording: the twin's currents (the fault on from `on_s` to `off_s`), then the
    /// interference lines, folded at Nyquist by sampling, and 1 % noise.
    fn run(
        &self,
        rec: &Recording,
        fault: Option<(Fault, f64, f64)>,
        duration_s: f64,
        fs: f64,
    ) -> [Vec<f64>; 3] {
        let healthy =
            simulate(&self.config(rec, Fault::healthy(), duration_s, fs)).expect("the twin runs");
        let mut out = [healthy.ia.clone(), healthy.ib.clone(), healthy.ic.clone()];
        if let Some((f, on, off)) = fault {
            let faulty = simulate(&self.config(
                rec,
                Fault {
                    onset_s: Some(on),
                    ..f
                },
                duration_s,
                fs,
            ))
            .expect("the twin runs");
            let end = ((off * fs).round() as usize).min(out[0].len());
            for (o, x) in out.iter_mut().zip([&faulty.ia, &faulty.ib, &faulty.ic]) {
                o[..end].copy_from_slice(&x[..end]);
            }
        }
        let peak = healthy.ia.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // The fundamental's phase at the first sample (phase a), for the locked lines.
        let fit = motordiag_features::fit_tone(&healthy.ia, fs, 60.0).expect("a tone");
        let mut noise = Rng(splitmix64::SplitMix64(rec.seed ^ 0xABCD));
        for (l, line) in self.lines.iter().enumerate() {
            for (k, o) in out.iter_mut().enumerate() {
                let amp = peak * line.rel * rec.line_gain[l] * line.spread[k];
                let shift = -line.sequence * k as f64 * std::f64::consts::TAU / 3.0;
                let phi = if line.locked != 0.0 {
                    line.phase + line.locked * fit.phase_rad
                } else {
                    rec.line_phase[l]
                };
                let w = std::f64::consts::TAU * line.hz / fs;
                for (n, v) in o.iter_mut().enumerate() {
                    *v += amp * (w * n as f64 + phi + shift).cos();
                }
            }
        }
        for o in &mut out {
            for v in o.iter_mut() {
                // 1 % of the peak, Gaussian by the sum of 12 uniforms.
                let g: f64 = (0..12).map(|_| noise.next()).sum::<f64>() - 6.0;
                *v += 0.01 * peak * g;
            }
        }
        out
    }
}

/// 6–9 lines summing to `total` of the fundamental (RMS·√2), none within 15 Hz of a
/// harmonic of 60 Hz (after folding at 500 Hz; the real motor's lines sit 19–38 Hz from the
/// nearest harmonic: rotor-slot and eccentricity frequencies are not near them), one pair f_x ± 60 Hz locked to the
/// fundamental, two above Nyquist.
fn lines(rng: &mut Rng, total: f64) -> Vec<Line> {
    let fold = |f: f64| {
        let x = f.rem_euclid(1000.0);
        if x > 500.0 {
            1000.0 - x
        } else {
            x
        }
    };
    let clear = |f: f64| {
        let x = fold(f);
        let h = (x / 60.0).round() * 60.0;
        (x - h).abs() > 15.0 && x > 15.0 && x < 485.0
    };
    let pick = |rng: &mut Rng, lo: f64, hi: f64| loop {
        let f = rng.uniform(lo, hi);
        if clear(f) {
            return f;
        }
    };
    let mut out = Vec::new();
    // The modulation pair.
    let fx = loop {
        let f = rng.uniform(120.0, 300.0);
        if clear(f - 60.0) && clear(f + 60.0) {
            break f;
        }
    };
    let phase = rng.uniform(0.0, std::f64::consts::TAU);
    let spread = |rng: &mut Rng| {
        [
            rng.uniform(0.5, 1.5),
            rng.uniform(0.5, 1.5),
            rng.uniform(0.5, 1.5),
        ]
    };
    for (hz, locked, seq) in [(fx - 60.0, -1.0, -1.0), (fx + 60.0, 1.0, 1.0)] {
        out.push(Line {
            hz,
            rel: 1.0,
            sequence: seq,
            phase,
            spread: spread(rng),
            locked,
        });
    }
    let n = 4 + (rng.next() * 4.0) as usize;
    for i in 0..n {
        let hz = if i < 2 {
            pick(rng, 520.0, 980.0) // folded by the DAQ
        } else {
            pick(rng, 20.0, 480.0)
        };
        out.push(Line {
            hz,
            rel: rng.uniform(0.3, 1.0),
            sequence: [1.0, -1.0, 0.0][(rng.next() * 3.0) as usize % 3],
            phase: 0.0,
            spread: spread(rng),
            locked: 0.0,
        });
    }
    // Scale so that the lines' RMS·√2 (over the phases) is `total` of the fundamental.
    let power: f64 = out
        .iter()
        .map(|l| l.rel * l.rel * l.spread.iter().map(|s| s * s).sum::<f64>() / 3.0)
        .sum();
    let k = total / power.sqrt();
    for l in &mut out {
        l.rel *= k;
    }
    out
}

/// One character per window: `F` fault, `.` healthy, `?` cannot tell.
fn window_marks(v: &LogVerdict) -> String {
    v.per_window
        .iter()
        .map(|w| match w.verdict.is_fault() {
            Some(true) => 'F',
            Some(false) => '.',
            None => '?',
        })
        .collect()
}

fn main() {
    let per_class: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    // The draw of motors and recordings: 7 unless given (`realistic 30 8`).
    let seed: u64 = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(7);
    let fs = 1000.0;
    let mut rng = Rng(splitmix64::SplitMix64(seed));
    let (mut tp, mut faults, mut fp, mut healthy, mut phase_ok) = (0, 0, 0, 0, 0);
    let (mut onset_err, mut end_err) = (Vec::new(), Vec::new());
    // Faults above twice the motor's healthy drift (detectable by the physics) and below.
    let (mut above, mut above_tp, mut below, mut below_tp) = (0, 0, 0, 0);
    for (m, plate) in plates().iter().enumerate() {
        let nominal = MotorParams::from_nameplate(plate).expect("a valid plate");
        let rated = plate.rated_torque_nm().expect("rated torque");
        let mut params = nominal.clone();
        params.magnetizing_h *= rng.uniform(0.85, 1.15);
        params.stator_resistance_ohm *= rng.uniform(0.85, 1.15);
        params.rotor_resistance_ohm *= rng.uniform(0.85, 1.15);
        let torque_nm = if m == 1 {
            0.0
        } else {
            rng.uniform(0.3, 0.9) * rated
        };
        let motor = params.check().expect("valid");
        let v = params.rated_voltage_peak_v;
        let pt = operating_point(&motor, v, 60.0, &Load::Constant { torque_nm }).expect("runs");
        let y_pos = pt.stator_current.norm() / v;
        let y_neg = negative_sequence_admittance(&motor, 60.0, pt.slip).norm();
        let total = rng.uniform(0.30, 0.50);
        let real = RealMotor {
            params,
            gain: [
                1.0 + rng.uniform(0.015, 0.04),
                1.0 - rng.uniform(0.015, 0.04),
                1.0 + rng.uniform(-0.01, 0.01),
            ],
            scale: rng.uniform(0.5, 2.0),
            torque_nm,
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
            lines: lines(&mut rng, total),
            unbalance: (rng.uniform(0.002, 0.006), rng.uniform(-3.0, 3.0)),
            v_per_i: y_neg / y_pos,
        };
        // Three healthy recordings of 5 s: the calibration's only input besides the nameplate
        // and the load.
        let logs: Vec<[Vec<f64>; 3]> = (0..3)
            .map(|s| {
                let rec = real.recording(&mut rng, 100 * m as u64 + s);
                real.run(&rec, None, 5.0, fs)
            })
            .collect();
        if let Some(dir) = std::env::var_os("REALISTIC_DUMP") {
            for (i, o) in logs.iter().enumerate() {
                let text: String = (0..o[0].len())
                    .map(|n| format!("{},{},{}\n", o[0][n], o[1][n], o[2][n]))
                    .collect();
                let path = std::path::Path::new(&dir).join(format!("m{m}_h{i}.csv"));
                std::fs::write(path, text).expect("writes");
            }
        }
        let slices: Vec<HealthyLog<'_>> = logs
            .iter()
            .map(|o| HealthyLog {
                sample_rate_hz: fs,
                phases: [&o[0][..], &o[1][..], &o[2][..]],
            })
            .collect();
        let cfg = CalibrationConfig {
            load_torque_nm: Some(torque_nm),
            ..CalibrationConfig::default()
        };
        let training = MotorTraining::default();
        let profile =
            calibrate_with_holdout(&nominal, &slices, &cfg, &training).expect("calibrates");
        let model = train_for_motor(&profile, &training).expect("trains");
        if std::env::var_os("REALISTIC_REPORT").is_some() {
            println!("{}", profile.report());
        }
        println!(
            "motor {m}: {} kW at {:.2} N·m; scale {:.3} (true {:.3}); interference {:.0} % (lines {:.0} %); healthy I-/I+ {:.2} %, moving {:.2} % between logs; held-out healthy logs flagged: {} of {}; threshold {:.3}",
            plate.power_kw,
            torque_nm,
            profile.fit.current_scale,
            real.scale,
            100.0 * profile.fit.interference_rel,
            100.0 * total,
            100.0 * profile.fit.measured_negative_sequence,
            100.0 * profile.fit.negative_sequence_spread,
            profile.fit.held_out.iter().filter(|h| h.flagged).count(),
            profile.fit.held_out.len(),
            profile.fault_probability.unwrap_or(f64::NAN)
        );
        let rs = real.params.stator_resistance_ohm;
        let floor = healthy_drift_floor(&profile, &training).expect("a floor");
        for k in 0..2 * per_class {
            let faulty = k % 2 == 1;
            let rec = real.recording(&mut rng, 10_000 + 1000 * m as u64 + k as u64);
            let (fault, phase) = if faulty {
                let phase = [Phase::A, Phase::B, Phase::C][(rng.next() * 3.0) as usize % 3];
                let on_for = rng.uniform(1.5, 3.5);
                let on = rng.uniform(0.0, 5.0 - on_for);
                let f = Fault::on(phase, rng.uniform(0.10, 0.40), rng.uniform(0.1, 1.0) * rs);
                (Some((f, on, on + on_for)), Some(phase))
            } else {
                (None, None)
            };
            let out = real.run(&rec, fault, 5.0, fs);
            let mut d = Diagnoser::new(&model, fs).expect("a diagnoser");
            d.push(&out[0], &out[1], &out[2]).expect("equal lengths");
            let v = d.finish();
            let flagged = v.verdict.is_fault() == Some(true);
            if !faulty {
                healthy += 1;
                fp += usize::from(flagged);
                if flagged && std::env::var_os("REALISTIC_REPORT").is_some() {
                    let marks = window_marks(&v);
                    println!(
                        "  false alarm on motor {m}: {marks} (unbalance {:.2} % at {:.0} deg)",
                        100.0 * rec.unbalance.0,
                        rec.unbalance.1.to_degrees()
                    );
                }
                continue;
            }
            faults += 1;
            let sig = fault
                .map(|(f, _, _)| fault_signature(&profile, &f).expect("a signature"))
                .unwrap_or(0.0);
            if sig >= 2.0 * floor {
                above += 1;
                above_tp += usize::from(flagged);
            } else {
                below += 1;
                below_tp += usize::from(flagged);
            }
            if !flagged {
                if std::env::var_os("REALISTIC_REPORT").is_some() {
                    let marks = window_marks(&v);
                    let why = v
                        .per_window
                        .iter()
                        .find_map(|w| w.verdict.reason())
                        .map(|r| r.to_string())
                        .unwrap_or_default();
                    let (f, on, off) = fault.expect("a faulty log has its fault");
                    println!(
                        "  missed fault on motor {m}: {marks} {why}(mu {:.0} % through {:.2} R_s, on {on:.1}-{off:.1} s, signature {:.1} % of I+, twice the drift floor {:.1} %)",
                        100.0 * f.fraction,
                        f.resistance_ohm / rs,
                        100.0 * sig,
                        200.0 * floor
                    );
                }
                continue;
            }
            tp += 1;
            if let (Verdict::Fault { phase: Some(p), .. }, Some(want)) = (&v.verdict, phase) {
                if *p == want {
                    phase_ok += 1;
                }
            }
            if let (Some(t), Some((_, on, off))) = (v.onset_s, fault) {
                onset_err.push(t - on);
                if off < 5.0 - 0.5 {
                    if let Some(e) = v.end_s {
                        end_err.push(e - off);
                    }
                }
            }
        }
    }
    let mean_abs = |x: &[f64]| x.iter().map(|v| v.abs()).sum::<f64>() / x.len().max(1) as f64;
    println!(
        "per log: detection {tp}/{faults} = {:.1} %, false alarms {fp}/{healthy} = {:.1} %, phase right in {phase_ok}/{tp} = {:.1} % of flagged faults; onset within {:.2} s on average, end within {:.2} s ({} of the faults that ended 0.5 s or more before the log's end had one)",
        100.0 * tp as f64 / faults.max(1) as f64,
        100.0 * fp as f64 / healthy.max(1) as f64,
        100.0 * phase_ok as f64 / tp.max(1) as f64,
        mean_abs(&onset_err),
        mean_abs(&end_err),
        end_err.len()
    );
    println!(
        "faults whose negative sequence is at least twice the motor's healthy drift: {above_tp}/{above} flagged; below it (indistinguishable from the drift by the physics): {below_tp}/{below}"
    );
}
