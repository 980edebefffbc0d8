//! Wiring mistakes are named as wiring, never as a winding fault (`docs/design.md` §11), and
//! `calibrate` refuses or flags what is not one healthy recording of this motor (§10.2).

use std::path::Path;

use crate::common::{json, motordiag, ok};

/// A healthy 45 Hz twin log (0.5 % noise, 3 s at 10 kHz) as a CSV with columns ia, ib, ic.
fn healthy_csv(d: &Path, name: &str, noise: bool) {
    let mut args = vec![
        "simulate",
        "--csv",
        name,
        "--supply-hz",
        "45",
        "--duration-s",
        "3",
        "--seed",
        "3",
    ];
    if noise {
        args.extend(["--noise-pct", "0.5"]);
    }
    ok(d, &args);
}

/// The CSV `src` (header `t_s,ia,ib,ic,…`) with its currents through `edit`, as `dst.mcap`.
fn edited(d: &Path, src: &str, dst: &str, edit: impl Fn([f64; 3]) -> [f64; 3]) {
    let text = std::fs::read_to_string(d.join(src)).expect("the CSV");
    let mut out = String::from("ia,ib,ic\n");
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .skip(1)
            .take(3)
            .map(|x| x.parse().expect("a number"))
            .collect();
        let e = edit([v[0], v[1], v[2]]);
        out.push_str(&format!("{:?},{:?},{:?}\n", e[0], e[1], e[2]));
    }
    let csv = format!("{dst}.csv");
    std::fs::write(d.join(&csv), out).expect("written");
    ok(
        d,
        &[
            "import",
            &csv,
            "--sample-rate-hz",
            "10000",
            "-o",
            &format!("{dst}.mcap"),
        ],
    );
}

/// The log verdict's reason as `diagnose --json` prints it.
fn reason(d: &Path, log: &str) -> serde_json::Value {
    let v = json(d, &["diagnose", "--json", log]);
    let v = &v[0];
    assert_eq!(v["verdict"], "cannot_tell", "{v}");
    assert!(
        v["message"]
            .as_str()
            .is_some_and(|m| !m.contains("insulation")),
        "{v}"
    );
    v["reason"].clone()
}

#[test]
fn wiring_mistakes_on_a_healthy_log_are_named_not_read_as_a_fault() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    healthy_csv(d, "h.csv", true);
    edited(d, "h.csv", "same", |x| x);
    let v = json(d, &["diagnose", "--json", "same.mcap"]);
    assert_eq!(v[0]["verdict"], "healthy", "{v}");

    edited(d, "h.csv", "reversed_b", |[a, b, c]| [a, -b, c]);
    let r = reason(d, "reversed_b.mcap");
    assert_eq!(r["kind"], "wiring");
    assert_eq!(r["issue"]["kind"], "reversed");
    assert_eq!(r["issue"]["quantity"], "current");
    assert_eq!(r["issue"]["phase"], "b");

    edited(d, "h.csv", "swapped_bc", |[a, b, c]| [a, c, b]);
    let r = reason(d, "swapped_bc.mcap");
    assert_eq!(r["issue"]["kind"], "negative_sequence", "{r}");

    edited(d, "h.csv", "dead_c", |[a, b, _]| [a, b, 0.0]);
    let r = reason(d, "dead_c.mcap");
    assert_eq!(r["issue"]["kind"], "dead_channel", "{r}");
    assert_eq!(r["issue"]["phase"], "c", "{r}");

    edited(d, "h.csv", "half_c", |[a, b, c]| [a, b, 0.6 * c]);
    let r = reason(d, "half_c.mcap");
    assert_eq!(r["issue"]["kind"], "zero_sequence", "{r}");

    // The text a user reads names the wiring and the phase.
    let out = ok(d, &["diagnose", "reversed_b.mcap"]);
    assert!(
        out.contains("check the wiring") && out.contains("phase b's current sensor reads reversed"),
        "{out}"
    );
}

