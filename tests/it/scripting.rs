//! What a newcomer and a script rely on (issue 23): `diagnose`'s exit codes for its verdicts,
//! `--json` on every reporting command, a nameplate checked as printed, the demo's folder, a
//! report that says "—" where there is no verdict.

use std::path::Path;

use crate::common::{json, motordiag, ok};

/// A 60 Hz, 1 kHz twin log of 3 s at 0.2 % noise (inside the built-in model's range), with
/// `extra` arguments to `simulate`.
fn log(d: &Path, out: &str, rate: &str, extra: &[&str]) {
    let mut args = vec![
        "simulate",
        "-o",
        out,
        "--supply-hz",
        "60",
        "--sample-rate-hz",
        rate,
        "--duration-s",
        "3",
        "--noise-pct",
        "0.2",
        "--seed",
        "3",
    ];
    args.extend(extra);
    ok(d, &args);
}

#[test]
fn diagnose_exits_0_healthy_3_fault_4_cannot_tell_1_error_2_usage() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    log(d, "healthy.mcap", "1000", &[]);
    log(
        d,
        "fault.mcap",
        "1000",
        &["--fault-fraction", "0.05", "--fault-resistance-ohm", "0.5"],
    );
    // Outside the built-in model's training rates: cannot tell.
    log(d, "at500.mcap", "500", &[]);
    std::fs::write(d.join("junk.mcap"), "not a log").unwrap();
    let code = |args: &[&str]| motordiag(d, args).status.code();
    assert_eq!(code(&["diagnose", "healthy.mcap"]), Some(0));
    assert_eq!(code(&["diagnose", "fault.mcap"]), Some(3));
    assert_eq!(code(&["diagnose", "at500.mcap"]), Some(4));
    // Over several files: a fault anywhere, else a cannot tell anywhere.
    assert_eq!(code(&["diagnose", "healthy.mcap", "at500.mcap"]), Some(4));
    assert_eq!(
        code(&["diagnose", "at500.mcap", "fault.mcap", "healthy.mcap"]),
        Some(3)
    );
    // The same with --json, whose verdicts say the same.
    let v = json(d, &["diagnose", "--json", "fault.mcap", "healthy.mcap"]);
    assert_eq!(v[0]["verdict"], "fault");
    assert_eq!(v[1]["verdict"], "healthy");
    // A file that cannot be read is an error (1), the other files' verdicts still printed.
    let out = motordiag(d, &["diagnose", "--json", "junk.mcap", "fault.mcap"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v[0]["verdict"], "fault");
    assert_eq!(
        code(&["diagnose", "--no-such-flag", "healthy.mcap"]),
        Some(2)
    );
    // The help says so.
    let help = ok(d, &["diagnose", "--help"]);
    assert!(
        help.contains("0 every file reads healthy, 3 some file reads a fault,")
            && help.contains("4 no file reads a fault and some cannot tell"),
        "{help}"
    );
}

