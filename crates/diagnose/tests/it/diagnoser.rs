//! The streaming diagnoser: the same windows and verdicts whatever the chunking, unreadable
//! windows said so, the log verdict's rule.

use motordiag_diagnose::{
    CannotTell, Diagnoser, DiagnoserConfig, DiagnosisModel, LogVerdict, Verdict, WindowVerdict,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::currents;

fn json(v: &impl serde::Serialize) -> String {
    serde_json::to_string(v).expect("serialisable")
}

/// Pushes `x` in pieces of random size (1 to `max` samples), returns the windows' verdicts as
/// they came and the log verdict.
fn diagnose_in_pieces(
    model: &DiagnosisModel,
    x: &[Vec<f64>; 3],
    max: usize,
    seed: u64,
) -> (Vec<WindowVerdict>, LogVerdict) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut d = Diagnoser::new(model, 10_000.0).expect("a diagnoser");
    let mut got = Vec::new();
    let mut at = 0;
    while at < x[0].len() {
        let end = (at + rng.random_range(1..=max)).min(x[0].len());
        got.extend(
            d.push(&x[0][at..end], &x[1][at..end], &x[2][at..end])
                .expect("equal lengths"),
        );
        at = end;
    }
    (got, d.finish())
}

#[test]
fn any_chunking_gives_the_same_windows_and_verdicts() {
    let model = DiagnosisModel::builtin();
    // A healthy-looking set and one with a 3 % negative sequence.
    for (neg, seed) in [(0.0, 1), (0.03, 2)] {
        let x = currents(10_000.0, 42.0, 52_345, 3.0, neg, 0.005, seed);
        let (whole_windows, whole) = diagnose_in_pieces(&model, &x, usize::MAX / 2, 0);
        assert_eq!(whole_windows.len(), 5);
        assert_eq!(whole.per_window, whole_windows);
        for (max, seed) in [(1, 3), (13, 4), (4096, 5), (25_000, 6)] {
            let (windows, verdict) = diagnose_in_pieces(&model, &x, max, seed);
            assert_eq!(json(&windows), json(&whole_windows), "pieces up to {max}");
            assert_eq!(json(&verdict), json(&whole), "pieces up to {max}");
        }
    }
}

#[test]
fn unreadable_windows_cannot_tell_and_the_stream_goes_on() {
    let model = DiagnosisModel::builtin();
    let mut x = currents(10_000.0, 40.0, 50_000, 3.0, 0.0, 0.005, 7);
    // Window 1: a de-energised motor; window 3: a NaN.
    for p in &mut x {
        p[10_000..20_000].fill(0.0);
    }
    x[2][31_234] = f64::NAN;
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    let w = d.push(&x[0], &x[1], &x[2]).expect("push");
    assert_eq!(w.len(), 5);
    assert!(matches!(
        w[1].verdict,
        Verdict::CannotTell {
            reason: CannotTell::Unreadable { .. },
            ..
        }
    ));
    match &w[3].verdict {
        Verdict::CannotTell {
            reason: CannotTell::NonFinite { signal, sample },
            message,
        } => {
            assert_eq!((signal.as_str(), *sample), ("ic", 31_234));
            assert!(message.contains("31234"), "{message}");
        }
        other => panic!("expected a non-finite window, got {other:?}"),
    }
    for i in [0, 2, 4] {
        assert!(
            w[i].verdict.class().is_some(),
            "window {i}: {:?}",
            w[i].verdict
        );
    }
    let v = d.finish();
    assert_eq!((v.windows, v.decided), (5, 3));
    // The JSON names the kind of verdict and of reason.
    let j: serde_json::Value = serde_json::from_str(&json(&w[3])).expect("json");
    assert_eq!(j["verdict"], "cannot_tell");
    assert_eq!(j["reason"]["kind"], "non_finite");
}

#[test]
fn a_gap_ends_the_window_and_shifts_the_clock() {
    let model = DiagnosisModel::builtin();
    let x = currents(10_000.0, 40.0, 40_000, 3.0, 0.0, 0.005, 8);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    let first = d
        .push(&x[0][..15_000], &x[1][..15_000], &x[2][..15_000])
        .expect("push");
    assert_eq!(first.len(), 1);
    let gap = d.gap(2.5).expect("judged").expect("an incomplete window");
    assert!(matches!(
        gap.verdict,
        Verdict::CannotTell {
            reason: CannotTell::Gap {
                samples: 5000,
                needed: 10_000
            },
            ..
        }
    ));
    assert_eq!(gap.start_s, 1.0);
    let after = d
        .push(&x[0][15_000..], &x[1][15_000..], &x[2][15_000..])
        .expect("push");
    // 1.5 s of samples, then 2.5 s missing: the next window starts at 4.0 s.
    assert_eq!(
        after.iter().map(|w| w.start_s).collect::<Vec<_>>(),
        [4.0, 5.0]
    );
    assert_eq!(d.finish().windows, 4);
}

