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
pub fn ok(dir: &Path, args: &[&str]) -> String {
    let out = motordiag(dir, args);
    assert!(
        out.status.success(),
        "motordiag {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Runs `motordiag ARGS` in `dir`, asserts success, parses standard output as JSON.
pub fn json(dir: &Path, args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&ok(dir, args)).expect("valid JSON output")
}
