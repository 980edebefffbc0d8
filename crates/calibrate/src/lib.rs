//! # motordiag-calibrate: a twin of *this* motor from its healthy logs
//!
//! A nameplate gives a generic motor of that size ([`motordiag_twin::MotorParams::from_nameplate`]);
//! a real healthy motor differs from it in ways its currents show: the load it runs at, its
//! magnetising current, sensor gains and offsets that differ by a few per cent, an inherent
//! stator asymmetry (together these give a healthy motor a negative-sequence current of
//! 2–4 % of the positive sequence), supply harmonics and noise. [`calibrate`] fits what the
//! healthy currents can tell and returns a [`MotorProfile`]: the fitted twin and its healthy
//! baseline (the distribution of the physics features on its own healthy windows).
//!
//! ## Method (`docs/design.md` §10)
//!
//! Each log is cut into 1 s windows; per window the supply frequency f̂, each phase's
//! fundamental phasor, offsets, the harmonics at h·f̂ and the physics features are measured
//! (`motordiag-features`); phasors are referred to phase a's angle and averaged over a log.
//!
//! 1. **Sensor gains from the zero sequence.** The line currents of a three-wire motor sum
//!    to zero, so the zero sequence of the measured phasors is the sensors' gain mismatch.
//!    Levenberg–Marquardt (each step a QR least-squares solve on `faer`) on a parametrisation
//!    that cannot leave its bounds fits the gains once over all logs and once per log, under
//!    a prior.
//! 2. **Scale and load.** The current level is the scale times the circuit's current at the
//!    load: one is stated ([`CalibrationConfig::load_torque_nm`],
//!    [`CalibrationConfig::current_scale`]) or, with neither, the recording is taken in
//!    amperes unless that would load the motor beyond 1.25 times its rating; then the scale
//!    is fitted with the motor held unloaded, and a warning says so. A current below the
//!    nameplate's no-load current refits the magnetising inductance.
//! 3. **Equivalent unbalance per log.** At one load point winding asymmetry and supply
//!    unbalance draw the same I−: each log's I−/I+ becomes an equivalent terminal unbalance
//!    V−/V+ on the circuit at its slip (bounded), its mean the motor's own.
//! 4. **Harmonics** through one twin run with a known 1 % of each order; **offsets**.
//! 5. **What the twin cannot make.** Each log's residual after its fundamental (harmonics,
//!    slot and eccentricity lines, aliasing, noise) is kept with the fundamental's track, for
//!    [`train_for_motor`] to add to the twin's runs in its recorded phase.
//! 6. **Baseline and report**: the physics features of the healthy windows (spread between
//!    windows and between logs) and the fit report ([`FitSummary`], [`MotorProfile::report`]);
//!    with two or more logs, [`calibrate_with_holdout`] leaves each out in turn and sets the
//!    fault threshold above what those healthy logs reached.
//!
//! What currents alone cannot tell is held and said so: without voltages the supply voltage
//! is the nameplate's V/f; the load and the scale are not both identifiable; winding
//! asymmetry and supply unbalance are one term.

mod fit;
mod holdout;
mod measure;
mod profile;
mod report;
mod train;

pub use fit::{calibrate, CalibrationConfig, HealthyLog, MAINS_UNBALANCE_LIMIT};
pub use holdout::{calibrate_with_holdout, HOLDOUT_MARGIN};
pub use measure::{measure_log, LogMeasurement, HARMONIC_ORDERS};
pub use profile::{
    Baseline, FeatureStats, FitSummary, HeldOut, Interference, InterferenceLog, LoadSource, LogFit,
    MotorProfile, OperatingPoint, ScaleSource,
};
pub use train::{fault_signature, healthy_drift_floor, train_for_motor, MotorTraining, DRIFT_TAIL};

/// Whole analysis windows a healthy log must hold for calibration.
pub const MIN_WINDOWS_PER_LOG: usize = 2;

/// Everything that can go wrong in a calibration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// No log was given, or a log holds no whole window.
    #[error("{0}")]
    NotEnoughData(String),
    /// Two logs hold the same recording: it would count twice.
    #[error("logs {first} and {second} are the same recording: give each healthy recording once")]
    DuplicateLogs {
        /// Index of the first.
        first: usize,
        /// Index of the second.
        second: usize,
    },
    /// A log holds fewer than two whole windows: no spread between windows to measure.
    #[error("log {log} holds {windows} whole {window_s} s window(s); a healthy log needs at least {MIN_WINDOWS_PER_LOG} (record at least {} s) to measure how its windows spread", MIN_WINDOWS_PER_LOG as f64 * window_s)]
    LogTooShort {
        /// Index of the log.
        log: usize,
        /// Whole windows it holds.
        windows: usize,
        /// The window (s).
        window_s: f64,
    },
    /// A setting is out of its range.
    #[error("calibration setting {field} {reason}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A log left out of the calibration could not be diagnosed.
    #[error("diagnosing the held-out log {log}")]
    HoldOut {
        /// Index of the log.
        log: usize,
        /// What the diagnosis found.
        #[source]
        source: motordiag_diagnose::DiagnoseError,
    },
    /// A log's windows could not be measured.
    #[error("measuring log {log}")]
    Features {
        /// Index of the log.
        log: usize,
        /// What the feature extraction found.
        #[source]
        source: motordiag_features::FeatureError,
    },
    /// The twin's own response could not be measured (during the fit or a training run).
    #[error("measuring the motor twin's response")]
    TwinResponse(#[source] motordiag_features::FeatureError),
    /// The twin refused a parameter set or failed a run (in the fit or in training).
    #[error("running the motor's twin")]
    Twin(#[source] motordiag_twin::TwinError),
    /// The measured current cannot be reached by this motor on this supply.
    #[error("{0}")]
    Unreachable(String),
    /// The least-squares step failed (a singular or non-finite system).
    #[error("the least-squares step failed: {0}")]
    Solve(String),
    /// A profile file does not parse.
    #[error("not a motor profile (the TOML that `motordiag calibrate` writes)")]
    Parse(#[source] toml::de::Error),
    /// Training the motor's model failed.
    #[error("training the motor's model: {0}")]
    Train(String),
    /// A profile's field is out of its range (a hand edit).
    #[error("the motor profile's {field} {reason}")]
    BadProfile {
        /// The field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A profile does not serialise.
    #[error("writing the motor profile")]
    Write(#[source] toml::ser::Error),
}
