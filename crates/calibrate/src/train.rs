//! A model for this motor: a twin dataset at each healthy log's operating point (supply,
//! load, unbalance, sensors), moved by the drift between recordings, with the motor's
//! recorded interference added in its phase to the fundamental, faults on every phase that
//! rise above that drift, and a classifier trained on it that sees each window relative to
//! the motor's healthy baseline (`docs/design.md` §10.3–10.6).

use motordiag_classify::{ClassifierConfig, Dataset};
use motordiag_diagnose::{
    ClassLabel, DiagnosisModel, FeatureSpec, ModelMeta, MotorDecision, Phase,
};
use motordiag_features::{fit_tone, FeatureExtractor, FeatureSet, Span};
use motordiag_twin::{simulate, Fault};
use rayon::prelude::*;

use crate::profile::{MotorProfile, OperatingPoint};
use crate::{CalibrateError, TrainProblem};

/// The grid of twin runs a motor's model is trained on.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorTraining {
    /// Fault severities, % of one phase's turns.
    pub severities_pct: Vec<f64>,
    /// Fault resistances in multiples of the motor's stator resistance.
    pub resistances_rel: Vec<f64>,
    /// Faulted phases.
    pub phases: Vec<Phase>,
    /// Runs (seeds) per fault condition.
    pub seeds: u64,
    /// Seconds per run.
    pub duration_s: f64,
    /// Analysis window (s): the 1 s of the healthy baseline the model subtracts, which
    /// calibration measured; any other is refused ([`TrainProblem::WindowNotBaseline`]).
    pub window_s: f64,
    /// Least drift of the supply's unbalance V−/V+ between recordings the training runs
    /// cover (fraction): the mains' unbalance moves over hours by a few tenths of a per
    /// cent, more than two or three healthy logs can show.
    pub unbalance_drift: f64,
    /// Least drift of the healthy I−/I+ between recordings the training runs cover (fraction
    /// of I+): a mains-fed motor's moves by up to 4 % of I+ between recordings (measured on
    /// a real motor's, `tests/data/real/README.md`), more than a few healthy logs can show.
    pub negative_sequence_drift: f64,
    /// Least drift of each current sensor's gain between recordings the training runs cover
    /// (relative): split-core sensors are re-clamped between recordings, and their ratio
    /// holds to a few per cent.
    pub gain_drift: f64,
    /// How much the recorded interference's level moves between recordings (relative): each
    /// run adds it scaled by a factor within `1 ± interference_drift`.
    pub interference_drift: f64,
    /// Healthy runs per fault run of one class (the healthy class covers the unbalance
    /// drift, so it gets more runs).
    pub healthy_runs: u64,
    /// Hop between analysis windows (s): windows overlap, so that a fault present for part
    /// of a log covers several of them.
    pub hop_s: f64,
    /// A log is flagged when consecutive fault windows stand for this much fault time (s):
    /// their count times the hop ([`motordiag_diagnose::AggregateRule::min_fault_s`]).
    pub min_fault_s: f64,
    /// Supply frequencies searched (Hz).
    pub supply_range_hz: (f64, f64),
    /// The classifier.
    pub classifier: ClassifierConfig,
    /// The profile's file, for the model's record of its motor
    /// ([`motordiag_diagnose::MotorRecord::profile`]), when known.
    pub profile_name: Option<String>,
}

impl Default for MotorTraining {
    fn default() -> Self {
        MotorTraining {
            severities_pct: vec![5.0, 10.0, 20.0, 40.0],
            resistances_rel: vec![0.1, 1.0],
            phases: Phase::ALL.to_vec(),
            seeds: 3,
            duration_s: 3.0,
            window_s: 1.0,
            hop_s: 0.25,
            unbalance_drift: 0.005,
            negative_sequence_drift: 0.04,
            gain_drift: 0.03,
            interference_drift: 0.15,
            healthy_runs: 24,
            min_fault_s: 0.75,
            supply_range_hz: motordiag_diagnose::DEFAULT_SUPPLY_RANGE_HZ,
            classifier: ClassifierConfig::default_for(motordiag_classify::ClassifierKind::Svm),
            profile_name: None,
        }
    }
}

