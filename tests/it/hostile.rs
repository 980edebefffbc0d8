//! Every subcommand against hostile arguments and files: exit 1 or 2 with one `error:` line
//! that names what the user gave, no panic or signal, and no file made or changed.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{motordiag, ok};

/// Every file and folder in `dir` (recursively) with its bytes (a folder: none; a FIFO: its
/// name only, never opened).
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("a readable folder") {
            let p = e.expect("an entry").path();
            let name = p.strip_prefix(dir).expect("inside").display().to_string();
            if p.is_dir() {
                out.insert(format!("{name}/"), Vec::new());
                stack.push(p);
            } else if p.is_file() {
                out.insert(name, std::fs::read(&p).unwrap_or_default());
            } else {
                out.insert(name, Vec::new());
            }
        }
    }
    out
}

/// A healthy, balanced 30 Hz current log at `times` (ns) whose channel declares
/// `declared_hz` (amplitude `amp` A).
fn timed_log(path: &Path, declared_hz: f64, times: &[u64], amp: f64) {
    let phase = |k: f64| -> Vec<f64> {
        times
            .iter()
            .map(|&t| amp * (std::f64::consts::TAU * (30.0 * t as f64 * 1e-9 - k / 3.0)).sin())
            .collect()
    };
    let file = std::fs::File::create(path).expect("a log file");
    let mut w = motordiag_log::CurrentWriter::new(
        std::io::BufWriter::new(file),
        &motordiag_log::WriterConfig::default(),
        declared_hz,
        times[0],
    )
    .expect("a writer");
    w.push_timed(times, &phase(0.0), &phase(1.0), &phase(2.0))
        .expect("samples");
    w.finish().expect("a whole log");
}

/// `n` sample times at `hz` from `start` ns.
fn uniform(start: u64, hz: f64, n: u64) -> Vec<u64> {
    (0..n)
        .map(|i| start + (i as f64 * 1e9 / hz).round() as u64)
        .collect()
}

