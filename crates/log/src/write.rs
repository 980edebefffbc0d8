//! The streaming writer and the atomic-file helper.

use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::codec::{self, JsonKeys};
use crate::mcap_out::McapOut;
use crate::model::{self, CurrentLog, FieldNames, Layout, MetadataRecord, Phase, SampleClock};
use crate::LogError;
use motordiag_output::AtomicFile;

/// Largest block the writer accepts, samples per phase (keeps one message under ~200 MB).
pub const MAX_BLOCK_LEN: usize = 1 << 23;

/// The zstd level of per-sample CDR chunks when [`WriterConfig::zstd_level`] is `None`:
/// -3 compresses the 59-byte records ≈ 1.3× faster than -1 for 1–5 % more file, which
/// keeps the compression thread of `simulate -o` under the twin's time (docs/results.md,
/// "Writing logs").
pub const CDR_ZSTD_LEVEL: i32 = -3;

/// How chunks are stored.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// zstd at [`WriterConfig::zstd_level`] (the default).
    #[default]
    Zstd,
    /// Uncompressed chunks: the fastest to write and to read, and 1.5× the size of zstd for
    /// a per-sample log (see the crate docs).
    None,
}

impl std::fmt::Display for Compression {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Compression::Zstd => "zstd",
            Compression::None => "none",
        })
    }
}

impl std::str::FromStr for Compression {
    type Err = LogError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "zstd" => Ok(Compression::Zstd),
            "none" => Ok(Compression::None),
            other => Err(LogError::InvalidConfig {
                field: "compression",
                reason: format!("is `{other}`; use zstd or none"),
            }),
        }
    }
}

/// How to write a current log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WriterConfig {
    /// Topic of the currents channel (default [`DEFAULT_TOPIC`](crate::DEFAULT_TOPIC)).
    pub topic: String,
    /// Message layout (default [`Layout::Cdr`], one message per sample).
    pub layout: Layout,
    /// Field names of the three phases (default `ia`, `ib`, `ic`).
    pub fields: FieldNames,
    /// Samples per message in [`Layout::Block`] (default 1000; 1 ..= [`MAX_BLOCK_LEN`]).
    pub block_len: usize,
    /// Target uncompressed chunk size, bytes (default 1 MiB; ≥ 1 KiB). Larger chunks
    /// compress a little better; smaller ones let viewers seek more finely.
    pub chunk_size_bytes: u64,
    /// Chunk compression (default [`Compression::Zstd`]).
    pub compression: Compression,
    /// zstd level: -100 ..= -1 (zstd's fast levels: literals stored as they are) or
    /// 1 ..= 19. `None` (default) picks per layout: [`CDR_ZSTD_LEVEL`] (-3) for per-sample
    /// CDR and -1 for the block layout, whose noisy float bytes Huffman coding barely
    /// shrinks, 1 for JSON text, which it shrinks by 30 % (see the crate docs for size and
    /// speed per level).
    pub zstd_level: Option<i32>,
    /// Whether each message also carries the phase voltages `va, vb, vc` (V), in the schema
    /// [`VOLTAGE_SCHEMA_NAME`](crate::VOLTAGE_SCHEMA_NAME); samples then arrive through
    /// [`CurrentWriter::push_with_voltages`]. [`Layout::Cdr`] only (default `false`).
    #[serde(default)]
    pub voltages: bool,
    /// Whether zstd chunks are compressed on a thread of their own, so that the caller
    /// fills (and, say, simulates) the next chunk meanwhile: the same bytes, at about the
    /// cost of the slower of the two on two cores instead of their sum (default `false`;
    /// nothing changes for uncompressed chunks). docs/design.md §8, "Writing".
    #[serde(default)]
    pub background_compression: bool,
}

impl Default for WriterConfig {
    fn default() -> Self {
        Self {
            topic: model::DEFAULT_TOPIC.to_owned(),
            layout: Layout::Cdr,
            fields: FieldNames::default(),
            block_len: 1000,
            chunk_size_bytes: 1 << 20,
            compression: Compression::Zstd,
            zstd_level: None,
            voltages: false,
            background_compression: false,
        }
    }
}

