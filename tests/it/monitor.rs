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
