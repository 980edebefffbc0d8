//! Run conditions: labels, load specifications, the noise scale, the metadata records.

use motordiag_experiment::{Condition, LoadSpec, MotorSpec, Noise, CONDITION_RECORD, MOTOR_RECORD};

fn cond() -> Condition {
    Condition {
        fault_fraction: 0.05,
        noise: Noise::PercentOfPeak(0.5),
        duration_s: 0.1,
        seed: 3,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

#[test]
fn labels_are_compact() {
    for (mu, label) in [
        (0.0, "healthy"),
        (0.005, "mu0.5"),
        (0.05, "mu5"),
        (0.1, "mu10"),
    ] {
        let c = Condition {
            fault_fraction: mu,
            ..cond()
        };
        assert_eq!(c.label(), label);
    }
}

#[test]
fn load_specs_parse_and_print_back() {
    for s in ["fan", "fan:0.0025", "const:1.5"] {
        let spec: LoadSpec = s.parse().unwrap();
        assert_eq!(spec.to_string(), s);
    }
    for bad in ["fan:x", "wind:3", "const:-1", "const:nan"] {
        assert!(bad.parse::<LoadSpec>().is_err(), "{bad}");
    }
}

#[test]
fn relative_noise_matches_the_simulated_peak() {
    // The equivalent circuit's peak current must match the twin's own noiseless output.
    let mut c = cond();
    c.fault_fraction = 0.0;
    let peak = c.healthy_peak_current_a().unwrap();
    let mut cfg = c.sim_config().unwrap();
    cfg.sensor.noise_std_a = 0.0;
    let out = motordiag_twin::simulate(&cfg).unwrap();
    let max = out.ia.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
    assert!(
        (max - peak).abs() / peak < 0.01,
        "sim {max} vs circuit {peak}"
    );
    assert!((c.noise_std_a().unwrap() - 0.005 * peak).abs() < 1e-12);
}

#[test]
fn metadata_carries_the_label_and_condition() {
    let md = cond().metadata().unwrap();
    let c = md.iter().find(|r| r.name == CONDITION_RECORD).unwrap();
    assert_eq!(c.entries["label"], "mu5");
    assert_eq!(c.entries["fault_resistance_ohm"], "0.2");
    assert_eq!(c.entries["noise_pct"], "0.5");
    let m = md.iter().find(|r| r.name == MOTOR_RECORD).unwrap();
    assert_eq!(m.entries["stator_resistance_ohm"], "2.3");
}

#[test]
fn loads_and_motors_parse() {
    use motordiag_twin::{Load, MotorParams};
    let abb = MotorSpec::resolve("abb-2k2").expect("a preset");
    assert_eq!(abb.params, MotorParams::abb_2k2());
    let load: LoadSpec = "const:5".parse().expect("parses");
    assert_eq!(load.resolve(&abb), Load::Constant { torque_nm: 5.0 });
    let default: LoadSpec = "fan".parse().expect("parses");
    assert_eq!(default.resolve(&abb), Load::abb_2k2_rated_fan());
    let fan: LoadSpec = "fan:0.0025".parse().expect("parses");
    assert_eq!(
        fan.resolve(&abb),
        Load::Fan {
            coefficient_nm_s_per_rad: 0.0025
        }
    );
    let e = "spring:3".parse::<LoadSpec>().expect_err("unknown kind");
    assert!(format!("{e:#}").contains("fan:K"), "{e:#}");
    let e = "fan:abc".parse::<LoadSpec>().expect_err("not a number");
    assert!(format!("{e:#}").contains("abc"), "{e:#}");
    let e = MotorSpec::resolve("nope").expect_err("unknown motor");
    assert!(format!("{e:#}").contains("paper-500w"), "{e:#}");
}

#[test]
fn sim_csv_round_trips_floats_exactly() {
    let cfg = motordiag_twin::SimConfig {
        duration_s: 0.002,
        ..motordiag_twin::SimConfig::default()
    };
    let out = motordiag_twin::simulate(&cfg).expect("runs");
    let mut buf = Vec::new();
    motordiag_experiment::write_sim_csv(&out, &mut buf).expect("writes");
    let text = String::from_utf8(buf).expect("utf8");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a")
    );
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("float")).collect();
        assert_eq!(v[1].to_bits(), out.ia[k].to_bits());
        assert_eq!(v[4].to_bits(), out.speed_rad_s[k].to_bits());
    }
}

#[test]
fn a_run_with_voltages_writes_and_reads_back_its_terminal_voltages() {
    let c = Condition {
        voltage_noise_pct: Some(0.5),
        unbalance_pct: 1.0,
        ..cond()
    };
    let cfg = c.sim_config().unwrap();
    assert!(cfg.record_voltages);
    let sigma = cfg.sensor.voltage_noise_std_v;
    assert!((sigma - 0.005 * c.voltage_peak_v()).abs() < 1e-12);
    let out = motordiag_twin::simulate(&cfg).unwrap();
    let (va, n) = (out.va.clone(), out.len());
    assert_eq!(va.len(), n);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.mcap");
    c.write_mcap(
        out,
        &path,
        motordiag_log::Layout::Cdr,
        motordiag_log::Compression::Zstd,
    )
    .unwrap();
    let read = motordiag_diagnose::read_log(&path).unwrap();
    let v = read.voltages.expect("the log carries voltages");
    assert_eq!(v[0], va);
    assert_eq!(read.log.len(), n);
    // The block layout holds currents only: refused, nothing written.
    let out = motordiag_twin::simulate(&cfg).unwrap();
    let blk = dir.path().join("b.mcap");
    let err = c
        .write_mcap(
            out,
            &blk,
            motordiag_log::Layout::Block,
            motordiag_log::Compression::Zstd,
        )
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("the block layout holds currents only: the voltages (--with-voltages) need --encoding cdr"),
        "{err}"
    );
    assert!(!blk.exists());
}
