//! Signal generators shared by the integration tests (seeded, deterministic).

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// One sinusoidal component common to the three phases: phase k gets
/// `amp[k]·cos(2π·harmonic·f·n/Fs + phase + seq·k·2π/3·harmonic)` with seq = −1 for a
/// positive-sequence (a-b-c) set and +1 for a negative-sequence one.
#[derive(Clone, Copy)]
pub struct Tone {
    pub amp: [f64; 3],
    pub harmonic: f64,
    pub phase: f64,
    pub seq: f64,
}

pub struct Signal {
    pub fs: f64,
    pub f: f64,
    pub n: usize,
    pub tones: Vec<Tone>,
    pub offsets: [f64; 3],
    pub noise_sigma: f64,
    pub seed: u64,
}

impl Signal {
    pub fn balanced(fs: f64, f: f64, n: usize, amp: f64, phase: f64) -> Self {
        Signal {
            fs,
            f,
            n,
            tones: vec![Tone {
                amp: [amp; 3],
                harmonic: 1.0,
                phase,
                seq: -1.0,
            }],
            offsets: [0.0; 3],
            noise_sigma: 0.0,
            seed: 0,
        }
    }

    pub fn generate(&self) -> [Vec<f64>; 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let normal = Normal::new(0.0, 1.0).expect("unit normal");
        let mut out: [Vec<f64>; 3] = Default::default();
        for (k, x) in out.iter_mut().enumerate() {
            *x = (0..self.n)
                .map(|i| {
                    let t = i as f64 / self.fs;
                    let mut v = self.offsets[k];
                    for tone in &self.tones {
                        let arg = 2.0 * PI * tone.harmonic * self.f * t
                            + tone.phase
                            + tone.seq * tone.harmonic * k as f64 * 2.0 * PI / 3.0;
                        v += tone.amp[k] * arg.cos();
                    }
                    v
                })
                .collect();
        }
        if self.noise_sigma > 0.0 {
            for x in out.iter_mut() {
                for v in x.iter_mut() {
                    *v += self.noise_sigma * normal.sample(&mut rng);
                }
            }
        }
        out
    }
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

pub fn refs(x: &[Vec<f64>; 3]) -> [&[f64]; 3] {
    [&x[0], &x[1], &x[2]]
}

/// A faulty-looking set: 3 % negative sequence, a little noise.
pub fn unbalanced(fs: f64, f: f64, n: usize, seed: u64) -> [Vec<f64>; 3] {
    let mut s = Signal::balanced(fs, f, n, 1.0, 0.2);
    s.tones.push(Tone {
        amp: [0.03; 3],
        harmonic: 1.0,
        phase: -0.4,
        seq: 1.0,
    });
    s.noise_sigma = 0.002;
    s.seed = seed;
    s.generate()
}
