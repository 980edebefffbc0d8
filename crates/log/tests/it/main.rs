//! Integration tests of motordiag-log: round trips, bad input, interoperability with the
//! official Python reader, and the MCAP conformance files.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use motordiag_log::{
    inspect, read_currents, read_currents_seekable, stream_currents, write_log, write_log_file,
    Compression, CurrentLog, CurrentWriter, FieldNames, Layout, LogError, MetadataRecord, Phase,
    ReadConfig, Warning, WriterConfig,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod conformance;
mod csv;
mod footer;
#[cfg(unix)]
mod output;

fn noisy_log(n: usize, fs: f64, seed: u64) -> CurrentLog {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut phase = || -> Vec<f64> { (0..n).map(|_| rng.random_range(-20.0..20.0)).collect() };
    let (ia, ib, mut ic) = (phase(), phase(), phase());
    // Values that break careless encoders: signed zero, subnormal, extremes, many digits.
    let special = [
        -0.0,
        f64::MIN_POSITIVE / 4.0,
        1e300,
        -1e-300,
        0.1 + 0.2,
        f64::MAX,
    ];
    for (x, s) in ic.iter_mut().zip(special) {
        *x = s;
    }
    let mut motor = MetadataRecord {
        name: "motor".into(),
        ..Default::default()
    };
    motor.entries.insert("rs_ohm".into(), "2.3".into());
    motor
        .entries
        .insert("note".into(), "μ = 0.5 %, \"quoted\"\n".into());
    let mut condition = MetadataRecord {
        name: "condition".into(),
        ..Default::default()
    };
    condition.entries.insert("supply_hz".into(), "50".into());
    condition.entries.insert("seed".into(), seed.to_string());
    CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 1_700_000_000_000_000_000,
        ia,
        ib,
        ic,
        metadata: vec![motor, condition],
    }
}

fn write_mem(log: &CurrentLog, config: &WriterConfig) -> Vec<u8> {
    write_log(Cursor::new(Vec::new()), log, config)
        .expect("write")
        .0
        .into_inner()
}

fn read_mem(bytes: &[u8], config: &ReadConfig) -> Result<motordiag_log::ReadOutcome, LogError> {
    read_currents(Cursor::new(bytes), &config.check().expect("config"))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn layout_config(layout: Layout) -> WriterConfig {
    WriterConfig {
        layout,
        block_len: 333, // does not divide the sample count: a short last block
        ..Default::default()
    }
}

#[test]
fn every_layout_round_trips_bit_identically_with_metadata() {
    // 3333.3 Hz: times are rounded to ns, the rate must still come back exactly.
    let log = noisy_log(2500, 3333.3, 7);
    for layout in [Layout::Cdr, Layout::Json, Layout::Block] {
        let bytes = write_mem(&log, &layout_config(layout));
        let back = read_mem(&bytes, &ReadConfig::default()).expect("read");
        assert_eq!(back.layout, layout);
        assert_eq!(bits(&back.log.ia), bits(&log.ia), "{layout}");
        assert_eq!(bits(&back.log.ib), bits(&log.ib), "{layout}");
        assert_eq!(bits(&back.log.ic), bits(&log.ic), "{layout}");
        assert_eq!(
            back.log.sample_rate_hz.to_bits(),
            log.sample_rate_hz.to_bits()
        );
        assert_eq!(back.log.start_time_ns, log.start_time_ns);
        assert_eq!(back.log.metadata, log.metadata);
        assert!(back.warnings.is_empty(), "{layout}: {:?}", back.warnings);
        // Times from the index, independently: t_i = t0 + round(i·1e9/fs).
        for i in [0usize, 1, 332, 333, 334, 2499] {
            let expect = log.start_time_ns + (i as f64 * 1e9 / 3333.3).round() as u64;
            assert_eq!(back.time_ns[i], expect, "{layout} sample {i}");
        }
        let expected_messages = if layout == Layout::Block { 8 } else { 2500 };
        assert_eq!(back.message_count, expected_messages);
    }
}

#[test]
fn streaming_writer_in_uneven_batches_matches_the_whole_log() {
    let log = noisy_log(1000, 10_000.0, 3);
    for layout in [Layout::Cdr, Layout::Block] {
        let config = layout_config(layout);
        let mut w =
            CurrentWriter::new(Cursor::new(Vec::new()), &config, 10_000.0, 5).expect("writer");
        let mut start = 0;
        for len in [1usize, 7, 300, 0, 692] {
            let r = start..start + len;
            w.push(&log.ia[r.clone()], &log.ib[r.clone()], &log.ic[r])
                .expect("push");
            start += len;
        }
        let (cursor, stats) = w.finish().expect("finish");
        assert_eq!(stats.samples, 1000);
        let back = read_mem(&cursor.into_inner(), &ReadConfig::default()).expect("read");
        assert_eq!(bits(&back.log.ia), bits(&log.ia));
        assert_eq!(back.log.start_time_ns, 5);
        assert_eq!(back.time_ns[999], 5 + 999 * 100_000);
    }
}

#[test]
fn custom_topic_and_field_names_round_trip_and_are_auto_detected() {
    let log = noisy_log(50, 1000.0, 1);
    let fields = FieldNames {
        ia: "current_a".into(),
        ib: "current_b".into(),
        ic: "current_c".into(),
    };
    for layout in [Layout::Cdr, Layout::Json] {
        let config = WriterConfig {
            topic: "/rig/phase_currents".into(),
            fields: fields.clone(),
            layout,
            ..Default::default()
        };
        let bytes = write_mem(&log, &config);
        // Default names do not match: no current channel, and the message says why.
        let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
        assert!(matches!(err, LogError::NoCurrentChannel { .. }), "{err}");
        assert!(err.to_string().contains("/rig/phase_currents"), "{err}");
        let read = ReadConfig {
            fields: fields.clone(),
            ..Default::default()
        };
        let back = read_mem(&bytes, &read).expect("read");
        assert_eq!(back.topic, "/rig/phase_currents");
        assert_eq!(bits(&back.log.ib), bits(&log.ib));
    }
}

/// A raw MCAP writer for files our writer would refuse to produce.
fn raw_file(
    schema: Option<(&str, &str, &str)>,
    message_encoding: &str,
    channel_meta: &[(&str, &str)],
    messages: &[(u64, Vec<u8>)],
) -> Vec<u8> {
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).expect("writer");
    let schema_id = match schema {
        Some((name, enc, text)) => w.add_schema(name, enc, text.as_bytes()).expect("schema"),
        None => 0,
    };
    let meta: BTreeMap<String, String> = channel_meta
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let ch = w
        .add_channel(schema_id, "/motor/currents", message_encoding, &meta)
        .expect("channel");
    for (i, (t, data)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: i as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&header, data).expect("message");
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

const CDR_SCHEMA: (&str, &str, &str) = (
    "motordiag_msgs/msg/PhaseCurrents",
    "ros2msg",
    "float64 ia\nfloat64 ib\nfloat64 ic\n",
);

fn cdr(a: f64, b: f64, c: f64) -> Vec<u8> {
    let mut v = vec![0, 1, 0, 0];
    for x in [a, b, c] {
        v.extend_from_slice(&x.to_le_bytes());
    }
    v
}

fn uniform(n: u64, period: u64) -> Vec<(u64, Vec<u8>)> {
    (0..n)
        .map(|i| (1000 + i * period, cdr(i as f64, -(i as f64), 0.5)))
        .collect()
}

#[test]
fn rate_is_inferred_from_timestamps_without_metadata() {
    // 3 kHz rounded to ns: spacings alternate 333333/333334 ns.
    let msgs: Vec<_> = (0..3000u64)
        .map(|i| ((i as f64 * 1e9 / 3000.0).round() as u64, cdr(1.0, 2.0, 3.0)))
        .collect();
    let bytes = raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs);
    let back = read_mem(&bytes, &ReadConfig::default()).expect("read");
    let rel = (back.log.sample_rate_hz - 3000.0).abs() / 3000.0;
    assert!(rel < 1e-9, "{}", back.log.sample_rate_hz);
    assert_eq!(
        back.timing.period_source,
        Some(motordiag_log::PeriodSource::MedianSpacing)
    );
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
}

