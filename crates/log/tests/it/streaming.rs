//! Seekable and streaming reads agree with the reader, in bounded batches, on the same channel and rate.

use super::*;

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
    // The cause is reported once: as the source, not again in the message.
    assert_eq!(err.to_string(), "the sample sink failed");
    let source = std::error::Error::source(&err).expect("source");
    assert_eq!(source.to_string(), "disk full");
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

/// The file readers frame the records themselves and seek over the message indexes that the
/// in-memory readers read through: the same outcome on whole files (many small chunks, each
/// with its message index), and at any cut the same error.
#[test]
fn file_readers_seek_over_message_indexes_with_the_same_results_and_errors() {
    let log = noisy_log(20_000, 10_000.0, 5);
    let config = ReadConfig::default().check().expect("config");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("log.mcap");
    let streamed = |input: Result<Vec<u8>, &Path>| {
        let mut got: (Vec<u64>, [Vec<f64>; 3]) = Default::default();
        let sink = |b: motordiag_log::SampleBatch<'_>| {
            got.0.extend_from_slice(b.time_ns);
            for (to, from) in got.1.iter_mut().zip([b.ia, b.ib, b.ic]) {
                to.extend_from_slice(from);
            }
            Ok(())
        };
        let outcome = match input {
            Ok(bytes) => stream_currents(Cursor::new(bytes), &config, sink),
            Err(path) => motordiag_log::stream_currents_file(path, &config, sink),
        };
        (outcome.map_err(|e| e.to_string()), got)
    };
    // 400 kB chunks hold ~6800 messages: their message indexes (~110 kB) are longer than
    // what the reader reads ahead, so they are seeked over.
    for (layout, chunk_size_bytes) in [
        (Layout::Cdr, 4096),
        (Layout::Cdr, 400_000),
        (Layout::Block, 4096),
    ] {
        let cfg = WriterConfig {
            chunk_size_bytes,
            ..layout_config(layout)
        };
        let bytes = write_mem(&log, &cfg);
        std::fs::write(&path, &bytes).expect("write");
        let whole = read_currents(Cursor::new(bytes.as_slice()), &config).expect("read");
        assert_eq!(whole.log, log, "{layout}");
        let from_file = motordiag_log::read_currents_file(&path, &config).expect("read file");
        assert_eq!(from_file, whole, "{layout}");
        let (outcome, got) = streamed(Err(&path));
        let (in_memory, got_in_memory) = streamed(Ok(bytes.clone()));
        assert_eq!(outcome, in_memory, "{layout}");
        assert_eq!(got, got_in_memory, "{layout}");
        assert_eq!(got.0, whole.time_ns, "{layout}");
        assert_eq!(bits(&got.1[2]), bits(&log.ic), "{layout}");
        for cut in (1..bytes.len()).step_by(bytes.len() / 97) {
            let part = &bytes[..cut];
            std::fs::write(&path, part).expect("write");
            let plain = read_currents(Cursor::new(part), &config)
                .expect_err("cut")
                .to_string();
            let seekable = read_currents_seekable(Cursor::new(part), &config)
                .expect_err("cut")
                .to_string();
            let file = motordiag_log::read_currents_file(&path, &config)
                .expect_err("cut")
                .to_string();
            assert_eq!(seekable, plain, "{layout} cut {cut}");
            assert_eq!(file, plain, "{layout} cut {cut}");
            assert_eq!(
                streamed(Err(&path)).0.expect_err("cut"),
                streamed(Ok(part.to_vec())).0.expect_err("cut"),
                "{layout} cut {cut}"
            );
        }
    }
}
