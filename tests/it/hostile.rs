//! Every subcommand against hostile arguments and files: exit 1 or 2 with one `error:` line
//! that names what the user gave, no panic or signal, and no file made or changed.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{motordiag, ok};

/// Every file in `dir` (recursively) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("a readable folder") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).expect("inside").display().to_string();
                out.insert(name, std::fs::read(&p).unwrap_or_default());
            }
        }
    }
    out
}

#[test]
fn hostile_arguments_fail_cleanly_and_leave_everything_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "log.mcap",
            "--duration-s",
            "2",
            "--supply-hz",
            "40",
        ],
    );
    std::fs::write(d.join("motor.toml"), "not = [a motor").unwrap();
    std::fs::write(d.join("notes.txt"), "hello").unwrap();
    // (arguments, a word the error line must contain)
    let cases: &[(&[&str], &str)] = &[
        (&["simulate", "--supply-hz", "-50", "-o", "x.mcap"], "-50"),
        (
            &["simulate", "--noise-pct", "1e300", "-o", "x.mcap"],
            "--noise-pct",
        ),
        (
            &["simulate", "--duration-s", "1e9", "-o", "x.mcap"],
            "samples",
        ),
        (
            &["simulate", "--motor", "motor.toml", "-o", "x.mcap"],
            "motor.toml",
        ),
        (&["simulate", "--motor", "nope", "-o", "x.mcap"], "nope"),
        (&["simulate", "-o", "x.mcap", "--csv", "x.mcap"], "x.mcap"),
        (&["simulate", "--fault-phase", "d", "-o", "x.mcap"], "d"),
        (&["dataset", "-o", "ds", "--supply-hz", "0"], "--supply-hz"),
        (
            &["dataset", "-o", "ds", "--seeds", "18446744073709551615"],
            "--seeds",
        ),
        (&["features", "log.mcap", "--window-s", "1e9"], "--window-s"),
        (&["features", "log.mcap", "--window-s", "0"], "--window-s"),
        (&["features", "log.mcap", "--window-s", "5"], "shorter"),
        (
            &["features", "log.mcap", "--supply-range-hz", "60:20"],
            "60:20",
        ),
        (&["features", "nothere.mcap"], "nothere.mcap"),
        (&["diagnose", "notes.txt"], "notes.txt"),
        (&["diagnose", "--model", "log.mcap", "log.mcap"], "log.mcap"),
        (
            &["diagnose", "--model", "nothere.json", "log.mcap"],
            "nothere.json",
        ),
        (&["train", "nothere.csv", "-o", "m.json"], "nothere.csv"),
        (
            &["train", "--motor", "notes.txt", "-o", "m.json"],
            "notes.txt",
        ),
        (
            &["train", "--motor", "notes.txt", "-o", "notes.txt"],
            "notes.txt",
        ),
        (&["evaluate", "nothere.csv"], "nothere.csv"),
        (&["report", "log.mcap", "-o", "log.mcap"], "log.mcap"),
        (&["report", "notes.txt", "-o", "r.html"], "notes.txt"),
        (&["export", "log.mcap", "-o", "log.mcap"], "log.mcap"),
        (
            &[
                "import",
                "notes.txt",
                "--sample-rate-hz",
                "1000",
                "-o",
                "y.mcap",
            ],
            "notes.txt",
        ),
        (&["inspect", "notes.txt"], "notes.txt"),
        (
            &["calibrate", "log.mcap", "--motor", "nope", "-o", "p.toml"],
            "nope",
        ),
        (
            &[
                "calibrate",
                "log.mcap",
                "--motor",
                "paper-500w",
                "-o",
                "log.mcap",
            ],
            "log.mcap",
        ),
        (
            &[
                "motor",
                "--power-kw",
                "-1",
                "--voltage-v",
                "400",
                "--current-a",
                "1",
                "--speed-rpm",
                "1400",
                "--supply-hz",
                "50",
                "-o",
                "m.toml",
            ],
            "power_kw",
        ),
        (
            &[
                "motor",
                "--power-kw",
                "1",
                "--voltage-v",
                "400",
                "--current-a",
                "1",
                "--speed-rpm",
                "99999",
                "--supply-hz",
                "50",
                "-o",
                "m.toml",
            ],
            "99999",
        ),
        (&["nosuchcommand"], "nosuchcommand"),
    ];
    let before = snapshot(d);
    for (args, word) in cases {
        let out = motordiag(d, args);
        let err = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        assert!(
            matches!(code, Some(1) | Some(2)),
            "{args:?}: exit {code:?} (a signal when None): {err}"
        );
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert!(
            errors[0].contains(word),
            "{args:?}: {:?} lacks {word:?}",
            errors[0]
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(snapshot(d), before, "{args:?} left or changed a file");
    }
}

#[test]
fn diagnose_gives_every_readable_file_its_verdict_and_names_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "good.mcap",
            "--duration-s",
            "2",
            "--supply-hz",
            "40",
        ],
    );
    std::fs::write(d.join("bad.mcap"), "not a log").unwrap();
    let out = motordiag(d, &["diagnose", "--json", "bad.mcap", "good.mcap"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON of the good file");
    assert_eq!(v.as_array().map(Vec::len), Some(1));
    assert_eq!(v[0]["path"], "good.mcap");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: 1 of 2 files not diagnosed: ") && err.contains("bad.mcap"),
        "{err}"
    );
    // The supply search can be set for the model at hand.
    let v = crate::common::json(
        d,
        &[
            "diagnose",
            "--json",
            "--supply-range-hz",
            "30:55",
            "good.mcap",
        ],
    );
    assert!((v[0]["supply_hz"].as_f64().unwrap() - 40.0).abs() < 0.01);
    let out = motordiag(d, &["diagnose", "--supply-range-hz", "55:30", "good.mcap"]);
    assert_eq!(out.status.code(), Some(2));
}
