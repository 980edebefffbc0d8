//! Logs as streams: a log handed over in pieces of any size calibrates to the profile of the
//! same log in memory, bit for bit, and a source that cannot be read stops the calibration
//! with its own error.

use motordiag_calibrate::{
    calibrate, calibrate_with_holdout, CalibrateError, CalibrationConfig, HealthyLog, LogSource,
    MotorTraining, Sink, SourceError,
};
use motordiag_twin::MotorParams;

use crate::real_recording;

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

fn motor() -> MotorParams {
    MotorParams::from_nameplate(&motordiag_twin::Nameplate {
        power_kw: 0.56,
        voltage_v: 230.0,
        current_a: 3.0,
        speed_rpm: 1725.0,
        supply_hz: 60.0,
        poles: Some(4),
        connection: motordiag_twin::Connection::Star,
        power_factor: None,
        efficiency: None,
        inertia_kg_m2: None,
    })
    .expect("a valid plate")
}

#[test]
fn a_log_in_pieces_of_any_size_calibrates_to_the_same_profile_bit_for_bit() {
    let recs = recordings();
    let logs: Vec<HealthyLog<'_>> = recs
        .iter()
        .map(|[a, b, c]| HealthyLog {
            sample_rate_hz: 1000.0,
            phases: [a, b, c],
        })
        .collect();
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
    let logs: Vec<HealthyLog<'_>> = recs[..2]
        .iter()
        .map(|[a, b, c]| HealthyLog {
            sample_rate_hz: 1000.0,
            phases: [a, b, c],
        })
        .collect();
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
    let [a, b, c] = &recs[0];
    let log = HealthyLog {
        sample_rate_hz: 1000.0,
        phases: [a, b, c],
    };
    let broken = [Broken(log), Broken(log)];
    match calibrate(&motor(), &broken, &CalibrationConfig::default()) {
        Err(CalibrateError::Read { log: 0, source }) => {
            assert_eq!(source.to_string(), "the cable came loose")
        }
        other => panic!("expected a read error of log 0, got {other:?}"),
    }
}
