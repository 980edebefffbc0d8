//! A small MCAP writer for one-channel current logs: the records of the
//! [MCAP spec](https://mcap.dev/spec) that our files hold, with whole-chunk compression.
//!
//! It is kept instead of the `mcap` crate's `Writer` because it is faster on our records:
//! `cargo bench --bench writer` times both on the same 60 s log and checks that the files
//! read back identically (figures in docs/results.md, "Writing logs"). The `mcap` writer
//! passes every record field through a CRC and a streaming zstd call and every message
//! index entry through a map, and takes no zstd level below 1. Here a chunk's records are
//! appended to one buffer (a run of fixed-size messages in one pass,
//! [`McapOut::fixed_messages`]), its CRC taken once and compressed in one zstd call with a
//! reused context, optionally on a thread of its own ([`Background`]), then written with
//! its message index; the summary (schemas, channels, statistics, metadata and chunk
//! indexes, summary offsets) and the footer follow the spec.
//!
//! File layout: magic, Header, Schema, Channel, (Metadata | Chunk + Message Index)*,
//! Data End (with the data section CRC), summary groups, Summary Offsets, Footer (with the
//! summary CRC), magic.

use std::collections::BTreeMap;
use std::io::Write;

use mcap::records::op;

use crate::LogError;

/// Compression name of zstd chunks.
const ZSTD: &str = "zstd";

/// Appends MCAP primitives to a byte buffer.
trait Put {
    fn u8(&mut self, v: u8);
    fn u16(&mut self, v: u16);
    fn u32(&mut self, v: u32);
    fn u64(&mut self, v: u64);
    fn str(&mut self, s: &str);
    fn bytes32(&mut self, b: &[u8]);
    fn map(&mut self, m: &BTreeMap<String, String>);
    /// Opcode and a placeholder length; returns where the length goes.
    fn open(&mut self, opcode: u8) -> usize;
    /// Fills the length left by [`open`](Put::open).
    fn close(&mut self, at: usize);
}

impl Put for Vec<u8> {
    fn u8(&mut self, v: u8) {
        self.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.bytes32(s.as_bytes());
    }
    fn bytes32(&mut self, b: &[u8]) {
        self.u32(b.len() as u32);
        self.extend_from_slice(b);
    }
    fn map(&mut self, m: &BTreeMap<String, String>) {
        let at = self.len();
        self.u32(0);
        for (k, v) in m {
            self.str(k);
            self.str(v);
        }
        let n = (self.len() - at - 4) as u32;
        self[at..at + 4].copy_from_slice(&n.to_le_bytes());
    }
    fn open(&mut self, opcode: u8) -> usize {
        self.push(opcode);
        self.u64(0);
        self.len()
    }
    fn close(&mut self, at: usize) {
        let n = (self.len() - at) as u64;
        self[at - 8..at].copy_from_slice(&n.to_le_bytes());
    }
}

/// A schema or channel kept for the summary.
struct Channel {
    id: u16,
    schema_id: u16,
    topic: String,
    message_encoding: String,
    metadata: BTreeMap<String, String>,
}

/// Writes an MCAP file front to back (no seeking).
pub(crate) struct McapOut<W: Write> {
    out: W,
    /// Bytes written so far (the offset of the next record).
    pos: u64,
    data_crc: crc32fast::Hasher,
    schemas: Vec<(u16, String, String, Vec<u8>)>,
    channels: Vec<Channel>,
    /// Encoded Metadata Index records.
    metadata_index: Vec<u8>,
    metadata_count: u32,
    /// Encoded Chunk Index records.
    chunk_index: Vec<u8>,
    chunk_count: u32,
    message_count: u64,
    channel_counts: BTreeMap<u16, u64>,
    time_bounds: Option<(u64, u64)>,
    // The open chunk.
    chunk: Vec<u8>,
    chunk_bounds: Option<(u64, u64)>,
    /// Message index entries of the open chunk, per channel: (log time, offset) as bytes.
    chunk_entries: Entries,
    chunk_target: usize,
    /// The chunk compressor; `None` writes uncompressed chunks (or compresses them on the
    /// [`background`](Self::background) thread).
    zstd: Option<zstd::bulk::Compressor<'static>>,
    /// The thread that compresses chunks while the next one fills, if asked for.
    background: Option<Background>,
    compressed: Vec<u8>,
    scratch: Vec<u8>,
}