/// The motor's mean operating point: the checked motor, supply (Hz), V/f voltage (peak),
/// and the circuit's positive- and negative-sequence admittances there (1/Ω).
struct MeanPoint {
    motor: motordiag_twin::Motor,
    supply_hz: f64,
    voltage: f64,
    y_pos: f64,
    y_neg: f64,
}

impl MeanPoint {
    fn of(profile: &MotorProfile) -> Result<Self, CalibrateError> {
        let motor = profile.motor.check().map_err(CalibrateError::Twin)?;
        let f = profile.supply_hz;
        let torque = profile.load().torque_nm(0.0).max(0.0);
        let v = profile.motor.rated_voltage_peak_v * f / profile.motor.rated_frequency_hz;
        let pt = motordiag_twin::operating_point(
            &motor,
            v,
            f,
            &motordiag_twin::Load::Constant { torque_nm: torque },
        )
        .map_err(CalibrateError::Twin)?;
        let y_neg = motordiag_twin::negative_sequence_admittance(&motor, f, pt.slip).norm();
        Ok(MeanPoint {
            y_pos: pt.stator_current.norm() / v,
            y_neg,
            motor,
            supply_hz: f,
            voltage: v,
        })
    }

    /// See [`fault_signature`].
    fn signature(&self, fault: &Fault) -> Result<f64, CalibrateError> {
        let [_, di_neg] = motordiag_twin::fault_sequence_currents(
            &self.motor,
            fault,
            motordiag_twin::Complex64::from(self.voltage),
            motordiag_twin::Complex64::from(0.0),
            self.supply_hz,
        )
        .map_err(CalibrateError::Twin)?;
        Ok(di_neg.norm() / (self.y_pos * self.voltage))
    }

    /// See [`healthy_drift_floor`].
    fn drift_floor(&self, profile: &MotorProfile, t: &MotorTraining) -> f64 {
        let n = profile.fit.logs.len();
        coverage_radius(profile.fit.negative_sequence_spread, n)
            .max(t.unbalance_drift * self.y_neg / self.y_pos)
            .max(t.negative_sequence_drift)
    }
}

/// The negative sequence a fault adds, relative to the positive-sequence current, at the
/// motor's mean operating point in steady state: |ΔI−| / |I+| (`fault_sequence_currents`).
pub fn fault_signature(profile: &MotorProfile, fault: &Fault) -> Result<f64, CalibrateError> {
    MeanPoint::of(profile)?.signature(fault)
}

/// How far a healthy recording's I−/I+ may sit from the motor's baseline: the radius that
/// holds 95 % of new recordings by the calibration's logs, and at least the prior drifts
/// ([`MotorTraining::unbalance_drift`] through the motor's |Y−/Y+|,
/// [`MotorTraining::negative_sequence_drift`]).
pub fn healthy_drift_floor(
    profile: &MotorProfile,
    t: &MotorTraining,
) -> Result<f64, CalibrateError> {
    Ok(MeanPoint::of(profile)?.drift_floor(profile, t))
}

/// How far past the 95 % radius of the drift the training runs reach: √(−2 ln 0.001)/√(−2 ln
/// 0.05) = 1.53, the 99.9 % radius of a 2-D Gaussian. The faults trained start at twice the
/// 95 % radius ([`healthy_drift_floor`]), beyond it.
pub const DRIFT_TAIL: f64 = 1.5;

/// The radius of the disc that holds 95 % of a new recording's deviation, from the RMS
/// distance `spread` of `n` logs from their mean: per axis σ̂ = spread·√(n / (2(n − 1)))
/// (the mean of n logs takes one degree of freedom), radius √(−2 ln 0.05)·σ̂·√(1 + 1/n):
/// 95 % of a two-dimensional Gaussian around a mean known to σ̂/√n; 0 with fewer than two
/// logs (nothing measured).
fn coverage_radius(spread: f64, n: usize) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let n = n as f64;
    // A new recording deviates from the logs' mean by its own spread and the mean's error.
    (-2.0 * 0.05f64.ln()).sqrt() * spread * (n / (2.0 * (n - 1.0))).sqrt() * (1.0 + 1.0 / n).sqrt()
}

