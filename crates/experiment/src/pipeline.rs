//! The composition of the crates: log → windows → feature vectors → dataset → model, with
//! the feature specification that a model file carries.

use std::path::{Path, PathBuf};

use motordiag_classify::{ClassifierConfig, ClassifierKind, Dataset};
use motordiag_diagnose::{read_log, DiagnosisModel, FeatureSpec, ModelMeta};
use motordiag_features::{
    FeatureConfig, FeatureExtractor, FeatureSet, NegativeSequenceCircuit, SpeedRipple,
    WindowFeatures, WindowStream,
};
use motordiag_log::{CurrentLog, ReadOutcome};
use motordiag_twin::{Load, MotorParams};
use rayon::prelude::*;

use crate::condition::{LoadSpec, MotorSpec, CONDITION_RECORD, MOTOR_RECORD};
use crate::error::Result;
use crate::manifest::Manifest;
use crate::{ExperimentError, Progress};

/// The feature extractor for logs at `sample_rate_hz`.
fn extractor(config: &FeatureConfig, sample_rate_hz: f64) -> Result<FeatureExtractor> {
    FeatureExtractor::new(config, sample_rate_hz).map_err(|source| ExperimentError::Extractor {
        sample_rate_hz,
        source,
    })
}

/// The feature sets and their command-line names (`ami` is the paper's).
pub const FEATURE_SETS: [(FeatureSet, &str); 5] = [
    (FeatureSet::Ami, "ami"),
    (FeatureSet::AmiRipple, "ami+ripple"),
    (FeatureSet::Physics, "physics"),
    (FeatureSet::All, "all"),
    (FeatureSet::Voltage, "voltage"),
];

/// The voltage features' circuit of a motor: the per-phase T circuit with the phase means of
/// the stator resistance and leakage (as the twin's positive- and negative-sequence
/// circuits), and the 2f speed ripple of its inertia, its friction and the slope of `load`
/// (`docs/design.md` §9.3).
///
/// # Errors
/// Motor parameters out of the twin's range.
pub fn motor_circuit(
    params: &MotorParams,
    load: &Load,
) -> Result<NegativeSequenceCircuit, motordiag_twin::TwinError> {
    let motor = params.check()?;
    let mean = |v: [f64; 3]| (v[0] + v[1] + v[2]) / 3.0;
    let lm = params.magnetizing_h;
    let slope = match *load {
        Load::Fan {
            coefficient_nm_s_per_rad,
        } => coefficient_nm_s_per_rad,
        Load::Constant { .. } => 0.0,
    };
    Ok(NegativeSequenceCircuit {
        stator_resistance_ohm: params.stator_resistance_ohm
            * (1.0 + mean(params.asymmetry.resistance_rel)),
        stator_leakage_h: motor.stator_inductance_h() - lm,
        magnetizing_h: lm,
        rotor_resistance_ohm: params.rotor_resistance_ohm,
        rotor_leakage_h: motor.rotor_inductance_h() - lm,
        speed_ripple: Some(SpeedRipple {
            pole_pairs: params.pole_pairs,
            inertia_kg_m2: params.inertia_kg_m2,
            damping_nm_s_per_rad: slope + params.friction_nm_s_per_rad,
        }),
        asymmetry: [0.0; 2],
    })
}

/// The circuit of the motor a log was recorded on, from the log's `motor` Metadata record
/// (the twin's parameters, as `simulate` and `dataset` write them) and the load of its
/// `condition` record (the motor's default fan when absent). `path` names the log in errors.
pub fn log_circuit(log: &CurrentLog, path: &Path) -> Result<NegativeSequenceCircuit> {
    let record = |name: &str| log.metadata.iter().find(|r| r.name == name);
    let Some(motor) = record(MOTOR_RECORD) else {
        return Err(ExperimentError::NoMotorRecord {
            path: path.to_path_buf(),
            record: MOTOR_RECORD,
        });
    };
    let object: serde_json::Map<String, serde_json::Value> = motor
        .entries
        .iter()
        .map(|(k, v)| {
            let value = serde_json::from_str(v).unwrap_or(serde_json::Value::String(v.clone()));
            (k.clone(), value)
        })
        .collect();
    let params: MotorParams =
        serde_json::from_value(serde_json::Value::Object(object)).map_err(|source| {
            ExperimentError::LogMotorParams {
                path: path.to_path_buf(),
                source,
            }
        })?;
    let spec = MotorSpec {
        name: "(log)".into(),
        params,
        installation: None,
    };
    let load = match record(CONDITION_RECORD).and_then(|r| r.entries.get("load")) {
        Some(l) => l
            .parse::<LoadSpec>()
            .map_err(|source| ExperimentError::LogLoad {
                path: path.to_path_buf(),
                source: Box::new(source),
            })?
            .resolve(&spec),
        None => spec.default_load(),
    };
    motor_circuit(&spec.params, &load).map_err(|source| ExperimentError::LogMotor {
        path: path.to_path_buf(),
        source,
    })
}

