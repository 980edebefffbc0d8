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
//! ## Method
//!
//! Each log is cut into windows; per window the supply frequency f̂ and each phase's
//! fundamental phasor are estimated (`motordiag-features`), and each phase's harmonics at
//! h·f̂ (h = 5, 7, 11, 13) fitted coherently. Phasors are referred to phase a's angle, so that
//! the time origin drops out, and averaged over the windows of a log.
//!
//! 1. **Load point and magnetising current.** On the equivalent circuit at f̂ and the V/f
//!    voltage, the slip whose stator current equals the measured positive-sequence current
//!    gives the load torque. A current below the circuit's no-load current means the
//!    nameplate's magnetising inductance is too small: it is refitted so that the no-load
//!    current matches, the motor then taken as unloaded.
//! 2. **Sensors and asymmetry.** The per-phase phasors y (5 numbers per log: |P_a| and the
//!    real and imaginary parts of P_b, P_c after rotating P_a onto the real axis) are fitted
//!    by a regularised Gauss–Newton least squares on θ = (load torque per log; sensor gains
//!    of b and c with the mean gain 1; stator resistance and leakage mismatch of b and c with
//!    zero mean), the model being the twin itself (a short steady-state simulation per
//!    evaluation; finite-difference Jacobian), each step the QR least-squares solution
//!    (`faer`) of `[J; √λ D] δ = [y − f(θ); −√λ D (θ − θ₀)]`. From one load point, sensor
//!    gains and winding asymmetry are not separable (both move the per-phase phasors; only
//!    the asymmetry's effect changes with the slip): the small ridge λ picks the smallest
//!    mismatch that reproduces the currents, and logs at several loads separate them.
//! 3. **Harmonics.** The twin's harmonics are supply-voltage harmonics; the machine is linear
//!    at constant speed, so a simulation with a known 1 % harmonic of each order gives the
//!    harmonic admittance, and the measured harmonic current (its phase taken relative to h
//!    times the fundamental's, which is free of the time origin) divided by it the voltage
//!    harmonic's fraction and phase.
//! 4. **Noise and offsets.** The residual RMS left after the fundamental and the harmonics
//!    is the sensor noise; the fitted offsets are the sensor offsets.
//!
//! What currents alone cannot tell is said so: without voltages the supply voltage is taken
//! as the nameplate's V/f; the load and the magnetising inductance are not both identifiable
//! from one loaded point (the inductance is kept from the nameplate unless the motor runs
//! unloaded).

mod fit;
mod holdout;
mod measure;
mod profile;
mod report;
mod train;

pub use fit::{calibrate, CalibrationConfig, HealthyLog};
pub use holdout::{calibrate_with_holdout, HOLDOUT_MARGIN};
pub use measure::{measure_log, LogMeasurement, HARMONIC_ORDERS};
pub use profile::{
    Baseline, FeatureStats, FitSummary, HeldOut, Interference, InterferenceLog, LoadSource, LogFit,
    MotorProfile, OperatingPoint, ScaleSource,
};
pub use train::{fault_signature, healthy_drift_floor, train_for_motor, MotorTraining};

/// Everything that can go wrong in a calibration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// No log was given, or a log holds no whole window.
    #[error("{0}")]
    NotEnoughData(String),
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
    /// The twin's own response could not be measured during the fit.
    #[error("measuring the twin's response during the fit")]
    TwinResponse(#[source] motordiag_features::FeatureError),
    /// The twin refused a parameter set (a fit step left the physical range).
    #[error("running the twin during the fit")]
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
