//! Bounds-checked parsers for the records the scanner reads.
//!
//! The `mcap` crate's record parser reserves a string's declared length before checking it
//! against the record (fuzzing found a 6-byte Header record declaring a 4 GiB string, which
//! aborts the process on allocation). These parsers check every length against the bytes
//! that are actually there first.

use std::collections::BTreeMap;

use crate::LogError;

/// A cursor over one record's body.
pub(crate) struct Cur<'a> {
    data: &'a [u8],
    pos: usize,
    record: &'static str,
}

impl<'a> Cur<'a> {
    pub(crate) fn new(data: &'a [u8], record: &'static str) -> Self {
        Self {
            data,
            pos: 0,
            record,
        }
    }

    fn bad(&self, what: &str) -> LogError {
        LogError::MalformedRecord {
            record: self.record,
            reason: format!("{what} at byte {} of {}", self.pos, self.data.len()),
        }
    }

    pub(crate) fn take(&mut self, n: usize) -> Result<&'a [u8], LogError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.data.len())
            .ok_or_else(|| self.bad("a length runs past the end of the record"))?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    pub(crate) fn u16(&mut self) -> Result<u16, LogError> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    pub(crate) fn u32(&mut self) -> Result<u32, LogError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub(crate) fn u64(&mut self) -> Result<u64, LogError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }

    pub(crate) fn string(&mut self) -> Result<String, LogError> {
        let n = self.u32()? as usize;
        let bytes = self.take(n)?;
        std::str::from_utf8(bytes)
            .map(str::to_owned)
            .map_err(|_| self.bad("a string is not UTF-8"))
    }

    /// A length-prefixed byte block (u32 length).
    pub(crate) fn bytes32(&mut self) -> Result<&'a [u8], LogError> {
        let n = self.u32()? as usize;
        self.take(n)
    }

    pub(crate) fn string_map(&mut self) -> Result<BTreeMap<String, String>, LogError> {
        let block = self.bytes32()?;
        let mut inner = Cur::new(block, self.record);
        let mut map = BTreeMap::new();
        while inner.pos < block.len() {
            let k = inner.string()?;
            let v = inner.string()?;
            map.insert(k, v);
        }
        Ok(map)
    }
}

/// Header: profile, library.
pub(crate) fn header(data: &[u8]) -> Result<(String, String), LogError> {
    let mut c = Cur::new(data, "header");
    Ok((c.string()?, c.string()?))
}

/// Schema: id, name, encoding, data.
pub(crate) fn schema(data: &[u8]) -> Result<(u16, String, String, &[u8]), LogError> {
    let mut c = Cur::new(data, "schema");
    Ok((c.u16()?, c.string()?, c.string()?, c.bytes32()?))
}

/// A channel record.
pub(crate) struct ChannelRec {
    pub(crate) id: u16,
    pub(crate) schema_id: u16,
    pub(crate) topic: String,
    pub(crate) message_encoding: String,
    pub(crate) metadata: BTreeMap<String, String>,
}

/// Channel: id, schema id, topic, message encoding, metadata.
pub(crate) fn channel(data: &[u8]) -> Result<ChannelRec, LogError> {
    let mut c = Cur::new(data, "channel");
    Ok(ChannelRec {
        id: c.u16()?,
        schema_id: c.u16()?,
        topic: c.string()?,
        message_encoding: c.string()?,
        metadata: c.string_map()?,
    })
}

/// Metadata: name, map.
pub(crate) fn metadata(data: &[u8]) -> Result<(String, BTreeMap<String, String>), LogError> {
    let mut c = Cur::new(data, "metadata");
    Ok((c.string()?, c.string_map()?))
}

/// Chunk index: only the compression string is needed.
pub(crate) fn chunk_index_compression(data: &[u8]) -> Result<String, LogError> {
    let mut c = Cur::new(data, "chunk index");
    c.take(32)?; // start, end, chunk offset, chunk length
    c.bytes32()?; // message index offsets
    c.take(8)?; // message index length
    c.string()
}

/// Footer: summary start and summary offset start (0 when absent).
pub(crate) fn footer(data: &[u8]) -> Result<(u64, u64), LogError> {
    let mut c = Cur::new(data, "footer");
    Ok((c.u64()?, c.u64()?))
}

/// Footer: summary start, summary offset start and summary CRC.
pub(crate) fn footer_crc(data: &[u8]) -> Result<(u64, u64, u32), LogError> {
    let mut c = Cur::new(data, "footer");
    Ok((c.u64()?, c.u64()?, c.u32()?))
}

/// Statistics: the per-channel message counts (the other fields are skipped).
pub(crate) fn statistics_channel_counts(data: &[u8]) -> Result<Vec<(u16, u64)>, LogError> {
    let mut c = Cur::new(data, "statistics");
    // message count, schema, channel, attachment, metadata and chunk counts, start and end.
    c.take(8 + 2 + 4 + 4 + 4 + 4 + 8 + 8)?;
    let mut map = Cur::new(c.bytes32()?, "statistics");
    let mut counts = Vec::new();
    while map.pos < map.data.len() {
        counts.push((map.u16()?, map.u64()?));
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuzz_found_header_with_a_4gib_string_is_an_error_not_an_abort() {
        // The fuzz artifact's Header body: a string length of 0xFFFFFFFF in 6 bytes... and more.
        let body = [0xff; 12];
        let err = header(&body).unwrap_err();
        assert!(err.to_string().contains("past the end"), "{err}");
    }

    #[test]
    fn map_round_trips_against_the_mcap_writer_layout() {
        // u32 byte length, then (u32 len + bytes) pairs.
        let mut m = Vec::new();
        for s in ["k", "v", "key2", "value 2"] {
            m.extend_from_slice(&(s.len() as u32).to_le_bytes());
            m.extend_from_slice(s.as_bytes());
        }
        let mut body = (m.len() as u32).to_le_bytes().to_vec();
        body.extend_from_slice(&m);
        let map = Cur::new(&body, "t").string_map().unwrap();
        assert_eq!(map.get("key2").map(String::as_str), Some("value 2"));
        assert_eq!(map.len(), 2);
    }
}
