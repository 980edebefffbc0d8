//! Our MCAP writer (`motordiag_log::write_log`) against the `mcap` crate's `Writer` on the
//! same records: a 60 s, 10 kHz three-phase log (600 000 samples of the log bench's sines
//! plus pseudo-noise, with a `condition` Metadata record), per-sample CDR messages with zstd
//! (the default layout), the block layout with zstd, and per-sample CDR uncompressed.
//!
//! `taskset -c 0 cargo bench --bench writer -- --warm-up-time 1 --measurement-time 5`
//!
//! `mcap::Writer` takes zstd levels from 1 up (`compression_level` is a `u32`; 0 means
//! zstd's default, 3), so both writers are timed at level 1, ours also at −1 (the block layout's default; per-sample
//! CDR now defaults to −3, `CDR_ZSTD_LEVEL`, docs/results.md);
//! the peer runs single-threaded (`compression_threads(0)`, as ours does), and once with
//! its default of one zstd worker per physical core. Before timing, every file is read back
//! through our reader ([`read_currents_seekable`]) and must give the outcome of our default
//! file of its layout (samples, times, rate, metadata, warnings); the sizes are printed.

// criterion_group! expands to an undocumented `pub fn`.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::io::Cursor;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use motordiag_log::{
    read_currents_seekable, sample_time_ns, write_log, Compression, CurrentLog, Layout,
    MetadataRecord, ReadConfig, ReadOutcome, WriterConfig, BLOCK_SCHEMA_NAME, DEFAULT_TOPIC,
    RATE_KEY, SAMPLE_SCHEMA_NAME,
};

#[path = "../crates/log/examples/common/bench_log.rs"]
mod bench_log;

/// 60 s at 10 kHz.
const N: usize = 600_000;
/// Samples per block message (our writer's default `block_len`).
const BLOCK: usize = 1000;

/// The bench log, 60 s of it, with the Metadata record a simulated log starts with.
fn log() -> CurrentLog {
    let mut log = bench_log::log_of(N);
    let mut condition = MetadataRecord {
        name: "condition".into(),
        ..Default::default()
    };
    for (k, v) in [("label", "healthy"), ("supply_hz", "50"), ("seed", "0")] {
        condition.entries.insert(k.into(), v.into());
    }
    log.metadata.push(condition);
    log
}

/// Which writer, at which zstd level (`None`: uncompressed chunks).
#[derive(Debug, Clone, Copy)]
enum Writer {
    /// Ours, inline or with its chunks compressed on a thread of their own.
    Ours {
        level: Option<i32>,
        background: bool,
    },
    /// `mcap::Writer` with `compression_threads(threads)` (0: no worker threads; `None`:
    /// its default, one per physical core).
    Mcap {
        level: Option<u32>,
        threads: Option<u32>,
    },
}

fn ours(log: &CurrentLog, layout: Layout, level: Option<i32>, background: bool) -> Vec<u8> {
    let config = WriterConfig {
        layout,
        compression: match level {
            Some(_) => Compression::Zstd,
            None => Compression::None,
        },
        zstd_level: level,
        background_compression: background,
        ..Default::default()
    };
    write_log(Cursor::new(Vec::new()), log, &config)
        .expect("our writer")
        .0
        .into_inner()
}

