//! Calibration against twin logs of a motor whose parameters are known and perturbed away
//! from its nameplate twin: the fit recovers what healthy currents can tell.

mod checks;
mod stream;

use motordiag_calibrate::{calibrate, measure_log, CalibrationConfig, HealthyLog};
use motordiag_twin::{
    simulate, Connection, Harmonic, Load, MotorParams, Nameplate, SensorModel, SimConfig,
    StatorAsymmetry, Supply,
};

fn log<'a>(fs: f64, a: &'a [f64], b: &'a [f64], c: &'a [f64]) -> HealthyLog<'a> {
    HealthyLog {
        sample_rate_hz: fs,
        phases: [a, b, c],
    }
}

/// A small 4-pole motor on 60 Hz mains, as on the nameplate.
fn plate() -> Nameplate {
    Nameplate {
        power_kw: 0.75,
        voltage_v: 460.0,
        current_a: 1.5,
        speed_rpm: 1740.0,
        supply_hz: 60.0,
        poles: Some(4),
        connection: Connection::Star,
        power_factor: Some(0.74),
        efficiency: Some(0.855),
        inertia_kg_m2: None,
    }
}

struct Truth {
    torque_nm: f64,
    gain: [f64; 3],
    offset_a: [f64; 3],
    noise_a: f64,
    fifth: (f64, f64),
}

/// A healthy log of the "real" motor: the nameplate twin with perturbed sensors, an
/// inherent asymmetry, supply harmonics and noise.
fn real_log(torque_nm: f64, seed: u64, truth: &Truth) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    motor.asymmetry = StatorAsymmetry {
        resistance_rel: [0.04, -0.02, -0.02],
        leakage_rel: [0.0, 0.03, -0.03],
    };
    let cfg = SimConfig {
        motor,
        supply: Supply {
            frequency_hz: 60.0,
            harmonics: vec![
                Harmonic {
                    order: 5,
                    fraction: truth.fifth.0,
                    phase_rad: truth.fifth.1,
                },
                Harmonic {
                    order: 7,
                    fraction: 0.01,
                    phase_rad: -1.0,
                },
            ],
            ..Supply::default()
        },
        load: Load::Constant { torque_nm },
        sensor: SensorModel {
            noise_std_a: truth.noise_a,
            gain: truth.gain,
            offset_a: truth.offset_a,
            seed,
            ..SensorModel::default()
        },
        duration_s: 4.0,
        sample_rate_hz: 1000.0,
        settling_s: 0.5,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("the twin runs");
    (out.ia, out.ib, out.ic)
}

