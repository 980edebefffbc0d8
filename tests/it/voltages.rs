//! Logs with phase voltages end to end: simulate → inspect → export → import → the same
//! samples; the dataset's manifest and metadata; diagnose ignoring the voltages; the error
//! lines of the combinations that cannot work.

use std::path::Path;

use crate::common::{json, motordiag, ok};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).expect("file")
}

/// Column `k` of every data row of a CSV text.
fn column(csv: &str, k: usize) -> Vec<String> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).expect("cell").to_owned())
        .collect()
}

#[test]
fn voltages_survive_simulate_inspect_export_and_import() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "--with-voltages",
            "-o",
            "v.mcap",
            "--csv",
            "sim.csv",
            "--duration-s",
            "0.3",
            "--unbalance-pct",
            "1",
            "--noise-pct",
            "0.5",
        ],
    );
    // inspect names them, as text and JSON.
    let text = ok(d, &["inspect", "v.mcap"]);
    assert!(text.contains("with phase voltages va, vb, vc"), "{text}");
    let info = json(d, &["inspect", "v.mcap", "--json"]);
    assert_eq!(info["currents"]["has_voltages"], true);
    assert_eq!(info["currents"]["sample_count"], 3000);
    assert_eq!(
        info["schemas"][0]["name"],
        motordiag_log::VOLTAGE_SCHEMA_NAME
    );
    let recorded = &info["metadata"][0]["entries"];
    assert_eq!(recorded["voltage_noise_pct"], "0.5", "{info}");

    // export: six value columns; the voltages are the simulation's (its CSV), bit for bit.
    let summary = ok(d, &["export", "v.mcap", "-o", "e.csv", "--json"]);
    assert!(summary.contains("\"voltages\": true"), "{summary}");
    let exported = read(d, "e.csv");
    assert_eq!(exported.lines().next(), Some("time_ns,ia,ib,ic,va,vb,vc"));
    assert_eq!(exported.lines().count(), 3001);
    assert!(exported.lines().all(|l| l.split(',').count() == 7));
    let sim = read(d, "sim.csv");
    assert_eq!(
        sim.lines().next(),
        Some("t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a,va,vb,vc")
    );
    for (e, s) in [(1, 1), (3, 3), (4, 7), (5, 8), (6, 9)] {
        assert_eq!(column(&exported, e), column(&sim, s), "column {e}");
    }
    // A signal and not a constant: the three voltages differ and swing both ways.
    let va: Vec<f64> = column(&exported, 4)
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(va.iter().any(|&v| v > 10.0) && va.iter().any(|&v| v < -10.0));

    // Both CSVs import back with six columns, to the same samples.
    for csv in ["e.csv", "sim.csv"] {
        let back = format!("back-{csv}.mcap");
        ok(
            d,
            &[
                "import",
                csv,
                "--sample-rate-hz",
                "10000",
                "--columns",
                "ia,ib,ic,va,vb,vc",
                "-o",
                &back,
            ],
        );
        ok(d, &["export", &back, "-o", "again.csv"]);
        assert_eq!(read(d, "again.csv"), exported, "{csv} round trip");
    }

    // A current-only log is exported as before.
    ok(d, &["simulate", "-o", "plain.mcap", "--duration-s", "0.1"]);
    ok(d, &["export", "plain.mcap", "-o", "p.csv"]);
    let plain = read(d, "p.csv");
    assert_eq!(plain.lines().next(), Some("time_ns,ia,ib,ic"));
    assert!(plain.lines().all(|l| l.split(',').count() == 4));
    assert!(!ok(d, &["inspect", "plain.mcap"]).contains("voltages"));
}

#[test]
fn diagnose_reads_a_log_with_voltages_like_its_currents_alone() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "--with-voltages",
            "-o",
            "v.mcap",
            "--duration-s",
            "2.2",
            "--fault-fraction",
            "0.05",
            "--noise-pct",
            "0.5",
            "--supply-hz",
            "40",
        ],
    );
    ok(d, &["export", "v.mcap", "-o", "v.csv"]);
    ok(
        d,
        &[
            "import",
            "v.csv",
            "--sample-rate-hz",
            "10000",
            "-o",
            "i.mcap",
        ],
    );
    assert_eq!(
        json(d, &["inspect", "i.mcap", "--json"])["currents"]["has_voltages"],
        false
    );
    let mut with = json(d, &["diagnose", "v.mcap", "--json"]);
    let mut without = json(d, &["diagnose", "i.mcap", "--json"]);
    assert_eq!(with[0]["windows"], 2, "{with}");
    with[0]["path"] = serde_json::Value::Null;
    without[0]["path"] = serde_json::Value::Null;
    assert_eq!(with, without);
}

