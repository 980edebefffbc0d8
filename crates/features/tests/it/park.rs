//! Park's vector: eq. (2) and the negative-sequence ripple derived in the crate docs.

use std::f64::consts::PI;

use motordiag_features::{
    estimate_supply, fit_tone, park, park_modulus, rms_imbalance, sequence_components, FreqConfig,
};

use crate::common::{refs, Signal, Tone};

#[test]
fn balanced_set_gives_constant_modulus_sqrt6_over_2_im() {
    for &(amp, f, phase) in &[(1.0, 50.0, 0.0), (3.7, 23.3, 1.1), (0.02, 377.0, -2.5)] {
        let x = Signal::balanced(10_000.0, f, 2000, amp, phase).generate();
        let m = park_modulus(&x[0], &x[1], &x[2]).expect("equal lengths");
        let expect = 6f64.sqrt() / 2.0 * amp;
        for v in m {
            assert!(
                (v - expect).abs() < 1e-12 * expect.max(1.0),
                "{v} vs {expect}"
            );
        }
    }
}

#[test]
fn park_components_follow_eq2() {
    // i_a = i_M cos θ etc. give I_d = √(3/2) i_M cos θ, I_q = √(3/2) i_M sin θ (eq. 2 up to
    // the paper's choice of time origin).
    let x = Signal::balanced(5000.0, 50.0, 200, 2.0, 0.3).generate();
    let p = park(&x[0], &x[1], &x[2]).expect("equal lengths");
    for i in 0..200 {
        let th = 2.0 * PI * 50.0 * i as f64 / 5000.0 + 0.3;
        assert!((p.d[i] - 1.5f64.sqrt() * 2.0 * th.cos()).abs() < 1e-12);
        assert!((p.q[i] - 1.5f64.sqrt() * 2.0 * th.sin()).abs() < 1e-12);
    }
}

/// I1 positive sequence plus I2 negative sequence, phases φ1 and φ2.
fn unbalanced(i1: f64, i2: f64, phi1: f64, phi2: f64, f: f64, n: usize) -> Signal {
    let mut s = Signal::balanced(10_000.0, f, n, i1, phi1);
    s.tones.push(Tone {
        amp: [i2; 3],
        harmonic: 1.0,
        phase: phi2,
        seq: 1.0,
    });
    s
}

#[test]
fn negative_sequence_ripple_has_predicted_amplitude() {
    // |park| = √(3/2)·√(I1² + I2² + 2 I1 I2 cos(2ωt + ψ)): peak to peak exactly √6·I2, 2f
    // component √(3/2)·I2·(1 − (I2/I1)²/8 + …).
    let (i1, i2, f) = (2.0, 0.1, 50.0);
    let x = unbalanced(i1, i2, 0.4, -1.3, f, 10_000).generate();
    let m = park_modulus(&x[0], &x[1], &x[2]).expect("equal lengths");
    let (lo, hi) = m
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let pp = hi - lo;
    assert!((pp - 6f64.sqrt() * i2).abs() < 1e-3 * pp, "p-p {pp}");
    let tone = fit_tone(&m, 10_000.0, 2.0 * f).expect("valid tone");
    let eps = i2 / i1;
    let predicted = 1.5f64.sqrt() * i2 * (1.0 - eps * eps / 8.0);
    assert!(
        (tone.amplitude - predicted).abs() < 1e-4 * predicted,
        "2f {} vs {predicted}",
        tone.amplitude
    );
    // Mean of the modulus: √(3/2)·I1·(1 + ε²/4 + …).
    let mean = m.iter().sum::<f64>() / m.len() as f64;
    assert!((tone.offset - mean).abs() < 1e-9);
    assert!((mean - 1.5f64.sqrt() * i1 * (1.0 + eps * eps / 4.0)).abs() < 1e-5 * mean);
}

#[test]
fn sequence_components_recover_i2_over_i1() {
    let (i1, i2, phi1, phi2) = (1.5, 0.075, 0.7, 2.9);
    let x = unbalanced(i1, i2, phi1, phi2, 37.0, 10_000).generate();
    let est = estimate_supply(refs(&x), 10_000.0, &FreqConfig::default()).expect("valid");
    let s = sequence_components(&est.phases);
    assert!((s.positive - i1).abs() < 1e-6, "{s:?}");
    assert!((s.negative - i2).abs() < 1e-6, "{s:?}");
    assert!((s.ratio - i2 / i1).abs() < 1e-6);
    let d = (s.angle_rad - (phi2 - phi1) + PI).rem_euclid(2.0 * PI) - PI;
    assert!(d.abs() < 1e-5, "angle {}", s.angle_rad);
}

#[test]
fn rms_imbalance_matches_amplitudes() {
    // 50 whole periods: RMS_k = A_k/√2 exactly.
    let mut s = Signal::balanced(10_000.0, 50.0, 10_000, 1.0, 0.2);
    s.tones[0].amp = [1.0, 0.9, 1.2];
    s.offsets = [5.0, -3.0, 0.0]; // offsets do not count
    let x = s.generate();
    let mean = (1.0 + 0.9 + 1.2) / 3.0;
    let expect = (1.2 - mean) / mean;
    let got = rms_imbalance(refs(&x)).expect("valid");
    assert!((got - expect).abs() < 1e-9, "{got} vs {expect}");
}
