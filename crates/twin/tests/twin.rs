//! End-to-end tests of the twin through its public API.

use std::f64::consts::TAU;

use motordiag_twin::{
    equivalent_circuit, fault_current_steady_state, operating_point, simulate, Fault, Load,
    MotorParams, Ramp, SensorModel, SimConfig, SimOutput, Start, Supply, TwinError,
};

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Park modulus (paper eq. 1 and 3) of the three currents.
fn park_modulus(out: &SimOutput) -> Vec<f64> {
    (0..out.len())
        .map(|k| {
            let (a, b, c) = (out.ia[k], out.ib[k], out.ic[k]);
            let d = (2.0f64 / 3.0).sqrt() * a - b / 6f64.sqrt() - c / 6f64.sqrt();
            let q = (b - c) / 2f64.sqrt();
            d.hypot(q)
        })
        .collect()
}

fn ripple_pp(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    hi - lo
}

/// From standstill through the start-up transient, then compare the settled run with the
/// T-equivalent circuit evaluated at the simulated slip.
fn check_against_circuit(motor: MotorParams, load: Load, settle_s: f64) {
    let cfg = SimConfig {
        motor: motor.clone(),
        load,
        start: Start::Standstill,
        settling_s: settle_s,
        duration_s: 0.2, // 10 whole periods at 50 Hz
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let m = motor.check().expect("valid");
    let speed = mean(&out.speed_rad_s);
    let w = TAU * 50.0;
    let slip = 1.0 - f64::from(motor.pole_pairs) * speed / w;
    let c = equivalent_circuit(&m, motor.rated_voltage_peak_v, 50.0, slip);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for (name, x) in [("ia", &out.ia), ("ib", &out.ib), ("ic", &out.ic)] {
        let e = rel(rms(x), c.stator_current_rms_a());
        assert!(
            e < 0.01,
            "{name} rms {} vs {}: {e}",
            rms(x),
            c.stator_current_rms_a()
        );
    }
    let e = rel(mean(&out.torque_nm), c.torque_nm);
    assert!(
        e < 0.01,
        "torque {} vs {}",
        mean(&out.torque_nm),
        c.torque_nm
    );
    // The speed the circuit predicts for this load (an independent solve) vs simulated.
    let op = operating_point(&m, motor.rated_voltage_peak_v, 50.0, &load).expect("op");
    let e = rel(speed, op.speed_rad_s);
    assert!(e < 0.01, "speed {speed} vs {}", op.speed_rad_s);
    // And the torque balances the load at the simulated speed.
    assert!(rel(mean(&out.torque_nm), load.torque_nm(speed)) < 0.01);
}

#[test]
fn steady_state_matches_equivalent_circuit_paper_500w() {
    check_against_circuit(MotorParams::paper_500w(), Load::default(), 2.5);
}

#[test]
fn steady_state_matches_equivalent_circuit_abb_2k2() {
    check_against_circuit(MotorParams::abb_2k2(), Load::abb_2k2_rated_fan(), 1.5);
}

#[test]
fn steady_start_is_steady_from_sample_zero() {
    for (motor, load) in [
        (MotorParams::paper_500w(), Load::default()),
        (MotorParams::abb_2k2(), Load::Constant { torque_nm: 10.0 }),
    ] {
        let cfg = SimConfig {
            motor,
            load,
            duration_s: 0.5,
            ..SimConfig::default()
        };
        let out = simulate(&cfg).expect("runs");
        let first = rms(&out.ia[..200]);
        let last = rms(&out.ia[out.len() - 200..]);
        assert!((first - last).abs() < 1e-6 * last, "{first} vs {last}");
        let s0 = out.speed_rad_s[0];
        for s in &out.speed_rad_s {
            assert!((s - s0).abs() < 1e-6 * s0);
        }
    }
}

#[test]
fn healthy_currents_sum_to_zero_and_are_balanced() {
    let out = simulate(&SimConfig::default()).expect("runs");
    for k in 0..out.len() {
        assert!((out.ia[k] + out.ib[k] + out.ic[k]).abs() < 1e-12);
    }
    let (a, b, c) = (rms(&out.ia), rms(&out.ib), rms(&out.ic));
    assert!((a - b).abs() < 1e-6 * a && (a - c).abs() < 1e-6 * a);
    assert!(out.fault_current_a.iter().all(|&x| x == 0.0));
    // Healthy Park modulus is a circle.
    assert!(ripple_pp(&park_modulus(&out)) < 1e-6 * mean(&park_modulus(&out)));
}

fn run_fault(mu: f64, rf: f64) -> SimOutput {
    simulate(&SimConfig {
        fault: Fault {
            fraction: mu,
            resistance_ohm: rf,
        },
        duration_s: 0.1,
        ..SimConfig::default()
    })
    .expect("runs")
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn small_fault_or_open_short_converges_to_healthy() {
    let healthy = run_fault(0.0, 0.2);
    // μ → 0: the line-current deviation μ·(2/3)·i_f shrinks like μ² for a solid short
    // (i_f itself ∝ μ/r_f when r_f dominates), and never grows.
    let mut prev = f64::INFINITY;
    for mu in [0.1, 0.01, 1e-3, 1e-4, 1e-6] {
        let d = max_diff(&run_fault(mu, 0.2).ia, &healthy.ia);
        assert!(d < prev, "mu={mu}: {d} !< {prev}");
        prev = d;
    }
    assert!(prev < 1e-9, "{prev}");
    // r_f → ∞: deviation ∝ 1/r_f; exactly healthy at infinity.
    let d1 = max_diff(&run_fault(0.05, 1e3).ia, &healthy.ia);
    let d2 = max_diff(&run_fault(0.05, 1e6).ia, &healthy.ia);
    assert!(d2 < d1 / 500.0, "{d1} {d2}");
    let open = run_fault(0.05, f64::INFINITY);
    assert_eq!(open.ia, healthy.ia);
}

#[test]
fn fault_current_grows_with_fraction_and_falls_with_resistance() {
    let m = MotorParams::default().check().expect("valid");
    let amp = |mu: f64, rf: f64| {
        let out = run_fault(mu, rf);
        let sim = out
            .fault_current_a
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        let f = Fault {
            fraction: mu,
            resistance_ohm: rf,
        };
        let closed = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .abs();
        // Sampled peak within the 10 kHz sampling of the crest (1 − cos(π·50/10⁴) ≈ 1.2e-4).
        assert!(
            (sim - closed).abs() < 2e-4 * closed,
            "{mu} {rf}: {sim} vs {closed}"
        );
        sim
    };
    let mut prev = 0.0;
    for mu in [0.005, 0.05, 0.1, 0.3] {
        let a = amp(mu, 0.2);
        assert!(a > prev, "mu {mu}");
        prev = a;
    }
    let mut prev = f64::INFINITY;
    for rf in [0.2, 1.0, 10.0, 100.0, 1000.0] {
        let a = amp(0.05, rf);
        assert!(a < prev, "rf {rf}");
        prev = a;
    }
}

#[test]
fn park_ellipse_grows_with_severity_as_predicted() {
    let m = MotorParams::default().check().expect("valid");
    let ripple = |mu: f64, rf: f64| {
        let out = run_fault(mu, rf);
        let r = ripple_pp(&park_modulus(&out));
        let f = Fault {
            fraction: mu,
            resistance_ohm: rf,
        };
        let i_f = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .abs();
        let predicted = 1.5f64.sqrt() * (2.0 * mu / 3.0) * i_f;
        assert!(
            (r - predicted).abs() < 0.05 * predicted,
            "{mu} {rf}: {r} vs {predicted}"
        );
        r
    };
    let mut prev = 0.0;
    for mu in [0.005, 0.05, 0.1] {
        let r = ripple(mu, 0.2);
        assert!(r > prev);
        prev = r;
    }
    let mut prev = f64::INFINITY;
    for rf in [0.2, 2.0, 20.0] {
        let r = ripple(0.05, rf);
        assert!(r < prev);
        prev = r;
    }
}

#[test]
fn same_seed_same_bytes_different_seed_different_noise() {
    let cfg = |seed: u64| SimConfig {
        duration_s: 0.05,
        sensor: SensorModel {
            noise_std_a: 0.05,
            adc_lsb_a: 0.0,
            seed,
        },
        ..SimConfig::default()
    };
    let bits = |o: &SimOutput| -> Vec<u64> {
        o.ia.iter()
            .chain(&o.ib)
            .chain(&o.ic)
            .map(|x| x.to_bits())
            .collect()
    };
    let a = simulate(&cfg(1)).expect("runs");
    let b = simulate(&cfg(1)).expect("runs");
    let c = simulate(&cfg(2)).expect("runs");
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(a.ia, c.ia);
    // The noise has the requested standard deviation and no mean.
    let clean = simulate(&SimConfig {
        duration_s: 0.05,
        ..SimConfig::default()
    })
    .expect("runs");
    let noise: Vec<f64> = (0..a.len())
        .flat_map(|k| {
            [
                a.ia[k] - clean.ia[k],
                a.ib[k] - clean.ib[k],
                a.ic[k] - clean.ic[k],
            ]
        })
        .collect();
    let sd = rms(&noise);
    // 1500 draws: the sample sd has relative standard error ≈ 1/√3000 ≈ 1.8 %.
    assert!((sd - 0.05).abs() < 0.1 * 0.05, "{sd}");
    assert!(mean(&noise).abs() < 5.0 * 0.05 / (noise.len() as f64).sqrt());
    // Speed, torque and fault current are not touched by the sensor.
    assert_eq!(a.speed_rad_s, clean.speed_rad_s);
}

#[test]
fn quantisation_snaps_to_the_lsb() {
    let lsb = 0.01;
    let out = simulate(&SimConfig {
        duration_s: 0.02,
        sensor: SensorModel {
            noise_std_a: 0.0,
            adc_lsb_a: lsb,
            seed: 0,
        },
        ..SimConfig::default()
    })
    .expect("runs");
    let clean = simulate(&SimConfig {
        duration_s: 0.02,
        ..SimConfig::default()
    })
    .expect("runs");
    for k in 0..out.len() {
        let q = out.ia[k] / lsb;
        assert!((q - q.round()).abs() < 1e-9);
        assert!((out.ia[k] - clean.ia[k]).abs() <= 0.5 * lsb + 1e-12);
    }
}

#[test]
fn frequency_ramp_ends_at_the_new_operating_point() {
    let motor = MotorParams::default();
    let cfg = SimConfig {
        supply: Supply {
            frequency_hz: 30.0,
            ramp: Some(Ramp {
                start_s: 0.05,
                duration_s: 0.5,
                to_hz: 50.0,
            }),
            ..Supply::default()
        },
        settling_s: 3.0,
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let m = motor.check().expect("valid");
    let op = operating_point(&m, 80.0, 50.0, &Load::default()).expect("op");
    let speed = mean(&out.speed_rad_s);
    assert!((speed - op.speed_rad_s).abs() < 0.01 * op.speed_rad_s);
    // Frequency of the currents from zero crossings of ia: 50 Hz.
    let ups: Vec<usize> = (1..out.len())
        .filter(|&k| out.ia[k - 1] < 0.0 && out.ia[k] >= 0.0)
        .collect();
    let periods = (ups.len() - 1) as f64;
    let f = periods * out.sample_rate_hz / (ups[ups.len() - 1] - ups[0]) as f64;
    assert!((f - 50.0).abs() < 0.1, "{f}");
    // Starting at 30 Hz, the V/f point at 30 Hz: lower speed.
    let op30 = operating_point(&m, 48.0, 30.0, &Load::default()).expect("op");
    assert!(op30.speed_rad_s < op.speed_rad_s * 0.7);
}

#[test]
fn unbalance_makes_a_healthy_ellipse() {
    // 1 % negative sequence: the modulus ripples at 2f by about 2·|I₋|·√1.5 even when healthy.
    let cfg = SimConfig {
        supply: Supply {
            negative_sequence_fraction: 0.01,
            ..Supply::default()
        },
        duration_s: 0.1,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let r = ripple_pp(&park_modulus(&out));
    let small_fault = ripple_pp(&park_modulus(&run_fault(0.005, 0.2)));
    assert!(r > 10.0 * small_fault, "{r} vs {small_fault}");
    // Steady from the start: the initial state includes the negative-sequence currents.
    let first = rms(&out.ia[..200]);
    let last = rms(&out.ia[out.len() - 200..]);
    assert!((first - last).abs() < 1e-3 * last, "{first} vs {last}");
}

#[test]
fn presets_round_trip_through_toml_and_json() {
    for p in [MotorParams::paper_500w(), MotorParams::abb_2k2()] {
        let t = toml::to_string(&p).expect("toml");
        assert_eq!(MotorParams::from_toml_str(&t).expect("parse"), p);
        let j = serde_json::to_string(&p).expect("json");
        assert_eq!(MotorParams::from_json_str(&j).expect("parse"), p);
    }
    let cfg = SimConfig::default();
    let j = serde_json::to_string(&cfg).expect("json");
    assert_eq!(serde_json::from_str::<SimConfig>(&j).expect("parse"), cfg);
}

#[test]
fn bad_motor_files_are_clear_errors() {
    let e = MotorParams::from_toml_str("stator_resistance_ohm = 1.0").expect_err("missing");
    assert!(matches!(e, TwinError::Parse { format: "TOML", .. }), "{e}");
    assert!(e.to_string().contains("rotor_resistance_ohm"), "{e}");
    let e = MotorParams::from_json_str("{\"bogus\": 1}").expect_err("unknown");
    assert!(e.to_string().contains("bogus"), "{e}");
}

fn invalid(cfg: SimConfig) -> TwinError {
    simulate(&cfg).expect_err("must be rejected")
}

#[test]
fn bad_parameters_are_errors_not_panics() {
    let with_motor = |f: fn(&mut MotorParams)| {
        let mut m = MotorParams::default();
        f(&mut m);
        SimConfig {
            motor: m,
            ..SimConfig::default()
        }
    };
    let e = invalid(with_motor(|m| m.stator_resistance_ohm = -1.0));
    assert!(
        matches!(
            e,
            TwinError::InvalidParameter {
                name: "stator_resistance_ohm",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("stator_resistance_ohm") && e.to_string().contains("-1"));
    let e = invalid(with_motor(|m| m.magnetizing_h = 0.0));
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "magnetizing_h",
            ..
        }
    ));
    let e = invalid(with_motor(|m| m.stator_leakage_h = f64::NAN));
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "stator_leakage_h",
            ..
        }
    ));
    let e = invalid(with_motor(|m| m.pole_pairs = 0));
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "pole_pairs",
            ..
        }
    ));
    let e = invalid(SimConfig {
        fault: Fault {
            fraction: 1.5,
            resistance_ohm: 0.2,
        },
        ..SimConfig::default()
    });
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "fault.fraction",
            ..
        }
    ));
    let e = invalid(SimConfig {
        sensor: SensorModel {
            noise_std_a: -0.1,
            ..SensorModel::default()
        },
        ..SimConfig::default()
    });
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "sensor.noise_std_a",
            ..
        }
    ));
    // 30 µs does not divide the 100 µs output period.
    let e = invalid(SimConfig {
        internal_step_s: Some(30e-6),
        ..SimConfig::default()
    });
    assert!(matches!(e, TwinError::StepNotDivisor { .. }), "{e}");
    // 10 ms is far outside RK4's stability region (fastest mode ≈ −900 s⁻¹ → ≈ 3 ms).
    let e = invalid(SimConfig {
        sample_rate_hz: 100.0,
        internal_step_s: Some(10e-3),
        ..SimConfig::default()
    });
    match e {
        TwinError::UnstableStep {
            max_stable_step_s, ..
        } => assert!(
            max_stable_step_s > 1e-3 && max_stable_step_s < 5e-3,
            "{max_stable_step_s}"
        ),
        other => panic!("{other}"),
    }
    let e = invalid(SimConfig {
        load: Load::Constant { torque_nm: 100.0 },
        ..SimConfig::default()
    });
    assert!(matches!(e, TwinError::NoOperatingPoint { .. }), "{e}");
    let e = invalid(SimConfig {
        sample_rate_hz: 0.0,
        ..SimConfig::default()
    });
    assert!(matches!(
        e,
        TwinError::InvalidParameter {
            name: "sample_rate_hz",
            ..
        }
    ));
}

