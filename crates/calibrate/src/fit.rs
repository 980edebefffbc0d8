//! The fit (method in the crate docs and `docs/design.md` §10): sensor gains from the zero
//! sequence, the current scale and each log's load, the equivalent supply unbalance per log
//! on the equivalent circuit, harmonics through one twin run, the recorded interference, the
//! healthy baseline and the fit report.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use motordiag_features::FeatureSet;
use motordiag_twin::{
    equivalent_circuit, negative_sequence_admittance, operating_point, simulate, Harmonic, Load,
    Motor, MotorParams, SensorModel, SimConfig, StatorAsymmetry, Supply,
};
use num_complex::Complex64;

use crate::measure::{measure_log, wrap, LogMeasurement, Measurer};
use crate::profile::{
    Baseline, FeatureStats, FitSummary, Interference, InterferenceLog, LoadSource, LogFit,
    MotorProfile, ScaleSource,
};
use crate::source::LogSource;
use crate::CalibrateError;

/// The voltage unbalance |V₋|/|V₊| a public supply keeps to (EN 50160: 2 % for 95 % of a
/// week's 10-minute means): a healthy log that needs more as its equivalent unbalance gets a
/// warning that the motor may not be healthy (`docs/design.md` §10.2).
pub const MAINS_UNBALANCE_LIMIT: f64 = 0.02;

/// Settings of [`calibrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationConfig {
    /// Supply frequencies searched (Hz).
    pub supply_range_hz: (f64, f64),
    /// Iterations of the sensor-gain fit at most.
    pub max_iterations: usize,
    /// Largest relative sensor gain: the gains of phases b and c lie within `1/g..g` of
    /// phase a's by construction of the fit's parametrisation.
    pub max_gain_ratio: f64,
    /// Prior standard deviation of a sensor's gain (relative): what holds the gains where
    /// the zero sequence cannot tell them.
    pub gain_prior: f64,
    /// Largest equivalent supply unbalance |V−/V+| (fraction), by construction.
    pub max_unbalance: f64,
    /// The load torque the logs were recorded at (N·m; 0 = unloaded), when known. The
    /// current scale is then fitted.
    pub load_torque_nm: Option<f64>,
    /// Recording units per ampere, when known. Without it (and without a load) the
    /// recording is taken in amperes as long as that fits the motor within its rating.
    pub current_scale: Option<f64>,
    /// Simulated time of the harmonic probe after settling (s).
    pub sim_duration_s: f64,
    /// Most samples per phase of recorded interference kept in the profile (over all logs;
    /// 0 keeps none, and training then uses the twin's supply harmonics).
    pub max_interference_samples: usize,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        CalibrationConfig {
            supply_range_hz: (5.0, 120.0),
            max_iterations: 30,
            max_gain_ratio: 1.6,
            gain_prior: 0.1,
            max_unbalance: 0.08,
            load_torque_nm: None,
            current_scale: None,
            sim_duration_s: 1.0,
            max_interference_samples: 60_000,
        }
    }
}

impl CalibrationConfig {
    /// Checks every setting ([`calibrate`] does so first); one error naming the field.
    pub fn check(&self) -> Result<(), CalibrateError> {
        let bad = |field: &'static str, reason: String| CalibrateError::Config { field, reason };
        let (lo, hi) = self.supply_range_hz;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(bad(
                "supply_range_hz",
                format!("needs 0 < lo < hi (given {lo}:{hi})"),
            ));
        }
        if self.max_iterations == 0 {
            return Err(bad(
                "max_iterations",
                "must be at least 1 (given 0)".to_string(),
            ));
        }
        if !(self.max_gain_ratio.is_finite() && self.max_gain_ratio > 1.0) {
            return Err(bad(
                "max_gain_ratio",
                format!("must be above 1 (given {})", self.max_gain_ratio),
            ));
        }
        if !(self.gain_prior.is_finite() && self.gain_prior > 0.0) {
            return Err(bad(
                "gain_prior",
                format!("must be above 0 (given {})", self.gain_prior),
            ));
        }
        if !(self.max_unbalance > 0.0 && self.max_unbalance < 1.0) {
            return Err(bad(
                "max_unbalance",
                format!("must lie in (0, 1) (given {})", self.max_unbalance),
            ));
        }
        if let Some(t) = self.load_torque_nm {
            if !(t.is_finite() && t >= 0.0) {
                return Err(bad(
                    "load_torque_nm",
                    format!("must be finite and at least 0 (given {t})"),
                ));
            }
        }
        if let Some(s) = self.current_scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(bad(
                    "current_scale",
                    format!("must be finite and above 0 (given {s})"),
                ));
            }
        }
        if !(self.sim_duration_s.is_finite() && self.sim_duration_s > 0.0) {
            return Err(bad(
                "sim_duration_s",
                format!("must be above 0 (given {})", self.sim_duration_s),
            ));
        }
        Ok(())
    }
}

/// One healthy log handed to [`calibrate`]: its sample rate and three phase currents.
#[derive(Debug, Clone, Copy)]
pub struct HealthyLog<'a> {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Phase currents a, b, c (recording units), equal lengths.
    pub phases: [&'a [f64]; 3],
}

const ALPHA: Complex64 = Complex64 {
    re: -0.5,
    im: 0.866_025_403_784_438_6,
};

fn cx(p: [f64; 2]) -> Complex64 {
    Complex64::new(p[0], p[1])
}

/// Zero, positive and negative sequence of three phasors: (a + b + c)/3,
/// (a + α b + α² c)/3, (a + α² b + α c)/3.
fn sequences(p: [Complex64; 3]) -> [Complex64; 3] {
    let a2 = ALPHA * ALPHA;
    let third = 1.0 / 3.0;
    [
        (p[0] + p[1] + p[2]).scale(third),
        (p[0] + ALPHA * p[1] + a2 * p[2]).scale(third),
        (p[0] + a2 * p[1] + ALPHA * p[2]).scale(third),
    ]
}