#[test]
fn jitter_is_a_warning_with_figures_and_samples_are_kept() {
    // Period 100 µs; every 10th sample 5 µs late (5 % of the period).
    let msgs: Vec<_> = (0..1000u64)
        .map(|i| {
            let late = if i % 10 == 5 { 5_000 } else { 0 };
            (i * 100_000 + late, cdr(i as f64, 0.0, 0.0))
        })
        .collect();
    let bytes = raw_file(
        Some(CDR_SCHEMA),
        "cdr",
        &[("sample_rate_hz", "10000")],
        &msgs,
    );
    let back = read_mem(&bytes, &ReadConfig::default()).expect("read");
    assert_eq!(back.log.len(), 1000);
    assert_eq!(back.time_ns[5], 505_000);
    // Each late sample makes two spacings off by 5 µs: 100 of them (minus none at the end).
    match back.warnings.as_slice() {
        [Warning::Jitter {
            count,
            max_jitter_ns,
            ..
        }] => {
            assert_eq!(*count, 200);
            assert_eq!(*max_jitter_ns, 5_000.0);
        }
        other => panic!("expected one jitter warning, got {other:?}"),
    }
}

#[test]
fn gap_is_an_error_with_position_unless_allowed() {
    let mut msgs = uniform(100, 100_000);
    msgs.drain(40..43); // three samples missing after sample 39
    let bytes = raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs);
    let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
    match &err {
        LogError::Gap {
            index,
            gap_ns,
            count,
            ..
        } => {
            assert_eq!((*index, *gap_ns, *count), (39, 400_000, 1));
        }
        other => panic!("expected a gap, got {other}"),
    }
    assert!(err.to_string().contains("after sample 39"), "{err}");
    let allow = ReadConfig {
        allow_gaps: true,
        ..Default::default()
    };
    let back = read_mem(&bytes, &allow).expect("gaps allowed");
    assert_eq!(back.log.len(), 97, "nothing filled in");
    assert!(matches!(back.warnings[0], Warning::Gaps { count: 1, .. }));
    // With a gap, the rate comes from the median spacing.
    assert_eq!(back.log.sample_rate_hz, 10_000.0);
}

#[test]
fn backwards_and_duplicate_times_are_errors() {
    let mut msgs = uniform(50, 1000);
    msgs[20].0 = msgs[19].0 - 10;
    let err = read_mem(
        &raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, LogError::BackwardsTime { index: 20, .. }),
        "{err}"
    );
    let mut msgs = uniform(50, 1000);
    msgs[31].0 = msgs[30].0;
    let err = read_mem(
        &raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, LogError::DuplicateTime { index: 31, .. }),
        "{err}"
    );
    // The writer refuses to produce such files in the first place.
    let mut w = CurrentWriter::new(Cursor::new(Vec::new()), &WriterConfig::default(), 1e3, 0)
        .expect("writer");
    let e = w
        .push_timed(&[5, 4], &[0.0; 2], &[0.0; 2], &[0.0; 2])
        .unwrap_err();
    assert!(matches!(e, LogError::BackwardsTime { index: 1, .. }), "{e}");
}

