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
//!
//! ## Logs as streams
//!
//! A log is whatever can hand its samples over in order ([`LogSource`]): a log in memory
//! ([`HealthyLog`]), an MCAP file read piece by piece ([`LogFile`], as `motordiag
//! calibrate` reads its logs), or a source of the embedder's. Each is measured window by
//! window, so a calibration holds about one window of each log and the interference its
//! profile keeps, however long the logs; [`calibrate_with_holdout`] reads each log a second
//! time to diagnose it when it is left out.
//!
//! ```
//! use motordiag_calibrate::{calibrate, CalibrationConfig, HealthyLog, LoadSource};
//! use motordiag_twin::{simulate, Load, MotorParams, SimConfig, Supply};
//!
//! // Two healthy logs of the paper's 500 W motor at 1.5 N·m, recorded in amperes.
//! let motor = MotorParams::default();
//! let run = |supply_hz| {
//!     simulate(&SimConfig {
//!         motor: motor.clone(),
//!         supply: Supply { frequency_hz: supply_hz, ..Supply::default() },
//!         load: Load::Constant { torque_nm: 1.5 },
//!         duration_s: 2.0,
//!         sample_rate_hz: 2000.0,
//!         ..SimConfig::default()
//!     })
//! };
//! let (a, b) = (run(50.0)?, run(50.4)?);
//! let logs = [&a, &b].map(|r| HealthyLog { sample_rate_hz: 2000.0, phases: [&r.ia, &r.ib, &r.ic] });
//!
//! // Neither the load nor the scale stated: the currents are taken in amperes, and each
//! // log's load follows from its current on the motor's circuit.
//! let profile = calibrate(&motor, &logs, &CalibrationConfig::default())?;
//! assert_eq!(profile.fit.load_source, LoadSource::FromCurrent);
//! for t in &profile.load_torque_nm {
//!     assert!((t / 1.5 - 1.0).abs() < 0.05, "load {t} N·m");
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod fit;
mod holdout;
mod measure;
mod profile;
mod report;
mod source;
mod train;

pub use fit::{calibrate, CalibrationConfig, HealthyLog, MAINS_UNBALANCE_LIMIT};
pub use holdout::{calibrate_with_holdout, HOLDOUT_MARGIN};
pub use measure::{measure_log, LogMeasurement, HARMONIC_ORDERS};
pub use profile::{
    Baseline, FeatureStats, FitSummary, HeldOut, Interference, InterferenceLog, InterferenceReplay,
    LoadSource, LogFit, MotorProfile, OperatingPoint, ScaleSource,
};
pub use source::{LogFile, LogSource, Sink, SourceError};
pub use train::{fault_signature, healthy_drift_floor, train_for_motor, MotorTraining, DRIFT_TAIL};

/// Why a motor's model cannot be trained from its profile with these settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrainProblem {
    /// The baseline was measured on 1 s windows; the training must use them too.
    #[error("the motor's healthy baseline was measured on 1 s windows; train with --window-s 1 (not {window_s})")]
    WindowNotBaseline {
        /// The window asked for (s).
        window_s: f64,
    },
    /// The profile holds no operating point.
    #[error("the profile holds no operating point")]
    NoOperatingPoint,
    /// No fault of the grid rises above the healthy drift.
    #[error("no fault of the training grid draws a negative sequence above twice this motor's healthy drift ({:.2} % of I+): from its currents no such fault can be told from healthy; calibrate on logs of steadier supply or train larger faults", 100.0 * floor)]
    NoDetectableFault {
        /// The healthy drift floor (fraction of I+).
        floor: f64,
    },
    /// A drift of the training runs outside what it can mean (a relative change in [0, 1)).
    #[error("MotorTraining::{field} must lie in [0, 1) (not {value}): it is a relative change between recordings")]
    BadDrift {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A list of the training grid is empty, or a count is 0: no run of that kind.
    #[error("MotorTraining::{field} is empty (or 0): the training grid needs at least one")]
    EmptyGrid {
        /// The field.
        field: &'static str,
    },
    /// A fault severity outside (0, 100] % of one phase's turns.
    #[error("a fault severity must lie in (0, 100] % of one phase's turns (not {value})")]
    BadSeverity {
        /// The severity (%).
        value: f64,
    },
    /// A fault resistance that is not a finite multiple above 0 of the stator resistance.
    #[error("a fault resistance must be a finite multiple above 0 of the stator resistance (not {value})")]
    BadResistance {
        /// The multiple.
        value: f64,
    },
    /// A training run shorter than one analysis window.
    #[error("a training run of {duration_s} s holds no {window_s} s window")]
    RunShorterThanWindow {
        /// The run (s).
        duration_s: f64,
        /// The window (s).
        window_s: f64,
    },
    /// The fault time a log is flagged at is not a finite time of at least 0.
    #[error(
        "the fault time a log is flagged at must be finite and at least 0 s (not {min_fault_s})"
    )]
    BadFaultTime {
        /// The time (s).
        min_fault_s: f64,
    },
    /// The supply frequencies searched are not 0 < lo < hi.
    #[error("the supply range searched needs 0 < lo < hi (not {lo_hz}:{hi_hz} Hz)")]
    BadSupplyRange {
        /// Its low end (Hz).
        lo_hz: f64,
        /// Its high end (Hz).
        hi_hz: f64,
    },
    /// The hop is outside (0, window].
    #[error("the hop between windows must lie in (0, {window_s}] s (not {hop_s})")]
    BadHop {
        /// The hop asked for (s).
        hop_s: f64,
        /// The window (s).
        window_s: f64,
    },
    /// The profile's baseline lacks a feature the model needs.
    #[error("the profile's healthy baseline has no feature {feature:?}; calibrate again")]
    BaselineMissing {
        /// The feature.
        feature: String,
    },
}

