//! Channel mistakes are named as wiring, never read as a fault class (`docs/design.md` §11):
//! a reversed, swapped, dead or mis-scaled current sensor, currents with no noise, and (in
//! `voltage.rs`) voltage channels that do not belong to the currents.

use motordiag_diagnose::channels::{ChannelIssue, Quantity};
use motordiag_diagnose::{CannotTell, Diagnoser, DiagnosisModel, LogVerdict, Phase, Verdict};

use crate::common::currents;

/// The built-in model's verdict on 3 s of a healthy 47 Hz motor at 10 kHz (1 % negative
/// sequence, 0.5 % noise) after `edit` of its channels.
fn diagnosed(noise: f64, edit: impl Fn(&mut [Vec<f64>; 3])) -> LogVerdict {
    let model = DiagnosisModel::builtin();
    let mut i = currents(10_000.0, 47.0, 30_000, 3.0, 0.01, noise, 5);
    edit(&mut i);
    let mut d = Diagnoser::new(&model, 10_000.0).expect("diagnoser");
    d.push(&i[0], &i[1], &i[2]).expect("push");
    d.finish()
}

fn wiring(v: &LogVerdict) -> &ChannelIssue {
    match &v.verdict {
        Verdict::CannotTell {
            reason: CannotTell::Wiring { issue },
            ..
        } => issue,
        other => panic!("not a wiring verdict: {other:?}"),
    }
}

#[test]
fn the_unedited_log_is_read() {
    let v = diagnosed(0.005, |_| {});
    assert!(
        !matches!(v.verdict, Verdict::CannotTell { .. }),
        "{:?}",
        v.verdict
    );
}

#[test]
fn a_reversed_current_sensor_is_named_with_its_phase() {
    let v = diagnosed(0.005, |i| i[1].iter_mut().for_each(|x| *x = -*x));
    match wiring(&v) {
        ChannelIssue::Reversed {
            quantity: Quantity::Current,
            phase: Phase::B,
            zero_rel,
            flipped_zero_rel,
        } => {
            // I₀ = 2/3, I₊ = 1/3 of a phase's amplitude: 200 %; flipped back, the 1 %
            // negative sequence and the noise leave almost none.
            assert!((zero_rel - 2.0).abs() < 0.1, "{zero_rel}");
            assert!(*flipped_zero_rel < 0.01, "{flipped_zero_rel}");
        }
        other => panic!("{other:?}"),
    }
    let text = v.verdict.reason().expect("a reason").to_string();
    assert!(
        text.contains("check the wiring")
            && text.contains("phase b's current sensor reads reversed"),
        "{text}"
    );
}

#[test]
fn swapped_current_channels_are_a_negative_sequence_not_a_fault() {
    let v = diagnosed(0.005, |i| i.swap(1, 2));
    match wiring(&v) {
        ChannelIssue::NegativeSequence {
            quantity: Quantity::Current,
            negative_rel,
        } => assert!(*negative_rel > 10.0, "{negative_rel}"),
        other => panic!("{other:?}"),
    }
    assert!(v
        .verdict
        .reason()
        .expect("a reason")
        .to_string()
        .contains("two phase channels are swapped"));
}

#[test]
fn a_dead_current_channel_is_named() {
    let v = diagnosed(0.005, |i| i[2].iter_mut().for_each(|x| *x *= 0.01));
    match wiring(&v) {
        ChannelIssue::DeadChannel {
            quantity: Quantity::Current,
            phase: Phase::C,
            amplitude_rel,
        } => assert!(*amplitude_rel < 0.05, "{amplitude_rel}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_sensor_gain_far_off_leaves_a_zero_sequence() {
    // Phase c reads 0.6 of its current: I₀ = 0.4/3 of a phase, 13 %, past the generic 10 %.
    let v = diagnosed(0.005, |i| i[2].iter_mut().for_each(|x| *x *= 0.6));
    match wiring(&v) {
        ChannelIssue::ZeroSequence { zero_rel, limit } => {
            assert!((zero_rel - 0.4 / 3.0 / 0.933).abs() < 0.01, "{zero_rel}");
            assert_eq!(*limit, motordiag_diagnose::channels::MAX_ZERO_SEQUENCE_REL);
        }
        other => panic!("{other:?}"),
    }
    // 0.9 (I₀ 3 %) is a sensor tolerance, not a wiring mistake: the log is read.
    let v = diagnosed(0.005, |i| i[2].iter_mut().for_each(|x| *x *= 0.9));
    assert!(
        !matches!(v.verdict, Verdict::CannotTell { .. }),
        "{:?}",
        v.verdict
    );
}

#[test]
fn noiseless_currents_are_their_own_reason() {
    let v = diagnosed(0.0, |_| {});
    match &v.verdict {
        Verdict::CannotTell {
            reason: CannotTell::Noiseless { noise_rel, floor },
            ..
        } => assert!(noise_rel < floor, "{noise_rel} {floor}"),
        other => panic!("{other:?}"),
    }
    assert!(v
        .verdict
        .reason()
        .expect("a reason")
        .to_string()
        .contains("no sensor noise"));
}