#[test]
fn noiseless_currents_say_so_instead_of_a_verdict() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "ideal.mcap",
            "--supply-hz",
            "45",
            "--duration-s",
            "3",
        ],
    );
    let r = reason(d, "ideal.mcap");
    assert_eq!(r["kind"], "noiseless", "{r}");
    let out = ok(d, &["diagnose", "ideal.mcap"]);
    assert!(
        out.contains("no sensor noise") && out.contains("--noise-pct"),
        "{out}"
    );
}

/// `motordiag ARGS` fails with exit 1 and one `error:` line holding every one of `needles`.
fn fails_with(d: &Path, args: &[&str], needles: &[&str]) {
    let out = motordiag(d, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: {n:?} not in {err}");
    }
}

#[test]
fn calibrate_refuses_a_recording_twice_and_a_log_too_short_to_spread() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    for (name, seconds) in [("a.mcap", "3"), ("short.mcap", "1.5")] {
        ok(
            d,
            &[
                "simulate",
                "-o",
                name,
                "--supply-hz",
                "50",
                "--duration-s",
                seconds,
                "--noise-pct",
                "0.5",
            ],
        );
    }
    std::fs::copy(d.join("a.mcap"), d.join("copy.mcap")).expect("copied");
    fails_with(
        d,
        &[
            "calibrate",
            "a.mcap",
            "copy.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
        &["logs 0 and 1 are the same recording", "a.mcap, copy.mcap"],
    );
    fails_with(
        d,
        &[
            "calibrate",
            "a.mcap",
            "short.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
        &["log 1 holds 1 whole 1 s window", "at least 2"],
    );
    assert!(!d.join("p.toml").exists());
}

#[test]
fn a_faulty_log_given_as_healthy_is_flagged_and_a_hand_edit_names_its_field() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(
        d,
        &[
            "simulate",
            "-o",
            "f.mcap",
            "--supply-hz",
            "50",
            "--duration-s",
            "3",
            "--noise-pct",
            "0.5",
            "--fault-fraction",
            "0.1",
        ],
    );
    let out = motordiag(
        d,
        &[
            "calibrate",
            "f.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
    );
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("EN 50160") && text.contains("the motor may not be healthy"),
        "{text}"
    );
    // Hand edits: a harmonic larger than the fundamental, a phase 10⁶ times the mean
    // resistance. The error names the field, not what the twin makes of it.
    let profile = std::fs::read_to_string(d.join("p.toml")).expect("the profile");
    assert!(profile.contains("harmonics = []\n"), "{profile}");
    let edits = [
        (
            "harmonic.toml",
            profile.replacen(
                "harmonics = []\n",
                "harmonics = [{ order = 5, fraction = 1e6 }]\n",
                1,
            ),
            "harmonics[0].fraction must lie in [0, 1]",
        ),
        (
            "asym.toml",
            profile.replacen(
                "[motor]\n",
                "[motor]\nasymmetry = { resistance_rel = [1e6, 0, 0] }\n",
                1,
            ),
            "asymmetry.resistance_rel",
        ),
    ];
    for (name, text, needle) in edits {
        std::fs::write(d.join(name), text).expect("written");
        fails_with(
            d,
            &["train", "--motor", name, "-o", "m.json"],
            &[name, needle],
        );
    }
    assert!(!d.join("m.json").exists());
}

#[test]
fn logs_at_50_and_60_hz_are_reported_at_their_own_frequencies_with_a_warning() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    for (name, hz) in [("f50.mcap", "50"), ("f60.mcap", "60")] {
        ok(
            d,
            &[
                "simulate",
                "-o",
                name,
                "--supply-hz",
                hz,
                "--duration-s",
                "3",
                "--noise-pct",
                "0.5",
            ],
        );
    }
    let out = motordiag(
        d,
        &[
            "calibrate",
            "f50.mcap",
            "f60.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
    );
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("at 50.00 to 60.00 Hz"), "{text}");
    assert!(!text.contains("55.00 Hz"), "{text}");
    assert!(
        text.contains("supply frequencies from 50.00 to 60.00 Hz"),
        "{text}"
    );
}