/// Per-phase gains (mean 1) of the parameters θ (b and c relative to a, bounded by
/// `ln max_ratio` through tanh: no step can leave the bounds).
fn gains_of(theta: &[f64], max_ratio: f64) -> [f64; 3] {
    let l = max_ratio.ln();
    let r = [
        1.0,
        (l * theta[0].tanh()).exp(),
        (l * theta[1].tanh()).exp(),
    ];
    let mean = r.iter().sum::<f64>() / 3.0;
    r.map(|g| g / mean)
}

/// The zero sequence of each log's gain-corrected phasors relative to its positive
/// sequence (re, im per log), then the prior rows.
fn gain_residuals(meas: &[LogMeasurement], theta: &[f64], cfg: &CalibrationConfig) -> Vec<f64> {
    let g = gains_of(theta, cfg.max_gain_ratio);
    let mut r = Vec::with_capacity(2 * meas.len() + 2);
    // The zero sequence of a window is known to about 0.5 % of I+ (interference, drift).
    let sigma_zero = 0.005;
    for m in meas {
        let q: [Complex64; 3] = std::array::from_fn(|k| cx(m.phasors[k]).scale(1.0 / g[k]));
        let [z, p, _] = sequences(q);
        let rel = z / p;
        r.push(rel.re / sigma_zero);
        r.push(rel.im / sigma_zero);
    }
    for gk in &g[1..] {
        r.push((gk / g[0]).ln() / cfg.gain_prior);
    }
    r
}

