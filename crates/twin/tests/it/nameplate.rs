//! Motors built from their nameplates reproduce the rated point.

use super::*;

/// Catalogue-style rating plates of IE2/IE3 (50 Hz, 400 V) and NEMA Premium (60 Hz, 460 V)
/// squirrel-cage motors, with the plate's efficiency and power factor
/// (`I ≈ P / (√3 V η cos φ)` holds to a few percent, as on real plates).
fn plates() -> Vec<Nameplate> {
    let plate =
        |power_kw, voltage_v, current_a, speed_rpm, supply_hz, poles, connection, pf, eta| {
            Nameplate {
                power_kw,
                voltage_v,
                current_a,
                speed_rpm,
                supply_hz,
                poles,
                connection,
                power_factor: Some(pf),
                efficiency: Some(eta),
                inertia_kg_m2: None,
            }
        };
    use Connection::{Delta, Star};
    vec![
        plate(0.37, 400.0, 1.05, 1370.0, 50.0, Some(4), Star, 0.72, 0.705),
        plate(0.75, 400.0, 1.6, 2850.0, 50.0, Some(2), Star, 0.82, 0.807),
        plate(1.5, 400.0, 3.3, 1435.0, 50.0, None, Star, 0.78, 0.853),
        plate(1.5, 460.0, 2.6, 3450.0, 60.0, Some(2), Star, 0.85, 0.855),
        plate(4.0, 400.0, 8.0, 1455.0, 50.0, Some(4), Delta, 0.82, 0.886),
        plate(7.5, 460.0, 12.5, 1765.0, 60.0, None, Star, 0.82, 0.917),
        plate(15.0, 400.0, 27.0, 2930.0, 50.0, Some(2), Delta, 0.88, 0.919),
    ]
}

#[test]
fn nameplate_motors_draw_the_rated_current_at_the_rated_speed() {
    for plate in plates() {
        let params = MotorParams::from_nameplate(&plate).expect("consistent plate");
        let motor = params.check().expect("valid");
        let load = plate.rated_load().expect("load");
        let ns = plate.synchronous_speed_rpm().expect("speed");
        let eta = plate.efficiency.expect("given");
        let rpm = |w: f64| w * 30.0 / std::f64::consts::PI;
        let check = |what: &str, i_rms: f64, speed_rpm: f64, p_in: f64| {
            let ei = (i_rms - plate.current_a).abs() / plate.current_a;
            assert!(ei < 0.03, "{plate:?} {what}: {i_rms} A");
            let en = (speed_rpm - plate.speed_rpm).abs() / ns;
            assert!(en < 0.005, "{plate:?} {what}: {speed_rpm} rpm");
            let want = 1000.0 * plate.power_kw / eta;
            assert!(
                (p_in - want).abs() < 0.05 * want,
                "{plate:?} {what}: {p_in} W"
            );
        };
        let op = operating_point(&motor, params.rated_voltage_peak_v, plate.supply_hz, &load)
            .expect("carries the rated load");
        check(
            "circuit",
            op.stator_current_rms_a(),
            rpm(op.speed_rad_s),
            op.input_power_w,
        );
        // The slip is the plate's, so the rated torque is carried at the rated speed.
        let es = (op.slip - plate.rated_slip().expect("slip")).abs();
        assert!(es < 1e-6, "{plate:?}: slip {}", op.slip);
        // And the dynamic twin agrees (whole periods of the supply, from the steady start).
        let out = simulate(&SimConfig {
            motor: params.clone(),
            load,
            supply: Supply {
                frequency_hz: plate.supply_hz,
                ..Supply::default()
            },
            duration_s: 0.1,
            record_voltages: true,
            ..SimConfig::default()
        })
        .expect("runs");
        let p_in = mean(
            &(0..out.len())
                .map(|k| out.va[k] * out.ia[k] + out.vb[k] * out.ib[k] + out.vc[k] * out.ic[k])
                .collect::<Vec<_>>(),
        );
        check(
            "simulation",
            rms(&out.ia),
            rpm(mean(&out.speed_rad_s)),
            p_in,
        );
        // Serialisable: the plate and the motor round-trip through TOML.
        let t = toml::to_string(&plate).expect("toml");
        assert_eq!(toml::from_str::<Nameplate>(&t).expect("parses"), plate);
        let t = toml::to_string(&params).expect("toml");
        assert_eq!(MotorParams::from_toml_str(&t).expect("parses"), params);
    }
}

