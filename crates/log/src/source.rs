//! The top-level records of an MCAP stream, in file order, with chunks whole.
//!
//! This frames the records as the `mcap` crate's linear reader does with chunks emitted
//! whole (the same checks and the same errors, in the same order), but reads into one
//! reused buffer: a record is read once, straight into place (no second copy through a
//! `BufReader`, no zero-filling and compaction of the buffer per read), and on a seekable
//! input the message index records, which the scan does not use, are seeked over instead
//! of read (a third of a per-sample log).

use std::io::{self, Read, Seek, SeekFrom};

use mcap::McapError;

use crate::LogError;

/// Bytes read past a record header, so that the small records that follow (and the start
/// of a large one) come in with one read call.
const READ_AHEAD: usize = 64 << 10;

/// A byte source the record reader reads from, and skips in.
pub(crate) trait Input {
    /// Reads some bytes into `buf` (0 at the end of the input).
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize>;

    /// Skips `n` bytes; returns how many were skipped, fewer only at the end of the input
    /// (a seekable input may skip past its end, which the next read then finds).
    fn skip(&mut self, n: u64) -> io::Result<u64>;
}

/// Any reader: skipped bytes are read and dropped.
pub(crate) struct Plain<R>(pub(crate) R);

impl<R: Read> Input for Plain<R> {
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.0.read(buf)
    }

    fn skip(&mut self, n: u64) -> io::Result<u64> {
        io::copy(&mut (&mut self.0).take(n), &mut io::sink())
    }
}

/// A seekable reader (a file, an in-memory buffer): skipped bytes are seeked over.
pub(crate) struct Seekable<R>(pub(crate) R);

impl<R: Read + Seek> Input for Seekable<R> {
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.0.read(buf)
    }

    fn skip(&mut self, n: u64) -> io::Result<u64> {
        match i64::try_from(n) {
            Ok(step) => {
                self.0.seek(SeekFrom::Current(step))?;
                Ok(n)
            }
            // Not a length a record can have (the record limit is far below it).
            Err(_) => Plain(&mut self.0).skip(n),
        }
    }
}

/// Why framing stopped: the input ended or is not MCAP (as the `mcap` crate says it), or
/// reading it failed.
pub(crate) enum Stop {
    /// What the `mcap` crate's linear reader reports for the same bytes.
    Mcap(McapError),
    /// An I/O error.
    Log(LogError),
}

impl From<McapError> for Stop {
    fn from(e: McapError) -> Self {
        Stop::Mcap(e)
    }
}

/// Reads the records of an MCAP stream one at a time.
pub(crate) struct RecordReader<I> {
    input: I,
    /// The unread bytes are `buf[start..end]`.
    buf: Vec<u8>,
    start: usize,
    end: usize,
    /// Largest record body accepted (`mcap`'s record length limit).
    limit: usize,
    /// Bytes taken from the input so far (read or skipped).
    pub(crate) input_bytes: u64,
    /// Bytes of the stream framed so far (handed out or skipped).
    pub(crate) consumed: u64,
    /// The first bytes of the input (up to the length of the magic).
    head: [u8; 8],
    head_len: usize,
}

impl<I: Input> RecordReader<I> {
    pub(crate) fn new(input: I, limit: usize) -> Self {
        Self {
            input,
            buf: Vec::new(),
            start: 0,
            end: 0,
            limit,
            input_bytes: 0,
            consumed: 0,
            head: [0; 8],
            head_len: 0,
        }
    }

    /// The first bytes of the input (up to 8).
    pub(crate) fn head(&self) -> &[u8] {
        &self.head[..self.head_len]
    }

    /// Makes `n` unread bytes available; `false` when the input ends first.
    fn fill(&mut self, n: usize) -> Result<bool, Stop> {
        if self.start == self.end {
            self.start = 0;
            self.end = 0;
        }
        while self.end - self.start < n {
            if self.buf.len() - self.start < n {
                if self.start > READ_AHEAD {
                    self.buf.copy_within(self.start..self.end, 0);
                    self.end -= self.start;
                    self.start = 0;
                }
                let want = self.start + n.max(READ_AHEAD);
                if self.buf.len() < want {
                    self.buf.resize(want, 0);
                }
            }
            // What is needed, and at least the read-ahead past `start` when it fits.
            let to = (self.start + n.max(READ_AHEAD)).min(self.buf.len());
            let got = loop {
                match self.input.read_some(&mut self.buf[self.end..to]) {
                    Ok(got) => break got,
                    Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                    Err(e) => return Err(Stop::Log(LogError::io("reading the MCAP file", e))),
                }
            };
            if got == 0 {
                return Ok(false);
            }
            if self.head_len < self.head.len() {
                let take = got.min(self.head.len() - self.head_len);
                self.head[self.head_len..self.head_len + take]
                    .copy_from_slice(&self.buf[self.end..self.end + take]);
                self.head_len += take;
            }
            self.end += got;
            self.input_bytes += got as u64;
        }
        Ok(true)
    }

    /// The next `n` bytes, or the end of the input.
    fn take(&mut self, n: usize) -> Result<&[u8], Stop> {
        if !self.fill(n)? {
            return Err(McapError::UnexpectedEof.into());
        }
        let at = self.start;
        self.start += n;
        self.consumed += n as u64;
        Ok(&self.buf[at..at + n])
    }

    /// Reads the leading magic.
    pub(crate) fn start_magic(&mut self) -> Result<(), Stop> {
        if self.take(mcap::MAGIC.len())? != mcap::MAGIC {
            return Err(McapError::BadMagic.into());
        }
        Ok(())
    }

    /// Reads the trailing magic (after the footer record).
    pub(crate) fn end_magic(&mut self) -> Result<(), Stop> {
        self.start_magic()
    }

    /// The next record's opcode and body length, checked against the record limit.
    pub(crate) fn header(&mut self) -> Result<(u8, usize), Stop> {
        let h = self.take(9)?;
        let opcode = h[0];
        let mut l = [0u8; 8];
        l.copy_from_slice(&h[1..9]);
        let len = u64::from_le_bytes(l);
        match usize::try_from(len) {
            Ok(n) if n <= self.limit => Ok((opcode, n)),
            _ => Err(McapError::RecordTooLarge { opcode, len }.into()),
        }
    }

    /// The body of the record whose [`header`](Self::header) was just read.
    pub(crate) fn body(&mut self, len: usize) -> Result<&[u8], Stop> {
        self.take(len)
    }

    /// Skips the body of the record whose [`header`](Self::header) was just read.
    pub(crate) fn skip_body(&mut self, len: usize) -> Result<(), Stop> {
        let buffered = len.min(self.end - self.start);
        self.start += buffered;
        self.consumed += buffered as u64;
        let rest = (len - buffered) as u64;
        if rest > 0 {
            let skipped = self
                .input
                .skip(rest)
                .map_err(|e| Stop::Log(LogError::io("reading the MCAP file", e)))?;
            self.input_bytes += skipped;
            self.consumed += skipped;
            if skipped < rest {
                return Err(McapError::UnexpectedEof.into());
            }
        }
        Ok(())
    }
}
