//! The log shared by `benches/log.rs` and the `log_profile` example (included by `#[path]`),
//! so that both measure the same data; `benches/writer.rs` takes 60 s of it.

// Each includer uses a part of it.
#![allow(dead_code)]

use motordiag_log::CurrentLog;

/// Sample rate (Hz).
pub const FS: f64 = 10_000.0;
/// 100 s of 10 kHz log.
pub const N: usize = 1_000_000;

/// Three sines plus a deterministic pseudo-noise (an LCG), like a measured current: the low
/// mantissa bits are not compressible.
pub fn log() -> CurrentLog {
    log_of(N)
}

/// The first `n` samples of [`log`]'s signal.
pub fn log_of(n: usize) -> CurrentLog {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut noise = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let w = 2.0 * std::f64::consts::PI * 50.0 / FS;
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let mut phase = |k: f64| -> Vec<f64> {
        (0..n)
            .map(|i| 5.0 * (w * i as f64 - k).sin() + 0.01 * noise())
            .collect()
    };
    CurrentLog {
        sample_rate_hz: FS,
        start_time_ns: 0,
        ia: phase(0.0),
        ib: phase(third),
        ic: phase(2.0 * third),
        metadata: Vec::new(),
    }
}

/// The records our writer puts into the chunks of a per-sample CDR log of `log` (sample `i`
/// at `i` × 0.1 ms on channel 1): a 9-byte record header, a 22-byte message header and the
/// 28-byte CDR message, 59 bytes per sample. zstd alone on these is the ceiling of the
/// per-sample layout.
pub fn cdr_records(log: &CurrentLog) -> Vec<u8> {
    let mut raw = Vec::with_capacity(log.len() * 59);
    for i in 0..log.len() {
        let t = i as u64 * 100_000;
        raw.push(0x05); // Message
        raw.extend_from_slice(&50u64.to_le_bytes());
        raw.extend_from_slice(&1u16.to_le_bytes());
        raw.extend_from_slice(&(i as u32).to_le_bytes());
        raw.extend_from_slice(&t.to_le_bytes());
        raw.extend_from_slice(&t.to_le_bytes());
        raw.extend_from_slice(&[0, 1, 0, 0]);
        for v in [log.ia[i], log.ib[i], log.ic[i]] {
            raw.extend_from_slice(&v.to_le_bytes());
        }
    }
    raw
}
