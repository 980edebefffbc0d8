//! Logs with phase voltages: a schema of six float64 per message, read back bit for bit as
//! optional voltages; current-only logs and readers are unchanged.

use super::*;

fn volts(n: usize, seed: u64) -> [Vec<f64>; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    std::array::from_fn(|_| (0..n).map(|_| rng.random_range(-400.0..400.0)).collect())
}

fn voltage_file(log: &CurrentLog, v: &[Vec<f64>; 3], batch: usize) -> Vec<u8> {
    let config = WriterConfig {
        voltages: true,
        ..Default::default()
    };
    let mut w = CurrentWriter::new(
        Cursor::new(Vec::new()),
        &config,
        log.sample_rate_hz,
        log.start_time_ns,
    )
    .expect("writer");
    let mut start = 0;
    while start < log.len() {
        let end = (start + batch).min(log.len());
        w.push_with_voltages(
            &log.ia[start..end],
            &log.ib[start..end],
            &log.ic[start..end],
            &v[0][start..end],
            &v[1][start..end],
            &v[2][start..end],
        )
        .expect("push");
        start = end;
    }
    w.finish().expect("finish").0.into_inner()
}

#[test]
fn voltages_round_trip_bit_identically_beside_the_currents() {
    let mut log = noisy_log(3000, 10_000.0, 41);
    log.metadata.clear();
    let v = volts(3000, 42);
    let file = voltage_file(&log, &v, 777);
    let back = read_mem(&file, &ReadConfig::default()).expect("read");
    assert_eq!(back.log, log, "currents as written");
    let got = back.voltages.expect("voltages");
    for k in 0..3 {
        assert_eq!(bits(&got[k]), bits(&v[k]), "voltage {k}");
    }
    // 4 + 6 × 8 bytes per message: the schema the inspector reports.
    let config = ReadConfig::default().check().expect("c");
    let info = inspect(Cursor::new(&file), &config).expect("inspect");
    assert_eq!(info.schemas[0].name, motordiag_log::VOLTAGE_SCHEMA_NAME);
    let c = info.currents.expect("currents");
    assert!(c.has_voltages);
    assert_eq!(c.sample_count, 3000);
    assert!(info.problems.is_empty(), "{:?}", info.problems);
    // The streaming reader hands out the same currents.
    let mut streamed = Vec::new();
    stream_currents(Cursor::new(&file), &config, |b| {
        streamed.extend_from_slice(b.ia);
        Ok(())
    })
    .expect("stream");
    assert_eq!(bits(&streamed), bits(&log.ia));
}

#[test]
fn current_only_logs_have_no_voltages_and_keep_their_schema() {
    let log = noisy_log(500, 1000.0, 43);
    let file = write_mem(&log, &WriterConfig::default());
    let back = read_mem(&file, &ReadConfig::default()).expect("read");
    assert!(back.voltages.is_none());
    let config = ReadConfig::default().check().expect("c");
    let info = inspect(Cursor::new(&file), &config).expect("inspect");
    assert_eq!(info.schemas[0].name, motordiag_log::SAMPLE_SCHEMA_NAME);
    assert!(!info.currents.expect("currents").has_voltages);
}

#[test]
fn voltage_writer_misuse_and_non_finite_voltages_are_errors() {
    let config = WriterConfig {
        voltages: true,
        ..Default::default()
    };
    let mut w = CurrentWriter::new(Cursor::new(Vec::new()), &config, 1000.0, 0).expect("w");
    let err = w.push(&[1.0], &[2.0], &[3.0]).expect_err("currents only");
    assert!(err.to_string().contains("push_with_voltages"), "{err}");
    let err = w
        .push_with_voltages(&[1.0; 2], &[2.0; 2], &[3.0; 2], &[1.0], &[2.0], &[3.0])
        .expect_err("lengths");
    assert!(err.to_string().contains("one voltage per sample"), "{err}");
    let err = w
        .push_with_voltages(
            &[1.0; 2],
            &[2.0; 2],
            &[3.0; 2],
            &[1.0; 2],
            &[2.0, f64::NAN],
            &[3.0; 2],
        )
        .expect_err("nan");
    assert_eq!(
        err.to_string(),
        "sample 1 of voltage vb is NaN (not finite)"
    );
    let mut plain =
        CurrentWriter::new(Cursor::new(Vec::new()), &WriterConfig::default(), 1000.0, 0)
            .expect("w");
    let err = plain
        .push_with_voltages(&[1.0], &[2.0], &[3.0], &[1.0], &[2.0], &[3.0])
        .expect_err("no voltages");
    assert!(err.to_string().contains("currents only"), "{err}");
    for layout in [Layout::Block, Layout::Json] {
        let err = WriterConfig {
            voltages: true,
            layout,
            ..Default::default()
        }
        .check()
        .expect_err("layout");
        assert!(err.to_string().contains("needs the cdr layout"), "{err}");
    }
    // A NaN voltage written by another tool is an error on reading, with its index.
    let n = 5u64;
    let schema = (
        motordiag_log::VOLTAGE_SCHEMA_NAME,
        "ros2msg",
        "float64 ia\nfloat64 ib\nfloat64 ic\nfloat64 va\nfloat64 vb\nfloat64 vc\n",
    );
    let messages: Vec<(u64, Vec<u8>)> = (0..n)
        .map(|i| {
            let mut m = vec![0, 1, 0, 0];
            let vc = if i == 3 { f64::INFINITY } else { 1.0 };
            for x in [1.0, 2.0, 3.0, 4.0, 5.0, vc] {
                m.extend_from_slice(&f64::to_le_bytes(x));
            }
            (i * 1_000_000, m)
        })
        .collect();
    let file = raw_file(Some(schema), "cdr", &[], &messages);
    let err = read_mem(&file, &ReadConfig::default()).expect_err("inf voltage");
    assert_eq!(
        err.to_string(),
        "sample 3 of voltage vc is inf (not finite)"
    );
}