impl WriterConfig {
    /// Validates the configuration.
    pub fn check(&self) -> Result<(), LogError> {
        if self.topic.is_empty() {
            return Err(LogError::InvalidConfig {
                field: "topic",
                reason: "is empty; give a topic such as /motor/currents".to_owned(),
            });
        }
        self.fields.check()?;
        if !(1..=MAX_BLOCK_LEN).contains(&self.block_len) {
            return Err(LogError::InvalidConfig {
                field: "block_len",
                reason: format!("is {}; use 1 ..= {MAX_BLOCK_LEN}", self.block_len),
            });
        }
        if self.chunk_size_bytes < 1024 {
            return Err(LogError::InvalidConfig {
                field: "chunk_size_bytes",
                reason: format!("is {}; use at least 1024", self.chunk_size_bytes),
            });
        }
        if self.voltages && self.layout != Layout::Cdr {
            return Err(LogError::InvalidConfig {
                field: "voltages",
                reason: format!(
                    "needs the cdr layout, not {}; voltages are one message per sample",
                    self.layout
                ),
            });
        }
        if let (Some(level), Compression::None) = (self.zstd_level, self.compression) {
            return Err(LogError::InvalidConfig {
                field: "zstd_level",
                reason: format!("is {level} but chunks are uncompressed; drop one of the two"),
            });
        }
        if let Some(level) = self.zstd_level {
            if !((-100..=-1).contains(&level) || (1..=19).contains(&level)) {
                return Err(LogError::InvalidConfig {
                    field: "zstd_level",
                    reason: format!("is {level}; use -100 ..= -1 (fast) or 1 ..= 19 (smaller)"),
                });
            }
        }
        Ok(())
    }

    /// The zstd level used: [`zstd_level`](Self::zstd_level) or the layout's default;
    /// `None` for uncompressed chunks.
    pub fn effective_zstd_level(&self) -> Option<i32> {
        match (self.compression, self.zstd_level, self.layout) {
            (Compression::None, _, _) => None,
            (Compression::Zstd, Some(level), _) => Some(level),
            (Compression::Zstd, None, Layout::Json) => Some(1),
            (Compression::Zstd, None, Layout::Cdr) => Some(CDR_ZSTD_LEVEL),
            (Compression::Zstd, None, Layout::Block) => Some(-1),
        }
    }
}

/// What a finished writer wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WriteStats {
    /// Samples per phase.
    pub samples: u64,
    /// Messages on the currents channel.
    pub messages: u64,
    /// Metadata records.
    pub metadata_records: u64,
}

/// Streams a current log into an MCAP file: zstd chunks, message indexes, summary.
///
/// Samples arrive in batches through [`push`](Self::push) (uniform time from the sample
/// index) or [`push_timed`](Self::push_timed) (explicit, strictly increasing times); memory
/// stays bounded by one chunk. Every value must be finite (the reader rejects NaN, and JSON
/// cannot hold it). Call [`finish`](Self::finish): dropping the writer without it leaves an
/// incomplete file.
pub struct CurrentWriter<W: Write> {
    inner: McapOut<W>,
    channel_id: u16,
    layout: Layout,
    sample_rate_hz: f64,
    start_time_ns: u64,
    block_len: usize,
    keys: JsonKeys,
    buf: Vec<u8>,
    block: [Vec<f64>; 3],
    block_time_ns: u64,
    samples: u64,
    messages: u64,
    metadata_records: u64,
    last_time_ns: Option<u64>,
    voltages: bool,
}

