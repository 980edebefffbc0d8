//! Logs as streams: a log handed over in pieces of any size calibrates to the profile of the
//! same log in memory, bit for bit, and a source that cannot be read stops the calibration
//! with its own error.

use crate::{real_motor as motor, real_recording};
use motordiag_calibrate::{
    calibrate, calibrate_with_holdout, CalibrateError, CalibrationConfig, HealthyLog, LogSource,
    MotorTraining, Sink, SourceError,
};

/// A log in memory handed over in pieces of `piece` samples (the last one shorter).
struct Pieces<'a> {
    log: HealthyLog<'a>,
    piece: usize,
}

impl LogSource for Pieces<'_> {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        let [a, b, c] = self.log.phases;
        for ((a, b), c) in a
            .chunks(self.piece)
            .zip(b.chunks(self.piece))
            .zip(c.chunks(self.piece))
        {
            sink(self.log.sample_rate_hz, [a, b, c]);
        }
        Ok(self.log.sample_rate_hz)
    }
}

/// A source whose reader fails after its first piece.
struct Broken<'a>(HealthyLog<'a>);

impl LogSource for Broken<'_> {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        let [a, b, c] = self.0.phases;
        sink(self.0.sample_rate_hz, [&a[..100], &b[..100], &c[..100]]);
        Err("the cable came loose".into())
    }
}

/// The real motor's healthy recordings, scale unknown, as in the CLI's real-motor tests.
fn recordings() -> Vec<[Vec<f64>; 3]> {
    ["healthy_001", "healthy_002", "healthy_003"]
        .iter()
        .map(|n| real_recording(n))
        .collect()
}

/// The recordings as logs in memory, at their 1 kHz.
fn in_memory(recs: &[[Vec<f64>; 3]]) -> Vec<HealthyLog<'_>> {
    recs.iter()
        .map(|[a, b, c]| HealthyLog {
            sample_rate_hz: 1000.0,
            phases: [a, b, c],
        })
        .collect()
}

#[test]
fn a_log_in_pieces_of_any_size_calibrates_to_the_same_profile_bit_for_bit() {
    let recs = recordings();
    let logs = in_memory(&recs);
    let cfg = CalibrationConfig::default();
    let whole = calibrate(&motor(), &logs, &cfg).expect("calibrates");
    // One sample at a time, a prime that straddles every window, more than a log.
    for piece in [1, 997, 10_000] {
        let pieces: Vec<Pieces<'_>> = logs.iter().map(|&log| Pieces { log, piece }).collect();
        let p = calibrate(&motor(), &pieces, &cfg).expect("calibrates");
        assert_eq!(p, whole, "pieces of {piece}");
        assert_eq!(p.to_toml_string().unwrap(), whole.to_toml_string().unwrap());
    }
    // The profile keeps the logs' interference as recorded: all of each 5 s log fits.
    assert_eq!(whole.interference.logs.len(), 3);
    assert_eq!(whole.interference.logs[0].ia.len(), 5000);
}

#[test]
fn the_held_out_logs_read_in_pieces_give_the_same_margin() {
    let recs = recordings();
    let logs = in_memory(&recs[..2]);
    let cfg = CalibrationConfig::default();
    let training = MotorTraining {
        seeds: 1,
        healthy_runs: 6,
        severities_pct: vec![20.0, 40.0],
        resistances_rel: vec![0.1],
        ..MotorTraining::default()
    };
    let whole = calibrate_with_holdout(&motor(), &logs, &cfg, &training).expect("calibrates");
    let pieces: Vec<Pieces<'_>> = logs.iter().map(|&log| Pieces { log, piece: 333 }).collect();
    let p = calibrate_with_holdout(&motor(), &pieces, &cfg, &training).expect("calibrates");
    assert_eq!(p.fit.held_out.len(), 2);
    assert_eq!(p, whole);
}

