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
/// Schema name of the per-sample CDR message with phase voltages (`float64 ia, ib, ic, va,
/// vb, vc`); readers that know only the currents read its first three fields.
pub const VOLTAGE_SCHEMA_NAME: &str = "motordiag_msgs/msg/PhaseCurrentsVoltages";
/// Field names of the phase voltages, V.
pub const VOLTAGE_FIELDS: [&str; 3] = ["va", "vb", "vc"];
/// Schema name of the block message.
pub const BLOCK_SCHEMA_NAME: &str = "motordiag_msgs/msg/PhaseCurrentBlock";
/// Title of the per-sample JSON schema.
pub const JSON_SCHEMA_NAME: &str = "motordiag.PhaseCurrents";
/// Channel metadata key holding the nominal sample rate (Rust `f64` display, round-trips).
pub const RATE_KEY: &str = "sample_rate_hz";
/// Field of the block message that carries the sample rate, Hz.
pub const BLOCK_RATE_FIELD: &str = "sample_rate_hz";

/// The phase a non-finite sample names (`motordiag-types`, shared with the twin and the
/// diagnosis).
pub use motordiag_types::Phase;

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
    let offset = round_non_negative(index as f64 * 1e9 / sample_rate_hz);
    if !(0.0..1.8e19).contains(&offset) {
        return None;
    }
    start_ns.checked_add(offset as u64)
}

/// [`sample_time_ns`] for consecutive indices of one stream, with an integer fast path.
///
/// When `f_s` is a whole number of hertz that divides 10⁹ (10 kHz, 25 kHz, 1 MHz...), the
/// period `P = 10⁹ / f_s` is a whole number of ns and, for `index · 10⁹ < 2⁵³`, the f64
/// formula is exact, so `index · P` gives the same time without a division.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SampleClock {
    start_ns: u64,
    sample_rate_hz: f64,
    period_ns: Option<u64>,
}

impl SampleClock {
    /// Largest index for which `index · 10⁹` is exact in f64.
    const EXACT_INDEX: u64 = (1u64 << 53) / 1_000_000_000;

    pub(crate) fn new(start_ns: u64, sample_rate_hz: f64) -> Self {
        let whole = sample_rate_hz.fract() == 0.0 && (1.0..=1e9).contains(&sample_rate_hz);
        let period_ns = whole
            .then_some(sample_rate_hz as u64)
            .filter(|&hz| 1_000_000_000 % hz == 0)
            .map(|hz| 1_000_000_000 / hz);
        Self {
            start_ns,
            sample_rate_hz,
            period_ns,
        }
    }

    /// The times of samples `0..n`, when all of them are whole multiples of an integer
    /// period (what [`time_ns`](Self::time_ns) gives each of them then); `None` otherwise.
    pub(crate) fn exact_times(&self, n: u64) -> Option<impl Iterator<Item = u64>> {
        let p = self.period_ns?;
        let last = n.saturating_sub(1);
        if last > Self::EXACT_INDEX {
            return None;
        }
        self.start_ns.checked_add(last * p)?;
        let start = self.start_ns;
        Some((0..n).map(move |j| start + j * p))
    }

    /// Time of sample `index`, ns, as [`sample_time_ns`] gives it.
    #[inline(always)]
    pub(crate) fn time_ns(&self, index: u64) -> Option<u64> {
        match self.period_ns {
            Some(p) if index <= Self::EXACT_INDEX => self.start_ns.checked_add(index * p),
            _ => sample_time_ns(self.start_ns, index, self.sample_rate_hz),
        }
    }
}

/// `x.round()` for `x ≥ 0` (and NaN), without the libm call that baseline x86-64 (no
/// SSE4.1 `roundsd`) makes for `f64::round`; the writer calls it once per sample.
#[inline(always)]
fn round_non_negative(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer; below it `x - trunc(x)` is exact.
    if x.is_nan() || x >= 4_503_599_627_370_496.0 {
        return x;
    }
    let whole = (x as u64) as f64;
    if x - whole >= 0.5 {
        whole + 1.0
    } else {
        whole
    }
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

#[cfg(test)]
mod tests {
    use super::{round_non_negative, sample_time_ns, SampleClock};

    #[test]
    fn clock_matches_the_formula() {
        // Integer periods (fast path) and others, around the exactness limit and near u64 max.
        let limit = SampleClock::EXACT_INDEX;
        let indices: Vec<u64> = (0..2000)
            .chain(limit - 1000..limit + 1000)
            .chain([u64::MAX / 4, u64::MAX])
            .collect();
        for rate in [
            10_000.0, 25_000.0, 1e9, 1.0, 3.0, 7_000.0, 10_000.5, 48_000.0,
        ] {
            for start in [0u64, 1_700_000_000_000_000_000, u64::MAX - 10] {
                let clock = SampleClock::new(start, rate);
                for &i in &indices {
                    assert_eq!(
                        clock.time_ns(i),
                        sample_time_ns(start, i, rate),
                        "{rate} {i}"
                    );
                }
            }
        }
        assert_eq!(SampleClock::new(0, 10_000.0).period_ns, Some(100_000));
        assert_eq!(SampleClock::new(0, 3.0).period_ns, None);
    }

    #[test]
    fn exact_times_are_the_clock_times_when_given() {
        let limit = SampleClock::EXACT_INDEX;
        for rate in [10_000.0, 1e9, 1.0, 3.0, 10_000.5] {
            for start in [0u64, 1_700_000_000_000_000_000, u64::MAX - 10] {
                let clock = SampleClock::new(start, rate);
                for n in [0u64, 1, 2, 1000, limit + 1, limit + 2] {
                    // Some exactly when every time is on the integer path and fits.
                    let each_exact = clock.period_ns.is_some()
                        && n.saturating_sub(1) <= limit
                        && (0..n).all(|j| clock.time_ns(j).is_some());
                    match clock.exact_times(n) {
                        Some(times) => {
                            assert!(each_exact, "{rate} {start} {n}");
                            let times: Vec<u64> = times.collect();
                            assert_eq!(times.len() as u64, n);
                            for (j, t) in times.iter().enumerate().step_by(997) {
                                assert_eq!(Some(*t), clock.time_ns(j as u64), "{rate} {j}");
                            }
                            assert_eq!(
                                times.last().copied(),
                                n.checked_sub(1).and_then(|j| clock.time_ns(j))
                            );
                        }
                        None => assert!(!each_exact, "{rate} {start} {n}"),
                    }
                }
            }
        }
    }

    #[test]
    fn rounding_matches_f64_round() {
        // Halves, their neighbours, the 2^52 and 2^53 boundaries, and sample-time offsets.
        let mut xs = vec![
            0.0,
            0.5,
            1.5,
            2.5,
            1e15 + 0.5,
            1.8e19,
            f64::MAX,
            f64::INFINITY,
        ];
        for base in [
            0.5f64,
            2.5,
            4_503_599_627_370_495.5,
            9_007_199_254_740_993.0,
        ] {
            xs.extend([base, base.next_up(), base.next_down()]);
        }
        xs.extend((0..10_000u64).map(|i| i as f64 * 1e9 / 12_345.678));
        for x in xs {
            assert_eq!(round_non_negative(x).to_bits(), x.round().to_bits(), "{x}");
        }
        assert!(round_non_negative(f64::NAN).is_nan());
    }
}
