//! # motordiag-log: three-phase current logs in MCAP
//!
//! Writes, reads and inspects [MCAP](https://mcap.dev) files that hold the line currents
//! `ia, ib, ic` (amperes) of a three-phase motor, sampled uniformly at `sample_rate_hz`.
//! The files open in Foxglove and in the official MCAP readers.
//!
//! ## Layouts
//!
//! | layout | schema encoding | message encoding | one message holds |
//! |---|---|---|---|
//! | [`Layout::Cdr`] (default) | `ros2msg` | `cdr` | one sample: `float64 ia, ib, ic` |
//! | [`Layout::Json`] | `jsonschema` | `json` | one sample: `{"ia":…,"ib":…,"ic":…}` |
//! | [`Layout::Block`] | `ros2msg` | `cdr` | `float64 sample_rate_hz` + three `float64[]` |
//!
//! With [`WriterConfig::voltages`], a [`Layout::Cdr`] message also carries the phase
//! voltages (`float64 ia, ib, ic, va, vb, vc`, 52 bytes, schema [`VOLTAGE_SCHEMA_NAME`]);
//! [`ReadOutcome::voltages`] returns them, and a reader that knows only the currents reads
//! the first three fields; the streaming reader hands them out in [`SampleBatch::voltages`].
//!
//! Per-sample messages exist because Foxglove plots a scalar field over time only from one
//! value per message; the block layout is ~2× smaller and faster to read.
//!
//! **Time.** Sample `i` is logged at `t_i = t_0 + round(i · 10⁹ / f_s)` ns (log time =
//! publish time), computed from the index so that it never drifts. In the block layout the
//! message time is that of its first sample and sample `j` of the block is at
//! `t_block + round(j · 10⁹ / f_s)`. The writer stores `f_s` in the channel metadata key
//! `sample_rate_hz` (Rust's shortest round-trip formatting), so the rate reads back bit for
//! bit; without it the reader infers the nominal period `P` as the median of the first
//! 1024 spacings and `f_s = (N − 1) · 10⁹ / (t_{N−1} − t_0)` when there are no gaps.
//!
//! **CDR.** A ROS 2 CDR message starts with the 4-byte encapsulation header
//! `00 01 00 00` (little-endian CDR); each primitive is aligned to its size relative to the
//! byte after that header, so three `float64` make 4 + 24 = 28 bytes. A sequence is a `u32`
//! count (4-aligned) followed by its elements (8-aligned for `float64`).
//!
//! **Why float64, not float32.** Simulated currents are `f64`, and a round trip must be
//! bit-identical so that features computed before and after saving agree exactly.
//! float32 keeps about 7 significant digits: a 10 A current would be quantised to about
//! 1 µA, harmless for a 16-bit DAQ but a silent loss for simulated data whose noise may be
//! set far below that. zstd recovers part of the doubled size.
//!
//! ## Checks on reading
//!
//! With `d = t_{i+1} − t_i` and nominal period `P`:
//!
//! | finding | rule | outcome |
//! |---|---|---|
//! | backwards time | `d < 0` | error: the log cannot be analysed as a time series |
//! | duplicate time | `d = 0` | error |
//! | gap | `d > gap_factor · P` (1.5) | error with its position, or a warning when allowed |
//! | jitter | `abs(d − P) > max(tol · P, 2 ns)` | warning with max and rms figures |
//! | NaN or ±∞ | any phase | error with phase and index |
//! | missing phase | schema or message lacks a field | error |
//!
//! Errors are for data that would give wrong features if used; warnings for data that are
//! usable but imperfect. Nothing is ever resampled, filled or dropped.
//!
//! Reading streams through the file in one pass (framing the records as the `mcap` crate's
//! linear reader does, into one reused buffer; message indexes, unused, are seeked over
//! when the input can seek). [`read_currents`] keeps the decoded samples, 32 bytes per sample (a 10 kHz
//! hour is 1.15 GB); [`read_currents_seekable`] sizes them from the summary first.
//! [`stream_currents`] hands them to a callback in batches instead, so memory stays at one
//! chunk plus at most 65 536 samples for a log of any length (`motordiag export` streams a
//! 600 s log in 11 MB against 195 MB). Chunks must be zstd or uncompressed; lz4 gives
//! [`LogError::UnsupportedCompression`].
//!
//! ## Writing, compression and speed
//!
//! The writer builds each chunk (1 MiB of records by default) in one buffer, takes its CRC
//! and compresses it in one zstd call, then writes its message index; `finish` writes the
//! summary (schema, channel, statistics, metadata and chunk indexes, summary offsets) and
//! the footer, with data-section and summary CRCs. A per-sample message is a 59-byte record
//! (9 record header, 22 message header, 28 CDR) plus a 16-byte message index entry, which
//! MCAP keeps uncompressed outside the chunk. A run of per-sample CDR messages is encoded in
//! one pass, and [`WriterConfig::background_compression`] moves each chunk's CRC and zstd
//! call to a thread of their own while the next chunk fills (the same bytes). The writer is
//! ours rather than the `mcap` crate's because it is faster on these records:
//! `cargo bench --bench writer` times both and checks that their files read back identically
//! (docs/results.md, "Writing logs").
//!
//! [`WriterConfig::compression`] and [`WriterConfig::zstd_level`] trade size for speed.
//! Measured with `cargo bench --bench log` on the bench log (sines plus noise in the low
//! mantissa bits, 1 M samples, one core of a 2-core AMD EPYC VM), reading with
//! [`read_currents_seekable`] (what [`read_currents_file`] does):
//!
//! | CDR per-sample chunks | bytes per sample | MB per hour at 10 kHz | read, M samples/s | write, M samples/s |
//! |---|---|---|---|---|
//! | zstd level 1 | 47.8 | 1720 | 8.2 | |
//! | zstd level −1 | 49.1 | 1767 | 11.8 | 4.6 |
//! | zstd level −3 (the default, [`CDR_ZSTD_LEVEL`]) | 49.7 | 1787 | | |
//! | uncompressed ([`Compression::None`]) | 75.0 | 2700 | 23.2 | 15.2 |
//!
//! zstd itself is the limit of the compressed rows: on the same 59-byte records and core,
//! level −1 compresses 5.4 M samples/s and decompresses 21 M samples/s before any MCAP work
//! is done (`log_profile zstd`), so a zstd per-sample log cannot be written at 10 M or read
//! at 20 M samples/s on one core. The noise bytes barely compress, so the fast levels
//! (literals stored, not Huffman-coded) cost 3 % in size and read 1.4× faster than level 1.
//! Per-sample CDR defaults to −3: on `simulate`'s logs its compression takes ≈ 0.77 of −1's
//! CPU time for 1.2 % (noisy currents) to 5 % (noise-free) more file, which brings the
//! writing of `simulate -o` to about the twin's time on two cores (docs/results.md, "Writing
//! logs"); −2 is as fast and costs more on noisy currents. JSON text is different (Huffman coding saves
//! 30 %: 57.5 against 80 B per sample), so JSON defaults to level 1. The block layout
//! (24.1 B per sample) reads at 21 M samples/s with zstd and 27 M uncompressed; its noisy
//! float64 arrays do not compress at all at −1, so zstd buys it nothing but stays its
//! default for uniformity.
//!
//! ## Outputs and CSV
//!
//! [`write_log_file`] writes through [`motordiag_output::AtomicFile`] (a log appears whole or
//! not at all; `-`, FIFOs and devices are written directly), and the file readers refuse an
//! input that is not a regular file with [`motordiag_output::check_input_file`]: file safety
//! is that crate's job, not MCAP's. The [`csv`] module reads phase currents (and voltages)
//! from the CSV files of oscilloscopes and DAQs, and imports them into checked logs
//! ([`csv::import`]).
//!
//! ## Example
//!
//! ```
//! use std::io::Cursor;
//! use motordiag_log::{read_currents, write_log, CurrentLog, MetadataRecord, ReadConfig, WriterConfig};
//!
//! let fs = 10_000.0;
//! let n = 500;
//! let phase = |k: f64| -> Vec<f64> {
//!     (0..n)
//!         .map(|i| 2.0 * (2.0 * std::f64::consts::PI * 50.0 * i as f64 / fs - k).sin())
//!         .collect()
//! };
//! let third = 2.0 * std::f64::consts::PI / 3.0;
//! let mut condition = MetadataRecord { name: "condition".into(), ..Default::default() };
//! condition.entries.insert("supply_hz".into(), "50".into());
//! let log = CurrentLog {
//!     sample_rate_hz: fs,
//!     start_time_ns: 0,
//!     ia: phase(0.0),
//!     ib: phase(third),
//!     ic: phase(2.0 * third),
//!     metadata: vec![condition],
//! };
//! let (file, stats) = write_log(Cursor::new(Vec::new()), &log, &WriterConfig::default())?;
//! assert_eq!(stats.messages, 500); // one message per sample
//!
//! let config = ReadConfig::default().check()?;
//! let back = read_currents(Cursor::new(file.into_inner()), &config)?;
//! assert_eq!(back.log, log); // bit-identical samples, same rate and metadata
//! assert_eq!(back.time_ns[1], 100_000); // 0.1 ms at 10 kHz
//! assert!(back.warnings.is_empty());
//! # Ok::<(), motordiag_log::LogError>(())
//! ```

