//! SplitMix64 (Steele, Lea and Flood 2014), the tree's one copy of it: the seeded generator of
//! the benches and examples whose draws must stay as they are. The libraries draw from ChaCha8
//! (`rand_chacha`: the twin's sensor noise, the classifiers' shuffles); these keep this one
//! for a reason each, and include this file by `#[path]`:
//!
//! - `benches/features.rs` and `crates/features/examples/profile.rs`: their window is rebuilt
//!   sample for sample by the numpy peer `benches/python/features_peer.py` (its `gaussians`:
//!   the same constants, the same `((z >> 11) + 0.5) / 2⁵³` uniforms, the same Box–Muller),
//!   and splitmix64 is a few lines of numpy where ChaCha is not;
//! - `crates/classify/examples/common/synthetic.rs` (the classify bench and the
//!   `libsvm_compare` example) and `crates/calibrate/examples/realistic.rs`: `docs/results.md`
//!   quotes figures measured on their draws (the SVM's training and prediction times, the
//!   network's, section M's detection rates); other draws would move them.

// Each includer uses the part it needs.
#![allow(dead_code)]

use std::f64::consts::PI;

/// The generator's state; `SplitMix64(seed)` starts a stream.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform in [0, 1): the top 53 bits over 2⁵³.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform in (0, 1): the top 53 bits plus one half, over 2⁵³ (never 0, so its
    /// logarithm is finite).
    pub fn open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal by Box–Muller on two [`open01`](Self::open01) uniforms `u, v`:
    /// `√(−2 ln u) cos(2π v)`.
    pub fn gaussian(&mut self) -> f64 {
        let (u, v) = (self.open01(), self.open01());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}
