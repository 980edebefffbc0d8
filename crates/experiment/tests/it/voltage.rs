//! The voltage features end to end: logs with voltages → the motor's circuit from the log →
//! a trained model carrying it → a diagnosis that needs the voltages.

use motordiag_classify::ClassifierKind;
use motordiag_diagnose::{diagnose_file, read_log, Diagnoser, Verdict};
use motordiag_experiment::{
    feature_set_name, log_circuit, motor_circuit, train, Condition, MotorSpec, NoProgress, Noise,
    TrainConfig,
};
use motordiag_features::FeatureSet;
use motordiag_log::{Compression, Layout};

use crate::chain;

fn cond(mu: f64, unbalance_pct: f64, angle: f64, seed: u64) -> Condition {
    Condition {
        supply_hz: 45.0,
        fault_fraction: mu,
        noise: Noise::PercentOfPeak(0.5),
        unbalance_pct,
        unbalance_angle_deg: angle,
        voltage_noise_pct: Some(0.5),
        duration_s: 3.0,
        seed,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

fn write(c: &Condition, path: &std::path::Path) {
    let out = motordiag_twin::simulate(&c.sim_config().unwrap()).unwrap();
    c.write_mcap(out, path, Layout::Cdr, Compression::Zstd)
        .unwrap();
}

#[test]
fn a_voltage_model_trains_from_logs_with_voltages_and_needs_them() {
    assert_eq!(feature_set_name(FeatureSet::Voltage), "voltage");
    let dir = tempfile::tempdir().unwrap();
    let mut rows = vec!["path,label,group".to_string()];
    for (k, (mu, u, angle)) in [
        (0.0, 1.0, 30.0),
        (0.0, 2.0, -100.0),
        (0.0, 0.5, 170.0),
        (0.05, 1.0, 60.0),
        (0.05, 2.0, -20.0),
        (0.05, 0.5, 120.0),
    ]
    .into_iter()
    .enumerate()
    {
        let c = cond(mu, u, angle, k as u64);
        let name = format!("log{k}.mcap");
        write(&c, &dir.path().join(&name));
        rows.push(format!("{name},{},g{k}", c.label()));
    }
    let manifest = dir.path().join("manifest.csv");
    std::fs::write(&manifest, rows.join("\n")).unwrap();
    // The circuit comes from the log's motor record and load.
    let log = read_log(&dir.path().join("log0.mcap")).unwrap();
    let c0 = cond(0.0, 1.0, 0.0, 0);
    let want = motor_circuit(&c0.motor.params, &c0.load.resolve(&c0.motor)).unwrap();
    assert_eq!(
        log_circuit(&log.log, &dir.path().join("log0.mcap")).unwrap(),
        want
    );

    let cfg = TrainConfig {
        manifest: manifest.clone(),
        features: FeatureSet::Voltage,
        classifier: ClassifierKind::Lda,
        window_s: 1.0,
        supply_range_hz: (20.0, 60.0),
        seed: 1,
    };
    let model = train(&cfg, &NoProgress).unwrap();
    assert_eq!(model.features().circuit, Some(want));
    // A fresh faulty log on a 1.5 % unbalanced supply: every window a fault.
    let path = dir.path().join("test.mcap");
    write(&cond(0.05, 1.5, -70.0, 99), &path);
    let log = read_log(&path).unwrap();
    let v = log.voltages.as_ref().unwrap();
    let mut d = Diagnoser::new(&model, 10_000.0).unwrap();
    let l = &log.log;
    let w = d
        .push_with_voltages([&l.ia, &l.ib, &l.ic], [&v[0], &v[1], &v[2]])
        .unwrap();
    assert_eq!(w.len(), 3);
    assert!(
        w.iter().all(|w| matches!(w.verdict, Verdict::Fault { .. })),
        "{w:?}"
    );
    let e = d.push(&l.ia, &l.ib, &l.ic).unwrap_err();
    assert!(e.to_string().contains("no phase voltages"), "{e}");
    // The file diagnosis reads the voltages for a voltage model.
    let v = diagnose_file(&path, &model).unwrap();
    assert_eq!(v.verdict.per_window, w);

    // A log without voltages in the manifest is refused, naming it.
    let plain = Condition {
        voltage_noise_pct: None,
        ..cond(0.0, 1.0, 0.0, 7)
    };
    write(&plain, &dir.path().join("plain.mcap"));
    let e = chain(&diagnose_file(dir.path().join("plain.mcap"), &model).unwrap_err());
    assert!(e.contains("no phase voltages"), "{e}");
    rows.push("plain.mcap,healthy,gp".into());
    std::fs::write(&manifest, rows.join("\n")).unwrap();
    let e = chain(&train(&cfg, &NoProgress).unwrap_err());
    assert!(
        e.contains("plain.mcap") && e.contains("no phase voltages"),
        "{e}"
    );
    // The path is named once.
    assert_eq!(e.matches("plain.mcap").count(), 1, "{e}");

    // Voltages far out of range (a unit slip) are named, not turned into NaN features.
    let c = cond(0.0, 1.0, 0.0, 8);
    let mut out = motordiag_twin::simulate(&c.sim_config().unwrap()).unwrap();
    out.va[5_000] = 1e300;
    let huge = dir.path().join("huge.mcap");
    c.write_mcap(out, &huge, Layout::Cdr, Compression::Zstd)
        .unwrap();
    let e = chain(&diagnose_file(&huge, &model).unwrap_err());
    assert!(
        e.contains("huge.mcap") && e.contains("va sample 5000 is 1e300 V: too large"),
        "{e}"
    );
}
