//! `motordiag import` on CSV as real DAQs write it: no header, columns by index, standard
//! input, detected delimiters, preambles, scaling, voltages; and its errors.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use crate::common::{motordiag, ok};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `n` rows of `t, ia, ib, ic, va, vb, vc` at 1 kHz joined by `sep`, without a header.
fn rows(n: usize, sep: &str) -> (String, Vec<[f64; 3]>) {
    let mut s = String::new();
    let mut currents = Vec::new();
    for i in 0..n {
        let t = i as f64 * 1e-3;
        let w = 2.0 * std::f64::consts::PI * 50.0 * t;
        let c = [2.0 * w.sin(), 2.0 * (w - 2.1).sin(), 2.0 * (w + 2.1).sin()];
        let v = [
            300.0 * w.cos(),
            300.0 * (w - 2.1).cos(),
            300.0 * (w + 2.1).cos(),
        ];
        let cells: Vec<String> = std::iter::once(t)
            .chain(c)
            .chain(v)
            .map(|x| x.to_string())
            .collect();
        s.push_str(&cells.join(sep));
        s.push('\n');
        currents.push(c);
    }
    (s, currents)
}

/// The currents of an MCAP file, through `motordiag export`.
fn exported(d: &Path, mcap: &str) -> Vec<[f64; 3]> {
    ok(d, &["export", mcap, "-o", "back.csv"]);
    let text = std::fs::read_to_string(d.join("back.csv")).expect("read");
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .skip(1)
                .map(|x| x.parse().expect("f64"))
                .collect();
            [c[0], c[1], c[2]]
        })
        .collect()
}

#[test]
fn import_reads_standard_input_without_header_by_column_index() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let (text, currents) = rows(300, ",");
    let mut child = Command::new(env!("CARGO_BIN_EXE_motordiag"))
        .args([
            "import",
            "-",
            "--no-header",
            "--columns",
            "2,3,4",
            "--time-column",
            "1",
            "--sample-rate-hz",
            "1000",
            "-o",
            "run.mcap",
        ])
        .current_dir(d)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(text.as_bytes())
        .expect("pipe");
    let o = child.wait_with_output().expect("wait");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("imported 300 samples"));
    assert_eq!(exported(d, "run.mcap"), currents, "bit-identical currents");
}

#[test]
fn preamble_semicolons_and_scale_are_handled() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let (text, currents) = rows(200, ";");
    let csv = format!("Instrument;Scope 4000\nProbe;100 mV/A\nt;ia;ib;ic;va;vb;vc\n{text}");
    std::fs::write(d.join("scope.csv"), csv).expect("write");
    let o = motordiag(
        d,
        &[
            "import",
            "scope.csv",
            "--skip-rows",
            "2",
            "--scale",
            "10",
            "--columns",
            "ia,ib,ic,va,vb,vc",
            "--sample-rate-hz",
            "1000",
            "-o",
            "run.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let info = crate::common::json(d, &["inspect", "run.mcap", "--json"]);
    assert_eq!(info["currents"]["has_voltages"], true);
    // The block layout cannot store them: a warning says so.
    let o = motordiag(
        d,
        &[
            "import",
            "scope.csv",
            "--skip-rows",
            "2",
            "--columns",
            "ia,ib,ic,va,vb,vc",
            "--sample-rate-hz",
            "1000",
            "--encoding",
            "block",
            "-o",
            "block.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: the voltage columns va, vb, vc were read and checked (200 samples) but not written: the block layout"),
        "{}",
        stderr(&o)
    );
    let back = exported(d, "run.mcap");
    for (b, c) in back.iter().zip(&currents) {
        assert_eq!(*b, [c[0] * 10.0, c[1] * 10.0, c[2] * 10.0]);
    }
    assert_eq!(back.len(), 200);
}

#[test]
fn csv_mistakes_are_one_error_line_naming_the_input() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let (text, _) = rows(20, ",");
    std::fs::write(d.join("noheader.csv"), &text).expect("write");
    std::fs::write(d.join("empty.csv"), "").expect("write");
    std::fs::write(d.join("good.csv"), format!("t,ia,ib,ic,va,vb,vc\n{text}")).expect("write");
    let cases: [(&[&str], &str); 4] = [
        (
            &["noheader.csv"],
            "line 1 should name the columns but holds numbers",
        ),
        (&["empty.csv"], "the CSV is empty"),
        (
            &["good.csv", "--columns", "ia,ia,ia"],
            "--columns: column `ia` is given twice",
        ),
        (
            &["good.csv", "--delimiter", "ab"],
            "--delimiter: the delimiter must be one ASCII character",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["import"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--sample-rate-hz", "1000", "-o", "out.mcap"]);
        let o = motordiag(d, &args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("error: importing {} into out.mcap: ", extra[0])),
            "{err}"
        );
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!d.join("out.mcap").exists());
    }
    // The numeric-header error's advice works.
    ok(
        d,
        &[
            "import",
            "noheader.csv",
            "--no-header",
            "--columns",
            "t,ia,ib",
            "--sample-rate-hz",
            "1000",
            "-o",
            "out.mcap",
        ],
    );
}