fn io(e: std::io::Error) -> LogError {
    LogError::io("writing the MCAP file", e)
}

impl<W: Write> McapOut<W> {
    /// Writes the magic and the Header record.
    ///
    /// With `background`, zstd chunks are compressed on a thread of their own (see
    /// [`Background`]); the bytes written are the same.
    pub(crate) fn new(
        out: W,
        library: &str,
        zstd_level: Option<i32>,
        chunk_target_bytes: usize,
        background: bool,
    ) -> Result<Self, LogError> {
        let mut zstd = zstd_level
            .map(zstd::bulk::Compressor::new)
            .transpose()
            .map_err(|e| LogError::io("creating a zstd encoder", e))?;
        let background = match zstd.take() {
            Some(z) if background => Some(Background::start(z)?),
            z => {
                zstd = z;
                None
            }
        };
        let mut w = Self {
            out,
            pos: 0,
            data_crc: crc32fast::Hasher::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            metadata_index: Vec::new(),
            metadata_count: 0,
            chunk_index: Vec::new(),
            chunk_count: 0,
            message_count: 0,
            channel_counts: BTreeMap::new(),
            time_bounds: None,
            chunk: Vec::with_capacity(chunk_target_bytes + 4096),
            chunk_bounds: None,
            chunk_entries: Vec::new(),
            chunk_target: chunk_target_bytes,
            zstd,
            background,
            compressed: Vec::new(),
            scratch: Vec::new(),
        };
        let mut b = mcap::MAGIC.to_vec();
        let at = b.open(op::HEADER);
        b.str(""); // profile
        b.str(library);
        b.close(at);
        w.emit(&b)?;
        Ok(w)
    }

