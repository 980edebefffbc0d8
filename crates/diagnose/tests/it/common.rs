//! Synthetic three-phase currents (seeded): a positive-sequence set with an optional
//! negative-sequence part, the way a stator fault or an unbalance shows in the currents.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// `n` samples at `fs` of a `f` Hz set of amplitude `amp` with a negative sequence of
/// `neg` × `amp` and white noise of `noise` × `amp`.
pub fn currents(
    fs: f64,
    f: f64,
    n: usize,
    amp: f64,
    neg: f64,
    noise: f64,
    seed: u64,
) -> [Vec<f64>; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let gauss = Normal::new(0.0, noise * amp).expect("a valid deviation");
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let w = 2.0 * std::f64::consts::PI * f / fs;
    std::array::from_fn(|k| {
        let k = k as f64;
        (0..n)
            .map(|i| {
                let t = w * i as f64;
                amp * (t - k * third).cos()
                    + neg * amp * (t + k * third + 0.4).cos()
                    + gauss.sample(&mut rng)
            })
            .collect()
    })
}
