//! Harmonic fits, sequence phasors with standard errors, and the range-edge flag.

use std::f64::consts::PI;

use motordiag_features::{
    estimate_supply, fit_harmonics, sequence_phasors, FeatureConfig, FeatureError,
    FeatureExtractor, FreqConfig, FreqMethod, HarmonicOrders, RangeEdge,
};
use rand_distr::{Distribution, Normal};

use crate::common::{refs, rng};

/// A complex number as (re, im).
type C = (f64, f64);

fn cmul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn polar(m: f64, ang: f64) -> C {
    (m * ang.cos(), m * ang.sin())
}

/// Phase phasors of a set with zero, positive and negative sequence i0, i1, i2 (a-b-c order:
/// b lags a by 120°): P_a = i0 + i1 + i2, P_b = i0 + α² i1 + α i2, P_c = i0 + α i1 + α² i2.
fn phase_phasors(i0: C, i1: C, i2: C) -> [C; 3] {
    let a = polar(1.0, 2.0 * PI / 3.0);
    let a2 = polar(1.0, 4.0 * PI / 3.0);
    let add = |x: C, y: C, z: C| (x.0 + y.0 + z.0, x.1 + y.1 + z.1);
    [
        add(i0, i1, i2),
        add(i0, cmul(a2, i1), cmul(a, i2)),
        add(i0, cmul(a, i1), cmul(a2, i2)),
    ]
}

/// Three phases: fundamental phasors `fund` at `f`, each harmonic (order, amplitude, sequence
/// ±1, phase) balanced, per-phase offsets and white noise of per-phase σ.
struct Real {
    fs: f64,
    f: f64,
    n: usize,
    fund: [C; 3],
    harmonics: Vec<(u32, f64, f64, f64)>,
    offsets: [f64; 3],
    sigma: [f64; 3],
}

impl Real {
    fn generate(&self, seed: u64) -> [Vec<f64>; 3] {
        let mut r = rng(seed);
        let normal = Normal::new(0.0, 1.0).expect("unit normal");
        std::array::from_fn(|k| {
            (0..self.n)
                .map(|i| {
                    let th = 2.0 * PI * self.f * i as f64 / self.fs;
                    let p = self.fund[k];
                    let mut v = self.offsets[k] + p.0 * th.cos() - p.1 * th.sin();
                    for &(h, amp, seq, ph) in &self.harmonics {
                        let h = h as f64;
                        v += amp * (h * th + ph + seq * h * k as f64 * 2.0 * PI / 3.0).cos();
                    }
                    v + self.sigma[k] * normal.sample(&mut r)
                })
                .collect()
        })
    }
}

/// A supply like a real motor's: 5th (negative sequence) 20 %, 7th 10 %, 11th 5 %, 13th 4 %.
fn real_harmonics() -> Vec<(u32, f64, f64, f64)> {
    vec![
        (5, 0.20, 1.0, 0.3),
        (7, 0.10, -1.0, -1.1),
        (11, 0.05, 1.0, 2.0),
        (13, 0.04, -1.0, 0.7),
    ]
}

fn close(a: C, b: C, tol: f64) -> bool {
    (a.0 - b.0).hypot(a.1 - b.1) < tol
}