    /// Writes bytes of the data section.
    fn emit(&mut self, bytes: &[u8]) -> Result<(), LogError> {
        self.data_crc.update(bytes);
        self.out.write_all(bytes).map_err(io)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Writes a Schema record; ids count from 1.
    pub(crate) fn add_schema(
        &mut self,
        name: &str,
        encoding: &str,
        data: &[u8],
    ) -> Result<u16, LogError> {
        let id = self.schemas.len() as u16 + 1;
        let mut b = std::mem::take(&mut self.scratch);
        b.clear();
        schema_record(&mut b, id, name, encoding, data);
        let r = self.emit(&b);
        self.scratch = b;
        r?;
        self.schemas
            .push((id, name.to_owned(), encoding.to_owned(), data.to_vec()));
        Ok(id)
    }

    /// Writes a Channel record; ids count from 1, like the `mcap` crate's.
    pub(crate) fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<u16, LogError> {
        let c = Channel {
            id: self.channels.len() as u16 + 1,
            schema_id,
            topic: topic.to_owned(),
            message_encoding: message_encoding.to_owned(),
            metadata: metadata.clone(),
        };
        let mut b = std::mem::take(&mut self.scratch);
        b.clear();
        channel_record(&mut b, &c);
        let r = self.emit(&b);
        self.scratch = b;
        r?;
        let id = c.id;
        self.channels.push(c);
        Ok(id)
    }

    /// Writes a Metadata record (after closing the open chunk) and indexes it.
    pub(crate) fn write_metadata(
        &mut self,
        name: &str,
        entries: &BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.finish_chunk()?;
        self.drain()?;
        let mut b = std::mem::take(&mut self.scratch);
        b.clear();
        let at = b.open(op::METADATA);
        b.str(name);
        b.map(entries);
        b.close(at);
        let offset = self.pos;
        let r = self.emit(&b);
        let length = b.len() as u64;
        self.scratch = b;
        r?;
        let m = &mut self.metadata_index;
        let at = m.open(op::METADATA_INDEX);
        m.u64(offset);
        m.u64(length);
        m.str(name);
        m.close(at);
        self.metadata_count += 1;
        Ok(())
    }

    /// Appends a Message record to the open chunk (closing it first when full).
    #[inline(always)]
    pub(crate) fn message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), LogError> {
        if self.chunk.len() >= self.chunk_target {
            self.finish_chunk()?;
        }
        let offset = self.chunk.len() as u64;
        let mut head = [0u8; 31];
        head[0] = op::MESSAGE;
        head[1..9].copy_from_slice(&(22 + data.len() as u64).to_le_bytes());
        head[9..11].copy_from_slice(&channel_id.to_le_bytes());
        head[11..15].copy_from_slice(&sequence.to_le_bytes());
        head[15..23].copy_from_slice(&log_time.to_le_bytes());
        head[23..31].copy_from_slice(&publish_time.to_le_bytes());
        self.chunk.extend_from_slice(&head);
        self.chunk.extend_from_slice(data);
        let entries = entries_of(&mut self.chunk_entries, channel_id);
        let mut entry = [0u8; 16];
        entry[..8].copy_from_slice(&log_time.to_le_bytes());
        entry[8..].copy_from_slice(&offset.to_le_bytes());
        entries.extend_from_slice(&entry);
        self.chunk_bounds = Some(match self.chunk_bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        Ok(())
    }

    /// Appends `n` Message records of `L`-byte payloads to the open chunks, in one pass:
    /// `next(j)` gives the log (= publish) time and payload of message `j`, whose sequence
    /// number is `first_sequence + j`. The bytes are those of `n` calls of
    /// [`message`](Self::message): a chunk still closes before the first message that finds
    /// it at or past its target size. Times must not decrease (those of a uniform clock).
    ///
    /// Per message it costs two copies into reserved buffers (record and index entry), with
    /// the channel's entry list, the space check and the chunk's time bounds taken once per
    /// run of messages that fit in the chunk (docs/design.md §8, "Writing").
    pub(crate) fn fixed_messages<const L: usize>(
        &mut self,
        channel_id: u16,
        first_sequence: u32,
        n: usize,
        mut next: impl FnMut(usize) -> (u64, [u8; L]),
    ) -> Result<(), LogError> {
        let record = 31 + L;
        let mut j = 0;
        while j < n {
            if self.chunk.len() >= self.chunk_target {
                self.finish_chunk()?;
            }
            // Messages that start below the target: the last of them may end past it.
            let room = (self.chunk_target - self.chunk.len()).div_ceil(record);
            let k = room.min(n - j);
            let mut offset = self.chunk.len() as u64;
            self.chunk.reserve(k * record);
            let entries = entries_of(&mut self.chunk_entries, channel_id);
            entries.reserve(k * 16);
            let mut head = [0u8; 31];
            head[0] = op::MESSAGE;
            head[1..9].copy_from_slice(&(22 + L as u64).to_le_bytes());
            head[9..11].copy_from_slice(&channel_id.to_le_bytes());
            let (mut first, mut last) = (u64::MAX, 0);
            for i in j..j + k {
                let (t, data) = next(i);
                head[11..15].copy_from_slice(&first_sequence.wrapping_add(i as u32).to_le_bytes());
                head[15..23].copy_from_slice(&t.to_le_bytes());
                head[23..31].copy_from_slice(&t.to_le_bytes());
                let mut entry = [0u8; 16];
                entry[..8].copy_from_slice(&t.to_le_bytes());
                entry[8..].copy_from_slice(&offset.to_le_bytes());
                entries.extend_from_slice(&entry);
                self.chunk.extend_from_slice(&head);
                self.chunk.extend_from_slice(&data);
                offset += record as u64;
                first = first.min(t);
                last = last.max(t);
            }
            if k > 0 {
                self.chunk_bounds = Some(match self.chunk_bounds {
                    None => (first, last),
                    Some((a, b)) => (a.min(first), b.max(last)),
                });
            }
            j += k;
        }
        Ok(())
    }
}

/// The message index entries of the open chunk for `channel_id` in `list`, kept last in it
/// (a chunk of one channel finds them at once).
fn entries_of(list: &mut Entries, channel_id: u16) -> &mut Vec<u8> {
    if list.last().is_none_or(|(id, _)| *id != channel_id) {
        let i = match list.iter().position(|(id, _)| *id == channel_id) {
            Some(i) => i,
            None => {
                list.push((channel_id, Vec::new()));
                list.len() - 1
            }
        };
        let n = list.len();
        list.swap(i, n - 1);
    }
    let n = list.len();
    &mut list[n - 1].1
}

impl<W: Write> McapOut<W> {
    /// Closes the open chunk: compresses and writes it, its message indexes, and indexes it;
    /// with a [`Background`] compressor, hands it over instead and writes the chunk before
    /// it once that one is compressed (one chunk compresses while the next fills).
    pub(crate) fn finish_chunk(&mut self) -> Result<(), LogError> {
        let Some(bounds) = self.chunk_bounds.take() else {
            return Ok(()); // no messages
        };
        if let Some(bg) = self.background.as_mut() {
            let fill = bg
                .spare_records
                .pop()
                .unwrap_or_else(|| Vec::with_capacity(self.chunk_target + 4096));
            let records = std::mem::replace(&mut self.chunk, fill);
            let entries = std::mem::replace(
                &mut self.chunk_entries,
                bg.spare_entries.pop().unwrap_or_default(),
            );
            bg.send(records, bounds, entries)?;
            if bg.in_flight() > 1 {
                self.write_compressed()?;
            }
            return Ok(());
        }
        let records = std::mem::take(&mut self.chunk);
        let mut entries = std::mem::take(&mut self.chunk_entries);
        let crc = crc32fast::hash(&records);
        let r = match self.zstd.as_mut() {
            Some(zstd) => {
                let mut packed = std::mem::take(&mut self.compressed);
                let r = compress(zstd, &records, &mut packed).and_then(|()| {
                    self.write_chunk(bounds, &records, crc, ZSTD, &packed, &mut entries)
                });
                self.compressed = packed;
                r
            }
            // Uncompressed chunks are written straight from the chunk buffer.
            None => self.write_chunk(bounds, &records, crc, "", &records, &mut entries),
        };
        self.chunk = records;
        self.chunk.clear();
        self.chunk_entries = entries;
        r
    }

