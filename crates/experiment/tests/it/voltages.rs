//! Runs with the twin's terminal voltages: CSV columns, the streamed batches, the dataset
//! grid, and the layouts that cannot hold them.

use motordiag_diagnose::file::{stream_batches, stream_batches_with_voltages};
use motordiag_diagnose::{diagnose_file, DiagnoseError, DiagnosisModel};
use motordiag_experiment::{plan, Condition, DatasetConfig, MotorSpec, Noise, VOLTAGE_COLUMN};
use motordiag_log::{Compression, Layout};

fn cond(duration_s: f64) -> Condition {
    Condition {
        supply_hz: 40.0,
        noise: Noise::PercentOfPeak(0.5),
        unbalance_pct: 1.0,
        unbalance_angle_deg: 30.0,
        voltage_noise_pct: Some(0.5),
        duration_s,
        seed: 5,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

#[test]
fn the_csv_of_a_run_with_voltages_has_their_columns_bit_exact() {
    let out = motordiag_twin::simulate(&cond(0.05).sim_config().unwrap()).unwrap();
    let mut buf = Vec::new();
    motordiag_experiment::write_sim_csv(&out, &mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,ia,ib,ic,speed_rad_s,torque_nm,fault_current_a,va,vb,vc")
    );
    let mut rows = 0;
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 10);
        assert_eq!(v[1].to_bits(), out.ia[k].to_bits());
        assert_eq!(v[7].to_bits(), out.va[k].to_bits());
        assert_eq!(v[9].to_bits(), out.vc[k].to_bits());
        rows += 1;
    }
    assert_eq!(rows, out.len());
}

#[test]
fn streamed_batches_carry_the_voltages_and_the_diagnosis_ignores_them() {
    let c = cond(2.5);
    let out = motordiag_twin::simulate(&c.sim_config().unwrap()).unwrap();
    let (ia, va, vc) = (out.ia.clone(), out.va.clone(), out.vc.clone());
    let log = motordiag_log::CurrentLog {
        sample_rate_hz: out.sample_rate_hz,
        start_time_ns: 0,
        ia: out.ia.clone(),
        ib: out.ib.clone(),
        ic: out.ic.clone(),
        metadata: Vec::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.mcap");
    c.write_mcap(out, &path, Layout::Cdr, Compression::Zstd)
        .unwrap();
    let (mut got_ia, mut got_va, mut got_vc) = (Vec::new(), Vec::new(), Vec::new());
    let s = stream_batches_with_voltages(&path, |fs, [a, _, _], v| {
        assert_eq!(fs, 10_000.0);
        let [x, _, z] = v.expect("voltages");
        got_ia.extend_from_slice(a);
        got_va.extend_from_slice(x);
        got_vc.extend_from_slice(z);
        Ok::<(), DiagnoseError>(())
    })
    .unwrap()
    .expect("declared rate");
    assert!(s.has_voltages);
    assert_eq!(s.samples, ia.len() as u64);
    assert_eq!(got_ia, ia);
    assert_eq!(got_va, va);
    assert_eq!(got_vc, vc);
    // The currents-only interface hands out the same currents.
    let mut plain = Vec::new();
    stream_batches(&path, |_, [a, _, _]| {
        plain.extend_from_slice(a);
        Ok::<(), DiagnoseError>(())
    })
    .unwrap();
    assert_eq!(plain, ia);
    // The built-in (current-only) model diagnoses the log as its currents alone.
    let model = DiagnosisModel::builtin();
    let file = diagnose_file(&path, &model).unwrap();
    let whole = crate::whole(&model, &log, &path.display().to_string());
    assert_eq!(file.verdict.windows, 2);
    assert_eq!(
        serde_json::to_string(&file).unwrap(),
        serde_json::to_string(&whole).unwrap()
    );
}

#[test]
fn a_dataset_with_voltages_plans_them_into_every_run_and_needs_the_cdr_layout() {
    let cfg = DatasetConfig {
        supply_hz: vec![50.0],
        fault_fractions: vec![0.0, 0.05],
        fault_resistances_ohm: vec![1.0],
        seeds: 2,
        encoding: Layout::Cdr,
        voltage_noise_pct: Some(0.25),
        ..DatasetConfig::default()
    };
    let runs = plan(&cfg).unwrap();
    assert_eq!(runs.len(), 4);
    for r in &runs {
        assert_eq!(r.condition.voltage_noise_pct, Some(0.25));
        assert_eq!(
            r.columns.get(VOLTAGE_COLUMN).map(String::as_str),
            Some("0.25")
        );
        assert!(r.file.ends_with("_v0.25.mcap"), "{}", r.file);
    }
    let plain = plan(&DatasetConfig {
        voltage_noise_pct: None,
        ..cfg.clone()
    })
    .unwrap();
    assert!(plain.iter().all(
        |r| r.condition.voltage_noise_pct.is_none() && !r.columns.contains_key(VOLTAGE_COLUMN)
    ));
    // Other file names: a resumed run never keeps a log of the other kind.
    for (a, b) in runs.iter().zip(&plain) {
        assert_ne!(a.file, b.file);
        assert_eq!(a.file.replace("_v0.25", ""), b.file);
    }
    for layout in [Layout::Block, Layout::Json] {
        let err = plan(&DatasetConfig {
            encoding: layout,
            ..cfg.clone()
        })
        .unwrap_err();
        assert!(err.to_string().contains("need --encoding cdr"), "{err}");
    }
    let err = plan(&DatasetConfig {
        voltage_noise_pct: Some(-1.0),
        ..cfg
    })
    .unwrap_err();
    assert!(err.to_string().contains("--voltage-noise-pct"), "{err}");
}
