//! Rough per-stage timings of one 1 s, 10 kHz window (single thread), for tuning.
//! The criterion bench `benches/features.rs` holds the figures that count; this reports
//! on-CPU time of the thread (Linux `/proc/thread-self/schedstat`), which stays meaningful
//! on a machine shared with other jobs.

use std::f64::consts::PI;

use motordiag_features::{
    park_modulus, AmiConfig, Binned, FeatureConfig, FeatureExtractor, FreqConfig,
    FrequencyEstimator,
};

fn main() -> Result<(), motordiag_features::FeatureError> {
    let (fs, n, f) = (10_000.0, 10_000, 43.21);
    let x: [Vec<f64>; 3] = std::array::from_fn(|k| {
        let sh = k as f64 * 2.0 * PI / 3.0;
        (0..n)
            .map(|i| {
                let th = 2.0 * PI * f * i as f64 / fs;
                (th - sh).cos() + 0.03 * (th + sh + 0.4).cos() + 0.005 * ((i * 7 + k) as f64).sin()
            })
            .collect()
    });
    let p: [&[f64]; 3] = [&x[0], &x[1], &x[2]];
    let reps = 200;
    let time = |name: &str, fun: &mut dyn FnMut()| {
        let t = cpu_ns();
        for _ in 0..reps {
            fun();
        }
        println!(
            "{name:32} {:8.1} us",
            (cpu_ns() - t) as f64 / reps as f64 / 1e3
        );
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
    Ok(())
}

/// On-CPU nanoseconds of this thread.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .expect("Linux /proc/thread-self/schedstat")
}