    /// Writes the oldest chunk the background compressor holds, once it is compressed, and
    /// recycles its buffers.
    fn write_compressed(&mut self) -> Result<(), LogError> {
        let Some(bg) = self.background.as_mut() else {
            return Ok(());
        };
        let (done, bounds, mut entries) = bg.receive()?;
        let packed = done
            .packed
            .map_err(|e| LogError::io("compressing a chunk with zstd", e))?;
        let r = self.write_chunk(bounds, &done.records, done.crc, ZSTD, &packed, &mut entries);
        if let Some(bg) = self.background.as_mut() {
            bg.recycle(done.records, packed, entries);
        }
        r
    }

    /// Writes every chunk still with the background compressor, in order.
    fn drain(&mut self) -> Result<(), LogError> {
        while self
            .background
            .as_ref()
            .is_some_and(|bg| bg.in_flight() > 0)
        {
            self.write_compressed()?;
        }
        Ok(())
    }

    /// Writes one closed chunk (`records` uncompressed, `stored` as stored, `compression` its
    /// name), then its message indexes (`entries`, per channel, cleared after), and adds its
    /// Chunk Index record.
    fn write_chunk(
        &mut self,
        (start, end): (u64, u64),
        records: &[u8],
        crc: u32,
        compression: &str,
        stored: &[u8],
        entries: &mut [(u16, Vec<u8>)],
    ) -> Result<(), LogError> {
        let chunk_offset = self.pos;
        let mut b = std::mem::take(&mut self.scratch);
        b.clear();
        let at = b.open(op::CHUNK);
        b.u64(start);
        b.u64(end);
        b.u64(records.len() as u64);
        b.u32(crc);
        b.str(compression);
        b.u64(stored.len() as u64);
        let head_len = b.len();
        // The stored bytes are written straight from their buffer.
        let record_len = (head_len - at + stored.len()) as u64;
        b[at - 8..at].copy_from_slice(&record_len.to_le_bytes());
        let mut r = self.emit(&b);
        if r.is_ok() {
            r = self.emit(stored);
        }
        let chunk_length = self.pos - chunk_offset;
        // Message indexes, one per channel, in channel id order.
        entries.sort_by_key(|(id, _)| *id);
        let index_start = self.pos;
        let mut index_offsets = BTreeMap::new();
        for (id, entries) in entries.iter() {
            if r.is_err() {
                break;
            }
            // The record's head, then its entries straight from their buffer (no copy).
            let mut head = [0u8; 15];
            head[0] = op::MESSAGE_INDEX;
            head[1..9].copy_from_slice(&(6 + entries.len() as u64).to_le_bytes());
            head[9..11].copy_from_slice(&id.to_le_bytes());
            head[11..15].copy_from_slice(&(entries.len() as u32).to_le_bytes());
            index_offsets.insert(*id, self.pos);
            r = self.emit(&head).and_then(|()| self.emit(entries));
            let count = (entries.len() / 16) as u64;
            *self.channel_counts.entry(*id).or_insert(0) += count;
            self.message_count += count;
        }
        self.scratch = b;
        r?;
        let c = &mut self.chunk_index;
        let at = c.open(op::CHUNK_INDEX);
        c.u64(start);
        c.u64(end);
        c.u64(chunk_offset);
        c.u64(chunk_length);
        c.u32((index_offsets.len() * 10) as u32);
        for (id, offset) in &index_offsets {
            c.u16(*id);
            c.u64(*offset);
        }
        c.u64(self.pos - index_start);
        c.str(compression);
        c.u64(stored.len() as u64);
        c.u64(records.len() as u64);
        c.close(at);
        self.chunk_count += 1;
        self.time_bounds = Some(match self.time_bounds {
            None => (start, end),
            Some((a, b)) => (a.min(start), b.max(end)),
        });
        for (_, e) in entries.iter_mut() {
            e.clear();
        }
        Ok(())
    }

