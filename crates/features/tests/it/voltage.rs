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

/// One second of a log: supply unbalance `u` at `angle` (rad, from V₊) and an injected
/// negative-sequence current `inject` relative to I₊ (turned to V₊).
#[derive(Clone, Copy)]
struct Second {
    u: f64,
    angle: f64,
    inject: [f64; 2],
}

const F: f64 = 40.0;
const SLIP: f64 = 0.05;

/// A log of whole seconds at 40 Hz, 10 kHz (an integer number of periods a second, so the
/// seconds join without a phase step), 0.5 % noise on voltages and currents.
fn log_of(seconds: &[Second], seed: u64) -> ([Vec<f64>; 3], [Vec<f64>; 3]) {
    let (fs, n) = (10_000.0, 10_000);
    let cc = circuit();
    let vp = [80.0 * F / 50.0, 0.0];
    let yp = cc.positive_admittance(F, SLIP);
    let yn = cc.admittance(F, SLIP);
    let ip = mul([yp.re, yp.im], vp);
    let ip_abs = ip[0].hypot(ip[1]);
    let (mut i, mut v): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    for (k, s) in seconds.iter().enumerate() {
        let vn = [s.u * vp[0] * s.angle.cos(), s.u * vp[0] * s.angle.sin()];
        let mut i_n = mul([yn.re, yn.im], vn);
        i_n = [i_n[0] + s.inject[0] * ip_abs, i_n[1] + s.inject[1] * ip_abs];
        let seed = seed + 10 * k as u64;
        let vs = three(fs, F, n, vp, vn, 0.005 * vp[0], seed);
        let is = three(fs, F, n, ip, i_n, 0.005 * ip_abs, seed + 5);
        for p in 0..3 {
            v[p].extend_from_slice(&vs[p]);
            i[p].extend_from_slice(&is[p]);
        }
    }
    (i, v)
}

fn voltage_windows(seconds: &[Second], seed: u64) -> Vec<WindowFeatures> {
    let (i, v) = log_of(seconds, seed);
    let ex = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    ex.windows_with_voltages(refs(&i), refs(&v), &circuit(), FeatureSet::Voltage)
        .expect("windows")
}

fn se_of(p: &motordiag_features::Phasor) -> f64 {
    (0.5 * (p.re_se.powi(2) + p.im_se.powi(2))).sqrt()
}

#[test]
fn averaging_the_unbalance_shrinks_the_voltage_share_of_the_standard_error() {
    let cc = circuit();
    // §9.5: SE(ΔI₋/I₊) = √(2/(3N)) √((n_v |Y₋/Y₊|)²/k + n_i²), n_v = n_i = 0.5 %.
    let (yp, yn) = (cc.positive_admittance(F, SLIP), cc.admittance(F, SLIP));
    let gain = yn.magnitude / yp.magnitude;
    let predicted = |k: f64| (2.0 / 30_000f64).sqrt() * 0.005 * (gain * gain / k + 1.0).sqrt();
    let steady = Second {
        u: 0.02,
        angle: 0.7,
        inject: [0.0; 2],
    };
    let mut z2 = Vec::new();
    for seed in [1, 2, 3] {
        let w = voltage_windows(&[steady; 12], 100 * seed);
        for (j, w) in w.iter().enumerate() {
            let v = w.voltage.as_ref().expect("voltage features");
            let k = (j + 1).min(8);
            assert_eq!(v.unbalance_windows, k, "window {j}");
            let se = se_of(&v.residual_ratio);
            let p = predicted(k as f64);
            assert!((se / p - 1.0).abs() < 0.1, "window {j}: se {se:e} vs {p:e}");
            // The averaged unbalance factor is the supply's, within its error.
            let err =
                (v.unbalance.re - 0.02 * 0.7f64.cos()).hypot(v.unbalance.im - 0.02 * 0.7f64.sin());
            assert!(err < 4.0 * se_of(&v.unbalance), "window {j}: {err:e}");
            assert!(v.residual_z < 4.0, "window {j}: z {}", v.residual_z);
            z2.push(v.residual_z * v.residual_z);
        }
        // From the eighth window on the SE is 2.4× smaller than one window's.
        let first = se_of(&w[0].voltage.as_ref().expect("v").residual_ratio);
        let last = se_of(&w[11].voltage.as_ref().expect("v").residual_ratio);
        assert!(first / last > 2.2, "{first:e} / {last:e}");
    }
    // Healthy: |ΔI₋|²/(tr C/2) is χ² with 2 degrees of freedom, mean 2, when the SEs are right.
    let m = z2.iter().sum::<f64>() / z2.len() as f64;
    assert!((1.2..3.0).contains(&m), "mean z² {m}");
}