#[test]
fn motor_takes_horsepower_prints_what_it_assumed_and_reports_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The real motor of tests/data/real: 0.75 hp is its 0.56 kW.
    let plate = [
        "--voltage-v",
        "230",
        "--current-a",
        "3",
        "--speed-rpm",
        "1725",
        "--supply-hz",
        "60",
        "--poles",
        "4",
    ];
    let run = |power: &[&str], out: &str, json: bool| {
        let mut args = vec!["motor"];
        args.extend(power);
        args.extend(plate);
        args.extend(["-o", out]);
        if json {
            args.push("--json");
        }
        ok(d, &args)
    };
    let text = run(&["--power-hp", "0.75"], "hp.toml", false);
    assert!(
        text.contains("rated point: 0.559 kW, efficiency 0.809 (assumed: the IE3 minimum")
            && text.contains("power factor 0.579 (implied by"),
        "{text}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&run(&["--power-kw", "0.56"], "kw.toml", true)).unwrap();
    assert_eq!(v["output"], "kw.toml");
    assert_eq!(v["power_kw"], 0.56);
    assert_eq!(v["efficiency_from_plate"], false);
    assert_eq!(v["power_factor_from_plate"], false);
    assert_eq!(v["motor"]["pole_pairs"], 2);
    assert!(
        (v["power_factor"].as_f64().unwrap() - 0.579).abs() < 1e-3,
        "{v}"
    );
    // Within 0.06 % of 0.56 kW: nearly the same motor.
    let rs = |f: &str| {
        let t = std::fs::read_to_string(d.join(f)).unwrap();
        let m: toml::Value = toml::from_str(&t).unwrap();
        m["stator_resistance_ohm"].as_float().unwrap()
    };
    assert!((rs("hp.toml") / rs("kw.toml") - 1.0).abs() < 0.01);
    let text = run(
        &["--power-kw", "0.56", "--power-factor", "0.72"],
        "pf.toml",
        false,
    );
    assert!(
        text.contains("power factor 0.720 (given)")
            && text.contains("(implied by the power factor)"),
        "{text}"
    );
    // One of the two powers, not both, not neither.
    let both = motordiag(
        d,
        &[
            "motor",
            "--power-kw",
            "0.56",
            "--power-hp",
            "0.75",
            "--voltage-v",
            "230",
            "--current-a",
            "3",
            "--speed-rpm",
            "1725",
            "--supply-hz",
            "60",
            "-o",
            "x.toml",
        ],
    );
    assert_eq!(both.status.code(), Some(2));
    let help = ok(d, &["motor", "--help"]);
    assert!(
        help.contains("--power-hp") && help.contains("a shorted winding sits between two"),
        "{help}"
    );
}

#[test]
fn a_nameplate_that_cannot_be_one_motor_is_one_error_naming_its_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [(&[&str], &[&str]); 4] = [
        // Issue 20 item 10: 1 W at 10 kV, 1000 A.
        (
            &["0.001", "10000", "1000", "1450", "50"],
            &["0.001 kW", "10000 V", "1000 A", "power factor"],
        ),
        // 10 rpm at 60 Hz: 720 poles, synchronous.
        (
            &["1", "400", "2", "10", "60"],
            &["rated speed 10 rpm", "60 Hz", "720 poles", "synchronous"],
        ),
        // Just under synchronous: slip 5.6e-7.
        (
            &["0.56", "230", "3", "1799.999", "60"],
            &[
                "rated speed 1799.999 rpm",
                "0.0000556 % below it (slip), outside 0.1-15 %",
            ],
        ),
        // 30 % slip.
        (
            &["0.56", "230", "3", "1260", "60"],
            &["rated speed 1260 rpm", "30 % below it (slip)"],
        ),
    ];
    for (plate, words) in cases {
        let out = motordiag(
            d,
            &[
                "motor",
                "--power-kw",
                plate[0],
                "--voltage-v",
                plate[1],
                "--current-a",
                plate[2],
                "--speed-rpm",
                plate[3],
                "--supply-hz",
                plate[4],
                "--poles",
                if plate[3] == "10" { "720" } else { "4" },
                "-o",
                "m.toml",
            ],
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{plate:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: nameplate: "), "{err}");
        for w in words {
            assert!(err.contains(w), "{plate:?}: {w}: {err}");
        }
        assert!(!d.join("m.toml").exists());
    }
}

#[test]
fn train_and_dataset_report_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let v = json(
        d,
        &[
            "dataset",
            "-o",
            "data",
            "--supply-hz",
            "40",
            "--fault-fractions",
            "0,0.05",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "2",
            "--duration-s",
            "2",
            "-q",
            "--json",
        ],
    );
    assert_eq!(v["logs"], 4, "{v}");
    assert_eq!(v["new"], 4);
    assert_eq!(v["kept"], 0);
    assert_eq!(v["redone"], 0);
    assert_eq!(v["manifest"], "data/manifest.csv");
    // Run again: every log kept.
    let again = json(
        d,
        &[
            "dataset",
            "-o",
            "data",
            "--supply-hz",
            "40",
            "--fault-fractions",
            "0,0.05",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "2",
            "--duration-s",
            "2",
            "-q",
            "--json",
        ],
    );
    assert_eq!(
        (again["kept"].as_u64(), again["new"].as_u64()),
        (Some(4), Some(0))
    );
    let v = json(
        d,
        &[
            "train",
            "data/manifest.csv",
            "--features",
            "physics",
            "-o",
            "m.json",
            "-q",
            "--json",
        ],
    );
    assert_eq!(v["output"], "m.json");
    assert_eq!(v["classes"], serde_json::json!(["healthy", "mu5"]));
    assert_eq!(
        v["n_features"].as_u64().map(|n| n as usize),
        v["features"].as_array().map(Vec::len)
    );
    assert!(v["classifier"].is_string(), "{v}");
}

