//! A model on the voltage features: it needs the motor's circuit in the model file and the
//! phase voltages in the log, and says so; current-only models ignore voltages.

use motordiag_classify::{ClassifierConfig, ClassifierKind, Dataset};
use motordiag_diagnose::channels::{ChannelIssue, Quantity, VoltageRange};
use motordiag_diagnose::{
    CannotTell, DiagnoseError, Diagnoser, DiagnosisModel, FeatureSpec, ModelMeta, Verdict,
};
use motordiag_features::{FeatureSet, NegativeSequenceCircuit};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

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

/// `[re, im]` of `(re + j im)(x + j y)`.
fn mul(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// Voltages and currents of the circuit's motor at 40 Hz, slip 5 %, on a supply with
/// negative sequence `u`, plus a negative-sequence current of `extra` × |I₊| along V₊.
fn log(u: f64, extra: f64, n: usize, seed: u64) -> ([Vec<f64>; 3], [Vec<f64>; 3]) {
    let (fs, f, s) = (10_000.0, 40.0, 0.05);
    let c = circuit();
    let vp = [64.0, 0.0];
    let vn = [u * 64.0 * 0.6, u * 64.0 * 0.8];
    let (yp, yn) = (c.positive_admittance(f, s), c.admittance(f, s));
    let ip = mul([yp.re, yp.im], vp);
    let ia = ip[0].hypot(ip[1]);
    let inn = mul([yn.re, yn.im], vn);
    let inn = [inn[0] + extra * ia, inn[1]];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut three = |p: [f64; 2], q: [f64; 2], sigma: f64| -> [Vec<f64>; 3] {
        let g = Normal::new(0.0, sigma).expect("deviation");
        std::array::from_fn(|k| {
            let th = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            (0..n)
                .map(|i| {
                    let t = 2.0 * std::f64::consts::PI * f * i as f64 / fs;
                    p[0] * (t - th).cos() - p[1] * (t - th).sin() + q[0] * (t + th).cos()
                        - q[1] * (t + th).sin()
                        + g.sample(&mut rng)
                })
                .collect()
        })
    };
    let v = three(vp, vn, 0.001 * 64.0);
    let i = three(ip, inn, 0.001 * ia);
    (i, v)
}

fn voltage_model() -> DiagnosisModel {
    let spec = FeatureSpec::new(FeatureSet::Voltage, 1.0).with_circuit(circuit());
    let ex = spec.extractor(10_000.0).expect("extractor");
    let (mut x, mut y, mut g) = (Vec::new(), Vec::new(), Vec::new());
    let mut all = Vec::new();
    for (k, (u, extra)) in [(0.01, 0.0), (0.02, 0.0), (0.01, 0.01), (0.02, 0.01)]
        .into_iter()
        .enumerate()
    {
        let (i, v) = log(u, extra, 40_000, k as u64);
        let w = ex
            .windows_with_voltages(
                [&i[0], &i[1], &i[2]],
                [&v[0], &v[1], &v[2]],
                &circuit(),
                FeatureSet::Voltage,
            )
            .expect("windows");
        for w in w {
            x.push(w.vector(FeatureSet::Voltage));
            y.push(usize::from(extra > 0.0));
            g.push(format!("log{k}"));
            all.push(w);
        }
    }
    let data = Dataset::new(
        x,
        y,
        vec!["healthy".into(), "a:mu5".into()],
        g,
        spec.feature_names(),
    )
    .expect("dataset");
    let model = ClassifierConfig::default_for(ClassifierKind::Lda)
        .fit(&data)
        .expect("fit");
    DiagnosisModel::new(
        model,
        ModelMeta {
            features: spec,
            supply_hz_min: 39.0,
            supply_hz_max: 41.0,
            healthy_label: Some("healthy".into()),
            sample_rate_hz: Some([10_000.0, 10_000.0]),
            baseline: None,
            max_residual_rel: None,
            max_zero_sequence_rel: None,
            voltage_range: VoltageRange::of(&all),
            decision: None,
            motor: None,
        },
    )
    .expect("a valid model")
}

#[test]
fn a_voltage_model_diagnoses_with_voltages_and_refuses_a_log_without() {
    let model = voltage_model();
    // Back from JSON: the circuit travels with the model.
    let model =
        DiagnosisModel::from_json(&model.to_json().expect("json"), "v.json").expect("loads");
    assert_eq!(model.features().circuit, Some(circuit()));
    for (extra, faulty) in [(0.0, false), (0.01, true)] {
        let (i, v) = log(0.015, extra, 30_000, 9);
        let mut d = Diagnoser::new(&model, 10_000.0).expect("diagnoser");
        assert!(d.uses_voltages());
        let w = d
            .push_with_voltages([&i[0], &i[1], &i[2]], [&v[0], &v[1], &v[2]])
            .expect("push");
        assert_eq!(w.len(), 3);
        for w in &w {
            match &w.verdict {
                Verdict::Healthy { .. } => assert!(!faulty, "{w:?}"),
                Verdict::Fault { .. } => assert!(faulty, "{w:?}"),
                other => panic!("{other:?}"),
            }
        }
        let e = d.push(&i[0], &i[1], &i[2]).expect_err("no voltages");
        assert!(matches!(e, DiagnoseError::NoVoltages { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains("v.json")
                && msg.contains("voltage features")
                && msg.contains("no phase voltages"),
            "{msg}"
        );
    }
    // A current-only model ignores the voltages.
    let builtin = DiagnosisModel::builtin();
    let (i, v) = log(0.0, 0.0, 20_000, 3);
    let mut a = Diagnoser::new(&builtin, 10_000.0).expect("diagnoser");
    assert!(!a.uses_voltages());
    let with = a
        .push_with_voltages([&i[0], &i[1], &i[2]], [&v[0], &v[1], &v[2]])
        .expect("push");
    let mut b = Diagnoser::new(&builtin, 10_000.0).expect("diagnoser");
    let without = b.push(&i[0], &i[1], &i[2]).expect("push");
    assert_eq!(with, without);
}

#[test]
fn a_voltage_model_without_its_circuit_is_refused_naming_the_field() {
    let text = voltage_model().to_json().expect("json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["feature_config"]["features"]
        .as_object_mut()
        .expect("object")
        .remove("circuit");
    let e = DiagnosisModel::from_json(&v.to_string(), "v.json").expect_err("refused");
    let msg = e.to_string();
    assert!(
        msg.contains("v.json")
            && msg.contains("feature_config.features.circuit")
            && msg.contains("missing"),
        "{msg}"
    );
    v["feature_config"]["features"]["circuit"] = serde_json::to_value(NegativeSequenceCircuit {
        magnetizing_h: 0.0,
        ..circuit()
    })
    .expect("json");
    let msg = DiagnosisModel::from_json(&v.to_string(), "v.json")
        .expect_err("refused")
        .to_string();
    assert!(msg.contains("circuit.magnetizing_h"), "{msg}");
}

/// The window verdicts of the voltage model on a healthy log (1.5 % unbalance) whose voltage
/// channels went through `edit`.
fn edited(edit: impl Fn(&mut [Vec<f64>; 3])) -> Vec<Verdict> {
    edited_at(0.015, edit)
}

/// [`edited`] on a supply of unbalance `u`.
fn edited_at(u: f64, edit: impl Fn(&mut [Vec<f64>; 3])) -> Vec<Verdict> {
    let model = voltage_model();
    let (i, mut v) = log(u, 0.0, 30_000, 9);
    edit(&mut v);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("diagnoser");
    d.push_with_voltages([&i[0], &i[1], &i[2]], [&v[0], &v[1], &v[2]])
        .expect("push")
        .into_iter()
        .map(|w| w.verdict)
        .collect()
}

fn issue(v: &[Verdict]) -> ChannelIssue {
    assert_eq!(v.len(), 3);
    match &v[0] {
        Verdict::CannotTell {
            reason: CannotTell::Wiring { issue },
            ..
        } => {
            assert!(v.iter().all(|x| x.reason().is_some()), "{v:?}");
            issue.clone()
        }
        other => panic!("not a wiring verdict: {other:?}"),
    }
}

#[test]
fn voltage_channels_that_do_not_belong_to_the_currents_are_named() {
    let model = voltage_model();
    let range = model.meta().voltage_range.expect("recorded at training");
    // The training logs' lags: the circuit at 5 % slip, whatever the unbalance.
    assert!(
        range.lag_deg[0] > 0.0 && range.lag_deg[1] < 90.0,
        "{range:?}"
    );
    assert!(
        range.max_unbalance > 0.015 && range.max_unbalance < 0.03,
        "{range:?}"
    );
    // Unedited: read (healthy).
    for v in edited(|_| {}) {
        assert!(matches!(v, Verdict::Healthy { .. }), "{v:?}");
    }
    // A dead phase c.
    match issue(&edited(|v| v[2].iter_mut().for_each(|x| *x = 0.0))) {
        ChannelIssue::DeadChannel {
            quantity: Quantity::Voltage,
            phase: motordiag_diagnose::Phase::C,
            ..
        } => {}
        other => panic!("{other:?}"),
    }
    // Phase c's probe at 0.8 of its voltage: 7 % of unbalance, beyond any supply.
    match issue(&edited(|v| v[2].iter_mut().for_each(|x| *x *= 0.8))) {
        ChannelIssue::VoltageUnbalance { unbalance, limit } => {
            assert!(unbalance > limit, "{unbalance} {limit}");
            assert_eq!(limit, motordiag_diagnose::channels::MAX_VOLTAGE_UNBALANCE);
        }
        other => panic!("{other:?}"),
    }
    // A balanced supply with phase c's probe at 0.9: an unbalance (3.4 %) a supply could
    // have, but the current it would drive is missing.
    match issue(&edited_at(0.0, |v| v[2].iter_mut().for_each(|x| *x *= 0.9))) {
        ChannelIssue::UnbalanceWithoutCurrent {
            expected_rel,
            measured_rel,
        } => assert!(
            expected_rel > 3.0 * measured_rel,
            "{expected_rel} {measured_rel}"
        ),
        other => panic!("{other:?}"),
    }
    // Volts read as kilovolts: |I₊|/|V₊| a thousand times the training's.
    match issue(&edited(|v| v.iter_mut().flatten().for_each(|x| *x *= 1e-3))) {
        ChannelIssue::Scale {
            admittance_s,
            accepted_s,
        } => assert!(
            admittance_s > accepted_s[1],
            "{admittance_s} {accepted_s:?}"
        ),
        other => panic!("{other:?}"),
    }
    // Rotated (vb, vc, va) and all reversed: the current's lag is off by 120° and 180°.
    for rotate in [true, false] {
        let got = issue(&edited(|v| {
            if rotate {
                v.rotate_left(1);
            } else {
                v.iter_mut().flatten().for_each(|x| *x = -*x);
            }
        }));
        match got {
            ChannelIssue::VoltageLag {
                lag_deg,
                accepted_deg,
            } => assert!(
                lag_deg < accepted_deg[0] || lag_deg > accepted_deg[1],
                "{lag_deg} {accepted_deg:?}"
            ),
            other => panic!("{other:?}"),
        }
    }
    // One probe reversed.
    match issue(&edited(|v| v[1].iter_mut().for_each(|x| *x = -*x))) {
        ChannelIssue::Reversed {
            quantity: Quantity::Voltage,
            phase: motordiag_diagnose::Phase::B,
            ..
        } => {}
        other => panic!("{other:?}"),
    }
}