#[test]
fn a_log_shorter_than_a_window_cannot_tell_with_its_length() {
    let model = DiagnosisModel::builtin();
    let x = currents(10_000.0, 40.0, 6000, 3.0, 0.0, 0.005, 9);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    assert!(d.push(&x[0], &x[1], &x[2]).expect("push").is_empty());
    let v = d.finish();
    assert!(matches!(
        v.verdict,
        Verdict::CannotTell {
            reason: CannotTell::TooShort { .. },
            ..
        }
    ));
    assert!(v.sentence.contains("0.60 s long"), "{}", v.sentence);
}

#[test]
fn a_fault_switched_in_partway_is_flagged_from_its_onset() {
    let model = DiagnosisModel::builtin();
    // 4 s healthy-looking, then 6 s with a 5 % negative sequence (a clear fault signature
    // for the built-in model, which was trained on a balanced supply).
    let healthy = currents(10_000.0, 40.0, 40_000, 3.0, 0.0, 0.005, 10);
    let faulty = currents(10_000.0, 40.0, 60_000, 3.0, 0.05, 0.005, 11);
    let mut d = Diagnoser::with_config(
        &model,
        10_000.0,
        DiagnoserConfig {
            rolling_windows: 3,
            ..DiagnoserConfig::default()
        },
    )
    .expect("a diagnoser");
    d.push(&healthy[0], &healthy[1], &healthy[2]).expect("push");
    assert_eq!(d.rolling().verdict.is_fault(), Some(false));
    let w = d.push(&faulty[0], &faulty[1], &faulty[2]).expect("push");
    assert!(
        w.iter().all(|w| w.verdict.is_fault() == Some(true)),
        "{w:?}"
    );
    // The rolling verdict holds the last 3 windows: all faulty now.
    let r = d.rolling();
    assert_eq!((r.windows, r.verdict.is_fault()), (3, Some(true)));
    let v = d.finish();
    // 6 of 10 windows: flagged, with the onset at the switch-in.
    assert_eq!(v.verdict.is_fault(), Some(true), "{}", v.sentence);
    assert_eq!(v.onset_s, Some(4.0));
    assert_eq!(v.fault_windows, 6);
    assert!((v.fault_share - 0.6).abs() < 1e-12);
    assert!(v.sentence.contains("from 4.00 s on"), "{}", v.sentence);
}

#[test]
fn isolated_fault_windows_do_not_flag_a_log() {
    // Healthy windows with one faulty window between them: no sustained run, no majority.
    let model = DiagnosisModel::builtin();
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    for (neg, seed) in [(0.0, 20), (0.0, 21), (0.05, 22), (0.0, 23), (0.0, 24)] {
        let x = currents(10_000.0, 40.0, 10_000, 3.0, neg, 0.005, seed);
        d.push(&x[0], &x[1], &x[2]).expect("push");
    }
    let v = d.finish();
    assert_eq!(v.fault_windows, 1);
    assert_eq!(v.verdict.is_fault(), Some(false), "{}", v.sentence);
    assert_eq!(v.onset_s, None);
}

#[test]
fn a_supply_outside_the_training_range_cannot_tell() {
    let model = DiagnosisModel::builtin();
    let (lo, hi) = model.supply_range_hz();
    let f = hi + 10.0;
    let x = currents(10_000.0, f, 10_000, 3.0, 0.0, 0.005, 30);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    let w = d.push(&x[0], &x[1], &x[2]).expect("push");
    let msg = match &w[0].verdict {
        Verdict::CannotTell {
            reason: CannotTell::OutsideSupplyRange { .. },
            message,
        } => message.clone(),
        other => panic!("expected outside the range, got {other:?}"),
    };
    let expected = format!("trained {lo:.1}-{hi:.1} Hz, this window {f:.2} Hz");
    assert!(msg.contains(&expected), "{msg}");
    assert!(msg.contains("calibrate a model for this motor"), "{msg}");
}

#[test]
fn a_sample_rate_motordiag_does_not_analyse_is_a_typed_error_before_any_buffer() {
    // 1e12 Hz sized the buffers of a window to terabytes (the monitor example grew to
    // 4.4 GB in 10 s).
    let model = DiagnosisModel::builtin();
    for fs in [
        1e12,
        1e7,
        1_000_000.5,
        99.0,
        0.0,
        -1e4,
        f64::NAN,
        f64::INFINITY,
    ] {
        match Diagnoser::new(&model, fs) {
            Err(e @ motordiag_diagnose::DiagnoseError::RateOutOfRange { .. }) => {
                let text = e.to_string();
                assert!(text.contains("100 Hz to 1 MHz"), "{fs}: {text}");
                assert!(text.len() < 120, "a short number: {text}");
            }
            other => panic!("{fs} Hz: {other:?}"),
        }
    }
    let e = Diagnoser::new(&model, 1e12).unwrap_err().to_string();
    assert!(e.starts_with("sample rate 1e12 Hz"), "{e}");
    for fs in [100.0, 1e6] {
        assert!(
            motordiag_diagnose::ANALYSIS_RATE_HZ.contains(&fs),
            "{fs} Hz is analysed"
        );
    }
}

