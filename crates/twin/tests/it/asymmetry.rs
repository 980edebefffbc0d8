//! The inherent stator asymmetry of a healthy motor, and the harmonic currents, against the
//! sequence networks of the equivalent circuit.

use super::*;

/// `(I₁, J)`: least-squares amplitudes of `i_s = i_α + j i_β = I₁ e^{jωt} + J e^{−jωt}` over
/// whole periods (the two exponentials are orthogonal there, so the fit is a projection).
fn sequence_fit(out: &SimOutput, w: f64) -> (Complex64, Complex64) {
    let n = out.len() as f64;
    let (mut p, mut q) = (Complex64::default(), Complex64::default());
    for k in 0..out.len() {
        let i = Complex64::new(out.ia[k], (out.ib[k] - out.ic[k]) / 3f64.sqrt());
        let t = out.time_s(k);
        p += i * Complex64::from_polar(1.0 / n, -w * t);
        q += i * Complex64::from_polar(1.0 / n, w * t);
    }
    (p, q)
}

fn asymmetric(base: MotorParams) -> MotorParams {
    MotorParams {
        asymmetry: StatorAsymmetry {
            resistance_rel: [0.04, -0.01, -0.03],
            leakage_rel: [-0.02, 0.05, 0.0],
        },
        ..base
    }
}

/// Simulated negative-sequence current against the sequence networks; returns
/// `(relative error of I₂, I₂/I₁, rms drift first vs last 200 samples)`.
fn negative_sequence_error(base: &MotorParams, load: Load, settling_s: f64) -> (f64, f64, f64) {
    let motor = asymmetric(base.clone());
    let out = simulate(&SimConfig {
        motor: motor.clone(),
        load,
        duration_s: 0.2, // 10 whole periods
        settling_s,
        ..SimConfig::default()
    })
    .expect("runs");
    let w = TAU * 50.0;
    let (i1, j) = sequence_fit(&out, w);
    // The negative-sequence phasor is conj(J) (phase currents a^{+n} conj(J)).
    let i2_sim = j.conj();
    // Sequence networks: the mean machine at slip s (Z1) and 2 − s (Z2), coupled by the
    // sequence component ΔZ₁ = (ΔZ_a + a ΔZ_b + a² ΔZ_c)/3 of the per-phase mismatch
    // ΔZ_x = ΔR_x + jωΔL_x: I₂ = −ΔZ₁ I₁ / Z2.
    let a = Complex64::from_polar(1.0, TAU / 3.0);
    let mean3 = |v: [f64; 3]| (v[0] + v[1] + v[2]) / 3.0;
    let asym = motor.asymmetry;
    let (rbar, lbar) = (mean3(asym.resistance_rel), mean3(asym.leakage_rel));
    let dz = |x: usize| {
        Complex64::new(
            base.stator_resistance_ohm * (asym.resistance_rel[x] - rbar),
            w * base.stator_leakage_h * (asym.leakage_rel[x] - lbar),
        )
    };
    let dz1 = (dz(0) + a * dz(1) + a * a * dz(2)).scale(1.0 / 3.0);
    let mean_motor = MotorParams {
        stator_resistance_ohm: base.stator_resistance_ohm * (1.0 + rbar),
        stator_leakage_h: base.stator_leakage_h * (1.0 + lbar),
        ..base.clone()
    };
    let m = mean_motor.check().expect("valid");
    let v = base.rated_voltage_peak_v;
    let slip = 1.0 - f64::from(base.pole_pairs) * mean(&out.speed_rad_s) / w;
    let z1 = Complex64::from(v) / equivalent_circuit(&m, v, 50.0, slip).stator_current;
    let z2 = Complex64::from(v) / equivalent_circuit(&m, v, 50.0, 2.0 - slip).stator_current;
    let i2 = -(dz1 * i1) / z2;
    // The positive sequence is the mean machine's circuit current.
    let e1 = ((Complex64::from(v) / z1) - i1).norm() / i1.norm();
    assert!(e1 < 1e-3, "I1 {i1:?}: {e1:e}");
    let first = rms(&out.ia[..200]);
    let last = rms(&out.ia[out.len() - 200..]);
    (
        (i2_sim - i2).norm() / i2.norm(),
        i2.norm() / i1.norm(),
        (first - last).abs() / last,
    )
}

