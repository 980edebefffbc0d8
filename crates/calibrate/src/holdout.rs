//! The false-alarm margin from the motor's own healthy logs: each log left out in turn, the
//! motor calibrated and its model trained on the others, the left-out log diagnosed
//! (`docs/design.md` §10.5).

use motordiag_diagnose::Diagnoser;
use motordiag_twin::MotorParams;

use crate::fit::{calibrate_measured, measure_logs, CalibrationConfig};
use crate::measure::LogMeasurement;
use crate::profile::{HeldOut, MotorProfile};
use crate::source::LogSource;
use crate::train::{train_for_motor, MotorTraining};
use crate::CalibrateError;

/// The fault-probability threshold sits this far above the largest fault probability a
/// left-out healthy log reached (and at 0.5 at least).
pub const HOLDOUT_MARGIN: f64 = 0.1;

/// Highest threshold set: above it a window could never read fault.
const MAX_THRESHOLD: f64 = 0.99;

/// [`calibrate`](crate::calibrate), then each log left out in turn: calibrated and trained
/// (`training`) on the others, the left-out log diagnosed. The profile records per left-out
/// log what its windows read ([`crate::FitSummary::held_out`]) and sets the
/// fault-probability threshold ([`MotorProfile::fault_probability`]) [`HOLDOUT_MARGIN`]
/// above the largest fault probability a healthy log reached, so that none of its windows
/// would have read fault.
/// With one log nothing can be left out: the threshold stays unset, and a warning says so.
///
/// Each log is read twice: once to measure it (the calibrations on the others reuse its
/// measurement), once to diagnose it.
pub fn calibrate_with_holdout<S: LogSource>(
    motor: &MotorParams,
    logs: &[S],
    cfg: &CalibrationConfig,
    training: &MotorTraining,
) -> Result<MotorProfile, CalibrateError> {
    cfg.check()?;
    // Each log's share of the recorded interference in the calibrations on the others.
    let keep = cfg.max_interference_samples / logs.len().saturating_sub(1).max(1);
    let meas = measure_logs(logs, cfg, keep)?;
    let mut profile = calibrate_measured(motor, &meas, cfg)?;
    if logs.len() < 2 {
        profile.fit.warnings.push(
            "one healthy log: none can be left out to measure the false-alarm margin; calibrate on two or more".into(),
        );
        return Ok(profile);
    }
    let mut held = Vec::with_capacity(logs.len());
    for (i, log) in logs.iter().enumerate() {
        let others: Vec<LogMeasurement> = meas
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, m)| m.clone())
            .collect();
        let p = calibrate_measured(motor, &others, cfg)?;
        let model = train_for_motor(&p, training)?;
        let hold = |source| CalibrateError::HoldOut { log: i, source };
        let mut d = Diagnoser::new(&model, meas[i].sample_rate_hz).map_err(hold)?;
        let mut refused = None;
        let mut samples = 0usize;
        log.read(&mut |_, [a, b, c]| {
            samples += a.len();
            if refused.is_none() {
                refused = d.push(a, b, c).err();
            }
        })
        .map_err(|source| CalibrateError::Read { log: i, source })?;
        // Read twice (measured, then diagnosed): a file rewritten or still growing in
        // between would give a margin of other data than the fit's.
        if samples != meas[i].samples {
            return Err(CalibrateError::LogChanged {
                log: i,
                measured: meas[i].samples,
                diagnosed: samples,
            });
        }
        if let Some(e) = refused {
            return Err(hold(e));
        }
        let v = d.finish();
        let h = model.healthy_class();
        let decided: Vec<_> = v
            .per_window
            .iter()
            .filter(|w| w.verdict.class().is_some())
            .collect();
        let max_fault_probability = decided
            .iter()
            .filter(|w| w.probabilities.len() == model.class_names().len())
            .map(|w| 1.0 - w.probabilities[h])
            .fold(0.0, f64::max);
        held.push(HeldOut {
            log: i,
            decided: decided.len(),
            fault_windows: v.fault_windows,
            max_fault_probability,
            flagged: v.verdict.is_fault() == Some(true),
        });
    }
    let worst = held
        .iter()
        .map(|h| h.max_fault_probability)
        .fold(0.0, f64::max);
    let threshold = (worst + HOLDOUT_MARGIN).clamp(0.5, MAX_THRESHOLD);
    if worst + HOLDOUT_MARGIN > MAX_THRESHOLD {
        profile.fit.warnings.push(format!(
            "a healthy log left out of calibration reached a fault probability of {worst:.3}: this motor's healthy logs differ from each other more than its twin explains, and false alarms are to be expected"
        ));
    }
    for h in &held {
        if h.flagged {
            profile.fit.warnings.push(format!(
                "log {} left out of calibration was flagged faulty by the model of the others ({} of {} windows): healthy recordings of this motor differ by more than a few logs show; expect false alarms, and calibrate on more healthy logs",
                h.log, h.fault_windows, h.decided
            ));
        }
        if h.decided == 0 {
            profile.fit.warnings.push(format!(
                "log {} left out of calibration got no verdict in any window: it is unlike the other logs",
                h.log
            ));
        }
    }
    profile.fault_probability = Some(threshold);
    profile.fit.held_out = held;
    Ok(profile)
}