#[test]
fn a_sample_rate_outside_the_training_rates_cannot_tell_with_what_to_do() {
    // The built-in model with its training rates narrowed to 5-10 kHz.
    let mut v: serde_json::Value =
        serde_json::from_str(motordiag_diagnose::BUILTIN_MODEL_JSON).expect("json");
    v["feature_config"]["sample_rate_hz"] = serde_json::json!([5000.0, 10_000.0]);
    let model = DiagnosisModel::from_json(&v.to_string(), "m.json").expect("loads");
    let verdicts = |fs: f64| {
        let x = currents(fs, 40.0, 3 * fs as usize, 3.0, 0.0, 0.005, 33);
        let mut d = Diagnoser::new(&model, fs).expect("a diagnoser, not an error");
        let w = d.push(&x[0], &x[1], &x[2]).expect("push");
        (w, d.finish())
    };
    for fs in [2000.0, 20_000.0] {
        let (windows, log) = verdicts(fs);
        assert_eq!(windows.len(), 3);
        for w in &windows {
            assert_eq!(
                w.verdict.reason(),
                Some(&CannotTell::OutsideSampleRate {
                    sample_rate_hz: fs,
                    trained_min_hz: 5000.0,
                    trained_max_hz: 10_000.0
                })
            );
            // The window was read: its supply is still reported.
            assert!((w.supply_hz.expect("read") - 40.0).abs() < 0.01);
        }
        assert!(log.verdict.is_fault().is_none(), "{}", log.sentence);
        assert!(
            log.sentence.contains(&format!(
                "sampled at {fs} Hz, outside the model's training rates (5000-10000 Hz)"
            )),
            "{}",
            log.sentence
        );
        assert!(
            log.sentence.contains("calibrate a model for this motor")
                && log.sentence.contains("motordiag train --motor"),
            "{}",
            log.sentence
        );
    }
    // Inside the range, and within the tolerance of its ends: verdicts.
    for fs in [5000.0, 7000.0, 10_050.0, 4960.0] {
        let (windows, log) = verdicts(fs);
        assert!(
            windows.iter().all(|w| w.verdict.class().is_some()),
            "{fs} Hz"
        );
        assert_eq!(log.verdict.is_fault(), Some(false), "{}", log.sentence);
    }
}

#[test]
fn distorted_currents_cannot_tell() {
    let model = DiagnosisModel::builtin();
    // 30 % noise: the fit residual is far above 10 % of the fundamental.
    let x = currents(10_000.0, 40.0, 10_000, 3.0, 0.0, 0.3, 31);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    let w = d.push(&x[0], &x[1], &x[2]).expect("push");
    assert!(
        matches!(
            w[0].verdict,
            Verdict::CannotTell {
                reason: CannotTell::Distorted { .. },
                ..
            }
        ),
        "{:?}",
        w[0].verdict
    );
}

#[test]
fn unequal_phases_are_an_error_and_nothing_is_appended() {
    let model = DiagnosisModel::builtin();
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    assert!(d.push(&[1.0, 2.0], &[1.0], &[1.0, 2.0]).is_err());
    assert_eq!(d.samples(), 0);
}

#[test]
fn a_real_motors_harmonic_content_is_accepted() {
    // 18 % 5th and 6 % 7th harmonic on a clean 40 Hz set: a single-tone fit leaves ~13 % of
    // the fundamental, the harmonic fit only the noise; the window gets a verdict.
    let model = DiagnosisModel::builtin();
    let mut x = currents(10_000.0, 40.0, 10_000, 3.0, 0.0, 0.002, 32);
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let w = 2.0 * std::f64::consts::PI * 40.0 / 10_000.0;
    for (k, p) in x.iter_mut().enumerate() {
        for (i, v) in p.iter_mut().enumerate() {
            let t = w * i as f64;
            // The 5th rotates backwards, the 7th forwards.
            *v += 0.18 * 3.0 * (5.0 * t + 5.0 * k as f64 * third + 0.3).cos()
                + 0.06 * 3.0 * (7.0 * t - 7.0 * k as f64 * third - 1.1).cos();
        }
    }
    let mut d = Diagnoser::new(&model, 10_000.0).expect("a diagnoser");
    let v = d.push(&x[0], &x[1], &x[2]).expect("push");
    assert!(v[0].verdict.class().is_some(), "{:?}", v[0].verdict);
}

#[test]
fn the_onset_rule_on_hand_made_sequences() {
    let rule = motordiag_diagnose::AggregateRule::default();
    let f = |s: &str| s.chars().map(|c| c == 'F').collect::<Vec<bool>>();
    assert_eq!(rule.onset(&f("HHHFFFFH")), Some(3)); // the first run of three
    assert_eq!(rule.onset(&f("HFHFFHFFF")), Some(6));
    assert_eq!(rule.onset(&f("FHFHF")), Some(0)); // no run of three, but a majority
    assert_eq!(rule.onset(&f("HFHFH")), None);
    assert_eq!(rule.onset(&f("FF")), Some(0)); // fewer decided windows than a run: all of them
    assert_eq!(rule.onset(&f("FH")), None);
    assert_eq!(rule.onset(&[]), None);
}
