//! A loop to profile the current-log reader and writer under `perf`.
//!
//! ```text
//! cargo build --release -p motordiag-log --example log_profile
//! perf record -g target/release/examples/log_profile read 20
//! perf record -g target/release/examples/log_profile write 10
//! target/release/examples/log_profile read 20 cdr 1   # a file written at zstd level 1
//! target/release/examples/log_profile write 10 cdr 0   # uncompressed chunks
//! target/release/examples/log_profile zstd 3   # zstd levels on the chunk bytes alone
//! target/release/examples/log_profile file 5 long.mcap   # stream a file, batches dropped
//! ```
//!
//! The log is the bench's: 1 M samples (100 s at 10 kHz) of sines plus pseudo-noise.

use std::io::Cursor;
use std::time::Instant;

use motordiag_log::{
    read_currents, read_currents_seekable, write_log, Compression, CurrentLog, Layout, ReadConfig,
    WriterConfig,
};

#[path = "common/bench_log.rs"]
mod bench_log;

use bench_log::{cdr_records, log, FS, N};

/// `level`: a zstd level, `None` for the layout's default, `Some(0)` for uncompressed.
fn write(log: &CurrentLog, layout: Layout, level: Option<i32>) -> Vec<u8> {
    let config = WriterConfig {
        layout,
        compression: match level {
            Some(0) => Compression::None,
            _ => Compression::Zstd,
        },
        zstd_level: level.filter(|&l| l != 0),
        ..Default::default()
    };
    write_log(Cursor::new(Vec::new()), log, &config)
        .expect("write")
        .0
        .into_inner()
}

fn rate(what: &str, iterations: usize, start: Instant, bytes: usize) {
    let s = start.elapsed().as_secs_f64() / iterations as f64;
    println!(
        "{what}: {:.1} ms per 1 M samples, {:.2} M samples/s, {:.0} MB/s of file",
        s * 1e3,
        N as f64 / s / 1e6,
        bytes as f64 / s / 1e6
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "read".to_owned());
    let iterations: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    if mode == "file" {
        // The streaming reader on a file, what `diagnose` runs, with a sink that only sums.
        let path = std::path::PathBuf::from(args.next().expect("a file"));
        let config = ReadConfig::default().check().expect("config");
        let mut samples = 0u64;
        let start = Instant::now();
        for _ in 0..iterations {
            let out = motordiag_log::stream_currents_file(&path, &config, |b| {
                samples += b.ia.len() as u64;
                Ok(())
            })
            .expect("read");
            assert!(out.samples > 0);
        }
        let s = start.elapsed().as_secs_f64() / iterations as f64;
        let n = samples as f64 / iterations as f64;
        println!(
            "stream {}: {:.1} ms per pass, {:.2} M samples/s, {:.0}x real time at 10 kHz",
            path.display(),
            s * 1e3,
            n / s / 1e6,
            n / 1e4 / s
        );
        return;
    }
    let layout = match args.next().as_deref() {
        Some("block") => Layout::Block,
        Some("json") => Layout::Json,
        _ => Layout::Cdr,
    };
    let level: Option<i32> = args.next().and_then(|s| s.parse().ok());
    let log = log();
    let bytes = write(&log, layout, level);
    println!(
        "{layout}, zstd level {level:?}: {:.2} B/sample, {:.0} MB per hour at 10 kHz",
        bytes.len() as f64 / N as f64,
        bytes.len() as f64 * 3600.0 / (N as f64 / FS) / 1e6
    );
    let config = ReadConfig::default().check().expect("config");
    match mode.as_str() {
        "read" => {
            let start = Instant::now();
            for _ in 0..iterations {
                // STREAM=1: the plain streaming reader, without the summary's sizing.
                let input = Cursor::new(bytes.as_slice());
                let out = if std::env::var_os("STREAM").is_some() {
                    read_currents(input, &config)
                } else {
                    read_currents_seekable(input, &config)
                }
                .expect("read");
                assert_eq!(out.log.ia.len(), N);
            }
            rate("read", iterations, start, bytes.len());
        }
        "write" => {
            let start = Instant::now();
            for _ in 0..iterations {
                assert_eq!(write(&log, layout, level).len(), bytes.len());
            }
            rate("write", iterations, start, bytes.len());
        }
        "zstd" => {
            // The uncompressed record stream of a per-sample file: 59 bytes per sample.
            let raw = cdr_records(&log);
            let tuned = std::env::var("TUNE").ok();
            // LEVELS=-1,-5 picks the levels; CHUNK=262144 the chunk size in bytes.
            let levels: Vec<i32> = match std::env::var("LEVELS") {
                Ok(l) => l.split(',').filter_map(|x| x.parse().ok()).collect(),
                Err(_) if tuned.is_some() => vec![1, -1, -3],
                Err(_) => vec![-5, -3, -1, 1, 2, 3],
            };
            let chunk_size: usize = std::env::var("CHUNK")
                .ok()
                .and_then(|c| c.parse().ok())
                .unwrap_or(1 << 20);
            for level in levels {
                let mut c = zstd::bulk::Compressor::new(level).expect("zstd");
                if let Some(t) = &tuned {
                    // TUNE=windowLog,hashLog,minMatch
                    let v: Vec<u32> = t.split(',').filter_map(|x| x.parse().ok()).collect();
                    use zstd::zstd_safe::CParameter as P;
                    c.set_parameter(P::WindowLog(v[0])).expect("window");
                    c.set_parameter(P::HashLog(v[1])).expect("hash");
                    c.set_parameter(P::MinMatch(v[2])).expect("minmatch");
                }
                let mut d = zstd::bulk::Decompressor::new().expect("zstd");
                let mut packed = Vec::new();
                let mut out = Vec::with_capacity(chunk_size);
                let mut total = 0usize;
                let start = Instant::now();
                for _ in 0..iterations {
                    packed.clear();
                    total = 0;
                    for chunk in raw.chunks(chunk_size) {
                        let z = c.compress(chunk).expect("compress");
                        total += z.len();
                        packed.push(z);
                    }
                }
                let tc = start.elapsed().as_secs_f64() / iterations as f64;
                let start = Instant::now();
                for _ in 0..iterations {
                    for z in &packed {
                        out.clear();
                        d.decompress_to_buffer(z, &mut out).expect("decompress");
                    }
                }
                let td = start.elapsed().as_secs_f64() / iterations as f64;
                let start = Instant::now();
                let mut crc = 0;
                for _ in 0..iterations {
                    crc ^= crc32fast::hash(&raw);
                }
                let tcrc = start.elapsed().as_secs_f64() / iterations as f64;
                println!(
                    "level {level:>2}: {:.2} B/sample, compress {:.0} MB/s ({:.1} M samples/s), decompress {:.0} MB/s ({:.1} M samples/s), crc {:.0} MB/s [{crc:x}]",
                    total as f64 / N as f64,
                    raw.len() as f64 / tc / 1e6,
                    N as f64 / tc / 1e6,
                    raw.len() as f64 / td / 1e6,
                    N as f64 / td / 1e6,
                    raw.len() as f64 / tcrc / 1e6,
                );
            }
        }
        other => eprintln!("unknown mode {other}; use read, write or zstd"),
    }
}