/// The hostile files beyond the plain ones: logs at rates out of range, with a rate that
/// changes or is declared wrong, with currents too large to analyse; a motor no twin can
/// run; a CSV; and (where `mkfifo` exists) a FIFO.
fn hostile_files(d: &Path) -> bool {
    timed_log(&d.join("ghz.mcap"), 1e9, &uniform(0, 1e9, 3), 1.0);
    timed_log(&d.join("onehz.mcap"), 1.0, &uniform(0, 1.0, 3), 1.0);
    timed_log(&d.join("big.mcap"), 1e4, &uniform(0, 1e4, 30_000), 1e308);
    timed_log(
        &d.join("wrongrate.mcap"),
        5e3,
        &uniform(0, 1e4, 30_000),
        2.0,
    );
    let mut times = uniform(0, 1e4, 20_000);
    let last = *times.last().expect("a time");
    times.extend(uniform(last + 80_000, 12_500.0, 25_000));
    timed_log(&d.join("ratechange.mcap"), 1e4, &times, 2.0);
    let motor = motordiag_twin::MotorParams {
        pole_pairs: 100_000,
        ..motordiag_twin::MotorParams::paper_500w()
    };
    std::fs::write(
        d.join("poles.json"),
        serde_json::to_string(&motor).expect("JSON"),
    )
    .expect("a motor file");
    std::fs::write(d.join("s.csv"), "ia,ib,ic\n1,2,3\n4,5,6\n").expect("a CSV");
    std::process::Command::new("mkfifo")
        .arg(d.join("fifo"))
        .status()
        .is_ok_and(|s| s.success())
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
    let fifo = hostile_files(d);
    // Figure folders: the log itself under a figure's name (one the page draws, one it
    // removes when it does not draw it), a user's own file under a figure's name.
    let log = std::fs::read(d.join("log.mcap")).unwrap();
    std::fs::create_dir(d.join("logfigs")).unwrap();
    std::fs::write(d.join("logfigs/phasors.svg"), &log).unwrap();
    std::fs::write(d.join("logfigs/currents.svg"), &log).unwrap();
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/locus.svg"), "<svg>my own drawing</svg>").unwrap();
    std::fs::write(d.join("m.csv"), "path,label\nlog.mcap,healthy\n").unwrap();
    // Messages: a CSV timed at 1 kHz; a manifest of two logs, one per class; model files
    // with a version that is no number and with a misspelt key.
    let timed: String = std::iter::once("t,ia,ib,ic\n".to_string())
        .chain((0..200).map(|i| {
            let w = std::f64::consts::TAU * 40.0 * f64::from(i) / 1000.0;
            format!(
                "{},{},{},{}\n",
                f64::from(i) / 1000.0,
                w.sin(),
                (w - 2.1).sin(),
                (w + 2.1).sin()
            )
        }))
        .collect();
    std::fs::write(d.join("t.csv"), timed).unwrap();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "f.mcap",
            "--duration-s",
            "2",
            "--supply-hz",
            "40",
            "--fault-fraction",
            "0.1",
        ],
    );
    std::fs::write(
        d.join("two.csv"),
        "path,label,group\nlog.mcap,healthy,a\nf.mcap,mu10,b\n",
    )
    .unwrap();
    let mut model: serde_json::Value =
        serde_json::from_str(motordiag_diagnose::BUILTIN_MODEL_JSON).unwrap();
    model["format_version"] = serde_json::json!(-1);
    std::fs::write(d.join("v.json"), model.to_string()).unwrap();
    model["format_version"] = serde_json::json!(1);
    // The feature configuration refused unknown keys already; the rest of the file did not.
    model["model"]["scaler"]["meann"] = serde_json::json!([1.0]);
    std::fs::write(d.join("typo.json"), model.to_string()).unwrap();
    model["model"]["scaler"]
        .as_object_mut()
        .unwrap()
        .remove("meann");
    model["formt_version"] = serde_json::json!(1);
    std::fs::write(d.join("typo2.json"), model.to_string()).unwrap();
    // (arguments, a word the error line must contain)
    let mut cases: Vec<(&[&str], &str)> = vec![
        (
            &["import", "s.csv", "--sample-rate-hz", "1e9", "-o", "g.mcap"],
            "--sample-rate-hz",
        ),
        (
            &["import", "s.csv", "--sample-rate-hz", "1", "-o", "g.mcap"],
            "--sample-rate-hz",
        ),
        (
            &["simulate", "--sample-rate-hz", "1e9", "-o", "x.mcap"],
            "--sample-rate-hz",
        ),
        (&["diagnose", "ghz.mcap"], "ghz.mcap: sample rate 1e9 Hz"),
        (&["diagnose", "onehz.mcap"], "onehz.mcap: sample rate 1 Hz"),
        (&["features", "onehz.mcap"], "sample rate 1 Hz"),
        (&["diagnose", "big.mcap"], "too large to analyse"),
        (&["features", "big.mcap"], "too large to analyse"),
        (
            &["diagnose", "wrongrate.mcap"],
            "declares a sample rate of 5000 Hz",
        ),
        (
            &["diagnose", "ratechange.mcap"],
            "the sample rate changes within the file",
        ),
        (
            &["report", "ratechange.mcap", "-o", "r.html"],
            "rate changes",
        ),
        (
            &["simulate", "--csv", "o.csv", "--motor", "poles.json"],
            "diverged",
        ),
        (
            &[
                "dataset",
                "-o",
                "ds",
                "--seed-offset",
                "18446744073709551615",
            ],
            "--seed-offset",
        ),
        (&["dataset", "-o", "ds", "--loads", ""], "--loads"),
        (
            &["dataset", "-o", "new/ds", "--sample-rate-hz", "1e9"],
            "--sample-rate-hz",
        ),
        (
            &["dataset", "-o", "ds", "--noise-pct", "1e300"],
            "--noise-pct",
        ),
        (
            &["report", "log.mcap", "-o", "nodir/r.html", "--svg", "figs"],
            "nodir",
        ),
        // report --svg: no figure written or removed is the input, the page or a file
        // motordiag did not write.
        (
            &[
                "report",
                "logfigs/phasors.svg",
                "-o",
                "r.html",
                "--svg",
                "logfigs",
            ],
            "logfigs/phasors.svg is the same file as the input logfigs/phasors.svg",
        ),
        (
            &[
                "report",
                "logfigs/currents.svg",
                "-o",
                "r.html",
                "--svg",
                "logfigs",
            ],
            "logfigs/currents.svg is the same file as the input logfigs/currents.svg",
        ),
        (
            &["report", "log.mcap", "-o", "new/locus.svg", "--svg", "new"],
            "new/locus.svg and new/locus.svg are the same file",
        ),
        (
            &[
                "report",
                "log.mcap",
                "-o",
                "mine/locus.svg",
                "--svg",
                "mine",
            ],
            "mine/locus.svg",
        ),
        (
            &["report", "log.mcap", "-o", "r.html", "--svg", "mine"],
            "mine/locus.svg is a file motordiag did not write",
        ),
        (
            &["evaluate", "m.csv", "--report", "m.csv"],
            "the output m.csv is the same file as the input m.csv",
        ),
        // Messages that say what is wrong.
        (
            &[
                "import",
                "t.csv",
                "--time-column",
                "t",
                "--time-unit",
                "s",
                "--sample-rate-hz",
                "2000",
                "-o",
                "t.mcap",
            ],
            "--sample-rate-hz 2000 disagrees with the time column, whose times give 1000 Hz",
        ),
        (&["train", "two.csv", "-o", "m.json", "-q"], "fold"),
        (
            &["diagnose", "--model", "v.json", "log.mcap"],
            "format_version is -1, not a version number",
        ),
        (
            &["diagnose", "--model", "typo.json", "log.mcap"],
            "unknown key `model.scaler.meann`",
        ),
        (
            &["diagnose", "--model", "typo2.json", "log.mcap"],
            "unknown key `formt_version`",
        ),
        (
            &["features", "log.mcap", "--supply-range-hz", "1e-300:50"],
            "frequency 1e-300 Hz",
        ),
    ];
    if fifo {
        cases.extend([
            (&["diagnose", "fifo"][..], "fifo is a FIFO"),
            (&["inspect", "fifo"], "fifo is a FIFO"),
            (&["export", "fifo", "-o", "x.csv"], "fifo is a FIFO"),
            (&["features", "fifo"], "fifo is a FIFO"),
            (&["report", "fifo", "-o", "r.html"], "fifo is a FIFO"),
            (&["train", "fifo", "-o", "m.json"], "fifo is a FIFO"),
            (&["evaluate", "fifo"], "fifo is a FIFO"),
            (
                &["calibrate", "fifo", "--motor", "paper-500w", "-o", "p.toml"],
                "fifo is a FIFO",
            ),
            (&["diagnose", "--model", "fifo", "log.mcap"], "fifo"),
            (&["simulate", "--motor", "fifo", "-o", "x.mcap"], "fifo"),
        ]);
    } else {
        crate::common::missing_environment("no mkfifo here: the FIFO inputs are not tried");
    }
    cases.extend::<[(&[&str], &str); _]>([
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
    ]);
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
        assert!(
            errors[0].len() < 600,
            "{args:?}: a long line: {}",
            errors[0]
        );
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

#[test]
fn train_refuses_a_profile_sampled_faster_than_motordiag_analyses() {
    // sample_rate_hz = 1e7 in a profile ran `train --motor` past 120 s without a word.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["simulate", "-o", "h.mcap", "--duration-s", "3"]);
    ok(
        d,
        &[
            "calibrate",
            "h.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
    );
    let text = std::fs::read_to_string(d.join("p.toml")).unwrap();
    let edited: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("sample_rate_hz = ") {
                "sample_rate_hz = 1e7".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert_ne!(edited.join("\n"), text.trim_end(), "the rate was edited");
    std::fs::write(d.join("fast.toml"), edited.join("\n")).unwrap();
    let out = motordiag(d, &["train", "--motor", "fast.toml", "-o", "m.json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    assert!(
        errors[0].contains("fast.toml")
            && errors[0].contains("sample_rate_hz")
            && errors[0].contains("10000000 Hz"),
        "{err}"
    );
    assert!(!d.join("m.json").exists());
}