#[test]
fn demo_removes_its_temporary_folder_and_keeps_one_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tmp = d.join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let demo = |extra: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_motordiag"))
            .args(["demo", "--seeds", "1", "-q"])
            .args(extra)
            .current_dir(d)
            .env("TMPDIR", &tmp)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(out.status.success(), "{err}");
        String::from_utf8(out.stdout).unwrap()
    };
    let text = demo(&[]);
    assert!(
        text.contains("removed the demo's folder") && text.contains("--keep DIR keeps"),
        "{text}"
    );
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0, "{text}");
    let text = demo(&["--keep", "kept"]);
    assert!(
        text.contains("the logs and the model are in kept"),
        "{text}"
    );
    assert!(d.join("kept/model.json").is_file());
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
}

#[test]
fn a_cannot_tell_report_shows_dashes_not_a_probability_of_zero() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Outside the built-in model's training rates: cannot tell.
    log(d, "at500.mcap", "500", &[]);
    ok(d, &["report", "at500.mcap", "-o", "r.html"]);
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    assert!(html.contains("Cannot tell"));
    assert!(html.contains("<dt>probability</dt><dd>—</dd>"));
    assert!(html.contains("with a verdict; agreement —"));
    assert!(!html.contains("0 % of those agree") && !html.contains("<dd>0.00</dd>"));
}

#[test]
fn simulate_runs_the_motor_of_a_calibrated_profile() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real/healthy_001.csv");
    ok(
        d,
        &[
            "import",
            csv.to_str().unwrap(),
            "--no-header",
            "--columns",
            "ia,ib,ic",
            "--sample-rate-hz",
            "1000",
            "-o",
            "h.mcap",
        ],
    );
    ok(
        d,
        &[
            "motor",
            "--power-hp",
            "0.75",
            "--voltage-v",
            "230",
            "--current-a",
            "3",
            "--speed-rpm",
            "1725",
            "--supply-hz",
            "60",
            "--poles",
            "4",
            "-o",
            "motor.toml",
        ],
    );
    ok(
        d,
        &[
            "calibrate",
            "h.mcap",
            "--motor",
            "motor.toml",
            "-o",
            "my-motor.toml",
        ],
    );
    ok(
        d,
        &[
            "simulate",
            "--motor",
            "my-motor.toml",
            "--supply-hz",
            "60",
            "--sample-rate-hz",
            "1000",
            "-o",
            "twin.mcap",
        ],
    );
    // The log carries the profile's motor as its motor record.
    let profile: toml::Value =
        toml::from_str(&std::fs::read_to_string(d.join("my-motor.toml")).unwrap()).unwrap();
    let info = json(d, &["inspect", "--json", "twin.mcap"]);
    let text = info.to_string();
    let rs = profile["motor"]["stator_resistance_ohm"]
        .as_float()
        .unwrap();
    assert!(text.contains(&format!("{rs}")), "{rs}: {text}");
    // A profile broken by hand: the profile's own error, naming the file.
    let t = std::fs::read_to_string(d.join("my-motor.toml")).unwrap();
    let broken = t.replacen("sample_rate_hz = 1000.0", "sample_rate_hz = -1.0", 1);
    assert_ne!(broken, t, "the profile's sample rate line");
    std::fs::write(d.join("broken.toml"), broken).unwrap();
    let out = motordiag(d, &["simulate", "--motor", "broken.toml", "-o", "x.mcap"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: reading the motor profile broken.toml")
            && err.contains("sample_rate_hz"),
        "{err}"
    );
}
