//! Round trips: every layout, batches, names, the documented message size, atomic files, zstd levels.

use super::*;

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

/// Every zstd level reads back the same samples; levels outside zstd's ranges are refused.
#[test]
fn zstd_levels_round_trip_and_bad_levels_are_refused() {
    let log = noisy_log(2000, 10_000.0, 3);
    let mut sizes = Vec::new();
    for level in [
        Some(-7),
        Some(CDR_ZSTD_LEVEL),
        None,
        Some(-1),
        Some(1),
        Some(5),
    ] {
        let config = WriterConfig {
            zstd_level: level,
            ..Default::default()
        };
        let bytes = write_mem(&log, &config);
        let back = read_mem(&bytes, &ReadConfig::default()).expect("read");
        assert_eq!(back.log, log, "level {level:?}");
        sizes.push(bytes.len());
    }
    // None is CDR_ZSTD_LEVEL (-3) for the CDR layout: the same bytes; -1 packs tighter.
    assert_eq!(CDR_ZSTD_LEVEL, -3);
    assert_eq!(sizes[1], sizes[2]);
    assert!(sizes[3] < sizes[2], "{sizes:?}");
    let block = WriterConfig {
        layout: Layout::Block,
        ..Default::default()
    };
    assert_eq!(block.effective_zstd_level(), Some(-1));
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
