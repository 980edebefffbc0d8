//! One log streamed through the diagnosis: the same verdict as the whole log, the reader's
//! finding first.

use motordiag_diagnose::{DiagnosisModel, Verdict};
use motordiag_experiment::{diagnose_file, diagnose_log, FileVerdict};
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
    let streamed = diagnose_file(&model, &path).expect("streamed");
    let whole = diagnose_log(&model, &log, &name(&path)).expect("whole");
    assert_eq!(streamed.verdict.windows, 3);
    assert_eq!(json(&streamed), json(&whole));

    // Rate only measurable from the timestamps: read whole, same verdict.
    let path = dir.path().join("undeclared.mcap");
    raw_mcap(&path, &log, false);
    let fallback = diagnose_file(&model, &path).expect("read whole");
    let whole = diagnose_log(&model, &log, &name(&path)).expect("whole");
    assert_eq!(json(&fallback), json(&whole));

    // NaN deep in a log that declares its rate: the reader's finding (with the sample
    // index in the log) is reported, not the feature thread's consequence of it.
    let mut nan = log.clone();
    nan.ib[20_000] = f64::NAN;
    let path = dir.path().join("nan.mcap");
    raw_mcap(&path, &nan, true);
    let err = crate::chain(&diagnose_file(&model, &path).unwrap_err());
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
    let v = diagnose_file(&model, &path).expect("short");
    assert!(matches!(v.verdict.verdict, Verdict::CannotTell { .. }));
    assert!(
        v.verdict.sentence.contains("0.50 s long"),
        "{}",
        v.verdict.sentence
    );
}
