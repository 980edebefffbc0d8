//! The current frame: the payload a gateway publishes on `plant/<id>/currents`.
//!
//! ## Binary form (little-endian)
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `MDCF` |
//! | 4 | 1 | format version, [`FRAME_VERSION`] (1) |
//! | 5 | 1 | flags: bit 0 samples are `f32` (else `f64`), bit 1 voltages follow the currents |
//! | 6 | 2 | reserved, 0 |
//! | 8 | 8 | sample rate, Hz (`f64`, finite, > 0, ≤ 1 GHz) |
//! | 16 | 8 | time of the frame's first sample, ns (`u64`, any epoch the gateway keeps) |
//! | 24 | 8 | sequence number of the frame (`u64`, +1 per frame, 0 at a gateway's start) |
//! | 32 | 4 | samples in the frame, `n` (`u32`, 1 ..= [`MAX_FRAME_SAMPLES`]) |
//! | 36 | 4 | reserved, 0 |
//! | 40 | … | `n` samples, each `ia, ib, ic` (A) then, with bit 1, `va, vb, vc` (V) |
//!
//! The payload is exactly `40 + n · k · w` bytes (`k` 3 or 6 values, `w` 8 or 4 bytes):
//! anything else is refused. A 100 ms frame at 10 kHz in `f64` is 24 040 bytes.
//!
//! ## JSON form (for debugging)
//!
//! A payload whose first non-blank byte is `{` is read as JSON:
//! `{"v":1,"sample_rate_hz":10000,"t0_ns":0,"seq":0,"ia":[…],"ib":[…],"ic":[…]}`, with
//! optional `"va"`, `"vb"`, `"vc"` (all three or none); the arrays are of equal length.

use serde::{Deserialize, Serialize};

use crate::{PayloadError, WatchError};

/// The magic bytes that open a binary frame.
pub const FRAME_MAGIC: [u8; 4] = *b"MDCF";
/// The format version this crate writes and reads.
pub const FRAME_VERSION: u8 = 1;
/// The binary header's length (bytes).
pub const HEADER_LEN: usize = 40;
/// Most samples a frame may hold (10 s at 100 kHz).
pub const MAX_FRAME_SAMPLES: usize = 1_000_000;

const FLAG_F32: u8 = 1;
const FLAG_VOLTAGES: u8 = 2;

/// How a frame's samples are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Encoding {
    /// The binary frame with `f64` samples (bit-exact).
    #[default]
    BinaryF64,
    /// The binary frame with `f32` samples (half the bytes; ~7 significant digits).
    BinaryF32,
    /// The JSON form.
    Json,
}

/// One frame of three-phase samples (and optionally the phase voltages).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Time of the first sample (ns).
    pub t0_ns: u64,
    /// Sequence number (+1 per frame).
    pub seq: u64,
    /// Phase a current (A).
    pub ia: Vec<f64>,
    /// Phase b current (A).
    pub ib: Vec<f64>,
    /// Phase c current (A).
    pub ic: Vec<f64>,
    /// Phase voltages `va, vb, vc` (V) of the same samples, when the gateway sends them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub voltages: Option<[Vec<f64>; 3]>,
}

/// The JSON form on the wire (`v` and flat voltage arrays).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonFrame {
    v: u8,
    sample_rate_hz: f64,
    t0_ns: u64,
    seq: u64,
    ia: Vec<f64>,
    ib: Vec<f64>,
    ic: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    va: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vb: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vc: Option<Vec<f64>>,
}

impl Frame {
    /// Samples per phase.
    pub fn len(&self) -> usize {
        self.ia.len()
    }

    /// Whether the frame holds no sample.
    pub fn is_empty(&self) -> bool {
        self.ia.is_empty()
    }