#[test]
fn nan_is_reported_with_phase_and_index() {
    let mut msgs = uniform(30, 1000);
    msgs[12].1 = cdr(0.0, f64::NAN, 1.0);
    let err = read_mem(
        &raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            LogError::NonFinite {
                phase: Phase::B,
                index: 12,
                count: 1,
                ..
            }
        ),
        "{err}"
    );
    // JSON null reads as NaN and is reported the same way.
    let json_schema = (
        "x",
        "jsonschema",
        r#"{"type":"object","properties":{"ia":{},"ib":{},"ic":{}}}"#,
    );
    let msgs = vec![
        (1, br#"{"ia":1,"ib":2,"ic":3}"#.to_vec()),
        (2, br#"{"ia":1,"ib":2,"ic":null}"#.to_vec()),
    ];
    let err = read_mem(
        &raw_file(Some(json_schema), "json", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            LogError::NonFinite {
                phase: Phase::C,
                index: 1,
                ..
            }
        ),
        "{err}"
    );
    // And the writer refuses NaN.
    let mut log = noisy_log(10, 1e3, 1);
    log.ia[4] = f64::INFINITY;
    let e = write_log(Cursor::new(Vec::new()), &log, &WriterConfig::default()).unwrap_err();
    assert!(
        matches!(
            e,
            LogError::NonFinite {
                phase: Phase::A,
                index: 4,
                ..
            }
        ),
        "{e}"
    );
}

const BLOCK_SCHEMA: (&str, &str, &str) = (
    "motordiag_msgs/msg/PhaseCurrentBlock",
    "ros2msg",
    "float64 sample_rate_hz\nfloat64[] ia\nfloat64[] ib\nfloat64[] ic\n",
);

/// A block-layout message: CDR header, rate, then three float64 sequences.
fn cdr_block(rate: f64, phases: [&[f64]; 3]) -> Vec<u8> {
    let mut m = vec![0, 1, 0, 0];
    m.extend_from_slice(&rate.to_le_bytes());
    for p in phases {
        m.extend_from_slice(&(p.len() as u32).to_le_bytes());
        m.extend_from_slice(&[0; 4]); // align the float64 elements to 8
        for x in p {
            m.extend_from_slice(&x.to_le_bytes());
        }
    }
    m
}

#[test]
fn block_layout_findings_carry_sample_indices() {
    let schema = BLOCK_SCHEMA;
    let ones = [1.0; 5];
    let mut with_nan = [2.0; 5];
    with_nan[2] = f64::NAN;
    // Two 5-sample blocks at 1 kHz; the second carries NaN in phase b at its sample 2.
    let msgs = vec![
        (0, cdr_block(1000.0, [&ones, &ones, &ones])),
        (5_000_000, cdr_block(1000.0, [&ones, &with_nan, &ones])),
    ];
    let err = read_mem(
        &raw_file(Some(schema), "cdr", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            LogError::NonFinite {
                phase: Phase::B,
                index: 7,
                count: 1,
                ..
            }
        ),
        "{err}"
    );
    // A second block 3 ms late: a gap between samples 4 and 5.
    let msgs = vec![
        (0, cdr_block(1000.0, [&ones, &ones, &ones])),
        (8_000_000, cdr_block(1000.0, [&ones, &ones, &ones])),
    ];
    let bytes = raw_file(Some(schema), "cdr", &[], &msgs);
    let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
    assert!(
        matches!(
            err,
            LogError::Gap {
                index: 4,
                gap_ns: 4_000_000,
                count: 1,
                ..
            }
        ),
        "{err}"
    );
    let lenient = ReadConfig {
        allow_gaps: true,
        ..Default::default()
    };
    let out = read_mem(&bytes, &lenient).expect("gaps allowed");
    assert_eq!(out.time_ns[5], 8_000_000);
    assert_eq!(out.time_ns[9], 12_000_000);
    assert_eq!(out.log.sample_rate_hz, 1000.0);
}

#[test]
fn missing_phase_and_wrong_schema_are_named() {
    let two = ("m", "ros2msg", "float64 ia\nfloat64 ib\n");
    let bytes = raw_file(Some(two), "cdr", &[], &[(1, cdr(0.0, 0.0, 0.0))]);
    let topic = ReadConfig {
        topic: Some("/motor/currents".into()),
        ..Default::default()
    };
    let err = read_mem(&bytes, &topic).unwrap_err();
    assert!(matches!(err, LogError::WrongSchema { .. }), "{err}");
    assert!(err.to_string().contains("no field `ic`"), "{err}");
    let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
    assert!(matches!(err, LogError::NoCurrentChannel { .. }), "{err}");

    // A phase missing from one JSON message.
    let json = (
        "x",
        "jsonschema",
        r#"{"type":"object","properties":{"ia":{"type":"number"},"ib":{"type":"number"},"ic":{"type":"number"}}}"#,
    );
    let msgs = vec![
        (1, br#"{"ia":1,"ib":2,"ic":3}"#.to_vec()),
        (2, br#"{"ia":1,"ib":2}"#.to_vec()),
    ];
    let err = read_mem(
        &raw_file(Some(json), "json", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, LogError::BadMessage { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("`ic` is missing"), "{err}");

    // Text in a numeric JSON field.
    let msgs = vec![(1, br#"{"ia":"1.0","ib":2,"ic":3}"#.to_vec())];
    let err = read_mem(
        &raw_file(Some(json), "json", &[], &msgs),
        &ReadConfig::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("not a number"), "{err}");

    // A string-typed field in the schema.
    let s = ("m", "ros2msg", "float64 ia\nfloat64 ib\nstring ic\n");
    let err = read_mem(&raw_file(Some(s), "cdr", &[], &[]), &topic).unwrap_err();
    assert!(err.to_string().contains("float64/float32"), "{err}");

    // A protobuf channel.
    let p = ("m", "protobuf", "");
    let err = read_mem(&raw_file(Some(p), "protobuf", &[], &[]), &topic).unwrap_err();
    assert!(err.to_string().contains("protobuf"), "{err}");

    // A short CDR message.
    let msgs = vec![(1, vec![0, 1, 0, 0, 1, 2, 3])];
    let err = read_mem(&raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs), &topic).unwrap_err();
    assert!(
        matches!(err, LogError::BadMessage { index: 0, .. }),
        "{err}"
    );
}

#[test]
fn file_without_the_topic_lists_what_is_there() {
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).expect("writer");
    let s = w.add_schema("t", "jsonschema", b"{}").expect("schema");
    w.add_channel(s, "/imu", "json", &BTreeMap::new())
        .expect("channel");
    w.finish().expect("finish");
    let bytes = w.into_inner().into_inner();
    let topic = ReadConfig {
        topic: Some("/motor/currents".into()),
        ..Default::default()
    };
    let err = read_mem(&bytes, &topic).unwrap_err();
    assert!(matches!(err, LogError::TopicNotFound { .. }), "{err}");
    assert!(err.to_string().contains("/imu"), "{err}");
    // Inspect still describes it.
    let info = inspect(
        Cursor::new(&bytes),
        &ReadConfig::default().check().expect("config"),
    )
    .expect("inspect");
    assert_eq!(info.channels.len(), 1);
    assert!(info.currents.is_none());
    assert!(info.problems[0].contains("no three-phase current channel"));
}

#[test]
fn empty_random_and_truncated_inputs_give_clear_errors() {
    let err = read_mem(&[], &ReadConfig::default()).unwrap_err();
    assert!(matches!(err, LogError::EmptyFile), "{err}");
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for len in [1usize, 7, 8, 100, 5000] {
        let junk: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        let err = read_mem(&junk, &ReadConfig::default()).unwrap_err();
        assert!(matches!(err, LogError::NotMcap), "{len}: {err}");
    }
    let good = write_mem(&noisy_log(3000, 1e4, 2), &WriterConfig::default());
    for cut in (9..good.len()).step_by(good.len() / 97) {
        let err = read_mem(&good[..cut], &ReadConfig::default()).unwrap_err();
        assert!(matches!(err, LogError::Truncated), "cut {cut}: {err}");
        assert!(
            inspect(
                Cursor::new(&good[..cut]),
                &ReadConfig::default().check().expect("c")
            )
            .is_err(),
            "cut {cut}"
        );
    }
    // A flipped byte inside a chunk: a CRC or decoding error, never a panic.
    let mut bad = good.clone();
    let mid = bad.len() / 3;
    bad[mid] ^= 0x55;
    assert!(read_mem(&bad, &ReadConfig::default()).is_err());
}

#[test]
fn lz4_chunks_give_an_unsupported_compression_error() {
    // Magic, Header record, then a Chunk record claiming lz4 compression.
    let mut f = b"\x89MCAP0\r\n".to_vec();
    let mut header = Vec::new();
    for s in ["", "hand-made"] {
        header.extend_from_slice(&(s.len() as u32).to_le_bytes());
        header.extend_from_slice(s.as_bytes());
    }
    f.push(0x01);
    f.extend_from_slice(&(header.len() as u64).to_le_bytes());
    f.extend_from_slice(&header);
    let payload = [1u8, 2, 3, 4];
    let mut chunk = Vec::new();
    chunk.extend_from_slice(&0u64.to_le_bytes()); // start time
    chunk.extend_from_slice(&0u64.to_le_bytes()); // end time
    chunk.extend_from_slice(&100u64.to_le_bytes()); // uncompressed size
    chunk.extend_from_slice(&0u32.to_le_bytes()); // crc
    chunk.extend_from_slice(&3u32.to_le_bytes());
    chunk.extend_from_slice(b"lz4");
    chunk.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    chunk.extend_from_slice(&payload);
    f.push(0x06);
    f.extend_from_slice(&(chunk.len() as u64).to_le_bytes());
    f.extend_from_slice(&chunk);
    let err = read_mem(&f, &ReadConfig::default()).unwrap_err();
    assert!(
        matches!(&err, LogError::UnsupportedCompression { compression } if compression == "lz4"),
        "{err}"
    );
}

#[test]
fn inspect_reports_our_file() {
    let log = noisy_log(2000, 10_000.0, 5);
    let bytes = write_mem(&log, &WriterConfig::default());
    let info = inspect(
        Cursor::new(&bytes),
        &ReadConfig::default().check().expect("c"),
    )
    .expect("inspect");
    assert_eq!(info.file_size_bytes, bytes.len() as u64);
    assert!(info.has_summary);
    assert!(info.chunk_count >= 1);
    assert_eq!(info.compressions, ["zstd"]);
    assert_eq!(info.message_count, 2000);
    assert_eq!(info.metadata, log.metadata);
    assert_eq!(info.schemas[0].encoding, "ros2msg");
    assert_eq!(info.channels[0].message_encoding, "cdr");
    assert_eq!(
        info.channels[0]
            .metadata
            .get("sample_rate_hz")
            .map(String::as_str),
        Some("10000")
    );
    let c = info.currents.expect("currents");
    assert_eq!(c.sample_count, 2000);
    assert_eq!(c.sample_rate_hz, Some(10_000.0));
    assert_eq!(c.duration_s, Some(0.2));
    assert!(info.problems.is_empty(), "{:?}", info.problems);
    // It serialises (the CLI's --json).
    let json = serde_json::to_string(&c).expect("json");
    assert!(json.contains("\"layout\":\"cdr\""), "{json}");
}

#[test]
fn the_cdr_message_is_the_documented_28_bytes() {
    // Independent of our decoder: parse the file with the mcap crate's own reader.
    let mut log = noisy_log(3, 1e3, 9);
    log.ia = vec![1.0, 2.0, 3.0];
    let bytes = write_mem(&log, &WriterConfig::default());
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)
        .expect("stream")
        .collect::<Result<_, _>>()
        .expect("messages");
    assert_eq!(messages.len(), 3);
    let m = &messages[1];
    assert_eq!(m.data.len(), 28);
    assert_eq!(&m.data[..4], &[0, 1, 0, 0]);
    assert_eq!(f64::from_le_bytes(m.data[4..12].try_into().unwrap()), 2.0);
    assert_eq!(m.log_time, m.publish_time);
    assert_eq!(m.log_time - log.start_time_ns, 1_000_000);
    let schema = m.channel.schema.as_ref().expect("schema");
    assert_eq!(schema.encoding, "ros2msg");
    assert_eq!(schema.name, "motordiag_msgs/msg/PhaseCurrents");
    assert!(String::from_utf8_lossy(&schema.data).contains("float64 ia\nfloat64 ib\nfloat64 ic"));
}

#[test]
fn atomic_file_leaves_nothing_on_error_and_replaces_on_success() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out.mcap");
    let mut bad = noisy_log(100, 1e3, 1);
    bad.ib[50] = f64::NAN;
    assert!(write_log_file(&out, &bad, &WriterConfig::default()).is_err());
    assert_eq!(std::fs::read_dir(dir.path()).expect("ls").count(), 0);
    let good = noisy_log(100, 1e3, 1);
    write_log_file(&out, &good, &WriterConfig::default()).expect("write");
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("ls")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, ["out.mcap"]);
    let back = motordiag_log::read_currents_file(&out, &ReadConfig::default().check().expect("c"))
        .expect("read");
    assert_eq!(back.log.len(), 100);
    // An ordinary output file, not a private temporary one: readable by the group and others
    // unless the umask says otherwise (the usual umask 022 keeps these bits).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&out).expect("stat").permissions().mode();
        assert_eq!(mode & 0o600, 0o600, "mode {mode:o}");
        assert_ne!(mode & 0o044, 0, "mode {mode:o}: the output stayed private");
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn conformance_files_never_panic() {
    let Some(dir) = conformance::conformance_dir() else {
        eprintln!("skipping: no MCAP conformance folder (see conformance::conformance_dir)");
        return;
    };
    let entries = std::fs::read_dir(&dir).expect("ls");
    let config = ReadConfig::default().check().expect("c");
    let mut files = 0;
    let mut lfs_pointers = 0;
    for entry in entries {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "mcap") {
            continue;
        }
        files += 1;
        let head = std::fs::read(&path).expect("read");
        if head.starts_with(b"version https://git-lfs") {
            lfs_pointers += 1;
        }
        let info = motordiag_log::inspect_file(&path, &config);
        let read = motordiag_log::read_currents_file(&path, &config);
        // None of them holds currents: reading must fail with a clear message.
        let err = read.expect_err("no currents in conformance files");
        assert!(!err.to_string().is_empty());
        if let Ok(info) = info {
            assert!(info.currents.is_none(), "{}", path.display());
        }
    }
    if lfs_pointers > 0 {
        eprintln!(
            "note: {lfs_pointers} of {files} conformance files are Git LFS pointers, not MCAP; \
             they only test the not-MCAP path (see generated_variants_never_panic)"
        );
    }
    assert!(files > 400, "only {files} files");
}

/// A home-made conformance matrix (the shared conformance files may be LFS pointers): every
/// combination of chunking, compression, summary, indexes and record kinds, written with the
/// mcap crate, goes through `inspect` and the reader.
#[test]
fn generated_variants_never_panic() {
    let config = ReadConfig::default().check().expect("c");
    let mut n = 0;
    for bits in 0u32..64 {
        let chunked = bits & 1 != 0;
        let zstd = bits & 2 != 0;
        let summary = bits & 4 != 0;
        let indexes = bits & 8 != 0;
        let extras = bits & 16 != 0;
        let currents = bits & 32 != 0;
        let opts = mcap::WriteOptions::new()
            .use_chunks(chunked)
            .compression(zstd.then_some(mcap::Compression::Zstd))
            .emit_summary_records(summary)
            .emit_summary_offsets(summary)
            .emit_statistics(summary)
            .emit_message_indexes(indexes)
            .emit_chunk_indexes(indexes)
            .emit_metadata_indexes(indexes)
            .emit_attachment_indexes(indexes);
        let mut w = opts.create(Cursor::new(Vec::new())).expect("writer");
        if extras {
            w.attach(&mcap::Attachment {
                log_time: 1,
                create_time: 2,
                name: "motor.toml".into(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(b"rs_ohm = 2.3"),
            })
            .expect("attach");
            w.write_metadata(&mcap::records::Metadata {
                name: "condition".into(),
                metadata: [("mu".to_string(), "0.01".to_string())].into(),
            })
            .expect("metadata");
            // A schemaless channel with binary messages.
            let ch = w
                .add_channel(0, "/raw", "application/octet-stream", &BTreeMap::new())
                .expect("channel");
            for i in 0..5u64 {
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: i,
                    publish_time: i,
                };
                w.write_to_known_channel(&h, &[1, 2, 3]).expect("msg");
            }
        }
        if currents {
            let s = w
                .add_schema(CDR_SCHEMA.0, CDR_SCHEMA.1, CDR_SCHEMA.2.as_bytes())
                .expect("schema");
            let ch = w
                .add_channel(s, "/motor/currents", "cdr", &BTreeMap::new())
                .expect("channel");
            for (i, (t, data)) in uniform(20, 1000).into_iter().enumerate() {
                let h = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: t,
                    publish_time: t,
                };
                w.write_to_known_channel(&h, &data).expect("msg");
            }
        }
        w.finish().expect("finish");
        let bytes = w.into_inner().into_inner();
        n += 1;
        let info = inspect(Cursor::new(&bytes), &config).expect("inspect a valid file");
        // Index records alone also make a summary section; summary records always do.
        assert!(info.has_summary || !summary, "variant {bits}");
        assert_eq!(
            info.attachments.len(),
            usize::from(extras),
            "variant {bits}"
        );
        assert_eq!(info.metadata.len(), usize::from(extras), "variant {bits}");
        let read = read_mem(&bytes, &ReadConfig::default());
        if currents {
            let back = read.expect("currents variant reads");
            assert_eq!(back.log.len(), 20);
            assert_eq!(back.log.ib[3], -3.0);
            assert_eq!(back.log.sample_rate_hz, 1e6);
        } else {
            assert!(
                matches!(read, Err(LogError::NoCurrentChannel { .. })),
                "variant {bits}"
            );
        }
    }
    assert_eq!(n, 64);
}

/// The official Python reader (`mcap` + `mcap-ros2-support`) decodes our CDR and JSON files
/// to the same samples.
#[test]
fn python_mcap_reader_decodes_our_files() {
    let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") else {
        if std::env::var_os("CI").is_some() {
            panic!("MOTORDIAG_PYTHON is not set but CI is: run .ci/run, which creates the venv");
        }
        eprintln!("skipping: set MOTORDIAG_PYTHON to a python with tests/python/requirements.txt");
        return;
    };
    let script = workspace_root().join("tests/python/read_currents.py");
    let dir = tempfile::tempdir().expect("tempdir");
    let log = noisy_log(400, 2000.0, 21);
    for layout in [Layout::Cdr, Layout::Json] {
        let path = dir.path().join(format!("{layout}.mcap"));
        write_log_file(&path, &log, &layout_config(layout)).expect("write");
        let out = std::process::Command::new(&python)
            .arg(&script)
            .arg(&path)
            .output()
            .expect("run python");
        assert!(
            out.status.success(),
            "python failed on {layout}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let parsed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let times = parsed["log_time_ns"].as_array().expect("times");
        assert_eq!(times.len(), 400);
        for (k, phase) in [("ia", &log.ia), ("ib", &log.ib), ("ic", &log.ic)] {
            // Python prints repr(float), the shortest round-trip form: exact comparison.
            let got: Vec<f64> = parsed[k]
                .as_array()
                .expect("array")
                .iter()
                .map(|v| v.as_f64().expect("number"))
                .collect();
            assert_eq!(bits(&got), bits(phase), "{layout} {k}");
        }
        let t5 = times[5].as_u64().expect("u64");
        assert_eq!(t5, log.start_time_ns + 5 * 500_000);
        assert_eq!(parsed["metadata"]["condition"]["seed"], "21");
    }
}

/// Regression (found by `fuzz/` in its first run): a Header record declaring a 4 GiB string
/// made the `mcap` crate's parser try to allocate it and abort the process.
#[test]
fn fuzz_oom_header_with_huge_string_length_is_a_clean_error() {
    let mut bytes = vec![
        137, 77, 67, 65, 80, 48, 13, 10, 1, 6, 0, 0, 0, 0, 0, 0, 0, 0,
    ];
    bytes.extend_from_slice(&[255; 34]);
    let err = read_mem(&bytes, &ReadConfig::default()).unwrap_err();
    assert!(err.to_string().contains("malformed header record"), "{err}");
}

/// Regression (found by `fuzz/` in its second run): a record inside an uncompressed chunk
/// that is longer than the chunk made the `mcap` sans-io reader panic (subtract overflow).
#[test]
fn fuzz_record_longer_than_its_chunk_is_a_clean_error() {
    let bytes: Vec<u8> = vec![
        137, 77, 67, 65, 80, 48, 13, 10, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 64, 0, 0, 0, 0, 0, 6,
        0, 0, 6, 0, 0, 0, 0, 0, 0, 137, 77, 67, 65, 48, 13, 10, 0, 0, 0, 0, 0, 0, 255, 4, 0, 0, 0,
        0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 15, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 36, 0, 0, 0, 10,
        48, 0, 0,
    ];
    assert!(read_mem(&bytes, &ReadConfig::default()).is_err());
    let config = ReadConfig::default().check().expect("c");
    assert!(inspect(Cursor::new(&bytes), &config).is_err());
}

/// Our MCAP writer, checked record by record against the `mcap` crate's readers and the spec:
/// many chunks, metadata in the data section, statistics, chunk and message indexes that
/// point at the right bytes, and the three CRCs (chunk, data section, summary).
#[test]
fn written_files_are_valid_mcap_with_indexes_and_crcs() {
    let crc = crc32fast::hash;
    let u64_at = |b: &[u8], at: usize| u64::from_le_bytes(b[at..at + 8].try_into().expect("8"));
    let log = noisy_log(3000, 10_000.0, 5);
    let expected_times: Vec<u64> = (0..3000)
        .map(|i| motordiag_log::sample_time_ns(log.start_time_ns, i, 10_000.0).expect("time"))
        .collect();
    let cases = [Layout::Cdr, Layout::Json, Layout::Block]
        .into_iter()
        .map(|l| (l, Compression::Zstd))
        .chain([
            (Layout::Cdr, Compression::None),
            (Layout::Block, Compression::None),
        ]);
    for (layout, compression) in cases {
        let config = WriterConfig {
            layout,
            chunk_size_bytes: 4096, // dozens of chunks
            block_len: 100,
            compression,
            ..Default::default()
        };
        let bytes = write_mem(&log, &config);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("read back");
        assert_eq!(back.log, log, "{layout} {compression:?}");
        let messages = if layout == Layout::Block { 30 } else { 3000 };
        let summary = mcap::Summary::read(&bytes)
            .expect("summary parses")
            .expect("summary present");
        let stats = summary.stats.as_ref().expect("statistics");
        assert_eq!(stats.message_count, messages, "{layout}");
        assert_eq!(stats.metadata_count, 2);
        assert_eq!(stats.schema_count, 1);
        assert_eq!(stats.channel_count, 1);
        assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.len() > 2, "{layout}: one chunk only");
        assert_eq!(stats.message_start_time, expected_times[0]);
        let last = if layout == Layout::Block {
            expected_times[2900]
        } else {
            expected_times[2999]
        };
        assert_eq!(stats.message_end_time, last);
        let (&id, channel) = summary.channels.iter().next().expect("channel");
        assert_eq!(channel.topic, "/motor/currents");
        assert_eq!(stats.channel_message_counts.get(&id), Some(&messages));

        // Chunk indexes point at chunks whose messages the message indexes locate.
        let mut times = Vec::new();
        for index in &summary.chunk_indexes {
            let streamed: Vec<u64> = summary
                .stream_chunk(&bytes, index)
                .expect("chunk")
                .map(|m| m.expect("message").log_time)
                .collect();
            let entries = summary.read_message_indexes(&bytes, index).expect("index");
            let entries = &entries[channel];
            let indexed: Vec<u64> = entries.iter().map(|e| e.log_time).collect();
            assert_eq!(indexed, streamed, "{layout}");
            assert_eq!(index.message_start_time, streamed[0]);
            assert_eq!(index.message_end_time, *streamed.last().expect("one"));
            let name = if compression == Compression::None {
                ""
            } else {
                "zstd"
            };
            assert_eq!(index.compression, name);
            if compression == Compression::None {
                assert_eq!(index.compressed_size, index.uncompressed_size);
            }
            // The chunk record's opcode sits at the indexed offset.
            assert_eq!(bytes[index.chunk_start_offset as usize], 0x06);
            times.extend(streamed);
        }
        let step = if layout == Layout::Block { 100 } else { 1 };
        let want: Vec<u64> = expected_times.iter().step_by(step).copied().collect();
        assert_eq!(times, want, "{layout}");

        // Linear reading with chunk CRC checks sees every message in order.
        let options = mcap::read::Options::ValidateChunkCrcs.into();
        let linear: Vec<u64> = mcap::MessageStream::new_with_options(&bytes, options)
            .expect("stream")
            .map(|m| m.expect("message, chunk CRC ok").log_time)
            .collect();
        assert_eq!(linear, want);

        // Metadata indexes point at the Metadata records.
        assert_eq!(summary.metadata_indexes.len(), 2);
        for m in &summary.metadata_indexes {
            let at = m.offset as usize;
            assert_eq!(bytes[at], 0x0c);
            assert_eq!(u64_at(&bytes, at + 1) + 9, m.length);
        }

        // Footer (last 8 bytes are the magic): summary start, summary offset start, CRC of
        // the summary section through the footer's summary_offset_start field.
        let footer = bytes.len() - 8 - 29;
        assert_eq!(bytes[footer], 0x02);
        assert_eq!(u64_at(&bytes, footer + 1), 20);
        let summary_start = u64_at(&bytes, footer + 9) as usize;
        let summary_crc =
            u32::from_le_bytes(bytes[footer + 25..footer + 29].try_into().expect("4"));
        assert_eq!(summary_crc, crc(&bytes[summary_start..footer + 25]));
        // Data End sits just before the summary, with the CRC of everything before it.
        let data_end = summary_start - 13;
        assert_eq!(bytes[data_end], 0x0f);
        let data_crc =
            u32::from_le_bytes(bytes[data_end + 9..data_end + 13].try_into().expect("4"));
        assert_eq!(data_crc, crc(&bytes[..data_end]));
    }
}

