//! The writer's fast paths write the bytes of its plain ones: per-sample CDR messages encoded
//! a run at a time ([`CurrentWriter::push`]) against one message per call
//! ([`CurrentWriter::push_timed`] at the same times), and chunks compressed on a thread of
//! their own against inline.

use std::io::Cursor;

use motordiag_log::{sample_time_ns, CurrentWriter, MetadataRecord, WriterConfig};

use super::{noisy_log, read_mem};

/// Batch sizes that cross chunk boundaries at every offset (1 KiB chunks hold 18 samples).
const BATCHES: [usize; 7] = [1, 17, 18, 19, 250, 3, 1000];

/// Writes `n` samples of `log` through `push` (uniform) or `push_timed` (explicit times),
/// in [`BATCHES`], with a Metadata record part way.
fn write(
    log: &motordiag_log::CurrentLog,
    config: &WriterConfig,
    timed: bool,
    voltages: bool,
) -> Vec<u8> {
    let fs = log.sample_rate_hz;
    let t0 = log.start_time_ns;
    let mut w = CurrentWriter::new(Cursor::new(Vec::new()), config, fs, t0).expect("writer");
    let mut note = MetadataRecord {
        name: "note".into(),
        ..Default::default()
    };
    note.entries.insert("part".into(), "middle".into());
    let mut start = 0;
    for (k, &len) in BATCHES.iter().cycle().enumerate() {
        if start >= log.len() {
            break;
        }
        let r = start..(start + len).min(log.len());
        if k == 4 {
            w.write_metadata(&note).expect("metadata");
        }
        let (a, b, c) = (&log.ia[r.clone()], &log.ib[r.clone()], &log.ic[r.clone()]);
        if voltages {
            // The currents halved, as voltages: six distinct fields per message.
            let v: Vec<Vec<f64>> = [a, b, c]
                .iter()
                .map(|p| p.iter().map(|x| 0.5 * x).collect())
                .collect();
            w.push_with_voltages(a, b, c, &v[0], &v[1], &v[2])
                .expect("push");
        } else if timed {
            let times: Vec<u64> = r
                .clone()
                .map(|i| sample_time_ns(t0, i as u64, fs).expect("time"))
                .collect();
            w.push_timed(&times, a, b, c).expect("push_timed");
        } else {
            w.push(a, b, c).expect("push");
        }
        start = r.end;
    }
    w.finish().expect("finish").0.into_inner()
}

#[test]
fn runs_of_cdr_messages_are_the_bytes_of_single_messages() {
    // 10 kHz (a whole period in ns) and 3 kHz (rounded times) both.
    for fs in [10_000.0, 3_000.0] {
        let log = noisy_log(5_000, fs, 21);
        for chunk_size_bytes in [1024, 1 << 20] {
            let config = WriterConfig {
                chunk_size_bytes,
                ..Default::default()
            };
            let bulk = write(&log, &config, false, false);
            let single = write(&log, &config, true, false);
            assert!(bulk == single, "fs {fs}, chunks of {chunk_size_bytes} B");
            let back = read_mem(&bulk, &Default::default()).expect("read");
            assert_eq!(back.log.ia, log.ia);
            assert_eq!(back.log.ic, log.ic);
            assert_eq!(back.log.metadata.len(), 1);
        }
    }
}

#[test]
fn background_compression_writes_the_same_bytes() {
    let log = noisy_log(20_000, 10_000.0, 22);
    for (chunk_size_bytes, zstd_level, voltages) in [
        (1024, None, false),
        (64 << 10, Some(3), false),
        (1 << 20, None, false),
        (4096, None, true),
    ] {
        let inline = WriterConfig {
            chunk_size_bytes,
            zstd_level,
            voltages,
            ..Default::default()
        };
        let background = WriterConfig {
            background_compression: true,
            ..inline.clone()
        };
        let a = write(&log, &inline, false, voltages);
        let b = write(&log, &background, false, voltages);
        assert!(
            a == b,
            "chunks of {chunk_size_bytes} B, level {zstd_level:?}"
        );
        let back = read_mem(&b, &Default::default()).expect("read");
        assert_eq!(back.log.ib, log.ib);
        assert_eq!(back.voltages.is_some(), voltages);
    }
}

#[test]
fn a_writer_dropped_unfinished_with_chunks_in_flight_stops_its_thread() {
    // Dropping joins the compression thread: no hang, no panic, and a new writer works.
    let log = noisy_log(20_000, 10_000.0, 23);
    let config = WriterConfig {
        chunk_size_bytes: 1024,
        background_compression: true,
        ..Default::default()
    };
    for _ in 0..3 {
        let mut w =
            CurrentWriter::new(Cursor::new(Vec::new()), &config, 10_000.0, 0).expect("writer");
        w.push(&log.ia, &log.ib, &log.ic).expect("push");
        drop(w);
    }
    let bytes = write(&log, &config, false, false);
    assert_eq!(
        read_mem(&bytes, &Default::default()).expect("read").log.ia,
        log.ia
    );
}
