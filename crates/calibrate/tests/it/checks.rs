//! Every setting of [`CalibrationConfig`] and [`MotorTraining`] is checked before any work,
//! and each refusal names its field.

use motordiag_calibrate::{CalibrateError, CalibrationConfig, MotorTraining, TrainProblem};

#[test]
fn each_calibration_setting_out_of_range_is_refused_with_its_field() {
    let d = CalibrationConfig::default;
    let cases: [(&str, CalibrationConfig); 12] = [
        (
            "supply_range_hz",
            CalibrationConfig {
                supply_range_hz: (60.0, 50.0),
                ..d()
            },
        ),
        (
            "supply_range_hz",
            CalibrationConfig {
                supply_range_hz: (0.0, 50.0),
                ..d()
            },
        ),
        (
            "max_iterations",
            CalibrationConfig {
                max_iterations: 0,
                ..d()
            },
        ),
        (
            "max_gain_ratio",
            CalibrationConfig {
                max_gain_ratio: 1.0,
                ..d()
            },
        ),
        (
            "gain_prior",
            CalibrationConfig {
                gain_prior: 0.0,
                ..d()
            },
        ),
        (
            "max_unbalance",
            CalibrationConfig {
                max_unbalance: 1.0,
                ..d()
            },
        ),
        (
            "max_unbalance",
            CalibrationConfig {
                max_unbalance: f64::NAN,
                ..d()
            },
        ),
        (
            "load_torque_nm",
            CalibrationConfig {
                load_torque_nm: Some(-1.0),
                ..d()
            },
        ),
        (
            "current_scale",
            CalibrationConfig {
                current_scale: Some(0.0),
                ..d()
            },
        ),
        (
            "current_scale",
            CalibrationConfig {
                current_scale: Some(f64::INFINITY),
                ..d()
            },
        ),
        (
            "sim_duration_s",
            CalibrationConfig {
                sim_duration_s: 0.0,
                ..d()
            },
        ),
        (
            "sim_duration_s",
            CalibrationConfig {
                sim_duration_s: f64::NAN,
                ..d()
            },
        ),
    ];
    assert!(d().check().is_ok());
    for (want, cfg) in cases {
        match cfg.check() {
            Err(CalibrateError::Config { field, .. }) => assert_eq!(field, want, "{cfg:?}"),
            other => panic!("{want}: expected CalibrateError::Config, got {other:?}"),
        }
    }
    // No interference kept is a choice, not an error.
    let none = CalibrationConfig {
        max_interference_samples: 0,
        ..d()
    };
    assert!(none.check().is_ok());
}

/// The refusal of `t`'s check.
fn problem(t: MotorTraining) -> TrainProblem {
    match t.check() {
        Err(CalibrateError::Train(p)) => p,
        other => panic!("expected CalibrateError::Train, got {other:?}"),
    }
}

#[test]
fn each_training_setting_out_of_range_is_refused_with_its_field() {
    let d = MotorTraining::default;
    assert!(d().check().is_ok());
    for (field, t) in [
        (
            "severities_pct",
            MotorTraining {
                severities_pct: vec![],
                ..d()
            },
        ),
        (
            "resistances_rel",
            MotorTraining {
                resistances_rel: vec![],
                ..d()
            },
        ),
        (
            "phases",
            MotorTraining {
                phases: vec![],
                ..d()
            },
        ),
        ("seeds", MotorTraining { seeds: 0, ..d() }),
        (
            "healthy_runs",
            MotorTraining {
                healthy_runs: 0,
                ..d()
            },
        ),
    ] {
        assert_eq!(problem(t), TrainProblem::EmptyGrid { field });
    }
    for s in [0.0, 120.0, f64::NAN] {
        let t = MotorTraining {
            severities_pct: vec![10.0, s],
            ..d()
        };
        assert!(
            matches!(problem(t), TrainProblem::BadSeverity { .. }),
            "{s}"
        );
    }
    for r in [0.0, -1.0, f64::INFINITY] {
        let t = MotorTraining {
            resistances_rel: vec![r],
            ..d()
        };
        assert!(
            matches!(problem(t), TrainProblem::BadResistance { .. }),
            "{r}"
        );
    }
    let drift = |field: &'static str, t: MotorTraining| {
        assert!(
            matches!(problem(t), TrainProblem::BadDrift { field: f, .. } if f == field),
            "{field}"
        );
    };
    drift(
        "unbalance_drift",
        MotorTraining {
            unbalance_drift: -0.1,
            ..d()
        },
    );
    drift(
        "negative_sequence_drift",
        MotorTraining {
            negative_sequence_drift: 1.0,
            ..d()
        },
    );
    drift(
        "gain_drift",
        MotorTraining {
            gain_drift: f64::NAN,
            ..d()
        },
    );
    drift(
        "interference_drift",
        MotorTraining {
            interference_drift: 2.0,
            ..d()
        },
    );
    assert_eq!(
        problem(MotorTraining {
            window_s: 2.0,
            ..d()
        }),
        TrainProblem::WindowNotBaseline { window_s: 2.0 }
    );
    for hop_s in [0.0, 1.5, f64::NAN] {
        let t = MotorTraining { hop_s, ..d() };
        assert!(matches!(problem(t), TrainProblem::BadHop { .. }), "{hop_s}");
    }
    assert_eq!(
        problem(MotorTraining {
            duration_s: 0.5,
            ..d()
        }),
        TrainProblem::RunShorterThanWindow {
            duration_s: 0.5,
            window_s: 1.0
        }
    );
    assert_eq!(
        problem(MotorTraining {
            min_fault_s: -1.0,
            ..d()
        }),
        TrainProblem::BadFaultTime { min_fault_s: -1.0 }
    );
    assert_eq!(
        problem(MotorTraining {
            supply_range_hz: (50.0, 50.0),
            ..d()
        }),
        TrainProblem::BadSupplyRange {
            lo_hz: 50.0,
            hi_hz: 50.0
        }
    );
}
