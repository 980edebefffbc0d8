//! A log whose rate changes within it, or whose declared rate its timestamps contradict, is
//! not diagnosed (every frequency found in it at one rate would be wrong); currents too large
//! to square and sum are refused by name, not reported as "not finite".

use std::path::Path;

use motordiag_diagnose::diagnose_file;
use motordiag_diagnose::DiagnosisModel;
use motordiag_experiment::{feature_spec, file_windows};
use motordiag_log::{CurrentWriter, WriterConfig};

/// A healthy, balanced 30 Hz motor current sampled at the given times (ns), in a log that
/// declares `declared_hz`.
fn write_log(path: &Path, declared_hz: f64, times: &[u64], amplitude: f64) {
    let phase = |k: f64| -> Vec<f64> {
        times
            .iter()
            .map(|&t| {
                let w = std::f64::consts::TAU * 30.0 * t as f64 * 1e-9;
                amplitude * (w - k * std::f64::consts::TAU / 3.0).sin()
            })
            .collect()
    };
    let (ia, ib, ic) = (phase(0.0), phase(1.0), phase(2.0));
    let file = std::fs::File::create(path).unwrap();
    let mut w = CurrentWriter::new(
        std::io::BufWriter::new(file),
        &WriterConfig::default(),
        declared_hz,
        times[0],
    )
    .unwrap();
    w.push_timed(times, &ia, &ib, &ic).unwrap();
    w.finish().unwrap();
}

/// `n` times at `hz` from `start` ns.
fn uniform(start: u64, hz: f64, n: u64) -> Vec<u64> {
    (0..n)
        .map(|i| start + (i as f64 * 1e9 / hz).round() as u64)
        .collect()
}

#[test]
fn a_log_whose_rate_changes_midway_is_not_diagnosed() {
    let dir = tempfile::tempdir().unwrap();
    let model = DiagnosisModel::builtin();
    // The baseline: 4 s at a steady 10 kHz is diagnosed at 30 Hz.
    let steady = dir.path().join("steady.mcap");
    write_log(&steady, 10_000.0, &uniform(0, 10_000.0, 40_000), 2.0);
    let v = diagnose_file(&steady, &model).unwrap();
    assert!((v.verdict.supply_hz.unwrap() - 30.0).abs() < 0.05, "{v:?}");
    // 2 s at 10 kHz, then 2 s at 12.5 kHz: correct timestamps, the channel declares 10 kHz.
    let mut times = uniform(0, 10_000.0, 20_000);
    let last = *times.last().unwrap();
    times.extend(uniform(last + 80_000, 12_500.0, 25_000));
    let changing = dir.path().join("changing.mcap");
    write_log(&changing, 10_000.0, &times, 2.0);
    let err = crate::chain(&diagnose_file(&changing, &model).unwrap_err());
    assert!(
        err.contains("changing.mcap") && err.contains("the sample rate changes within the file"),
        "{err}"
    );
    let spec = feature_spec(Default::default(), 1.0).unwrap();
    let err = crate::chain(&file_windows(&changing, &spec).unwrap_err());
    assert!(err.contains("rate changes"), "{err}");
}

#[test]
fn a_log_that_declares_the_wrong_rate_is_not_diagnosed() {
    let dir = tempfile::tempdir().unwrap();
    let model = DiagnosisModel::builtin();
    let wrong = dir.path().join("wrong.mcap");
    // Timestamps of 10 kHz, channel metadata sample_rate_hz = 5000.
    write_log(&wrong, 5_000.0, &uniform(0, 10_000.0, 40_000), 2.0);
    let err = crate::chain(&diagnose_file(&wrong, &model).unwrap_err());
    assert!(
        err.contains("wrong.mcap")
            && err
                .contains("declares a sample rate of 5000 Hz but its timestamps give 10000.000 Hz"),
        "{err}"
    );
}

#[test]
fn currents_too_large_to_analyse_are_named_not_called_infinite() {
    let dir = tempfile::tempdir().unwrap();
    let model = DiagnosisModel::builtin();
    let big = dir.path().join("big.mcap");
    write_log(&big, 10_000.0, &uniform(0, 10_000.0, 40_000), 1e308);
    let err = crate::chain(&diagnose_file(&big, &model).unwrap_err());
    assert!(err.contains("too large to analyse"), "{err}");
    assert!(err.contains("big.mcap") && !err.contains("inf"), "{err}");
}
