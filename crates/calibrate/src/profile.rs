//! The calibrated motor: a twin of this motor and its healthy baseline, as a TOML file.

use motordiag_twin::{Harmonic, Load, MotorParams, SensorModel, SimConfig, Supply};
use serde::{Deserialize, Serialize};

use crate::CalibrateError;

/// Mean and standard deviation of one feature over the healthy windows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureStats {
    /// Feature name ([`motordiag_features::FeatureSet::Physics`] names).
    pub name: String,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (n − 1).
    pub std: f64,
}

/// The distribution of the physics features on the motor's own healthy windows: what
/// "healthy" looks like for this motor, asymmetry, sensors and supply included.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Baseline {
    /// Healthy windows measured.
    pub windows: usize,
    /// Per feature.
    pub features: Vec<FeatureStats>,
}

/// How well the fit reproduces the healthy logs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct FitSummary {
    /// Gauss–Newton iterations.
    pub iterations: usize,
    /// RMS of the phasor residual after the fit, relative to the mean current amplitude.
    pub residual_rel: f64,
    /// Measured negative-to-positive sequence ratio |I−|/|I+| (mean over logs).
    pub measured_negative_sequence: f64,
    /// The calibrated twin's |I−|/|I+| (mean over logs).
    pub fitted_negative_sequence: f64,
    /// Whether the magnetising inductance was refitted (an unloaded motor drawing less than
    /// the nameplate's no-load current).
    pub magnetizing_refitted: bool,
}

/// A motor calibrated from its healthy logs: its twin and its healthy baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorProfile {
    /// The motor's parameters, its inherent stator asymmetry included.
    pub motor: MotorParams,
    /// The supply frequency of the healthy logs (Hz, mean).
    pub supply_hz: f64,
    /// The sample rate of the healthy logs (Hz).
    pub sample_rate_hz: f64,
    /// The load torque found per healthy log (N·m); [`MotorProfile::sim_config`] runs at
    /// their mean.
    pub load_torque_nm: Vec<f64>,
    /// The supply frequency per healthy log (Hz), beside `load_torque_nm`.
    #[serde(default)]
    pub supply_hz_per_log: Vec<f64>,
    /// The current sensors: per-phase gains and offsets, noise.
    pub sensor: SensorModel,
    /// Supply voltage harmonics (fractions of the fundamental, phases).
    pub harmonics: Vec<Harmonic>,
    /// The features of the healthy windows.
    pub baseline: Baseline,
    /// How well the fit reproduces the logs.
    pub fit: FitSummary,
}

impl MotorProfile {
    /// The load the twin runs at: constant torque at the mean fitted torque.
    pub fn load(&self) -> Load {
        let n = self.load_torque_nm.len().max(1) as f64;
        Load::Constant {
            torque_nm: self.load_torque_nm.iter().sum::<f64>() / n,
        }
    }

    /// A healthy twin run of this motor (`duration_s` long, noise from `seed`); callers set
    /// the fault, the supply frequency or the duration on the result.
    pub fn sim_config(&self, duration_s: f64, seed: u64) -> SimConfig {
        SimConfig {
            motor: self.motor.clone(),
            supply: Supply {
                frequency_hz: self.supply_hz,
                harmonics: self.harmonics.clone(),
                ..Supply::default()
            },
            load: self.load(),
            sensor: SensorModel {
                seed,
                ..self.sensor
            },
            duration_s,
            sample_rate_hz: self.sample_rate_hz,
            ..SimConfig::default()
        }
    }

    /// The operating points of the healthy logs: (supply Hz, load torque N·m) per log.
    pub fn operating_points(&self) -> Vec<(f64, f64)> {
        self.load_torque_nm
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                (
                    self.supply_hz_per_log
                        .get(i)
                        .copied()
                        .unwrap_or(self.supply_hz),
                    t,
                )
            })
            .collect()
    }

    /// Parses a profile (TOML).
    pub fn from_toml_str(text: &str) -> Result<Self, CalibrateError> {
        toml::from_str(text).map_err(CalibrateError::Parse)
    }

    /// The profile as TOML.
    pub fn to_toml_string(&self) -> Result<String, CalibrateError> {
        toml::to_string(self).map_err(CalibrateError::Write)
    }
}
