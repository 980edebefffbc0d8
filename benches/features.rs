//! Benchmarks of motordiag-features: one 1 s window at 10 kHz, and the fast supply-frequency
//! path against the paper's 5 000-point dense grid on the same window; the joint fit of the
//! fundamental and harmonics 2..=15 and the sequence phasors with standard errors.
//! `benches/python/features_peer.py` is a numpy peer of the window on the same signal.
//!
//! Single-core figures: `RAYON_NUM_THREADS=1 cargo bench --bench features` (the per-window
//! path is sequential anyway; rayon only splits lags of much larger AMI requests).

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use motordiag_features::{
    fit_harmonics, park_modulus, sequence_phasors, AmiConfig, Binned, FeatureConfig,
    FeatureExtractor, FreqConfig, FrequencyEstimator, HarmonicOrders,
};

const FS: f64 = 10_000.0;
const N: usize = 10_000;
const F: f64 = 43.21;

// Seeded Gaussian noise: splitmix64 (see the file for why not rand_chacha).
#[path = "common/splitmix64.rs"]
mod splitmix64;
use splitmix64::SplitMix64;

/// A 1 s window: 1 A positive sequence, 3 % negative sequence, 0.5 % white noise, seeded.
fn window() -> [Vec<f64>; 3] {
    let mut noise = SplitMix64(42);
    std::array::from_fn(|k| {
        let shift = k as f64 * 2.0 * PI / 3.0;
        (0..N)
            .map(|i| {
                let th = 2.0 * PI * F * i as f64 / FS;
                (th - shift).cos() + 0.03 * (th + shift + 0.4).cos() + 0.005 * noise.gaussian()
            })
            .collect()
    })
}

fn benches(c: &mut Criterion) {
    let x = window();
    let phases: [&[f64]; 3] = [&x[0], &x[1], &x[2]];

    let fx = FeatureExtractor::new(&FeatureConfig::default(), FS).expect("default config is valid");
    c.bench_function("window_1s_10khz_park_fast_f_ami101_summary", |b| {
        b.iter(|| fx.window(black_box(phases)).expect("window"))
    });
    c.bench_function("park_modulus_10k", |b| {
        b.iter(|| park_modulus(black_box(&x[0]), &x[1], &x[2]).expect("equal lengths"))
    });
    let m = park_modulus(&x[0], &x[1], &x[2]).expect("equal lengths");
    c.bench_function("ami_101_lags_10k_16_bins", |b| {
        b.iter(|| {
            Binned::new(black_box(&m), &AmiConfig::default())
                .expect("valid")
                .at_lags(66..=166)
                .expect("lags")
        })
    });

    let orders = HarmonicOrders::default();
    c.bench_function("harmonic_fit_2_to_15_10k", |b| {
        b.iter(|| fit_harmonics(black_box(phases), FS, F, &orders).expect("fit"))
    });
    c.bench_function("sequence_phasors_with_se_10k", |b| {
        b.iter(|| sequence_phasors(black_box(phases), FS, F, &orders).expect("fit"))
    });

    let est = FrequencyEstimator::new(&FreqConfig::default(), FS, N).expect("valid config");
    let fast = est.estimate_fast(phases).expect("fast");
    let grid = est.estimate_grid(phases).expect("grid");
    eprintln!(
        "accuracy on this window (true f = {F} Hz): fast error {:.3e} Hz, 5000-point grid error \
         {:.3e} Hz (grid step {:.3e} Hz)",
        fast.frequency_hz - F,
        grid.frequency_hz - F,
        40.0 / 4999.0
    );
    let mut g = c.benchmark_group("supply_frequency_1s_10khz");
    g.bench_function("fast_fft_candan_newton", |b| {
        b.iter(|| est.estimate_fast(black_box(phases)).expect("fast"))
    });
    g.sample_size(10);
    g.bench_function("dense_grid_5000", |b| {
        b.iter(|| est.estimate_grid(black_box(phases)).expect("grid"))
    });
    g.finish();
}

criterion_group!(features, benches);
criterion_main!(features);
