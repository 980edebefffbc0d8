//! The model a diagnosis runs on: a classifier with everything needed to rebuild its
//! features and to know where it may speak.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use motordiag_classify::{Model, ModelFile};
use motordiag_features::{
    FeatureConfig, FeatureExtractor, FeatureSet, NegativeSequenceCircuit, Span,
};
use serde::{Deserialize, Serialize};

use crate::label::ClassLabel;
use crate::DiagnoseError;

/// The built-in model's JSON, trained on twin data (`models/README.md` says how it is
/// rebuilt, byte for byte).
pub const BUILTIN_MODEL_JSON: &str = include_str!("../models/builtin.json");

/// Longest analysis window a model may ask for (s). Longer windows are no diagnosis a motor
/// needs, and their buffers would grow with the input.
pub const MAX_WINDOW_S: f64 = 600.0;

/// Most samples an analysis window may hold (at any sample rate): 2²⁴, 1.7 min at 100 kHz,
/// 400 MB of window buffers at most.
pub const MAX_WINDOW_SAMPLES: usize = 1 << 24;

/// The supply frequencies searched by default (Hz): 50 and 60 Hz mains and the V/f drives
/// that feed motors from a few hertz to twice their rated frequency.
pub const DEFAULT_SUPPLY_RANGE_HZ: (f64, f64) = (5.0, 120.0);

/// What turns a log into feature vectors; stored in the model file, so that prediction
/// rebuilds exactly the training features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// Windowing, frequency estimator, AMI estimator, fault window.
    pub config: FeatureConfig,
    /// Which features form the vector.
    pub set: FeatureSet,
    /// The motor's equivalent circuit, which the voltage features ([`FeatureSet::Voltage`])
    /// need for the healthy negative-sequence current; required for them, unused otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circuit: Option<NegativeSequenceCircuit>,
}

impl FeatureSpec {
    /// The specification of feature set `set` on windows (and hops) of `window_s` seconds,
    /// the supply searched over [`DEFAULT_SUPPLY_RANGE_HZ`], other settings at their
    /// defaults.
    pub fn new(set: FeatureSet, window_s: f64) -> Self {
        let mut spec = FeatureSpec {
            set,
            ..FeatureSpec::default()
        };
        spec.config.window.length = Span::Seconds(window_s);
        spec.config.window.hop = Span::Seconds(window_s);
        (spec.config.freq.min_hz, spec.config.freq.max_hz) = DEFAULT_SUPPLY_RANGE_HZ;
        spec
    }

    /// This specification searching the supply over `lo_hz..=hi_hz`.
    pub fn with_supply_range(mut self, (lo_hz, hi_hz): (f64, f64)) -> Self {
        self.config.freq.min_hz = lo_hz;
        self.config.freq.max_hz = hi_hz;
        self
    }

    /// This specification with the motor's circuit (for [`FeatureSet::Voltage`]).
    pub fn with_circuit(mut self, circuit: NegativeSequenceCircuit) -> Self {
        self.circuit = Some(circuit);
        self
    }

    /// The feature names the set produces under this configuration.
    pub fn feature_names(&self) -> Vec<String> {
        self.set.names(self.config.fault_window.len())
    }

    /// The extractor for logs at `sample_rate_hz`.
    pub fn extractor(&self, sample_rate_hz: f64) -> Result<FeatureExtractor, DiagnoseError> {
        FeatureExtractor::new(&self.config, sample_rate_hz).map_err(|source| DiagnoseError::Setup {
            sample_rate_hz,
            source,
        })
    }
}