/// Levenberg–Marquardt on the two gain parameters (each step a QR least-squares solve,
/// `faer`); returns the parameters and the iterations.
fn fit_gains(
    meas: &[LogMeasurement],
    cfg: &CalibrationConfig,
) -> Result<(Vec<f64>, usize), CalibrateError> {
    let cost = |t: &[f64]| {
        gain_residuals(meas, t, cfg)
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
    };
    let mut theta = vec![0.0; 2];
    let mut c = cost(&theta);
    let mut mu: f64 = 1e-3;
    let mut iterations = 0;
    for _ in 0..cfg.max_iterations {
        iterations += 1;
        let r0 = gain_residuals(meas, &theta, cfg);
        let rows = r0.len() + 2;
        let mut a = Mat::<f64>::zeros(rows, 2);
        let mut b = Mat::<f64>::zeros(rows, 1);
        for k in 0..2 {
            let h = 1e-6;
            let mut t = theta.clone();
            t[k] += h;
            for (i, (p, q)) in gain_residuals(meas, &t, cfg).iter().zip(&r0).enumerate() {
                a[(i, k)] = (p - q) / h;
            }
        }
        for (i, v) in r0.iter().enumerate() {
            b[(i, 0)] = -v;
        }
        let mut improved = false;
        for _ in 0..12 {
            let mut am = a.clone();
            for k in 0..2 {
                am[(r0.len() + k, k)] = mu.sqrt();
            }
            let delta = am.qr().solve_lstsq(&b);
            let step = [delta[(0, 0)], delta[(1, 0)]];
            if step.iter().any(|d| !d.is_finite()) {
                return Err(CalibrateError::GainStep);
            }
            let trial: Vec<f64> = theta.iter().zip(step).map(|(t, d)| t + d).collect();
            let ct = cost(&trial);
            if ct <= c {
                let small = step.iter().all(|d| d.abs() < 1e-10);
                theta = trial;
                c = ct;
                mu = (mu * 0.3).max(1e-12);
                improved = !small;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    Ok((theta, iterations))
}

/// The phase voltage (peak) of the V/f supply at `f`.
fn vf_voltage(motor: &MotorParams, f: f64) -> f64 {
    motor.rated_voltage_peak_v * f / motor.rated_frequency_hz
}

/// The load torque at which the equivalent circuit draws the positive-sequence current
/// `current` (A, peak): `Ok(None)` below the no-load current, `Err(current at pull-out)`
/// above what the motor draws on the stable side of pull-out.
fn load_for_current(
    m: &Motor,
    motor: &MotorParams,
    f: f64,
    current: f64,
) -> Result<Option<f64>, f64> {
    let v = vf_voltage(motor, f);
    let at = |s: f64| equivalent_circuit(m, v, f, s);
    if current < at(1e-7).stator_current.norm() {
        return Ok(None);
    }
    // |I_s| grows with the slip up to and beyond pull-out; search the stable side.
    let mut hi = 1e-4;
    let mut best_torque = at(hi).torque_nm;
    while hi < 0.9 {
        let next = hi * 1.25;
        let t = at(next).torque_nm;
        if t < best_torque {
            break; // past pull-out
        }
        best_torque = t;
        hi = next;
        if at(hi).stator_current.norm() >= current {
            break;
        }
    }
    if at(hi).stator_current.norm() < current {
        return Err(at(hi).stator_current.norm());
    }
    let mut lo = 1e-7;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if at(mid).stator_current.norm() < current {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(at(0.5 * (lo + hi)).torque_nm))
}

/// The magnetising inductance at which the unloaded motor draws `current` (peak).
fn magnetizing_for_current(
    motor: &MotorParams,
    f: f64,
    current: f64,
) -> Result<f64, CalibrateError> {
    let draw = |lm: f64| -> Result<f64, CalibrateError> {
        let mut p = motor.clone();
        p.magnetizing_h = lm;
        let m = p.check().map_err(CalibrateError::Twin)?;
        Ok(equivalent_circuit(&m, vf_voltage(motor, f), f, 1e-7)
            .stator_current
            .norm())
    };
    // The no-load current falls as Lm grows.
    let (mut lo, mut hi) = (motor.magnetizing_h, motor.magnetizing_h * 20.0);
    if draw(hi)? > current {
        return Err(CalibrateError::BelowNoLoad { current_a: current });
    }
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if draw(mid)? > current {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo * hi).sqrt())
}

/// The circuit at load `torque` and frequency `f`: slip, positive-sequence admittance
/// I+/V+ and negative-sequence admittance I−/V−.
fn circuit_at(
    m: &Motor,
    motor: &MotorParams,
    f: f64,
    torque: f64,
) -> Result<(f64, Complex64, Complex64), CalibrateError> {
    let v = vf_voltage(motor, f);
    let pt = operating_point(m, v, f, &Load::Constant { torque_nm: torque })
        .map_err(CalibrateError::Twin)?;
    let y_pos = pt.stator_current.scale(1.0 / v);
    let y_neg = negative_sequence_admittance(m, f, pt.slip);
    Ok((pt.slip, y_pos, y_neg))
}

/// The current scale (recording units per ampere) at which the logs' positive-sequence
/// levels `level` are what the circuit draws at load `torque`: the mean over the logs.
fn fitted_scale(
    m: &Motor,
    motor: &MotorParams,
    meas: &[LogMeasurement],
    level: &[f64],
    torque: f64,
) -> Result<f64, CalibrateError> {
    let mut sum = 0.0;
    for (x, l) in meas.iter().zip(level) {
        let (_, y_pos, _) = circuit_at(m, motor, x.supply_hz, torque)?;
        sum += l / (y_pos.norm() * vf_voltage(motor, x.supply_hz));
    }
    Ok(sum / meas.len() as f64)
}

/// Calibrates `motor` (e.g. from its nameplate) to its healthy logs, all at one sample rate.
/// See the crate docs for the method. What the logs cannot tell is held (and said so in
/// [`FitSummary`]); the fit itself cannot leave the physical bounds of its parameters.
///
/// Each log is read once, window by window ([`LogSource`]): logs in memory
/// ([`HealthyLog`]) or files read piece by piece ([`crate::LogFile`]), never more of one
/// held than a window and the interference its profile keeps (a file that declares no
/// sample rate is read whole, to measure its rate first). A held-out calibration
/// ([`crate::calibrate_with_holdout`]) reads each log a second time, to diagnose it, and
/// refuses one that changed in between ([`CalibrateError::LogChanged`]).
///
/// ```
/// use motordiag_calibrate::{calibrate, CalibrationConfig, HealthyLog};
/// use motordiag_twin::{simulate, Load, MotorParams, SensorModel, SimConfig, Supply};
///
/// // A "real" motor: the paper's 500 W twin on 50 Hz at 2 N·m, read through sensors of
/// // 0.5 recording units per ampere with a 3 % gain mismatch.
/// let motor = MotorParams::default();
/// let run = simulate(&SimConfig {
///     motor: motor.clone(),
///     supply: Supply { frequency_hz: 50.0, ..Supply::default() },
///     load: Load::Constant { torque_nm: 2.0 },
///     sensor: SensorModel { gain: [0.5, 0.515, 0.5], ..SensorModel::default() },
///     duration_s: 3.0,
///     sample_rate_hz: 2000.0,
///     ..SimConfig::default()
/// })?;
/// let log = HealthyLog { sample_rate_hz: 2000.0, phases: [&run.ia, &run.ib, &run.ic] };
///
/// // The load is stated, so the scale is fitted: within 2 % of the one recorded.
/// let cfg = CalibrationConfig { load_torque_nm: Some(2.0), ..CalibrationConfig::default() };
/// let profile = calibrate(&motor, &[log], &cfg)?;
/// let scale = profile.fit.current_scale;
/// assert!((scale / 0.505 - 1.0).abs() < 0.02, "fitted scale {scale}");
/// // Phase b's sensor reads 3 % high: the zero sequence tells it.
/// let [a, b, c] = profile.sensor.gain;
/// assert!(b / a > 1.02 && b / c > 1.02, "gains {:?}", profile.sensor.gain);
/// assert_eq!(profile.baseline.windows, 3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn calibrate<S: LogSource>(
    motor: &MotorParams,
    logs: &[S],
    cfg: &CalibrationConfig,
) -> Result<MotorProfile, CalibrateError> {
    cfg.check()?;
    // Each log's share of the recorded interference (record_interference).
    let keep = cfg.max_interference_samples / logs.len().max(1);
    let meas = measure_logs(logs, cfg, keep)?;
    calibrate_measured(motor, &meas, cfg)
}

/// Step 0, the measurement: each log read once and measured window by window, keeping the
/// first `keep` samples per phase of its residual; refuses no log, logs of several sample
/// rates (before any log's own errors, the first of which follows), a log that cannot be
/// read.
pub(crate) fn measure_logs<S: LogSource>(
    logs: &[S],
    cfg: &CalibrationConfig,
    keep: usize,
) -> Result<Vec<LogMeasurement>, CalibrateError> {
    if logs.is_empty() {
        return Err(CalibrateError::NoLogs);
    }
    let mut read = Vec::with_capacity(logs.len());
    for (i, log) in logs.iter().enumerate() {
        let mut m = Measurer::new(cfg.supply_range_hz, i, keep);
        let fs = log
            .read(&mut |fs, phases| m.push(fs, phases))
            .map_err(|source| CalibrateError::Read { log: i, source })?;
        read.push((fs, m));
    }
    let fs = read[0].0;
    if let Some((i, (rate, _))) = read.iter().enumerate().find(|(_, (r, _))| *r != fs) {
        return Err(CalibrateError::MixedSampleRates {
            log: i,
            rate_hz: *rate,
            first_hz: fs,
        });
    }
    read.into_iter().map(|(fs, m)| m.finish(fs)).collect()
}

/// [`calibrate`] on measured logs (all at one sample rate, each holding at least its share
/// of the recorded interference): the steps of the crate docs in turn.
pub(crate) fn calibrate_measured(
    motor: &MotorParams,
    meas: &[LogMeasurement],
    cfg: &CalibrationConfig,
) -> Result<MotorProfile, CalibrateError> {
    let mut warnings = check_logs(meas)?;
    let fs = meas[0].sample_rate_hz;
    let n_logs = meas.len();
    let sensors = fit_sensors(meas, cfg)?;
    let level: Vec<f64> = sensors.seqs.iter().map(|s| s[1].norm()).collect();
    let scale = fit_scale_and_load(motor, meas, &level, cfg, &mut warnings)?;
    let motor = scale.motor.clone();
    let m = motor.check().map_err(CalibrateError::Twin)?;
    let unb = fit_unbalance(&m, meas, &sensors, &level, &scale, cfg, &mut warnings)?;
    let sensor_gain = sensors.gains.map(|g| g * scale.scale);

    // 4. Harmonics: the twin's harmonic currents for a known 1 % of each order.
    let f_mean = meas.iter().map(|x| x.supply_hz).sum::<f64>() / n_logs as f64;
    let t_mean = scale.loads.iter().sum::<f64>() / n_logs as f64;
    let harmonics = fit_harmonics(&motor, meas, fs, f_mean, t_mean, sensor_gain, cfg)?;

    // 5. Offsets and what the twin cannot make.
    let amp = level.iter().sum::<f64>() / n_logs as f64;
    let (offsets, interference, interference_rel) = offsets_and_interference(meas, amp, cfg);

    // 6. Baseline and report.
    let baseline = baseline_of(meas);
    if let Some(b) = baseline
        .features
        .iter()
        .find(|b| !(b.mean.is_finite() && b.std.is_finite()))
    {
        return Err(CalibrateError::NotAMotor {
            feature: b.name.clone(),
        });
    }
    let max_window_residual_rel = unb
        .logs_fit
        .iter()
        .map(|l| l.max_window_residual_rel)
        .fold(0.0, f64::max);
    let max_window_zero_rel = meas
        .iter()
        .flat_map(|x| x.window_zero_sequence_rel.iter().copied())
        .fold(0.0, f64::max);
    let measured_neg = unb
        .logs_fit
        .iter()
        .map(|l| l.negative_sequence)
        .sum::<f64>()
        / n_logs as f64;
    let fitted_neg = unb.predicted_neg.iter().sum::<f64>() / n_logs as f64;
    Ok(MotorProfile {
        motor,
        supply_hz: f_mean,
        sample_rate_hz: fs,
        load_torque_nm: scale.loads,
        supply_hz_per_log: meas.iter().map(|x| x.supply_hz).collect(),
        unbalance_per_log: unb.unbalance,
        sensor: SensorModel {
            // The recorded interference carries the sensors' noise.
            noise_std_a: 0.0,
            gain: sensor_gain,
            offset_a: offsets,
            ..SensorModel::default()
        },
        harmonics,
        baseline,
        fit: FitSummary {
            iterations: sensors.iterations,
            residual_rel: unb.misfit2.sqrt() / amp,
            measured_negative_sequence: measured_neg,
            fitted_negative_sequence: fitted_neg,
            magnetizing_refitted: scale.refitted,
            current_scale: scale.scale,
            scale_source: scale.scale_source,
            load_source: scale.load_source,
            common_unbalance: [unb.common.norm(), unb.common.arg()],
            unbalance_spread: unb.unbalance_spread,
            negative_sequence_spread: unb.negative_sequence_spread,
            max_window_residual_rel,
            interference_rel,
            logs: unb.logs_fit,
            held_out: Vec::new(),
            warnings,
        },
        // "Well beyond" the healthy windows: half again as much and five points of the mean
        // fundamental more (docs/design.md §10.4).
        max_residual_rel: Some(1.5 * max_window_residual_rel + 0.05),
        // The same margin on the sensors' zero sequence: beyond it a sensor was moved,
        // reversed or lost (docs/design.md §11).
        max_zero_sequence_rel: Some(1.5 * max_window_zero_rel + 0.05),
        fault_probability: None,
        interference,
    })
}

/// Step 5: the sensors' offsets (the logs' mean), the recorded interference and its RMS
/// relative to the mean fundamental `amp` (peak).
fn offsets_and_interference(
    meas: &[LogMeasurement],
    amp: f64,
    cfg: &CalibrationConfig,
) -> ([f64; 3], Interference, f64) {
    let n_logs = meas.len();
    let mut offsets = [0.0; 3];
    for x in meas {
        for (o, v) in offsets.iter_mut().zip(x.offsets_a) {
            *o += v / n_logs as f64;
        }
    }
    let interference =
        record_interference(meas, meas[0].sample_rate_hz, cfg.max_interference_samples);
    let (mut s, mut n) = (0.0, 0usize);
    for x in meas {
        for sum_sq in x.residual_sum_sq {
            s += sum_sq;
            n += x.residual_len;
        }
    }
    let rel = (s / n.max(1) as f64).sqrt() * std::f64::consts::SQRT_2 / amp;
    (offsets, interference, rel)
}

/// Before the fit, what makes measured logs one healthy motor's (`docs/design.md` §10.2):
/// refuses a log of too few windows and a recording given twice; warns of logs at supply
/// frequencies far apart (the warnings begun).
fn check_logs(meas: &[LogMeasurement]) -> Result<Vec<String>, CalibrateError> {
    if let Some((log, m)) = meas
        .iter()
        .enumerate()
        .find(|(_, m)| m.windows < crate::MIN_WINDOWS_PER_LOG)
    {
        return Err(CalibrateError::LogTooShort {
            log,
            windows: m.windows,
            window_s: m.window_s,
        });
    }
    let n_logs = meas.len();
    let mut warnings = Vec::new();
    for i in 0..n_logs {
        for j in i + 1..n_logs {
            if meas[i].phasors == meas[j].phasors && meas[i].supply_hz == meas[j].supply_hz {
                return Err(CalibrateError::DuplicateLogs {
                    first: i,
                    second: j,
                });
            }
        }
    }
    let (f_lo, f_hi) = meas
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
            (a.min(m.supply_hz), b.max(m.supply_hz))
        });
    if f_hi - f_lo > 2.0 {
        warnings.push(format!(
            "the logs are at supply frequencies from {f_lo:.2} to {f_hi:.2} Hz: a model is trained at each log's own frequency, but check that they are of one motor on one kind of supply"
        ));
    }
    Ok(warnings)
}

