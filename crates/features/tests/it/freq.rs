//! Supply-frequency estimator: Cramér–Rao bound, grid vs fast, robustness, wide ranges.

use std::f64::consts::PI;

use motordiag_features::{FreqConfig, FreqMethod, FrequencyEstimator};

use crate::common::{refs, rng, uniform, Signal, Tone};

/// RMSE of f̂ over `trials` random frequencies in 20–50 Hz and random phases, and the
/// Cramér–Rao bound's standard deviation, at `snr_db` per phase (A²/(2σ²)).
fn monte_carlo(snr_db: f64, trials: usize, seed: u64) -> (f64, f64) {
    let (fs, n, amp) = (10_000.0, 10_000, 1.0);
    let snr = 10f64.powf(snr_db / 10.0);
    let sigma = amp / (2.0 * snr).sqrt();
    let est = FrequencyEstimator::new(&FreqConfig::default(), fs, n).expect("valid config");
    let mut r = rng(seed);
    let mut se = 0.0;
    for t in 0..trials {
        let f = uniform(&mut r, 20.0, 50.0);
        let mut s = Signal::balanced(fs, f, n, amp, uniform(&mut r, -PI, PI));
        s.noise_sigma = sigma;
        s.seed = seed * 1000 + t as u64;
        let x = s.generate();
        let e = est.estimate(refs(&x)).expect("estimate");
        se += (e.frequency_hz - f).powi(2);
    }
    let rmse = (se / trials as f64).sqrt();
    let eta = 3.0 * amp * amp / (2.0 * sigma * sigma);
    let nf = n as f64;
    let crb = 12.0 * fs * fs / ((2.0 * PI).powi(2) * eta * nf * (nf * nf - 1.0));
    (rmse, crb.sqrt())
}

#[test]
fn rmse_within_1_5_cramer_rao_at_20_db() {
    let (rmse, crb) = monte_carlo(20.0, 120, 1);
    assert!(rmse < 1.5 * crb, "RMSE {rmse:e} Hz vs CRB {crb:e} Hz");
    // An estimator cannot beat the bound by much: a check that the bound is computed right.
    assert!(
        rmse > 0.7 * crb,
        "RMSE {rmse:e} Hz suspiciously below CRB {crb:e} Hz"
    );
}

#[test]
fn rmse_within_1_5_cramer_rao_at_40_db() {
    let (rmse, crb) = monte_carlo(40.0, 120, 2);
    assert!(rmse < 1.5 * crb, "RMSE {rmse:e} Hz vs CRB {crb:e} Hz");
    assert!(
        rmse > 0.7 * crb,
        "RMSE {rmse:e} Hz suspiciously below CRB {crb:e} Hz"
    );
}

#[test]
fn grid_and_fast_agree_within_the_grid_step_and_fast_is_the_better_maximum() {
    let (fs, n) = (10_000.0, 10_000);
    let cfg = FreqConfig {
        grid_points: 2001,
        ..FreqConfig::default()
    };
    let step = (cfg.max_hz - cfg.min_hz) / (cfg.grid_points - 1) as f64;
    let est = FrequencyEstimator::new(&cfg, fs, n).expect("valid");
    let mut r = rng(3);
    for t in 0..3 {
        let f = uniform(&mut r, 20.0, 50.0);
        let mut s = Signal::balanced(fs, f, n, 1.0, 0.3 * t as f64);
        s.noise_sigma = 0.05;
        s.seed = t;
        let x = s.generate();
        let fast = est.estimate_fast(refs(&x)).expect("fast");
        let grid = est.estimate_grid(refs(&x)).expect("grid");
        assert!(
            (fast.frequency_hz - grid.frequency_hz).abs() <= step,
            "{} vs {}",
            fast.frequency_hz,
            grid.frequency_hz
        );
        // Fast finds the continuous maximum of J: no grid point and not the truth beats it.
        assert!(fast.cost >= grid.cost * (1.0 - 1e-12));
        assert!(fast.cost >= est.cost(refs(&x), f).expect("cost") * (1.0 - 1e-12));
    }
}