/// What a model file stores beside the classifier (as its `feature_config`): the feature
/// specification and the conditions seen in training, outside which a window is
/// "cannot tell".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    /// How feature vectors are built.
    pub features: FeatureSpec,
    /// Lowest estimated supply frequency among the training windows (Hz).
    pub supply_hz_min: f64,
    /// Highest estimated supply frequency among the training windows (Hz).
    pub supply_hz_max: f64,
    /// Label of the healthy class.
    pub healthy_label: Option<String>,
    /// Lowest and highest sample rate of the training logs (Hz), where recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<[f64; 2]>,
    /// The motor's own healthy feature vector (one value per feature), subtracted from every
    /// window's vector before classification, so that the model sees the deviation from
    /// this motor's healthy state (a model trained for one motor, `train --motor`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline: Option<Vec<f64>>,
    /// The largest fit residual (RMS·√2 after the fundamental and its harmonics, worst phase,
    /// relative to the mean fundamental of the three: [`crate::window_residual_rel`]) a
    /// window may show and still be classified: for a model
    /// of one motor, what its own healthy logs showed with a margin (`docs/design.md`
    /// §10.4); absent, the generic limit of [`crate::DiagnoserConfig::max_residual_rel`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_residual_rel: Option<f64>,
    /// The largest zero sequence |I₀|/|I₊| a window may show (its sensors' gain mismatch):
    /// for a model of one motor, what its healthy logs showed with a margin; absent, the
    /// generic [`crate::channels::MAX_ZERO_SEQUENCE_REL`] (`docs/design.md` §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_zero_sequence_rel: Option<f64>,
    /// The voltages of the training windows against their currents (a model trained with
    /// voltages): windows beyond them are not classified (`docs/design.md` §11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub voltage_range: Option<crate::channels::VoltageRange>,
    /// How this model's window probabilities become verdicts, where it was set from the
    /// motor's own healthy logs (a model trained for one motor); absent, the most probable
    /// class and [`DiagnoserConfig::rule`](crate::DiagnoserConfig).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decision: Option<MotorDecision>,
    /// The motor this model was trained for (`train --motor`): its calibrated healthy twin
    /// and healthy baseline, which `report` draws beside a log; absent for a model of twin
    /// data, whose report takes the motor from the log (`docs/design.md` §10.8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<crate::MotorRecord>,
}

/// The decision rule of a model trained for one motor, measured on its healthy logs
/// (`docs/design.md` §10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorDecision {
    /// A window reads fault when the fault classes together have at least this
    /// probability (1 − P(healthy)), in (0, 1); the class is then the most probable fault
    /// class. Set above what the healthy logs left out of training reached.
    pub fault_probability: f64,
    /// A log is flagged when consecutive fault windows cover at least this long (s): a fault
    /// present for that long, switched in and out during the recording.
    pub min_fault_s: f64,
}

/// A model ready to diagnose: a classifier, the features it was trained on, the conditions
/// it has seen, and what its classes mean. Loading checks all of it and says which field is
/// wrong.
#[derive(Debug, Clone)]
pub struct DiagnosisModel {
    file: ModelFile,
    meta: ModelMeta,
    classes: Vec<ClassLabel>,
    healthy: usize,
    source: String,
}

impl DiagnosisModel {
    /// The built-in model: the paper's 500 W twin, 20–60 Hz, sampled at 1–10 kHz, 0.1–1 %
    /// noise, an RBF SVM on the physics features (see `models/README.md`). Parsed once per
    /// process and shared: every call returns the same model.
    pub fn builtin() -> Arc<DiagnosisModel> {
        static BUILTIN: OnceLock<Arc<DiagnosisModel>> = OnceLock::new();
        BUILTIN
            .get_or_init(|| {
                Arc::new(
                    DiagnosisModel::from_json(BUILTIN_MODEL_JSON, "(built-in)")
                        .expect("the built-in model is checked by the crate's tests"),
                )
            })
            .clone()
    }

    /// Parses model-file JSON; `source` names it in errors.
    pub fn from_json(text: &str, source: &str) -> Result<Self, DiagnoseError> {
        let file = ModelFile::from_json(text).map_err(|e| DiagnoseError::ModelFile {
            source_name: source.to_string(),
            source: e,
        })?;
        let meta: ModelMeta = serde_json::from_value(file.feature_config.clone()).map_err(|e| {
            DiagnoseError::ModelMeta {
                source_name: source.to_string(),
                source: e,
            }
        })?;
        // As the TOML files: a key nothing reads is refused (a misspelt field would be
        // ignored, and its default used without a word).
        let input: serde_json::Value =
            serde_json::from_str(text).map_err(|e| DiagnoseError::ModelMeta {
                source_name: source.to_string(),
                source: e,
            })?;
        if let Some(key) = unknown_key(&input, &reread) {
            return Err(DiagnoseError::UnknownKey {
                source_name: source.to_string(),
                key,
            });
        }
        Self::check(file, meta, source)
    }