    /// Writes the last chunk, Data End, the summary and the footer; returns the stream.
    pub(crate) fn finish(mut self) -> Result<W, LogError> {
        self.finish_chunk()?;
        self.drain()?;
        let mut b = Vec::new();
        let at = b.open(op::DATA_END);
        b.u32(self.data_crc.clone().finalize());
        b.close(at);
        self.out.write_all(&b).map_err(io)?;
        let summary_start = self.pos + b.len() as u64;

        // Summary groups, each followed by its Summary Offset.
        let mut s = Vec::new();
        let mut offsets = Vec::new();
        let mut group = |s: &mut Vec<u8>, opcode: u8, start: usize| {
            if s.len() > start {
                offsets.push((opcode, start, s.len() - start));
            }
        };
        let g = s.len();
        for (id, name, encoding, data) in &self.schemas {
            schema_record(&mut s, *id, name, encoding, data);
        }
        group(&mut s, op::SCHEMA, g);
        let g = s.len();
        for c in &self.channels {
            channel_record(&mut s, c);
        }
        group(&mut s, op::CHANNEL, g);
        let g = s.len();
        let at = s.open(op::STATISTICS);
        let (start, end) = self.time_bounds.unwrap_or((0, 0));
        s.u64(self.message_count);
        s.u16(self.schemas.len() as u16);
        s.u32(self.channels.len() as u32);
        s.u32(0); // attachments
        s.u32(self.metadata_count);
        s.u32(self.chunk_count);
        s.u64(start);
        s.u64(end);
        s.u32((self.channel_counts.len() * 10) as u32);
        for (id, n) in &self.channel_counts {
            s.u16(*id);
            s.u64(*n);
        }
        s.close(at);
        group(&mut s, op::STATISTICS, g);
        let g = s.len();
        s.extend_from_slice(&self.metadata_index);
        group(&mut s, op::METADATA_INDEX, g);
        let g = s.len();
        s.extend_from_slice(&self.chunk_index);
        group(&mut s, op::CHUNK_INDEX, g);
        let summary_offset_start = summary_start + s.len() as u64;
        for (opcode, start, len) in offsets {
            let at = s.open(op::SUMMARY_OFFSET);
            s.u8(opcode);
            s.u64(summary_start + start as u64);
            s.u64(len as u64);
            s.close(at);
        }
        // The summary CRC covers the footer's opcode and length too, so those go in first.
        let at = s.open(op::FOOTER);
        s[at - 8..at].copy_from_slice(&20u64.to_le_bytes());
        s.u64(summary_start);
        s.u64(summary_offset_start);
        let crc = crc32fast::hash(&s);
        s.u32(crc);
        s.extend_from_slice(mcap::MAGIC);
        self.out.write_all(&s).map_err(io)?;
        Ok(self.out)
    }
}

fn schema_record(b: &mut Vec<u8>, id: u16, name: &str, encoding: &str, data: &[u8]) {
    let at = b.open(op::SCHEMA);
    b.u16(id);
    b.str(name);
    b.str(encoding);
    b.bytes32(data);
    b.close(at);
}

fn channel_record(b: &mut Vec<u8>, c: &Channel) {
    let at = b.open(op::CHANNEL);
    b.u16(c.id);
    b.u16(c.schema_id);
    b.str(&c.topic);
    b.str(&c.message_encoding);
    b.map(&c.metadata);
    b.close(at);
}

/// Compresses `records` into `packed` (cleared first) in one zstd call.
fn compress(
    zstd: &mut zstd::bulk::Compressor<'static>,
    records: &[u8],
    packed: &mut Vec<u8>,
) -> Result<(), LogError> {
    packed.clear();
    packed.reserve(zstd::zstd_safe::compress_bound(records.len()));
    zstd.compress_to_buffer(records, packed)
        .map(|_| ())
        .map_err(|e| LogError::io("compressing a chunk with zstd", e))
}

/// Message index entries of a chunk: per channel, its (log time, offset) pairs as bytes.
type Entries = Vec<(u16, Vec<u8>)>;

/// A closed chunk back from the compression thread.
struct Compressed {
    /// The uncompressed records (for their length, and to be refilled).
    records: Vec<u8>,
    /// Their CRC-32.
    crc: u32,
    /// The zstd frame.
    packed: std::io::Result<Vec<u8>>,
}

/// A thread that takes the chunk CRC and the zstd compression off the caller's: a closed
/// chunk is handed over ([`send`](Self::send)) and the caller fills the next one meanwhile;
/// the chunk is written once the next one closes (or at a metadata record and at the end),
/// so at most two chunks are held and the file's bytes are those of the inline path (one
/// compressor, the same calls in the same order). docs/design.md §8, "Writing".
struct Background {
    jobs: Option<std::sync::mpsc::Sender<(Vec<u8>, Vec<u8>)>>,
    done: std::sync::mpsc::Receiver<Compressed>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// Time bounds and message index entries of the chunks handed over, oldest first.
    pending: std::collections::VecDeque<((u64, u64), Entries)>,
    spare_records: Vec<Vec<u8>>,
    spare_packed: Vec<Vec<u8>>,
    spare_entries: Vec<Entries>,
}

impl Background {
    fn start(mut zstd: zstd::bulk::Compressor<'static>) -> Result<Self, LogError> {
        let (jobs, work) = std::sync::mpsc::channel::<(Vec<u8>, Vec<u8>)>();
        let (finished, done) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("motordiag-log-zstd".into())
            .spawn(move || {
                for (records, mut packed) in work {
                    let crc = crc32fast::hash(&records);
                    packed.clear();
                    packed.reserve(zstd::zstd_safe::compress_bound(records.len()));
                    let packed = zstd
                        .compress_to_buffer(&records, &mut packed)
                        .map(|_| packed);
                    if finished
                        .send(Compressed {
                            records,
                            crc,
                            packed,
                        })
                        .is_err()
                    {
                        return; // the writer is gone
                    }
                }
            })
            .map_err(|e| LogError::io("starting the chunk compression thread", e))?;
        Ok(Self {
            jobs: Some(jobs),
            done,
            thread: Some(thread),
            pending: Default::default(),
            spare_records: Vec::new(),
            spare_packed: Vec::new(),
            spare_entries: Vec::new(),
        })
    }

