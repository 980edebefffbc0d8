//! Auto mutual information against independent references.

use std::collections::HashMap;
use std::f64::consts::PI;

use motordiag_features::{ami, AmiConfig, BinEdges, Binned};
use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::common::rng;

/// Direct evaluation of eq. (4) with hash maps: bins from min/max, marginals of the pairs.
fn naive_ami(x: &[f64], bins: usize, lag: usize) -> f64 {
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let bin = |v: f64| (((v - lo) / (hi - lo) * bins as f64).floor() as usize).min(bins - 1);
    let m = x.len() - lag;
    let mut joint: HashMap<(usize, usize), f64> = HashMap::new();
    let mut px: HashMap<usize, f64> = HashMap::new();
    let mut py: HashMap<usize, f64> = HashMap::new();
    for n in 0..m {
        let (a, b) = (bin(x[n]), bin(x[n + lag]));
        *joint.entry((a, b)).or_default() += 1.0 / m as f64;
        *px.entry(a).or_default() += 1.0 / m as f64;
        *py.entry(b).or_default() += 1.0 / m as f64;
    }
    joint
        .iter()
        .map(|(&(a, b), &p)| p * (p / (px[&a] * py[&b])).ln())
        .sum()
}

#[test]
fn matches_naive_implementation_on_random_data() {
    let mut r = rng(11);
    let normal = Normal::new(0.0, 1.0).expect("unit normal");
    // An AR(1) series so that the AMI is not trivially zero; odd length and odd bin count.
    let mut x = vec![0.0f64; 3001];
    for i in 1..x.len() {
        x[i] = 0.9 * x[i - 1] + normal.sample(&mut r);
    }
    for &bins in &[2usize, 7, 16, 40] {
        let cfg = AmiConfig {
            bins,
            ..AmiConfig::default()
        };
        let got = ami(&x, 30, &cfg).expect("valid");
        for lag in [0usize, 1, 2, 5, 13, 30] {
            let want = naive_ami(&x, bins, lag);
            assert!(
                (got[lag] - want).abs() < 1e-12,
                "bins {bins} lag {lag}: {} vs {want}",
                got[lag]
            );
        }
    }
}

#[test]
fn independent_samples_give_the_estimator_bias() {
    // Uniform samples fill B equal bins evenly: E[I] ≈ (B−1)²/(2N) (Roulston 1999), with
    // 2N·I ~ χ²((B−1)²), so the mean over 60 lags has a standard error of about 2 %.
    let mut r = rng(5);
    let n = 10_000;
    let x: Vec<f64> = (0..n).map(|_| r.random::<f64>()).collect();
    for &bins in &[8usize, 16, 32] {
        let cfg = AmiConfig {
            bins,
            ..AmiConfig::default()
        };
        let v = ami(&x, 60, &cfg).expect("valid");
        let mean = v[1..].iter().sum::<f64>() / 60.0;
        let bias = ((bins - 1) * (bins - 1)) as f64 / (2.0 * n as f64);
        assert!(
            (mean / bias - 1.0).abs() < 0.1,
            "bins {bins}: mean {mean} vs bias {bias}"
        );
    }
}

#[test]
fn lag_zero_is_the_entropy_of_the_binned_signal() {
    let x: Vec<f64> = (0..5000)
        .map(|i| ((i as f64) * 0.37).sin().powi(3) + 0.1 * (i as f64 * 0.011).cos())
        .collect();
    let cfg = AmiConfig::default();
    let b = Binned::new(&x, &cfg).expect("valid");
    let mut counts = vec![0usize; cfg.bins];
    for &i in b.indices() {
        counts[i as usize] += 1;
    }
    let n = x.len() as f64;
    let h: f64 = counts
        .iter()
        .filter(|&&c| c > 0)
        .map(|&c| {
            let p = c as f64 / n;
            -p * p.ln()
        })
        .sum();
    let got = b.at_lag(0).expect("lag 0");
    assert!((got - h).abs() < 1e-12, "{got} vs {h}");
    // A deterministic, invertible-on-bins function of the signal (scaling and offset) is
    // binned identically with per-window edges: same AMI at every lag.
    let y: Vec<f64> = x.iter().map(|v| 3.0 * v - 7.0).collect();
    let a1 = ami(&x, 20, &cfg).expect("valid");
    let a2 = ami(&y, 20, &cfg).expect("valid");
    for (p, q) in a1.iter().zip(&a2) {
        assert!((p - q).abs() < 1e-12);
    }
}

#[test]
fn noisy_sinusoid_peaks_again_at_one_period() {
    let mut r = rng(9);
    let normal = Normal::new(0.0, 0.2).expect("normal");
    let period = 200.0;
    let x: Vec<f64> = (0..10_000)
        .map(|i| (2.0 * PI * i as f64 / period).sin() + normal.sample(&mut r))
        .collect();
    let v = ami(&x, 300, &AmiConfig::default()).expect("valid");
    let (best, _) = v
        .iter()
        .enumerate()
        .skip(120)
        .fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, &y)| if y > acc.1 { (i, y) } else { acc },
        );
    assert!((best as f64 - period).abs() <= 3.0, "peak at lag {best}");
    // and the half-period lag sees the mirrored signal: also informative, but the quarter
    // period (sin vs cos) is the minimum in between.
    let quarter = v[40..=60].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        quarter < 0.5 * v[200],
        "quarter {quarter} vs period {}",
        v[200]
    );
}