/// A hand-built MCAP file whose records (all but messages and the footer) carry trailing
/// bytes after their known fields, as the spec allows for fields added by later versions
/// (the `pad` variants of the MCAP conformance suite): chunked (uncompressed or zstd) or
/// not, with metadata and an attachment.
fn padded_file(chunk: Option<&str>) -> Vec<u8> {
    const PAD: &[u8] = b"\x07future";
    fn rec(out: &mut Vec<u8>, op: u8, body: &[u8], pad: bool) {
        out.push(op);
        let extra = if pad { PAD.len() } else { 0 };
        out.extend_from_slice(&((body.len() + extra) as u64).to_le_bytes());
        out.extend_from_slice(body);
        if pad {
            out.extend_from_slice(PAD);
        }
    }
    fn str32(b: &mut Vec<u8>, s: &[u8]) {
        b.extend_from_slice(&(s.len() as u32).to_le_bytes());
        b.extend_from_slice(s);
    }
    let mut f = mcap::MAGIC.to_vec();
    let mut b = Vec::new();
    str32(&mut b, b"");
    str32(&mut b, b"pad-test");
    rec(&mut f, 0x01, &b, true); // Header
    b.clear();
    b.extend_from_slice(&1u16.to_le_bytes());
    str32(&mut b, CDR_SCHEMA.0.as_bytes());
    str32(&mut b, CDR_SCHEMA.1.as_bytes());
    str32(&mut b, CDR_SCHEMA.2.as_bytes());
    rec(&mut f, 0x03, &b, true); // Schema
    b.clear();
    b.extend_from_slice(&1u16.to_le_bytes()); // channel id
    b.extend_from_slice(&1u16.to_le_bytes()); // schema id
    str32(&mut b, b"/motor/currents");
    str32(&mut b, b"cdr");
    b.extend_from_slice(&0u32.to_le_bytes()); // empty metadata map
    rec(&mut f, 0x04, &b, true); // Channel
    let mut messages = Vec::new();
    let mut index = Vec::new();
    for (i, (t, data)) in uniform(20, 1000).into_iter().enumerate() {
        index.extend_from_slice(&t.to_le_bytes());
        index.extend_from_slice(&(messages.len() as u64).to_le_bytes());
        let mut m = 1u16.to_le_bytes().to_vec();
        m.extend_from_slice(&(i as u32).to_le_bytes());
        m.extend_from_slice(&t.to_le_bytes());
        m.extend_from_slice(&t.to_le_bytes());
        m.extend_from_slice(&data);
        rec(&mut messages, 0x05, &m, false);
    }
    match chunk {
        None => f.extend_from_slice(&messages),
        Some(compression) => {
            let stored = match compression {
                "zstd" => zstd::bulk::compress(&messages, 3).expect("zstd"),
                _ => messages.clone(),
            };
            b.clear();
            b.extend_from_slice(&1000u64.to_le_bytes());
            b.extend_from_slice(&20_000u64.to_le_bytes());
            b.extend_from_slice(&(messages.len() as u64).to_le_bytes());
            b.extend_from_slice(&crc32fast::hash(&messages).to_le_bytes());
            str32(&mut b, compression.as_bytes());
            b.extend_from_slice(&(stored.len() as u64).to_le_bytes());
            b.extend_from_slice(&stored);
            rec(&mut f, 0x06, &b, true); // Chunk
            b.clear();
            b.extend_from_slice(&1u16.to_le_bytes());
            b.extend_from_slice(&(index.len() as u32).to_le_bytes());
            b.extend_from_slice(&index);
            rec(&mut f, 0x07, &b, true); // Message Index
        }
    }
    b.clear();
    str32(&mut b, b"condition");
    let mut map = Vec::new();
    str32(&mut map, b"label");
    str32(&mut map, b"healthy");
    b.extend_from_slice(&(map.len() as u32).to_le_bytes());
    b.extend_from_slice(&map);
    rec(&mut f, 0x0c, &b, true); // Metadata
    b.clear();
    b.extend_from_slice(&5u64.to_le_bytes()); // log time
    b.extend_from_slice(&6u64.to_le_bytes()); // create time
    str32(&mut b, b"notes.txt");
    str32(&mut b, b"text/plain");
    b.extend_from_slice(&3u64.to_le_bytes());
    b.extend_from_slice(b"abc");
    b.extend_from_slice(&crc32fast::hash(b"abc").to_le_bytes());
    rec(&mut f, 0x09, &b, true); // Attachment
    rec(&mut f, 0x0f, &0u32.to_le_bytes(), true); // Data End (no CRC)
    rec(&mut f, 0x02, &[0; 20], false); // Footer: no summary
    f.extend_from_slice(mcap::MAGIC);
    f
}