/// RMS distance of the logs' own sensor gains from their mean (relative).
fn gain_spread(profile: &MotorProfile) -> f64 {
    let logs = &profile.fit.logs;
    if logs.len() < 2 {
        return 0.0;
    }
    let n = logs.len() as f64;
    let mean: [f64; 3] = std::array::from_fn(|k| logs.iter().map(|l| l.gains[k]).sum::<f64>() / n);
    let ss: f64 = logs
        .iter()
        .map(|l| {
            (0..3)
                .map(|k| (l.gains[k] / mean[k] - 1.0).powi(2))
                .sum::<f64>()
                / 3.0
        })
        .sum();
    (ss / n).sqrt()
}

/// Trains the physics-feature model of the motor of `profile` on its own twin: healthy runs
/// and faults of every severity, resistance and phase of `t`, classes `healthy` and
/// `<phase>:mu<percent>` (`b:mu20`). The model subtracts the motor's measured healthy
/// baseline from each window (the training windows their twin's healthy mean), so an
/// inherently asymmetric healthy motor reads healthy.
pub fn train_for_motor(
    profile: &MotorProfile,
    t: &MotorTraining,
) -> Result<DiagnosisModel, CalibrateError> {
    profile.check()?;
    t.check()?;
    // Every run at one of the healthy logs' operating points, in turn.
    let points = profile.operating_points();
    if points.is_empty() {
        return Err(CalibrateError::Train(TrainProblem::NoOperatingPoint));
    }
    let mean = MeanPoint::of(profile)?;
    let runs = detectable_runs(grid_runs(profile, t), &mean, profile, t)?;
    let mut spec =
        FeatureSpec::new(FeatureSet::Physics, t.window_s).with_supply_range(t.supply_range_hz);
    spec.config.window.hop = Span::Seconds(t.hop_s);
    let windows = run_windows(profile, t, &spec, &points, &mean, &runs)?;
    let names = spec.feature_names();
    let (data, lo, hi) = training_dataset(&runs, &windows, &names)?;
    let model = t.classifier.fit(&data).map_err(CalibrateError::Fit)?;
    assemble_model(profile, t, spec, model, (lo, hi))
}

impl MotorTraining {
    /// Checks every setting before any run ([`train_for_motor`] does so first); one
    /// [`TrainProblem`] naming the field. The window must stay the 1 s of the healthy
    /// baseline ([`TrainProblem::WindowNotBaseline`]).
    pub fn check(&self) -> Result<(), CalibrateError> {
        let refuse = |p| Err(CalibrateError::Train(p));
        for (field, value) in [
            ("interference_drift", self.interference_drift),
            ("gain_drift", self.gain_drift),
            ("unbalance_drift", self.unbalance_drift),
            ("negative_sequence_drift", self.negative_sequence_drift),
        ] {
            if !(0.0..1.0).contains(&value) {
                return refuse(TrainProblem::BadDrift { field, value });
            }
        }
        // The baseline was measured on the calibration's 1 s windows.
        if self.window_s != 1.0 {
            return refuse(TrainProblem::WindowNotBaseline {
                window_s: self.window_s,
            });
        }
        if !(self.hop_s.is_finite() && self.hop_s > 0.0 && self.hop_s <= self.window_s) {
            return refuse(TrainProblem::BadHop {
                hop_s: self.hop_s,
                window_s: self.window_s,
            });
        }
        for (field, empty) in [
            ("severities_pct", self.severities_pct.is_empty()),
            ("resistances_rel", self.resistances_rel.is_empty()),
            ("phases", self.phases.is_empty()),
            ("seeds", self.seeds == 0),
            ("healthy_runs", self.healthy_runs == 0),
        ] {
            if empty {
                return refuse(TrainProblem::EmptyGrid { field });
            }
        }
        let severity = |s: f64| s.is_finite() && s > 0.0 && s <= 100.0;
        if let Some(&value) = self.severities_pct.iter().find(|&&s| !severity(s)) {
            return refuse(TrainProblem::BadSeverity { value });
        }
        let resistance = |r: f64| r.is_finite() && r > 0.0;
        if let Some(&value) = self.resistances_rel.iter().find(|&&r| !resistance(r)) {
            return refuse(TrainProblem::BadResistance { value });
        }
        if !(self.duration_s.is_finite() && self.duration_s >= self.window_s) {
            return refuse(TrainProblem::RunShorterThanWindow {
                duration_s: self.duration_s,
                window_s: self.window_s,
            });
        }
        if !(self.min_fault_s.is_finite() && self.min_fault_s >= 0.0) {
            return refuse(TrainProblem::BadFaultTime {
                min_fault_s: self.min_fault_s,
            });
        }
        let (lo_hz, hi_hz) = self.supply_range_hz;
        if !(lo_hz.is_finite() && hi_hz.is_finite() && lo_hz > 0.0 && lo_hz < hi_hz) {
            return refuse(TrainProblem::BadSupplyRange { lo_hz, hi_hz });
        }
        Ok(())
    }
}

