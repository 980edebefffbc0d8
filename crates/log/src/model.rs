//! Plain data: the current log, its layouts and field names.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::LogError;

/// Default topic of the phase currents.
pub const DEFAULT_TOPIC: &str = "/motor/currents";
/// Schema name of the per-sample CDR message (ROS 2 style `package/msg/Type`).
pub const SAMPLE_SCHEMA_NAME: &str = "motordiag_msgs/msg/PhaseCurrents";
/// Schema name of the block message.
pub const BLOCK_SCHEMA_NAME: &str = "motordiag_msgs/msg/PhaseCurrentBlock";
/// Title of the per-sample JSON schema.
pub const JSON_SCHEMA_NAME: &str = "motordiag.PhaseCurrents";
/// Channel metadata key holding the nominal sample rate (Rust `f64` display, round-trips).
pub const RATE_KEY: &str = "sample_rate_hz";
/// Field of the block message that carries the sample rate, Hz.
pub const BLOCK_RATE_FIELD: &str = "sample_rate_hz";

/// One of the three phases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Phase a.
    A,
    /// Phase b.
    B,
    /// Phase c.
    C,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::A => "a",
            Phase::B => "b",
            Phase::C => "c",
        })
    }
}

/// An MCAP Metadata record: a name and a map of strings (motor parameters, the simulated
/// condition, software version...).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MetadataRecord {
    /// Record name, e.g. `motor` or `condition`.
    pub name: String,
    /// Key → value, both free text.
    pub entries: BTreeMap<String, String>,
}

/// A uniformly sampled three-phase current log held in memory.
///
/// Sample `i` is taken at `start_time_ns + round(i · 10⁹ / sample_rate_hz)` ns (see
/// [`sample_time_ns`]). Currents are line currents in amperes. The three vectors have one
/// length; [`CurrentLog::check`] verifies that and the rate.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CurrentLog {
    /// Sample rate, Hz (finite, > 0, ≤ 1 GHz so that samples get distinct nanosecond times).
    pub sample_rate_hz: f64,
    /// Time of sample 0, ns (MCAP log time; usually 0 for simulations, epoch time for rigs).
    pub start_time_ns: u64,
    /// Phase a current, A.
    pub ia: Vec<f64>,
    /// Phase b current, A.
    pub ib: Vec<f64>,
    /// Phase c current, A.
    pub ic: Vec<f64>,
    /// Metadata records written with (or read from) the file.
    pub metadata: Vec<MetadataRecord>,
}

impl CurrentLog {
    /// Number of samples per phase (that of `ia`).
    pub fn len(&self) -> usize {
        self.ia.len()
    }

    /// Whether the log holds no samples.
    pub fn is_empty(&self) -> bool {
        self.ia.is_empty()
    }

    /// Duration covered, s: `len / sample_rate_hz` (each sample stands for one period).
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 / self.sample_rate_hz
    }

    /// Checks the invariants: equal lengths and a usable sample rate.
    pub fn check(&self) -> Result<(), LogError> {
        check_rate(self.sample_rate_hz)?;
        check_lengths(&self.ia, &self.ib, &self.ic)
    }

    /// The metadata record called `name`, if any.
    pub fn metadata_record(&self, name: &str) -> Option<&MetadataRecord> {
        self.metadata.iter().find(|m| m.name == name)
    }
}

/// Time of sample `index`, ns: `start_ns + round(index · 10⁹ / sample_rate_hz)`.
///
/// Computed from the index, never accumulated, so it does not drift. `None` on overflow.
pub fn sample_time_ns(start_ns: u64, index: u64, sample_rate_hz: f64) -> Option<u64> {
    let offset = (index as f64 * 1e9 / sample_rate_hz).round();
    if !(0.0..1.8e19).contains(&offset) {
        return None;
    }
    start_ns.checked_add(offset as u64)
}

pub(crate) fn check_rate(sample_rate_hz: f64) -> Result<(), LogError> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 && sample_rate_hz <= 1e9 {
        Ok(())
    } else {
        Err(LogError::InvalidConfig {
            field: "sample_rate_hz",
            reason: format!(
                "is {sample_rate_hz}; it must be finite, > 0 and ≤ 1e9 (one sample per ns)"
            ),
        })
    }
}

pub(crate) fn check_lengths(ia: &[f64], ib: &[f64], ic: &[f64]) -> Result<(), LogError> {
    if ia.len() == ib.len() && ib.len() == ic.len() {
        Ok(())
    } else {
        Err(LogError::LengthMismatch {
            ia: ia.len(),
            ib: ib.len(),
            ic: ic.len(),
        })
    }
}

/// How samples are laid out in MCAP messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// One message per sample, schema encoding `ros2msg`, message encoding `cdr`, three
    /// `float64` fields (the default; Foxglove plots it directly).
    #[default]
    Cdr,
    /// One message per sample, schema encoding `jsonschema`, message encoding `json`.
    Json,
    /// One `cdr` message per block of samples: `float64 sample_rate_hz` and three
    /// `float64[]` sequences (compact and fast; not directly plottable per sample).
    Block,
}

impl Layout {
    /// The lowercase name used on the command line (`cdr`, `json`, `block`).
    pub fn name(self) -> &'static str {
        match self {
            Layout::Cdr => "cdr",
            Layout::Json => "json",
            Layout::Block => "block",
        }
    }
}

impl fmt::Display for Layout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Layout {
    type Err = LogError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "cdr" => Ok(Layout::Cdr),
            "json" => Ok(Layout::Json),
            "block" => Ok(Layout::Block),
            other => Err(LogError::InvalidConfig {
                field: "layout",
                reason: format!("is `{other}`; use cdr, json or block"),
            }),
        }
    }
}

/// Names of the three current fields in a message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FieldNames {
    /// Field of phase a (default `ia`).
    pub ia: String,
    /// Field of phase b (default `ib`).
    pub ib: String,
    /// Field of phase c (default `ic`).
    pub ic: String,
}

impl Default for FieldNames {
    fn default() -> Self {
        Self {
            ia: "ia".to_owned(),
            ib: "ib".to_owned(),
            ic: "ic".to_owned(),
        }
    }
}

impl FieldNames {
    /// The three names in phase order.
    pub fn as_array(&self) -> [&str; 3] {
        [&self.ia, &self.ib, &self.ic]
    }

    /// `ia, ib, ic` for messages.
    pub fn joined(&self) -> String {
        self.as_array().join(", ")
    }

    /// Checks that the names are non-empty, distinct identifiers (letters, digits, `_`,
    /// starting with a letter), as ROS 2 message fields must be.
    pub(crate) fn check(&self) -> Result<(), LogError> {
        let names = self.as_array();
        for name in names {
            let mut chars = name.chars();
            let ok = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
                && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !ok {
                return Err(LogError::InvalidConfig {
                    field: "fields",
                    reason: format!(
                        "contains `{name}`; field names start with a letter and hold only letters, digits and `_`"
                    ),
                });
            }
        }
        if names[0] == names[1] || names[1] == names[2] || names[0] == names[2] {
            return Err(LogError::InvalidConfig {
                field: "fields",
                reason: format!("`{}` repeats a name; the three must differ", self.joined()),
            });
        }
        Ok(())
    }
}
