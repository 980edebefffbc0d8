//! `csv::import`: a CSV into a log checked by reading it back, with typed warnings and
//! refusals that leave nothing at the output.

use std::io::Cursor;

use motordiag_log::csv::{import, Column, CsvConfig, ImportConfig, ImportError, ImportWarning};
use motordiag_log::{Layout, ReadConfig, Warning, WriterConfig};
use motordiag_output::AtomicFile;

/// `t,ia,ib,ic,va,vb,vc` rows at 10 kHz (times in s).
fn table(n: usize) -> String {
    let mut s = String::from("t,ia,ib,ic,va,vb,vc\n");
    for i in 0..n {
        let t = i as f64 * 1e-4;
        let w = 2.0 * std::f64::consts::PI * 50.0 * t;
        let r = [
            t,
            3.0 * w.sin(),
            3.0 * (w - 2.1).sin(),
            3.0 * (w + 2.1).sin(),
            325.0 * w.cos(),
            325.0 * (w - 2.1).cos(),
            325.0 * (w + 2.1).cos(),
        ];
        let cells: Vec<String> = r.iter().map(|x| x.to_string()).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

fn config(columns: &str, time: bool, rate_hz: f64, layout: Layout) -> ImportConfig {
    ImportConfig {
        csv: CsvConfig {
            columns: motordiag_log::csv::parse_columns(columns).expect("a column list"),
            time_column: time.then(|| Column::Name("t".into())),
            ..CsvConfig::default()
        },
        sample_rate_hz: rate_hz,
        start_time_ns: None,
        writer: WriterConfig {
            layout,
            ..WriterConfig::default()
        },
        source_name: "scope.csv".into(),
    }
}

#[test]
fn an_import_reads_back_as_its_rows_with_their_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut out = AtomicFile::create(&path).unwrap();
    let cfg = config("ia,ib,ic", true, 10_000.0, Layout::Cdr);
    let text = table(3000);
    let summary = import(Cursor::new(text.as_bytes()), &mut out, &cfg).unwrap();
    // Not in place before the caller commits.
    assert!(!path.exists());
    out.commit().unwrap();
    assert_eq!(summary.samples, 3000);
    assert!(!summary.voltages);
    assert_eq!(summary.warnings, vec![]);
    let read =
        motordiag_log::read_currents_file(&path, &ReadConfig::default().check().unwrap()).unwrap();
    assert_eq!(read.log.len(), 3000);
    assert_eq!(read.log.sample_rate_hz, 10_000.0);
    let row = text.lines().nth(1235).unwrap();
    let ia: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
    assert_eq!(read.log.ia[1234], ia);
    let meta = read.log.metadata_record("import").expect("provenance");
    assert_eq!(meta.entries["source_file"], "scope.csv");
    assert_eq!(meta.entries["columns"], "ia,ib,ic");
    assert_eq!(meta.entries["time_column"], "t");
    assert!(!meta.entries.contains_key("scale_a_per_unit"));
}

#[test]
fn voltages_a_layout_cannot_hold_are_a_typed_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mut out = AtomicFile::create(&dir.path().join("run.mcap")).unwrap();
    let cfg = config("ia,ib,ic,va,vb,vc", false, 10_000.0, Layout::Json);
    let summary = import(Cursor::new(table(500).into_bytes()), &mut out, &cfg).unwrap();
    assert!(!summary.voltages);
    let w = ImportWarning::VoltagesNotWritten {
        columns: vec!["va".into(), "vb".into(), "vc".into()],
        samples: 500,
        layout: Layout::Json,
    };
    assert_eq!(summary.warnings, vec![w.clone()]);
    assert_eq!(
        w.to_string(),
        "the voltage columns va, vb, vc were read and checked (500 samples) but not written: the json layout holds currents only (use --encoding cdr)"
    );
    // In the cdr layout they are written, without a warning.
    let mut out = AtomicFile::create(&dir.path().join("v.mcap")).unwrap();
    let cfg = config("ia,ib,ic,va,vb,vc", false, 10_000.0, Layout::Cdr);
    let summary = import(Cursor::new(table(500).into_bytes()), &mut out, &cfg).unwrap();
    assert!(summary.voltages);
    assert!(summary.warnings.is_empty());
}

#[test]
fn a_rate_the_times_contradict_is_refused_by_cause() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let run = |rate_hz: f64| {
        let mut out = AtomicFile::create(&path).unwrap();
        let cfg = config("ia,ib,ic", true, rate_hz, Layout::Cdr);
        import(Cursor::new(table(2000).into_bytes()), &mut out, &cfg).unwrap_err()
    };
    // Twice the rate of the times: every spacing a gap.
    let e = run(20_000.0);
    assert!(
        matches!(e, ImportError::RateNotTimes { given_hz, measured_hz, .. }
            if given_hz == 20_000.0 && measured_hz == 10_000.0),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(
            "--sample-rate-hz 20000 disagrees with the time column, whose times give 10000 Hz over the file: give the rate the times have ("
        ),
        "{e}"
    );
    // 3 % off: no gaps, but the declared rate disagrees with the timestamps.
    let e = run(10_300.0);
    assert!(
        matches!(
            e,
            ImportError::DeclaredRate(Warning::DeclaredRateDisagrees { declared_hz, .. })
                if declared_hz == 10_300.0
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(
            "--sample-rate-hz disagrees with the time column: declared sample rate 10300 Hz"
        ),
        "{e}"
    );
    // Refused, and the temporary files are gone with their handles.
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn options_that_cannot_go_together_and_empty_csvs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut out = AtomicFile::create(&dir.path().join("run.mcap")).unwrap();
    let e = import(
        Cursor::new(table(10).into_bytes()),
        &mut out,
        &config("ia,ib,ic", true, 10_000.0, Layout::Block),
    )
    .unwrap_err();
    assert!(matches!(e, ImportError::TimesInBlock), "{e:?}");
    let e = import(
        Cursor::new(table(10).into_bytes()),
        &mut out,
        &config("ia,ib,ic,va,vb,vc", true, 10_000.0, Layout::Cdr),
    )
    .unwrap_err();
    assert!(matches!(e, ImportError::TimesWithVoltages), "{e:?}");
    let e = import(
        Cursor::new(b"t,ia,ib,ic\n".to_vec()),
        &mut out,
        &config("ia,ib,ic", false, 10_000.0, Layout::Cdr),
    )
    .unwrap_err();
    // The reader's own error, carried as it is.
    assert!(matches!(e, ImportError::Csv(_)), "{e:?}");
    assert_eq!(e.to_string(), "the CSV has a header but no data rows");
}