impl<W: Write> CurrentWriter<W> {
    /// Starts a file: header, schema, channel (with `sample_rate_hz` as channel metadata).
    ///
    /// `sample_rate_hz` is the nominal rate (finite, > 0, ≤ 1 GHz); `start_time_ns` the time
    /// of sample 0 for [`push`](Self::push).
    pub fn new(
        writer: W,
        config: &WriterConfig,
        sample_rate_hz: f64,
        start_time_ns: u64,
    ) -> Result<Self, LogError> {
        config.check()?;
        model::check_rate(sample_rate_hz)?;
        let chunk_size = usize::try_from(config.chunk_size_bytes).unwrap_or(usize::MAX);
        let mut inner = McapOut::new(
            writer,
            concat!("motordiag-log/", env!("CARGO_PKG_VERSION")),
            config.effective_zstd_level(),
            chunk_size,
            config.background_compression,
        )?;
        let (schema_name, schema_encoding, schema, message_encoding) = match config.layout {
            Layout::Cdr if config.voltages => (
                model::VOLTAGE_SCHEMA_NAME,
                "ros2msg",
                codec::cdr_voltage_schema(&config.fields),
                "cdr",
            ),
            Layout::Cdr => (
                model::SAMPLE_SCHEMA_NAME,
                "ros2msg",
                codec::cdr_sample_schema(&config.fields),
                "cdr",
            ),
            Layout::Block => (
                model::BLOCK_SCHEMA_NAME,
                "ros2msg",
                codec::cdr_block_schema(&config.fields),
                "cdr",
            ),
            Layout::Json => (
                model::JSON_SCHEMA_NAME,
                "jsonschema",
                codec::json_schema(&config.fields),
                "json",
            ),
        };
        let schema_id = inner.add_schema(schema_name, schema_encoding, schema.as_bytes())?;
        let mut channel_meta = BTreeMap::new();
        channel_meta.insert(model::RATE_KEY.to_owned(), format!("{sample_rate_hz}"));
        let channel_id =
            inner.add_channel(schema_id, &config.topic, message_encoding, &channel_meta)?;
        Ok(Self {
            inner,
            channel_id,
            layout: config.layout,
            sample_rate_hz,
            start_time_ns,
            block_len: config.block_len,
            keys: JsonKeys::new(&config.fields),
            buf: Vec::with_capacity(64),
            block: Default::default(),
            block_time_ns: start_time_ns,
            samples: 0,
            messages: 0,
            metadata_records: 0,
            last_time_ns: None,
            voltages: config.voltages,
        })
    }

    /// Writes a Metadata record (name → map of strings).
    pub fn write_metadata(&mut self, record: &MetadataRecord) -> Result<(), LogError> {
        self.inner.write_metadata(&record.name, &record.entries)?;
        self.metadata_records += 1;
        Ok(())
    }

    /// Appends samples at uniform times `start + round(i · 10⁹ / fs)`, `i` counting all
    /// samples pushed so far.
    pub fn push(&mut self, ia: &[f64], ib: &[f64], ic: &[f64]) -> Result<(), LogError> {
        self.no_voltages()?;
        model::check_lengths(ia, ib, ic)?;
        check_finite(self.samples, ia, ib, ic)?;
        let clock = SampleClock::new(self.start_time_ns, self.sample_rate_hz);
        if self.layout == Layout::Cdr {
            return self.uniform_cdr(&clock, ia.len(), |i| {
                codec::encode_cdr_sample([ia[i], ib[i], ic[i]])
            });
        }
        for i in 0..ia.len() {
            let index = self.samples;
            let t = clock
                .time_ns(index)
                .ok_or_else(|| LogError::TimeOverflow { index })?;
            self.put(t, [ia[i], ib[i], ic[i]])?;
        }
        Ok(())
    }

    /// Appends `n` per-sample CDR messages at the clock's times in one pass
    /// ([`McapOut::fixed_messages`]), the bytes of `n` single messages.
    fn uniform_cdr<const L: usize>(
        &mut self,
        clock: &SampleClock,
        n: usize,
        encode: impl Fn(usize) -> [u8; L],
    ) -> Result<(), LogError> {
        if n == 0 {
            return Ok(());
        }
        // Sample times grow with the index: when the last one fits in u64, all do.
        let last = self.samples + n as u64 - 1;
        let last_t = clock
            .time_ns(last)
            .ok_or_else(|| first_overflow(clock, self.samples, last))?;
        let base = self.samples;
        self.inner
            .fixed_messages(self.channel_id, self.messages as u32, n, |i| {
                // Checked above for the last index, hence for every earlier one.
                let t = clock.time_ns(base + i as u64).unwrap_or(u64::MAX);
                (t, encode(i))
            })?;
        self.last_time_ns = Some(last_t);
        self.messages += n as u64;
        self.samples += n as u64;
        Ok(())
    }

