//! The motor a model was trained for: its calibrated healthy twin and its healthy baseline,
//! carried in the model file so that a report of a log draws this motor beside it, not a
//! generic one (`docs/design.md` §10.8).

use motordiag_twin::SimConfig;
use serde::{Deserialize, Serialize};

use crate::DiagnoseError;

/// Mean and standard deviation of one feature over a motor's healthy windows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureStats {
    /// Feature name ([`motordiag_features::FeatureSet::Physics`] names).
    pub name: String,
    /// Mean.
    pub mean: f64,
    /// Standard deviation over all healthy windows (n − 1).
    pub std: f64,
    /// Standard deviation of the per-log means (n − 1; 0 with one log): how far one
    /// recording's healthy state sits from another's.
    #[serde(default)]
    pub std_between_logs: f64,
}

/// The distribution of the physics features on the motor's own healthy windows: what
/// "healthy" looks like for this motor, asymmetry, sensors and supply included.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    /// Healthy windows measured.
    pub windows: usize,
    /// Per feature.
    pub features: Vec<FeatureStats>,
}

impl Baseline {
    /// The statistics of feature `name`, if measured.
    pub fn feature(&self, name: &str) -> Option<&FeatureStats> {
        self.features.iter().find(|f| f.name == name)
    }
}

/// A calibrated motor as a report needs it (what `train --motor` records in its model, and
/// `report --motor PROFILE` reads from the profile): the healthy twin of this motor and its
/// healthy baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorRecord {
    /// The profile it comes from (its path as given), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<String>,
    /// The motor's healthy twin at its calibrated operating point: its circuit, the mean
    /// fitted load, the common equivalent supply unbalance, the supply harmonics, the
    /// current sensors' gains (the current scale included, so the twin's currents are in
    /// the recordings' units) and offsets. A report runs it at the log's estimated supply
    /// frequency, sample rate and length, with its own noise seed.
    pub twin: SimConfig,
    /// The motor's healthy baseline (the physics features of its healthy windows).
    pub baseline: Baseline,
}

impl MotorRecord {
    /// Checks what a hand edit of a model file could break: the twin through the twin's own
    /// checks, the baseline's numbers finite (spreads at least 0); the error names the field.
    pub(crate) fn check(&self, source: &str) -> Result<(), DiagnoseError> {
        let bad = |reason: String| DiagnoseError::BadModel {
            source_name: source.to_string(),
            field: "feature_config.motor",
            reason,
        };
        motordiag_twin::Simulation::new(&self.twin)
            .map_err(|e| bad(format!("twin is refused by the twin: {e}")))?;
        let spread_ok = |v: f64| v.is_finite() && v >= 0.0;
        for (i, f) in self.baseline.features.iter().enumerate() {
            if !(f.mean.is_finite() && spread_ok(f.std) && spread_ok(f.std_between_logs)) {
                return Err(bad(format!(
                    "baseline.features[{i}] ({:?}) needs a finite mean and spreads at least 0 \
                     (found {}, {} and {})",
                    f.name, f.mean, f.std, f.std_between_logs
                )));
            }
        }
        Ok(())
    }
}