#[test]
fn records_with_trailing_fields_are_read_like_plain_ones() {
    let config = ReadConfig::default().check().expect("config");
    for chunk in [None, Some(""), Some("zstd")] {
        let bytes = padded_file(chunk);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("padded file reads");
        assert_eq!(back.log.len(), 20, "{chunk:?}");
        assert_eq!(back.log.ib[3], -3.0);
        assert_eq!(back.log.sample_rate_hz, 1e6);
        assert_eq!(back.log.metadata[0].entries["label"], "healthy");
        let sized = read_currents_seekable(Cursor::new(bytes.as_slice()), &config).expect("ok");
        assert_eq!(sized, back);
        let info = inspect(Cursor::new(&bytes), &config).expect("inspect");
        assert_eq!(info.attachments.len(), 1, "{chunk:?}");
        assert_eq!(info.attachments[0].name, "notes.txt");
        assert!(info.problems.is_empty(), "{chunk:?}: {:?}", info.problems);
        // The official reader agrees that the file is valid, when it is at hand.
        if let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") {
            let dir = tempfile::tempdir().expect("tempdir");
            let path = dir.path().join("padded.mcap");
            std::fs::write(&path, &bytes).expect("write");
            let script = "import sys\nfrom mcap.reader import NonSeekingReader\n\
                with open(sys.argv[1], 'rb') as f:\n    \
                n = sum(1 for _ in NonSeekingReader(f, validate_crcs=True).iter_messages())\n\
                print(n)\n";
            let out = std::process::Command::new(&python)
                .arg("-c")
                .arg(script)
                .arg(&path)
                .output()
                .expect("python");
            assert_eq!(
                String::from_utf8_lossy(&out.stdout).trim(),
                "20",
                "{chunk:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// The official Python reader, both ways: the linear reader with chunk and data-section CRC
/// checks, and the indexed reader through the summary, on a many-chunk file.
#[test]
fn python_mcap_reader_validates_crcs_and_indexes_of_many_chunks() {
    let Some(python) = std::env::var_os("MOTORDIAG_PYTHON") else {
        if std::env::var_os("CI").is_some() {
            panic!("MOTORDIAG_PYTHON is not set but CI is: run .ci/run, which creates the venv");
        }
        eprintln!("skipping: set MOTORDIAG_PYTHON to a python with tests/python/requirements.txt");
        return;
    };
    let script = r#"
import sys
from mcap.reader import NonSeekingReader, SeekingReader
path, want = sys.argv[1], int(sys.argv[2])
with open(path, "rb") as f:
    linear = [m.log_time for _, _, m in NonSeekingReader(f, validate_crcs=True).iter_messages()]
with open(path, "rb") as f:
    r = SeekingReader(f, validate_crcs=True)
    s = r.get_summary()
    indexed = [m.log_time for _, _, m in r.iter_messages(start_time=linear[1])]
    backwards = [m.log_time for _, _, m in r.iter_messages(reverse=True)]
    meta = sorted(m.name for m in r.iter_metadata())
assert len(linear) == want, len(linear)
assert indexed == linear[1:], "indexed read differs"
assert backwards == linear[::-1], "reverse read differs"
assert s.statistics.message_count == want
assert len(s.chunk_indexes) == s.statistics.chunk_count > 2
assert meta == ["condition", "motor"], meta
print("ok")
"#;
    let dir = tempfile::tempdir().expect("tempdir");
    let log = noisy_log(3000, 10_000.0, 8);
    let cases = [
        (Layout::Cdr, Compression::Zstd),
        (Layout::Block, Compression::Zstd),
        (Layout::Cdr, Compression::None),
    ];
    for (layout, compression) in cases {
        let path = dir.path().join(format!("{layout}-{compression:?}.mcap"));
        let config = WriterConfig {
            layout,
            chunk_size_bytes: 4096,
            block_len: 100,
            compression,
            ..Default::default()
        };
        write_log_file(&path, &log, &config).expect("write");
        let want = if layout == Layout::Block {
            "30"
        } else {
            "3000"
        };
        let out = std::process::Command::new(&python)
            .arg("-c")
            .arg(script)
            .arg(&path)
            .arg(want)
            .output()
            .expect("run python");
        assert!(
            out.status.success() && out.stdout.starts_with(b"ok"),
            "python on {layout}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// The seekable reader sizes its buffers from the summary and otherwise reads exactly what
/// the streaming reader does, also when the summary is missing, truncated or lies.
#[test]
fn seekable_read_is_sized_by_the_summary_and_agrees_with_the_stream() {
    let log = noisy_log(5000, 10_000.0, 11);
    let config = ReadConfig::default().check().expect("config");
    for layout in [Layout::Cdr, Layout::Json, Layout::Block] {
        let bytes = write_mem(&log, &layout_config(layout));
        let streamed = read_currents(Cursor::new(bytes.as_slice()), &config).expect("read");
        let sized = read_currents_seekable(Cursor::new(bytes.as_slice()), &config).expect("read");
        assert_eq!(sized, streamed, "{layout}");
        if layout != Layout::Block {
            // Exactly the announced count: no regrowth, no slack.
            assert_eq!(sized.log.ia.capacity(), 5000, "{layout}");
            assert_eq!(sized.time_ns.capacity(), 5000, "{layout}");
        }
        // From a non-zero stream position (a file embedded in a larger buffer).
        let mut shifted = vec![0xAA; 100];
        shifted.extend_from_slice(&bytes);
        let mut input = Cursor::new(shifted.as_slice());
        input.set_position(100);
        let back = read_currents_seekable(input, &config).expect("shifted");
        assert_eq!(back, streamed, "{layout} shifted");
        assert_eq!(back.log.ia.capacity(), sized.log.ia.capacity());
    }
    // A summary whose Statistics announce 2^40 messages: the reservation is capped by the
    // file size and the samples read are the real ones.
    let bytes = write_mem(&log, &WriterConfig::default());
    let summary = mcap::Summary::read(&bytes)
        .expect("parse")
        .expect("summary");
    let stats = summary.stats.as_ref().expect("stats");
    let needle: Vec<u8> = stats.message_count.to_le_bytes().to_vec();
    let mut lying = bytes.clone();
    let at = lying
        .windows(8)
        .rposition(|w| w == needle.as_slice())
        .expect("the channel count in the statistics");
    lying[at..at + 8].copy_from_slice(&(1u64 << 40).to_le_bytes());
    let back = read_currents_seekable(Cursor::new(lying.as_slice()), &config)
        .expect("the summary is only a hint");
    assert_eq!(back.log, log);
    let capacity = back.log.ia.capacity() as u64;
    assert!(
        capacity > 5000 && capacity <= lying.len() as u64 / 16,
        "{capacity}"
    );
    // Truncated (no footer): the same error as the streaming reader.
    let cut = &bytes[..bytes.len() - 100];
    let a = read_currents(Cursor::new(cut), &config).unwrap_err();
    let b = read_currents_seekable(Cursor::new(cut), &config).unwrap_err();
    assert_eq!(a.to_string(), b.to_string());
}

/// Streams a file and gathers the batches back into one log, checking their continuity.
fn stream_mem(
    bytes: &[u8],
    config: &ReadConfig,
) -> (
    Result<motordiag_log::StreamOutcome, LogError>,
    Vec<u64>,
    [Vec<f64>; 3],
    usize,
) {
    let config = config.check().expect("config");
    let mut times = Vec::new();
    let mut phases: [Vec<f64>; 3] = Default::default();
    let mut largest = 0;
    let mut rates = Vec::new();
    let outcome = stream_currents(Cursor::new(bytes), &config, |b| {
        assert_eq!(b.first_index, times.len() as u64, "batches are consecutive");
        assert!(b.ia.len() == b.time_ns.len() && b.ib.len() == b.ic.len());
        largest = largest.max(b.time_ns.len());
        rates.push(b.declared_rate_hz);
        times.extend_from_slice(b.time_ns);
        phases[0].extend_from_slice(b.ia);
        phases[1].extend_from_slice(b.ib);
        phases[2].extend_from_slice(b.ic);
        Ok(())
    });
    // A declared rate is the one the outcome reports, from the first batch on.
    if let Ok(o) = &outcome {
        for r in rates.into_iter().flatten() {
            assert_eq!(r, o.sample_rate_hz);
        }
    }
    (outcome, times, phases, largest)
}

#[test]
fn streaming_read_hands_out_the_same_samples_in_bounded_batches() {
    let log = noisy_log(150_000, 10_000.0, 21);
    for layout in [Layout::Cdr, Layout::Json, Layout::Block] {
        let bytes = write_mem(&log, &layout_config(layout));
        let read = read_mem(&bytes, &ReadConfig::default()).expect("read");
        let (outcome, times, [ia, ib, ic], largest) = stream_mem(&bytes, &ReadConfig::default());
        let outcome = outcome.expect("stream");
        assert_eq!(times, read.time_ns, "{layout}");
        assert_eq!(
            (ia, ib, ic),
            (read.log.ia, read.log.ib, read.log.ic),
            "{layout}"
        );
        assert_eq!(outcome.samples, 150_000);
        assert_eq!(outcome.sample_rate_hz, read.log.sample_rate_hz);
        assert_eq!(outcome.start_time_ns, read.log.start_time_ns);
        assert_eq!(outcome.metadata, read.log.metadata);
        assert_eq!(outcome.timing, read.timing);
        assert_eq!(outcome.message_count, read.message_count);
        assert_eq!((outcome.topic, outcome.layout), (read.topic, read.layout));
        // Held at most 2^16 samples plus one chunk's worth (1 MiB of records).
        assert!(
            largest > 1000 && largest <= (1 << 16) + 50_000,
            "{layout}: {largest}"
        );
    }
}

#[test]
fn streaming_read_reports_what_the_reader_reports() {
    let log = noisy_log(3000, 10_000.0, 22);
    let bytes = write_mem(&log, &WriterConfig::default());
    let same = |bytes: &[u8], config: &ReadConfig| {
        let a = read_mem(bytes, config).unwrap_err().to_string();
        let b = stream_mem(bytes, config).0.unwrap_err().to_string();
        assert_eq!(a, b);
    };
    same(&bytes[..bytes.len() / 2], &ReadConfig::default()); // truncated
    same(b"", &ReadConfig::default());
    let mut msgs = uniform(30, 1000);
    msgs[12].1 = cdr(0.0, f64::NAN, 1.0);
    same(
        &raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs),
        &ReadConfig::default(),
    );
    msgs = uniform(30, 1000);
    msgs.truncate(20);
    msgs.extend(uniform(10, 1000).into_iter().map(|(t, d)| (t + 50_000, d)));
    same(
        &raw_file(Some(CDR_SCHEMA), "cdr", &[], &msgs),
        &ReadConfig::default(),
    );
    let other_topic = ReadConfig {
        topic: Some("/elsewhere".into()),
        ..Default::default()
    };
    same(&bytes, &other_topic);

    // A sink error stops the pass at once and comes back as it was.
    let config = ReadConfig::default().check().expect("config");
    let big = write_mem(&noisy_log(200_000, 10_000.0, 23), &WriterConfig::default());
    let mut calls = 0;
    let err = stream_currents(Cursor::new(big.as_slice()), &config, |_| {
        calls += 1;
        Err(LogError::sink("disk full"))
    })
    .unwrap_err();
    assert_eq!(calls, 1);
    assert_eq!(err.to_string(), "the sample sink failed: disk full");
}

/// Two channels of currents, `/a` and the default topic, whose Channel records come
/// `late_after` messages of `/a` apart.
fn two_current_channels(late_after: usize, n: u64) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .chunk_size(Some(64 << 10))
        .create(Cursor::new(Vec::new()))
        .expect("writer");
    let schema = w
        .add_schema(CDR_SCHEMA.0, CDR_SCHEMA.1, CDR_SCHEMA.2.as_bytes())
        .expect("schema");
    let none = BTreeMap::new();
    let a = w.add_channel(schema, "/a", "cdr", &none).expect("a");
    let mut b = None;
    for (i, (t, data)) in uniform(n, 1000).into_iter().enumerate() {
        if i == late_after {
            b = Some(
                w.add_channel(schema, "/motor/currents", "cdr", &none)
                    .expect("b"),
            );
        }
        for ch in [Some(a), b].into_iter().flatten() {
            let h = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: i as u32,
                log_time: t,
                publish_time: t,
            };
            w.write_to_known_channel(&h, &data).expect("message");
        }
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

#[test]
fn streaming_read_follows_the_readers_choice_of_channel() {
    // The default topic is declared before any sample was handed out: streamed, like the
    // reader picks it.
    let bytes = two_current_channels(0, 10);
    let read = read_mem(&bytes, &ReadConfig::default()).expect("the reader picks the default");
    assert_eq!(read.topic, "/motor/currents");
    let (outcome, times, _, _) = stream_mem(&bytes, &ReadConfig::default());
    let outcome = outcome.expect("streams the default topic");
    assert_eq!(outcome.topic, "/motor/currents");
    assert_eq!(times, read.time_ns);

    // Declared after 2^16 samples of `/a` were handed out: the stream cannot take them back.
    let bytes = two_current_channels(70_000, 70_010);
    let read = read_mem(&bytes, &ReadConfig::default()).expect("reader");
    assert_eq!(
        (read.topic.as_str(), read.log.len()),
        ("/motor/currents", 10)
    );
    let err = stream_mem(&bytes, &ReadConfig::default()).0.unwrap_err();
    assert!(matches!(err, LogError::AmbiguousChannel { .. }), "{err}");
    assert!(err.to_string().contains("/a"), "{err}");
    // Naming the topic streams it.
    let on_topic = ReadConfig {
        topic: Some("/motor/currents".into()),
        ..Default::default()
    };
    let (outcome, times, _, _) = stream_mem(&bytes, &on_topic);
    assert_eq!(outcome.expect("topic given").samples, 10);
    assert_eq!(times, read.time_ns);
}

#[test]
fn streamed_batches_carry_the_rate_the_outcome_reports() {
    // Channel metadata says 1000 Hz, the block field 1000.5 Hz: the metadata came first and
    // is the rate reported (with a warning); the batches must say the same (stream_mem
    // checks every batch against the outcome).
    let schema = BLOCK_SCHEMA;
    let ones = [1.0; 100];
    let msgs: Vec<(u64, Vec<u8>)> = (0..5)
        .map(|k| (k * 99_950_025, cdr_block(1000.5, [&ones, &ones, &ones])))
        .collect();
    let bytes = raw_file(Some(schema), "cdr", &[("sample_rate_hz", "1000")], &msgs);
    let read = read_mem(&bytes, &ReadConfig::default()).expect("read");
    let (outcome, times, _, _) = stream_mem(&bytes, &ReadConfig::default());
    let outcome = outcome.expect("stream");
    assert_eq!(outcome.sample_rate_hz, read.log.sample_rate_hz);
    assert_eq!(times, read.time_ns);
}

/// A reader that cannot seek, like a pipe.
struct Unseekable<R>(R);

impl<R: std::io::Read> std::io::Read for Unseekable<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buf)
    }
}

impl<R> std::io::Seek for Unseekable<R> {
    fn seek(&mut self, _: std::io::SeekFrom) -> std::io::Result<u64> {
        Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
    }
}

#[test]
fn seekable_read_of_an_unseekable_input_reads_it_plainly() {
    let log = noisy_log(3000, 10_000.0, 12);
    let bytes = write_mem(&log, &WriterConfig::default());
    let config = ReadConfig::default().check().expect("config");
    let back = read_currents_seekable(Unseekable(Cursor::new(bytes.as_slice())), &config)
        .expect("a pipe reads without the sizing");
    assert_eq!(back.log, log);
}

/// Every zstd level reads back the same samples; levels outside zstd's ranges are refused.
#[test]
fn zstd_levels_round_trip_and_bad_levels_are_refused() {
    let log = noisy_log(2000, 10_000.0, 3);
    let mut sizes = Vec::new();
    for level in [Some(-7), Some(-1), None, Some(1), Some(5)] {
        let config = WriterConfig {
            zstd_level: level,
            ..Default::default()
        };
        let bytes = write_mem(&log, &config);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("read");
        assert_eq!(back.log, log, "level {level:?}");
        sizes.push(bytes.len());
    }
    // None is -1 for the CDR layout: the same bytes.
    assert_eq!(sizes[1], sizes[2]);
    for bad in [0, 20, -101] {
        let config = WriterConfig {
            zstd_level: Some(bad),
            ..Default::default()
        };
        let err = config.check().unwrap_err();
        assert!(err.to_string().contains("zstd_level"), "{err}");
    }
    let json = WriterConfig {
        layout: Layout::Json,
        ..Default::default()
    };
    assert_eq!(json.effective_zstd_level(), Some(1));
    let none = WriterConfig {
        compression: Compression::None,
        ..Default::default()
    };
    assert_eq!(none.effective_zstd_level(), None);
    let both = WriterConfig {
        zstd_level: Some(3),
        ..none
    };
    let err = both.check().unwrap_err().to_string();
    assert!(err.contains("uncompressed"), "{err}");
}
