//! MCAP current-log throughput: write and read+decode, per layout.
//!
//! `cargo bench --bench log -- --warm-up-time 1 --measurement-time 3`
//!
//! Setup prints the file size per layout and per hour of 10 kHz log, and leaves the default
//! layout file at `target/bench-log-cdr.mcap` for the Python comparison
//! (`tests/python/bench_read.py`). `stream_file_*` streams the files written beside it
//! (`target/bench-log-<layout>.mcap`) as `diagnose` does. The `zstd_alone` group times zstd
//! by itself on the same records, the ceiling of the zstd per-sample layout.

// criterion_group! expands to an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;
use std::io::Cursor;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use motordiag_log::{
    read_currents, read_currents_seekable, stream_currents_file, write_log, Compression,
    CurrentLog, Layout, ReadConfig, WriterConfig,
};

#[path = "../crates/log/examples/common/bench_log.rs"]
mod bench_log;

use bench_log::{cdr_records, log, FS, N};

/// The benched files: name, writer configuration, and whether to bench writing it.
fn cases() -> Vec<(&'static str, WriterConfig, bool)> {
    let with = |layout, compression, zstd_level| WriterConfig {
        layout,
        compression,
        zstd_level,
        ..Default::default()
    };
    vec![
        ("cdr", with(Layout::Cdr, Compression::Zstd, None), true),
        (
            "cdr_uncompressed",
            with(Layout::Cdr, Compression::None, None),
            true,
        ),
        // Level 1, the level of files written before the default became -1: reading it
        // measures the decoder on slower-to-decompress chunks.
        (
            "cdr_zstd1",
            with(Layout::Cdr, Compression::Zstd, Some(1)),
            false,
        ),
        ("block", with(Layout::Block, Compression::Zstd, None), true),
        (
            "block_uncompressed",
            with(Layout::Block, Compression::None, None),
            true,
        ),
        // JSON is the interoperable option, not the fast one: its size only.
        ("json", with(Layout::Json, Compression::Zstd, None), false),
    ]
}

fn write(log: &CurrentLog, config: &WriterConfig) -> Vec<u8> {
    write_log(Cursor::new(Vec::new()), log, config)
        .expect("write")
        .0
        .into_inner()
}

fn benches(c: &mut Criterion) {
    let log = log();
    let read_config = ReadConfig::default().check().expect("config");
    let mut files = Vec::new();
    for (name, config, bench_write) in cases() {
        let bytes = write(&log, &config);
        let per_hour = bytes.len() as f64 * 3600.0 / (N as f64 / FS);
        eprintln!(
            "{name}: {} bytes for {N} samples ({:.2} B/sample), {:.1} MB per hour at 10 kHz",
            bytes.len(),
            bytes.len() as f64 / N as f64,
            per_hour / 1e6
        );
        if name == "cdr" {
            let target = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
            let _ = std::fs::write(target.join("bench-log-cdr.mcap"), &bytes);
        }
        if name != "json" {
            files.push((name, config, bench_write, bytes));
        }
    }

    let mut group = c.benchmark_group("log");
    group.sample_size(10);
    group.throughput(Throughput::Elements(N as u64));
    for (name, config, bench_write, bytes) in &files {
        // What `read_currents_file` does: the summary sizes the sample buffers.
        group.bench_function(format!("read_{name}_1M_samples"), |b| {
            b.iter(|| {
                let input = Cursor::new(black_box(bytes.as_slice()));
                let out = read_currents_seekable(input, &read_config).expect("read");
                black_box(out.log.ia.len())
            })
        });
        if !name.ends_with("zstd1") {
            // What `diagnose` runs: the streaming reader on a file (it frames the records
            // itself and seeks over the message indexes), batches summed, not kept.
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("target")
                .join(format!("bench-log-{name}.mcap"));
            std::fs::write(&path, bytes).expect("bench file");
            group.bench_function(format!("stream_file_{name}_1M_samples"), |b| {
                b.iter(|| {
                    let mut sum = 0.0;
                    let out = stream_currents_file(&path, &read_config, |batch| {
                        sum += batch.ia[0] + batch.ic[batch.ic.len() - 1];
                        Ok(())
                    })
                    .expect("stream");
                    black_box((out.samples, sum))
                })
            });
        }
        if *name == "cdr" || *name == "cdr_uncompressed" {
            // The plain streaming reader (any `Read`, buffers grown as samples arrive).
            group.bench_function(format!("read_{name}_streamed_1M_samples"), |b| {
                b.iter(|| {
                    let input = Cursor::new(black_box(bytes.as_slice()));
                    let out = read_currents(input, &read_config).expect("read");
                    black_box(out.log.ia.len())
                })
            });
        }
        if *bench_write {
            group.bench_function(format!("write_{name}_1M_samples"), |b| {
                b.iter(|| black_box(write(&log, config).len()))
            });
        }
    }
    group.finish();

    // The ceiling of a zstd per-sample log, in the same run: zstd alone (level −1, as the
    // default) on the record bytes of the CDR chunks, 1 MiB at a time, with no MCAP work.
    let records = cdr_records(&log);
    let chunks: Vec<&[u8]> = records.chunks(1 << 20).collect();
    let mut compressor = zstd::bulk::Compressor::new(-1).expect("zstd");
    let packed: Vec<Vec<u8>> = chunks
        .iter()
        .map(|c| compressor.compress(c).expect("compress"))
        .collect();
    let mut group = c.benchmark_group("zstd_alone");
    group.sample_size(10);
    group.throughput(Throughput::Elements(N as u64));
    group.bench_function("compress_cdr_records_1M_samples", |b| {
        let mut out = Vec::with_capacity(2 << 20);
        b.iter(|| {
            for chunk in &chunks {
                out.clear();
                compressor
                    .compress_to_buffer(black_box(*chunk), &mut out)
                    .expect("compress");
            }
            black_box(out.len())
        })
    });
    let mut decompressor = zstd::bulk::Decompressor::new().expect("zstd");
    group.bench_function("decompress_cdr_records_1M_samples", |b| {
        let mut out = Vec::with_capacity(1 << 20);
        b.iter(|| {
            for z in &packed {
                out.clear();
                decompressor
                    .decompress_to_buffer(black_box(z.as_slice()), &mut out)
                    .expect("decompress");
            }
            black_box(out.len())
        })
    });
    group.finish();
}

criterion_group!(log_benches, benches);
criterion_main!(log_benches);
