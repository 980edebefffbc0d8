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

#[path = "../support/environment.rs"]
mod environment;
pub use environment::missing_environment;

/// `motor` of the real motor of `tests/data/real/` (Baldor CM3542: 0.75 hp (0.56 kW), 230 V,
/// 3 A, 1725 rpm, 60 Hz, 4 poles), written to `motor.toml`.
pub const REAL_MOTOR_NAMEPLATE: [&str; 15] = [
    "motor",
    "--power-kw",
    "0.56",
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
];
