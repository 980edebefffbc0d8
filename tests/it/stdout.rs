//! Standard output that fails: a closed pipe ends the program quietly, a full device is one
//! `error:` line; never a panic.

use std::io::Read;
use std::process::{Command, Stdio};

use crate::common::ok;

fn long_log(dir: &std::path::Path) {
    ok(
        dir,
        &[
            "simulate",
            "-o",
            "m.mcap",
            "--duration-s",
            "30",
            "--supply-hz",
            "40",
        ],
    );
}

#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    let dir = tempfile::tempdir().unwrap();
    long_log(dir.path());
    // Both print far more than a pipe holds (64 KiB), so they write into the closed pipe.
    for args in [
        &["features", "--json", "m.mcap"][..],
        &[
            "diagnose", "--json", "m.mcap", "m.mcap", "m.mcap", "m.mcap", "m.mcap", "m.mcap",
            "m.mcap", "m.mcap",
        ][..],
        // The outputs `-`: simulate's CSV exited 1 with "Broken pipe".
        &["simulate", "--csv", "-", "--duration-s", "30"][..],
        &["export", "m.mcap", "-o", "-"][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_motordiag"))
            .args(args)
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Read 10 bytes, then close the pipe (as `| head -c 10`).
        let mut first = [0u8; 10];
        child.stdout.take().unwrap().read_exact(&mut first).unwrap();
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_full_device_is_an_error_line() {
    let dir = tempfile::tempdir().unwrap();
    long_log(dir.path());
    // Our own node with /dev/full's numbers (1, 7): every write fails with ENOSPC.
    let full = dir.path().join("full");
    let made = Command::new("mknod")
        .arg(&full)
        .args(["c", "1", "7"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !made {
        crate::common::missing_environment("mknod failed (it needs root)");
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_motordiag"))
        .args(["diagnose", "m.mcap"])
        .current_dir(dir.path())
        .stdout(std::fs::OpenOptions::new().write(true).open(&full).unwrap())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: writing to standard output: No space left on device"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn simulate_csv_into_a_closed_pipe_that_is_also_standard_error_exits_0_quietly() {
    // `simulate --csv - 2>&1 | head -1` exited 101: the error line about the closed pipe
    // panicked on the closed standard error.
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "'{}' simulate --csv - --duration-s 30 2>&1 | head -1; echo \"exit ${{PIPESTATUS[0]}}\"",
            env!("CARGO_BIN_EXE_motordiag")
        ))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(lines[0].starts_with("t_s,ia,ib,ic"), "{text}");
    assert_eq!(lines[1], "exit 0", "{text}");
}

#[cfg(target_os = "linux")]
#[test]
fn an_output_through_procs_magic_link_to_our_pipe_is_written_directly() {
    // `--csv /dev/stdout` failed creating a temporary file in /proc/self/fd/: the link's
    // text (`pipe:[…]`) names no file. Here the link is to the test's own pipe.
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_motordiag"))
        .args(["simulate", "--csv", "/proc/self/fd/1", "--duration-s", "1"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("t_s,ia,ib,ic"), "{text:.200}");
    assert_eq!(text.lines().count(), 10_001, "a header and 1 s at 10 kHz");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
