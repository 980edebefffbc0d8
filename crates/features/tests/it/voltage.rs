//! Voltage features: the healthy motor's `Y₋ V₋` removed from `I₋` leaves zero (within its
//! standard error) on any unbalance, and an injected negative-sequence current comes back,
//! its angle pointing at the phase.

use motordiag_features::{
    FeatureConfig, FeatureError, FeatureExtractor, FeatureSet, NegativeSequenceCircuit,
    WindowFeatures, WindowStream, VOLTAGE_FEATURES,
};

use crate::common::{refs, Signal, Tone};

/// The paper's 500 W twin's circuit (phase means).
fn circuit() -> NegativeSequenceCircuit {
    NegativeSequenceCircuit {
        stator_resistance_ohm: 2.3,
        stator_leakage_h: 5e-3,
        magnetizing_h: 90e-3,
        rotor_resistance_ohm: 3.1,
        rotor_leakage_h: 1e-3,
        speed_ripple: None,
        asymmetry: [0.0; 2],
    }
}

/// `(magnitude, angle)` of a complex `[re, im]`.
fn polar(c: [f64; 2]) -> (f64, f64) {
    (c[0].hypot(c[1]), c[1].atan2(c[0]))
}

fn mul(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// Three phases `Re(X₊ a^{−k} e^{jωn}) + Re(X₋ a^{k} e^{jωn})` plus seeded white noise.
fn three(
    fs: f64,
    f: f64,
    n: usize,
    pos: [f64; 2],
    neg: [f64; 2],
    sigma: f64,
    seed: u64,
) -> [Vec<f64>; 3] {
    let tone = |c: [f64; 2], seq: f64| {
        let (m, a) = polar(c);
        Tone {
            amp: [m; 3],
            harmonic: 1.0,
            phase: a,
            seq,
        }
    };
    Signal {
        fs,
        f,
        n,
        tones: vec![tone(pos, -1.0), tone(neg, 1.0)],
        offsets: [0.0; 3],
        noise_sigma: sigma,
        seed,
    }
    .generate()
}

struct Case {
    u: f64,
    angle: f64,
    f: f64,
    slip: f64,
    /// Injected negative-sequence current relative to I₊, turned to V₊'s angle.
    inject: [f64; 2],
    seed: u64,
}

/// A healthy motor (circuit currents) on an unbalanced supply, 0.5 % noise on voltages and
/// currents, plus `inject` as extra negative-sequence current.
fn window(c: &Case) -> (WindowFeatures, [f64; 2]) {
    let fs = 10_000.0;
    let n = 10_000;
    let cc = circuit();
    let vp = [80.0 * c.f / 50.0, 0.0];
    let vn = [c.u * vp[0] * c.angle.cos(), c.u * vp[0] * c.angle.sin()];
    let yp = cc.positive_admittance(c.f, c.slip);
    let yn = cc.admittance(c.f, c.slip);
    let ip = mul([yp.re, yp.im], vp);
    let ip_abs = ip[0].hypot(ip[1]);
    // ΔI₋ = inject · |I₊| · e^{j arg V₊} (arg V₊ = 0 here).
    let extra = [c.inject[0] * ip_abs, c.inject[1] * ip_abs];
    let mut i_n = mul([yn.re, yn.im], vn);
    i_n = [i_n[0] + extra[0], i_n[1] + extra[1]];
    let v = three(fs, c.f, n, vp, vn, 0.005 * vp[0], c.seed);
    let i = three(fs, c.f, n, ip, i_n, 0.005 * ip_abs, c.seed + 1000);
    let ex = FeatureExtractor::new(&FeatureConfig::default(), fs).expect("valid");
    let w = ex
        .window_with_voltages(refs(&i), refs(&v), &cc)
        .expect("features");
    (w, extra)
}

#[test]
fn healthy_unbalanced_residual_is_within_its_standard_error_of_zero() {
    let mut z2 = Vec::new();
    let mut seed = 1;
    for u in [0.0, 0.005, 0.01, 0.02] {
        for angle in [0.0, 1.3, -2.4] {
            for (f, slip) in [(30.0, 0.03), (50.0, 0.08)] {
                seed += 2;
                let c = Case {
                    u,
                    angle,
                    f,
                    slip,
                    inject: [0.0; 2],
                    seed,
                };
                let (w, _) = window(&c);
                let v = w.voltage.as_ref().expect("voltage features");
                assert!(
                    (v.slip - slip).abs() < 2e-3 * slip,
                    "slip {} vs {slip}",
                    v.slip
                );
                assert!(
                    v.residual_z < 4.0,
                    "u {u} angle {angle} f {f}: z {}",
                    v.residual_z
                );
                z2.push(v.residual_z * v.residual_z);
                // The residual is far below the unbalance current it removed.
                if u >= 0.01 {
                    assert!(v.residual.magnitude < 0.01 * v.expected_negative.magnitude);
                    assert!(v.ripple_expected_rel > 10.0 * v.ripple_residual_rel);
                }
                let x = w.vector(FeatureSet::Voltage);
                assert_eq!(x.len(), VOLTAGE_FEATURES.len());
                assert!(x.iter().all(|v| v.is_finite()));
            }
        }
    }
    // |ΔI₋|² / (tr C / 2) is χ² with 2 degrees of freedom when the standard errors are right.
    let m = z2.iter().sum::<f64>() / z2.len() as f64;
    assert!((1.2..3.0).contains(&m), "mean z² {m}");
}

#[test]
fn an_injected_negative_sequence_current_comes_back_and_points_at_its_phase() {
    for (k, deg) in [(0usize, -5.0f64), (1, 115.0), (2, -125.0)] {
        let r = 0.001;
        let inject = [r * deg.to_radians().cos(), r * deg.to_radians().sin()];
        let c = Case {
            u: 0.02,
            angle: 0.9,
            f: 40.0,
            slip: 0.05,
            inject,
            seed: 40 + k as u64,
        };
        let (w, _) = window(&c);
        let v = w.voltage.as_ref().expect("voltage features");
        let got = &v.residual_ratio;
        let err = (got.re - inject[0]).hypot(got.im - inject[1]);
        let se = (0.5 * (got.re_se.powi(2) + got.im_se.powi(2))).sqrt();
        assert!(err < 4.0 * se, "phase {k}: {err:e} vs se {se:e}");
        // 0.5 % voltage noise through |Y₋| ≈ 5.6 |Y₊|: 2.3e-4 of I₊ per 1 s window, the
        // voltage's share dominating (docs/design.md §9.4).
        assert!(se > 1.5e-4 && se < 3e-4, "se {se:e}");
        assert_eq!(v.faulted_phase(), k);
        assert!(v.residual_z > 3.0, "{}", v.residual_z);
        assert!(
            (v.ripple_residual_rel - r).abs() < 0.3 * r,
            "{}",
            v.ripple_residual_rel
        );
    }
}

#[test]
fn the_stream_gives_the_batch_windows_and_wants_the_voltages() {
    let (fs, f, n) = (10_000.0, 45.0, 25_000);
    let cc = circuit();
    let v = three(fs, f, n, [72.0, 0.0], [0.7, 0.4], 0.3, 5);
    let i = three(fs, f, n, [4.0, -3.0], [0.5, 0.2], 0.02, 6);
    let ex = FeatureExtractor::new(&FeatureConfig::default(), fs).expect("valid");
    let batch = ex
        .windows_with_voltages(refs(&i), refs(&v), &cc, FeatureSet::Voltage)
        .expect("windows");
    assert_eq!(batch.len(), 2);
    let mut s = WindowStream::with_voltages(ex.clone(), FeatureSet::Voltage, cc).expect("valid");
    assert!(s.uses_voltages());
    let mut got = Vec::new();
    for (a, b) in [(0, 3_333), (3_333, 17_000), (17_000, n)] {
        fn cut(x: &[Vec<f64>; 3], a: usize, b: usize) -> [&[f64]; 3] {
            [&x[0][a..b], &x[1][a..b], &x[2][a..b]]
        }
        got.extend(
            s.push_with_voltages(cut(&i, a, b), cut(&v, a, b))
                .expect("pushed"),
        );
    }
    let got: Vec<WindowFeatures> = got.into_iter().map(|w| w.outcome.expect("ok")).collect();
    assert_eq!(got, batch);
    // The current-only push on a voltage stream is refused with a clear error.
    let e = s.push(refs(&i)).expect_err("needs voltages");
    assert_eq!(e, FeatureError::MissingVoltages);
    assert!(e.to_string().contains("phase voltages"), "{e}");
    // A non-finite voltage sample is reported on its signal.
    let mut bad = v.clone();
    bad[1][12_000] = f64::NAN;
    let mut s = WindowStream::with_voltages(ex.clone(), FeatureSet::Voltage, cc).expect("valid");
    let w = s.push_with_voltages(refs(&i), refs(&bad)).expect("pushed");
    assert!(w[0].outcome.is_ok());
    let issue = w[1].outcome.as_ref().expect_err("bad sample").to_string();
    assert!(issue.contains("vb") && issue.contains("12000"), "{issue}");
    // A stream without voltage features ignores the voltages.
    let mut plain = WindowStream::new(ex.clone(), FeatureSet::Physics);
    let w = plain
        .push_with_voltages(refs(&i), refs(&bad))
        .expect("pushed");
    assert!(w
        .iter()
        .all(|w| w.outcome.as_ref().is_ok_and(|f| f.voltage.is_none())));
    // Dead voltage channels: that window says why, the others go on.
    let mut dead = v.clone();
    for p in &mut dead {
        p[..10_000].fill(0.0);
    }
    let mut s = WindowStream::with_voltages(ex.clone(), FeatureSet::Voltage, cc).expect("valid");
    let w = s.push_with_voltages(refs(&i), refs(&dead)).expect("pushed");
    let e = w[0]
        .outcome
        .as_ref()
        .expect_err("dead voltages")
        .to_string();
    assert!(e.contains("no positive-sequence fundamental"), "{e}");
    assert!(w[1].outcome.is_ok());
    // Bad inputs are errors, not panics.
    let short = [&v[0][..100], &v[1][..100], &v[2][..100]];
    let e = ex
        .windows_with_voltages(refs(&i), short, &cc, FeatureSet::Voltage)
        .expect_err("length");
    assert!(
        matches!(
            e,
            FeatureError::VoltageLengthMismatch {
                currents: 25_000,
                ..
            }
        ),
        "{e}"
    );
    let broken = NegativeSequenceCircuit {
        rotor_resistance_ohm: -1.0,
        ..cc
    };
    let e = ex
        .windows_with_voltages(refs(&i), refs(&v), &broken, FeatureSet::Voltage)
        .expect_err("circuit");
    assert!(
        e.to_string().contains("circuit.rotor_resistance_ohm"),
        "{e}"
    );
    // Without voltage features the vector of the Voltage set is NaN, the others unchanged.
    let w = ex
        .window([&i[0][..10_000], &i[1][..10_000], &i[2][..10_000]])
        .expect("ok");
    assert!(w.vector(FeatureSet::Voltage).iter().all(|x| x.is_nan()));
    assert_eq!(
        w.vector(FeatureSet::Physics),
        batch[0].vector(FeatureSet::Physics)
    );
}
