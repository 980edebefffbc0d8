//! End-to-end tests of the diagnosis pipeline: `dataset`, `train`, `evaluate`, `diagnose`,
//! run as the real binary in temporary folders.

use std::path::Path;

use crate::common::{json, motordiag, ok};

#[test]
fn builtin_model_rebuilds_identically() {
    // The commands of crates/diagnose/models/README.md, on the debug binary: IEEE arithmetic without
    // fast-math gives the same bits at every optimisation level.
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &[
            "dataset",
            "-o",
            "data",
            "-q",
            "--supply-hz",
            "20,30,40,50,60",
            "--sample-rate-hz",
            "1000,2000,5000,10000",
            "--noise-pct",
            "0.1,0.5,1",
            "--seeds",
            "2",
        ],
    );
    ok(
        dir.path(),
        &[
            "train",
            "data/manifest.csv",
            "--features",
            "physics",
            "-o",
            "model.json",
            "-q",
        ],
    );
    let rebuilt = std::fs::read_to_string(dir.path().join("model.json")).unwrap();
    let shipped = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/diagnose/models/builtin.json"),
    )
    .unwrap();
    assert!(
        rebuilt == shipped,
        "crates/diagnose/models/builtin.json is stale: rebuild it with the commands in crates/diagnose/models/README.md"
    );
}

#[test]
fn tiny_dataset_tells_healthy_from_mu10_on_held_out_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let grid = [
        "--supply-hz",
        "30,50",
        "--fault-fractions",
        "0,0.1",
        "--fault-resistances-ohm",
        "0.2",
        "--noise-pct",
        "1",
        "--duration-s",
        "1",
        "-q",
    ];
    let mut train_args = vec!["dataset", "-o", "train", "--seeds", "3"];
    train_args.extend(grid);
    ok(dir.path(), &train_args);
    let mut test_args = vec![
        "dataset",
        "-o",
        "test",
        "--seeds",
        "2",
        "--seed-offset",
        "100",
    ];
    test_args.extend(grid);
    ok(dir.path(), &test_args);
    // The paper's features and classifier.
    ok(
        dir.path(),
        &["train", "train/manifest.csv", "-o", "m.json", "-q"],
    );
    let manifest = std::fs::read_to_string(dir.path().join("test/manifest.csv")).unwrap();
    let mut files = Vec::new();
    let mut labels = Vec::new();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        files.push(format!("test/{}", cols[0]));
        labels.push(cols[1].to_string());
    }
    assert_eq!(files.len(), 8);
    let mut args = vec!["diagnose", "--model", "m.json", "--json"];
    args.extend(files.iter().map(String::as_str));
    let v = json(dir.path(), &args);
    let verdicts = v.as_array().unwrap();
    assert_eq!(verdicts.len(), files.len());
    for (verdict, label) in verdicts.iter().zip(&labels) {
        assert_eq!(verdict["class"], label.as_str(), "{verdict}");
        let kind = if label == "healthy" {
            "healthy"
        } else {
            "fault"
        };
        assert_eq!(verdict["verdict"], kind);
    }
    // The same split through `evaluate --test`: one fold, every test window scored once.
    let v = json(
        dir.path(),
        &[
            "evaluate",
            "train/manifest.csv",
            "--test",
            "test/manifest.csv",
            "--classifiers",
            "svm,knn",
            "--json",
            "-q",
        ],
    );
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r["split"], "test");
        assert_eq!(r["report"]["n_test"], 8);
        // Judged per log as `diagnose` judges a log: the 8 test logs, all right.
        assert_eq!(r["per_log"]["logs"], 8);
        assert_eq!(r["per_log"]["accuracy"], 1.0);
        assert_eq!(r["per_log"]["balanced_accuracy"], 1.0);
        assert_eq!(r["per_log"]["false_alarms"], 0.0);
        assert_eq!(
            r["report"]["metrics"]["accuracy"], 1.0,
            "{}",
            r["report"]["classifier"]
        );
    }
}

#[test]
fn builtin_model_flags_an_unseen_fault_and_passes_a_healthy_motor() {
    let dir = tempfile::tempdir().unwrap();
    // 45 Hz and r_f = 0.5 ohm are not in the built-in model's training grid.
    let common = [
        "--supply-hz",
        "45",
        "--fault-resistances-ohm",
        "0.5",
        "--seeds",
        "1",
        "--seed-offset",
        "777",
        "--duration-s",
        "2",
        "-q",
    ];
    let mut a = vec!["dataset", "-o", "d", "--fault-fractions", "0,0.05"];
    a.extend(common);
    ok(dir.path(), &a);
    let manifest = std::fs::read_to_string(dir.path().join("d/manifest.csv")).unwrap();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let v = json(
            dir.path(),
            &["diagnose", "--json", &format!("d/{}", cols[0])],
        );
        let fault = cols[1] != "healthy";
        let kind = if fault { "fault" } else { "healthy" };
        assert_eq!(v[0]["verdict"], kind, "{}", v[0]["sentence"]);
        assert_eq!(v[0]["windows"], 2);
        assert!((v[0]["supply_hz"].as_f64().unwrap() - 45.0).abs() < 0.01);
    }
}