#[test]
fn paper_model_without_offset_also_agrees_with_its_grid() {
    let cfg = FreqConfig {
        fit_offset: false,
        grid_points: 801,
        min_hz: 40.0,
        max_hz: 60.0,
        ..FreqConfig::default()
    };
    let est = FrequencyEstimator::new(&cfg, 10_000.0, 5000).expect("valid");
    let x = Signal::balanced(10_000.0, 47.77, 5000, 1.0, 0.1).generate();
    let fast = est.estimate_fast(refs(&x)).expect("fast");
    let grid = est.estimate_grid(refs(&x)).expect("grid");
    assert!((fast.frequency_hz - 47.77).abs() < 1e-6);
    assert!((fast.frequency_hz - grid.frequency_hz).abs() <= 20.0 / 800.0);
    assert_eq!(fast.phases[0].offset, 0.0);
}

#[test]
fn robust_to_harmonics_offsets_and_unbalance() {
    let (fs, n, f) = (10_000.0, 10_000, 31.4);
    let mut s = Signal::balanced(fs, f, n, 1.0, 0.5);
    s.tones[0].amp = [1.0, 0.8, 1.3];
    for h in [5.0, 7.0] {
        // 5 % harmonics; the 5th is a negative-sequence one in a real drive, the 7th positive.
        s.tones.push(Tone {
            amp: [0.05; 3],
            harmonic: h,
            phase: 1.0,
            seq: if h == 5.0 { 1.0 } else { -1.0 },
        });
    }
    s.offsets = [0.3, -0.2, 0.05];
    s.noise_sigma = 0.01;
    let x = s.generate();
    let est = FrequencyEstimator::new(&FreqConfig::default(), fs, n).expect("valid");
    let e = est.estimate(refs(&x)).expect("estimate");
    // Harmonic leakage into the fundamental's lobe is far below the noise-limited accuracy.
    assert!((e.frequency_hz - f).abs() < 1e-4, "f̂ {}", e.frequency_hz);
    for (k, p) in e.phases.iter().enumerate() {
        assert!(
            (p.amplitude - s.tones[0].amp[k]).abs() < 2e-3,
            "phase {k}: {p:?}"
        );
        assert!((p.offset - s.offsets[k]).abs() < 1e-3, "phase {k}: {p:?}");
        let want = 0.5 - k as f64 * 2.0 * PI / 3.0;
        let d = (p.phase_rad - want + PI).rem_euclid(2.0 * PI) - PI;
        assert!(d.abs() < 3e-3, "phase {k}: {p:?}");
        // The residual is the harmonics plus the noise.
        let expect_rms = (2.0 * 0.05f64.powi(2) / 2.0 + 0.01f64.powi(2)).sqrt();
        assert!((p.residual_rms / expect_rms - 1.0).abs() < 0.05, "{p:?}");
    }
}

#[test]
fn works_from_1_to_400_hz_and_1_khz_to_100_khz() {
    // Windows of 2.5 periods of the lowest frequency (1 Hz): the hardest legal case for the
    // lowest frequencies, where the negative-frequency image sits next to the tone.
    for &fs in &[1_000.0, 10_000.0, 100_000.0] {
        let n = (2.5 * fs) as usize;
        let cfg = FreqConfig {
            min_hz: 1.0,
            max_hz: 400.0,
            ..FreqConfig::default()
        };
        let est = FrequencyEstimator::new(&cfg, fs, n).expect("valid");
        for &f in &[1.05, 3.3, 49.9, 233.0, 399.0] {
            let mut s = Signal::balanced(fs, f, n, 2.0, 0.7);
            s.offsets = [0.1, 0.0, -0.1];
            let x = s.generate();
            let e = est.estimate(refs(&x)).expect("estimate");
            assert!(
                (e.frequency_hz - f).abs() < 1e-7 * f.max(1.0),
                "fs {fs} f {f}: {}",
                e.frequency_hz
            );
            assert!((e.phases[0].amplitude - 2.0).abs() < 1e-6);
        }
    }
}

