//! Rough per-stage timings of one 1 s, 10 kHz window (single thread), for tuning.
//! The criterion bench `benches/features.rs` holds the figures that count; this reports
//! the best batch of many, which stays meaningful on a machine shared with other jobs.

use std::f64::consts::PI;

use motordiag_features::{
    park_modulus, AmiConfig, Binned, FeatureConfig, FeatureExtractor, FreqConfig,
    FrequencyEstimator, HarmonicOrders,
};

// Seeded Gaussian noise: splitmix64 uniforms through Box–Muller, the generator of
// `benches/features.rs` and `benches/python/features_peer.py`, so the three see one window.
#[path = "../../../benches/common/splitmix64.rs"]
mod splitmix64;
use splitmix64::SplitMix64;

fn main() -> Result<(), motordiag_features::FeatureError> {
    // The bench's window: 1 A positive sequence, 3 % negative, 0.5 % white noise, seed 42.
    let (fs, n, f) = (10_000.0, 10_000, 43.21);
    let mut noise = SplitMix64(42);
    let x: [Vec<f64>; 3] = std::array::from_fn(|k| {
        let sh = k as f64 * 2.0 * PI / 3.0;
        (0..n)
            .map(|i| {
                let th = 2.0 * PI * f * i as f64 / fs;
                (th - sh).cos() + 0.03 * (th + sh + 0.4).cos() + 0.005 * noise.gaussian()
            })
            .collect()
    });
    let p: [&[f64]; 3] = [&x[0], &x[1], &x[2]];
    // The best of 30 batches of 20, wall clock: on a shared machine the minimum is the
    // figure that repeats (a mean follows the neighbours' load; the thread's CPU time in
    // /proc is only updated at scheduler ticks, too coarse for a batch).
    // `profile STAGE` times only the stages whose name contains STAGE (e.g. under `perf`).
    let only = std::env::args().nth(1).unwrap_or_default();
    let (batches, reps) = (30, 20);
    let time = |name: &str, fun: &mut dyn FnMut()| {
        if !name.contains(only.as_str()) {
            return;
        }
        let mut best = f64::INFINITY;
        for _ in 0..batches {
            let t = std::time::Instant::now();
            for _ in 0..reps {
                fun();
            }
            best = best.min(t.elapsed().as_secs_f64() / reps as f64 * 1e6);
        }
        println!("{name:32} {best:8.1} us (best of {batches} batches of {reps})");
    };
    let est = FrequencyEstimator::new(&FreqConfig::default(), fs, n)?;
    let fx = FeatureExtractor::new(&FeatureConfig::default(), fs)?;
    let m = park_modulus(p[0], p[1], p[2])?;
    time("park_modulus", &mut || {
        std::hint::black_box(park_modulus(p[0], p[1], p[2]).ok());
    });
    time("fast f", &mut || {
        std::hint::black_box(est.estimate_fast(p).ok());
    });
    // The same estimate without the joint harmonic fit (orders: none), as before it existed.
    let bare = FreqConfig {
        harmonics: HarmonicOrders::List { orders: Vec::new() },
        ..FreqConfig::default()
    };
    let est_bare = FrequencyEstimator::new(&bare, fs, n)?;
    time("fast f, no harmonic orders", &mut || {
        std::hint::black_box(est_bare.estimate_fast(p).ok());
    });
    time("cost (one J)", &mut || {
        std::hint::black_box(est.cost(p, 43.0).ok());
    });
    time("ami 101 lags", &mut || {
        let b = Binned::new(&m, &AmiConfig::default()).ok();
        std::hint::black_box(b.map(|b| b.at_lags(66..=166).ok()));
    });
    time("window", &mut || {
        std::hint::black_box(fx.window(p).ok());
    });
    // Digests of every field of the window's features (default and wide frequency range),
    // to compare builds bit for bit.
    let wide = FeatureConfig {
        freq: FreqConfig {
            min_hz: 5.0,
            max_hz: 120.0,
            ..FreqConfig::default()
        },
        ..FeatureConfig::default()
    };
    let fx_wide = FeatureExtractor::new(&wide, fs)?;
    for (name, w) in [("default", fx.window(p)?), ("wide", fx_wide.window(p)?)] {
        let text = serde_json::to_string(&w).unwrap_or_default();
        let digest = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
        });
        println!(
            "{name:8} features digest {digest:016x} ({} bytes of JSON)",
            text.len()
        );
    }
    let w = fx.window(p)?;
    println!(
        "f = {:.6} Hz, AMI at lag {} = {:.6} nats, 2f amplitude {:.5}, ripple pp/mean {:.5}, \
         RMS imbalance {:.5}",
        w.supply.frequency_hz,
        w.ami.lags[50],
        w.ami.values[50],
        w.twice_supply.amplitude,
        w.modulus.ripple_pp_rel(),
        w.rms_imbalance
    );
    Ok(())
}
