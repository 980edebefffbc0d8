//! The single streaming pass over an MCAP file that both the reader and the inspector use.

use std::collections::{BTreeMap, HashMap};

use mcap::records::op;
use serde::{Deserialize, Serialize};

use crate::codec::{self, Decoder};
use crate::model::{self, MetadataRecord, Phase};
use crate::read::ValidReadConfig;
use crate::records;
use crate::source::{Input, RecordReader, Stop};
use crate::timing::{PeriodSource, Timing};
use crate::LogError;

/// Fast-path samples held before their checks run (bounds memory when samples are not kept).
const SETTLE_EVERY: usize = 1 << 16;

/// What the pass keeps of the samples it decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Every sample of every candidate channel (the reader picks one at the end).
    Keep,
    /// None: checks only (the inspector).
    Check,
    /// The samples of the first candidate channel, handed out in batches by [`Scan::drain`]
    /// (the streaming reader); the other channels are only checked.
    Stream,
}

/// Message counts announced by a file's summary, to size sample buffers up front.
#[derive(Debug, Default)]
pub(crate) struct Sizing {
    /// Messages per channel id.
    pub(crate) counts: HashMap<u16, u64>,
    /// Samples that may still be reserved, over all channels (bounds what a corrupt
    /// summary can make the reader allocate).
    pub(crate) budget: u64,
}

/// Samples held by a streaming pass before they are handed out.
const DRAIN_AT: usize = 1 << 16;

/// A schema as found in the file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SchemaInfo {
    /// Schema id.
    pub id: u16,
    /// Schema name.
    pub name: String,
    /// Schema encoding (`ros2msg`, `jsonschema`, `protobuf`...).
    pub encoding: String,
    /// Size of the schema data, bytes.
    pub size_bytes: u64,
}

/// An attachment as found in the file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AttachmentInfo {
    /// Attachment name.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Data size, bytes.
    pub size_bytes: u64,
    /// Log time, ns.
    pub log_time_ns: u64,
}

pub(crate) struct ChannelState {
    pub(crate) id: u16,
    pub(crate) topic: String,
    pub(crate) schema_id: u16,
    pub(crate) message_encoding: String,
    pub(crate) metadata: BTreeMap<String, String>,
    pub(crate) message_count: u64,
    pub(crate) first_log_time_ns: Option<u64>,
    pub(crate) last_log_time_ns: Option<u64>,
    /// The decoder, or why this channel cannot hold currents.
    pub(crate) decoder: Result<(), String>,
    pub(crate) acc: Option<Acc>,
}

/// Accumulated samples and checks of one candidate channel.
pub(crate) struct Acc {
    pub(crate) decoder: Decoder,
    pub(crate) data: AccData,
}

pub(crate) struct AccData {
    pub(crate) keep: bool,
    pub(crate) samples: [Vec<f64>; 3],
    pub(crate) times: Vec<u64>,
    pub(crate) timing: Timing,
    pub(crate) count: u64,
    pub(crate) nonfinite: Option<(Phase, u64, f64)>,
    pub(crate) nonfinite_count: u64,
    pub(crate) failure: Option<LogError>,
    pub(crate) declared_rate_hz: Option<f64>,
    pub(crate) block_rate_hz: Option<f64>,
    /// Fixed-offset float64 decoding of a per-sample CDR channel.
    pub(crate) fast: Option<codec::FixedF64>,
    /// Trailing samples in `samples`/`times` pushed by the fast path whose finite and time
    /// checks have not run yet ([`AccData::settle`] runs them).
    pub(crate) unchecked: usize,
    /// Fixed-offset decoding of the voltages `va, vb, vc`, when the schema has them.
    pub(crate) volt: Option<codec::FixedF64>,
    /// The voltages of the kept samples (not handed out by a streaming pass).
    pub(crate) volts: [Vec<f64>; 3],
}

impl AccData {
    /// Keeps the voltages of the sample just appended; a non-finite one fails the channel.
    fn push_volts(&mut self, v: [f64; 3]) {
        for (phase, x) in [Phase::A, Phase::B, Phase::C].into_iter().zip(v) {
            if !x.is_finite() && self.failure.is_none() {
                self.failure = Some(LogError::NonFiniteVoltage {
                    phase,
                    index: self.count - 1,
                    value: x,
                });
            }
        }
        if self.keep {
            for (col, x) in self.volts.iter_mut().zip(v) {
                col.push(x);
            }
        }
    }

