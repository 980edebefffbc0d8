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
            ..Fault::healthy()
        };
        let closed = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .norm();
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
            ..Fault::healthy()
        };
        let i_f = fault_current_steady_state(&m, &f, 80.0, 50.0)
            .expect("ok")
            .norm();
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

fn run_on(phase: Phase, fault: Fault, sample_rate_hz: f64, duration_s: f64) -> SimOutput {
    simulate(&SimConfig {
        fault: Fault { phase, ..fault },
        sample_rate_hz,
        duration_s,
        ..SimConfig::default()
    })
    .expect("runs")
}

#[test]
fn fault_on_b_or_c_is_the_fault_on_a_relabelled() {
    // On a positive-sequence supply phase b's voltage is phase a's delayed by T/3 and phase
    // c's by 2T/3; at 12 kHz and 50 Hz, T/3 is 80 samples (a whole number of RK4 steps), so
    // the b fault must be the a fault shifted by 80 samples with a→b, b→c, c→a. They agree
    // to 1e-8 of the amplitude: both start from the continuous steady state, which the RK4
    // trajectory leaves by its discretisation error (a 1e-8 residue, different at the two
    // starting phases); everything else is rounding.
    let fault = Fault::on(Phase::A, 0.05, 0.2);
    let fs = 12_000.0;
    let a = run_on(Phase::A, fault, fs, 0.1);
    let amp = a.ia.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (phase, shift) in [(Phase::B, 80), (Phase::C, 160)] {
        let x = run_on(phase, fault, fs, 0.1);
        // Phase currents of run `a` in the order they appear on a, b, c of run `x`.
        let map: [&Vec<f64>; 3] = match phase {
            Phase::B => [&a.ic, &a.ia, &a.ib],
            _ => [&a.ib, &a.ic, &a.ia],
        };
        let mut worst: f64 = 0.0;
        for k in shift..x.len() {
            for (got, want) in [&x.ia, &x.ib, &x.ic].into_iter().zip(map) {
                worst = worst.max((got[k] - want[k - shift]).abs());
            }
            let df = (x.fault_current_a[k] - a.fault_current_a[k - shift]).abs();
            worst = worst.max(df);
        }
        assert!(worst < 1e-7 * amp, "{phase:?}: {worst:e}");
    }
}

#[test]
fn fault_current_on_each_phase_follows_that_phases_voltage() {
    let m = MotorParams::default().check().expect("valid");
    let healthy = run_fault(0.0, 0.2);
    for (phase, lag) in [
        (Phase::A, 0.0),
        (Phase::B, TAU / 3.0),
        (Phase::C, -TAU / 3.0),
    ] {
        let fault = Fault::on(phase, 0.1, 0.5);
        let out = run_on(phase, fault, 10_000.0, 0.1);
        let i_f = fault_current_steady_state(&m, &fault, 80.0, 50.0).expect("ok");
        let mut worst: f64 = 0.0;
        for k in 0..out.len() {
            let e = (i_f * Complex64::from_polar(1.0, TAU * 50.0 * out.time_s(k) - lag)).re;
            worst = worst.max((out.fault_current_a[k] - e).abs());
        }
        assert!(worst < 1e-8 * i_f.norm(), "{phase:?}: {worst:e}");
        // The fault current enters the faulted phase with (2/3)μ and leaves the others with
        // −(1/3)μ; the machine behind it is the healthy one.
        let mu = fault.fraction;
        let lines = [
            (&out.ia, &healthy.ia),
            (&out.ib, &healthy.ib),
            (&out.ic, &healthy.ic),
        ];
        for (x, (got, base)) in lines.into_iter().enumerate() {
            let share = if x == phase.index() { 2.0 } else { -1.0 } * mu / 3.0;
            for k in 0..out.len() {
                let want = base[k] + share * out.fault_current_a[k];
                assert!((got[k] - want).abs() < 1e-12, "{phase:?} phase {x} k {k}");
            }
        }
        assert_eq!(out.speed_rad_s, healthy.speed_rad_s);
    }
}

#[test]
fn fault_onset_switches_the_loop_in_from_zero() {
    let m = MotorParams::default().check().expect("valid");
    let onset = 0.012_34; // between RK4 nodes (50 µs grid)
    let fault = Fault {
        onset_s: Some(onset),
        ..Fault::on(Phase::B, 0.05, 0.2)
    };
    let out = run_on(Phase::B, fault, 10_000.0, 0.1);
    let healthy = run_fault(0.0, 0.2);
    let before = (onset * 10_000.0).ceil() as usize; // samples at t < onset
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for (got, want) in [
        (&out.ia, &healthy.ia),
        (&out.ib, &healthy.ib),
        (&out.ic, &healthy.ic),
        (&out.fault_current_a, &healthy.fault_current_a),
        (&out.torque_nm, &healthy.torque_nm),
    ] {
        assert_eq!(bits(&got[..before]), bits(&want[..before]));
    }
    assert_ne!(out.ib[before], healthy.ib[before]);
    // After the onset: the switch-in solution of μ'L_x di_f/dt = μ v_b − (r_f + μ'R_x) i_f
    // from i_f(t_on) = 0, i.e. steady state minus its value at t_on decaying with τ_f.
    let p = MotorParams::default();
    let mup = fault.effective_fraction();
    let tau = mup * p.stator_leakage_h / (0.2 + mup * p.stator_resistance_ohm);
    let i_f = fault_current_steady_state(&m, &fault, 80.0, 50.0).expect("ok");
    let steady = |t: f64| (i_f * Complex64::from_polar(1.0, TAU * 50.0 * t - TAU / 3.0)).re;
    let mut worst: f64 = 0.0;
    for k in before..out.len() {
        let t = out.time_s(k);
        let want = steady(t) - steady(onset) * (-(t - onset) / tau).exp();
        worst = worst.max((out.fault_current_a[k] - want).abs());
    }
    assert!(worst < 1e-6 * i_f.norm(), "{worst:e}");
    // A few τ_f (here 20 τ_f ≈ 16 ms) after the onset the fault current is in steady state.
    let late = before + (20.0 * tau * 10_000.0).ceil() as usize;
    for k in late..out.len() {
        assert!((out.fault_current_a[k] - steady(out.time_s(k))).abs() < 1e-6 * i_f.norm());
    }
}

#[test]
fn old_fault_files_still_parse() {
    let f: Fault = toml::from_str("fraction = 0.05\nresistance_ohm = 0.2").expect("parses");
    assert_eq!(f, Fault::on(Phase::A, 0.05, 0.2));
    let f: Fault =
        serde_json::from_str(r#"{"fraction":0.1,"resistance_ohm":1.0,"phase":"c","onset_s":0.5}"#)
            .expect("parses");
    assert_eq!((f.phase, f.onset_s), (Phase::C, Some(0.5)));
    assert_eq!("b".parse::<Phase>().expect("phase"), Phase::B);
    let e = "d".parse::<Phase>().expect_err("not a phase");
    assert_eq!(e.to_string(), "`d` is not a phase; use a, b or c");
    let e = simulate(&SimConfig {
        fault: Fault {
            onset_s: Some(-1.0),
            ..Fault::on(Phase::A, 0.05, 0.2)
        },
        ..SimConfig::default()
    })
    .expect_err("negative onset");
    assert!(e.to_string().contains("fault.onset_s"), "{e}");
}