#[test]
fn calibration_recovers_the_load_harmonics_noise_offsets_and_the_healthy_asymmetry() {
    let rated = plate().rated_torque_nm().expect("rated torque");
    let truth = Truth {
        torque_nm: 0.6 * rated,
        gain: [1.03, 0.98, 0.99],
        offset_a: [0.01, -0.02, 0.0],
        noise_a: 0.01,
        fifth: (0.03, 0.5),
    };
    let (a, b, c) = real_log(truth.torque_nm, 1, &truth);
    let nameplate_motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let cfg = CalibrationConfig::default();
    let p = calibrate(&nameplate_motor, &[log(1000.0, &a, &b, &c)], &cfg).expect("calibrates");

    // The load, within 3 %.
    let t = p.load_torque_nm[0];
    assert!(
        (t - truth.torque_nm).abs() < 0.03 * truth.torque_nm,
        "torque {t} vs {}",
        truth.torque_nm
    );
    // The per-phase currents are reproduced: the residual is at the noise level.
    assert!(p.fit.residual_rel < 2e-3, "{:?}", p.fit);
    // The healthy motor's inherent negative sequence (asymmetry and sensor gains together):
    // the calibrated twin draws it within 5 %.
    let (m, f) = (
        p.fit.measured_negative_sequence,
        p.fit.fitted_negative_sequence,
    );
    assert!(
        m > 0.01,
        "the perturbation gives a visible negative sequence: {m}"
    );
    assert!((f - m).abs() < 0.05 * m, "fitted {f} vs measured {m}");
    // Harmonics: the 5th within 10 % and 0.1 rad, the 7th present.
    let h5 = p.harmonics.iter().find(|h| h.order == 5).expect("the 5th");
    assert!((h5.fraction - 0.03).abs() < 0.003, "{h5:?}");
    let dphi = (h5.phase_rad - 0.5 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    assert!(dphi.abs() < 0.1, "{h5:?}");
    assert!(p.harmonics.iter().any(|h| h.order == 7));
    // The recorded interference is what is left after the fundamental: the noise and the
    // harmonic currents (measured independently per phase by single-tone fits), within 10 %.
    let mut want = 0.0;
    for x in [&a, &b, &c] {
        let h = |order: f64| {
            motordiag_features::fit_tone(x, 1000.0, order * 60.0)
                .expect("a tone")
                .amplitude
        };
        want += (truth.noise_a.powi(2) + 0.5 * (h(5.0).powi(2) + h(7.0).powi(2))) / 3.0;
    }
    let got = {
        let i = &p.interference;
        let (mut s, mut n) = (0.0, 0usize);
        for l in &i.logs {
            for x in [&l.ia, &l.ib, &l.ic] {
                s += x
                    .iter()
                    .map(|&v| (f64::from(v) * i.lsb).powi(2))
                    .sum::<f64>();
                n += x.len();
            }
        }
        s / n as f64
    };
    assert!(
        (got.sqrt() - want.sqrt()).abs() < 0.1 * want.sqrt(),
        "interference RMS {} vs {}",
        got.sqrt(),
        want.sqrt()
    );
    for (o, t) in p.sensor.offset_a.iter().zip(truth.offset_a) {
        assert!((o - t).abs() < 2e-3, "offsets {:?}", p.sensor.offset_a);
    }
    // The gains are those of the sensors: recovered from the zero sequence within 0.5 %.
    let mean_true = truth.gain.iter().sum::<f64>() / 3.0;
    for (g, t) in p.sensor.gain.iter().zip(truth.gain) {
        assert!(
            (g - t / mean_true).abs() < 5e-3,
            "gains {:?} vs {:?}",
            p.sensor.gain,
            truth.gain
        );
    }
    // The gains have mean 1 (the overall scale goes into the load).
    let mean_gain = p.sensor.gain.iter().sum::<f64>() / 3.0;
    assert!((mean_gain - 1.0).abs() < 1e-12);

    // The calibrated twin's own healthy log looks like the real one: same per-phase
    // amplitudes within 0.5 %, same negative sequence within 10 %.
    let twin = simulate(&p.sim_config(4.0, 2)).expect("the calibrated twin runs");
    let real = measure_log([&a, &b, &c], 1000.0, cfg.supply_range_hz, 0).expect("measures");
    let sim = measure_log(
        [&twin.ia, &twin.ib, &twin.ic],
        1000.0,
        cfg.supply_range_hz,
        0,
    )
    .expect("measures");
    for k in 0..3 {
        let (x, y) = (real.phasors[k], sim.phasors[k]);
        let (ax, ay) = (x[0].hypot(x[1]), y[0].hypot(y[1]));
        assert!((ax - ay).abs() < 0.005 * ax, "phase {k}: {ax} vs {ay}");
    }
    let neg = |m: &motordiag_calibrate::LogMeasurement| m.negative_sequence_ratio().norm();
    assert!((neg(&sim) - neg(&real)).abs() < 0.1 * neg(&real));
    // The baseline holds every physics feature of the healthy windows.
    assert_eq!(p.baseline.windows, 4);
    assert_eq!(p.baseline.features.len(), 8);

    // The profile round-trips through TOML.
    let text = p.to_toml_string().expect("toml");
    let back = motordiag_calibrate::MotorProfile::from_toml_str(&text).expect("parses");
    assert_eq!(back, p);
}

#[test]
fn an_unloaded_motor_refits_the_magnetising_current() {
    // The real motor has a 30 % larger magnetising inductance than its nameplate twin and
    // runs unloaded: it draws less than the twin's no-load current.
    let nameplate_motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let mut real = nameplate_motor.clone();
    real.magnetizing_h *= 1.3;
    let cfg = SimConfig {
        motor: real.clone(),
        supply: Supply {
            frequency_hz: 60.0,
            ..Supply::default()
        },
        load: Load::Constant { torque_nm: 0.0 },
        duration_s: 2.0,
        sample_rate_hz: 1000.0,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("the twin runs");
    let p = calibrate(
        &nameplate_motor,
        &[log(1000.0, &out.ia, &out.ib, &out.ic)],
        &CalibrationConfig::default(),
    )
    .expect("calibrates");
    assert!(p.fit.magnetizing_refitted);
    let lm = p.motor.magnetizing_h;
    assert!(
        (lm - real.magnetizing_h).abs() < 0.03 * real.magnetizing_h,
        "{lm} vs {}",
        real.magnetizing_h
    );
}

#[test]
fn no_logs_or_mixed_rates_are_refused() {
    let m = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let none: &[HealthyLog<'_>] = &[];
    let e = calibrate(&m, none, &CalibrationConfig::default()).unwrap_err();
    assert!(e.to_string().contains("at least one healthy log"), "{e}");
    let x = vec![0.0; 10];
    let e = calibrate(
        &m,
        &[log(1000.0, &x, &x, &x), log(2000.0, &x, &x, &x)],
        &CalibrationConfig::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("one sample rate"), "{e}");
}

#[test]
fn a_motor_model_covers_every_operating_point_of_its_healthy_logs() {
    // Healthy logs at 40 and 55 Hz (V/f): the model must know both, not just their mean.
    let motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let run = |f: f64| {
        let cfg = SimConfig {
            motor: motor.clone(),
            supply: Supply {
                frequency_hz: f,
                ..Supply::default()
            },
            load: Load::Constant { torque_nm: 1.0 },
            sensor: SensorModel {
                noise_std_a: 0.005,
                seed: f as u64,
                ..SensorModel::default()
            },
            duration_s: 3.0,
            sample_rate_hz: 1000.0,
            ..SimConfig::default()
        };
        simulate(&cfg).expect("the twin runs")
    };
    let (a, b) = (run(40.0), run(55.0));
    let p = calibrate(
        &motor,
        &[
            log(1000.0, &a.ia, &a.ib, &a.ic),
            log(1000.0, &b.ia, &b.ib, &b.ic),
        ],
        &CalibrationConfig::default(),
    )
    .expect("calibrates");
    let t = motordiag_calibrate::MotorTraining {
        severities_pct: vec![20.0],
        phases: vec![motordiag_diagnose::Phase::B],
        seeds: 2,
        ..motordiag_calibrate::MotorTraining::default()
    };
    let model = motordiag_calibrate::train_for_motor(&p, &t).expect("trains");
    let (lo, hi) = model.supply_range_hz();
    assert!(lo < 40.1 && hi > 54.9, "trained {lo}-{hi} Hz");
    assert_eq!(model.class_names(), ["healthy", "b:mu20"]);
    // A fault of phase b at 40 Hz reads b:mu20 from its own twin.
    let mut d = motordiag_diagnose::Diagnoser::new(&model, 1000.0).expect("a diagnoser");
    let mut cfg = p.sim_config(3.0, 77);
    cfg.supply.frequency_hz = 40.0;
    cfg.load = Load::Constant { torque_nm: 1.0 };
    cfg.fault =
        motordiag_twin::Fault::on(motordiag_twin::Phase::B, 0.2, p.motor.stator_resistance_ohm);
    let out = simulate(&cfg).expect("the twin runs");
    d.push(&out.ia, &out.ib, &out.ic).expect("push");
    assert_eq!(d.finish().verdict.class(), Some("b:mu20"));
}

/// An unloaded motor on a supply whose unbalance differs between two recordings, read with
/// sensors of unequal gains and an unknown scale.
fn unbalanced_log(u: (f64, f64), gain: [f64; 3], seed: u64) -> motordiag_twin::SimOutput {
    let cfg = SimConfig {
        motor: MotorParams::from_nameplate(&plate()).expect("a valid plate"),
        supply: Supply {
            frequency_hz: 60.0,
            negative_sequence_fraction: u.0,
            negative_sequence_angle_rad: u.1,
            ..Supply::default()
        },
        load: Load::Constant { torque_nm: 0.0 },
        sensor: SensorModel {
            gain,
            noise_std_a: 0.002,
            seed,
            ..SensorModel::default()
        },
        duration_s: 3.0,
        sample_rate_hz: 1000.0,
        settling_s: 0.5,
        ..SimConfig::default()
    };
    simulate(&cfg).expect("the twin runs")
}

#[test]
fn per_log_unbalance_gains_and_an_unknown_scale_are_recovered() {
    // Gains 1.1 / 0.9 / 1.0 around a scale of 1.8 recording units per ampere.
    let scale = 1.8;
    let gain = [1.1 * scale, 0.9 * scale, 1.0 * scale];
    let (u1, u2) = ((0.004, 0.5), (0.008, -2.0));
    let a = unbalanced_log(u1, gain, 1);
    let b = unbalanced_log(u2, gain, 2);
    let motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let logs = [
        log(1000.0, &a.ia, &a.ib, &a.ic),
        log(1000.0, &b.ia, &b.ib, &b.ic),
    ];
    // The load stated (unloaded): the scale is fitted, not turned into load.
    let cfg = CalibrationConfig {
        load_torque_nm: Some(0.0),
        ..CalibrationConfig::default()
    };
    let p = calibrate(&motor, &logs, &cfg).expect("calibrates");
    assert_eq!(p.fit.scale_source, motordiag_calibrate::ScaleSource::Fitted);
    assert!(
        (p.fit.current_scale - scale).abs() < 0.01 * scale,
        "{}",
        p.fit.current_scale
    );
    assert_eq!(p.load_torque_nm, vec![0.0, 0.0]);
    for (g, t) in p.sensor.gain.iter().zip(gain) {
        assert!(
            (g - t).abs() < 0.01 * t,
            "gains {:?} vs {gain:?}",
            p.sensor.gain
        );
    }
    // Each log's own supply unbalance, fraction within 5 % and angle within 0.05 rad.
    for (got, want) in p.unbalance_per_log.iter().zip([u1, u2]) {
        assert!(
            (got[0] - want.0).abs() < 0.05 * want.0,
            "{got:?} vs {want:?}"
        );
        let d = (got[1] - want.1 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(d.abs() < 0.05, "{got:?} vs {want:?}");
    }
    // Not told the load, the recording's level (above what the motor draws at its rating)
    // is taken as an unknown scale with the motor held unloaded, and a warning says so.
    let auto = calibrate(&motor, &logs, &CalibrationConfig::default()).expect("calibrates");
    assert_eq!(
        auto.fit.load_source,
        motordiag_calibrate::LoadSource::HeldUnloaded
    );
    assert!((auto.fit.current_scale - scale).abs() < 0.01 * scale);
    assert!(
        auto.fit
            .warnings
            .iter()
            .any(|w| w.contains("unknown current scale")),
        "{:?}",
        auto.fit.warnings
    );
}

#[test]
fn the_fit_stays_inside_its_bounds_on_logs_no_motor_draws() {
    // A reversed sensor on phase b and a phase c reading three times too much: refused as
    // wiring (design §11), never taken as this motor's own.
    let mut x = unbalanced_log((0.0, 0.0), [1.0; 3], 3);
    x.ib.iter_mut().for_each(|v| *v = -*v);
    x.ic.iter_mut().for_each(|v| *v *= 3.0);
    let motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let cfg = CalibrationConfig::default();
    let e = calibrate(&motor, &[log(1000.0, &x.ia, &x.ib, &x.ic)], &cfg).expect_err("refused");
    assert!(
        matches!(
            e,
            motordiag_calibrate::CalibrateError::Wiring { log: 0, .. }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("check the wiring"), "{e}");
    // Phase c reading 1.7 times its current: wired right, but beyond the gains' bound (1.6):
    // the fit must neither fail nor leave its bounds.
    let mut x = unbalanced_log((0.0, 0.0), [1.0; 3], 3);
    x.ic.iter_mut().for_each(|v| *v *= 1.7);
    let p = calibrate(&motor, &[log(1000.0, &x.ia, &x.ib, &x.ic)], &cfg).expect("calibrates");
    let g: Vec<f64> = p
        .sensor
        .gain
        .iter()
        .map(|g| g / p.fit.current_scale)
        .collect();
    for gk in &g[1..] {
        let r = gk / g[0];
        assert!(
            r > 0.0 && r.max(1.0 / r) <= cfg.max_gain_ratio * 1.000_001,
            "gains {g:?}"
        );
    }
    for u in &p.unbalance_per_log {
        assert!(u[0] <= cfg.max_unbalance, "{u:?}");
    }
    assert!(p.load_torque_nm.iter().all(|&t| t >= 0.0));
}

/// The real motor's recordings (`tests/data/real/`, see its README).
fn real_recording(name: &str) -> [Vec<f64>; 3] {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/real")
        .join(format!("{name}.csv"));
    let text = std::fs::read_to_string(&path).expect("the recording reads");
    let mut out: [Vec<f64>; 3] = Default::default();
    for line in text.lines() {
        for (k, v) in line.split(',').enumerate() {
            out[k].push(v.trim().parse().expect("a number"));
        }
    }
    out
}

/// The real motor's nameplate twin (`tests/data/real/README.md`: 0.56 kW, 230 V, 3 A,
/// 1725 rpm, 60 Hz, 4 poles, star).
fn real_motor() -> MotorParams {
    MotorParams::from_nameplate(&Nameplate {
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
    })
    .expect("a valid plate")
}

#[test]
fn a_twin_fault_on_a_real_recording_is_found_with_its_phase_onset_and_end() {
    use motordiag_calibrate::{calibrate_with_holdout, train_for_motor, MotorTraining};
    let motor = real_motor();
    let (a, b, held) = (
        real_recording("healthy_002"),
        real_recording("healthy_003"),
        real_recording("healthy_001"),
    );
    let training = MotorTraining::default();
    let p = calibrate_with_holdout(
        &motor,
        &[
            log(1000.0, &a[0], &a[1], &a[2]),
            log(1000.0, &b[0], &b[1], &b[2]),
        ],
        &CalibrationConfig::default(),
        &training,
    )
    .expect("calibrates");
    assert_eq!(p.fit.held_out.len(), 2);
    let model = train_for_motor(&p, &training).expect("trains");
    let diagnose = |x: &[Vec<f64>; 3]| {
        let mut d = motordiag_diagnose::Diagnoser::new(&model, 1000.0).expect("a diagnoser");
        d.push(&x[0], &x[1], &x[2]).expect("push");
        d.finish()
    };
    // The recording left out reads healthy as it is ...
    let v = diagnose(&held);
    assert_eq!(v.verdict.class(), Some("healthy"), "{}", v.sentence);
    assert_eq!(v.fault_windows, 0);
    // ... and, with the twin's 20 % short of phase b (r_f = 0.1 Rs) on from 1.2 to 3.4 s,
    // is flagged on phase b, the onset and end within half a second.
    let phase0 = motordiag_features::fit_tone(&held[0][..1000], 1000.0, p.supply_hz)
        .expect("a tone")
        .phase_rad;
    let fault = motordiag_twin::Fault::on(
        motordiag_twin::Phase::B,
        0.2,
        0.1 * p.motor.stator_resistance_ohm,
    );
    let delta = p
        .fault_added_currents(fault, (1.2, 3.4), held[0].len(), phase0)
        .expect("the twin runs");
    let x: [Vec<f64>; 3] =
        std::array::from_fn(|k| held[k].iter().zip(&delta[k]).map(|(a, b)| a + b).collect());
    let v = diagnose(&x);
    match &v.verdict {
        motordiag_diagnose::Verdict::Fault { phase, .. } => {
            assert_eq!(*phase, Some(motordiag_diagnose::Phase::B), "{}", v.sentence)
        }
        other => panic!("not flagged: {other:?}; {}", v.sentence),
    }
    let (on, end) = (v.onset_s.expect("an onset"), v.end_s.expect("an end"));
    assert!(
        (on - 1.2).abs() < 0.5 && (end - 3.4).abs() < 0.5,
        "{on} .. {end}"
    );
}

#[test]
fn a_hand_edited_profile_is_refused_with_the_field_named() {
    let a = unbalanced_log((0.004, 0.5), [1.0; 3], 4);
    let b = unbalanced_log((0.006, 1.5), [1.0; 3], 5);
    let motor = MotorParams::from_nameplate(&plate()).expect("a valid plate");
    let p = calibrate(
        &motor,
        &[
            log(1000.0, &a.ia, &a.ib, &a.ic),
            log(1000.0, &b.ia, &b.ib, &b.ic),
        ],
        &CalibrationConfig::default(),
    )
    .expect("calibrates");
    let text = p.to_toml_string().expect("toml");
    let back = motordiag_calibrate::MotorProfile::from_toml_str(&text).expect("parses");
    assert_eq!(back, p, "the profile round-trips through TOML");
    let refused = |edit: &dyn Fn(&mut motordiag_calibrate::MotorProfile), field: &str| {
        let mut q = p.clone();
        edit(&mut q);
        let text = q.to_toml_string().expect("toml");
        let e = motordiag_calibrate::MotorProfile::from_toml_str(&text).unwrap_err();
        assert!(e.to_string().contains(field), "{field}: {e}");
    };
    refused(&|q| q.interference.lsb = 0.0, "interference.lsb");
    refused(
        &|q| q.interference.logs[0].ib.pop().map(drop).unwrap_or(()),
        "ia/ib/ic",
    );
    refused(&|q| q.interference.logs[1].window_len = 0, "window_len");
    refused(
        &|q| q.load_torque_nm.push(1.0),
        "holds 2 entries for the 3 logs",
    );
    refused(&|q| q.load_torque_nm[0] = -100.0, "load_torque_nm[0]");
    refused(&|q| q.fit.logs[1].gains[2] = 0.0, "gains[2]");
    refused(&|q| q.supply_hz_per_log[0] = -60.0, "supply_hz_per_log[0]");
    refused(&|q| q.fault_probability = Some(1.5), "fault_probability");
    refused(&|q| q.sensor.noise_std_a = f64::NAN, "refused by the twin");
}