    /// Appends a sample whose checks [`settle`](Self::settle) runs later, in order.
    #[inline(always)]
    fn push_unchecked(&mut self, t: u64, v: [f64; 3]) {
        self.samples[0].push(v[0]);
        self.samples[1].push(v[1]);
        self.samples[2].push(v[2]);
        self.times.push(t);
        self.count += 1;
        self.unchecked += 1;
        if self.unchecked >= SETTLE_EVERY {
            self.settle();
        }
    }

    /// Counts the `n` samples just appended to `samples` and `times` as
    /// [`push_unchecked`](Self::push_unchecked) would.
    #[inline]
    fn pushed_unchecked(&mut self, n: usize) {
        self.count += n as u64;
        self.unchecked += n;
        if self.unchecked >= SETTLE_EVERY {
            self.settle();
        }
    }

    /// Runs the finite and time checks over the samples [`push_unchecked`] appended: the
    /// same findings, in the same order, as [`sample`](Self::sample) on each.
    ///
    /// [`push_unchecked`]: Self::push_unchecked
    pub(crate) fn settle(&mut self) {
        if self.unchecked == 0 {
            return;
        }
        let end = self.times.len();
        let from = end - self.unchecked;
        let base = self.count - self.unchecked as u64;
        let [a, b, c] = &self.samples;
        let (a, b, c) = (&a[from..end], &b[from..end], &c[from..end]);
        let finite = a.iter().zip(b).zip(c).fold(true, |ok, ((x, y), z)| {
            ok & (x.is_finite() & y.is_finite() & z.is_finite())
        });
        if !finite {
            for (j, ((&x, &y), &z)) in a.iter().zip(b).zip(c).enumerate() {
                for (phase, v) in [Phase::A, Phase::B, Phase::C].into_iter().zip([x, y, z]) {
                    if !v.is_finite() {
                        self.nonfinite_count += 1;
                        if self.nonfinite.is_none() {
                            self.nonfinite = Some((phase, base + j as u64, v));
                        }
                    }
                }
            }
        }
        self.timing.push_slice(&self.times[from..end]);
        self.unchecked = 0;
        if !self.keep {
            for s in &mut self.samples {
                s.clear();
            }
            self.times.clear();
        }
    }

    #[inline]
    fn sample(&mut self, t: u64, v: [f64; 3]) {
        self.settle();
        let index = self.count;
        self.count += 1;
        if !(v[0].is_finite() && v[1].is_finite() && v[2].is_finite()) {
            for (phase, x) in [Phase::A, Phase::B, Phase::C].into_iter().zip(v) {
                if !x.is_finite() {
                    self.nonfinite_count += 1;
                    if self.nonfinite.is_none() {
                        self.nonfinite = Some((phase, index, x));
                    }
                }
            }
        }
        self.timing.push(t);
        if self.keep {
            self.samples[0].push(v[0]);
            self.samples[1].push(v[1]);
            self.samples[2].push(v[2]);
            self.times.push(t);
        }
    }
}

/// Everything one pass found.
pub(crate) struct Scan {
    pub(crate) profile: Option<String>,
    pub(crate) library: Option<String>,
    pub(crate) schemas: Vec<SchemaInfo>,
    schema_data: HashMap<u16, (String, String, Vec<u8>)>,
    pub(crate) channels: Vec<ChannelState>,
    channel_index: HashMap<u16, usize>,
    pub(crate) metadata: Vec<MetadataRecord>,
    pub(crate) attachments: Vec<AttachmentInfo>,
    pub(crate) chunk_count: u64,
    pub(crate) compressions: Vec<String>,
    pub(crate) has_summary: bool,
    pub(crate) message_count: u64,
    pub(crate) orphan_messages: u64,
    pub(crate) problems: Vec<String>,
    pub(crate) file_size_bytes: u64,
    in_summary: bool,
    /// Offsets and CRC of the summary section, checked against the footer at the end.
    layout: FileLayout,
    last_channel: Option<(u16, usize)>,
    chunk_buf: Vec<u8>,
    /// Message counts announced by the summary (see [`scan`]).
    sizing: Sizing,
    /// Index in `channels` of the channel a [`Mode::Stream`] pass hands out.
    pub(crate) streamed: Option<usize>,
    /// Whether a [`Mode::Stream`] pass has handed out samples (the channel is then fixed).
    handed_out: bool,
    zstd: Option<zstd::bulk::Decompressor<'static>>,
    max_record_bytes: usize,
}

