//! What an embedder gets: the refusals of the command line from the `Diagnoser` itself, the
//! thresholds as a checked `DiagnoserConfig`, one shared built-in model, and a file's verdict
//! that reads back from its JSON.

use std::sync::Arc;

use motordiag_diagnose::{
    diagnose_file, diagnose_file_with, CannotTell, DiagnoseError, Diagnoser, DiagnoserConfig,
    DiagnosisModel, FileVerdict,
};

use crate::common::currents;

#[test]
fn the_builtin_model_is_parsed_once_and_shared() {
    let a = DiagnosisModel::builtin();
    let b = DiagnosisModel::builtin();
    assert!(Arc::ptr_eq(&a, &b));
}

#[test]
fn a_diagnoser_refuses_samples_too_large_to_analyse_and_keeps_nothing_of_them() {
    let model = DiagnosisModel::builtin();
    let x = currents(10_000.0, 40.0, 20_000, 3.0, 0.0, 0.005, 5);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    d.push(&x[0][..15_000], &x[1][..15_000], &x[2][..15_000])
        .expect("in range");
    let mut big = x[2][15_000..].to_vec();
    big[123] = 1e300;
    match d.push(&x[0][15_000..], &x[1][15_000..], &big) {
        Err(DiagnoseError::TooLarge { signal, sample, .. }) => {
            // The index is the sample's in the whole stream, as `diagnose` names it in a file.
            assert_eq!((signal, sample), ("ic", 15_123));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(d.samples(), 15_000, "nothing of the refused push was kept");
    // Voltages too, even for a model that does not use them.
    let mut v = x[0][15_000..].to_vec();
    v[7] = -1e13;
    let e = d
        .push_with_voltages(
            [&x[0][15_000..], &x[1][15_000..], &x[2][15_000..]],
            [&v, &v, &v],
        )
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("va sample 15007 is -1e13 V: too large to analyse"),
        "{e}"
    );
    // The same samples in range go on as if nothing had happened.
    let w = d
        .push(&x[0][15_000..], &x[1][15_000..], &x[2][15_000..])
        .expect("in range");
    assert_eq!(w.len(), 1);
    assert_eq!(d.finish().windows, 2);
}

#[test]
fn a_config_out_of_range_is_refused_by_its_field_before_any_diagnosis() {
    let model = DiagnosisModel::builtin();
    let ok = DiagnoserConfig::default();
    assert!(ok.check().is_ok());
    let cases: Vec<(DiagnoserConfig, &str)> = vec![
        (
            DiagnoserConfig {
                fault_probability: Some(1.0),
                ..ok
            },
            "fault_probability",
        ),
        (
            DiagnoserConfig {
                fault_probability: Some(f64::NAN),
                ..ok
            },
            "fault_probability",
        ),
        (
            DiagnoserConfig {
                max_residual_rel: Some(0.0),
                ..ok
            },
            "max_residual_rel",
        ),
        (
            DiagnoserConfig {
                freq_margin_hz: -1.0,
                ..ok
            },
            "freq_margin_hz",
        ),
        (
            DiagnoserConfig {
                sample_rate_tolerance: 1.0,
                ..ok
            },
            "sample_rate_tolerance",
        ),
        (
            {
                let mut c = ok;
                c.rule.min_fault_run = 0;
                c
            },
            "rule.min_fault_run",
        ),
        (
            {
                let mut c = ok;
                c.rule.min_fault_s = Some(f64::INFINITY);
                c
            },
            "rule.min_fault_s",
        ),
    ];
    for (cfg, field) in cases {
        match cfg.check() {
            Err(DiagnoseError::BadConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
        let e = Diagnoser::with_config(&model, 10_000.0, cfg).unwrap_err();
        assert!(
            e.to_string()
                .starts_with(&format!("DiagnoserConfig.{field} is ")),
            "{e}"
        );
        // A file is not even read with it.
        let e = diagnose_file_with("/nonexistent/x.mcap", &model, cfg).unwrap_err();
        assert!(matches!(e, DiagnoseError::BadConfig { .. }), "{e}");
    }
}

#[test]
fn a_fault_probability_threshold_decides_each_window_on_the_fault_classes_together() {
    let model = DiagnosisModel::builtin();
    let h = model.healthy_class();
    // A clear negative sequence: windows of both kinds near the threshold.
    let x = currents(10_000.0, 40.0, 80_000, 3.0, 0.03, 0.005, 9);
    for threshold in [0.05, 0.5, 0.95] {
        let cfg = DiagnoserConfig {
            fault_probability: Some(threshold),
            ..DiagnoserConfig::default()
        };
        let mut d = Diagnoser::with_config(&model, 10_000.0, cfg).expect("a diagnoser");
        let windows = d.push(&x[0], &x[1], &x[2]).expect("push");
        assert_eq!(windows.len(), 8);
        for w in &windows {
            // The law, checked against the window's own class probabilities.
            let fault = 1.0 - w.probabilities[h] >= threshold;
            assert_eq!(w.verdict.is_fault(), Some(fault), "{threshold}: {w:?}");
            let p = if fault {
                1.0 - w.probabilities[h]
            } else {
                w.probabilities[h]
            };
            assert_eq!(w.verdict.probability(), p);
        }
    }
}

#[test]
fn the_supply_margin_and_the_distortion_gate_are_the_configs() {
    let model = DiagnosisModel::builtin();
    let (_, hi) = model.supply_range_hz();
    // 1 Hz above the highest training supply: inside the default 2 Hz margin.
    let x = currents(10_000.0, hi + 1.0, 20_000, 3.0, 0.0, 0.005, 3);
    let run = |cfg: DiagnoserConfig| {
        let mut d = Diagnoser::with_config(&model, 10_000.0, cfg).expect("a diagnoser");
        d.push(&x[0], &x[1], &x[2]).expect("push")
    };
    let default = run(DiagnoserConfig::default());
    assert!(default.iter().all(|w| w.verdict.class().is_some()));
    let strict = run(DiagnoserConfig {
        freq_margin_hz: 0.5,
        ..DiagnoserConfig::default()
    });
    assert!(strict.iter().all(|w| matches!(
        w.verdict.reason(),
        Some(CannotTell::OutsideSupplyRange { .. })
    )));
    // A gate below the 0.5 % noise's residual: every window distorted, with that limit.
    let gated = run(DiagnoserConfig {
        max_residual_rel: Some(1e-4),
        ..DiagnoserConfig::default()
    });
    for w in &gated {
        match w.verdict.reason() {
            Some(CannotTell::Distorted { limit, .. }) => assert_eq!(*limit, 1e-4),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn a_files_verdict_is_the_diagnosers_and_reads_back_from_its_json() {
    let model = DiagnosisModel::builtin();
    let fs = 10_000.0;
    let x = currents(fs, 47.0, 35_000, 3.0, 0.02, 0.005, 21);
    let log = motordiag_log::CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 0,
        ia: x[0].clone(),
        ib: x[1].clone(),
        ic: x[2].clone(),
        metadata: Vec::new(),
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("m.mcap");
    motordiag_log::write_log_file(&path, &log, &Default::default()).expect("write");
    let file = diagnose_file(&path, &model).expect("diagnosed");
    // The independent reference: the same samples pushed whole into a diagnoser.
    let mut d = Diagnoser::new(&model, fs).expect("a diagnoser");
    d.push(&x[0], &x[1], &x[2]).expect("push");
    assert_eq!(file.verdict, d.finish());
    assert_eq!(file.path, path.display().to_string());
    let text = serde_json::to_string_pretty(&file).expect("json");
    let back: FileVerdict = serde_json::from_str(&text).expect("reads back");
    assert_eq!(back, file);
    assert_eq!(serde_json::to_string_pretty(&back).expect("json"), text);
    // The bytes of a file diagnose as the file does.
    let bytes = std::fs::read(&path).expect("read");
    let v = motordiag_diagnose::diagnose_bytes(&bytes, &file.path, &model).expect("bytes");
    assert_eq!(v, file);
}

#[test]
fn a_file_at_a_rate_outside_the_analysed_range_is_refused_by_its_name() {
    let model = DiagnosisModel::builtin();
    let fs = 50.0;
    let x = currents(fs, 5.0, 200, 3.0, 0.0, 0.005, 2);
    let log = motordiag_log::CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 0,
        ia: x[0].clone(),
        ib: x[1].clone(),
        ic: x[2].clone(),
        metadata: Vec::new(),
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("slow.mcap");
    motordiag_log::write_log_file(&path, &log, &Default::default()).expect("write");
    let e = diagnose_file(&path, &model).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: sample rate 50 Hz; motordiag takes 100 Hz to 1 MHz (resample the log)",
            path.display()
        )
    );
}