#[test]
fn nameplate_defaults_and_bad_plates() {
    // Without efficiency: the power factor, or else the IE3 minimum, sets the input power.
    let base = plates()[4];
    let by_pf = Nameplate {
        efficiency: None,
        ..base
    };
    let want = 3f64.sqrt() * 400.0 * 8.0 * 0.82;
    assert!((by_pf.input_power_w().expect("ok") - want).abs() < 1e-9 * want);
    let bare = Nameplate {
        efficiency: None,
        power_factor: None,
        poles: None,
        ..base
    };
    assert!((bare.input_power_w().expect("ok") - 4000.0 / 0.886).abs() < 1e-6);
    assert_eq!(bare.pole_pairs().expect("inferred"), 2);
    assert!((ie3_efficiency(15.0) - 0.921).abs() < 1e-12);
    let e = ie3_efficiency(1.0);
    assert!(e > 0.825 && e < 0.841, "{e}");
    let m = MotorParams::from_nameplate(&bare).expect("consistent");
    assert_eq!(m.pole_pairs, 2);
    // Delta and star plates with the same line data give the same equivalent star.
    let star = MotorParams::from_nameplate(&Nameplate {
        connection: Connection::Star,
        ..base
    })
    .expect("ok");
    assert_eq!(star, MotorParams::from_nameplate(&base).expect("ok"));
    // Contradictions are errors with the numbers.
    let e = MotorParams::from_nameplate(&Nameplate {
        efficiency: Some(0.5),
        ..base
    })
    .expect_err("input power above the apparent power");
    assert!(matches!(e, TwinError::InconsistentNameplate { .. }), "{e}");
    assert!(e.to_string().contains("power factor"), "{e}");
    let e = MotorParams::from_nameplate(&Nameplate {
        speed_rpm: 1510.0,
        ..base
    })
    .expect_err("above synchronous");
    assert!(e.to_string().contains("slip"), "{e}");
    let e = MotorParams::from_nameplate(&Nameplate {
        efficiency: Some(0.99),
        ..base
    })
    .expect_err("efficiency above 1 - s");
    assert!(e.to_string().contains("air-gap"), "{e}");
    let e = MotorParams::from_nameplate(&Nameplate {
        poles: Some(3),
        ..base
    })
    .expect_err("odd poles");
    assert!(e.to_string().contains("nameplate.poles"), "{e}");
}