/// Reads the whole input once.
///
/// `sizing`: message counts from the file's summary, to size the sample buffers of
/// per-sample channels in [`Mode::Keep`]; empty when unknown. `sink` receives the batches
/// of [`Mode::Stream`] (it is not called in the other modes).
pub(crate) fn scan(
    input: impl Input,
    config: &ValidReadConfig,
    mode: Mode,
    sizing: Sizing,
    mut sink: impl FnMut(crate::SampleBatch<'_>) -> Result<(), LogError>,
) -> Result<Scan, LogError> {
    let mut state = Scan {
        sizing,
        streamed: None,
        handed_out: false,
        profile: None,
        library: None,
        schemas: Vec::new(),
        schema_data: HashMap::new(),
        channels: Vec::new(),
        channel_index: HashMap::new(),
        metadata: Vec::new(),
        attachments: Vec::new(),
        chunk_count: 0,
        compressions: Vec::new(),
        has_summary: false,
        message_count: 0,
        orphan_messages: 0,
        problems: Vec::new(),
        file_size_bytes: 0,
        in_summary: false,
        layout: FileLayout::default(),
        last_channel: None,
        chunk_buf: Vec::new(),
        zstd: None,
        max_record_bytes: config.0.max_record_bytes,
    };
    let mut reader = RecordReader::new(input, config.0.max_record_bytes);
    let framed = (|| -> Result<(), Stop> {
        reader.start_magic()?;
        loop {
            let (opcode, len) = reader.header()?;
            // Message indexes are not used (the scan reads in order): skipped, unless they
            // are part of the summary section, whose CRC covers them.
            if opcode == op::MESSAGE_INDEX && !state.layout.hashing() {
                reader.skip_body(len)?;
                state.layout.skipped(len);
                continue;
            }
            let data = reader.body(len)?;
            if opcode == op::DATA_END || opcode == op::FOOTER {
                // The `mcap` linear reader's parse of these two (a body too short is an error).
                mcap::parse_record(opcode, data)?;
            }
            state.layout.record(opcode, data);
            state
                .record(opcode, data, config, mode)
                .map_err(Stop::Log)?;
            if mode == Mode::Stream {
                state.drain(&mut sink, false).map_err(Stop::Log)?;
            }
            if opcode == op::FOOTER {
                return reader.end_magic();
            }
        }
    })();
    match framed {
        Ok(()) => {}
        Err(Stop::Log(err)) => return Err(err),
        Err(Stop::Mcap(err)) => {
            if reader.input_bytes == 0 {
                return Err(LogError::EmptyFile);
            }
            let magic_ok = mcap::MAGIC.starts_with(reader.head());
            return Err(match LogError::from_mcap(err) {
                LogError::Truncated if !magic_ok => LogError::NotMcap,
                other => other,
            });
        }
    }
    state.file_size_bytes = reader.consumed;
    state.settle();
    if mode == Mode::Stream {
        state.drain(&mut sink, true)?;
    }
    let problems = state.layout.problems(state.file_size_bytes);
    state.problems.extend(problems);
    Ok(state)
}

/// Where the top-level records lie, to check the footer's summary offsets and CRC.
///
/// The record reader hands out every top-level record whole (chunks too) or says how long
/// the one it skipped was, and MCAP has no bytes between records, so the records' sizes
/// give their offsets exactly.
#[derive(Default)]
struct FileLayout {
    /// Offset of the next record (after the 8-byte magic).
    offset: u64,
    /// Offset just after the Data End record: where the summary section starts.
    summary_at: Option<u64>,
    /// CRC of the bytes from `summary_at` on, while they are being read.
    hasher: Option<crc32fast::Hasher>,
    /// Footer: its offset, summary start, summary offset start, stored and computed CRC.
    footer: Option<(u64, u64, u64, u32, Option<u32>)>,
}

impl FileLayout {
    fn record(&mut self, opcode: u8, data: &[u8]) {
        if self.offset == 0 {
            self.offset = mcap::MAGIC.len() as u64;
        }
        let len = (data.len() as u64).to_le_bytes();
        if opcode == op::FOOTER {
            if let Ok((start, offsets, crc)) = records::footer_crc(data) {
                let computed = self.hasher.take().map(|mut h| {
                    h.update(&[opcode]);
                    h.update(&len);
                    h.update(&data[..16]);
                    h.finalize()
                });
                self.footer = Some((self.offset, start, offsets, crc, computed));
            }
        } else if let Some(h) = self.hasher.as_mut() {
            h.update(&[opcode]);
            h.update(&len);
            h.update(data);
        }
        self.offset += 9 + data.len() as u64;
        if opcode == op::DATA_END {
            self.summary_at = Some(self.offset);
            self.hasher = Some(crc32fast::Hasher::new());
        }
    }

    /// Whether the bytes of the records are hashed (those of the summary section).
    fn hashing(&self) -> bool {
        self.hasher.is_some()
    }

    /// A record of the data section whose body of `len` bytes was skipped.
    fn skipped(&mut self, len: usize) {
        if self.offset == 0 {
            self.offset = mcap::MAGIC.len() as u64;
        }
        self.offset += 9 + len as u64;
    }

    /// What is wrong with the footer's pointers and the summary CRC of a `total`-byte file.
    fn problems(&self, total: u64) -> Vec<String> {
        let mut problems = Vec::new();
        let Some((footer_at, start, offsets, crc, computed)) = self.footer else {
            return problems;
        };
        let past_end = |what: &str, value: u64| {
            format!(
                "the footer's {what} ({value}) points past the end of the file ({total} bytes); indexed readers cannot find the summary (this file reads in order)"
            )
        };
        if start != 0 {
            if start >= total {
                problems.push(past_end("summary start", start));
            } else if self.summary_at != Some(start) || start > footer_at {
                problems.push(format!(
                    "the footer's summary start ({start}) does not point at the summary section{}; indexed readers may misread this file",
                    match self.summary_at {
                        Some(e) if e < footer_at => format!(", which starts at byte {e}"),
                        _ => " (the file has none)".to_owned(),
                    }
                ));
            }
        }
        if offsets != 0 {
            if offsets >= total {
                problems.push(past_end("summary offset section start", offsets));
            } else if self.summary_at.is_none_or(|e| offsets < e) || offsets >= footer_at {
                problems.push(format!(
                    "the footer's summary offset section start ({offsets}) is not inside the summary section; indexed readers may misread this file"
                ));
            }
        }
        if let Some(computed) = computed {
            if crc != 0 && crc != computed {
                problems.push(format!(
                    "the summary section's CRC is wrong (the footer says {crc:#010x}, its bytes give {computed:#010x}): the summary or the footer is corrupt, and readers that check it refuse the file"
                ));
            }
        }
        problems
    }
}

impl Scan {
    fn record(
        &mut self,
        opcode: u8,
        data: &[u8],
        config: &ValidReadConfig,
        mode: Mode,
    ) -> Result<(), LogError> {
        match opcode {
            op::MESSAGE => self.message(data),
            op::CHUNK => self.chunk(data, config, mode)?,
            op::HEADER => {
                let (profile, library) = records::header(data)?;
                self.profile = Some(profile);
                self.library = Some(library);
            }
            op::SCHEMA => {
                let (id, name, encoding, data) = records::schema(data)?;
                if id != 0 && !self.schema_data.contains_key(&id) {
                    self.schemas.push(SchemaInfo {
                        id,
                        name: name.clone(),
                        encoding: encoding.clone(),
                        size_bytes: data.len() as u64,
                    });
                    self.schema_data.insert(id, (name, encoding, data.to_vec()));
                }
            }
            op::CHANNEL => {
                let c = records::channel(data)?;
                self.channel(c, config, mode);
            }
            op::METADATA => {
                let (name, entries) = records::metadata(data)?;
                self.metadata.push(MetadataRecord { name, entries });
            }
            op::ATTACHMENT => self.attachments.push(parse_attachment(data)?),
            op::CHUNK_INDEX => {
                let compression = records::chunk_index_compression(data)?;
                self.chunk_count += 1;
                let name = if compression.is_empty() {
                    "none".to_owned()
                } else {
                    compression
                };
                if !self.compressions.contains(&name) {
                    self.compressions.push(name);
                }
            }
            op::DATA_END => self.in_summary = true,
            op::FOOTER => self.has_summary = records::footer(data)?.0 != 0,
            _ => {}
        }
        Ok(())
    }

    /// Decodes a whole chunk at once and walks its records with bounds checks.
    ///
    /// Whole-chunk decoding replaces the `mcap` sans-io reader's record-by-record streaming
    /// decompression, which is several times slower for small messages and whose
    /// uncompressed-chunk path panics on a record longer than its chunk (found by fuzzing).
    fn chunk(&mut self, data: &[u8], config: &ValidReadConfig, mode: Mode) -> Result<(), LogError> {
        let mut c = records::Cur::new(data, "chunk");
        c.take(16)?; // message start and end time
        let uncompressed_size = c.u64()?;
        let crc = c.u32()?;
        let compression = c.string()?;
        let compressed_size = c.u64()?;
        let compressed = c.take(usize::try_from(compressed_size).unwrap_or(usize::MAX))?;
        let size = usize::try_from(uncompressed_size)
            .ok()
            .filter(|&n| n <= self.max_record_bytes)
            .ok_or_else(|| LogError::MalformedRecord {
                record: "chunk",
                reason: format!(
                    "uncompressed size {uncompressed_size} exceeds the {} byte limit",
                    self.max_record_bytes
                ),
            })?;
        let mut buf = std::mem::take(&mut self.chunk_buf);
        buf.clear();
        let records: &[u8] = match compression.as_str() {
            // Stored as they are: walked in place, without a copy.
            "" => compressed,
            "zstd" => {
                if self.zstd.is_none() {
                    self.zstd = Some(
                        zstd::bulk::Decompressor::new()
                            .map_err(|e| LogError::io("creating a zstd decoder", e))?,
                    );
                }
                buf.reserve(size);
                let dec = self.zstd.as_mut().ok_or(LogError::Truncated)?;
                dec.decompress_to_buffer(compressed, &mut buf)
                    .map_err(|e| LogError::MalformedRecord {
                        record: "chunk",
                        reason: format!("zstd data do not decode: {e}"),
                    })?;
                &buf
            }
            other => {
                return Err(LogError::UnsupportedCompression {
                    compression: other.to_owned(),
                })
            }
        };
        if records.len() != size {
            return Err(LogError::MalformedRecord {
                record: "chunk",
                reason: format!(
                    "decodes to {} bytes, its header says {uncompressed_size}",
                    records.len()
                ),
            });
        }
        if crc != 0 {
            let calculated = crc32fast::hash(records);
            if calculated != crc {
                return Err(LogError::Mcap {
                    source: mcap::McapError::BadChunkCrc {
                        saved: crc,
                        calculated,
                    },
                });
            }
        }
        let mut pos = 0usize;
        let result = (|| {
            while pos < records.len() {
                let head = records
                    .get(pos..pos + 9)
                    .ok_or_else(|| LogError::MalformedRecord {
                        record: "chunk",
                        reason: "ends inside a record header".to_owned(),
                    })?;
                let opcode = head[0];
                let mut l = [0u8; 8];
                l.copy_from_slice(&head[1..9]);
                let len = u64::from_le_bytes(l);
                let start = pos + 9;
                let end = usize::try_from(len)
                    .ok()
                    .and_then(|n| start.checked_add(n))
                    .filter(|&e| e <= records.len())
                    .ok_or_else(|| LogError::MalformedRecord {
                        record: "chunk",
                        reason: format!("a record of {len} bytes runs past the end of its chunk"),
                    })?;
                if opcode == op::MESSAGE {
                    let run = self.fixed_run(&records[pos..]);
                    if run > 0 {
                        pos += run;
                        continue;
                    }
                }
                if opcode != op::CHUNK {
                    self.record(opcode, &records[start..end], config, mode)?;
                }
                pos = end;
            }
            Ok(())
        })();
        self.chunk_buf = buf;
        self.settle();
        result
    }

    /// Takes the run of per-sample CDR messages at the start of `records` (the decoded bytes
    /// of a chunk) in bulk, when they all belong to the channel of the previous
    /// message, have its fixed record length and decode by its fixed-offset path; returns the
    /// bytes consumed (0 when the first record does not qualify, which leaves it to
    /// [`Scan::record`]). The outcome is that of [`Scan::message`] on each record.
    fn fixed_run(&mut self, records: &[u8]) -> usize {
        /// Record header (opcode, length) and message header (channel, sequence, two times).
        const HEAD: usize = 9 + 22;
        let Some((channel_id, idx)) = self.last_channel else {
            return 0;
        };
        let ch = &mut self.channels[idx];
        let Some(acc) = ch.acc.as_mut() else {
            return 0;
        };
        let d = &mut acc.data;
        let Some(fast) = d.fast else {
            return 0;
        };
        if d.failure.is_some() || d.volt.is_some() {
            return 0;
        }
        let payload_len = fast.min_len();
        let record_len = HEAD + payload_len;
        let mut head = [0u8; 11];
        head[0] = op::MESSAGE;
        head[1..9].copy_from_slice(&((22 + payload_len) as u64).to_le_bytes());
        head[9..11].copy_from_slice(&channel_id.to_le_bytes());
        let taken = records
            .chunks_exact(record_len)
            .take_while(|r| r[..11] == head && fast.decodes(&r[HEAD..]))
            .count();
        if taken == 0 {
            return 0;
        }
        let run = records[..taken * record_len].chunks_exact(record_len);
        let log_time = |r: &[u8]| {
            let mut lt = [0u8; 8];
            lt.copy_from_slice(&r[15..23]);
            u64::from_le_bytes(lt)
        };
        let (first_time, last_time) = (
            log_time(&records[..record_len]),
            log_time(&records[(taken - 1) * record_len..]),
        );
        d.times.extend(run.clone().map(log_time));
        for (k, col) in d.samples.iter_mut().enumerate() {
            col.extend(run.clone().map(|r| fast.phase(&r[HEAD..], k)));
        }
        d.pushed_unchecked(taken);
        self.message_count += taken as u64;
        ch.message_count += taken as u64;
        if ch.first_log_time_ns.is_none() {
            ch.first_log_time_ns = Some(first_time);
        }
        ch.last_log_time_ns = Some(last_time);
        taken * record_len
    }

    /// Hands the streamed channel's samples to `sink` once [`DRAIN_AT`] are held, or all of
    /// them when `all` (end of file); nothing after a decoding failure.
    fn drain(
        &mut self,
        sink: &mut impl FnMut(crate::SampleBatch<'_>) -> Result<(), LogError>,
        all: bool,
    ) -> Result<(), LogError> {
        let Some(acc) = self.streamed.and_then(|i| self.channels[i].acc.as_mut()) else {
            return Ok(());
        };
        let d = &mut acc.data;
        if d.failure.is_some() || d.times.is_empty() || (!all && d.times.len() < DRAIN_AT) {
            return Ok(());
        }
        d.settle();
        self.handed_out = true;
        // The rate `read::finish` will report: the source that set the nominal period.
        let declared_rate_hz = match d.timing.period_source() {
            Some(PeriodSource::BlockField) => d.block_rate_hz,
            Some(PeriodSource::ChannelMetadata) => d.declared_rate_hz,
            _ => None,
        };
        let [a, b, c] = &d.samples;
        let [va, vb, vc] = &d.volts;
        sink(crate::SampleBatch {
            first_index: d.count - d.times.len() as u64,
            time_ns: &d.times,
            ia: a,
            ib: b,
            ic: c,
            declared_rate_hz,
            voltages: d.volt.is_some().then_some([va.as_slice(), vb, vc]),
        })?;
        for s in d.samples.iter_mut().chain(&mut d.volts) {
            s.clear();
        }
        d.times.clear();
        Ok(())
    }

    /// Whether a [`Mode::Stream`] pass hands out the new candidate channel on `topic`: the
    /// first candidate, unless a candidate on the default topic comes before any sample was
    /// handed out (the reader would pick that one). Switching drops the samples held for the
    /// previous channel, which then is only checked.
    fn stream_this(&mut self, topic: &str, config: &ValidReadConfig) -> bool {
        let Some(current) = self.streamed else {
            self.streamed = Some(self.channels.len());
            return true;
        };
        let prefer = config.0.topic.is_none()
            && !self.handed_out
            && topic == model::DEFAULT_TOPIC
            && self.channels[current].topic != model::DEFAULT_TOPIC;
        if !prefer {
            return false;
        }
        if let Some(acc) = self.channels[current].acc.as_mut() {
            let d = &mut acc.data;
            d.settle();
            d.keep = false;
            for s in d.samples.iter_mut().chain(&mut d.volts) {
                s.clear();
            }
            d.times.clear();
        }
        self.streamed = Some(self.channels.len());
        true
    }

    /// Runs the pending checks of every channel.
    fn settle(&mut self) {
        for ch in &mut self.channels {
            if let Some(acc) = ch.acc.as_mut() {
                acc.data.settle();
            }
        }
    }

    fn channel(&mut self, c: records::ChannelRec, config: &ValidReadConfig, mode: Mode) {
        if self.channel_index.contains_key(&c.id) {
            return; // repeated in the summary section
        }
        let names = &config.0.fields;
        let decoder = if c.schema_id == 0 {
            Decoder::for_channel(None, &c.message_encoding, names)
        } else {
            match self.schema_data.get(&c.schema_id) {
                Some((name, encoding, data)) => {
                    Decoder::for_channel(Some((name, encoding, data)), &c.message_encoding, names)
                }
                None => Err(format!(
                    "its schema id {} is not defined before it",
                    c.schema_id
                )),
            }
        };
        let wanted = match &config.0.topic {
            Some(t) => *t == c.topic,
            None => true,
        };
        let declared_rate_hz = c
            .metadata
            .get(model::RATE_KEY)
            .and_then(|s| s.trim().parse::<f64>().ok())
            .filter(|r| model::check_rate(*r).is_ok());
        let acc = match (&decoder, wanted) {
            (Ok(d), true) => {
                let per_sample = matches!(d, Decoder::Cdr(_) | Decoder::Json(_));
                let announced = self.sizing.counts.get(&c.id).copied();
                let keep = match mode {
                    Mode::Keep => true,
                    Mode::Check => false,
                    Mode::Stream => self.stream_this(&c.topic, config),
                };
                let capacity = match (mode == Mode::Keep && per_sample, announced) {
                    (true, Some(n)) => n.min(self.sizing.budget),
                    _ => 0,
                };
                self.sizing.budget -= capacity;
                let mut timing = Timing::new(config.0.gap_factor, config.0.jitter_tolerance);
                if let Some(r) = declared_rate_hz {
                    timing.set_nominal(1e9 / r, PeriodSource::ChannelMetadata);
                }
                Some(Acc {
                    decoder: d.clone(),
                    data: AccData {
                        keep,
                        samples: std::array::from_fn(|_| reserved(capacity)),
                        times: reserved(capacity),
                        timing,
                        count: 0,
                        nonfinite: None,
                        nonfinite_count: 0,
                        failure: None,
                        declared_rate_hz,
                        block_rate_hz: None,
                        fast: match d {
                            Decoder::Cdr(plan) => codec::FixedF64::of(plan),
                            _ => None,
                        },
                        unchecked: 0,
                        volt: match d {
                            Decoder::Cdr(plan) => plan.fixed_f64_of(model::VOLTAGE_FIELDS),
                            _ => None,
                        },
                        volts: Default::default(),
                    },
                })
            }
            _ => None,
        };
        self.channel_index.insert(c.id, self.channels.len());
        self.channels.push(ChannelState {
            id: c.id,
            topic: c.topic,
            schema_id: c.schema_id,
            message_encoding: c.message_encoding,
            metadata: c.metadata,
            message_count: 0,
            first_log_time_ns: None,
            last_log_time_ns: None,
            decoder: decoder.map(|_| ()),
            acc,
        });
    }

    #[inline]
    fn message(&mut self, data: &[u8]) {
        // Message record: channel_id u16, sequence u32, log_time u64, publish_time u64, data.
        if data.len() < 22 {
            self.problems.push(format!(
                "a message record of {} bytes is too short",
                data.len()
            ));
            return;
        }
        let channel_id = u16::from_le_bytes([data[0], data[1]]);
        let mut lt = [0u8; 8];
        lt.copy_from_slice(&data[6..14]);
        let log_time = u64::from_le_bytes(lt);
        let payload = &data[22..];
        self.message_count += 1;
        let idx = match self.last_channel {
            Some((id, idx)) if id == channel_id => idx,
            _ => match self.channel_index.get(&channel_id) {
                Some(&idx) => {
                    self.last_channel = Some((channel_id, idx));
                    idx
                }
                None => {
                    self.orphan_messages += 1;
                    return;
                }
            },
        };
        let ch = &mut self.channels[idx];
        let index = ch.message_count;
        ch.message_count += 1;
        if ch.first_log_time_ns.is_none() {
            ch.first_log_time_ns = Some(log_time);
        }
        ch.last_log_time_ns = Some(log_time);
        let Some(acc) = ch.acc.as_mut() else {
            return;
        };
        let d = &mut acc.data;
        if d.failure.is_some() {
            return;
        }
        let bad = |reason: String| LogError::BadMessage {
            topic: ch.topic.clone(),
            index,
            log_time_ns: log_time,
            reason,
        };
        match &acc.decoder {
            Decoder::Cdr(plan) => {
                if let Some(v) = d.fast.and_then(|f| f.decode(payload)) {
                    d.push_unchecked(log_time, v);
                } else {
                    match codec::decode_cdr_sample(plan, payload) {
                        Ok(v) => d.sample(log_time, v),
                        Err(reason) => {
                            d.failure = Some(bad(reason));
                            return;
                        }
                    }
                }
                if let Some(volt) = d.volt {
                    match volt.decode(payload) {
                        Some(v) => d.push_volts(v),
                        None => {
                            d.failure = Some(bad(format!(
                                "the voltage fields need {} bytes, the message has {}",
                                volt.min_len(),
                                payload.len()
                            )))
                        }
                    }
                }
            }
            Decoder::Json(names) => match codec::decode_json_sample(names, payload) {
                Ok(v) => d.sample(log_time, v),
                Err(reason) => d.failure = Some(bad(reason)),
            },
            Decoder::Block(plan) => {
                // The pending checks first: the block's samples are decoded straight after
                // the held ones, and dropped again unless the block and its rate are valid.
                d.settle();
                let held = d.times.len();
                let keep_first = |d: &mut AccData, n: usize| {
                    for col in &mut d.samples {
                        col.truncate(held + n);
                    }
                };
                let rate = match codec::decode_cdr_block_into(plan, payload, &mut d.samples) {
                    Ok((rate, _)) => rate,
                    Err(reason) => {
                        keep_first(d, 0);
                        d.failure = Some(bad(reason));
                        return;
                    }
                };
                if model::check_rate(rate).is_err() {
                    keep_first(d, 0);
                    d.failure = Some(bad(format!(
                        "sample_rate_hz is {rate}; it must be finite, > 0 and ≤ 1e9"
                    )));
                    return;
                }
                match d.block_rate_hz {
                    None => {
                        d.block_rate_hz = Some(rate);
                        d.timing.set_nominal(1e9 / rate, PeriodSource::BlockField);
                    }
                    Some(first) if first.to_bits() != rate.to_bits() => {
                        keep_first(d, 0);
                        d.failure = Some(LogError::RateChanges {
                            first_hz: first,
                            other_hz: rate,
                            index,
                        });
                        return;
                    }
                    Some(_) => {}
                }
                // Checked later, in order, as the per-sample fast path is.
                let clock = model::SampleClock::new(log_time, rate);
                let n = d.samples[0].len() - held;
                if let Some(times) = clock.exact_times(n as u64) {
                    d.times.extend(times);
                    d.pushed_unchecked(n);
                } else {
                    // Up to the first sample whose time overflows, if one does.
                    let mut timed = 0;
                    while let Some(t) = (timed < n).then(|| clock.time_ns(timed as u64)).flatten() {
                        d.times.push(t);
                        timed += 1;
                    }
                    keep_first(d, timed);
                    d.pushed_unchecked(timed);
                    if timed < n {
                        d.settle();
                        d.failure = Some(bad("sample times overflow u64 ns".into()));
                    }
                }
            }
        }
    }
}

/// An empty vector with room for `n` elements, or none when that much memory is not to be
/// had (the capacity is only an optimisation).
fn reserved<T>(n: u64) -> Vec<T> {
    let mut v = Vec::new();
    if let Ok(n) = usize::try_from(n) {
        let _ = v.try_reserve_exact(n);
    }
    v
}

/// Parses an attachment record without trusting its lengths (the `mcap` crate's parser can
/// slice out of range on a malformed record).
fn parse_attachment(data: &[u8]) -> Result<AttachmentInfo, LogError> {
    let bad = |reason: &str| LogError::MalformedRecord {
        record: "attachment",
        reason: reason.to_owned(),
    };
    let mut pos = 0usize;
    let mut take = |n: usize| -> Result<&[u8], LogError> {
        let end = pos
            .checked_add(n)
            .filter(|&e| e <= data.len())
            .ok_or_else(|| bad("a length runs past the end of the record"))?;
        let s = &data[pos..end];
        pos = end;
        Ok(s)
    };
    let u64_at = |b: &[u8]| u64::from_le_bytes(b.try_into().unwrap_or([0; 8]));
    let u32_at = |b: &[u8]| u32::from_le_bytes(b.try_into().unwrap_or([0; 4]));
    let log_time_ns = u64_at(take(8)?);
    let _create_time = take(8)?;
    let name_len = u32_at(take(4)?) as usize;
    let name = String::from_utf8_lossy(take(name_len)?).into_owned();
    let media_len = u32_at(take(4)?) as usize;
    let media_type = String::from_utf8_lossy(take(media_len)?).into_owned();
    let size_bytes = u64_at(take(8)?);
    let size = usize::try_from(size_bytes).map_err(|_| bad("data length too large"))?;
    take(size)?;
    take(4)?; // crc
    Ok(AttachmentInfo {
        name,
        media_type,
        size_bytes,
        log_time_ns,
    })
}