    /// The frame's payload in `encoding`. Errors when the phases (or voltages) differ in
    /// length, or the frame breaks a limit of the format ([`Frame::check`]).
    pub fn encode(&self, encoding: Encoding) -> Result<Vec<u8>, WatchError> {
        self.check()?;
        match encoding {
            Encoding::Json => {
                let [va, vb, vc] = match &self.voltages {
                    Some([a, b, c]) => [Some(a.clone()), Some(b.clone()), Some(c.clone())],
                    None => [None, None, None],
                };
                let j = JsonFrame {
                    v: FRAME_VERSION,
                    sample_rate_hz: self.sample_rate_hz,
                    t0_ns: self.t0_ns,
                    seq: self.seq,
                    ia: self.ia.clone(),
                    ib: self.ib.clone(),
                    ic: self.ic.clone(),
                    va,
                    vb,
                    vc,
                };
                serde_json::to_vec(&j).map_err(WatchError::Json)
            }
            Encoding::BinaryF64 | Encoding::BinaryF32 => {
                let f32s = encoding == Encoding::BinaryF32;
                let k = if self.voltages.is_some() { 6 } else { 3 };
                let w = if f32s { 4 } else { 8 };
                let n = self.len();
                let mut out = Vec::with_capacity(HEADER_LEN + n * k * w);
                out.extend_from_slice(&FRAME_MAGIC);
                out.push(FRAME_VERSION);
                let mut flags = 0;
                if f32s {
                    flags |= FLAG_F32;
                }
                if self.voltages.is_some() {
                    flags |= FLAG_VOLTAGES;
                }
                out.push(flags);
                out.extend_from_slice(&[0, 0]);
                out.extend_from_slice(&self.sample_rate_hz.to_le_bytes());
                out.extend_from_slice(&self.t0_ns.to_le_bytes());
                out.extend_from_slice(&self.seq.to_le_bytes());
                // `check` bounds n by MAX_FRAME_SAMPLES, which fits a u32.
                out.extend_from_slice(&(n as u32).to_le_bytes());
                out.extend_from_slice(&[0, 0, 0, 0]);
                for i in 0..n {
                    let mut put = |x: f64| {
                        if f32s {
                            out.extend_from_slice(&(x as f32).to_le_bytes());
                        } else {
                            out.extend_from_slice(&x.to_le_bytes());
                        }
                    };
                    put(self.ia[i]);
                    put(self.ib[i]);
                    put(self.ic[i]);
                    if let Some([va, vb, vc]) = &self.voltages {
                        put(va[i]);
                        put(vb[i]);
                        put(vc[i]);
                    }
                }
                Ok(out)
            }
        }
    }

    /// Checks the limits of the format: a finite rate in (0, 1 GHz], 1 ..=
    /// [`MAX_FRAME_SAMPLES`] samples, the phases (and voltages) of equal length.
    pub fn check(&self) -> Result<(), WatchError> {
        let bad = |p: PayloadError| Err(WatchError::Payload(p));
        if !(self.sample_rate_hz.is_finite()
            && self.sample_rate_hz > 0.0
            && self.sample_rate_hz <= 1e9)
        {
            return bad(PayloadError::Rate {
                rate_hz: self.sample_rate_hz,
            });
        }
        let n = self.ia.len();
        if n == 0 || n > MAX_FRAME_SAMPLES {
            return bad(PayloadError::Samples { samples: n });
        }
        if self.ib.len() != n || self.ic.len() != n {
            return bad(PayloadError::PhaseLengths {
                ia: n,
                ib: self.ib.len(),
                ic: self.ic.len(),
            });
        }
        if let Some(v) = &self.voltages {
            if v.iter().any(|x| x.len() != n) {
                return bad(PayloadError::VoltageLengths { samples: n });
            }
        }
        Ok(())
    }

    /// Reads a payload, binary or JSON (see the module's documentation). Never panics: a
    /// payload that is not a frame gives [`WatchError::Payload`] with the reason.
    pub fn decode(payload: &[u8]) -> Result<Frame, WatchError> {
        let first = payload.iter().find(|b| !b.is_ascii_whitespace());
        let frame = if first == Some(&b'{') {
            Self::decode_json(payload)?
        } else {
            Self::decode_binary(payload)?
        };
        frame.check()?;
        Ok(frame)
    }