/// What step 1 fits: the sensors' gains.
struct SensorFit {
    /// Iterations of the shared fit.
    iterations: usize,
    /// The gains shared by the logs (mean 1).
    gains: [f64; 3],
    /// Each log's own gains.
    log_gains: Vec<[f64; 3]>,
    /// Each log's zero, positive and negative sequence with its own gains corrected.
    seqs: Vec<[Complex64; 3]>,
    /// Each log's |I₀|/|I₊| left with the shared gains.
    zero_left: Vec<f64>,
}

/// Step 1, sensor gains: a three-wire motor's line currents sum to zero, so the zero
/// sequence of the measured phasors is the sensors' gain mismatch (docs/design.md §10.1);
/// fitted once over all logs and once per log.
fn fit_sensors(
    meas: &[LogMeasurement],
    cfg: &CalibrationConfig,
) -> Result<SensorFit, CalibrateError> {
    let (theta, iterations) = fit_gains(meas, cfg)?;
    let gains = gains_of(&theta, cfg.max_gain_ratio);
    // Each log's own gains too (split-core sensors move when re-clamped): its phasors are
    // reproduced with them, and the training runs at each log's own.
    let log_gains: Vec<[f64; 3]> = meas
        .iter()
        .map(|m| {
            fit_gains(std::slice::from_ref(m), cfg).map(|(t, _)| gains_of(&t, cfg.max_gain_ratio))
        })
        .collect::<Result<_, _>>()?;
    let corrected_with = |m: &LogMeasurement, g: &[f64; 3]| -> [Complex64; 3] {
        std::array::from_fn(|k| cx(m.phasors[k]).scale(1.0 / g[k]))
    };
    let seqs: Vec<[Complex64; 3]> = meas
        .iter()
        .zip(&log_gains)
        .map(|(m, g)| sequences(corrected_with(m, g)))
        .collect();
    // The zero sequence the shared gains leave: how much the sensors moved between logs.
    let zero_left: Vec<f64> = meas
        .iter()
        .map(|m| {
            let s = sequences(corrected_with(m, &gains));
            (s[0] / s[1]).norm()
        })
        .collect();
    Ok(SensorFit {
        iterations,
        gains,
        log_gains,
        seqs,
        zero_left,
    })
}

