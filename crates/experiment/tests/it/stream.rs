//! One log streamed through the diagnosis: the same verdict as the whole log, the reader's
//! finding first.

use motordiag_diagnose::{diagnose_file, DiagnosisModel, FileVerdict, Verdict};
use motordiag_log::CurrentLog;

/// 3.5 s of 10 kHz currents at 47 Hz with a 2 % negative sequence.
fn log() -> CurrentLog {
    let fs = 10_000.0;
    let n = 35_000;
    let w = 2.0 * std::f64::consts::PI * 47.0 / fs;
    let phase = |k: f64| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = w * i as f64;
                let third = 2.0 * std::f64::consts::PI / 3.0;
                3.0 * (t - k * third).sin() + 0.06 * (t + k * third + 0.3).sin()
            })
            .collect()
    };
    CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 0,
        ia: phase(0.0),
        ib: phase(1.0),
        ic: phase(2.0),
        metadata: Vec::new(),
    }
}

/// Writes `log` with the `mcap` crate's writer, which checks nothing (NaN passes), with
/// or without the channel metadata that declares the sample rate.
fn raw_mcap(path: &std::path::Path, log: &CurrentLog, declare_rate: bool) {
    let file = std::fs::File::create(path).expect("create");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(file)).expect("writer");
    let schema = w
        .add_schema(
            motordiag_log::SAMPLE_SCHEMA_NAME,
            "ros2msg",
            b"float64 ia\nfloat64 ib\nfloat64 ic\n",
        )
        .expect("schema");
    let mut meta = std::collections::BTreeMap::new();
    if declare_rate {
        meta.insert("sample_rate_hz".to_string(), log.sample_rate_hz.to_string());
    }
    let ch = w
        .add_channel(schema, "/motor/currents", "cdr", &meta)
        .expect("channel");
    for i in 0..log.len() {
        let t = i as u64 * 100_000;
        let mut data = vec![0, 1, 0, 0];
        for x in [log.ia[i], log.ib[i], log.ic[i]] {
            data.extend_from_slice(&x.to_le_bytes());
        }
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: i as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&header, &data).expect("message");
    }
    w.finish().expect("finish");
}

fn json(v: &FileVerdict) -> String {
    serde_json::to_string(v).expect("json")
}

#[test]
fn streamed_diagnosis_is_the_whole_log_diagnosis() {
    let model = DiagnosisModel::builtin();
    let dir = tempfile::tempdir().expect("tempdir");
    let log = log();
    let name = |p: &std::path::Path| p.display().to_string();

    // Declares its rate: streamed.
    let path = dir.path().join("declared.mcap");
    motordiag_log::write_log_file(&path, &log, &Default::default()).expect("write");
    let streamed = diagnose_file(&path, &model).expect("streamed");
    let whole = crate::whole(&model, &log, &name(&path));
    assert_eq!(streamed.verdict.windows, 3);
    assert_eq!(json(&streamed), json(&whole));

    // Rate only measurable from the timestamps: read whole, same verdict.
    let path = dir.path().join("undeclared.mcap");
    raw_mcap(&path, &log, false);
    let fallback = diagnose_file(&path, &model).expect("read whole");
    let whole = crate::whole(&model, &log, &name(&path));
    assert_eq!(json(&fallback), json(&whole));

    // NaN deep in a log that declares its rate: the reader's finding (with the sample
    // index in the log) is reported, not the feature thread's consequence of it.
    let mut nan = log.clone();
    nan.ib[20_000] = f64::NAN;
    let path = dir.path().join("nan.mcap");
    raw_mcap(&path, &nan, true);
    let err = crate::chain(&diagnose_file(&path, &model).unwrap_err());
    assert!(err.contains("sample 20000 of phase b"), "{err}");

    // Shorter than a window: cannot tell, with its length.
    let short = CurrentLog {
        ia: log.ia[..5000].to_vec(),
        ib: log.ib[..5000].to_vec(),
        ic: log.ic[..5000].to_vec(),
        ..log
    };
    let path = dir.path().join("short.mcap");
    motordiag_log::write_log_file(&path, &short, &Default::default()).expect("write");
    let v = diagnose_file(&path, &model).expect("short");
    assert!(matches!(v.verdict.verdict, Verdict::CannotTell { .. }));
    assert!(
        v.verdict.sentence.contains("0.50 s long"),
        "{}",
        v.verdict.sentence
    );
}

#[test]
fn the_head_of_a_log_is_its_first_samples_with_the_whole_files_findings() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut log = log();
    log.metadata = vec![motordiag_log::MetadataRecord {
        name: "condition".into(),
        entries: [("label".to_string(), "healthy".to_string())].into(),
    }];
    let cut = |read: &motordiag_log::ReadOutcome, n: usize| {
        let mut r = read.clone();
        for p in [&mut r.log.ia, &mut r.log.ib, &mut r.log.ic] {
            p.truncate(n);
        }
        r.time_ns.truncate(n);
        r
    };
    for declared in [true, false] {
        let path = dir.path().join(format!("head-{declared}.mcap"));
        if declared {
            motordiag_log::write_log_file(&path, &log, &Default::default()).expect("write");
        } else {
            raw_mcap(&path, &log, false);
        }
        let whole = motordiag_diagnose::read_log(&path).expect("whole");
        // The head length is asked for at the log's rate.
        let head = motordiag_experiment::read_head(&path, |fs| {
            assert_eq!(fs, 10_000.0);
            Ok(12_345)
        })
        .expect("head");
        assert_eq!(head.total_samples, 35_000, "declared: {declared}");
        assert_eq!(head.read.log.len(), 12_345);
        assert_eq!(head.read, cut(&whole, 12_345), "declared: {declared}");
        if declared {
            assert_eq!(head.read.log.metadata, log.metadata);
        }
        // A head longer than the log is the whole log.
        let all = motordiag_experiment::read_head(&path, |_| Ok(1 << 20)).expect("all");
        assert_eq!(all.read, whole);
    }
    // A NaN past the head still refuses the log, as the whole read does.
    let mut nan = log.clone();
    nan.ic[30_000] = f64::NAN;
    let path = dir.path().join("nan-late.mcap");
    raw_mcap(&path, &nan, true);
    let err = motordiag_experiment::read_head(&path, |_| Ok(100)).unwrap_err();
    assert!(crate::chain(&err).contains("NaN"), "{}", crate::chain(&err));
}