/// Features of every window of a log read with its voltages, each with the voltage features
/// against `circuit`; the AMI as `set` needs it. Refuses a log without voltages, naming
/// `path`.
pub fn log_windows_with_voltages(
    log: &ReadOutcome,
    config: &FeatureConfig,
    circuit: &NegativeSequenceCircuit,
    set: FeatureSet,
    path: &Path,
) -> Result<Vec<WindowFeatures>> {
    let Some([va, vb, vc]) = &log.voltages else {
        return Err(ExperimentError::NoVoltages {
            path: path.to_path_buf(),
        });
    };
    let l = &log.log;
    let ex = extractor(config, l.sample_rate_hz)?;
    let windows = ex
        .windows_with_voltages([&l.ia, &l.ib, &l.ic], [va, vb, vc], circuit, set)
        .map_err(|e| extracting(path, e.into()))?;
    if windows.is_empty() {
        let short = too_short(l.len() as u64, l.sample_rate_hz, ex.window_len());
        return Err(extracting(path, short));
    }
    Ok(windows)
}

/// [`manifest_windows_rates`] with the voltage features: every log must have voltages and a
/// motor record; each log's windows are extracted against its own motor's circuit
/// ([`log_circuit`]), returned per log. `set` decides whether the AMI is computed too.
pub fn manifest_windows_voltages(
    manifest: &Manifest,
    config: &FeatureConfig,
    set: FeatureSet,
    progress: &dyn Progress,
) -> Result<(Vec<LogFeatures>, Vec<f64>, Vec<NegativeSequenceCircuit>)> {
    progress.start("features", manifest.entries.len() as u64);
    let out = manifest
        .entries
        .par_iter()
        .map(|e| -> Result<(LogFeatures, f64, NegativeSequenceCircuit)> {
            let path = manifest.resolve(e);
            let log = read_log(&path)?;
            let circuit = log_circuit(&log.log, &path)?;
            let windows = log_windows_with_voltages(&log, config, &circuit, set, &path)?;
            progress.inc();
            Ok((windows, log.log.sample_rate_hz, circuit))
        })
        .collect::<Result<Vec<_>>>();
    progress.finish();
    let mut logs = Vec::new();
    let mut rates = Vec::new();
    let mut circuits = Vec::new();
    for (l, r, c) in out? {
        logs.push(l);
        rates.push(r);
        circuits.push(c);
    }
    Ok((logs, rates, circuits))
}

/// The error of a log at `path` whose features could not be extracted, for `cause`.
fn extracting(path: &Path, cause: ExperimentError) -> ExperimentError {
    ExperimentError::ExtractFeatures {
        path: path.to_path_buf(),
        source: Box::new(cause),
    }
}

/// The name of a feature set, as in [`FEATURE_SETS`].
pub fn feature_set_name(set: FeatureSet) -> &'static str {
    FEATURE_SETS
        .iter()
        .find(|(s, _)| *s == set)
        .map_or("ami", |(_, n)| n)
}

/// Features of every window of a log. The errors do not name the log: a caller that knows
/// its path says so ([`ExperimentError::ExtractFeatures`]).
pub fn log_windows(log: &CurrentLog, config: &FeatureConfig) -> Result<Vec<WindowFeatures>> {
    let ex = extractor(config, log.sample_rate_hz)?;
    let windows = ex.windows([&log.ia, &log.ib, &log.ic])?;
    if windows.is_empty() {
        return Err(too_short(
            log.len() as u64,
            log.sample_rate_hz,
            ex.window_len(),
        ));
    }
    Ok(windows)
}

/// The error of a log of `samples` at `fs` shorter than one window of `window_len` samples.
pub fn too_short(samples: u64, fs: f64, window_len: usize) -> ExperimentError {
    ExperimentError::TooShort {
        samples,
        sample_rate_hz: fs,
        window_len,
    }
}