#[test]
fn fixed_edges_and_mean_removal() {
    let x: Vec<f64> = (0..4000).map(|i| ((i * 37 % 101) as f64).sqrt()).collect();
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let per_window = ami(&x, 10, &AmiConfig::default()).expect("valid");
    let fixed = AmiConfig {
        edges: BinEdges::Fixed { min: lo, max: hi },
        ..AmiConfig::default()
    };
    let same = ami(&x, 10, &fixed).expect("valid");
    for (a, b) in per_window.iter().zip(&same) {
        assert!((a - b).abs() < 1e-12);
    }
    // Mean removal makes fixed edges relative to the mean: a shifted copy bins alike.
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let centred = AmiConfig {
        edges: BinEdges::Fixed {
            min: lo - mean,
            max: hi - mean,
        },
        remove_mean: true,
        ..AmiConfig::default()
    };
    let shifted: Vec<f64> = x.iter().map(|v| v + 100.0).collect();
    let c = ami(&shifted, 10, &centred).expect("valid");
    for (a, b) in per_window.iter().zip(&c) {
        assert!((a - b).abs() < 1e-9);
    }
    // Samples beyond fixed edges are clamped into the end bins, not dropped.
    let narrow = AmiConfig {
        edges: BinEdges::Fixed {
            min: lo + 1.0,
            max: hi - 1.0,
        },
        ..AmiConfig::default()
    };
    let b = Binned::new(&x, &narrow).expect("valid");
    assert_eq!(b.len(), x.len());
    assert!(b.indices().iter().all(|&i| (i as usize) < narrow.bins));
}

/// The straightforward estimator: one joint histogram per lag, c ln c by `ln` per cell, the
/// sums in row-major cell order. The library's kernels must give the same bits.
pub fn reference_ami(idx: &[u16], bins: usize, lag: usize) -> f64 {
    let m = idx.len() - lag;
    let mut h = vec![0u32; bins * bins];
    for n in 0..m {
        h[idx[n] as usize * bins + idx[n + lag] as usize] += 1;
    }
    let xlnx = |c: u32| {
        if c == 0 {
            0.0
        } else {
            let c = c as f64;
            c * c.ln()
        }
    };
    let (mut rows, mut cols) = (vec![0u32; bins], vec![0u32; bins]);
    let mut sum_joint = 0.0;
    for i in 0..bins {
        for j in 0..bins {
            let c = h[i * bins + j];
            if c > 0 {
                rows[i] += c;
                cols[j] += c;
                sum_joint += xlnx(c);
            }
        }
    }
    let sum_rows: f64 = rows.iter().map(|&c| xlnx(c)).sum();
    let sum_cols: f64 = cols.iter().map(|&c| xlnx(c)).sum();
    let mf = m as f64;
    (mf.ln() + (sum_joint - sum_rows - sum_cols) / mf).max(0.0)
}

#[test]
fn grouped_kernels_equal_the_reference_bit_for_bit() {
    use crate::common::{refs, Signal, Tone};
    use motordiag_features::park_modulus;
    // A Park modulus with a 2f ripple and noise, as in a window; bin counts on every kernel
    // path (B² ≤ 256, ≤ 1024, larger), lag ranges not a multiple of the group, and lags
    // near the end of the series (long tails).
    let mut s = Signal::balanced(10_000.0, 43.21, 6_000, 1.0, 0.3);
    s.tones.push(Tone {
        amp: [0.04; 3],
        harmonic: 1.0,
        phase: 0.4,
        seq: 1.0,
    });
    s.noise_sigma = 0.004;
    s.seed = 5;
    let x = s.generate();
    let p = refs(&x);
    let m = park_modulus(p[0], p[1], p[2]).expect("equal lengths");
    for bins in [2usize, 7, 16, 17, 32, 33, 100] {
        let b = Binned::new(
            &m,
            &AmiConfig {
                bins,
                ..AmiConfig::default()
            },
        )
        .expect("valid");
        for (lo, hi) in [(0usize, 0usize), (0, 12), (66, 166), (5_990, 5_999)] {
            let got = b.at_lags(lo..=hi).expect("lags");
            for (lag, g) in (lo..=hi).zip(&got) {
                let want = reference_ami(b.indices(), bins, lag);
                assert_eq!(
                    g.to_bits(),
                    want.to_bits(),
                    "bins {bins} lag {lag}: {g} vs {want}"
                );
                assert_eq!(b.at_lag(lag).expect("lag").to_bits(), want.to_bits());
            }
        }
    }
}

#[test]
fn one_hot_kernel_equals_the_reference_on_random_series_at_every_lag() {
    // White (no runs of equal bins) and random-walk (long runs) series, every bin count of
    // the one-hot kernel's reach, lag ranges of one and several passes, a series longer than
    // 65 536 samples (counts past u16) and one whose bins hold more than 255 samples in a row.
    let mut rng = rng(17);
    let white: Vec<f64> = (0..3_001).map(|_| rng.random::<f64>()).collect();
    let mut walk = vec![0.0f64; 70_001];
    for n in 1..walk.len() {
        walk[n] = walk[n - 1] + rng.random::<f64>() - 0.5;
    }
    for (series, ranges) in [
        (&white, vec![(0usize, 40usize), (1, 1), (2_950, 3_000)]),
        (&walk, vec![(66, 166), (69_990, 70_000)]),
    ] {
        for bins in [2usize, 3, 9, 16] {
            let cfg = AmiConfig {
                bins,
                ..AmiConfig::default()
            };
            let b = Binned::new(series, &cfg).expect("valid");
            for &(lo, hi) in &ranges {
                let got = b.at_lags(lo..=hi).expect("lags");
                assert_eq!(got.len(), hi - lo + 1);
                for (lag, g) in (lo..=hi).zip(&got) {
                    let want = reference_ami(b.indices(), bins, lag);
                    assert_eq!(g.to_bits(), want.to_bits(), "bins {bins} lag {lag}");
                }
            }
        }
    }
}