/// What step 2 fits: the current scale and each log's load.
struct ScaleFit {
    /// The motor without its asymmetry, its magnetising inductance refitted if so.
    motor: MotorParams,
    /// Whether the magnetising inductance was refitted.
    refitted: bool,
    /// Recording units per ampere.
    scale: f64,
    scale_source: ScaleSource,
    /// Per log the load (N·m).
    loads: Vec<f64>,
    load_source: LoadSource,
}

/// Step 2, current scale and load per log from the logs' positive-sequence levels `level`:
/// one stated, or with neither the recording taken in amperes unless that would load the
/// motor beyond 1.25 times its rating (then the scale fitted, the motor held unloaded); a
/// level below the no-load current refits the magnetising inductance.
fn fit_scale_and_load(
    motor: &MotorParams,
    meas: &[LogMeasurement],
    level: &[f64],
    cfg: &CalibrationConfig,
    warnings: &mut Vec<String>,
) -> Result<ScaleFit, CalibrateError> {
    let mut motor = motor.clone();
    motor.asymmetry = StatorAsymmetry::default();
    let m0 = motor.check().map_err(CalibrateError::Twin)?;
    let rated_torque = motor.rated.map(|r| r.torque_nm);
    let fit = match cfg.load_torque_nm {
        Some(t) => {
            let (scale, scale_source) = match cfg.current_scale {
                Some(s) => (s, ScaleSource::Stated),
                None => (
                    fitted_scale(&m0, &motor, meas, level, t)?,
                    ScaleSource::Fitted,
                ),
            };
            ScaleFit {
                motor,
                refitted: false,
                scale,
                scale_source,
                loads: vec![t; meas.len()],
                load_source: LoadSource::Stated,
            }
        }
        None => scale_from_current(motor, &m0, meas, level, cfg.current_scale, warnings)?,
    };
    if let (Some(r), LoadSource::Stated) = (rated_torque, fit.load_source) {
        if fit.loads[0] > 1.25 * r {
            warnings.push(format!(
                "the stated load {:.2} N·m is more than 1.25 times the rated {r:.2} N·m",
                fit.loads[0]
            ));
        }
    }
    Ok(fit)
}