#[test]
fn a_nameplate_whose_numbers_cannot_belong_to_one_motor_says_which_disagree() {
    let base = plates()[4];
    let bare = Nameplate {
        efficiency: None,
        power_factor: None,
        ..base
    };
    // 1 W from 10 kV and 1000 A (issue 20 item 10): a power factor of 1e-7.
    let e = MotorParams::from_nameplate(&Nameplate {
        power_kw: 0.001,
        voltage_v: 10_000.0,
        current_a: 1000.0,
        ..bare
    })
    .expect_err("no motor");
    assert!(matches!(e, TwinError::InconsistentNameplate { .. }), "{e}");
    let t = e.to_string();
    for word in ["0.001 kW", "10000 V", "1000 A", "power factor", "IE3"] {
        assert!(t.contains(word), "{word}: {t}");
    }
    // A power factor that leaves an efficiency of 0.1.
    let e = MotorParams::from_nameplate(&Nameplate {
        power_factor: Some(0.82),
        power_kw: 0.45,
        ..bare
    })
    .expect_err("efficiency 0.1");
    assert!(
        e.to_string()
            .contains("efficiency 0.099 (implied by the given power factor)"),
        "{e}"
    );
    // Both given, the power 3 times sqrt(3) V I pf eta.
    let e = MotorParams::from_nameplate(&Nameplate {
        power_kw: 12.0,
        efficiency: Some(0.9),
        ..base
    })
    .expect_err("power three times too high");
    let t = e.to_string();
    assert!(
        t.contains("rated power 12 kW")
            && t.contains("power factor 0.82")
            && t.contains("√3·V·I·pf·η"),
        "{t}"
    );
    // Slip: just under synchronous (5.6e-7), 10 rpm at 60 Hz (720 poles), 30 %.
    for (rpm, poles, hz, word) in [
        (1799.999, Some(4), 60.0, "0.0000556 % below it (slip)"),
        (10.0, None, 60.0, "at or above it (slip 0 %)"),
        (
            1050.0,
            Some(4),
            50.0,
            "30 % below it (slip), outside 0.1-15 %",
        ),
        (1500.0, Some(4), 50.0, "at or above"),
    ] {
        let e = MotorParams::from_nameplate(&Nameplate {
            speed_rpm: rpm,
            poles,
            supply_hz: hz,
            ..bare
        })
        .expect_err("slip out of range");
        let t = e.to_string();
        assert!(
            t.contains(word) && t.contains(&format!("rated speed {rpm} rpm")),
            "{t}"
        );
    }
    // The real motor of tests/data/real (as the README gives it, and as its plate's pf and
    // efficiency give it) and every catalogue plate stay accepted.
    let real = Nameplate {
        power_kw: 0.56,
        voltage_v: 230.0,
        current_a: 3.0,
        speed_rpm: 1725.0,
        supply_hz: 60.0,
        poles: Some(4),
        connection: Connection::Star,
        power_factor: None,
        efficiency: None,
        inertia_kg_m2: None,
    };
    MotorParams::from_nameplate(&real).expect("the real motor");
    let pf = real.rated_power_factor().expect("pf");
    let eta = real.rated_efficiency().expect("eta");
    assert!(
        (eta - ie3_efficiency(0.56)).abs() < 1e-12 && pf > 0.5 && pf < 0.7,
        "{pf} {eta}"
    );
    MotorParams::from_nameplate(&Nameplate {
        power_factor: Some(0.72),
        efficiency: Some(0.82),
        ..real
    })
    .expect("the real motor, pf and efficiency given");
    for plate in plates() {
        plate.check_power().expect("a catalogue plate");
    }
    assert!((KW_PER_HP * 0.75 - 0.559).abs() < 1e-3);
}

#[test]
fn nameplate_motors_have_plausible_starting_and_breakdown() {
    // Nothing of this is fitted: the breakdown torque comes out above the 1.6 x rated that
    // IEC 60034-12 requires of design N motors, and the locked-rotor current in the 3-9 x
    // rated range of catalogues (the single-cage circuit has no deep-bar effect, so the
    // starting torque is not checked).
    for plate in plates() {
        let p = MotorParams::from_nameplate(&plate).expect("ok");
        let m = p.check().expect("ok");
        let (v, f) = (p.rated_voltage_peak_v, plate.supply_hz);
        let t = plate.rated_torque_nm().expect("torque");
        let locked = equivalent_circuit(&m, v, f, 1.0).stator_current_rms_a() / plate.current_a;
        let breakdown = (1..1000)
            .map(|i| equivalent_circuit(&m, v, f, i as f64 / 1000.0).torque_nm)
            .fold(0.0, f64::max)
            / t;
        assert!((3.0..9.0).contains(&locked), "{plate:?}: I_L/I_N {locked}");
        assert!(
            (1.6..4.0).contains(&breakdown),
            "{plate:?}: T_b/T_N {breakdown}"
        );
    }
}