    /// Reads and checks a model file (any path: `&str`, `String`, `&Path`, `PathBuf`).
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, DiagnoseError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        // A model file is a few MB at most; refuse a device, an endless stream or a huge file.
        const MAX_MODEL_BYTES: u64 = 256 << 20;
        let meta = std::fs::metadata(path).map_err(|source| DiagnoseError::ReadModel {
            path: name.clone(),
            source,
        })?;
        if !meta.is_file() || meta.len() > MAX_MODEL_BYTES {
            return Err(DiagnoseError::BadModel {
                source_name: name,
                field: "(file)",
                reason: if meta.is_file() {
                    format!(
                        "is {} bytes; a model file is at most {MAX_MODEL_BYTES}",
                        meta.len()
                    )
                } else {
                    "is not a regular file".into()
                },
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| DiagnoseError::ReadModel {
            path: name.clone(),
            source,
        })?;
        Self::from_json(&text, &name)
    }

    /// A model from a trained classifier and its metadata (what `train` writes), checked.
    pub fn new(classifier: Model, meta: ModelMeta) -> Result<Self, DiagnoseError> {
        let value = serde_json::to_value(&meta).map_err(|e| DiagnoseError::ModelMeta {
            source_name: "(new)".into(),
            source: e,
        })?;
        Self::check(ModelFile::new(classifier, value), meta, "(new)")
    }

    fn check(file: ModelFile, meta: ModelMeta, source: &str) -> Result<Self, DiagnoseError> {
        let bad = |field: &'static str, reason: String| DiagnoseError::BadModel {
            source_name: source.to_string(),
            field,
            reason,
        };
        let names = file.model.class_names();
        if let Some((i, n)) = names
            .iter()
            .enumerate()
            .find(|(i, n)| names[..*i].contains(n))
        {
            return Err(bad(
                "model.class_names",
                format!(
                    "names {n:?} twice (entries {} and {})",
                    names.iter().position(|x| x == n).unwrap_or(0),
                    i
                ),
            ));
        }
        let classes = names
            .iter()
            .map(|c| c.parse::<ClassLabel>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad("model.class_names", e.to_string()))?;
        let healthy = classes
            .iter()
            .position(ClassLabel::is_healthy)
            .ok_or_else(|| {
                bad(
                    "model.class_names",
                    format!("has no healthy class (classes: {})", names.join(", ")),
                )
            })?;
        if let Some(h) = &meta.healthy_label {
            if h != &names[healthy] {
                return Err(bad(
                    "feature_config.healthy_label",
                    format!("is {h:?}, but the healthy class is {:?}", names[healthy]),
                ));
            }
        }
        let (lo, hi) = (meta.supply_hz_min, meta.supply_hz_max);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(bad(
                "feature_config.supply_hz_min/max",
                format!("must be finite, positive and ordered (found {lo} and {hi})"),
            ));
        }
        if let Some([a, b]) = meta.sample_rate_hz {
            if !(a.is_finite() && b.is_finite() && a > 0.0 && a <= b) {
                return Err(bad(
                    "feature_config.sample_rate_hz",
                    format!("must be finite, positive and ordered (found {a} and {b})"),
                ));
            }
        }
        let window = &meta.features.config.window;
        for (field, span) in [
            (
                "feature_config.features.config.window.length",
                window.length,
            ),
            ("feature_config.features.config.window.hop", window.hop),
        ] {
            match span {
                Span::Seconds(s) if !(s.is_finite() && s > 0.0 && s <= MAX_WINDOW_S) => {
                    return Err(bad(
                        field,
                        format!("must be above 0 and at most {MAX_WINDOW_S} s (found {s} s)"),
                    ));
                }
                Span::Samples(n) if n == 0 || n > MAX_WINDOW_SAMPLES => {
                    return Err(bad(
                        field,
                        format!("must be 1 to {MAX_WINDOW_SAMPLES} samples (found {n})"),
                    ));
                }
                _ => {}
            }
        }
        if meta.features.set.uses_voltages() {
            let field = "feature_config.features.circuit";
            match &meta.features.circuit {
                None => {
                    return Err(bad(
                        field,
                        "is missing: a model on the voltage features needs the motor's equivalent circuit".into(),
                    ))
                }
                Some(c) => c.check().map_err(|e| bad(field, format!("is invalid: {e}")))?,
            }
        }
        if let Some(r) = meta.max_residual_rel {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(
                    "feature_config.max_residual_rel",
                    format!("must be finite and above 0 (found {r})"),
                ));
            }
        }
        if let Some(r) = meta.max_zero_sequence_rel {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(
                    "feature_config.max_zero_sequence_rel",
                    format!("must be finite and above 0 (found {r})"),
                ));
            }
        }
        if let Some(v) = &meta.voltage_range {
            let ok = v.max_unbalance.is_finite()
                && v.max_unbalance >= 0.0
                && v.lag_deg.iter().all(|x| x.is_finite() && x.abs() <= 180.0)
                && v.lag_deg[0] <= v.lag_deg[1]
                && v.admittance_s.is_none_or(|[lo, hi]| {
                    lo.is_finite() && lo > 0.0 && hi.is_finite() && lo <= hi
                });
            if !ok {
                return Err(bad(
                    "feature_config.voltage_range",
                    format!(
                        "must hold a finite max_unbalance >= 0, lag_deg [lo, hi] within -180..180 and admittance_s [lo, hi] above 0 (found {}, [{}, {}] and {:?})",
                        v.max_unbalance, v.lag_deg[0], v.lag_deg[1], v.admittance_s
                    ),
                ));
            }
        }
        if let Some(d) = &meta.decision {
            if !(d.fault_probability > 0.0 && d.fault_probability < 1.0) {
                return Err(bad(
                    "feature_config.decision.fault_probability",
                    format!("must lie in (0, 1) (found {})", d.fault_probability),
                ));
            }
            if !(d.min_fault_s.is_finite() && d.min_fault_s >= 0.0 && d.min_fault_s <= MAX_WINDOW_S)
            {
                return Err(bad(
                    "feature_config.decision.min_fault_s",
                    format!(
                        "must lie in [0, {MAX_WINDOW_S}] s (found {})",
                        d.min_fault_s
                    ),
                ));
            }
        }
        if let Some(m) = &meta.motor {
            m.check(source)?;
        }
        let expected = meta.features.feature_names();
        if let Some(b) = &meta.baseline {
            if b.len() != expected.len() || b.iter().any(|v| !v.is_finite()) {
                return Err(bad(
                    "feature_config.baseline",
                    format!(
                        "must hold {} finite values, one per feature (found {}, {} finite)",
                        expected.len(),
                        b.len(),
                        b.iter().filter(|v| v.is_finite()).count()
                    ),
                ));
            }
        }
        if file.model.feature_names() != expected.as_slice() {
            return Err(bad(
                "model.feature_names",
                format!(
                    "are not the {} features of the feature set {:?} ({} found, first {:?}; expected first {:?})",
                    expected.len(),
                    meta.features.set,
                    file.model.feature_names().len(),
                    file.model.feature_names().first(),
                    expected.first()
                ),
            ));
        }
        Ok(DiagnosisModel {
            file,
            meta,
            classes,
            healthy,
            source: source.to_string(),
        })
    }

    /// This model searching the supply over `lo_hz..=hi_hz` instead of its own range (a
    /// supply inside both ranges is estimated the same; one outside the model's training
    /// range stays "cannot tell"). Errors when the range is not 0 < lo < hi.
    pub fn with_supply_search(mut self, (lo_hz, hi_hz): (f64, f64)) -> Result<Self, DiagnoseError> {
        if !(lo_hz.is_finite() && hi_hz.is_finite() && lo_hz > 0.0 && lo_hz < hi_hz) {
            return Err(DiagnoseError::BadModel {
                source_name: self.source.clone(),
                field: "features.config.freq",
                reason: format!("a supply search range needs 0 < lo < hi (given {lo_hz}:{hi_hz})"),
            });
        }
        self.meta.features.config.freq.min_hz = lo_hz;
        self.meta.features.config.freq.max_hz = hi_hz;
        Ok(self)
    }

    /// The model file as JSON (what `train` writes; pretty, stable field order).
    pub fn to_json(&self) -> Result<String, DiagnoseError> {
        self.file.to_json().map_err(|e| DiagnoseError::ModelFile {
            source_name: self.source.clone(),
            source: e,
        })
    }

    /// Where the model came from (a path, `(built-in)` or `(new)`).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The model file format version.
    pub fn version(&self) -> u64 {
        self.file.format_version
    }

    /// The classifier.
    pub fn classifier(&self) -> &Model {
        &self.file.model
    }

    /// The metadata: features and training conditions.
    pub fn meta(&self) -> &ModelMeta {
        &self.meta
    }

    /// How feature vectors are built.
    pub fn features(&self) -> &FeatureSpec {
        &self.meta.features
    }

    /// The supply frequencies seen in training (Hz): lowest, highest.
    pub fn supply_range_hz(&self) -> (f64, f64) {
        (self.meta.supply_hz_min, self.meta.supply_hz_max)
    }

    /// The sample rates of the training logs (Hz), where the model records them.
    pub fn sample_rate_range_hz(&self) -> Option<(f64, f64)> {
        self.meta.sample_rate_hz.map(|[a, b]| (a, b))
    }

    /// The meaning of each class, in the classifier's class order.
    pub fn classes(&self) -> &[ClassLabel] {
        &self.classes
    }

    /// The class names, in order.
    pub fn class_names(&self) -> &[String] {
        self.file.model.class_names()
    }

    /// Index of the healthy class.
    pub fn healthy_class(&self) -> usize {
        self.healthy
    }

    /// The feature names, in vector order.
    pub fn feature_names(&self) -> &[String] {
        self.file.model.feature_names()
    }

    /// The vector the classifier sees for a window's features: the feature set's vector,
    /// less the motor's healthy baseline where the model has one.
    pub fn classifier_input(&self, f: &motordiag_features::WindowFeatures) -> Vec<f64> {
        let mut x = f.vector(self.meta.features.set);
        if let Some(b) = &self.meta.baseline {
            for (v, b) in x.iter_mut().zip(b) {
                *v -= b;
            }
        }
        x
    }
}