/// Step 2 without a stated load: the load of each log from its current at the scale
/// `stated` (or 1, amperes); a log below the no-load current refits the magnetising
/// inductance of `motor` on the least-loaded such log; a level beyond the rating (or
/// pull-out) is refused at a stated scale and otherwise taken as an unknown scale with the
/// motor held unloaded (a warning says so).
fn scale_from_current(
    mut motor: MotorParams,
    m0: &Motor,
    meas: &[LogMeasurement],
    level: &[f64],
    stated: Option<f64>,
    warnings: &mut Vec<String>,
) -> Result<ScaleFit, CalibrateError> {
    let n_logs = meas.len();
    let rated_torque = motor.rated.map(|r| r.torque_nm);
    let mut refitted = false;
    let scale = stated.unwrap_or(1.0);
    let attempt = |motor: &MotorParams| -> Result<Vec<Result<Option<f64>, f64>>, CalibrateError> {
        let m = motor.check().map_err(CalibrateError::Twin)?;
        Ok(meas
            .iter()
            .zip(level)
            .map(|(x, l)| load_for_current(&m, motor, x.supply_hz, l / scale))
            .collect())
    };
    let mut found = attempt(&motor)?;
    // A log below the nameplate twin's no-load current: the magnetising inductance
    // is too small; refit it on the least-loaded such log, taken as unloaded.
    let below = (0..n_logs)
        .filter(|&i| matches!(found[i], Ok(None)))
        .min_by(|&a, &b| level[a].total_cmp(&level[b]));
    if let Some(i) = below {
        motor.magnetizing_h = magnetizing_for_current(&motor, meas[i].supply_hz, level[i] / scale)?;
        refitted = true;
        found = attempt(&motor)?;
    }
    let over_rating = |t: f64| rated_torque.is_some_and(|r| t > 1.25 * r);
    let implausible = found.iter().enumerate().find(|(_, r)| match r {
        Err(_) => true,
        Ok(Some(t)) => over_rating(*t),
        Ok(None) => false,
    });
    match (implausible, stated) {
        (None, _) => Ok(ScaleFit {
            motor,
            refitted,
            scale,
            scale_source: if stated.is_some() {
                ScaleSource::Stated
            } else {
                ScaleSource::Amperes
            },
            loads: found
                .iter()
                .map(|r| r.ok().flatten().unwrap_or(0.0))
                .collect(),
            load_source: LoadSource::FromCurrent,
        }),
        (Some((i, r)), Some(_)) => Err(match r {
            Err(max) => CalibrateError::AbovePullOut {
                log: i,
                current_a: level[i] / scale,
                pull_out_a: *max,
                supply_hz: meas[i].supply_hz,
            },
            Ok(t) => CalibrateError::AboveRating {
                log: i,
                current_a: level[i] / scale,
                load_nm: t.unwrap_or(0.0),
                rated_nm: rated_torque.unwrap_or(0.0),
            },
        }),
        (Some((i, r)), None) => {
            // The level cannot be amperes of this motor within its rating: an unknown
            // scale. The load cannot then be told from the currents; hold it at no
            // load and fit the scale (state --load-nm when the motor was loaded).
            let what = match r {
                Err(_) => "more than this motor draws at pull-out".to_string(),
                Ok(t) => format!(
                    "a load of {:.2} N·m, more than 1.25 times the rated {:.2} N·m",
                    t.unwrap_or(0.0),
                    rated_torque.unwrap_or(0.0)
                ),
            };
            warnings.push(format!(
                "log {i} reads {:.3} (peak) in the recording's units, which as amperes would be {what}: taken as an unknown current scale with the motor unloaded; state the load (--load-nm) or the scale (--current-scale) if that is not so",
                level[i]
            ));
            motor.magnetizing_h = m0.params().magnetizing_h;
            Ok(ScaleFit {
                scale: fitted_scale(m0, &motor, meas, level, 0.0)?,
                motor,
                refitted: false,
                scale_source: ScaleSource::Fitted,
                loads: vec![0.0; n_logs],
                load_source: LoadSource::HeldUnloaded,
            })
        }
    }
}

/// What step 3 fits: each log's equivalent supply unbalance, and the report's figures of
/// how well the twin reproduces each log.
struct UnbalanceFit {
    logs_fit: Vec<LogFit>,
    /// Per log the unbalance |V−/V+| and its angle (rad).
    unbalance: Vec<[f64; 2]>,
    /// Per log the calibrated twin's |I−/I+|.
    predicted_neg: Vec<f64>,
    /// Mean squared misfit of the twin's phasors.
    misfit2: f64,
    /// The mean unbalance and the spread about it.
    common: Complex64,
    unbalance_spread: f64,
    /// The spread of the logs' I−/I+.
    negative_sequence_spread: f64,
}

