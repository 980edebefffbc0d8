//! The fuzz target `fuzz/fuzz_targets/diagnose.rs` without cargo-fuzz: [`diagnose_bytes`]
//! (reader, checks, features, model) over the MCAP conformance files and over truncated,
//! bit-flipped and length-forged copies of a real log must return a verdict or an error,
//! never panic, and every verdict it returns must be a well-formed one.

use std::path::{Path, PathBuf};

use motordiag_diagnose::diagnose_bytes;
use motordiag_diagnose::DiagnosisModel;
use motordiag_log::{CurrentLog, Layout, WriterConfig};

/// What the fuzz target asserts on each input.
fn diagnose_is_total(model: &DiagnosisModel, bytes: &[u8]) -> bool {
    match diagnose_bytes(bytes, "input.mcap", model) {
        Ok(v) => {
            let verdict = &v.verdict;
            assert_eq!(verdict.per_window.len(), verdict.windows);
            assert!(verdict.decided <= verdict.windows);
            for w in &verdict.per_window {
                let p = w.verdict.probability();
                assert!((0.0..=1.0).contains(&p), "{w:?}");
                assert!(w.supply_hz.is_none_or(f64::is_finite), "{w:?}");
            }
            true
        }
        Err(e) => {
            assert!(!crate::chain(&e).is_empty());
            false
        }
    }
}

/// The conformance folder: `MCAP_CONFORMANCE_DIR`, else the repository's copy
/// (`tests/data/mcap-conformance`).
fn conformance_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MCAP_CONFORMANCE_DIR") {
        return Some(PathBuf::from(dir));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/mcap-conformance");
    dir.is_dir().then_some(dir)
}

#[test]
fn diagnose_bytes_is_total_on_the_conformance_files() {
    let Some(dir) = conformance_dir() else {
        crate::missing_environment("no MCAP conformance folder (set MCAP_CONFORMANCE_DIR)");
        return;
    };
    let model = DiagnosisModel::builtin();
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "mcap") {
            let bytes = std::fs::read(&path).unwrap();
            // None of them holds currents.
            assert!(!diagnose_is_total(&model, &bytes), "{}", path.display());
            n += 1;
        }
    }
    assert!(n > 400, "only {n} conformance files");
}

/// A healthy 30 Hz log of 2.5 s at 2 kHz in `layout`.
fn real_log(layout: Layout) -> Vec<u8> {
    let fs = 2000.0;
    let phase = |k: f64| -> Vec<f64> {
        (0..5000)
            .map(|i| {
                let t = f64::from(i) / fs;
                2.0 * (std::f64::consts::TAU * (30.0 * t - k / 3.0)).sin()
            })
            .collect()
    };
    let log = CurrentLog {
        sample_rate_hz: fs,
        start_time_ns: 0,
        ia: phase(0.0),
        ib: phase(1.0),
        ic: phase(2.0),
        metadata: Vec::new(),
    };
    let cfg = WriterConfig {
        layout,
        chunk_size_bytes: 16 << 10,
        ..WriterConfig::default()
    };
    motordiag_log::write_log(Vec::new(), &log, &cfg).unwrap().0
}

#[test]
fn diagnose_bytes_is_total_on_corrupted_logs() {
    let model = DiagnosisModel::builtin();
    for layout in [Layout::Cdr, Layout::Block] {
        let good = real_log(layout);
        // The whole log reaches the model: a verdict at 30 Hz.
        let v = diagnose_bytes(&good, "good.mcap", &model).unwrap();
        assert!((v.verdict.supply_hz.unwrap() - 30.0).abs() < 0.05, "{v:?}");
        let n = good.len();
        let mut verdicts = 0;
        // Truncations.
        for cut in (0..n).step_by(n / 40) {
            verdicts += usize::from(diagnose_is_total(&model, &good[..cut]));
        }
        // Flipped bytes and forged lengths (eight 0xff bytes) all over the file.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for k in 0..120 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let at = (state % n as u64) as usize;
            let mut bad = good.clone();
            if k % 2 == 0 {
                bad[at] ^= 1 << (state >> 61);
            } else {
                let end = (at + 8).min(n);
                bad[at..end].fill(0xff);
            }
            verdicts += usize::from(diagnose_is_total(&model, &bad));
        }
        eprintln!("{layout}: {verdicts} corrupted copies still gave a verdict");
    }
}