    /// Appends samples with explicit times, ns (strictly increasing across all calls). Only
    /// the per-sample layouts keep per-sample times; the block layout returns
    /// [`LogError::TimedBlock`].
    pub fn push_timed(
        &mut self,
        time_ns: &[u64],
        ia: &[f64],
        ib: &[f64],
        ic: &[f64],
    ) -> Result<(), LogError> {
        if self.layout == Layout::Block {
            return Err(LogError::TimedBlock);
        }
        self.no_voltages()?;
        model::check_lengths(ia, ib, ic)?;
        if time_ns.len() != ia.len() {
            return Err(LogError::InvalidConfig {
                field: "time_ns",
                reason: format!(
                    "has {} times for {} samples; pass one time per sample",
                    time_ns.len(),
                    ia.len()
                ),
            });
        }
        check_finite(self.samples, ia, ib, ic)?;
        for i in 0..ia.len() {
            let t = time_ns[i];
            if let Some(prev) = self.last_time_ns {
                let index = self.samples;
                if t == prev {
                    return Err(LogError::DuplicateTime {
                        index,
                        time_ns: t,
                        count: 1,
                    });
                }
                if t < prev {
                    return Err(LogError::BackwardsTime {
                        index,
                        previous_ns: prev,
                        time_ns: t,
                        count: 1,
                    });
                }
            }
            self.put(t, [ia[i], ib[i], ic[i]])?;
        }
        Ok(())
    }

    /// Appends samples with their phase voltages at uniform times, as [`push`](Self::push)
    /// does; only for a writer made with [`WriterConfig::voltages`].
    #[allow(clippy::too_many_arguments)]
    pub fn push_with_voltages(
        &mut self,
        ia: &[f64],
        ib: &[f64],
        ic: &[f64],
        va: &[f64],
        vb: &[f64],
        vc: &[f64],
    ) -> Result<(), LogError> {
        if !self.voltages {
            return Err(LogError::InvalidConfig {
                field: "voltages",
                reason: "is false: this writer stores currents only; set it to write voltages"
                    .to_owned(),
            });
        }
        model::check_lengths(ia, ib, ic)?;
        model::check_lengths(va, vb, vc)?;
        if va.len() != ia.len() {
            return Err(LogError::InvalidConfig {
                field: "voltages",
                reason: format!(
                    "has {} samples for {} currents; pass one voltage per sample",
                    va.len(),
                    ia.len()
                ),
            });
        }
        check_finite(self.samples, ia, ib, ic)?;
        for (phase, values) in [(Phase::A, va), (Phase::B, vb), (Phase::C, vc)] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(LogError::NonFiniteVoltage {
                    phase,
                    index: self.samples + i as u64,
                    value: values[i],
                });
            }
        }
        let clock = SampleClock::new(self.start_time_ns, self.sample_rate_hz);
        self.uniform_cdr(&clock, ia.len(), |i| {
            codec::encode_cdr_sample6([ia[i], ib[i], ic[i], va[i], vb[i], vc[i]])
        })
    }

    fn no_voltages(&self) -> Result<(), LogError> {
        if self.voltages {
            return Err(LogError::InvalidConfig {
                field: "voltages",
                reason: "is true: pass the voltages with push_with_voltages".to_owned(),
            });
        }
        Ok(())
    }

    #[inline]
    fn put(&mut self, t: u64, v: [f64; 3]) -> Result<(), LogError> {
        self.last_time_ns = Some(t);
        match self.layout {
            Layout::Cdr => {
                // A fixed-size message: the record is assembled without a staging buffer.
                let data = codec::encode_cdr_sample(v);
                self.inner
                    .message(self.channel_id, self.messages as u32, t, t, &data)?;
                self.messages += 1;
            }
            Layout::Json => {
                codec::encode_json_sample(&mut self.buf, &self.keys, v);
                self.emit(t)?;
            }
            Layout::Block => {
                if self.block[0].is_empty() {
                    self.block_time_ns = t;
                }
                for (b, x) in self.block.iter_mut().zip(v) {
                    b.push(x);
                }
                if self.block[0].len() >= self.block_len {
                    self.flush_block()?;
                }
            }
        }
        self.samples += 1;
        Ok(())
    }

    fn emit(&mut self, t: u64) -> Result<(), LogError> {
        self.inner
            .message(self.channel_id, self.messages as u32, t, t, &self.buf)?;
        self.messages += 1;
        Ok(())
    }

    fn flush_block(&mut self) -> Result<(), LogError> {
        if self.block[0].is_empty() {
            return Ok(());
        }
        let [a, b, c] = &self.block;
        codec::encode_cdr_block(&mut self.buf, self.sample_rate_hz, [a, b, c]);
        self.emit(self.block_time_ns)?;
        for b in &mut self.block {
            b.clear();
        }
        Ok(())
    }

    /// Writes the last block, the chunk indexes, statistics and summary; returns the stream
    /// (flush and sync it yourself, or use [`write_log_file`] / [`AtomicFile`]).
    pub fn finish(mut self) -> Result<(W, WriteStats), LogError> {
        self.flush_block()?;
        let stats = WriteStats {
            samples: self.samples,
            messages: self.messages,
            metadata_records: self.metadata_records,
        };
        Ok((self.inner.finish()?, stats))
    }
}