    /// Chunks handed over and not yet written.
    fn in_flight(&self) -> usize {
        self.pending.len()
    }

    fn send(
        &mut self,
        records: Vec<u8>,
        bounds: (u64, u64),
        entries: Entries,
    ) -> Result<(), LogError> {
        let packed = self.spare_packed.pop().unwrap_or_default();
        self.jobs
            .as_ref()
            .and_then(|jobs| jobs.send((records, packed)).ok())
            .ok_or_else(stopped)?;
        self.pending.push_back((bounds, entries));
        Ok(())
    }

    /// The oldest chunk handed over, compressed, with its bounds and index entries.
    fn receive(&mut self) -> Result<(Compressed, (u64, u64), Entries), LogError> {
        let (bounds, entries) = self.pending.pop_front().ok_or_else(stopped)?;
        let done = self.done.recv().map_err(|_| stopped())?;
        Ok((done, bounds, entries))
    }

    fn recycle(&mut self, mut records: Vec<u8>, packed: Vec<u8>, entries: Entries) {
        records.clear();
        self.spare_records.push(records);
        self.spare_packed.push(packed);
        self.spare_entries.push(entries);
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        // Closing the queue ends the thread's loop once its chunk is done.
        drop(self.jobs.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The compression thread ended before its work did (it panicked).
fn stopped() -> LogError {
    LogError::io(
        "compressing a chunk with zstd",
        std::io::Error::other("the compression thread stopped"),
    )
}
