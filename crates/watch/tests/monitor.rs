//! The monitor without a broker: frames in, messages out.

// Helpers of tests: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use std::time::{Duration, Instant};

use motordiag_diagnose::{Diagnoser, DiagnosisModel};
use motordiag_watch::{
    Encoding, Frame, ModelArena, ModelChoice, Monitor, MonitorConfig, Outgoing, Shard,
    TopicPattern, WatchError,
};
use serde_json::Value;

const FS: f64 = 10_000.0;

/// Deterministic sensor noise, uniform in ±0.01 A (a hash of the sample and phase).
fn noise(i: usize, k: f64) -> f64 {
    let mut x = (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (k as u64 + 1);
    x ^= x >> 31;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 29;
    (x as f64 / u64::MAX as f64 - 0.5) * 0.02
}

/// Samples `a..b` of a balanced 47 Hz motor with 1 % negative sequence and sensor noise.
fn phases(a: usize, b: usize) -> [Vec<f64>; 3] {
    let w = 2.0 * std::f64::consts::PI * 47.0 / FS;
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let p = |k: f64| -> Vec<f64> {
        (a..b)
            .map(|i| {
                let t = w * i as f64;
                3.0 * (t - k * third).sin() + 0.03 * (t + k * third + 0.3).sin() + noise(i, k)
            })
            .collect()
    };
    [p(0.0), p(1.0), p(2.0)]
}

/// Frame `seq` of 1000 samples (100 ms at 10 kHz).
fn frame(seq: u64, fs: f64) -> Vec<u8> {
    let a = seq as usize * 1000;
    let [ia, ib, ic] = phases(a, a + 1000);
    Frame {
        sample_rate_hz: fs,
        t0_ns: seq * 100_000_000,
        seq,
        ia,
        ib,
        ic,
        voltages: None,
    }
    .encode(Encoding::BinaryF64)
    .unwrap()
}

fn config() -> MonitorConfig {
    MonitorConfig::new(TopicPattern::parse("plant/+/currents").unwrap())
}

fn json(m: &Outgoing) -> Value {
    serde_json::from_slice(&m.payload).unwrap()
}

fn on<'o>(out: &'o [Outgoing], topic: &str) -> Vec<&'o Outgoing> {
    out.iter().filter(|m| m.topic == topic).collect()
}

#[test]
fn frames_give_the_diagnosers_windows_and_a_retained_rolling_verdict() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut mon = Monitor::new(config(), &arena, t).unwrap();
    let mut out = Vec::new();
    for seq in 0..33 {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    // The same samples in one push to a diagnoser of the same model.
    let model = DiagnosisModel::builtin();
    let mut d = Diagnoser::new(&model, FS).unwrap();
    let [ia, ib, ic] = phases(0, 33_000);
    let expected: Vec<Value> = d
        .push(&ia, &ib, &ic)
        .unwrap()
        .iter()
        .map(|w| serde_json::to_value(w).unwrap())
        .collect();
    let windows: Vec<Value> = on(&out, "plant/m1/verdict/window")
        .iter()
        .map(|m| json(m))
        .collect();
    assert_eq!(windows.len(), 3);
    assert_eq!(windows, expected);
    assert!(on(&out, "plant/m1/verdict/window")
        .iter()
        .all(|m| !m.retain));
    let rolling = on(&out, "plant/m1/verdict");
    assert_eq!(rolling.len(), 3);
    let last = json(rolling[2]);
    assert!(rolling[2].retain);
    assert_eq!(last["state"], "live");
    assert_eq!(last["windows"], 3);
    // Published as the third window completed, with frame 30.
    assert_eq!(last["frames"], 30);
    assert_eq!(last["rolling"]["windows"], 3);
    assert_eq!(last["rolling"]["verdict"], expected[2]["verdict"]);
    let s = mon.status(t);
    assert_eq!((s.motors, s.frames, s.windows, s.malformed), (1, 33, 3, 0));
}

#[test]
fn a_sequence_jump_is_a_gap_and_a_repeat_is_ignored() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut mon = Monitor::new(config(), &arena, t).unwrap();
    let mut out = Vec::new();
    for seq in (0..5).chain(4..5).chain(7..30) {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    let s = mon.status(t);
    assert_eq!((s.gaps, s.duplicates, s.frames), (1, 1, 28));
    let windows: Vec<Value> = on(&out, "plant/m1/verdict/window")
        .iter()
        .map(|m| json(m))
        .collect();
    // The 0.5 s before the gap: cannot tell (a gap); then windows from 0.7 s on.
    assert_eq!(windows[0]["verdict"], "cannot_tell");
    assert_eq!(windows[0]["reason"]["kind"], "gap");
    assert!(
        (windows[1]["start_s"].as_f64().unwrap() - 0.7).abs() < 1e-9,
        "{windows:?}"
    );
    assert!(windows[1]["class"].is_string(), "{:?}", windows[1]);
}