/// The overflow error of the first sample in `from..=to` whose time does not fit in u64 ns.
fn first_overflow(clock: &SampleClock, from: u64, to: u64) -> LogError {
    // Times grow with the index: bisect for the first that overflows.
    let (mut lo, mut hi) = (from, to);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if clock.time_ns(mid).is_some() {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    LogError::TimeOverflow { index: lo }
}

fn check_finite(offset: u64, ia: &[f64], ib: &[f64], ic: &[f64]) -> Result<(), LogError> {
    // The usual case in one branch-free pass (it vectorises); the search only on failure.
    let finite = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
    if finite(ia) && finite(ib) && finite(ic) {
        return Ok(());
    }
    let mut first = None;
    let mut count = 0u64;
    for (phase, values) in [(Phase::A, ia), (Phase::B, ib), (Phase::C, ic)] {
        for (i, v) in values.iter().enumerate() {
            if !v.is_finite() {
                count += 1;
                if first.is_none_or(|(_, j, _)| (i as u64) < j) {
                    first = Some((phase, i as u64, *v));
                }
            }
        }
    }
    match first {
        None => Ok(()),
        Some((phase, index, value)) => Err(LogError::NonFinite {
            phase,
            index: offset + index,
            value,
            count,
        }),
    }
}

/// Writes a whole in-memory log (its metadata records first) into `writer`.
pub fn write_log<W: Write>(
    writer: W,
    log: &CurrentLog,
    config: &WriterConfig,
) -> Result<(W, WriteStats), LogError> {
    log.check()?;
    let mut w = CurrentWriter::new(writer, config, log.sample_rate_hz, log.start_time_ns)?;
    for record in &log.metadata {
        w.write_metadata(record)?;
    }
    // Batches keep the check-then-encode loop cache friendly.
    const BATCH: usize = 1 << 16;
    let mut start = 0;
    while start < log.len() {
        let end = (start + BATCH).min(log.len());
        w.push(
            &log.ia[start..end],
            &log.ib[start..end],
            &log.ic[start..end],
        )?;
        start = end;
    }
    w.finish()
}

/// Writes a whole log to `path` atomically (see [`AtomicFile`]).
pub fn write_log_file(
    path: &Path,
    log: &CurrentLog,
    config: &WriterConfig,
) -> Result<WriteStats, LogError> {
    let mut file = AtomicFile::create(path)?;
    let (mut buffered, stats) = write_log(BufWriter::new(file.file()), log, config)?;
    buffered
        .flush()
        .map_err(|e| LogError::io("writing the output file", e))?;
    drop(buffered);
    file.commit()?;
    Ok(stats)
}
