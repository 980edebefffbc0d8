//! Configuration: parsing, round trips, validation errors.

use super::*;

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
    // The message says what failed, the parser's error (typed, as the source) says where.
    let cause = |e: &TwinError| {
        std::error::Error::source(e)
            .map(|s| s.to_string())
            .unwrap_or_default()
    };
    let e = MotorParams::from_toml_str("stator_resistance_ohm = 1.0").expect_err("missing");
    assert!(matches!(e, TwinError::Parse { format: "TOML", .. }), "{e}");
    assert_eq!(e.to_string(), "the text is not TOML motor parameters");
    assert!(cause(&e).contains("rotor_resistance_ohm"), "{}", cause(&e));
    let e = MotorParams::from_json_str("{\"bogus\": 1}").expect_err("unknown");
    assert!(cause(&e).contains("bogus"), "{}", cause(&e));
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
            ..Fault::healthy()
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
fn a_diverging_run_is_an_error_not_nan_samples() {
    // 100 000 pole pairs: no motor has them, and the run leaves the finite numbers within a
    // few samples; it must say so instead of returning NaN currents.
    let cfg = motordiag_twin::SimConfig {
        motor: motordiag_twin::MotorParams {
            pole_pairs: 100_000,
            ..motordiag_twin::MotorParams::paper_500w()
        },
        duration_s: 0.1,
        ..motordiag_twin::SimConfig::default()
    };
    match motordiag_twin::simulate(&cfg) {
        Err(e @ motordiag_twin::TwinError::Diverged { .. }) => {
            assert!(e.to_string().contains("pole pairs"), "{e}");
        }
        Err(other) => panic!("another error: {other}"),
        Ok(out) => panic!(
            "a run of {} samples, finite: {}",
            out.len(),
            out.ia.iter().all(|x| x.is_finite())
        ),
    }
}