#[test]
fn a_rate_change_is_an_error_of_that_motor_only() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut mon = Monitor::new(config(), &arena, t).unwrap();
    let mut out = Vec::new();
    for seq in 0..5 {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
        mon.handle("plant/m2/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    out.clear();
    let e = mon
        .handle("plant/m1/currents", &frame(5, 5_000.0), t, &mut out)
        .unwrap_err();
    assert!(matches!(e, WatchError::RateChange { .. }), "{e}");
    assert!(e.to_string().contains("10000 Hz to 5000 Hz"), "{e}");
    let v = json(on(&out, "plant/m1/verdict")[0]);
    assert_eq!(v["state"], "error");
    assert!(v["error"].as_str().unwrap().contains("sample rate changed"));
    for seq in 5..12 {
        mon.handle("plant/m2/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    assert_eq!(on(&out, "plant/m2/verdict/window").len(), 1);
    // Back at its own rate, m1 goes on (after a gap).
    mon.handle("plant/m1/currents", &frame(6, FS), t, &mut out)
        .unwrap();
    let s = mon.status(t);
    assert_eq!((s.refused, s.error_motors, s.gaps), (1, 0, 1));
}

#[test]
fn malformed_payloads_are_counted_and_touch_no_motor() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut mon = Monitor::new(config(), &arena, t).unwrap();
    let mut out = Vec::new();
    for seq in 0..3 {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    let good = frame(3, FS);
    let bad: [(&str, &[u8]); 5] = [
        ("plant/m1/currents", b"hello"),
        ("plant/m1/currents", &good[..good.len() - 1]),
        ("plant/m2/currents", b"{\"v\":1}"),
        ("plant/m1/other", &good),
        ("plant/.m/currents", &good),
    ];
    for (topic, payload) in bad {
        assert!(mon.handle(topic, payload, t, &mut out).is_err(), "{topic}");
    }
    for seq in 3..11 {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    let s = mon.status(t);
    assert_eq!((s.malformed, s.motors, s.gaps, s.frames), (5, 1, 0, 11));
    assert_eq!(s.last_problem.unwrap().topic, "plant/.m/currents");
    assert_eq!(on(&out, "plant/m1/verdict/window").len(), 1);
}

#[test]
fn a_silent_motor_goes_stale_and_comes_back() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut cfg = config();
    cfg.stale_after = Duration::from_secs(3);
    let mut mon = Monitor::new(cfg, &arena, t).unwrap();
    let mut out = Vec::new();
    for seq in 0..12 {
        mon.handle("plant/m1/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    out.clear();
    mon.tick(t + Duration::from_secs(2), &mut out);
    assert!(out.is_empty());
    mon.tick(t + Duration::from_secs(4), &mut out);
    let v = json(on(&out, "plant/m1/verdict")[0]);
    assert_eq!(v["state"], "stale");
    assert!(v["silent_s"].as_f64().unwrap() >= 3.0);
    assert!(v["rolling"]["verdict"].is_string());
    assert_eq!(mon.status(t).stale_motors, 1);
    out.clear();
    mon.tick(t + Duration::from_secs(5), &mut out);
    assert!(on(&out, "plant/m1/verdict").is_empty(), "said once");
    mon.handle(
        "plant/m1/currents",
        &frame(12, FS),
        t + Duration::from_secs(6),
        &mut out,
    )
    .unwrap();
    assert_eq!(json(on(&out, "plant/m1/verdict")[0])["state"], "live");
}

#[test]
fn models_per_motor_come_from_a_folder_and_reload_when_their_file_changes() {
    let dir = tempfile::tempdir().unwrap();
    let m1 = dir.path().join("m1.json");
    std::fs::write(&m1, motordiag_diagnose::BUILTIN_MODEL_JSON).unwrap();
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut cfg = config();
    cfg.models = ModelChoice {
        dir: Some(dir.path().to_path_buf()),
        file: None,
    };
    cfg.reload_every = Duration::from_secs(1);
    let mut mon = Monitor::new(cfg, &arena, t).unwrap();
    let mut out = Vec::new();
    mon.handle("plant/m1/currents", &frame(0, FS), t, &mut out)
        .unwrap();
    let e = mon
        .handle("plant/m2/currents", &frame(0, FS), t, &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("m2.json"), "{e}");
    let v = json(on(&out, "plant/m2/verdict")[0]);
    assert_eq!(v["state"], "error");
    assert!(json(
        on(&out, "plant/m1/verdict")
            .first()
            .copied()
            .unwrap_or(&out[0])
    )
    .get("state")
    .is_some());
    // m1's file changes (its length), m2's appears.
    std::fs::write(&m1, format!("{} ", motordiag_diagnose::BUILTIN_MODEL_JSON)).unwrap();
    std::fs::write(
        dir.path().join("m2.json"),
        motordiag_diagnose::BUILTIN_MODEL_JSON,
    )
    .unwrap();
    out.clear();
    mon.tick(t + Duration::from_secs(2), &mut out);
    let s = mon.status(t);
    assert_eq!(s.model_reloads, 1);
    assert_eq!(s.error_motors, 0);
    let states: Vec<Value> = out.iter().map(|m| json(m)["state"].clone()).collect();
    assert_eq!(states, ["live", "live"]);
    for seq in 0..11 {
        mon.handle("plant/m2/currents", &frame(seq, FS), t, &mut out)
            .unwrap();
    }
    assert_eq!(on(&out, "plant/m2/verdict/window").len(), 1);
    // A model that does not load: the old one stays.
    std::fs::write(&m1, "{").unwrap();
    mon.tick(t + Duration::from_secs(4), &mut out);
    let s = mon.status(t);
    assert_eq!(s.model_reloads, 1);
    assert!(s.last_problem.unwrap().reason.contains("old one kept"));
}

#[test]
fn a_shard_follows_its_motors_only() {
    let arena = ModelArena::new();
    let t = Instant::now();
    let mut out = Vec::new();
    let mut owned = 0;
    for i in 0..2 {
        let mut cfg = config();
        cfg.shard = Shard::parse(&format!("{i}/2")).unwrap();
        let mut mon = Monitor::new(cfg, &arena, t).unwrap();
        for m in 0..8 {
            mon.handle(&format!("plant/m{m}/currents"), &frame(0, FS), t, &mut out)
                .unwrap();
        }
        let s = mon.status(t);
        assert_eq!(s.motors as u64 + s.other_shard, 8);
        owned += s.motors;
    }
    assert_eq!(owned, 8);
}
