//! The fit: load point, sensors and asymmetry by regularised Gauss–Newton through the twin,
//! then harmonics, noise and the healthy baseline (method in the crate docs).

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use motordiag_features::{fit_tone, FeatureSet};
use motordiag_twin::{
    equivalent_circuit, simulate, Harmonic, Load, MotorParams, SensorModel, SimConfig,
    StatorAsymmetry, Supply,
};

use crate::measure::{measure_log, wrap, LogMeasurement};
use crate::profile::{Baseline, FeatureStats, FitSummary, MotorProfile};
use crate::CalibrateError;

/// Settings of [`calibrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationConfig {
    /// Supply frequencies searched (Hz).
    pub supply_range_hz: (f64, f64),
    /// Gauss–Newton iterations at most.
    pub max_iterations: usize,
    /// Ridge weight, relative to the mean current amplitude per unit of a dimensionless
    /// parameter (gain or relative mismatch).
    pub ridge: f64,
    /// Simulated time per model evaluation after settling (s).
    pub sim_duration_s: f64,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        CalibrationConfig {
            supply_range_hz: (5.0, 120.0),
            max_iterations: 8,
            ridge: 1e-3,
            sim_duration_s: 0.4,
        }
    }
}

/// The shared parameters of the fit beside each log's load torque: sensor gains of b and c
/// (mean gain 1) and stator resistance and leakage mismatch of b and c (zero mean).
const SHARED: usize = 6;

/// Gains, resistance mismatch and leakage mismatch of a, b, c from the shared parameters.
fn expand(shared: &[f64]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let three = |b: f64, c: f64| [-(b + c), b, c];
    let g = three(shared[0], shared[1]).map(|d| 1.0 + d);
    (g, three(shared[2], shared[3]), three(shared[4], shared[5]))
}

/// The five numbers fitted per log: |P_a|, Re P_b, Im P_b, Re P_c, Im P_c (phase a's
/// angle rotated to 0).
fn observed(p: &[[f64; 2]; 3]) -> [f64; 5] {
    [p[0][0].hypot(p[0][1]), p[1][0], p[1][1], p[2][0], p[2][1]]
}

struct Model<'a> {
    motor: &'a MotorParams,
    fs: f64,
    duration_s: f64,
}

impl Model<'_> {
    fn config(
        &self,
        f: f64,
        torque: f64,
        shared: &[f64],
        harmonics: Vec<Harmonic>,
        duration_s: f64,
    ) -> SimConfig {
        let (gain, r, l) = expand(shared);
        let mut motor = self.motor.clone();
        motor.asymmetry = StatorAsymmetry {
            resistance_rel: r,
            leakage_rel: l,
        };
        SimConfig {
            motor,
            supply: Supply {
                frequency_hz: f,
                harmonics,
                ..Supply::default()
            },
            load: Load::Constant {
                torque_nm: torque.max(0.0),
            },
            sensor: SensorModel {
                gain,
                ..SensorModel::default()
            },
            duration_s,
            sample_rate_hz: self.fs,
            settling_s: 0.2,
            ..SimConfig::default()
        }
    }

    /// The twin's per-phase fundamental phasors at `f`, phase a's angle rotated to 0.
    fn phasors(
        &self,
        f: f64,
        torque: f64,
        shared: &[f64],
    ) -> Result<[[f64; 2]; 3], CalibrateError> {
        let out = simulate(&self.config(f, torque, shared, Vec::new(), self.duration_s))
            .map_err(CalibrateError::Twin)?;
        let mut fits = Vec::with_capacity(3);
        for x in [&out.ia, &out.ib, &out.ic] {
            fits.push(
                fit_tone(x, self.fs, f).map_err(|source| CalibrateError::Features {
                    log: usize::MAX,
                    source,
                })?,
            );
        }
        let pa = fits[0].phase_rad;
        Ok(std::array::from_fn(|k| {
            let a = fits[k].phase_rad - pa;
            [fits[k].amplitude * a.cos(), fits[k].amplitude * a.sin()]
        }))
    }
}