#[test]
fn a_log_shorter_than_a_window_cannot_tell() {
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &[
            "dataset",
            "-o",
            "d",
            "--supply-hz",
            "50",
            "--fault-fractions",
            "0",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "1",
            "--duration-s",
            "0.5",
            "-q",
        ],
    );
    let name = std::fs::read_dir(dir.path().join("d"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().into_string().unwrap())
        .find(|n| n.ends_with(".mcap"))
        .unwrap();
    let v = json(dir.path(), &["diagnose", "--json", &format!("d/{name}")]);
    assert_eq!(v[0]["verdict"], "cannot_tell");
    assert_eq!(v[0]["reason"]["kind"], "too_short");
    assert!(v[0]["sentence"].as_str().unwrap().contains("shorter than"));
    // `features` has nothing to show: an error that says why, exit 1.
    let o = motordiag(dir.path(), &["features", &format!("d/{name}")]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("5000 samples (0.500 s), shorter than one feature window of 10000"),
        "{err}"
    );
}

#[test]
fn bad_inputs_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("junk.mcap"), b"\x89MCAP0\r\nnot really").unwrap();
    let out = motordiag(dir.path(), &["diagnose", "junk.mcap"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: reading currents from junk.mcap"),
        "{err}"
    );

    std::fs::write(dir.path().join("m.csv"), "file,class\na,b\n").unwrap();
    let out = motordiag(dir.path(), &["train", "m.csv", "-o", "model.json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no `path` column"));
    assert!(!dir.path().join("model.json").exists());

    std::fs::write(
        dir.path().join("bad-model.json"),
        "{\"format_version\": 99}",
    )
    .unwrap();
    let out = motordiag(
        dir.path(),
        &["diagnose", "--model", "bad-model.json", "junk.mcap"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("version"));

    let out = motordiag(dir.path(), &["dataset", "-o", "d", "--seeds", "zero"]);
    assert_eq!(out.status.code(), Some(2), "bad flags are usage errors");
}

#[test]
fn dataset_continues_where_it_stopped_and_evaluate_reports_grouped_splits() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "dataset",
        "-o",
        "d",
        "--supply-hz",
        "30,50",
        "--fault-fractions",
        "0,0.1",
        "--fault-resistances-ohm",
        "0.2",
        "--seeds",
        "3",
        "--duration-s",
        "1",
        "-q",
    ];
    let first = ok(dir.path(), &args);
    assert!(first.contains("12 logs (12 new, 0 kept"), "{first}");
    // Lose one log, as an interrupted run would.
    let victim = std::fs::read_dir(dir.path().join("d"))
        .unwrap()
        .filter_map(|e| e.ok())
        .find(|e| e.file_name().to_string_lossy().ends_with(".mcap"))
        .unwrap()
        .path();
    std::fs::remove_file(&victim).unwrap();
    let second = ok(dir.path(), &args);
    assert!(second.contains("12 logs (1 new, 11 kept"), "{second}");

    let v = json(
        dir.path(),
        &[
            "evaluate",
            "d/manifest.csv",
            "--classifiers",
            "knn,lda",
            "--splits",
            "cv,supply,noise",
            "--cv",
            "3",
            "--json",
            "-q",
        ],
    );
    let rows = v["rows"].as_array().unwrap();
    // noise has a single value, so it is skipped with a note.
    assert_eq!(rows.len(), 4);
    assert!(v["notes"][0].as_str().unwrap().contains("noise_pct"));
    for r in rows {
        let m = &r["report"]["metrics"];
        for k in ["accuracy", "precision", "recall", "f1", "balanced_accuracy"] {
            let x = m[k].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&x), "{k} = {x}");
        }
        assert_eq!(
            r["report"]["n_test"], 12,
            "every window tested exactly once"
        );
    }
}

