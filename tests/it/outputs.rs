//! Outputs never destroy anything: `import` and `export` refuse to write over their input,
//! write `-` to standard output, and name a missing output folder once.

use std::path::Path;
use std::process::Output;

use crate::common::{motordiag, ok};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn csv(n: usize) -> String {
    let mut s = String::from("ia,ib,ic\n");
    for i in 0..n {
        let w = i as f64 * 0.1;
        s.push_str(&format!(
            "{},{},{}\n",
            w.sin(),
            (w - 2.1).sin(),
            (w + 2.1).sin()
        ));
    }
    s
}

fn setup(d: &Path) {
    std::fs::write(d.join("in.csv"), csv(100)).expect("write");
    ok(
        d,
        &[
            "import",
            "in.csv",
            "--sample-rate-hz",
            "1000",
            "-o",
            "run.mcap",
        ],
    );
}

#[test]
fn import_and_export_refuse_an_output_that_is_their_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    setup(d);
    let before_csv = std::fs::read(d.join("in.csv")).expect("read");
    let before_mcap = std::fs::read(d.join("run.mcap")).expect("read");
    std::os::unix::fs::symlink("run.mcap", d.join("alias.mcap")).expect("symlink");
    let cases: [&[&str]; 3] = [
        &["export", "run.mcap", "-o", "./run.mcap"],
        &["export", "alias.mcap", "-o", "run.mcap"],
        &[
            "import",
            "in.csv",
            "--sample-rate-hz",
            "1000",
            "-o",
            "in.csv",
        ],
    ];
    for args in cases {
        let o = motordiag(d, args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.contains("is the same file as the input"), "{err}");
        assert!(
            err.contains(args[1]) && err.contains(args[args.len() - 1]),
            "{err}"
        );
    }
    assert_eq!(std::fs::read(d.join("in.csv")).expect("read"), before_csv);
    assert_eq!(
        std::fs::read(d.join("run.mcap")).expect("read"),
        before_mcap
    );
}

#[test]
fn export_to_dash_writes_the_csv_to_stdout_and_the_summary_to_stderr() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    setup(d);
    let o = motordiag(d, &["export", "run.mcap", "-o", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout.clone()).expect("utf8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 101, "header and 100 rows");
    assert_eq!(lines[0], "time_ns,ia,ib,ic");
    assert!(lines[1].starts_with("0,0,"), "{}", lines[1]);
    assert!(
        stderr(&o).contains("exported 100 samples"),
        "{}",
        stderr(&o)
    );
    // An import to `-` writes the checked MCAP file there.
    let o = motordiag(
        d,
        &["import", "in.csv", "--sample-rate-hz", "1000", "-o", "-"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.starts_with(b"\x89MCAP0\r\n"));
    std::fs::write(d.join("piped.mcap"), &o.stdout).expect("write");
    assert_eq!(
        std::fs::read(d.join("piped.mcap")).expect("read").len(),
        std::fs::read(d.join("run.mcap")).expect("read").len()
    );
    let info = crate::common::json(d, &["inspect", "piped.mcap", "--json"]);
    assert_eq!(info["currents"]["sample_count"], 100);
    // Nothing named `-` was created.
    assert!(!d.join("-").exists());
}

#[test]
fn missing_output_folder_is_one_error_line_naming_the_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    setup(d);
    for args in [
        &["export", "run.mcap", "-o", "no/such/out.csv"][..],
        &[
            "import",
            "in.csv",
            "--sample-rate-hz",
            "1000",
            "-o",
            "no/such/x.mcap",
        ][..],
    ] {
        let o = motordiag(d, args);
        assert_eq!(o.status.code(), Some(1));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("the folder no/such does not exist"), "{err}");
        assert!(!err.contains(".tmp"), "{err}");
    }
}

/// `import -` blocks on its open standard input with its temporary output in place; SIGINT
/// and SIGTERM remove it and exit with 130 and 143.
#[test]
fn interrupted_import_leaves_no_temporary_file() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().expect("tempdir");
        let d = dir.path();
        let mut child = Command::new(env!("CARGO_BIN_EXE_motordiag"))
            .args(["import", "-", "--sample-rate-hz", "1000", "-o", "run.mcap"])
            .current_dir(d)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        let mut stdin = child.stdin.take().expect("stdin");
        stdin.write_all(csv(100).as_bytes()).expect("pipe");
        stdin.flush().expect("flush");
        // The pipe stays open: the import waits for more rows, its temporary file in place.
        let temp = (0..300)
            .find_map(|_| {
                let t = std::fs::read_dir(d)
                    .expect("ls")
                    .map(|e| e.expect("entry").path())
                    .find(|p| p.to_string_lossy().ends_with(".tmp"));
                if t.is_none() {
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
                t
            })
            .unwrap_or_else(|| {
                let _ = child.kill();
                panic!("no temporary file appeared in 15 s")
            });
        let name = temp
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        assert!(
            name.starts_with(&format!(".run.mcap.{}.", child.id())),
            "{name}"
        );
        let sent = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .expect("kill");
        assert!(sent.success());
        let status = child.wait().expect("wait");
        drop(stdin);
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        let left: Vec<_> = std::fs::read_dir(d).expect("ls").collect();
        assert!(left.is_empty(), "SIG{signal} left {left:?}");
    }
}

/// `demo` without `--keep` works in a folder of its own under `$TMPDIR`; Ctrl-C (SIGINT)
/// mid-run removes it with everything in it and exits 130, as an error or success does.
#[test]
fn interrupted_demo_leaves_no_temporary_folder() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().expect("tempdir");
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).expect("mkdir");
    let mut child = Command::new(env!("CARGO_BIN_EXE_motordiag"))
        .args(["demo", "--seeds", "1", "-q"])
        .current_dir(dir.path())
        .env("TMPDIR", &tmp)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    let folder = tmp.join(format!("motordiag-demo-{}", child.id()));
    // Interrupted once the dataset is being written into the folder (the demo's first step
    // takes seconds).
    let started = (0..600).any(|_| {
        let busy = std::fs::read_dir(folder.join("dataset")).is_ok_and(|mut d| d.next().is_some());
        if !busy {
            std::thread::sleep(std::time::Duration::from_millis(25));
        }
        busy
    });
    if !started {
        let _ = child.kill();
        panic!("the demo wrote nothing into {} in 15 s", folder.display());
    }
    let sent = Command::new("kill")
        .args(["-INT".to_string(), child.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success());
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "the demo ended before the signal");
    let left: Vec<_> = std::fs::read_dir(&tmp).expect("ls").collect();
    assert!(left.is_empty(), "SIGINT left {left:?}");
}