#[test]
fn asymmetric_stator_draws_the_negative_sequence_current_of_the_sequence_networks() {
    for (base, load) in [
        (MotorParams::abb_2k2(), Load::abb_2k2_rated_fan()),
        (MotorParams::paper_500w(), Load::default()),
    ] {
        // The sequence networks hold the speed constant. A rotor of 100x the inertia does:
        // then they agree to 1e-3, and a steady start is steady from sample 0 (its initial
        // state carries the negative-sequence current).
        let heavy = MotorParams {
            inertia_kg_m2: 100.0 * base.inertia_kg_m2,
            ..base.clone()
        };
        let (err, ratio, drift) = negative_sequence_error(&heavy, load, 0.0);
        assert!(err < 1e-3, "{err:e}");
        assert!(drift < 1e-5, "{drift:e}");
        // A few % of mismatch unbalance the currents by a fraction of a percent.
        assert!(ratio > 0.003, "{ratio}");
        // At the real inertia the 2f torque ripple of I₁ × I₂ makes a speed ripple, whose
        // slip modulation adds a sideband at −f: still within 2 % of the networks.
        let (err, _, _) = negative_sequence_error(&base, load, 1.0);
        assert!(err < 0.02, "{err:e}");
    }
}

#[test]
fn zero_asymmetry_is_the_symmetric_machine_and_is_not_serialised() {
    let p = MotorParams::abb_2k2();
    assert!(p.asymmetry.is_symmetric());
    let t = toml::to_string(&p).expect("toml");
    assert!(!t.contains("asymmetry"), "{t}");
    let q = asymmetric(p);
    let t = toml::to_string(&q).expect("toml");
    assert_eq!(MotorParams::from_toml_str(&t).expect("parses"), q);
    let e = MotorParams {
        asymmetry: StatorAsymmetry {
            resistance_rel: [0.0, -1.5, 0.0],
            ..StatorAsymmetry::default()
        },
        ..MotorParams::default()
    }
    .check()
    .expect_err("negative resistance");
    assert!(e.to_string().contains("asymmetry.resistance_rel"), "{e}");
}

#[test]
fn fault_on_an_asymmetric_stator_uses_its_phases_own_impedance() {
    // The loop of a fault on phase c sees phase c's resistance and leakage.
    let motor = asymmetric(MotorParams::default());
    let m = motor.check().expect("valid");
    let fault = Fault::on(Phase::C, 0.1, 0.3);
    let out = simulate(&SimConfig {
        motor: motor.clone(),
        fault,
        duration_s: 0.1,
        ..SimConfig::default()
    })
    .expect("runs");
    let i_f = fault_current_steady_state(&m, &fault, 80.0, 50.0).expect("ok");
    let sym = fault_current_steady_state(
        &MotorParams::default().check().expect("valid"),
        &fault,
        80.0,
        50.0,
    )
    .expect("ok");
    assert!((i_f - sym).norm() > 1e-3 * sym.norm());
    for k in 0..out.len() {
        let e = (i_f * Complex64::from_polar(1.0, TAU * 50.0 * out.time_s(k) + TAU / 3.0)).re;
        assert!((out.fault_current_a[k] - e).abs() < 1e-8 * i_f.norm());
    }
}

#[test]
fn fifth_and_seventh_harmonic_currents_match_the_circuit_at_their_slips() {
    for (motor, load) in [
        (MotorParams::paper_500w(), Load::default()),
        (MotorParams::abb_2k2(), Load::abb_2k2_rated_fan()),
    ] {
        let (h5, h7) = (0.05, 0.03);
        let out = simulate(&SimConfig {
            motor: motor.clone(),
            load,
            supply: Supply {
                harmonics: vec![
                    Harmonic {
                        order: 5,
                        fraction: h5,
                        phase_rad: 0.4,
                    },
                    Harmonic {
                        order: 7,
                        fraction: h7,
                        phase_rad: -1.0,
                    },
                ],
                ..Supply::default()
            },
            duration_s: 0.2,
            ..SimConfig::default()
        })
        .expect("runs");
        let m = motor.check().expect("valid");
        let w = TAU * 50.0;
        let wr = f64::from(motor.pole_pairs) * mean(&out.speed_rad_s);
        let v = motor.rated_voltage_peak_v;
        // 5th: negative sequence, rotor at −ω_r relative to its field: slip (5ω + ω_r)/(5ω),
        // the space-vector component e^{−j5ωt}. 7th: forward, slip (7ω − ω_r)/(7ω).
        let (_, j5) = sequence_fit(&out, 5.0 * w);
        let (i7, _) = sequence_fit(&out, 7.0 * w);
        let want5 = equivalent_circuit(&m, h5 * v, 250.0, (5.0 * w + wr) / (5.0 * w));
        let want7 = equivalent_circuit(&m, h7 * v, 350.0, (7.0 * w - wr) / (7.0 * w));
        for (name, got, want) in [
            ("5th", j5.norm(), want5.stator_current.norm()),
            ("7th", i7.norm(), want7.stator_current.norm()),
        ] {
            assert!(
                (got - want).abs() < 0.01 * want,
                "{name}: {got} vs circuit {want}"
            );
        }
    }
}