/// The load torque at which the equivalent circuit draws the measured positive-sequence
/// current, or `None` when the current is below the no-load current.
fn load_for_current(
    motor: &MotorParams,
    f: f64,
    current: f64,
) -> Result<Option<f64>, CalibrateError> {
    let m = motor.check().map_err(CalibrateError::Twin)?;
    let v = motor.rated_voltage_peak_v * f / motor.rated_frequency_hz;
    let at = |s: f64| equivalent_circuit(&m, v, f, s);
    if current < at(1e-7).stator_current.abs() {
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
        if at(hi).stator_current.abs() >= current {
            break;
        }
    }
    if at(hi).stator_current.abs() < current {
        return Err(CalibrateError::Unreachable(format!(
            "the measured current {current:.3} A (peak, positive sequence) is more than this motor draws at pull-out on a {f:.2} Hz V/f supply; check the motor's nameplate, the sensor scale and the connection"
        )));
    }
    let mut lo = 1e-7;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if at(mid).stator_current.abs() < current {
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
        let v = motor.rated_voltage_peak_v * f / motor.rated_frequency_hz;
        Ok(equivalent_circuit(&m, v, f, 1e-7).stator_current.abs())
    };
    // The no-load current falls as Lm grows.
    let (mut lo, mut hi) = (motor.magnetizing_h, motor.magnetizing_h * 20.0);
    if draw(hi)? > current {
        return Err(CalibrateError::Unreachable(format!(
            "the measured current {current:.3} A (peak) is below what this motor draws unloaded even with 20 times its magnetising inductance; check the sensor scale"
        )));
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

/// Calibrates `motor` (e.g. from its nameplate) to its healthy logs: `(sample rate, [ia, ib,
/// ic])` each, all at one sample rate. See the crate docs for the method.
pub fn calibrate(
    motor: &MotorParams,
    logs: &[(f64, [&[f64]; 3])],
    cfg: &CalibrationConfig,
) -> Result<MotorProfile, CalibrateError> {
    let Some(&(fs, _)) = logs.first() else {
        return Err(CalibrateError::NotEnoughData(
            "calibration needs at least one healthy log".into(),
        ));
    };
    if let Some((i, (other, _))) = logs.iter().enumerate().find(|(_, (r, _))| *r != fs) {
        return Err(CalibrateError::NotEnoughData(format!(
            "log {i} is sampled at {other} Hz, log 0 at {fs} Hz: calibrate logs of one sample rate together"
        )));
    }
    let meas: Vec<LogMeasurement> = logs
        .iter()
        .enumerate()
        .map(|(i, (fs, p))| measure_log(*p, *fs, cfg.supply_range_hz, i))
        .collect::<Result<_, _>>()?;
    let mut motor = motor.clone();
    motor.asymmetry = StatorAsymmetry::default();

    // 1. The magnetising inductance, when a log draws less than the nameplate twin's no-load
    //    current (the least-loaded such log taken as unloaded), then the load point per log.
    let mut refitted = false;
    let loads = |motor: &MotorParams| -> Result<Vec<Option<f64>>, CalibrateError> {
        meas.iter()
            .map(|m| load_for_current(motor, m.supply_hz, m.positive_sequence_a()))
            .collect()
    };
    let mut initial = loads(&motor)?;
    let below = meas
        .iter()
        .zip(&initial)
        .filter(|(_, t)| t.is_none())
        .map(|(m, _)| m)
        .min_by(|a, b| a.positive_sequence_a().total_cmp(&b.positive_sequence_a()));
    if let Some(m) = below {
        motor.magnetizing_h =
            magnetizing_for_current(&motor, m.supply_hz, m.positive_sequence_a())?;
        refitted = true;
        initial = loads(&motor)?;
    }
    let torque0: Vec<f64> = initial.into_iter().map(|t| t.unwrap_or(0.0)).collect();

    // 2. Gauss–Newton on the load torques and the shared sensor/asymmetry parameters.
    let model = Model {
        motor: &motor,
        fs,
        duration_s: cfg.sim_duration_s,
    };
    let n_logs = meas.len();
    let n_par = n_logs + SHARED;
    let amp = meas
        .iter()
        .map(LogMeasurement::positive_sequence_a)
        .sum::<f64>()
        / n_logs as f64;
    let t_scale = torque0.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-3);
    let mut theta: Vec<f64> = torque0.iter().copied().chain([0.0; SHARED]).collect();
    let theta0 = theta.clone();
    let scale = |k: usize| if k < n_logs { t_scale } else { 1.0 };
    let y: Vec<f64> = meas.iter().flat_map(|m| observed(&m.phasors)).collect();
    let predict = |theta: &[f64]| -> Result<Vec<f64>, CalibrateError> {
        let mut out = Vec::with_capacity(5 * n_logs);
        for (i, m) in meas.iter().enumerate() {
            out.extend(observed(&model.phasors(
                m.supply_hz,
                theta[i],
                &theta[n_logs..],
            )?));
        }
        Ok(out)
    };
    let sqrt_lambda = cfg.ridge * amp;
    let mut fitted = predict(&theta)?;
    let mut iterations = 0;
    for _ in 0..cfg.max_iterations {
        iterations += 1;
        let rows = y.len() + n_par;
        let mut a = Mat::<f64>::zeros(rows, n_par);
        let mut b = Mat::<f64>::zeros(rows, 1);
        for k in 0..n_par {
            let h = if k < n_logs { 1e-3 * t_scale } else { 1e-4 };
            let mut t = theta.clone();
            t[k] += h;
            let moved = predict(&t)?;
            for (r, (p, q)) in moved.iter().zip(&fitted).enumerate() {
                a[(r, k)] = (p - q) / h;
            }
            a[(y.len() + k, k)] = sqrt_lambda / scale(k);
        }
        for (r, (yi, fi)) in y.iter().zip(&fitted).enumerate() {
            b[(r, 0)] = yi - fi;
        }
        for k in 0..n_par {
            b[(y.len() + k, 0)] = -sqrt_lambda * (theta[k] - theta0[k]) / scale(k);
        }
        let delta = a.qr().solve_lstsq(&b);
        let step: Vec<f64> = (0..n_par).map(|k| delta[(k, 0)]).collect();
        if step.iter().any(|d| !d.is_finite()) {
            return Err(CalibrateError::Solve("the step is not finite".into()));
        }
        // Accept the step only if it lowers the penalised cost; halve it otherwise.
        let cost = |theta: &[f64], fitted: &[f64]| -> f64 {
            let misfit: f64 = y.iter().zip(fitted).map(|(a, b)| (a - b) * (a - b)).sum();
            let ridge: f64 = (0..n_par)
                .map(|k| (sqrt_lambda * (theta[k] - theta0[k]) / scale(k)).powi(2))
                .sum();
            misfit + ridge
        };
        let before = cost(&theta, &fitted);
        let mut factor = 1.0;
        let mut accepted = None;
        for _ in 0..6 {
            let mut trial: Vec<f64> = theta
                .iter()
                .zip(&step)
                .map(|(t, d)| t + factor * d)
                .collect();
            for t in trial.iter_mut().take(n_logs) {
                *t = t.max(0.0); // a load torque is not negative
            }
            let f = predict(&trial)?;
            if cost(&trial, &f) <= before {
                accepted = Some((trial, f));
                break;
            }
            factor *= 0.5;
        }
        let Some((next, f)) = accepted else {
            break; // no step lowers the cost: converged as far as the model allows
        };
        let small = next
            .iter()
            .zip(&theta)
            .enumerate()
            .all(|(k, (a, b))| ((a - b) / scale(k)).abs() < 1e-6);
        theta = next;
        fitted = f;
        if small {
            break;
        }
    }
    let residual = y
        .iter()
        .zip(&fitted)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>();
    let residual_rel = (residual / y.len() as f64).sqrt() / amp;
    let (gain, r_rel, l_rel) = expand(&theta[n_logs..]);
    // The fitted phasors are those of `fitted` (phase a on the real axis, so `observed`
    // holds all of them).
    let fitted_neg = fitted
        .chunks(5)
        .zip(&meas)
        .map(|(f, m)| {
            let lm = LogMeasurement {
                phasors: [[f[0], 0.0], [f[1], f[2]], [f[3], f[4]]],
                ..m.clone()
            };
            let (re, im) = lm.negative_sequence_ratio();
            re.hypot(im)
        })
        .sum::<f64>()
        / n_logs as f64;
    let measured_neg = meas
        .iter()
        .map(|m| {
            let (re, im) = m.negative_sequence_ratio();
            re.hypot(im)
        })
        .sum::<f64>()
        / n_logs as f64;

    // 3. Harmonics: the twin's harmonic currents for a known 1 % of each order.
    let f_mean = meas.iter().map(|m| m.supply_hz).sum::<f64>() / n_logs as f64;
    let t_mean = theta[..n_logs].iter().sum::<f64>() / n_logs as f64;
    let probe: Vec<Harmonic> = meas[0]
        .harmonics
        .iter()
        .map(|&(order, _, _)| Harmonic {
            order,
            fraction: 0.01,
            phase_rad: 0.0,
        })
        .collect();
    let mut harmonics = Vec::new();
    if !probe.is_empty() {
        let model_h = Model {
            motor: &motor,
            fs,
            duration_s: 1.0,
        };
        let probe_cfg = model_h.config(f_mean, t_mean, &theta[n_logs..], probe.clone(), 1.0);
        let out = simulate(&probe_cfg).map_err(CalibrateError::Twin)?;
        let sim = measure_log(
            [&out.ia, &out.ib, &out.ic],
            fs,
            cfg.supply_range_hz,
            usize::MAX,
        )?;
        for &(order, _, _) in &meas[0].harmonics {
            let measured: Vec<(f64, f64)> = meas
                .iter()
                .filter_map(|m| {
                    m.harmonics
                        .iter()
                        .find(|h| h.0 == order)
                        .map(|h| (h.1, h.2))
                })
                .collect();
            let Some(&(_, rel_sim, ang_sim)) = sim.harmonics.iter().find(|h| h.0 == order) else {
                continue;
            };
            let (mut re, mut im) = (0.0, 0.0);
            for (rel, ang) in &measured {
                re += rel * ang.cos() / measured.len() as f64;
                im += rel * ang.sin() / measured.len() as f64;
            }
            let rel = re.hypot(im);
            let fraction = 0.01 * rel / rel_sim.max(f64::MIN_POSITIVE);
            // Below ~0.1 % of the fundamental a harmonic is indistinguishable from noise.
            if fraction >= 1e-3 {
                harmonics.push(Harmonic {
                    order,
                    fraction,
                    phase_rad: wrap(im.atan2(re) - ang_sim),
                });
            }
        }
    }

    // 4. Noise, offsets, baseline.
    let noise = meas.iter().map(|m| m.noise_rms_a).sum::<f64>() / n_logs as f64;
    let mut offsets = [0.0; 3];
    for m in &meas {
        for (o, v) in offsets.iter_mut().zip(m.offsets_a) {
            *o += v / n_logs as f64;
        }
    }
    let names = FeatureSet::Physics.names(0);
    let rows: Vec<&Vec<f64>> = meas.iter().flat_map(|m| m.physics.iter()).collect();
    let features = names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let x: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            let n = x.len() as f64;
            let mean = x.iter().sum::<f64>() / n;
            let var = if x.len() > 1 {
                x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
            } else {
                0.0
            };
            FeatureStats {
                name: name.clone(),
                mean,
                std: var.sqrt(),
            }
        })
        .collect();
    let mut fitted_motor = motor.clone();
    fitted_motor.asymmetry = StatorAsymmetry {
        resistance_rel: r_rel,
        leakage_rel: l_rel,
    };
    Ok(MotorProfile {
        motor: fitted_motor,
        supply_hz: f_mean,
        sample_rate_hz: fs,
        load_torque_nm: theta[..n_logs].to_vec(),
        supply_hz_per_log: meas.iter().map(|m| m.supply_hz).collect(),
        sensor: SensorModel {
            noise_std_a: noise,
            gain,
            offset_a: offsets,
            ..SensorModel::default()
        },
        harmonics,
        baseline: Baseline {
            windows: rows.len(),
            features,
        },
        fit: FitSummary {
            iterations,
            residual_rel,
            measured_negative_sequence: measured_neg,
            fitted_negative_sequence: fitted_neg,
            magnetizing_refitted: refitted,
        },
    })
}
