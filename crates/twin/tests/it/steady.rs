//! Steady state and transients against the T-equivalent circuit.

use super::*;

/// From standstill through the start-up transient, then compare the settled run with the
/// T-equivalent circuit evaluated at the simulated slip.
fn check_against_circuit(motor: MotorParams, load: Load, settle_s: f64) {
    let cfg = SimConfig {
        motor: motor.clone(),
        load,
        start: Start::Standstill,
        settling_s: settle_s,
        duration_s: 0.2, // 10 whole periods at 50 Hz
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let m = motor.check().expect("valid");
    let speed = mean(&out.speed_rad_s);
    let w = TAU * 50.0;
    let slip = 1.0 - f64::from(motor.pole_pairs) * speed / w;
    let c = equivalent_circuit(&m, motor.rated_voltage_peak_v, 50.0, slip);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for (name, x) in [("ia", &out.ia), ("ib", &out.ib), ("ic", &out.ic)] {
        let e = rel(rms(x), c.stator_current_rms_a());
        assert!(
            e < 0.01,
            "{name} rms {} vs {}: {e}",
            rms(x),
            c.stator_current_rms_a()
        );
    }
    let e = rel(mean(&out.torque_nm), c.torque_nm);
    assert!(
        e < 0.01,
        "torque {} vs {}",
        mean(&out.torque_nm),
        c.torque_nm
    );
    // The speed the circuit predicts for this load (an independent solve) vs simulated.
    let op = operating_point(&m, motor.rated_voltage_peak_v, 50.0, &load).expect("op");
    let e = rel(speed, op.speed_rad_s);
    assert!(e < 0.01, "speed {speed} vs {}", op.speed_rad_s);
    // And the torque balances the load at the simulated speed.
    assert!(rel(mean(&out.torque_nm), load.torque_nm(speed)) < 0.01);
}

#[test]
fn steady_state_matches_equivalent_circuit_paper_500w() {
    check_against_circuit(MotorParams::paper_500w(), Load::default(), 2.5);
}

#[test]
fn steady_state_matches_equivalent_circuit_abb_2k2() {
    check_against_circuit(MotorParams::abb_2k2(), Load::abb_2k2_rated_fan(), 1.5);
}

#[test]
fn steady_start_is_steady_from_sample_zero() {
    for (motor, load) in [
        (MotorParams::paper_500w(), Load::default()),
        (MotorParams::abb_2k2(), Load::Constant { torque_nm: 10.0 }),
    ] {
        let cfg = SimConfig {
            motor,
            load,
            duration_s: 0.5,
            ..SimConfig::default()
        };
        let out = simulate(&cfg).expect("runs");
        let first = rms(&out.ia[..200]);
        let last = rms(&out.ia[out.len() - 200..]);
        assert!((first - last).abs() < 1e-6 * last, "{first} vs {last}");
        let s0 = out.speed_rad_s[0];
        for s in &out.speed_rad_s {
            assert!((s - s0).abs() < 1e-6 * s0);
        }
    }
}

#[test]
fn explicit_step_and_output_rate_are_respected() {
    let cfg = SimConfig {
        sample_rate_hz: 8000.0,
        internal_step_s: Some(12.5e-6),
        duration_s: 0.25,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    assert_eq!(out.len(), 2000);
    assert_eq!(out.internal_step_s, 12.5e-6);
    // A 3.3x finer step gives the same currents: the auto step (41.7 µs here) is accurate to
    // a few 1e-8 of the current (RK4 global error ∝ h⁴).
    let coarse = simulate(&SimConfig {
        internal_step_s: None,
        ..cfg.clone()
    })
    .expect("runs");
    let d = max_diff(&out.ia, &coarse.ia) / rms(&out.ia);
    assert!(d < 1e-7, "{d:e}");
    assert!((out.time_s(8000 / 50) - 0.02).abs() < 1e-15);
}

#[test]
fn friction_is_part_of_the_torque_balance() {
    let motor = MotorParams {
        friction_nm_s_per_rad: 1e-3,
        ..MotorParams::default()
    };
    let m = motor.check().expect("valid");
    let cfg = SimConfig {
        motor: motor.clone(),
        start: Start::Standstill,
        settling_s: 2.5,
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let speed = mean(&out.speed_rad_s);
    let op = operating_point(&m, 80.0, 50.0, &Load::default()).expect("op");
    assert!((speed - op.speed_rad_s).abs() < 0.01 * op.speed_rad_s);
    let balance = Load::default().torque_nm(speed) + 1e-3 * speed;
    assert!((mean(&out.torque_nm) - balance).abs() < 0.01 * balance);
}