#[test]
fn the_streaming_reader_hands_out_the_voltages_and_the_csv_writer_keeps_them() {
    let mut log = noisy_log(100_000, 10_000.0, 44);
    log.metadata.clear();
    let v = volts(100_000, 45);
    let file = voltage_file(&log, &v, 4096);
    let config = ReadConfig::default().check().expect("c");
    let mut got: [Vec<f64>; 3] = Default::default();
    let mut batches = 0;
    let mut csv = motordiag_log::csv::BatchCsvWriter::new(Vec::new());
    let outcome = stream_currents(Cursor::new(&file), &config, |b| {
        batches += 1;
        let vb = b.voltages.expect("voltages in every batch");
        for (g, x) in got.iter_mut().zip(vb) {
            assert_eq!(x.len(), b.ia.len(), "one voltage per sample");
            g.extend_from_slice(x);
        }
        csv.write(&b).map_err(LogError::sink)
    })
    .expect("stream");
    assert!(batches >= 2, "100 000 samples come in more than one batch");
    assert!(outcome.has_voltages);
    for k in 0..3 {
        assert_eq!(bits(&got[k]), bits(&v[k]), "voltage {k}");
    }
    // The CSV reads back to the same samples, bit for bit.
    let text = csv.finish().expect("finish");
    assert!(text.starts_with(b"time_ns,ia,ib,ic,va,vb,vc\n"));
    let cfg = motordiag_log::csv::CsvConfig {
        columns: motordiag_log::csv::parse_columns("ia,ib,ic,va,vb,vc").expect("columns"),
        ..Default::default()
    };
    let back = motordiag_log::csv::read_csv(Cursor::new(text), &cfg).expect("csv");
    assert_eq!(bits(&back.ia), bits(&log.ia));
    assert_eq!(bits(&back.ic), bits(&log.ic));
    let bv = back.voltages.expect("six columns");
    for k in 0..3 {
        assert_eq!(bits(&bv[k]), bits(&v[k]), "voltage {k} through CSV");
    }
}

#[test]
fn current_only_logs_stream_without_voltages_and_export_four_columns() {
    let log = noisy_log(300, 1000.0, 46);
    let file = write_mem(&log, &WriterConfig::default());
    let config = ReadConfig::default().check().expect("c");
    let mut csv = motordiag_log::csv::BatchCsvWriter::new(Vec::new());
    let outcome = stream_currents(Cursor::new(&file), &config, |b| {
        assert!(b.voltages.is_none());
        csv.write(&b).map_err(LogError::sink)
    })
    .expect("stream");
    assert!(!outcome.has_voltages);
    let text = String::from_utf8(csv.finish().expect("finish")).expect("utf8");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time_ns,ia,ib,ic"));
    assert_eq!(lines.clone().count(), 300);
    assert!(lines.all(|l| l.split(',').count() == 4));
}

#[test]
fn the_voltage_message_is_the_documented_52_bytes_in_a_foxglove_ros2msg_schema() {
    // Independent of our decoder: the mcap crate's own reader, as Foxglove's would see it.
    let mut log = noisy_log(3, 1e3, 47);
    log.metadata.clear();
    log.ia = vec![1.0, 2.0, 3.0];
    let v = [vec![10.0, 20.0, 30.0], vec![-1.5; 3], vec![0.25; 3]];
    let bytes = voltage_file(&log, &v, 3);
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)
        .expect("stream")
        .collect::<Result<_, _>>()
        .expect("messages");
    assert_eq!(messages.len(), 3);
    let m = &messages[1];
    assert_eq!(m.data.len(), 52);
    assert_eq!(&m.data[..4], &[0, 1, 0, 0]);
    let f = |k: usize| f64::from_le_bytes(m.data[4 + 8 * k..12 + 8 * k].try_into().unwrap());
    assert_eq!([f(0), f(3), f(4), f(5)], [2.0, 20.0, -1.5, 0.25]);
    assert_eq!(m.channel.message_encoding, "cdr");
    let schema = m.channel.schema.as_ref().expect("schema");
    assert_eq!(schema.encoding, "ros2msg");
    assert_eq!(schema.name, motordiag_log::VOLTAGE_SCHEMA_NAME);
    assert!(
        schema.name.contains("/msg/"),
        "ROS 2 package/msg/Type naming"
    );
    let text = String::from_utf8_lossy(&schema.data);
    assert!(
        text.contains("float64 ia\nfloat64 ib\nfloat64 ic\nfloat64 va\nfloat64 vb\nfloat64 vc"),
        "{text}"
    );
}
