//! MCAP current-log throughput: write and read+decode, per layout.
//!
//! `cargo bench --bench log -- --warm-up-time 1 --measurement-time 3`
//!
//! Setup prints the file size per layout and per hour of 10 kHz log, and leaves the default
//! layout file at `target/bench-log-cdr.mcap` for the Python comparison
//! (`tests/python/bench_read.py`).

// criterion_group! expands to an undocumented `pub fn`.
#![allow(missing_docs)]

use std::hint::black_box;
use std::io::Cursor;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use motordiag_log::{read_currents, write_log, CurrentLog, Layout, ReadConfig, WriterConfig};

#[path = "../crates/log/examples/common/bench_log.rs"]
mod bench_log;

use bench_log::{log, FS, N};

fn config(layout: Layout) -> WriterConfig {
    WriterConfig {
        layout,
        ..Default::default()
    }
}

fn write(log: &CurrentLog, layout: Layout) -> Vec<u8> {
    write_log(Cursor::new(Vec::new()), log, &config(layout))
        .expect("write")
        .0
        .into_inner()
}

fn benches(c: &mut Criterion) {
    let log = log();
    let read_config = ReadConfig::default().check().expect("config");
    let mut files = Vec::new();
    for layout in [Layout::Cdr, Layout::Json, Layout::Block] {
        let bytes = write(&log, layout);
        let per_hour = bytes.len() as f64 * 3600.0 / (N as f64 / FS);
        eprintln!(
            "{layout}: {} bytes for {N} samples ({:.2} B/sample), {:.1} MB per hour at 10 kHz",
            bytes.len(),
            bytes.len() as f64 / N as f64,
            per_hour / 1e6
        );
        files.push((layout, bytes));
    }
    // A default-layout file at zstd level 1 (the level of files written before the default
    // became -1): reading it measures the decoder on slower-to-decompress chunks.
    let level1 = write_log(
        Cursor::new(Vec::new()),
        &log,
        &WriterConfig {
            zstd_level: Some(1),
            ..config(Layout::Cdr)
        },
    )
    .expect("write")
    .0
    .into_inner();
    eprintln!(
        "cdr at zstd level 1: {} bytes ({:.2} B/sample)",
        level1.len(),
        level1.len() as f64 / N as f64
    );
    let target = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let _ = std::fs::write(target.join("bench-log-cdr.mcap"), &files[0].1);

    let mut group = c.benchmark_group("log");
    group.sample_size(10);
    group.throughput(Throughput::Elements(N as u64));
    for (layout, bytes) in &files {
        if *layout == Layout::Json {
            continue; // JSON is the interoperable option, not the fast one
        }
        group.bench_function(format!("read_{layout}_1M_samples"), |b| {
            b.iter(|| {
                let out = read_currents(Cursor::new(black_box(bytes.as_slice())), &read_config)
                    .expect("read");
                black_box(out.log.ia.len())
            })
        });
        group.bench_function(format!("write_{layout}_1M_samples"), |b| {
            b.iter(|| black_box(write(&log, *layout).len()))
        });
    }
    group.bench_function("read_cdr_zstd1_1M_samples", |b| {
        b.iter(|| {
            let out = read_currents(Cursor::new(black_box(level1.as_slice())), &read_config)
                .expect("read");
            black_box(out.log.ia.len())
        })
    });
    group.finish();
}

criterion_group!(log_benches, benches);
criterion_main!(log_benches);
