//! The reader's checks: inferred rates, jitter, gaps, backwards and duplicate times, NaN, missing phases, topics.

use super::*;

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

/// A bad rate, a rate change or phases of different lengths refuse the whole block, times
/// past u64 ns the block from the first such sample: the read fails there in every reader,
/// and the inspector counts the samples before.
#[test]
fn bad_blocks_fail_at_the_block_and_keep_what_came_before() {
    let ones = [1.0; 5];
    let good = (0, cdr_block(1000.0, [&ones, &ones, &ones]));
    let config = ReadConfig::default().check().expect("config");
    let near_end = u64::MAX - 2_500_000; // sample 3 of a 1 kHz block from here overflows
    let cases: Vec<((u64, Vec<u8>), &str)> = vec![
        (
            (5_000_000, cdr_block(0.0, [&ones, &ones, &ones])),
            "sample_rate_hz is 0",
        ),
        (
            (5_000_000, cdr_block(2000.0, [&ones, &ones, &ones])),
            "changes",
        ),
        (
            (5_000_000, cdr_block(1000.0, [&ones, &ones[..4], &ones])),
            "differ in length",
        ),
        (
            (near_end, cdr_block(1000.0, [&ones, &ones, &ones])),
            "overflow",
        ),
        // A rate without a whole-ns period takes the per-sample clock.
        (
            (near_end, cdr_block(1000.5, [&ones, &ones, &ones])),
            "overflow",
        ),
    ];
    for (bad, needle) in cases {
        let first = if needle == "overflow" && bad.1[4..12] == 1000.5f64.to_le_bytes() {
            (0, cdr_block(1000.5, [&ones, &ones, &ones]))
        } else {
            good.clone()
        };
        let bytes = raw_file(Some(BLOCK_SCHEMA), "cdr", &[], &[first, bad]);
        let plain = read_currents(Cursor::new(bytes.as_slice()), &config).unwrap_err();
        assert!(plain.to_string().contains(needle), "{needle}: {plain}");
        let sized = read_currents_seekable(Cursor::new(bytes.as_slice()), &config).unwrap_err();
        assert_eq!(sized.to_string(), plain.to_string());
        let mut handed = 0;
        let streamed = stream_currents(Cursor::new(bytes.as_slice()), &config, |b| {
            handed += b.ia.len();
            Ok(())
        })
        .unwrap_err();
        assert_eq!(streamed.to_string(), plain.to_string());
        assert_eq!(
            handed, 0,
            "{needle}: nothing is handed out of a refused log this short"
        );
        let seen = inspect(Cursor::new(bytes.as_slice()), &config).expect("inspect");
        let currents = seen.currents.expect("the channel");
        // Times overflow from the bad block's fourth sample on: the three before it count.
        let expected = if needle == "overflow" { 8 } else { 5 };
        assert_eq!(currents.sample_count, expected, "{needle}");
        assert!(
            currents
                .error
                .as_deref()
                .is_some_and(|e| e.contains(needle)),
            "{needle}: {:?}",
            currents.error
        );
    }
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
