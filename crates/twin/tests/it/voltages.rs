//! Unbalanced supplies: the healthy motor's negative-sequence current is `Y₋ V₋`, and a fault
//! adds the closed-form negative sequence of its loop current (`docs/design.md` §9).

use super::*;

/// Sequence phasors `[X₊, X₋]` of three phase signals at ω over whole periods: each phase's
/// phasor `P = (2/N) Σ x e^{−jωt}` (a projection: whole periods make the fit exact), then
/// `X₊ = (P_a + a P_b + a² P_c)/3`, `X₋ = (P_a + a² P_b + a P_c)/3`.
fn sequences(out: &SimOutput, x: [&[f64]; 3], w: f64) -> [Complex64; 2] {
    let n = x[0].len() as f64;
    let p: Vec<Complex64> = x
        .iter()
        .map(|s| {
            s.iter()
                .enumerate()
                .fold(Complex64::default(), |acc, (k, &v)| {
                    acc + Complex64::from_polar(2.0 * v / n, -w * out.time_s(k))
                })
        })
        .collect();
    let a = Complex64::from_polar(1.0, TAU / 3.0);
    let a2 = a * a;
    [
        (p[0] + a * p[1] + a2 * p[2]).scale(1.0 / 3.0),
        (p[0] + a2 * p[1] + a * p[2]).scale(1.0 / 3.0),
    ]
}

struct Run {
    v: [Complex64; 2],
    i: [Complex64; 2],
    slip: f64,
}

fn run(motor: &MotorParams, load: Load, u: f64, angle: f64, fault: Fault) -> Run {
    let f = 50.0;
    let out = simulate(&SimConfig {
        motor: motor.clone(),
        supply: Supply {
            frequency_hz: f,
            negative_sequence_fraction: u,
            negative_sequence_angle_rad: angle,
            ..Supply::default()
        },
        load,
        fault,
        duration_s: 0.2, // 10 whole periods
        settling_s: 0.5,
        record_voltages: true,
        ..SimConfig::default()
    })
    .expect("runs");
    let w = TAU * f;
    let slip = 1.0 - f64::from(motor.pole_pairs) * mean(&out.speed_rad_s) / w;
    Run {
        v: sequences(&out, [&out.va, &out.vb, &out.vc], w),
        i: sequences(&out, [&out.ia, &out.ib, &out.ic], w),
        slip,
    }
}

#[test]
fn healthy_negative_sequence_current_is_the_admittance_times_the_voltage() {
    for (p, load) in [
        (MotorParams::paper_500w(), Load::default()),
        (MotorParams::abb_2k2(), Load::abb_2k2_rated_fan()),
    ] {
        healthy_on(&p, load);
    }
}

fn healthy_on(p: &MotorParams, load: Load) {
    let m = p.check().expect("valid");
    for (u, angle) in [(0.005, 0.0), (0.01, 2.0), (0.02, -2.5), (0.02, 1.0)] {
        let r = run(p, load, u, angle, Fault::healthy());
        // The supply's own negative sequence: u V e^{jφ_u}.
        let v_neg = Complex64::from_polar(u * r.v[0].norm(), r.v[0].arg() + angle);
        assert!((r.v[1] - v_neg).norm() < 1e-6 * r.v[0].norm(), "{:?}", r.v);
        let y = negative_sequence_admittance(&m, 50.0, r.slip);
        // Y₋ is the T circuit at slip 2 − s.
        let v = p.rated_voltage_peak_v;
        let z2 = Complex64::from(v) / equivalent_circuit(&m, v, 50.0, 2.0 - r.slip).stator_current;
        assert!((y * z2 - Complex64::from(1.0)).norm() < 1e-12);
        let expected = y * r.v[1];
        let err = (r.i[1] - expected).norm() / expected.norm();
        // At constant speed: 1.4e-3 on the 500 W twin, 1.5e-2 on the ABB 2.2 kW motor.
        assert!(err < 0.02, "u {u} angle {angle}: {err:e}");
        // The error is the 2f speed ripple's −f sideband; with it, 50–300× closer (5e-6 on
        // the 500 W twin, 2.9e-4 on the ABB motor, whose larger ripple leaves second-order
        // terms): within 1 % on both.
        let yd =
            negative_sequence_admittance_with_speed_ripple(&m, &load, r.v[0].norm(), 50.0, r.slip);
        let err_d = (r.i[1] - yd * r.v[1]).norm() / expected.norm();
        assert!(err_d < 5e-4, "u {u} angle {angle}: {err_d:e}");
    }
}

#[test]
fn fault_adds_the_closed_form_negative_sequence_of_its_current() {
    let p = MotorParams::paper_500w();
    let m = p.check().expect("valid");
    let (u, angle) = (0.02, 0.7);
    let healthy = run(&p, Load::default(), u, angle, Fault::healthy());
    let unbalance_i = healthy.i[1].norm();
    for phase in [Phase::A, Phase::B, Phase::C] {
        for (mu, rf) in [(0.005, 0.2), (0.05, 0.2), (0.05, 2.0)] {
            let fault = Fault::on(phase, mu, rf);
            let r = run(&p, Load::default(), u, angle, fault);
            let [dp, dn] =
                fault_sequence_currents(&m, &fault, r.v[0], r.v[1], 50.0).expect("valid");
            // Against the healthy run on the same supply: the loop adds exactly this.
            let exact = (r.i[1] - healthy.i[1] - dn).norm() / dn.norm();
            assert!(exact < 2e-3, "{phase:?} {mu} {rf}: {exact:e}");
            let exact_p = (r.i[0] - healthy.i[0] - dp).norm() / dp.norm();
            assert!(exact_p < 2e-3, "{phase:?} {mu} {rf}: {exact_p:e}");
            // The residual against the twin's expectation Y₋ V₋: within 2e-3 of the fault's
            // own ΔI₋ plus 2e-3 of the unbalance current with the constant-speed Y₋ (the 2f
            // speed ripple, §9.3), plus 2e-5 of it with the speed ripple included.
            let y = negative_sequence_admittance(&m, 50.0, r.slip);
            let err = (r.i[1] - y * r.v[1] - dn).norm();
            assert!(
                err < 2e-3 * dn.norm() + 2e-3 * unbalance_i,
                "{phase:?} {mu} {rf}: {err:e} vs {:e} / {unbalance_i:e}",
                dn.norm()
            );
            let yd = negative_sequence_admittance_with_speed_ripple(
                &m,
                &Load::default(),
                r.v[0].norm(),
                50.0,
                r.slip,
            );
            let err = (r.i[1] - yd * r.v[1] - dn).norm();
            assert!(
                err < 2e-3 * dn.norm() + 2e-5 * unbalance_i,
                "{phase:?} {mu} {rf}: {err:e} vs {:e} / {unbalance_i:e}",
                dn.norm()
            );
            // The residual's angle relative to I₊ turns by +120° (b) and −120° (c), up to
            // the unbalance, which turns V_x against a^{−x} V_a by at most 2u rad.
            let z = dn / r.i[0];
            let za =
                fault_sequence_currents(&m, &Fault::on(Phase::A, mu, rf), r.v[0], r.v[1], 50.0)
                    .expect("valid")[1]
                    / r.i[0];
            let turn = (z / za).arg().to_degrees();
            let want = match phase {
                Phase::A => 0.0,
                Phase::B => 120.0,
                Phase::C => -120.0,
            };
            assert!(
                (turn - want).abs() < (2.0 * u).to_degrees() + 0.1,
                "{phase:?}: {turn}"
            );
        }
    }
}