/// One twin run of the training: its class, its fault and its group (runs of one group
/// stay on one side of a cross-validation split).
type Run = (ClassLabel, Fault, String);

/// The grid of runs of `t`: the healthy runs, then every phase, severity, resistance and
/// seed of a fault.
fn grid_runs(profile: &MotorProfile, t: &MotorTraining) -> Vec<Run> {
    let rs = profile.motor.stator_resistance_ohm;
    let mut runs: Vec<Run> = Vec::new();
    for seed in 0..t.healthy_runs {
        runs.push((
            ClassLabel::Healthy,
            Fault::healthy(),
            format!("healthy_s{seed}"),
        ));
    }
    for &phase in &t.phases {
        for &sev in &t.severities_pct {
            for &rf in &t.resistances_rel {
                for seed in 0..t.seeds {
                    let label = ClassLabel::Fault {
                        phase: Some(phase),
                        severity_pct: Some(sev),
                    };
                    let fault = Fault::on(phase, sev / 100.0, rf * rs);
                    runs.push((label, fault, format!("{label}_rf{rf}_s{seed}")));
                }
            }
        }
    }
    runs
}

/// The faults that rise above the drift: those whose negative sequence stays inside what
/// this motor's healthy recordings drift over are indistinguishable from healthy
/// (docs/design.md §10.6), and not trained, so that the healthy class is not taught to look
/// like a fault. Refuses a grid left without a fault.
fn detectable_runs(
    runs: Vec<Run>,
    mean: &MeanPoint,
    profile: &MotorProfile,
    t: &MotorTraining,
) -> Result<Vec<Run>, CalibrateError> {
    let floor = mean.drift_floor(profile, t);
    let mut kept = Vec::with_capacity(runs.len());
    for run in runs {
        if run.0.is_healthy() || mean.signature(&run.1)? >= 2.0 * floor {
            kept.push(run);
        }
    }
    if kept.iter().all(|r| r.0.is_healthy()) {
        return Err(CalibrateError::Train(TrainProblem::NoDetectableFault {
            floor,
        }));
    }
    Ok(kept)
}

/// How the training runs move from recording to recording, and where the interference goes.
struct Drifts {
    /// Radius of the unbalance's drift (fraction).
    spread: f64,
    /// Each sensor's gain drift (relative).
    gain_drift: f64,
    /// Per operating point phase a's fundamental phase at the first sample of a healthy run.
    reference_phase: Vec<f64>,
}

/// The golden ratio's fractional part: the step of the low-discrepancy draws.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// The drifts the runs cover: the unbalance moves between recordings by what calibration
/// saw (the radius that holds 95 % of new recordings), at least by the prior drift of the
/// mains, and past it by [`DRIFT_TAIL`] (1.5 times the 95 % radius of a 2-D Gaussian is its
/// 99.9 % radius, so that the healthy class's edge is not where 1 in 20 new recordings lies,
/// docs/design.md §10.4); the gains likewise. And phase a's fundamental phase at the first
/// sample of a healthy run at each operating point: the recorded interference is added in
/// the same relation to it as recorded.
fn drifts(
    profile: &MotorProfile,
    t: &MotorTraining,
    points: &[OperatingPoint],
    mean: &MeanPoint,
) -> Result<Drifts, CalibrateError> {
    let n_logs = profile.fit.logs.len();
    let spread = DRIFT_TAIL
        * coverage_radius(profile.fit.unbalance_spread, n_logs)
            .max(t.unbalance_drift)
            .max(t.negative_sequence_drift * mean.y_pos / mean.y_neg);
    let gain_drift = coverage_radius(gain_spread(profile), n_logs).max(t.gain_drift);
    let window_len = (t.window_s * profile.sample_rate_hz).round() as usize;
    let reference_phase: Vec<f64> = points
        .iter()
        .map(|point| -> Result<f64, CalibrateError> {
            let mut cfg = profile.sim_config(t.window_s, 0);
            cfg.supply.frequency_hz = point.supply_hz;
            cfg.load = motordiag_twin::Load::Constant {
                torque_nm: point.load_torque_nm.max(0.0),
            };
            cfg.sensor.gain = point.gain;
            cfg.supply.harmonics.clear();
            let out = simulate(&cfg).map_err(CalibrateError::Twin)?;
            let n = out.ia.len().min(window_len);
            Ok(
                fit_tone(&out.ia[..n], profile.sample_rate_hz, point.supply_hz)
                    .map_err(CalibrateError::TwinResponse)?
                    .phase_rad,
            )
        })
        .collect::<Result<_, _>>()?;
    Ok(Drifts {
        spread,
        gain_drift,
        reference_phase,
    })
}