/// Whole analysis windows a healthy log must hold for calibration.
pub const MIN_WINDOWS_PER_LOG: usize = 2;

/// Everything that can go wrong in a calibration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrateError {
    /// No log was given.
    #[error("calibration needs at least one healthy log")]
    NoLogs,
    /// The logs are sampled at different rates.
    #[error("log {log} is sampled at {rate_hz} Hz, log 0 at {first_hz} Hz: calibrate logs of one sample rate together")]
    MixedSampleRates {
        /// Index of the log.
        log: usize,
        /// Its rate (Hz).
        rate_hz: f64,
        /// Log 0's rate (Hz).
        first_hz: f64,
    },
    /// A log's source handed pieces at another rate than its first, or returned another
    /// rate than its pieces'.
    #[error("log {log} changes its sample rate from {first_hz} Hz to {rate_hz} Hz: a log is calibrated at one rate")]
    RateChanges {
        /// Index of the log.
        log: usize,
        /// The other rate (Hz).
        rate_hz: f64,
        /// Its first piece's rate (Hz).
        first_hz: f64,
    },
    /// A log read twice (measured, then diagnosed as the held-out log) held other samples
    /// the second time: it changed in between.
    #[error("log {log} held {measured} samples when measured and {diagnosed} when read again to diagnose it: it changed while being calibrated")]
    LogChanged {
        /// Index of the log.
        log: usize,
        /// Samples per phase when measured.
        measured: usize,
        /// Samples per phase when read again.
        diagnosed: usize,
    },
    /// A feature of the healthy windows is not a finite number: not a running motor's phases.
    #[error("the healthy windows' {feature} is not a finite number: these logs are not three phases of a running motor (three identical or dead phases?)")]
    NotAMotor {
        /// The feature.
        feature: String,
    },
    /// A log's channels are not a motor's currents as wired (a reversed, dead or swapped
    /// sensor).
    #[error("log {log}: check the wiring: {issue}")]
    Wiring {
        /// Index of the log.
        log: usize,
        /// What its channels show.
        issue: motordiag_diagnose::channels::ChannelIssue,
    },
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
    /// A log could not be read (the [`LogSource`]'s own error).
    #[error("reading log {log}")]
    Read {
        /// Index of the log.
        log: usize,
        /// What the reader found.
        #[source]
        source: SourceError,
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
    /// The measured current is below what this motor draws unloaded.
    #[error("the measured current {current_a:.3} A (peak) is below what this motor draws unloaded even with 20 times its magnetising inductance; check the sensor scale (--current-scale) or state the load")]
    BelowNoLoad {
        /// The measured current (A, peak).
        current_a: f64,
    },
    /// At the stated scale a log draws more than the motor does at pull-out.
    #[error("log {log} draws {current_a:.3} A (peak) at the stated scale, more than this motor draws at pull-out ({pull_out_a:.3} A) on a {supply_hz:.2} Hz V/f supply; check the scale, the nameplate and the connection")]
    AbovePullOut {
        /// Index of the log.
        log: usize,
        /// Its current (A, peak).
        current_a: f64,
        /// The motor's current at pull-out (A, peak).
        pull_out_a: f64,
        /// The log's supply (Hz).
        supply_hz: f64,
    },
    /// At the stated scale a log's current means a load beyond the motor's rating.
    #[error("log {log} draws {current_a:.3} A (peak) at the stated scale: a load of {load_nm:.2} N·m, more than 1.25 times the rated {rated_nm:.2} N·m; check the scale, the nameplate and the connection")]
    AboveRating {
        /// Index of the log.
        log: usize,
        /// Its current (A, peak).
        current_a: f64,
        /// The load it means (N·m).
        load_nm: f64,
        /// The rated torque (N·m).
        rated_nm: f64,
    },
    /// The sensor gains' least-squares step is not finite (a singular system).
    #[error("the least-squares step of the sensor gains is not finite (a singular system)")]
    GainStep,
    /// A profile file does not parse.
    #[error("not a motor profile (the TOML that `motordiag calibrate` writes)")]
    Parse(#[source] toml::de::Error),
    /// The training settings or the profile cannot train a model.
    #[error("training the motor's model: {0}")]
    Train(TrainProblem),
    /// The training windows do not form a dataset.
    #[error("training the motor's model: the training windows")]
    Dataset(#[source] motordiag_classify::ClassifyError),
    /// The classifier could not be fitted.
    #[error("training the motor's model: fitting the classifier")]
    Fit(#[source] motordiag_classify::ClassifyError),
    /// The trained classifier and its metadata do not make a model.
    #[error("training the motor's model: assembling the model")]
    Model(#[source] motordiag_diagnose::DiagnoseError),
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
