//! Class labels: healthy, or a fault with its severity and (where known) its phase. Built
//! and parsed here only, so that a dataset's labels and a model's classes always agree.

use std::fmt;
use std::str::FromStr;

use crate::DiagnoseError;

/// The faulted phase a label names (`motordiag-types`, shared with the twin and the log).
pub use motordiag_types::Phase;

/// The meaning of a class: `healthy`, or a stator inter-turn fault with its severity (the
/// percentage of one phase's turns shorted, `mu5`) and its phase where the label names it
/// (`b:mu20`). `fault` and `b:fault` are faults of unstated severity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClassLabel {
    /// No fault.
    Healthy,
    /// A stator inter-turn fault.
    Fault {
        /// The faulted phase, when the label names it.
        phase: Option<Phase>,
        /// Shorted turns in % of one phase's turns, when the label states it.
        severity_pct: Option<f64>,
    },
}

impl ClassLabel {
    /// The label of a twin condition: healthy for `fault_fraction` = 0, else the fault with
    /// its severity (fraction × 100 %) on `phase` (`None`: unstated).
    pub fn from_fraction(fault_fraction: f64, phase: Option<Phase>) -> Self {
        if fault_fraction == 0.0 {
            ClassLabel::Healthy
        } else {
            ClassLabel::Fault {
                phase,
                severity_pct: Some(fault_fraction * 100.0),
            }
        }
    }

    /// Whether this is the healthy class.
    pub fn is_healthy(&self) -> bool {
        matches!(self, ClassLabel::Healthy)
    }

    /// The faulted phase, if a fault label names one.
    pub fn phase(&self) -> Option<Phase> {
        match self {
            ClassLabel::Healthy => None,
            ClassLabel::Fault { phase, .. } => *phase,
        }
    }

    /// The severity in % of one phase's turns, if a fault label states it.
    pub fn severity_pct(&self) -> Option<f64> {
        match self {
            ClassLabel::Healthy => None,
            ClassLabel::Fault { severity_pct, .. } => *severity_pct,
        }
    }
}

impl fmt::Display for ClassLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClassLabel::Healthy => f.write_str("healthy"),
            ClassLabel::Fault {
                phase,
                severity_pct,
            } => {
                if let Some(p) = phase {
                    write!(f, "{p}:")?;
                }
                match severity_pct {
                    Some(s) => write!(f, "mu{}", motordiag_features::trim_float(*s)),
                    None => f.write_str("fault"),
                }
            }
        }
    }
}

impl FromStr for ClassLabel {
    type Err = DiagnoseError;

    /// Parses `healthy`, `mu<percent>`, `fault`, each fault optionally behind a phase and a
    /// colon (`b:mu20`, `c:fault`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |reason| DiagnoseError::BadLabel {
            label: s.to_string(),
            reason,
        };
        let t = s.trim();
        if t == "healthy" {
            return Ok(ClassLabel::Healthy);
        }
        let (phase, rest) = match t.split_once(':') {
            Some((p, rest)) => (
                Some(p.parse::<Phase>().map_err(|_| bad(LABEL_FORMS))?),
                rest,
            ),
            None => (None, t),
        };
        let severity_pct = if rest == "fault" {
            None
        } else {
            let pct = rest
                .strip_prefix("mu")
                .and_then(|p| p.parse::<f64>().ok())
                .ok_or_else(|| bad(LABEL_FORMS))?;
            if !(pct > 0.0 && pct <= 100.0) {
                return Err(bad(
                    "the severity must be above 0 and at most 100 % of the turns",
                ));
            }
            Some(pct)
        };
        Ok(ClassLabel::Fault {
            phase,
            severity_pct,
        })
    }
}

const LABEL_FORMS: &str =
    "a class label is healthy, mu<percent of one phase's turns> (mu5) or fault, a fault optionally behind its phase (b:mu20, c:fault)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip_and_parse_their_parts() {
        for s in [
            "healthy", "mu0.5", "mu5", "mu10", "b:mu20", "c:fault", "fault", "a:mu0.25",
        ] {
            let l: ClassLabel = s.parse().expect(s);
            assert_eq!(l.to_string(), s);
        }
        let l: ClassLabel = "b:mu20".parse().expect("label");
        assert_eq!(l.phase(), Some(Phase::B));
        assert_eq!(l.severity_pct(), Some(20.0));
        assert_eq!(ClassLabel::from_fraction(0.005, None).to_string(), "mu0.5");
        assert_eq!(
            ClassLabel::from_fraction(0.0, Some(Phase::C)).to_string(),
            "healthy"
        );
        assert_eq!(
            ClassLabel::from_fraction(0.2, Some(Phase::C)).to_string(),
            "c:mu20"
        );
        for bad in ["", "mu", "mu-1", "mu200", "d:mu5", "sick", "b:"] {
            let e = bad.parse::<ClassLabel>().unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")), "{e}");
        }
    }
}