#[test]
fn exact_unbalanced_set_with_harmonics_is_recovered() {
    let (i0, i1, i2) = (polar(0.01, 0.4), polar(1.0, -0.7), polar(0.04, 2.1));
    let s = Real {
        fs: 10_000.0,
        f: 43.21,
        n: 10_000,
        fund: phase_phasors(i0, i1, i2),
        harmonics: real_harmonics(),
        offsets: [0.02, -0.01, 0.005],
        sigma: [0.0; 3],
    };
    let x = s.generate(0);
    let sp = sequence_phasors(refs(&x), s.fs, s.f, &HarmonicOrders::default()).expect("fit");
    assert_eq!(sp.orders, (2..=15).collect::<Vec<u32>>());
    for (got, want) in [(sp.zero, i0), (sp.positive, i1), (sp.negative, i2)] {
        assert!(close((got.re, got.im), want, 1e-10), "{got:?} vs {want:?}");
    }
    let m1 = i1.0 * i1.0 + i1.1 * i1.1;
    let z = cmul(i2, (i1.0 / m1, -i1.1 / m1));
    let zr = sp.negative_ratio;
    assert!(close((zr.re, zr.im), z, 1e-10), "{zr:?} vs {z:?}");
    assert!((zr.magnitude - 0.04).abs() < 1e-10);
    for (p, want) in sp.phases.iter().zip(phase_phasors(i0, i1, i2)) {
        assert!(close((p.re, p.im), want, 1e-10));
        // Noise-free: the residual (hence every standard error) is round-off only.
        assert!(p.re_se < 1e-8 && p.magnitude_se < 1e-8, "{p:?}");
    }

    let h = fit_harmonics(refs(&x), s.fs, s.f, &HarmonicOrders::default()).expect("fit");
    let want_thd_num: f64 = real_harmonics().iter().map(|t| t.1 * t.1).sum::<f64>();
    for (k, ph) in h.phases.iter().enumerate() {
        let fund = phase_phasors(i0, i1, i2)[k];
        let a1 = fund.0.hypot(fund.1);
        assert!((ph.fundamental - a1).abs() < 1e-10);
        assert!((ph.fundamental_phase_rad - fund.1.atan2(fund.0)).abs() < 1e-9);
        for (order, amp, seq, phase) in real_harmonics() {
            let i = h
                .orders
                .iter()
                .position(|&o| o == order)
                .expect("order fitted");
            assert!((ph.amplitudes[i] - amp).abs() < 1e-10, "order {order}");
            let want = phase + seq * order as f64 * k as f64 * 2.0 * PI / 3.0;
            let d = (ph.phases_rad[i] - want + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                d.abs() < 1e-8,
                "order {order} phase {} vs {want}",
                ph.phases_rad[i]
            );
        }
        // Orders absent from the signal come out at round-off.
        let i2nd = h.orders.iter().position(|&o| o == 2).expect("order 2");
        assert!(ph.amplitudes[i2nd] < 1e-10);
        assert!((ph.thd - want_thd_num.sqrt() / a1).abs() < 1e-9);
        // The residual energy is Σx² − rᵀθ: round-off of order 1e-15·Σx², its RMS the root.
        assert!(ph.residual_rms < 1e-6, "{}", ph.residual_rms);
    }
}

#[test]
fn window_of_a_distorted_supply_has_the_noise_as_harmonic_residual() {
    // A single-tone fit leaves √(0.2² + 0.1² + 0.05² + 0.04²)/√2 ≈ 0.165 A of a 1 A
    // fundamental: more than the 10 % a gate allows. With the harmonics removed what is left
    // is the white noise, σ = 0.01 A.
    let sigma = 0.01;
    let s = Real {
        fs: 10_000.0,
        f: 49.87,
        n: 10_000,
        fund: phase_phasors((0.0, 0.0), polar(1.0, 0.2), polar(0.03, -1.0)),
        harmonics: real_harmonics(),
        offsets: [0.0; 3],
        sigma: [sigma; 3],
    };
    let x = s.generate(11);
    let fx = FeatureExtractor::new(&FeatureConfig::default(), s.fs).expect("valid");
    let w = fx.window(refs(&x)).expect("window");
    let single: f64 = real_harmonics().iter().map(|t| t.1 * t.1).sum::<f64>() / 2.0;
    let single = (single + sigma * sigma).sqrt();
    for (k, p) in w.supply.phases.iter().enumerate() {
        assert!(
            (p.residual_rms - single).abs() < 0.01 * single,
            "{} vs {single}",
            p.residual_rms
        );
        // N − 31 degrees of freedom out of N: the RMS is σ·√(1 − 31/N) within its 0.7 % spread.
        let want = sigma * (1.0 - 31.0 / 10_000.0f64).sqrt();
        assert!(
            (p.harmonic_residual_rms - want).abs() < 0.03 * want,
            "{} vs {want}",
            p.harmonic_residual_rms
        );
        let h = &w.harmonics.phases[k];
        assert_eq!(h.residual_rms, p.harmonic_residual_rms);
        assert!((h.fundamental - p.amplitude).abs() < 1e-3);
    }
    assert_eq!(w.harmonics.orders.len(), 14);
    assert!(
        (w.phasors.negative_ratio.magnitude - 0.03).abs()
            < 3.0 * w.phasors.negative_ratio.magnitude_se + 1e-4
    );
    assert_eq!(w.supply.range_edge, RangeEdge::Inside);
}

