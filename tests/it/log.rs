//! End-to-end tests of `motordiag inspect`, `import` and `export`: the real binary in a
//! temporary folder.

use std::path::Path;
use std::process::Output;

use crate::common::motordiag;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A CSV of three sines at 50 Hz, `n` rows at `fs`, with a time column in seconds.
fn sine_csv(n: usize, fs: f64) -> String {
    let mut s = String::from("t,ia,ib,ic\n");
    for i in 0..n {
        let t = i as f64 / fs;
        let w = 2.0 * std::f64::consts::PI * 50.0 * t;
        let third = 2.0 * std::f64::consts::PI / 3.0;
        s.push_str(&format!(
            "{t},{},{},{}\n",
            3.0 * w.sin(),
            3.0 * (w - third).sin(),
            3.0 * (w + third).sin()
        ));
    }
    s
}

/// `csv` with the `ia` cell of data row `row` replaced.
fn with_cell(csv: &str, row: usize, value: &str) -> String {
    let mut lines: Vec<String> = csv.lines().map(str::to_owned).collect();
    let mut cells: Vec<&str> = lines[row + 1].split(',').collect();
    cells[1] = value;
    lines[row + 1] = cells.join(",");
    lines.join("\n") + "\n"
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn import_inspect_export_round_trip_in_every_encoding() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let csv = sine_csv(1000, 10_000.0);
    std::fs::write(d.join("in.csv"), &csv).expect("write csv");
    let cases = [
        ("cdr", "zstd"),
        ("json", "zstd"),
        ("block", "zstd"),
        ("cdr", "none"),
    ];
    for (enc, compression) in cases {
        let out = format!("{enc}-{compression}.mcap");
        let o = motordiag(
            d,
            &[
                "import",
                "in.csv",
                "--sample-rate-hz",
                "10000",
                "-o",
                &out,
                "--encoding",
                enc,
                "--compression",
                compression,
            ],
        );
        assert!(o.status.success(), "{enc}: {}", stderr(&o));
        assert!(
            stdout(&o).contains("imported 1000 samples"),
            "{}",
            stdout(&o)
        );

        let o = motordiag(d, &["inspect", &out, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let info: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        assert_eq!(info["currents"]["sample_count"], 1000);
        assert_eq!(info["currents"]["sample_rate_hz"], 10000.0);
        assert_eq!(info["currents"]["layout"], enc);
        assert_eq!(info["compressions"][0], compression);
        assert_eq!(info["metadata"][0]["entries"]["source_file"], "in.csv");
        assert!(info["problems"].as_array().expect("array").is_empty());

        let o = motordiag(d, &["inspect", &out]);
        assert!(
            stdout(&o).contains("sample rate 10000 Hz"),
            "{}",
            stdout(&o)
        );

        let back = format!("{enc}-{compression}.csv");
        let o = motordiag(d, &["export", &out, "-o", &back]);
        assert!(o.status.success(), "{}", stderr(&o));
        // Same currents, bit for bit (both sides print shortest round-trip decimals).
        let exported = std::fs::read_to_string(d.join(&back)).expect("read back");
        let rows: Vec<&str> = exported.lines().collect();
        assert_eq!(rows[0], "time_ns,ia,ib,ic");
        assert_eq!(rows.len(), 1001);
        for (i, (orig, got)) in csv.lines().skip(1).zip(rows.iter().skip(1)).enumerate() {
            let o: Vec<f64> = orig.split(',').map(|x| x.parse().expect("f64")).collect();
            let g: Vec<f64> = got.split(',').map(|x| x.parse().expect("f64")).collect();
            assert_eq!(&o[1..], &g[1..], "{enc} row {i}");
            assert_eq!(g[0], (i * 100_000) as f64, "{enc} time of row {i}");
        }
    }
    // The exported CSV re-imports with its integer-ns time column.
    let o = motordiag(
        d,
        &[
            "import",
            "cdr-zstd.csv",
            "--sample-rate-hz",
            "10000",
            "--time-column",
            "time_ns",
            "--time-unit",
            "ns",
            "-o",
            "again.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn import_with_time_column_semicolons_and_custom_columns() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let csv = sine_csv(500, 5000.0)
        .replace(',', ";")
        .replacen("t;ia;ib;ic", "time;I1;I2;I3", 1);
    std::fs::write(d.join("in.csv"), csv).expect("write");
    let o = motordiag(
        d,
        &[
            "import",
            "in.csv",
            "--sample-rate-hz",
            "5000",
            "--columns",
            "I1,I2,I3",
            "--delimiter",
            ";",
            "--time-column",
            "time",
            "-o",
            "out.mcap",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(s["samples"], 500);
}

/// Each bad input: non-zero exit, a message naming the problem, and no output file.
#[test]
fn bad_inputs_fail_cleanly_without_leaving_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let good = sine_csv(200, 1000.0);
    let rows: Vec<&str> = good.lines().collect();
    let mut swapped = rows.clone();
    swapped.swap(50, 51);
    let cases: Vec<(&str, String, &[&str], &str)> = vec![
        (
            "missing_column",
            good.replace("ic", "ix"),
            &[],
            "no column `ic`",
        ),
        (
            "text",
            with_cell(&good, 10, "abc"),
            &[],
            "`abc` is not a number",
        ),
        ("nan", with_cell(&good, 10, "NaN"), &[], "not a finite"),
        (
            "non_monotonic",
            swapped.join("\n"),
            &["--time-column", "t"],
            "time goes backwards at sample 50",
        ),
        ("empty", String::new(), &[], "CSV"),
        ("header_only", "ia,ib,ic\n".into(), &[], "no data rows"),
        ("short_row", format!("{}1.0,2.0\n", good), &[], "row"),
    ];
    for (name, content, extra, expect) in cases {
        let input = format!("{name}.csv");
        std::fs::write(d.join(&input), content).expect("write");
        let out = format!("{name}.mcap");
        let mut args = vec![
            "import",
            input.as_str(),
            "--sample-rate-hz",
            "1000",
            "-o",
            &out,
        ];
        args.extend_from_slice(extra);
        let o = motordiag(d, &args);
        assert_eq!(o.status.code(), Some(1), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{name}: {}", stderr(&o));
        assert!(!d.join(&out).exists(), "{name}: output left behind");
    }
    let leftovers: Vec<String> = files(d)
        .into_iter()
        .filter(|f| !f.ends_with(".csv"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // MCAP inputs to inspect and export.
    std::fs::write(d.join("empty.mcap"), b"").expect("write");
    std::fs::write(d.join("junk.mcap"), b"\x00\x13random bytes, not a log").expect("write");
    std::fs::write(d.join("good.csv"), &good).expect("write");
    let o = motordiag(
        d,
        &[
            "import",
            "good.csv",
            "--sample-rate-hz",
            "1000",
            "-o",
            "good.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let full = std::fs::read(d.join("good.mcap")).expect("read");
    std::fs::write(d.join("truncated.mcap"), &full[..full.len() / 2]).expect("write");
    for (file, expect) in [
        ("empty.mcap", "empty"),
        ("junk.mcap", "not an MCAP file"),
        ("truncated.mcap", "ends in the middle"),
        ("missing.mcap", "opening"),
    ] {
        for cmd in ["inspect", "export"] {
            let mut args = vec![cmd, file];
            if cmd == "export" {
                args.extend(["-o", "out.csv"]);
            }
            let o = motordiag(d, &args);
            assert_eq!(o.status.code(), Some(1), "{cmd} {file}");
            assert!(stderr(&o).contains(expect), "{cmd} {file}: {}", stderr(&o));
            assert!(stderr(&o).contains(file), "path in message: {}", stderr(&o));
        }
        assert!(!d.join("out.csv").exists());
    }
    // A valid MCAP without the topic, and with a different schema.
    let o = motordiag(
        d,
        &["export", "good.mcap", "-o", "out.csv", "--topic", "/nope"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no channel on topic `/nope`"),
        "{}",
        stderr(&o)
    );
    let o = motordiag(
        d,
        &[
            "export",
            "good.mcap",
            "-o",
            "out.csv",
            "--fields",
            "ia,ib,iz",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("iz"), "{}", stderr(&o));
    assert!(!d.join("out.csv").exists());
}

#[test]
fn usage_errors_exit_2_and_help_has_examples() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let o = motordiag(d, &["import", "x.csv"]);
    assert_eq!(o.status.code(), Some(2));
    let o = motordiag(d, &["inspect", "x.mcap", "--bogus"]);
    assert_eq!(o.status.code(), Some(2));
    for cmd in ["inspect", "import", "export"] {
        let o = motordiag(d, &[cmd, "--help"]);
        assert!(o.status.success());
        assert!(stdout(&o).contains("Examples:"), "{cmd}");
    }
}

#[test]
fn simulate_writes_zstd_or_uncompressed_chunks_with_the_same_samples() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    for c in ["zstd", "none"] {
        let out = format!("{c}.mcap");
        let o = motordiag(
            d,
            &[
                "simulate",
                "-o",
                &out,
                "--duration-s",
                "0.2",
                "--noise-std-a",
                "0.01",
                "--compression",
                c,
            ],
        );
        assert!(o.status.success(), "{c}: {}", stderr(&o));
        let o = motordiag(d, &["inspect", &out, "--json"]);
        let info: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        assert_eq!(info["compressions"], serde_json::json!([c]));
        assert_eq!(info["currents"]["sample_count"], 2000);
        let o = motordiag(d, &["export", &out, "-o", &format!("{c}.csv")]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let read = |n: &str| std::fs::read(d.join(n)).expect("read");
    assert_eq!(read("zstd.csv"), read("none.csv"), "same samples and times");
    assert!(read("none.mcap").len() > read("zstd.mcap").len());
    let o = motordiag(d, &["simulate", "-o", "x.mcap", "--compression", "lz4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("use zstd or none"), "{}", stderr(&o));
    assert!(!d.join("x.mcap").exists());
}