/// The feature windows of the log at `path` with `spec`, and its sample rate: streamed when
/// the log declares its rate, read whole otherwise.
///
/// # Errors
/// An unreadable log, a failed window (with its start sample), a log shorter than a window.
pub fn file_windows(path: &Path, spec: &FeatureSpec) -> Result<(Vec<WindowFeatures>, f64)> {
    let mut windows = Vec::new();
    let mut stream: Option<WindowStream> = None;
    let mut batch = |fs: f64, phases: [&[f64]; 3]| -> Result<()> {
        let s = match &mut stream {
            Some(s) => s,
            None => stream.insert(spec.extractor(fs)?.stream(spec.set).parallel(true)),
        };
        for w in s.push(phases)? {
            windows.push(w.outcome.map_err(|source| ExperimentError::WindowAt {
                start_sample: w.start_sample as u64,
                source,
            })?);
        }
        Ok(())
    };
    // The file's refusals come as they are; the windows' errors say which file.
    let streamed = motordiag_diagnose::file::stream_batches(path, |fs, phases| {
        batch(fs, phases).map_err(|e| ExperimentError::Analyse {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    })?;
    match streamed {
        Some(s) if windows.is_empty() => {
            let window_len = spec.extractor(s.sample_rate_hz)?.window_len();
            Err(too_short(s.samples, s.sample_rate_hz, window_len))
        }
        Some(s) => Ok((windows, s.sample_rate_hz)),
        None => {
            let read = read_log(path)?;
            let windows = log_windows(&read.log, &spec.config).map_err(|e| extracting(path, e))?;
            Ok((windows, read.log.sample_rate_hz))
        }
    }
}

/// The per-window features of one log.
pub type LogFeatures = Vec<WindowFeatures>;

/// Reads every log of a manifest and extracts its windows, in parallel; `progress` hears of
/// each log as it is done. Element `i` holds the windows of manifest entry `i`.
pub fn manifest_windows(
    manifest: &Manifest,
    config: &FeatureConfig,
    progress: &dyn Progress,
) -> Result<Vec<LogFeatures>> {
    Ok(manifest_windows_rates(manifest, config, progress)?.0)
}

/// [`manifest_windows`], and the sample rate of each log.
pub fn manifest_windows_rates(
    manifest: &Manifest,
    config: &FeatureConfig,
    progress: &dyn Progress,
) -> Result<(Vec<LogFeatures>, Vec<f64>)> {
    progress.start("features", manifest.entries.len() as u64);
    let out = manifest
        .entries
        .par_iter()
        .map(|e| -> Result<(LogFeatures, f64)> {
            let path = manifest.resolve(e);
            let log = read_log(&path)?;
            let windows = log_windows(&log.log, config).map_err(|e| extracting(&path, e))?;
            progress.inc();
            Ok((windows, log.log.sample_rate_hz))
        })
        .collect::<Result<Vec<_>>>();
    progress.finish();
    Ok(out?.into_iter().unzip())
}

/// One row of a dataset: which log and window it came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowOrigin {
    /// Manifest entry.
    pub entry: usize,
    /// Window within the log.
    pub window: usize,
}

/// Builds the classifier's dataset from extracted windows: one row per window, label and
/// group from the manifest, classes in [`Manifest::class_names`] order.
pub fn build_dataset(
    manifest: &Manifest,
    logs: &[LogFeatures],
    set: FeatureSet,
) -> Result<(Dataset, Vec<RowOrigin>)> {
    let class_names = manifest.class_names();
    let mut features = Vec::new();
    let mut labels = Vec::new();
    let mut groups = Vec::new();
    let mut origins = Vec::new();
    let mut names = None;
    for (entry, windows) in logs.iter().enumerate() {
        let e = &manifest.entries[entry];
        let label = class_names
            .iter()
            .position(|c| *c == e.label)
            .ok_or_else(|| ExperimentError::LabelMissing {
                label: e.label.clone(),
            })?;
        for (window, win) in windows.iter().enumerate() {
            if names.is_none() {
                names = Some(set.names(win.ami.values.len()));
            }
            features.push(win.vector(set));
            labels.push(label);
            groups.push(e.group.clone());
            origins.push(RowOrigin { entry, window });
        }
    }
    let data = Dataset::new(
        features,
        labels,
        class_names,
        groups,
        names.unwrap_or_default(),
    )
    .map_err(ExperimentError::Dataset)?;
    Ok((data, origins))
}

/// The metadata of a model trained on `logs` (windows of logs sampled at `sample_rates_hz`)
/// with `features`: the supply frequencies and sample rates seen.
pub fn model_meta(
    features: FeatureSpec,
    logs: &[LogFeatures],
    sample_rates_hz: &[f64],
    class_names: &[String],
) -> ModelMeta {
    let range = |x: &mut dyn Iterator<Item = f64>| {
        x.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
            (a.min(f), b.max(f))
        })
    };
    let (lo, hi) = range(
        &mut logs
            .iter()
            .flat_map(|l| l.iter().map(|w| w.supply.frequency_hz)),
    );
    let (flo, fhi) = range(&mut sample_rates_hz.iter().copied());
    ModelMeta {
        features,
        supply_hz_min: lo,
        supply_hz_max: hi,
        healthy_label: class_names.iter().find(|c| *c == "healthy").cloned(),
        sample_rate_hz: (flo <= fhi).then_some([flo, fhi]),
        baseline: None,
        max_residual_rel: None,
        max_zero_sequence_rel: None,
        voltage_range: motordiag_diagnose::channels::VoltageRange::of(logs.iter().flatten()),
        decision: None,
        motor: None,
    }
}