/// Step 3, the equivalent supply unbalance per log: I−/I+ = (V−/V+)·Y−/Y+ on the circuit
/// `m` at the log's slip, bounded by `max_unbalance` through tanh; then how the logs differ
/// (the zero sequence the shared gains leave, the spreads, the levels at a held load).
fn fit_unbalance(
    m: &Motor,
    meas: &[LogMeasurement],
    sensors: &SensorFit,
    level: &[f64],
    scale: &ScaleFit,
    cfg: &CalibrationConfig,
    warnings: &mut Vec<String>,
) -> Result<UnbalanceFit, CalibrateError> {
    let n_logs = meas.len();
    let mut logs_fit = Vec::with_capacity(n_logs);
    let mut unbalance = Vec::with_capacity(n_logs);
    let mut predicted_neg = Vec::with_capacity(n_logs);
    let mut misfit2 = 0.0;
    for (i, x) in meas.iter().enumerate() {
        let (fit, neg, e2) = fit_log_unbalance(i, x, m, sensors, scale, cfg, warnings)?;
        unbalance.push(fit.unbalance);
        logs_fit.push(fit);
        predicted_neg.push(neg);
        misfit2 += e2 / n_logs as f64;
    }
    for (i, l) in logs_fit.iter().enumerate() {
        if l.zero_sequence_left > 0.03 {
            warnings.push(format!(
                "log {i}: {:.1} % of I+ is left in the zero sequence with the shared sensor gains: its sensors (or their placement) differ from the other logs', or it is of another motor",
                100.0 * l.zero_sequence_left
            ));
        }
    }
    let mean_of = |v: &[[f64; 2]]| {
        let s = v.iter().fold(Complex64::from(0.0), |a, u| {
            a + Complex64::from_polar(u[0], u[1])
        });
        s.scale(1.0 / v.len() as f64)
    };
    let common = mean_of(&unbalance);
    let unbalance_spread = (unbalance
        .iter()
        .map(|u| (Complex64::from_polar(u[0], u[1]) - common).norm_sqr())
        .sum::<f64>()
        / n_logs as f64)
        .sqrt();
    let ratios: Vec<Complex64> = sensors.seqs.iter().map(|s| s[2] / s[1]).collect();
    let ratio_mean = ratios
        .iter()
        .fold(Complex64::from(0.0), |a, r| a + *r)
        .scale(1.0 / n_logs as f64);
    let negative_sequence_spread = (ratios
        .iter()
        .map(|r| (*r - ratio_mean).norm_sqr())
        .sum::<f64>()
        / n_logs as f64)
        .sqrt();
    // Another motor among the logs: with the load held, the levels should agree.
    if scale.load_source != LoadSource::FromCurrent && n_logs > 1 {
        let mut sorted = level.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[n_logs / 2];
        for (i, l) in level.iter().enumerate() {
            if (l / median - 1.0).abs() > 0.25 {
                warnings.push(format!(
                    "log {i} reads {l:.3} (peak), {:+.0} % from the logs' median at the same held load: another load, another scale or another motor?",
                    100.0 * (l / median - 1.0)
                ));
            }
        }
    }
    Ok(UnbalanceFit {
        logs_fit,
        unbalance,
        predicted_neg,
        misfit2,
        common,
        unbalance_spread,
        negative_sequence_spread,
    })
}

/// Step 3 for log `i` (`x`): its equivalent supply
/// unbalance, held under `max_unbalance` (a warning past 90 % of it, or past what a public
/// supply keeps to), the calibrated twin's phasors of it and how far they are from those
/// measured. Returns its fit, the twin's |I−/I+| and the mean squared misfit of its phasors.
fn fit_log_unbalance(
    i: usize,
    x: &LogMeasurement,
    m: &Motor,
    sensors: &SensorFit,
    scale: &ScaleFit,
    cfg: &CalibrationConfig,
    warnings: &mut Vec<String>,
) -> Result<(LogFit, f64, f64), CalibrateError> {
    let motor = &scale.motor;
    let loads = &scale.loads;
    let [_, pos, neg] = sensors.seqs[i];
    let g = sensors.log_gains[i];
    let ratio = neg / pos;
    let (_, y_pos, y_neg) = circuit_at(m, motor, x.supply_hz, loads[i])?;
    let raw = ratio * y_pos / y_neg;
    let u_max = cfg.max_unbalance;
    let mag = u_max * (raw.norm() / u_max).tanh();
    if raw.norm() > 0.9 * u_max {
        warnings.push(format!(
            "log {i}: its healthy negative sequence ({:.1} % of I+) would need {:.1} % supply unbalance; held at {:.1} %: check the wiring (a reversed or swapped sensor) and that the motor is healthy",
            100.0 * ratio.norm(),
            100.0 * raw.norm(),
            100.0 * mag
        ));
    } else if raw.norm() > MAINS_UNBALANCE_LIMIT {
        warnings.push(format!(
            "log {i}: its negative sequence ({:.1} % of I+) would need {:.1} % supply unbalance, more than the {:.0} % a public supply keeps to (EN 50160): unless the supply is that unbalanced, the motor may not be healthy (an inter-turn fault draws the same negative sequence; logging the voltages tells them apart)",
            100.0 * ratio.norm(),
            100.0 * raw.norm(),
            100.0 * MAINS_UNBALANCE_LIMIT
        ));
    }
    let u = Complex64::from_polar(mag, raw.arg());
    // The calibrated twin's phasors of this log, phase a's angle rotated to 0.
    let v = vf_voltage(motor, x.supply_hz);
    let i_pos = y_pos.scale(v * scale.scale);
    let i_neg = (u * y_neg).scale(v * scale.scale);
    let a2 = ALPHA * ALPHA;
    let twin: [Complex64; 3] = [
        (i_pos + i_neg).scale(g[0]),
        (a2 * i_pos + ALPHA * i_neg).scale(g[1]),
        (ALPHA * i_pos + a2 * i_neg).scale(g[2]),
    ];
    let rot = twin[0].conj().scale(1.0 / twin[0].norm());
    let twin = twin.map(|p| p * rot);
    let predicted_neg = {
        let s = sequences(twin);
        (s[2] / s[1]).norm()
    };
    let e2: f64 = (0..3)
        .map(|k| (twin[k] - cx(x.phasors[k])).norm_sqr())
        .sum::<f64>()
        / 3.0;
    let measured_ratio = x.negative_sequence_ratio().norm();
    let fit = LogFit {
        windows: x.windows,
        supply_hz: x.supply_hz,
        // The positive-sequence level, as step 2 read it.
        current_peak: pos.norm(),
        load_torque_nm: loads[i],
        negative_sequence: measured_ratio,
        negative_sequence_window_spread: window_spread(&x.window_negative_sequence),
        unbalance: [mag, raw.arg()],
        zero_sequence_left: sensors.zero_left[i],
        gains: g,
        phasor_residual_rel: e2.sqrt() / pos.norm(),
        max_window_residual_rel: x.window_residual_rel.iter().copied().fold(0.0, f64::max),
    };
    Ok((fit, predicted_neg, e2))
}