#[test]
fn standard_errors_match_the_spread_over_noise_realisations() {
    let (i0, i1, i2) = (polar(0.0, 0.0), polar(1.0, 0.5), polar(0.05, -2.0));
    let s = Real {
        fs: 5_000.0,
        f: 50.3,
        n: 2_000,
        fund: phase_phasors(i0, i1, i2),
        harmonics: real_harmonics(),
        offsets: [0.01, 0.0, -0.02],
        sigma: [0.03, 0.05, 0.08],
    };
    let trials = 300;
    // Per quantity: values over trials, mean reported SE.
    let mut vals = vec![Vec::new(); 8];
    let mut ses = [0.0; 8];
    for t in 0..trials {
        let x = s.generate(1000 + t as u64);
        let sp = sequence_phasors(refs(&x), s.fs, s.f, &HarmonicOrders::default()).expect("fit");
        let q = [
            (sp.positive.re, sp.positive.re_se),
            (sp.positive.im, sp.positive.im_se),
            (sp.negative.re, sp.negative.re_se),
            (sp.negative.im, sp.negative.im_se),
            (sp.negative.magnitude, sp.negative.magnitude_se),
            (sp.negative.angle_rad, sp.negative.angle_se_rad),
            (sp.negative_ratio.re, sp.negative_ratio.re_se),
            (sp.phases[2].magnitude, sp.phases[2].magnitude_se),
        ];
        for (i, (v, se)) in q.into_iter().enumerate() {
            vals[i].push(v);
            ses[i] += se / trials as f64;
        }
    }
    for (i, v) in vals.iter().enumerate() {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
        let r = sd / ses[i];
        assert!(
            (r - 1.0).abs() < 0.2,
            "quantity {i}: spread {sd:e} vs SE {:e}",
            ses[i]
        );
    }
    // And unbiased: the mean negative sequence is the true one within 4 SE of the mean.
    let m = |i: usize| vals[i].iter().sum::<f64>() / trials as f64;
    let se_mean = ses[2] / (trials as f64).sqrt();
    assert!((m(2) - i2.0).abs() < 4.0 * se_mean && (m(3) - i2.1).abs() < 4.0 * se_mean);
}

#[test]
fn supply_just_outside_the_range_is_flagged_as_clipped() {
    let (fs, n) = (10_000.0, 10_000);
    let tone = |f: f64| -> [Vec<f64>; 3] {
        std::array::from_fn(|k| {
            (0..n)
                .map(|i| (2.0 * PI * f * i as f64 / fs - k as f64 * 2.0 * PI / 3.0).cos())
                .collect()
        })
    };
    for method in [FreqMethod::Fast, FreqMethod::Grid] {
        let cfg = FreqConfig {
            method,
            ..FreqConfig::default()
        };
        for (f, want) in [
            (60.03, RangeEdge::Max),
            (61.5, RangeEdge::Max),
            (19.97, RangeEdge::Min),
            (59.7, RangeEdge::Inside),
            (20.4, RangeEdge::Inside),
            (43.0, RangeEdge::Inside),
        ] {
            let x = tone(f);
            let e = estimate_supply(refs(&x), fs, &cfg).expect("estimate");
            assert_eq!(
                e.range_edge, want,
                "{method:?} at {f} Hz: f̂ = {}",
                e.frequency_hz
            );
            assert_eq!(e.at_range_edge(), want != RangeEdge::Inside);
            if want == RangeEdge::Max {
                // The clipped reading: 60.000 Hz for a 60.03 Hz supply.
                assert!((e.frequency_hz - 60.0).abs() < 0.01, "{}", e.frequency_hz);
            }
        }
    }
}

#[test]
fn orders_above_nyquist_are_left_out_and_bad_orders_are_refused() {
    // 1 kHz, 60 Hz, 1 s: Nyquist less two bins is 498 Hz, so orders 2..=8.
    let o = HarmonicOrders::default().orders_below(60.0, 1_000.0, 1_000);
    assert_eq!(o, (2..=8).collect::<Vec<u32>>());
    let list = HarmonicOrders::List {
        orders: vec![13, 5, 7, 5, 11],
    };
    assert_eq!(
        list.orders_below(50.0, 10_000.0, 10_000),
        vec![5, 7, 11, 13]
    );
    for bad in [
        HarmonicOrders::List { orders: vec![1] },
        HarmonicOrders::UpTo { max_order: 0 },
        HarmonicOrders::UpTo { max_order: 65 },
    ] {
        let cfg = FreqConfig {
            harmonics: bad,
            ..FreqConfig::default()
        };
        let err = motordiag_features::FrequencyEstimator::new(&cfg, 10_000.0, 10_000)
            .expect_err("bad orders");
        assert!(matches!(err, FeatureError::BadConfig { .. }), "{err}");
    }
    let x: [Vec<f64>; 3] = std::array::from_fn(|_| vec![1.0, 2.0, 3.0, 4.0]);
    let err = fit_harmonics(refs(&x), 100.0, 70.0, &HarmonicOrders::default())
        .expect_err("above Nyquist");
    assert!(err.to_string().contains("frequency_hz"), "{err}");
}

#[test]
fn default_harmonics_are_not_serialised_and_others_round_trip() {
    // The classifier's model files store the feature config: the default stays as it was.
    let text = serde_json::to_string(&FreqConfig::default()).expect("json");
    assert!(!text.contains("harmonics"), "{text}");
    let cfg = FreqConfig {
        harmonics: HarmonicOrders::List { orders: vec![5, 7] },
        ..FreqConfig::default()
    };
    let text = serde_json::to_string(&cfg).expect("json");
    let back: FreqConfig = serde_json::from_str(&text).expect("parse");
    assert_eq!(back, cfg);
}
