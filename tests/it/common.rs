//! Running the binary.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `motordiag ARGS` in `dir`.
pub fn motordiag(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motordiag"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the motordiag binary runs")
}

/// Runs `motordiag ARGS` in `dir`, asserts success, returns standard output.
///
/// `diagnose` succeeds with its verdict's exit code (README "Exit codes": 0 healthy, 3 fault,
/// 4 cannot tell); with `--json` the code must be the one its verdicts call for, so every
/// test that diagnoses also checks the exit code.
pub fn ok(dir: &Path, args: &[&str]) -> String {
    let out = motordiag(dir, args);
    let code = out.status.code();
    let diagnose = args.first() == Some(&"diagnose");
    assert!(
        out.status.success() || (diagnose && matches!(code, Some(3 | 4))),
        "motordiag {args:?} failed ({code:?}): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    if diagnose && args.contains(&"--json") {
        let v: serde_json::Value = serde_json::from_str(&text).expect("valid JSON output");
        assert_eq!(code, Some(verdict_exit_code(&v)), "motordiag {args:?}: {v}");
    }
    text
}

/// The exit code `diagnose --json`'s output `v` (an array of file verdicts) calls for: 3 if
/// any file reads a fault, else 4 if any cannot tell, else 0.
pub fn verdict_exit_code(v: &serde_json::Value) -> i32 {
    let kinds: Vec<&str> = v
        .as_array()
        .expect("an array of file verdicts")
        .iter()
        .map(|f| f["verdict"].as_str().expect("a verdict"))
        .collect();
    if kinds.contains(&"fault") {
        3
    } else if kinds.contains(&"cannot_tell") {
        4
    } else {
        assert!(kinds.iter().all(|k| *k == "healthy"), "{kinds:?}");
        0
    }
}

/// Runs `motordiag ARGS` in `dir`, asserts success, parses standard output as JSON.
pub fn json(dir: &Path, args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(dir, args)).expect("valid JSON output")
}

/// A test whose environment is missing (a folder, a program, root for `mknod`): under CI
/// (`CI` set, and not `false` or `0`) that fails the test, since CI provides everything;
/// elsewhere the test notes what it skips and returns.
pub fn missing_environment(what: &str) {
    skip_unless_ci(std::env::var("CI").ok().as_deref(), what);
}

/// [`missing_environment`] with the value of `CI` given.
pub fn skip_unless_ci(ci: Option<&str>, what: &str) {
    let ci = ci.is_some_and(|v| !v.is_empty() && v != "false" && v != "0");
    assert!(
        !ci,
        "{what}, and CI is set: CI must provide it (see .ci/run)"
    );
    eprintln!("skipping: {what}");
}

#[test]
#[should_panic(expected = "CI must provide it")]
fn a_missing_environment_fails_the_test_under_ci() {
    skip_unless_ci(Some("true"), "no MCAP conformance folder");
}

#[test]
fn a_missing_environment_is_skipped_outside_ci() {
    for ci in [None, Some(""), Some("false"), Some("0")] {
        skip_unless_ci(ci, "no MCAP conformance folder");
    }
}
