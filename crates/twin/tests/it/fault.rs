//! The inter-turn fault: currents, fault current, Park ellipse.

use super::*;

#[test]
fn healthy_currents_sum_to_zero_and_are_balanced() {
    let out = simulate(&SimConfig::default()).expect("runs");
    for k in 0..out.len() {
        assert!((out.ia[k] + out.ib[k] + out.ic[k]).abs() < 1e-12);
    }
    let (a, b, c) = (rms(&out.ia), rms(&out.ib), rms(&out.ic));
    assert!((a - b).abs() < 1e-6 * a && (a - c).abs() < 1e-6 * a);
    assert!(out.fault_current_a.iter().all(|&x| x == 0.0));
    // Healthy Park modulus is a circle.
    assert!(ripple_pp(&park_modulus(&out)) < 1e-6 * mean(&park_modulus(&out)));
}

#[test]
fn small_fault_or_open_short_converges_to_healthy() {
    let healthy = run_fault(0.0, 0.2);
    // μ → 0: the line-current deviation μ·(2/3)·i_f shrinks like μ² for a solid short
    // (i_f itself ∝ μ/r_f when r_f dominates), and never grows.
    let mut prev = f64::INFINITY;
    for mu in [0.1, 0.01, 1e-3, 1e-4, 1e-6] {
        let d = max_diff(&run_fault(mu, 0.2).ia, &healthy.ia);
        assert!(d < prev, "mu={mu}: {d} !< {prev}");
        prev = d;
    }
    assert!(prev < 1e-9, "{prev}");
    // r_f → ∞: deviation ∝ 1/r_f; exactly healthy at infinity.
    let d1 = max_diff(&run_fault(0.05, 1e3).ia, &healthy.ia);
    let d2 = max_diff(&run_fault(0.05, 1e6).ia, &healthy.ia);
    assert!(d2 < d1 / 500.0, "{d1} {d2}");
    let open = run_fault(0.05, f64::INFINITY);
    assert_eq!(open.ia, healthy.ia);
}

#[test]
fn fault_current_grows_with_fraction_and_falls_with_resistance() {
    let m = MotorParams::default().check().expect("valid");
    let amp = |mu: f64, rf: f64| {
        let out = run_fault(mu, rf);
        let sim = out
            .fault_current_a
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        let f = Fault {
            fraction: mu,
            resistance_ohm: rf,
        };
        let closed = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .abs();
        // Sampled peak within the 10 kHz sampling of the crest (1 − cos(π·50/10⁴) ≈ 1.2e-4).
        assert!(
            (sim - closed).abs() < 2e-4 * closed,
            "{mu} {rf}: {sim} vs {closed}"
        );
        sim
    };
    let mut prev = 0.0;
    for mu in [0.005, 0.05, 0.1, 0.3] {
        let a = amp(mu, 0.2);
        assert!(a > prev, "mu {mu}");
        prev = a;
    }
    let mut prev = f64::INFINITY;
    for rf in [0.2, 1.0, 10.0, 100.0, 1000.0] {
        let a = amp(0.05, rf);
        assert!(a < prev, "rf {rf}");
        prev = a;
    }
}

#[test]
fn park_ellipse_grows_with_severity_as_predicted() {
    let m = MotorParams::default().check().expect("valid");
    let ripple = |mu: f64, rf: f64| {
        let out = run_fault(mu, rf);
        let r = ripple_pp(&park_modulus(&out));
        let f = Fault {
            fraction: mu,
            resistance_ohm: rf,
        };
        let i_f = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .abs();
        let predicted = 1.5f64.sqrt() * (2.0 * mu / 3.0) * i_f;
        assert!(
            (r - predicted).abs() < 0.05 * predicted,
            "{mu} {rf}: {r} vs {predicted}"
        );
        r
    };
    let mut prev = 0.0;
    for mu in [0.005, 0.05, 0.1] {
        let r = ripple(mu, 0.2);
        assert!(r > prev);
        prev = r;
    }
    let mut prev = f64::INFINITY;
    for rf in [0.2, 2.0, 20.0] {
        let r = ripple(0.05, rf);
        assert!(r < prev);
        prev = r;
    }
}