mod codec;
pub mod csv;
mod error;
mod inspect;
mod mcap_out;
mod model;
mod read;
mod records;
mod scan;
mod source;
mod timing;
mod write;

pub use error::LogError;
pub use inspect::{inspect, inspect_file, ChannelInfo, CurrentsInfo, Inspection};
pub use model::{
    sample_time_ns, CurrentLog, FieldNames, Layout, MetadataRecord, Phase, BLOCK_RATE_FIELD,
    BLOCK_SCHEMA_NAME, DEFAULT_TOPIC, JSON_SCHEMA_NAME, RATE_KEY, SAMPLE_SCHEMA_NAME,
    VOLTAGE_FIELDS, VOLTAGE_SCHEMA_NAME,
};
pub use read::{
    read_currents, read_currents_file, read_currents_seekable, stream_currents,
    stream_currents_file, ReadConfig, ReadOutcome, SampleBatch, StreamOutcome, ValidReadConfig,
    Warning,
};
pub use scan::{AttachmentInfo, SchemaInfo};
pub use timing::{PeriodSource, SegmentRates, TimeEvents, TimingStats, RATE_SEGMENT};
pub use write::{
    write_log, write_log_file, Compression, CurrentWriter, WriteStats, WriterConfig,
    CDR_ZSTD_LEVEL, MAX_BLOCK_LEN,
};