/// A training run's windows: per window its physics vector and supply frequency (Hz).
type RunWindows = Vec<(Vec<f64>, f64)>;

/// Per run its windows (the runs in parallel).
fn run_windows(
    profile: &MotorProfile,
    t: &MotorTraining,
    spec: &FeatureSpec,
    points: &[OperatingPoint],
    mean: &MeanPoint,
    runs: &[Run],
) -> Result<Vec<RunWindows>, CalibrateError> {
    let drifts = drifts(profile, t, points, mean)?;
    let ex = FeatureExtractor::new(&spec.config, profile.sample_rate_hz)
        .map_err(|source| CalibrateError::Features { log: 0, source })?;
    runs.par_iter()
        .enumerate()
        .map(|(i, (_, fault, _))| training_run(profile, t, points, &drifts, &ex, i, fault))
        .collect()
}

/// Training run `i` with `fault`: the twin at operating point `i mod points`, its sensors'
/// gains and its unbalance moved by the drifts (low-discrepancy draws: deterministic, no
/// seed needed), the recorded interference added in its phase at a level moved by its
/// drift; its windows' physics vectors and supply frequencies.
fn training_run(
    profile: &MotorProfile,
    t: &MotorTraining,
    points: &[OperatingPoint],
    drifts: &Drifts,
    ex: &FeatureExtractor,
    i: usize,
    fault: &Fault,
) -> Result<RunWindows, CalibrateError> {
    let golden = GOLDEN;
    let mut cfg = profile.sim_config(t.duration_s, 1000 + i as u64);
    let point = points[i % points.len()];
    let (f, torque, [u, angle]) = (point.supply_hz, point.load_torque_nm, point.unbalance);
    // Each sensor's gain moved by up to the drift (another low-discrepancy draw).
    let drift: [f64; 3] = std::array::from_fn(|k| {
        let x =
            ((i as f64 + 1.0) * golden * [0.569_840_290_998, 0.754_877_666, 0.341_163_901_914][k])
                .fract();
        1.0 + drifts.gain_drift * (2.0 * x - 1.0)
    });
    cfg.sensor.gain = std::array::from_fn(|k| point.gain[k] * drift[k]);
    cfg.supply.frequency_hz = f;
    cfg.load = motordiag_twin::Load::Constant {
        torque_nm: torque.max(0.0),
    };
    // The log's own unbalance, moved by up to the spread calibration saw between
    // logs (a low-discrepancy draw over the disc: deterministic, no seed needed).
    let (r, phi) = (
        drifts.spread * ((i as f64 * golden * 0.754_877_666).fract()).sqrt(),
        std::f64::consts::TAU * (i as f64 * golden).fract(),
    );
    let (re, im) = (
        u * angle.cos() + r * phi.cos(),
        u * angle.sin() + r * phi.sin(),
    );
    cfg.supply.negative_sequence_fraction = re.hypot(im).min(0.5);
    cfg.supply.negative_sequence_angle_rad = im.atan2(re);
    cfg.fault = *fault;
    if !profile.interference.is_empty() {
        // The recorded residual carries the harmonics, in their recorded phase.
        cfg.supply.harmonics.clear();
    }
    let mut out = simulate(&cfg).map_err(CalibrateError::Twin)?;
    // What the recordings hold beyond the twin.
    let phase0 = drifts.reference_phase[i % points.len()];
    if let Some(seg) =
        profile
            .interference
            .segment(i % points.len(), i / points.len(), out.ia.len(), phase0, f)
    {
        // At a level moved by up to the interference's drift between recordings
        // (another low-discrepancy draw): the lines' amplitudes change from one
        // recording to the next, and the ripple of the Park modulus with them.
        let x = ((i as f64 + 1.0) * golden * 0.438_156_445_2).fract();
        let level = 1.0 + t.interference_drift * (2.0 * x - 1.0);
        for (x, r) in [&mut out.ia, &mut out.ib, &mut out.ic]
            .into_iter()
            .zip(&seg)
        {
            x.iter_mut().zip(r).for_each(|(v, e)| *v += level * e);
        }
    }
    let w = ex
        .windows_for([&out.ia, &out.ib, &out.ic], FeatureSet::Physics)
        .map_err(CalibrateError::TwinResponse)?;
    Ok(w.iter()
        .map(|w| (w.vector(FeatureSet::Physics), w.supply.frequency_hz))
        .collect())
}