#[test]
fn features_report_the_supply_and_a_consistent_2f_ripple() {
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &[
            "dataset",
            "-o",
            "d",
            "--supply-hz",
            "35",
            "--fault-fractions",
            "0.05",
            "--fault-resistances-ohm",
            "0.5",
            "--seeds",
            "1",
            "--duration-s",
            "1",
            "-q",
        ],
    );
    let manifest = std::fs::read_to_string(dir.path().join("d/manifest.csv")).unwrap();
    let file = manifest.lines().nth(1).unwrap().split(',').next().unwrap();
    let v = json(dir.path(), &["features", "--json", &format!("d/{file}")]);
    let w = &v["windows"][0];
    assert!((w["supply"]["frequency_hz"].as_f64().unwrap() - 35.0).abs() < 0.01);
    // For currents I1 + I2 (positive and negative sequence), the Park modulus is
    // |I1| + |I2| cos(2ωt + φ) to first order: its 2f amplitude over its mean is |I2|/|I1|.
    let ripple =
        w["twice_supply"]["amplitude"].as_f64().unwrap() / w["modulus"]["mean"].as_f64().unwrap();
    let neg = w["sequence"]["ratio"].as_f64().unwrap();
    assert!(neg > 0.005, "a 5 % fault unbalances the currents: {neg}");
    assert!(
        (ripple - neg).abs() < 0.05 * neg,
        "ripple {ripple} vs I2/I1 {neg}"
    );
    assert_eq!(w["ami"]["values"].as_array().unwrap().len(), 101);
    let text = ok(dir.path(), &["features", &format!("d/{file}")]);
    assert!(text.contains("f = 35.0"), "{text}");
}

#[test]
fn a_1_khz_60_hz_dataset_trains_and_diagnoses() {
    // Low sample rate: location = Fs / (2 f) ≈ 8 lags, so the ±50-lag AMI window is rescaled
    // onto lags 1..15 and keeps its 101 values.
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &[
            "dataset",
            "-o",
            "d",
            "--sample-rate-hz",
            "1000",
            "--supply-hz",
            "50,60",
            "--fault-fractions",
            "0,0.05",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "2",
            "--duration-s",
            "2",
            "-q",
        ],
    );
    let out = ok(
        dir.path(),
        &["train", "d/manifest.csv", "-o", "m.json", "-q"],
    );
    assert!(out.contains("101 features"), "{out}");
    let manifest = std::fs::read_to_string(dir.path().join("d/manifest.csv")).unwrap();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let v = json(
            dir.path(),
            &[
                "diagnose",
                "--model",
                "m.json",
                "--json",
                &format!("d/{}", cols[0]),
            ],
        );
        assert_eq!(v[0]["class"], cols[1], "{}", v[0]["sentence"]);
    }
}

#[test]
fn builtin_model_diagnoses_60_hz_at_1_khz_and_cannot_tell_outside_its_rates() {
    let dir = tempfile::tempdir().unwrap();
    let simulate = |out: &str, rate: &str, duration: &str, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "-o",
            out,
            "--supply-hz",
            "60",
            "--sample-rate-hz",
            rate,
            "--duration-s",
            duration,
            "--noise-pct",
            "0.2",
            "--seed",
            "2",
        ];
        args.extend(extra);
        ok(dir.path(), &args);
    };
    // 60 Hz mains at 1 kHz, inside the built-in model's supply and rate range; r_f = 0.5 ohm
    // is not among its training resistances.
    simulate("healthy.mcap", "1000", "4", &[]);
    simulate(
        "fault.mcap",
        "1000",
        "4",
        &["--fault-fraction", "0.05", "--fault-resistance-ohm", "0.5"],
    );
    let v = json(dir.path(), &["diagnose", "--json", "healthy.mcap"]);
    assert_eq!(v[0]["verdict"], "healthy", "{}", v[0]["sentence"]);
    assert_eq!(v[0]["decided"], 4);
    assert!((v[0]["supply_hz"].as_f64().unwrap() - 60.0).abs() < 0.01);
    let v = json(dir.path(), &["diagnose", "--json", "fault.mcap"]);
    assert_eq!(v[0]["verdict"], "fault", "{}", v[0]["sentence"]);
    assert_eq!(v[0]["class"], "mu5", "{}", v[0]["sentence"]);
    // Rates outside the 1-10 kHz it was trained at: cannot tell, the rate named, what to do
    // said, and no error.
    for rate in ["500", "20000"] {
        let file = format!("at{rate}.mcap");
        simulate(&file, rate, "2", &[]);
        let v = json(dir.path(), &["diagnose", "--json", &file]);
        assert_eq!(v[0]["verdict"], "cannot_tell", "{}", v[0]["sentence"]);
        assert_eq!(v[0]["reason"]["kind"], "outside_sample_rate");
        assert_eq!(v[0]["reason"]["trained_min_hz"], 1000.0);
        assert_eq!(v[0]["reason"]["trained_max_hz"], 10000.0);
        let text = ok(dir.path(), &["diagnose", &file]);
        assert!(
            text.contains(&format!(
                "Cannot tell: the log is sampled at {rate} Hz, outside the model's training rates (1000-10000 Hz)"
            )),
            "{text}"
        );
        assert!(
            text.contains("calibrate a model for this motor")
                && text.contains("motordiag train --motor"),
            "{text}"
        );
    }
}
