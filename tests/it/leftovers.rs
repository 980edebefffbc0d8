//! A failing write leaves nothing of the run behind: figures of `--svg` come all or none, and
//! a folder a failed run made goes again.

use std::path::Path;
use std::process::Command;

use crate::common::{motordiag, ok};

/// Names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("a folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

#[test]
fn report_svg_on_a_full_disk_leaves_no_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["simulate", "-o", "log.mcap", "--duration-s", "2"]);
    let before = names(d);
    // The largest file a process may write is 100 blocks (51 200 bytes in sh's 512-byte
    // blocks, 102 400 in bash's): the small figures fit, the locus (about 60 kB) or the page
    // (about 170 kB) does not, as on a disk that fills up part way. SIGXFSZ is ignored, so
    // the write fails with EFBIG instead of killing the process.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 100 && trap '' XFSZ && exec '{}' report log.mcap -o r.html --svg figs",
            env!("CARGO_BIN_EXE_motordiag")
        ))
        .current_dir(d)
        .output()
        .expect("sh runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("too large"),
        "{err}"
    );
    // Neither figures nor page nor their folder nor a temporary file.
    assert_eq!(names(d), before);
}

#[test]
fn report_and_evaluate_svg_leave_no_folder_when_the_page_cannot_be_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["simulate", "-o", "log.mcap", "--duration-s", "2"]);
    let out = motordiag(
        d,
        &[
            "report",
            "log.mcap",
            "-o",
            "nodir/r.html",
            "--svg",
            "new/figs",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(!d.join("new").exists() && !d.join("nodir").exists());
    // A figure folder that was there keeps what it had.
    std::fs::create_dir(d.join("mine")).unwrap();
    std::fs::write(d.join("mine").join("locus.svg"), "mine").unwrap();
    let out = motordiag(
        d,
        &["report", "log.mcap", "-o", "nodir/r.html", "--svg", "mine"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(names(&d.join("mine")), ["locus.svg"]);
    assert_eq!(
        std::fs::read_to_string(d.join("mine").join("locus.svg")).unwrap(),
        "mine"
    );
    // evaluate: a small dataset, the page into a missing folder.
    ok(
        d,
        &[
            "dataset",
            "-o",
            "ds",
            "--supply-hz",
            "30,50",
            "--fault-fractions",
            "0,0.1",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "3",
            "--duration-s",
            "1",
            "-q",
        ],
    );
    let out = motordiag(
        d,
        &[
            "evaluate",
            "ds/manifest.csv",
            "--classifiers",
            "lda",
            "--splits",
            "cv",
            "--cv",
            "3",
            "--report",
            "nodir/e.html",
            "--svg",
            "efigs",
            "-q",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("nodir"), "{err}");
    assert!(!d.join("efigs").exists());
}

#[test]
fn every_writer_past_ulimit_f_fails_with_one_error_and_leaves_no_temporary_file() {
    // Under `ulimit -f` the kernel sends SIGXFSZ on a write past the limit; left at its
    // default it killed each writer with its `.NAME.PID.XXXX.tmp` in place. motordiag
    // catches it, so the write fails with EFBIG and the temporary file goes, as on a full
    // disk. No `trap` here: the shell leaves SIGXFSZ at its default.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["simulate", "-o", "log.mcap", "--duration-s", "2"]);
    ok(
        d,
        &[
            "calibrate",
            "log.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "p.toml",
        ],
    );
    std::fs::write(d.join("s.csv"), "ia,ib,ic\n1,-0.5,-0.5\n0,1,-1\n").unwrap();
    let cases: &[&[&str]] = &[
        &["simulate", "-o", "x.mcap", "--duration-s", "1"],
        &["simulate", "--csv", "x.csv", "--duration-s", "1"],
        &["export", "log.mcap", "-o", "x.csv"],
        &[
            "import",
            "s.csv",
            "--sample-rate-hz",
            "1000",
            "-o",
            "x.mcap",
        ],
        &["report", "log.mcap", "-o", "x.html"],
        &["train", "--motor", "p.toml", "-o", "x.json", "-q"],
        &[
            "motor",
            "--power-kw",
            "0.5",
            "--voltage-v",
            "400",
            "--current-a",
            "1.2",
            "--speed-rpm",
            "1400",
            "--supply-hz",
            "50",
            "-o",
            "x.toml",
        ],
        &[
            "calibrate",
            "log.mcap",
            "--motor",
            "paper-500w",
            "-o",
            "x.toml",
        ],
    ];
    let before = names(d);
    for args in cases {
        let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
        let out = Command::new("bash")
            .arg("-c")
            .arg(format!(
                "ulimit -f 0 && exec '{}' {}",
                env!("CARGO_BIN_EXE_motordiag"),
                quoted.join(" ")
            ))
            .current_dir(d)
            .output()
            .expect("bash runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert!(errors[0].contains("too large"), "{args:?}: {err}");
        assert_eq!(names(d), before, "{args:?} left a file");
    }
}