#[test]
fn estimator_is_deterministic_and_cost_matches_direct_projection() {
    // J(ω) = (1/3) Σ_k ‖P x_k‖² against a direct normal-equation solve with cos/sin per sample.
    let mut s = Signal::balanced(2000.0, 60.0, 1000, 1.0, 0.0);
    s.noise_sigma = 0.3;
    s.offsets = [1.0, 2.0, 3.0];
    let x = s.generate();
    let est = FrequencyEstimator::new(&FreqConfig::default(), 2000.0, 1000).expect("valid");
    let f = 57.3;
    let w = 2.0 * PI * f / 2000.0;
    let mut direct = 0.0;
    for xk in &x {
        let basis = |i: usize| [1.0, (w * i as f64).cos(), (w * i as f64).sin()];
        let mut m = [[0.0f64; 3]; 3];
        let mut b = [0.0f64; 3];
        for (i, &v) in xk.iter().enumerate() {
            let g = basis(i);
            for r in 0..3 {
                b[r] += g[r] * v;
                for c in 0..3 {
                    m[r][c] += g[r] * g[c];
                }
            }
        }
        let theta = solve_gauss(m, b);
        // ‖P x‖² of the mean-removed series = bᵀθ − (Σx)²/N.
        let sum: f64 = xk.iter().sum();
        direct += (b[0] * theta[0] + b[1] * theta[1] + b[2] * theta[2] - sum * sum / 1000.0) / 3.0;
    }
    let j = est.cost(refs(&x), f).expect("cost");
    assert!((j - direct).abs() < 1e-8 * direct, "{j} vs {direct}");
    let a = est.estimate(refs(&x)).expect("a");
    let b = est.estimate(refs(&x)).expect("b");
    assert_eq!(a, b);
}

#[allow(clippy::needless_range_loop)] // textbook elimination, indices as in print
fn solve_gauss(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .expect("rows");
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = m[r][c] / m[c][c];
            for k in c..3 {
                m[r][k] -= f * m[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        x[r] = (b[r] - (r + 1..3).map(|k| m[r][k] * x[k]).sum::<f64>()) / m[r][r];
    }
    x
}

#[test]
fn grid_method_is_selectable() {
    let cfg = FreqConfig {
        method: FreqMethod::Grid,
        grid_points: 401,
        ..FreqConfig::default()
    };
    let x = Signal::balanced(10_000.0, 40.0, 10_000, 1.0, 0.0).generate();
    let e = FrequencyEstimator::new(&cfg, 10_000.0, 10_000)
        .expect("valid")
        .estimate(refs(&x))
        .expect("estimate");
    // 40 Hz is exactly grid point 200 of 20..60 in 0.1 Hz steps.
    assert!((e.frequency_hz - 40.0).abs() < 1e-9);
}

#[test]
fn the_coarse_search_finds_the_supply_in_any_sequence() {
    // The coarse search reads the Park vector's spectrum at ±f (and the zero sequence's
    // when it carries power): a supply of either phase order, one phase alone, a strongly
    // unbalanced one and three copies of one signal (no Park vector at all) must all give
    // the continuous maximum of J, which the grid brackets.
    let (fs, n) = (10_000.0, 10_000);
    let cfg = FreqConfig {
        grid_points: 2001,
        ..FreqConfig::default()
    };
    let step = (cfg.max_hz - cfg.min_hz) / (cfg.grid_points - 1) as f64;
    let est = FrequencyEstimator::new(&cfg, fs, n).expect("valid");
    let cases: [(&str, f64, [f64; 3]); 6] = [
        ("positive sequence", -1.0, [1.0; 3]),
        ("negative sequence", 1.0, [1.0; 3]),
        ("one phase alone", -1.0, [1.0, 0.0, 0.0]),
        ("unbalanced", -1.0, [1.0, 0.2, 0.6]),
        ("zero sequence", 0.0, [1.0; 3]),
        // Without noise: the Park vector is exactly zero.
        ("three exact copies", 0.0, [1.0; 3]),
    ];
    let mut r = rng(11);
    for (name, seq, amp) in cases.into_iter().flat_map(|c| [c; 4]) {
        let f = uniform(&mut r, 21.0, 59.0);
        let mut s = Signal::balanced(fs, f, n, 1.0, 0.7);
        s.tones[0].seq = seq;
        s.tones[0].amp = amp;
        s.noise_sigma = if name == "three exact copies" {
            0.0
        } else {
            0.01
        };
        s.seed = 5;
        let x = s.generate();
        if s.noise_sigma == 0.0 {
            assert!(x[0] == x[1] && x[1] == x[2], "{name}: three copies");
        }
        let fast = est.estimate_fast(refs(&x)).expect("fast");
        let grid = est.estimate_grid(refs(&x)).expect("grid");
        assert!(
            (fast.frequency_hz - f).abs() < 1e-3,
            "{name}: f̂ {} vs {f}",
            fast.frequency_hz
        );
        assert!(
            (fast.frequency_hz - grid.frequency_hz).abs() <= step,
            "{name}: {} vs grid {}",
            fast.frequency_hz,
            grid.frequency_hz
        );
        assert!(fast.cost >= grid.cost * (1.0 - 1e-12), "{name}");
    }
}
