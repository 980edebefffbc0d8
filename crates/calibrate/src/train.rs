//! A model for this motor: a twin dataset at the calibrated motor's supply, sample rate,
//! load, sensors, asymmetry, harmonics and noise, with faults on every phase, and a
//! classifier trained on it that sees each window relative to the motor's healthy baseline.

use motordiag_classify::{ClassifierConfig, Dataset};
use motordiag_diagnose::{ClassLabel, DiagnosisModel, FeatureSpec, ModelMeta, Phase};
use motordiag_features::{FeatureExtractor, FeatureSet};
use motordiag_twin::{simulate, Fault};
use rayon::prelude::*;

use crate::profile::MotorProfile;
use crate::CalibrateError;

/// The grid of twin runs a motor's model is trained on.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorTraining {
    /// Fault severities, % of one phase's turns.
    pub severities_pct: Vec<f64>,
    /// Fault resistances in multiples of the motor's stator resistance.
    pub resistances_rel: Vec<f64>,
    /// Faulted phases.
    pub phases: Vec<Phase>,
    /// Runs (seeds) per condition; healthy runs get this many per fault resistance.
    pub seeds: u64,
    /// Seconds per run.
    pub duration_s: f64,
    /// Analysis window (s).
    pub window_s: f64,
    /// Supply frequencies searched (Hz).
    pub supply_range_hz: (f64, f64),
    /// The classifier.
    pub classifier: ClassifierConfig,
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
            supply_range_hz: motordiag_diagnose::DEFAULT_SUPPLY_RANGE_HZ,
            classifier: ClassifierConfig::default_for(motordiag_classify::ClassifierKind::Svm),
        }
    }
}

fn twin_phase(p: Phase) -> motordiag_twin::Phase {
    match p {
        Phase::A => motordiag_twin::Phase::A,
        Phase::B => motordiag_twin::Phase::B,
        Phase::C => motordiag_twin::Phase::C,
    }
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
    // The baseline was measured on the calibration's 1 s windows.
    if t.window_s != 1.0 {
        return Err(CalibrateError::Train(format!(
            "the motor's healthy baseline was measured on 1 s windows; train with --window-s 1 (not {})",
            t.window_s
        )));
    }
    let rs = profile.motor.stator_resistance_ohm;
    // Every run at one of the healthy logs' operating points, in turn.
    let points = profile.operating_points();
    if points.is_empty() {
        return Err(CalibrateError::Train(
            "the profile holds no operating point".into(),
        ));
    }
    // (label, fault, group) per run.
    let mut runs: Vec<(ClassLabel, Fault, String)> = Vec::new();
    for seed in 0..t.seeds * t.resistances_rel.len().max(1) as u64 {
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
                    let fault = Fault::on(twin_phase(phase), sev / 100.0, rf * rs);
                    runs.push((label, fault, format!("{label}_rf{rf}_s{seed}")));
                }
            }
        }
    }
    let spec =
        FeatureSpec::new(FeatureSet::Physics, t.window_s).with_supply_range(t.supply_range_hz);
    let ex = FeatureExtractor::new(&spec.config, profile.sample_rate_hz)
        .map_err(|source| CalibrateError::Features { log: 0, source })?;
    let windows: Vec<Vec<(Vec<f64>, f64)>> = runs
        .par_iter()
        .enumerate()
        .map(
            |(i, (_, fault, _))| -> Result<Vec<(Vec<f64>, f64)>, CalibrateError> {
                let mut cfg = profile.sim_config(t.duration_s, 1000 + i as u64);
                let (f, torque) = points[i % points.len()];
                cfg.supply.frequency_hz = f;
                cfg.load = motordiag_twin::Load::Constant {
                    torque_nm: torque.max(0.0),
                };
                cfg.fault = *fault;
                let out = simulate(&cfg).map_err(CalibrateError::Twin)?;
                let w = ex
                    .windows_for([&out.ia, &out.ib, &out.ic], FeatureSet::Physics)
                    .map_err(|source| CalibrateError::Features { log: i, source })?;
                Ok(w.iter()
                    .map(|w| (w.vector(FeatureSet::Physics), w.supply.frequency_hz))
                    .collect())
            },
        )
        .collect::<Result<_, _>>()?;
    // The twin's own healthy mean, subtracted from every training window.
    let healthy_rows: Vec<&Vec<f64>> = runs
        .iter()
        .zip(&windows)
        .filter(|((l, _, _), _)| l.is_healthy())
        .flat_map(|(_, w)| w.iter().map(|(x, _)| x))
        .collect();
    let names = spec.feature_names();
    let mut twin_baseline = vec![0.0; names.len()];
    for x in &healthy_rows {
        for (b, v) in twin_baseline.iter_mut().zip(x.iter()) {
            *b += v / healthy_rows.len() as f64;
        }
    }
    let mut class_names: Vec<String> = vec!["healthy".to_string()];
    for (l, _, _) in &runs {
        let s = l.to_string();
        if !class_names.contains(&s) {
            class_names.push(s);
        }
    }
    let (mut rows, mut labels, mut groups) = (Vec::new(), Vec::new(), Vec::new());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for ((label, _, group), w) in runs.iter().zip(&windows) {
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
    let data = Dataset::new(rows, labels, class_names, groups, names.clone())
        .map_err(|e| CalibrateError::Train(e.to_string()))?;
    let model = t
        .classifier
        .fit(&data)
        .map_err(|e| CalibrateError::Train(e.to_string()))?;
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
                    CalibrateError::Train(format!(
                        "the profile's healthy baseline has no feature {n:?}; calibrate again"
                    ))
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
    };
    DiagnosisModel::new(model, meta).map_err(|e| CalibrateError::Train(e.to_string()))
}