/// The feature specification for a set and window length, checked.
pub fn feature_spec(set: FeatureSet, window_s: f64) -> Result<FeatureSpec> {
    if !(window_s.is_finite() && window_s > 0.0 && window_s <= motordiag_diagnose::MAX_WINDOW_S) {
        return Err(ExperimentError::WindowLength {
            window_s,
            max_s: motordiag_diagnose::MAX_WINDOW_S,
        });
    }
    Ok(FeatureSpec::new(set, window_s))
}

/// The default configuration of a classifier, seeded.
pub fn classifier_config(kind: ClassifierKind, seed: u64) -> ClassifierConfig {
    let mut cfg = ClassifierConfig::default_for(kind);
    if let ClassifierConfig::Svm(svm) = &mut cfg {
        svm.seed = seed;
    }
    cfg
}

/// What to train: one classifier on the logs of a manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainConfig {
    /// The dataset's manifest.csv (path,label[,group,...]).
    pub manifest: PathBuf,
    /// Feature set.
    pub features: FeatureSet,
    /// Classifier.
    pub classifier: ClassifierKind,
    /// Window length and hop (s).
    pub window_s: f64,
    /// Supply frequencies searched, (LO, HI) in Hz.
    pub supply_range_hz: (f64, f64),
    /// Seed of the inner cross-validation.
    pub seed: u64,
}

/// Trains a model from a manifest; `progress` hears of each log's features.
///
/// # Errors
/// An unreadable manifest or log, a log too short for a window, a classifier that fails.
pub fn train(args: &TrainConfig, progress: &dyn Progress) -> Result<DiagnosisModel> {
    let manifest = Manifest::read(&args.manifest)?;
    let spec = feature_spec(args.features, args.window_s)?.with_supply_range(args.supply_range_hz);
    let (logs, rates, spec) = if spec.set.uses_voltages() {
        let (logs, rates, circuits) =
            manifest_windows_voltages(&manifest, &spec.config, spec.set, progress)?;
        let Some(&first) = circuits.first() else {
            return Err(ExperimentError::NoLogsListed {
                path: args.manifest.clone(),
            });
        };
        if let Some(i) = circuits.iter().position(|c| *c != first) {
            return Err(ExperimentError::DifferentMotors {
                first: manifest.resolve(&manifest.entries[0]),
                other: manifest.resolve(&manifest.entries[i]),
            });
        }
        (logs, rates, spec.with_circuit(first))
    } else {
        let (logs, rates) = manifest_windows_rates(&manifest, &spec.config, progress)?;
        (logs, rates, spec)
    };
    let (data, _) = build_dataset(&manifest, &logs, spec.set)?;
    let model = classifier_config(args.classifier, args.seed)
        .fit(&data)
        .map_err(ExperimentError::Train)?;
    let meta = model_meta(spec, &logs, &rates, data.class_names());
    DiagnosisModel::new(model, meta).map_err(ExperimentError::CheckModel)
}