/// A model file's JSON as the model types read and write it back (`None`: it does not parse).
fn reread(value: &serde_json::Value) -> Option<serde_json::Value> {
    let file: ModelFile = serde_json::from_value(value.clone()).ok()?;
    let meta: ModelMeta = serde_json::from_value(file.feature_config.clone()).ok()?;
    let mut out = serde_json::to_value(&file).ok()?;
    out["feature_config"] = serde_json::to_value(&meta).ok()?;
    Some(out)
}

/// The first key of `input` (as `model.classifier.foo`) that the types behind `reread` do
/// not read. A key missing from what they write back is either unknown or a field left out
/// at its default; a value no field could hold tells them apart: a known field refuses it,
/// an unknown key is ignored whatever it holds.
fn unknown_key(
    input: &serde_json::Value,
    reread: &dyn Fn(&serde_json::Value) -> Option<serde_json::Value>,
) -> Option<String> {
    fn walk(
        input: &serde_json::Value,
        out: &serde_json::Value,
        pointer: &str,
        found: &mut dyn FnMut(&str) -> bool,
    ) -> Option<String> {
        match (input, out) {
            (serde_json::Value::Object(i), serde_json::Value::Object(o)) => {
                for (k, v) in i {
                    let p = format!("{pointer}/{}", k.replace('~', "~0").replace('/', "~1"));
                    match o.get(k) {
                        Some(w) => {
                            if let Some(key) = walk(v, w, &p, found) {
                                return Some(key);
                            }
                        }
                        None if !v.is_null() && found(&p) => return Some(p),
                        None => {}
                    }
                }
                None
            }
            (serde_json::Value::Array(i), serde_json::Value::Array(o)) => i
                .iter()
                .zip(o)
                .enumerate()
                .find_map(|(n, (v, w))| walk(v, w, &format!("{pointer}/{n}"), found)),
            _ => None,
        }
    }
    let out = reread(input)?;
    let mut ignored = |pointer: &str| {
        let mut probe = input.clone();
        if let Some(v) = probe.pointer_mut(pointer) {
            *v = serde_json::Value::String("\u{1}no field holds this".into());
        }
        reread(&probe).is_some()
    };
    walk(input, &out, "", &mut ignored).map(|p| {
        p.trim_start_matches('/')
            .split('/')
            .map(|k| k.replace("~1", "/").replace("~0", "~"))
            .collect::<Vec<_>>()
            .join(".")
    })
}
