//! The log shared by `benches/log.rs` and the `log_profile` example (included by `#[path]`),
//! so that both measure the same data.

use motordiag_log::CurrentLog;

/// Sample rate (Hz).
pub const FS: f64 = 10_000.0;
/// 100 s of 10 kHz log.
pub const N: usize = 1_000_000;

/// Three sines plus a deterministic pseudo-noise (an LCG), like a measured current: the low
/// mantissa bits are not compressible.
pub fn log() -> CurrentLog {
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
        (0..N)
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