#[test]
fn a_dataset_with_voltages_says_so_in_its_manifest_and_metadata() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    ok(
        d,
        &[
            "dataset",
            "-o",
            "ds",
            "--with-voltages",
            "--voltage-noise-pct",
            "0.2",
            "--supply-hz",
            "50",
            "--fault-fractions",
            "0,0.05",
            "--fault-resistances-ohm",
            "1",
            "--seeds",
            "1",
            "--duration-s",
            "0.2",
            "-q",
        ],
    );
    let manifest = read(d, "ds/manifest.csv");
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|&c| c == "voltage_noise_pct")
        .expect("voltage column");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 2);
    for row in rows {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[col], "0.2", "{row}");
        let log = format!("ds/{}", cells[0]);
        let info = json(d, &["inspect", &log, "--json"]);
        assert_eq!(info["currents"]["has_voltages"], true);
        assert_eq!(
            info["currents"]["layout"], "cdr",
            "with voltages: the cdr layout"
        );
        assert_eq!(info["metadata"][0]["entries"]["voltage_noise_pct"], "0.2");
    }
    // Without --with-voltages: no voltage column, the block layout, no voltages.
    ok(
        d,
        &[
            "dataset",
            "-o",
            "plain",
            "--supply-hz",
            "50",
            "--fault-fractions",
            "0",
            "--fault-resistances-ohm",
            "1",
            "--seeds",
            "1",
            "--duration-s",
            "0.2",
            "-q",
        ],
    );
    let manifest = read(d, "plain/manifest.csv");
    assert!(!manifest.contains("voltage"), "{manifest}");
    let first = manifest
        .lines()
        .nth(1)
        .expect("row")
        .split(',')
        .next()
        .expect("path");
    let info = json(d, &["inspect", &format!("plain/{first}"), "--json"]);
    assert_eq!(info["currents"]["has_voltages"], false);
    assert_eq!(info["currents"]["layout"], "block");
}

#[test]
fn impossible_voltage_requests_are_one_error_line_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    for encoding in ["block", "json"] {
        let out = motordiag(
            d,
            &[
                "simulate",
                "--with-voltages",
                "--encoding",
                encoding,
                "-o",
                "x.mcap",
            ],
        );
        assert_eq!(out.status.code(), Some(1));
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.contains(&format!("the {encoding} layout")), "{err}");
        assert!(err.contains("--encoding cdr"), "{err}");
        assert!(!d.join("x.mcap").exists());
    }
    let out = motordiag(
        d,
        &[
            "dataset",
            "-o",
            "ds",
            "--with-voltages",
            "--encoding",
            "block",
            "-q",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--encoding cdr"), "{err}");
    assert!(!d.join("ds").exists(), "no folder left behind");
    // The noise without the voltages is a usage error (clap's, exit 2).
    let out = motordiag(d, &["simulate", "--voltage-noise-pct", "1", "-o", "x.mcap"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--with-voltages"), "{}", stderr(&out));
    // A noise out of range names the flag.
    let out = motordiag(
        d,
        &[
            "simulate",
            "--with-voltages",
            "--voltage-noise-pct",
            "150",
            "-o",
            "x.mcap",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--voltage-noise-pct"), "{err}");
    assert!(!d.join("x.mcap").exists());
}

#[test]
fn report_draws_the_phasor_diagram_only_for_a_log_with_voltages() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let run = [
        "--duration-s",
        "1.1",
        "--unbalance-pct",
        "1",
        "--noise-pct",
        "0.5",
    ];
    let with: Vec<&str> = ["simulate", "--with-voltages", "-o", "v.mcap"]
        .into_iter()
        .chain(run)
        .collect();
    ok(d, &with);
    let without: Vec<&str> = ["simulate", "-o", "c.mcap"]
        .into_iter()
        .chain(run)
        .collect();
    ok(d, &without);
    ok(d, &["report", "v.mcap", "-o", "v.html", "--svg", "vsvg"]);
    ok(d, &["report", "c.mcap", "-o", "c.html", "--svg", "csvg"]);
    let svg = read(d, "vsvg/phasors.svg");
    for label in ["Positive sequence", "Negative sequence", "residual ΔI−"] {
        assert!(svg.contains(label), "{label}");
    }
    let page = read(d, "v.html");
    assert!(page.contains("Sequence components"));
    assert!(
        page.contains("measured on the log&#39;s voltages")
            || page.contains("measured on the log's voltages")
    );
    assert!(!d.join("csvg/phasors.svg").exists());
    assert!(!read(d, "c.html").contains("Sequence components"));

    // A log without voltages reported into the folder of one with them: no stale phasor
    // diagram of the other log is left beside its figures.
    ok(d, &["report", "c.mcap", "-o", "c2.html", "--svg", "vsvg"]);
    assert!(!d.join("vsvg/phasors.svg").exists());
    let left = std::fs::read_dir(d.join("vsvg"))
        .expect("the folder")
        .count();
    assert!(left >= 4, "the other figures are there: {left}");

    // Swapped voltage channels: the report is still made, from the currents, and says why
    // the voltages were left out.
    ok(d, &["export", "v.mcap", "-o", "vexp.csv"]);
    ok(
        d,
        &[
            "import",
            "vexp.csv",
            "--columns",
            "ia,ib,ic,va,vc,vb",
            "--sample-rate-hz",
            "10000",
            "-o",
            "swapped.mcap",
        ],
    );
    ok(
        d,
        &["report", "swapped.mcap", "-o", "s.html", "--svg", "ssvg"],
    );
    let page = read(d, "s.html");
    assert!(!page.contains("Sequence components"));
    assert!(
        page.contains("check the order of the channels"),
        "no note on the voltages"
    );
    assert!(!d.join("ssvg/phasors.svg").exists());
}