/// Our writer's records through `mcap::Writer`: the same header fields, schema, channel
/// (with `sample_rate_hz`), Metadata record, messages (sequence = message index, log time =
/// publish time, the same CDR bytes) and 1 MiB chunks.
fn peer(log: &CurrentLog, layout: Layout, level: Option<u32>, threads: Option<u32>) -> Vec<u8> {
    let mut options = mcap::WriteOptions::new()
        .compression(level.map(|_| mcap::Compression::Zstd))
        .chunk_size(Some(1 << 20))
        .library(concat!("motordiag-log/", env!("CARGO_PKG_VERSION")));
    if let Some(level) = level {
        options = options.compression_level(level);
    }
    if let Some(threads) = threads {
        options = options.compression_threads(threads);
    }
    let mut w = options
        .create(Cursor::new(Vec::new()))
        .expect("mcap writer");
    let (name, schema) = match layout {
        Layout::Cdr => (
            SAMPLE_SCHEMA_NAME,
            "# Three-phase line currents, one sample, amperes.\nfloat64 ia\nfloat64 ib\nfloat64 ic\n",
        ),
        Layout::Block => (
            BLOCK_SCHEMA_NAME,
            "# A block of uniformly sampled three-phase line currents, amperes.\n# Sample j is at the message log time + j / sample_rate_hz.\nfloat64 sample_rate_hz\nfloat64[] ia\nfloat64[] ib\nfloat64[] ic\n",
        ),
        Layout::Json => unreachable!("not benched"),
    };
    let schema_id = w
        .add_schema(name, "ros2msg", schema.as_bytes())
        .expect("schema");
    let fs = log.sample_rate_hz;
    let mut channel_meta = BTreeMap::new();
    channel_meta.insert(RATE_KEY.to_owned(), format!("{fs}"));
    let channel_id = w
        .add_channel(schema_id, DEFAULT_TOPIC, "cdr", &channel_meta)
        .expect("channel");
    for record in &log.metadata {
        w.write_metadata(&mcap::records::Metadata {
            name: record.name.clone(),
            metadata: record.entries.clone(),
        })
        .expect("metadata");
    }
    let time = |i: usize| sample_time_ns(log.start_time_ns, i as u64, fs).expect("time");
    let mut put = |sequence: usize, t: u64, data: &[u8]| {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: sequence as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&header, data).expect("message");
    };
    match layout {
        Layout::Cdr => {
            for i in 0..log.len() {
                let mut data = [0u8; 28];
                data[1] = 1; // CDR_LE encapsulation header 00 01 00 00
                for (slot, x) in data[4..]
                    .chunks_exact_mut(8)
                    .zip([log.ia[i], log.ib[i], log.ic[i]])
                {
                    slot.copy_from_slice(&x.to_le_bytes());
                }
                put(i, time(i), &data);
            }
        }
        _ => {
            let mut data = Vec::new();
            for (k, start) in (0..log.len()).step_by(BLOCK).enumerate() {
                let end = (start + BLOCK).min(log.len());
                data.clear();
                data.extend_from_slice(&[0, 1, 0, 0]);
                data.extend_from_slice(&fs.to_le_bytes());
                for phase in [&log.ia, &log.ib, &log.ic] {
                    data.extend_from_slice(&((end - start) as u32).to_le_bytes());
                    data.extend_from_slice(&[0; 4]); // align the float64 elements to 8
                    for x in &phase[start..end] {
                        data.extend_from_slice(&x.to_le_bytes());
                    }
                }
                put(k, time(start), &data);
            }
        }
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

fn write(log: &CurrentLog, layout: Layout, writer: Writer) -> Vec<u8> {
    match writer {
        Writer::Ours { level, background } => ours(log, layout, level, background),
        Writer::Mcap { level, threads } => peer(log, layout, level, threads),
    }
}

/// The files of one layout: bench name and writer.
fn cases(layout: Layout, compressed: bool) -> Vec<(String, Writer)> {
    let ours = |level, background| Writer::Ours { level, background };
    let mcap = |level, threads| Writer::Mcap { level, threads };
    if !compressed {
        return vec![
            ("ours".into(), ours(None, false)),
            ("mcap".into(), mcap(None, Some(0))),
        ];
    }
    let mut v = vec![
        ("ours_level-1".to_owned(), ours(Some(-1), false)),
        ("ours_level-1_background".to_owned(), ours(Some(-1), true)),
        ("ours_level1".to_owned(), ours(Some(1), false)),
        ("mcap_level1".to_owned(), mcap(Some(1), Some(0))),
    ];
    if layout == Layout::Cdr {
        // The peer as it comes: zstd's default level (3), a worker per physical core.
        v.push(("mcap_defaults".to_owned(), mcap(Some(0), None)));
    }
    v
}

/// What our reader gets from a file: everything it returns.
fn read(bytes: &[u8], config: &motordiag_log::ValidReadConfig) -> ReadOutcome {
    read_currents_seekable(Cursor::new(bytes), config).expect("read back")
}

fn benches(c: &mut Criterion) {
    let log = log();
    let config = ReadConfig::default().check().expect("config");
    for (group_name, layout, compressed) in [
        ("writer_cdr_zstd", Layout::Cdr, true),
        ("writer_block_zstd", Layout::Block, true),
        ("writer_cdr_uncompressed", Layout::Cdr, false),
    ] {
        let cases = cases(layout, compressed);
        // Every file reads back as our first (default) one of the layout does.
        let reference = read(&write(&log, layout, cases[0].1), &config);
        assert_eq!(reference.log, log, "{group_name}: the samples round-trip");
        assert!(reference.warnings.is_empty());
        for (name, writer) in &cases {
            let bytes = write(&log, layout, *writer);
            assert_eq!(
                read(&bytes, &config),
                reference,
                "{group_name}/{name} reads back differently"
            );
            eprintln!(
                "{group_name}/{name}: {} bytes, {:.2} B/sample, reads back identically",
                bytes.len(),
                bytes.len() as f64 / N as f64
            );
        }
        let mut group = c.benchmark_group(group_name);
        group.sample_size(10);
        group.throughput(Throughput::Elements(N as u64));
        for (name, writer) in &cases {
            group.bench_function(name.as_str(), |b| {
                b.iter(|| black_box(write(black_box(&log), layout, *writer).len()))
            });
        }
        group.finish();
    }
}

criterion_group!(writer_benches, benches);
criterion_main!(writer_benches);
