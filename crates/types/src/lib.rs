//! # motordiag-types: the domain types every crate shares
//!
//! One definition of what the twin, the log, the diagnosis and the tools above them all
//! name, so that no crate converts its own copy into another's:
//!
//! - [`Phase`]: a stator phase, a, b or c, with its index, its magnetic axis and its
//!   name; parsed from `a`, `b`, `c` (any case) and serialised as `"a"`, `"b"`, `"c"`
//!   wherever it is stored (a twin fault's `phase` in a simulation's TOML or JSON, a
//!   verdict's `phase` in the verdict JSON).
//!
//! ## Why a crate of its own
//!
//! The phase is needed by the twin (where a fault sits), by the log (which phase holds a
//! sample that is not finite) and by the diagnosis (a class label and a verdict name the
//! faulted phase). The log is a file format that readers embed without a simulator, and the
//! twin knows nothing of files: neither should depend on the other for one enum. A leaf
//! crate with serde and thiserror alone keeps both where they are (`docs/design.md` §7, "Domain
//! types once"; the crate graph is in the README's layout). Each of those crates re-exports [`Phase`], so a user of one of them names it
//! without a second dependency.
//!
//! ```
//! use motordiag_types::Phase;
//!
//! let b: Phase = "B".parse()?;
//! assert_eq!((b, b.index(), b.name()), (Phase::B, 1, "b"));
//! assert_eq!(serde_json::to_string(&b)?, r#""b""#);
//! assert_eq!(Phase::ALL.map(|p| p.to_string()), ["a", "b", "c"]);
//! assert!("d".parse::<Phase>().is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A stator phase of the star winding. Serialised as `"a"`, `"b"`, `"c"`; displayed the
/// same way.
///
/// The order is a < b < c; the default is a (the α axis), the phase a fault sits on when
/// none is named.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Phase a (the α axis).
    #[default]
    A,
    /// Phase b, axis at +120° (its voltage lags phase a's by 120° on a positive sequence).
    B,
    /// Phase c, axis at −120°.
    C,
}

impl Phase {
    /// All three, in order.
    pub const ALL: [Phase; 3] = [Phase::A, Phase::B, Phase::C];

    /// 0, 1, 2 for a, b, c: the phase's place in `[a, b, c]` arrays.
    pub fn index(self) -> usize {
        match self {
            Phase::A => 0,
            Phase::B => 1,
            Phase::C => 2,
        }
    }

    /// `"a"`, `"b"` or `"c"`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::A => "a",
            Phase::B => "b",
            Phase::C => "c",
        }
    }

    /// Unit vector of the phase's magnetic axis in the αβ plane, `(cos, sin)` of 0, +2π/3,
    /// −2π/3. A phase quantity is the projection of the αβ vector on it.
    pub fn axis(self) -> (f64, f64) {
        let s = 3f64.sqrt() / 2.0;
        match self {
            Phase::A => (1.0, 0.0),
            Phase::B => (-0.5, s),
            Phase::C => (-0.5, -s),
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A phase name other than a, b or c.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{given}` is not a phase; use a, b or c")]
pub struct UnknownPhase {
    /// The text given.
    pub given: String,
}

impl FromStr for Phase {
    type Err = UnknownPhase;

    /// `a`, `b` or `c`, in either case, spaces around ignored.
    fn from_str(s: &str) -> Result<Self, UnknownPhase> {
        match s.trim() {
            "a" | "A" => Ok(Phase::A),
            "b" | "B" => Ok(Phase::B),
            "c" | "C" => Ok(Phase::C),
            _ => Err(UnknownPhase {
                given: s.to_string(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_index_all() {
        for (k, p) in Phase::ALL.into_iter().enumerate() {
            assert_eq!(p.index(), k);
            assert_eq!(p.to_string().parse::<Phase>(), Ok(p));
            assert_eq!(p.name().to_uppercase().parse::<Phase>(), Ok(p));
        }
        assert_eq!(" c ".parse::<Phase>(), Ok(Phase::C));
        let e = "ab".parse::<Phase>().expect_err("not a phase");
        assert_eq!(e.to_string(), "`ab` is not a phase; use a, b or c");
    }

    /// The form every file on disk holds: lowercase names, and nothing else read back.
    #[test]
    fn serde_form_is_lowercase() {
        let json = serde_json::to_string(&Phase::ALL).expect("serialise");
        assert_eq!(json, r#"["a","b","c"]"#);
        let back: [Phase; 3] = serde_json::from_str(&json).expect("deserialise");
        assert_eq!(back, Phase::ALL);
        assert!(serde_json::from_str::<Phase>(r#""A""#).is_err());
    }

    /// The axes are unit vectors 120° apart: they sum to zero.
    #[test]
    fn axes_are_unit_and_balanced() {
        let (mut sx, mut sy) = (0.0, 0.0);
        for p in Phase::ALL {
            let (x, y) = p.axis();
            assert!((x.hypot(y) - 1.0).abs() < 1e-15);
            sx += x;
            sy += y;
        }
        assert!(sx.abs() < 1e-15 && sy.abs() < 1e-15);
    }
}
