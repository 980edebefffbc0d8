//! The example service `crates/diagnose/examples/monitor.rs`: a twin log piped through it in
//! odd chunk sizes gives the classes `motordiag diagnose --json` gives.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::common::{json, ok};

/// The monitor example's binary beside the motordiag binary, built if it is not there yet.
fn monitor_binary() -> PathBuf {
    let bin = Path::new(env!("CARGO_BIN_EXE_motordiag"));
    let dir = bin.parent().expect("the binary's folder");
    let exe = dir
        .join("examples")
        .join(format!("monitor{}", std::env::consts::EXE_SUFFIX));
    if !exe.exists() {
        let profile = dir.file_name().and_then(|p| p.to_str()).unwrap_or("debug");
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "-p", "motordiag-diagnose", "--example", "monitor"]);
        if profile == "release" {
            cmd.arg("--release");
        }
        let status = cmd
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("cargo runs");
        assert!(status.success(), "building the monitor example failed");
    }
    exe
}

/// Runs the monitor on `input` written to its standard input in pieces of the given sizes.
fn run_monitor(input: &[u8], pieces: &[usize], args: &[&str]) -> Vec<serde_json::Value> {
    let mut child = Command::new(monitor_binary())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the monitor runs");
    let mut stdin = child.stdin.take().expect("stdin");
    let input = input.to_vec();
    let pieces = pieces.to_vec();
    let writer = std::thread::spawn(move || {
        let mut at = 0;
        for p in pieces.iter().cycle() {
            if at >= input.len() {
                break;
            }
            let end = (at + p).min(input.len());
            stdin.write_all(&input[at..end]).expect("write");
            stdin.flush().expect("flush");
            at = end;
        }
    });
    let out = child.wait_with_output().expect("the monitor ends");
    writer.join().expect("the writer");
    assert!(
        out.status.success(),
        "monitor {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

#[test]
fn monitor_gives_the_classes_of_diagnose_in_any_chunking() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "m.mcap",
            "--supply-hz",
            "45",
            "--fault-fraction",
            "0.05",
            "--duration-s",
            "4.5",
            "--noise-pct",
            "0.5",
            "--seed",
            "5",
        ],
    );
    let diagnosed = json(d, &["diagnose", "--json", "m.mcap"]);
    let expected: Vec<serde_json::Value> = diagnosed[0]["per_window"]
        .as_array()
        .expect("windows")
        .iter()
        .map(|w| w["class"].clone())
        .collect();
    assert_eq!(expected.len(), 4);
    assert!(expected.iter().all(|c| c.is_string()), "{expected:?}");

    ok(d, &["export", "m.mcap", "-o", "m.csv"]);
    let csv = std::fs::read_to_string(d.join("m.csv")).unwrap();
    // Text: "ia,ib,ic" per line without a header (the export's time column dropped).
    // Binary: f64 triples.
    let mut text = String::new();
    let mut binary = Vec::new();
    for line in csv.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        text.push_str(&cols[1..4].join(","));
        text.push('\n');
        for c in &cols[1..4] {
            binary.extend_from_slice(&c.parse::<f64>().unwrap().to_le_bytes());
        }
    }
    let runs: [(&[u8], &[usize], &[&str]); 4] = [
        // The export's own CSV (time_ns,ia,ib,ic): the header names the columns.
        (csv.as_bytes(), &[8191], &[]),
        (text.as_bytes(), &[1, 7, 4096, 13], &["--chunk", "1"]),
        (text.as_bytes(), &[65_536, 3], &["--chunk", "7919"]),
        (
            &binary,
            &[5, 24, 100_003],
            &["--binary", "--chunk", "30011"],
        ),
    ];
    for (input, pieces, extra) in runs {
        let mut args = vec!["--rate", "10000"];
        args.extend_from_slice(extra);
        let lines = run_monitor(input, pieces, &args);
        assert_eq!(lines.len(), expected.len() + 1, "{args:?}");
        let classes: Vec<serde_json::Value> = lines[..expected.len()]
            .iter()
            .map(|l| l["window"]["class"].clone())
            .collect();
        assert_eq!(classes, expected, "{args:?}");
        // Every line carries the rolling verdict; the last one the verdict over everything.
        assert!(lines[0]["rolling"]["verdict"].is_string());
        let last = &lines[expected.len()]["final"];
        assert_eq!(last["class"], diagnosed[0]["class"], "{args:?}");
        assert_eq!(last["verdict"], diagnosed[0]["verdict"], "{args:?}");
    }
}

/// Runs the monitor on `input` at once; (exit code, standard output, standard error).
fn monitor_once(input: &[u8], args: &[&str]) -> (Option<i32>, String, String) {
    let mut child = Command::new(monitor_binary())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the monitor runs");
    let mut stdin = child.stdin.take().expect("stdin");
    let input = input.to_vec();
    // A monitor that refuses its arguments closes its input early: ignore the write's error.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().expect("the monitor ends");
    writer.join().expect("the writer");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `secs` s of balanced 40 Hz currents at 10 kHz: (text rows "ia ib ic", f64 triples).
fn sines(secs: usize) -> (Vec<[f64; 3]>, Vec<u8>) {
    let rows: Vec<[f64; 3]> = (0..secs * 10_000)
        .map(|i| {
            let w = std::f64::consts::TAU * 40.0 * i as f64 / 10_000.0;
            [
                3.0 * w.sin(),
                3.0 * (w - 2.0944).sin(),
                3.0 * (w + 2.0944).sin(),
            ]
        })
        .collect();
    let binary = rows
        .iter()
        .flat_map(|r| r.iter().flat_map(|x| x.to_le_bytes()))
        .collect();
    (rows, binary)
}

#[test]
fn monitor_refuses_a_rate_it_cannot_analyse_before_growing() {
    // --rate 1e12 grew to 4.4 GB in 10 s.
    let (code, out, err) = monitor_once(b"1,2,3\n", &["--rate", "1e12"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(out.is_empty(), "{out}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: sample rate 1e12 Hz") && err.contains("100 Hz to 1 MHz"),
        "{err}"
    );
}

#[test]
fn monitor_reads_a_space_separated_header_and_says_when_a_record_is_cut() {
    let (rows, mut binary) = sines(3);
    let mut text = String::from("time ia  ib ic\n");
    for (i, r) in rows.iter().enumerate() {
        text.push_str(&format!("{i} {} {}  {}\n", r[0], r[1], r[2]));
    }
    let (code, out, err) = monitor_once(text.as_bytes(), &["--rate", "10000"]);
    assert_eq!(code, Some(0), "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4, "three windows and the final verdict: {out}");
    // Binary: a record cut short at the end is said, not dropped silently.
    binary.extend_from_slice(&[0u8; 13]);
    let (code, out, err) = monitor_once(&binary, &["--rate", "10000", "--binary"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out.lines().count(), 4, "{out}");
    assert!(
        err.contains("warning: standard input ends inside a record: its last 13 of 24 bytes")
            && err.contains("after 30000 whole samples"),
        "{err}"
    );
}