#[test]
fn a_step_of_the_supply_unbalance_restarts_the_average_and_raises_no_fault() {
    let before = Second {
        u: 0.01,
        angle: 0.3,
        inject: [0.0; 2],
    };
    // A change of 0.5 % unbalance (a single-phase load switching elsewhere), and a small
    // one of 0.05 %: both far beyond the noise of V₋/V₊ (4e-5 a window).
    for after in [
        Second {
            u: 0.015,
            angle: -1.1,
            ..before
        },
        Second {
            u: 0.0105,
            ..before
        },
    ] {
        let mut log = vec![before; 6];
        log.extend([after; 6]);
        let w = voltage_windows(&log, 7);
        for (j, w) in w.iter().enumerate() {
            let v = w.voltage.as_ref().expect("voltage features");
            let k = if j < 6 { j + 1 } else { j - 5 };
            assert_eq!(v.unbalance_windows, k, "window {j}");
            assert!(v.residual_z < 4.0, "window {j}: z {}", v.residual_z);
        }
    }
    // Without the restart the old average would have been used: the step's Y₋ ΔV₋ is
    // hundreds of standard errors (the reset is what keeps it out).
    let per_window = FeatureConfig {
        voltage: motordiag_features::UnbalanceAverage {
            reset_threshold_se: 1e9,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut log = vec![before; 6];
    log.extend([Second { u: 0.015, ..before }; 2]);
    let (i, v) = log_of(&log, 7);
    let ex = FeatureExtractor::new(&per_window, 10_000.0).expect("valid");
    let w = ex
        .windows_with_voltages(refs(&i), refs(&v), &circuit(), FeatureSet::Voltage)
        .expect("windows");
    assert!(w[6].voltage.as_ref().expect("v").residual_z > 20.0);
}

#[test]
fn a_fault_switched_on_mid_log_is_detected_from_its_first_window() {
    // Phase b's direction, 1e-3 of I₊ (μ = 0.5 %, r_f = 0.2 Ω is 9.6e-4).
    let deg = 115.0f64.to_radians();
    let inject = [1e-3 * deg.cos(), 1e-3 * deg.sin()];
    let healthy = Second {
        u: 0.02,
        angle: -2.0,
        inject: [0.0; 2],
    };
    let mut log = vec![healthy; 5];
    log.extend([Second { inject, ..healthy }; 4]);
    let w = voltage_windows(&log, 21);
    for (j, w) in w.iter().enumerate() {
        let v = w.voltage.as_ref().expect("voltage features");
        // The fault does not touch V₋ on a stiff supply: the average goes on.
        assert_eq!(v.unbalance_windows, (j + 1).min(8), "window {j}");
        if j < 5 {
            assert!(v.residual_z < 4.0, "window {j}: z {}", v.residual_z);
        } else {
            // One window alone: ~4.3 SE; averaged over 6 or more: ~9.
            assert!(v.residual_z > 6.0, "window {j}: z {}", v.residual_z);
            assert_eq!(v.faulted_phase(), 1, "window {j}");
            let r = &v.residual_ratio;
            let err = (r.re - inject[0]).hypot(r.im - inject[1]);
            assert!(err < 4.0 * se_of(r), "window {j}: {err:e}");
        }
    }
}

#[test]
fn the_averaged_features_do_not_depend_on_the_chunking() {
    let second = |u: f64, angle: f64| Second {
        u,
        angle,
        inject: [0.0; 2],
    };
    let mut log = vec![second(0.01, 0.5); 4];
    log.extend([second(0.02, -0.5); 5]);
    let (i, v) = log_of(&log, 33);
    let cc = circuit();
    let ex = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let batch = ex
        .windows_with_voltages(refs(&i), refs(&v), &cc, FeatureSet::Voltage)
        .expect("windows");
    assert_eq!(batch.len(), 9);
    assert_eq!(
        batch
            .iter()
            .map(|w| w.voltage.as_ref().expect("v").unbalance_windows)
            .collect::<Vec<_>>(),
        [1, 2, 3, 4, 1, 2, 3, 4, 5]
    );
    let total = i[0].len();
    for (chunk, parallel) in [
        (777usize, false),
        (10_000, true),
        (33_333, true),
        (total, false),
    ] {
        let mut s = WindowStream::with_voltages(ex.clone(), FeatureSet::Voltage, cc)
            .expect("valid")
            .parallel(parallel);
        let mut got = Vec::new();
        let mut a = 0;
        while a < total {
            let b = (a + chunk).min(total);
            got.extend(
                s.push_with_voltages(slice(&i, a, b), slice(&v, a, b))
                    .expect("pushed"),
            );
            a = b;
        }
        let got: Vec<WindowFeatures> = got.into_iter().map(|w| w.outcome.expect("ok")).collect();
        assert_eq!(got, batch, "chunks of {chunk}");
    }
    // A gap restarts the average: the windows after it count from one again.
    let mut s = WindowStream::with_voltages(ex.clone(), FeatureSet::Voltage, cc).expect("valid");
    let first = s
        .push_with_voltages(slice(&i, 0, 30_000), slice(&v, 0, 30_000))
        .expect("pushed");
    assert_eq!(first.len(), 3);
    assert!(s.gap().is_none());
    let after = s
        .push_with_voltages(slice(&i, 30_000, 40_000), slice(&v, 30_000, 40_000))
        .expect("pushed");
    let f = after[0].outcome.as_ref().expect("ok");
    assert_eq!(f.voltage.as_ref().expect("v").unbalance_windows, 1);
}

#[test]
fn a_bad_averaging_config_is_refused() {
    for (avg, field) in [
        (
            motordiag_features::UnbalanceAverage {
                average_windows: 0,
                ..Default::default()
            },
            "voltage.average_windows",
        ),
        (
            motordiag_features::UnbalanceAverage {
                reset_threshold_se: f64::NAN,
                ..Default::default()
            },
            "voltage.reset_threshold_se",
        ),
    ] {
        let cfg = FeatureConfig {
            voltage: avg,
            ..Default::default()
        };
        let e = FeatureExtractor::new(&cfg, 10_000.0).expect_err("bad");
        assert!(e.to_string().contains(field), "{e}");
    }
    // A config without the field (a model file written before it) reads as the default.
    let cfg: FeatureConfig = serde_json::from_str("{}").expect("parses");
    assert_eq!(cfg.voltage, motordiag_features::UnbalanceAverage::default());
    let json = serde_json::to_string(&FeatureConfig::default()).expect("json");
    assert!(!json.contains("average_windows"), "{json}");
}

fn slice(x: &[Vec<f64>; 3], a: usize, b: usize) -> [&[f64]; 3] {
    [&x[0][a..b], &x[1][a..b], &x[2][a..b]]
}