/// The RMS spread of a log's per-window I−/I+ (re, im) about their mean.
fn window_spread(w: &[[f64; 2]]) -> f64 {
    let mean = w
        .iter()
        .fold([0.0, 0.0], |a, v| [a[0] + v[0], a[1] + v[1]])
        .map(|v| v / w.len().max(1) as f64);
    (w.iter()
        .map(|v| (v[0] - mean[0]).powi(2) + (v[1] - mean[1]).powi(2))
        .sum::<f64>()
        / w.len().max(1) as f64)
        .sqrt()
}

/// The supply harmonics that reproduce the measured harmonic currents: one twin run with a
/// known 1 % of each order gives the harmonic admittance (the machine is linear at constant
/// speed), and the measured harmonic (its phase relative to h times the fundamental's, free
/// of the time origin) divided by it the voltage harmonic.
fn fit_harmonics(
    motor: &MotorParams,
    meas: &[LogMeasurement],
    fs: f64,
    f: f64,
    torque: f64,
    gain: [f64; 3],
    cfg: &CalibrationConfig,
) -> Result<Vec<Harmonic>, CalibrateError> {
    let orders: Vec<u32> = meas[0].harmonics.iter().map(|h| h.0).collect();
    if orders.is_empty() {
        return Ok(Vec::new());
    }
    let sim = harmonic_probe(motor, &orders, fs, f, torque, gain, cfg)?;
    let mut harmonics = Vec::new();
    for &order in &orders {
        // Each log's harmonic relative to its fundamental, as a complex number.
        let measured: Vec<Complex64> = meas
            .iter()
            .filter_map(|m| {
                m.harmonics
                    .iter()
                    .find(|h| h.0 == order)
                    .map(|&(_, rel, ang)| Complex64::new(rel * ang.cos(), rel * ang.sin()))
            })
            .collect();
        let Some(&(_, rel_sim, ang_sim)) = sim.harmonics.iter().find(|h| h.0 == order) else {
            continue;
        };
        let mean = measured.iter().fold(Complex64::new(0.0, 0.0), |s, h| {
            s + h / measured.len() as f64
        });
        let fraction = 0.01 * mean.norm() / rel_sim.max(f64::MIN_POSITIVE);
        // Below ~0.1 % of the fundamental a harmonic is indistinguishable from noise.
        if fraction >= 1e-3 {
            harmonics.push(Harmonic {
                order,
                fraction: fraction.min(0.5),
                phase_rad: wrap(mean.arg() - ang_sim),
            });
        }
    }
    Ok(harmonics)
}

/// Step 4's twin run: the calibrated twin (`gain` its sensors) at `f` and load `torque` on a
/// supply with 1 % of each harmonic order of `orders` at phase 0, measured as a log is.
fn harmonic_probe(
    motor: &MotorParams,
    orders: &[u32],
    fs: f64,
    f: f64,
    torque: f64,
    gain: [f64; 3],
    cfg: &CalibrationConfig,
) -> Result<LogMeasurement, CalibrateError> {
    let probe: Vec<Harmonic> = orders
        .iter()
        .map(|&order| Harmonic {
            order,
            fraction: 0.01,
            phase_rad: 0.0,
        })
        .collect();
    let out = simulate(&SimConfig {
        motor: motor.clone(),
        supply: Supply {
            frequency_hz: f,
            harmonics: probe,
            ..Supply::default()
        },
        load: Load::Constant { torque_nm: torque },
        sensor: SensorModel {
            gain,
            ..SensorModel::default()
        },
        duration_s: cfg.sim_duration_s,
        sample_rate_hz: fs,
        settling_s: 0.2,
        ..SimConfig::default()
    })
    .map_err(CalibrateError::Twin)?;
    measure_log(
        [&out.ia, &out.ib, &out.ic],
        fs,
        cfg.supply_range_hz,
        usize::MAX,
    )
}

/// The logs' residuals, at most `max_samples` per phase in all (an equal share of each log,
/// which its measurement keeps), quantised to 16 bits.
fn record_interference(meas: &[LogMeasurement], fs: f64, max_samples: usize) -> Interference {
    let peak = meas.iter().fold(0.0f64, |a, m| a.max(m.residual_peak));
    let lsb = if peak > 0.0 { peak / 32_000.0 } else { 1.0 };
    let share = max_samples / meas.len().max(1);
    let logs = meas
        .iter()
        .map(|m| {
            let q = |k: usize| -> Vec<i16> {
                m.residual[k]
                    .iter()
                    .take(share)
                    .map(|v| (v / lsb).round().clamp(-32_767.0, 32_767.0) as i16)
                    .collect()
            };
            let window_len = m.residual_len / m.windows.max(1);
            InterferenceLog {
                window_len,
                fundamental: m
                    .window_fundamental
                    .iter()
                    .take(q(0).len().div_ceil(window_len.max(1)))
                    .copied()
                    .collect(),
                ia: q(0),
                ib: q(1),
                ic: q(2),
            }
        })
        .collect();
    Interference {
        sample_rate_hz: fs,
        lsb,
        logs,
    }
}

/// Mean and spread of each physics feature over the healthy windows, and between logs.
fn baseline_of(meas: &[LogMeasurement]) -> Baseline {
    let names = FeatureSet::Physics.names(0);
    let rows: Vec<&Vec<f64>> = meas.iter().flat_map(|m| m.physics.iter()).collect();
    let features = names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let x: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            let (mean, sd) = mean_std(&x);
            let per_log: Vec<f64> = meas
                .iter()
                .map(|m| m.physics.iter().map(|r| r[j]).sum::<f64>() / m.physics.len() as f64)
                .collect();
            FeatureStats {
                name: name.clone(),
                mean,
                std: sd,
                std_between_logs: mean_std(&per_log).1,
            }
        })
        .collect();
    Baseline {
        windows: rows.len(),
        features,
    }
}

/// The mean of `x` and its sample standard deviation (0 for one value).
fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}