/// The training windows as a dataset, each relative to the twin's own healthy mean, and the
/// range of their supply frequencies (Hz).
fn training_dataset(
    runs: &[Run],
    windows: &[RunWindows],
    names: &[String],
) -> Result<(Dataset, f64, f64), CalibrateError> {
    // The twin's own healthy mean, subtracted from every training window.
    let healthy_rows: Vec<&Vec<f64>> = runs
        .iter()
        .zip(windows)
        .filter(|((l, _, _), _)| l.is_healthy())
        .flat_map(|(_, w)| w.iter().map(|(x, _)| x))
        .collect();
    let mut twin_baseline = vec![0.0; names.len()];
    for x in &healthy_rows {
        for (b, v) in twin_baseline.iter_mut().zip(x.iter()) {
            *b += v / healthy_rows.len() as f64;
        }
    }
    let mut class_names: Vec<String> = vec!["healthy".to_string()];
    for (l, _, _) in runs {
        let s = l.to_string();
        if !class_names.contains(&s) {
            class_names.push(s);
        }
    }
    let (mut rows, mut labels, mut groups) = (Vec::new(), Vec::new(), Vec::new());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for ((label, _, group), w) in runs.iter().zip(windows) {
        let class = class_names
            .iter()
            .position(|c| *c == label.to_string())
            .unwrap_or(0);
        for (x, f) in w {
            rows.push(x.iter().zip(&twin_baseline).map(|(v, b)| v - b).collect());
            labels.push(class);
            groups.push(group.clone());
            lo = lo.min(*f);
            hi = hi.max(*f);
        }
    }
    let data = Dataset::new(rows, labels, class_names, groups, names.to_vec())
        .map_err(CalibrateError::Dataset)?;
    Ok((data, lo, hi))
}

/// The trained classifier with what the diagnosis needs of the motor: its measured healthy
/// baseline, its gates, its decision rule and its record; `supply_hz` the training windows'
/// supply range.
fn assemble_model(
    profile: &MotorProfile,
    t: &MotorTraining,
    spec: FeatureSpec,
    model: motordiag_classify::Model,
    (lo, hi): (f64, f64),
) -> Result<DiagnosisModel, CalibrateError> {
    let names = spec.feature_names();
    let baseline: Vec<f64> = names
        .iter()
        .map(|n| {
            profile
                .baseline
                .features
                .iter()
                .find(|f| &f.name == n)
                .map(|f| f.mean)
                .ok_or_else(|| {
                    CalibrateError::Train(TrainProblem::BaselineMissing { feature: n.clone() })
                })
        })
        .collect::<Result<_, _>>()?;
    let meta = ModelMeta {
        features: spec,
        supply_hz_min: lo,
        supply_hz_max: hi,
        healthy_label: Some("healthy".into()),
        sample_rate_hz: Some([profile.sample_rate_hz; 2]),
        baseline: Some(baseline),
        max_residual_rel: profile.max_residual_rel,
        max_zero_sequence_rel: profile.max_zero_sequence_rel,
        voltage_range: None,
        decision: Some(MotorDecision {
            fault_probability: profile.fault_probability.unwrap_or(0.5),
            min_fault_s: t.min_fault_s,
        }),
        // The motor's twin and baseline, for the reports of its logs.
        motor: Some(profile.record(t.profile_name.as_deref())),
    };
    DiagnosisModel::new(model, meta).map_err(CalibrateError::Model)
}