    fn decode_json(payload: &[u8]) -> Result<Frame, WatchError> {
        let j: JsonFrame = serde_json::from_slice(payload)
            .map_err(|e| WatchError::Payload(PayloadError::Json(e)))?;
        if j.v != FRAME_VERSION {
            return Err(WatchError::Payload(PayloadError::Version {
                version: j.v,
                json: true,
            }));
        }
        let voltages = match (j.va, j.vb, j.vc) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            (None, None, None) => None,
            _ => return Err(WatchError::Payload(PayloadError::SomeVoltages)),
        };
        Ok(Frame {
            sample_rate_hz: j.sample_rate_hz,
            t0_ns: j.t0_ns,
            seq: j.seq,
            ia: j.ia,
            ib: j.ib,
            ic: j.ic,
            voltages,
        })
    }

    fn decode_binary(p: &[u8]) -> Result<Frame, WatchError> {
        let bad = |p: PayloadError| Err(WatchError::Payload(p));
        if p.len() < HEADER_LEN {
            return bad(PayloadError::Short { bytes: p.len() });
        }
        if p[0..4] != FRAME_MAGIC {
            return bad(PayloadError::NoMagic);
        }
        if p[4] != FRAME_VERSION {
            return bad(PayloadError::Version {
                version: p[4],
                json: false,
            });
        }
        let flags = p[5];
        if flags & !(FLAG_F32 | FLAG_VOLTAGES) != 0 {
            return bad(PayloadError::Flags { flags });
        }
        let u64_at = |at: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&p[at..at + 8]);
            u64::from_le_bytes(b)
        };
        let sample_rate_hz = f64::from_bits(u64_at(8));
        let t0_ns = u64_at(16);
        let seq = u64_at(24);
        let mut b4 = [0u8; 4];
        b4.copy_from_slice(&p[32..36]);
        let n = u32::from_le_bytes(b4) as usize;
        if n == 0 || n > MAX_FRAME_SAMPLES {
            return bad(PayloadError::Samples { samples: n });
        }
        let f32s = flags & FLAG_F32 != 0;
        let volts = flags & FLAG_VOLTAGES != 0;
        let k = if volts { 6 } else { 3 };
        let w = if f32s { 4 } else { 8 };
        let want = HEADER_LEN + n * k * w;
        if p.len() != want {
            return bad(PayloadError::Length {
                bytes: p.len(),
                samples: n,
                want,
            });
        }
        let mut cols: Vec<Vec<f64>> = (0..k).map(|_| Vec::with_capacity(n)).collect();
        for (i, chunk) in p[HEADER_LEN..].chunks_exact(w).enumerate() {
            let x = if f32s {
                let mut b = [0u8; 4];
                b.copy_from_slice(chunk);
                f64::from(f32::from_le_bytes(b))
            } else {
                let mut b = [0u8; 8];
                b.copy_from_slice(chunk);
                f64::from_le_bytes(b)
            };
            cols[i % k].push(x);
        }
        let mut it = cols.into_iter();
        let mut next = || it.next().unwrap_or_default();
        let (ia, ib, ic) = (next(), next(), next());
        let voltages = volts.then(|| [next(), next(), next()]);
        Ok(Frame {
            sample_rate_hz,
            t0_ns,
            seq,
            ia,
            ib,
            ic,
            voltages,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(n: usize, volts: bool) -> Frame {
        let s = |k: f64| {
            (0..n)
                .map(|i| (i as f64 * 0.1 + k).sin())
                .collect::<Vec<_>>()
        };
        Frame {
            sample_rate_hz: 10_000.0,
            t0_ns: 123_456_789,
            seq: 42,
            ia: s(0.0),
            ib: s(2.0),
            ic: s(4.0),
            voltages: volts.then(|| [s(1.0), s(3.0), s(5.0)]),
        }
    }

    #[test]
    fn binary_f64_and_json_round_trip_bit_exact() {
        for volts in [false, true] {
            let f = frame(257, volts);
            for enc in [Encoding::BinaryF64, Encoding::Json] {
                let p = f.encode(enc).unwrap();
                assert_eq!(Frame::decode(&p).unwrap(), f, "{enc:?}");
            }
            let p = f.encode(Encoding::BinaryF64).unwrap();
            assert_eq!(p.len(), HEADER_LEN + 257 * if volts { 6 } else { 3 } * 8);
        }
    }

    #[test]
    fn binary_f32_rounds_to_f32() {
        let f = frame(10, true);
        let p = f.encode(Encoding::BinaryF32).unwrap();
        assert_eq!(p.len(), HEADER_LEN + 10 * 6 * 4);
        let g = Frame::decode(&p).unwrap();
        assert_eq!(g.ia[3], f64::from(f.ia[3] as f32));
        assert_eq!(
            g.voltages.unwrap()[2][9],
            f64::from(f.voltages.unwrap()[2][9] as f32)
        );
    }

    #[test]
    fn refusals_name_their_cause() {
        let msg = |p: &[u8]| Frame::decode(p).expect_err("refused").to_string();
        assert_eq!(
            msg(b"MDC"),
            "malformed payload: 3 bytes, shorter than the 40-byte frame header"
        );
        let mut p = frame(5, false).encode(Encoding::BinaryF64).unwrap();
        p[4] = 9;
        assert_eq!(
            msg(&p),
            "malformed payload: frame of version 9; this motordiag reads version 1"
        );
        p[4] = FRAME_VERSION;
        p[5] = 0x10;
        assert_eq!(msg(&p), "malformed payload: unknown flags 0x10");
        p[5] = 0;
        assert_eq!(
            msg(&p[..p.len() - 8]),
            "malformed payload: 152 bytes; a frame of 5 samples is 160"
        );
        let json = br#"{"v":2,"sample_rate_hz":1e4,"t0_ns":0,"seq":0,"ia":[1],"ib":[1],"ic":[1]}"#;
        assert_eq!(
            msg(json),
            "malformed payload: JSON frame of version 2; this motordiag reads version 1"
        );
        let json = br#"{"v":1,"sample_rate_hz":1e4,"t0_ns":0,"seq":0,"ia":[1],"ib":[1],"ic":[1],"va":[1]}"#;
        assert_eq!(
            msg(json),
            "malformed payload: JSON frame with some of va, vb, vc: give all three or none"
        );
        assert!(msg(b"{ not json").starts_with("malformed payload: JSON frame: "));
        let mut f = frame(4, false);
        f.ic.pop();
        assert!(matches!(
            f.check(),
            Err(WatchError::Payload(PayloadError::PhaseLengths {
                ia: 4,
                ib: 4,
                ic: 3
            }))
        ));
    }

    #[test]
    fn every_truncation_and_corruption_is_an_error_not_a_panic() {
        let p = frame(5, false).encode(Encoding::BinaryF64).unwrap();
        for cut in 0..p.len() {
            assert!(Frame::decode(&p[..cut]).is_err(), "cut at {cut}");
        }
        for at in 0..HEADER_LEN {
            for x in [0u8, 0xff, 0x7f] {
                let mut q = p.clone();
                q[at] = x;
                // Either refused or a valid frame: never a panic.
                let _ = Frame::decode(&q);
            }
        }
        let mut q = p.clone();
        q[8..16].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(Frame::decode(&q).is_err());
        q = p.clone();
        q[32..36].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(Frame::decode(&q).is_err());
        for junk in [&b""[..], b"hello", b"{", b"{\"v\":1}", b"\xff\xfe"] {
            assert!(Frame::decode(junk).is_err());
        }
        let j = br#"{"v":1,"sample_rate_hz":1000,"t0_ns":0,"seq":0,"ia":[1],"ib":[1,2],"ic":[1]}"#;
        assert!(Frame::decode(j).is_err());
        let j = br#"{"v":2,"sample_rate_hz":1000,"t0_ns":0,"seq":0,"ia":[1],"ib":[1],"ic":[1]}"#;
        assert!(Frame::decode(j).is_err());
    }
}