#[test]
fn a_source_that_cannot_be_read_stops_the_calibration_with_its_error() {
    let recs = recordings();
    let log = in_memory(&recs)[0];
    let broken = [Broken(log), Broken(log)];
    match calibrate(&motor(), &broken, &CalibrationConfig::default()) {
        Err(CalibrateError::Read { log: 0, source }) => {
            assert_eq!(source.to_string(), "the cable came loose")
        }
        other => panic!("expected a read error of log 0, got {other:?}"),
    }
}

#[test]
fn a_replay_piece_by_piece_is_the_replay_at_once() {
    let recs = recordings();
    let logs = in_memory(&recs);
    let profile = calibrate(&motor(), &logs, &CalibrationConfig::default()).expect("calibrates");
    // 12 s against 5 s recordings: the replay joins several aligned pieces of them.
    let cfg = profile.sim_config(12.0, 0);
    let replay = profile
        .interference_replay(&cfg)
        .expect("the twin runs")
        .expect("interference was recorded at this rate");
    let n = 12_000;
    let mut whole = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    {
        let [a, b, c] = &mut whole;
        replay.add_to(0, [a, b, c]);
    }
    assert!(whole.iter().all(|p| p.iter().any(|&v| v != 0.0)));
    for piece in [1, 997, 4096, 16_384] {
        let mut got = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut first = 0;
        while first < n {
            let end = (first + piece).min(n);
            let [a, b, c] = &mut got;
            replay.add_to(
                first,
                [&mut a[first..end], &mut b[first..end], &mut c[first..end]],
            );
            first = end;
        }
        assert_eq!(got, whole, "pieces of {piece}");
    }
}

/// A log whose pieces change their sample rate half way.
struct RateSwitch<'a>(HealthyLog<'a>);

impl LogSource for RateSwitch<'_> {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        let [a, b, c] = self.0.phases;
        let h = a.len() / 2;
        sink(1000.0, [&a[..h], &b[..h], &c[..h]]);
        sink(2000.0, [&a[h..], &b[h..], &c[h..]]);
        Ok(1000.0)
    }
}

/// A log that loses its last second after its first read (a file rewritten in between).
struct Shrinks<'a> {
    log: HealthyLog<'a>,
    reads: std::sync::atomic::AtomicUsize,
}

impl LogSource for Shrinks<'_> {
    fn read(&self, sink: &mut Sink<'_>) -> Result<f64, SourceError> {
        let [a, b, c] = self.log.phases;
        let first = self
            .reads
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            == 0;
        let n = if first { a.len() } else { a.len() - 1000 };
        sink(1000.0, [&a[..n], &b[..n], &c[..n]]);
        Ok(1000.0)
    }
}

#[test]
fn a_source_that_changes_its_rate_is_refused_with_both_rates() {
    let recs = recordings();
    let log = in_memory(&recs)[0];
    let err = calibrate(&motor(), &[RateSwitch(log)], &CalibrationConfig::default())
        .expect_err("a rate change is refused");
    match &err {
        CalibrateError::RateChanges {
            log: 0,
            rate_hz,
            first_hz,
        } => assert_eq!((*rate_hz, *first_hz), (2000.0, 1000.0)),
        other => panic!("expected RateChanges, got {other:?}"),
    }
    assert!(err.to_string().contains("from 1000 Hz to 2000 Hz"), "{err}");
}

#[test]
fn a_log_that_changes_between_its_two_reads_is_refused() {
    let recs = recordings();
    let logs: Vec<Shrinks<'_>> = in_memory(&recs[..2])
        .into_iter()
        .map(|log| Shrinks {
            log,
            reads: std::sync::atomic::AtomicUsize::new(0),
        })
        .collect();
    let training = MotorTraining {
        seeds: 1,
        healthy_runs: 6,
        severities_pct: vec![20.0, 40.0],
        resistances_rel: vec![0.1],
        ..MotorTraining::default()
    };
    match calibrate_with_holdout(&motor(), &logs, &CalibrationConfig::default(), &training) {
        Err(CalibrateError::LogChanged {
            log: 0,
            measured: 5000,
            diagnosed: 4000,
        }) => {}
        other => panic!("expected LogChanged of log 0, got {other:?}"),
    }
}