#[test]
fn explicit_step_and_output_rate_are_respected() {
    let cfg = SimConfig {
        sample_rate_hz: 8000.0,
        internal_step_s: Some(12.5e-6),
        duration_s: 0.25,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    assert_eq!(out.len(), 2000);
    assert_eq!(out.internal_step_s, 12.5e-6);
    // A 3.3x finer step gives the same currents: the auto step (41.7 µs here) is accurate to
    // a few 1e-8 of the current (RK4 global error ∝ h⁴).
    let coarse = simulate(&SimConfig {
        internal_step_s: None,
        ..cfg.clone()
    })
    .expect("runs");
    let d = max_diff(&out.ia, &coarse.ia) / rms(&out.ia);
    assert!(d < 1e-7, "{d:e}");
    assert!((out.time_s(8000 / 50) - 0.02).abs() < 1e-15);
}

#[test]
fn harmonics_start_steady_and_appear_in_the_currents() {
    use motordiag_twin::Harmonic;
    let cfg = SimConfig {
        supply: Supply {
            harmonics: vec![
                Harmonic {
                    order: 5,
                    fraction: 0.05,
                    phase_rad: 0.0,
                },
                Harmonic {
                    order: 7,
                    fraction: 0.03,
                    phase_rad: 1.0,
                },
            ],
            ..Supply::default()
        },
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let first = rms(&out.ia[..200]);
    let last = rms(&out.ia[out.len() - 200..]);
    assert!((first - last).abs() < 1e-3 * last, "{first} vs {last}");
    // 5th-harmonic current amplitude by correlation over 10 whole periods, against the
    // T circuit at 250 Hz: the 5th is a negative sequence, so it sees the rotor turning
    // backwards, slip (5ω + ω_r)/(5ω).
    let n = out.len();
    let w5 = TAU * 250.0;
    let (mut c, mut s) = (0.0, 0.0);
    for k in 0..n {
        let t = out.time_s(k);
        c += out.ia[k] * (w5 * t).cos();
        s += out.ia[k] * (w5 * t).sin();
    }
    let amp5 = 2.0 * c.hypot(s) / n as f64;
    let m = MotorParams::default().check().expect("valid");
    let speed = mean(&out.speed_rad_s);
    let slip5_neg = (w5 + speed) / w5;
    let want = equivalent_circuit(&m, 0.05 * 80.0, 250.0, slip5_neg)
        .stator_current
        .abs();
    assert!(
        (amp5 - want).abs() < 0.02 * want,
        "{amp5} vs {want} (slip {slip5_neg})"
    );
}

#[test]
fn friction_is_part_of_the_torque_balance() {
    let motor = MotorParams {
        friction_nm_s_per_rad: 1e-3,
        ..MotorParams::default()
    };
    let m = motor.check().expect("valid");
    let cfg = SimConfig {
        motor: motor.clone(),
        start: Start::Standstill,
        settling_s: 2.5,
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let speed = mean(&out.speed_rad_s);
    let op = operating_point(&m, 80.0, 50.0, &Load::default()).expect("op");
    assert!((speed - op.speed_rad_s).abs() < 0.01 * op.speed_rad_s);
    let balance = Load::default().torque_nm(speed) + 1e-3 * speed;
    assert!((mean(&out.torque_nm) - balance).abs() < 0.01 * balance);
}
