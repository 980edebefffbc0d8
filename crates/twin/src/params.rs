//! Motor parameters, presets, loads and the fault description.

use serde::{Deserialize, Serialize};

use crate::{Complex64, TwinError};

/// The stator phase, shared with the log and the diagnosis (`motordiag-types`).
pub use motordiag_types::Phase;

/// Per-phase parameters of a star-connected (floating neutral) squirrel-cage induction motor,
/// rotor quantities referred to the stator. Peak, not RMS, voltages throughout.
///
/// Plain data: build it, then call [`MotorParams::check`] once to get a validated [`Motor`].
/// `Default` is the paper's 500 W twin ([`MotorParams::paper_500w`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Stator resistance per phase Rs (Ω), > 0.
    pub stator_resistance_ohm: f64,
    /// Rotor resistance per phase referred to the stator Rr' (Ω), > 0.
    pub rotor_resistance_ohm: f64,
    /// Stator leakage inductance Lls (H), > 0.
    pub stator_leakage_h: f64,
    /// Rotor leakage inductance referred to the stator Llr' (H), > 0.
    pub rotor_leakage_h: f64,
    /// Magnetising inductance Lm (H), > 0.
    pub magnetizing_h: f64,
    /// Pole pairs p (1 for a 2-pole machine), ≥ 1.
    pub pole_pairs: u32,
    /// Moment of inertia of rotor and load J (kg·m²), > 0.
    pub inertia_kg_m2: f64,
    /// Viscous friction B (N·m·s/rad), ≥ 0; friction torque B·ω_m.
    #[serde(default)]
    pub friction_nm_s_per_rad: f64,
    /// Rated phase voltage, peak, line to neutral (V), > 0; sets the V/f ratio.
    pub rated_voltage_peak_v: f64,
    /// Rated supply frequency (Hz), > 0.
    pub rated_frequency_hz: f64,
    /// Per-phase mismatch of the stator windings (inherent asymmetry of a real, healthy
    /// motor). `Default`: a symmetric machine; it is not written to TOML/JSON when zero.
    #[serde(default, skip_serializing_if = "StatorAsymmetry::is_symmetric")]
    pub asymmetry: StatorAsymmetry,
    /// The nameplate's rated operating point, where the parameters came from one
    /// ([`MotorParams::from_nameplate`]); the simulation does not use it, the calibration
    /// compares a fitted load with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rated: Option<RatedPoint>,
}

/// The rated operating point of a nameplate: what the motor draws and delivers at its
/// rated voltage, frequency and load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatedPoint {
    /// Rated shaft torque (N·m).
    pub torque_nm: f64,
    /// Rated line current (A, RMS).
    pub current_a: f64,
    /// Rated speed (rpm).
    pub speed_rpm: f64,
}

/// Per-phase stator mismatch of a healthy motor, relative to the nominal values of
/// [`MotorParams`]: phase `x` (0 = a, 1 = b, 2 = c) has resistance `Rs (1 + resistance_rel[x])`
/// and leakage `Lls (1 + leakage_rel[x])`. Each entry is finite and > −1. All zeros (the
/// default) is the symmetric machine, simulated exactly as without this field. How the αβ
/// model carries the mismatch is in the crate documentation and `docs/design.md`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StatorAsymmetry {
    /// Relative stator-resistance deviation of phases a, b, c (0.02 = 2 % above `Rs`).
    pub resistance_rel: [f64; 3],
    /// Relative stator-leakage deviation of phases a, b, c.
    pub leakage_rel: [f64; 3],
}

impl StatorAsymmetry {
    /// True when every deviation is zero (a symmetric stator).
    pub fn is_symmetric(&self) -> bool {
        self.resistance_rel
            .iter()
            .chain(&self.leakage_rel)
            .all(|&x| x == 0.0)
    }

    fn check(&self) -> Result<(), TwinError> {
        for (name, v) in [
            ("asymmetry.resistance_rel", self.resistance_rel),
            ("asymmetry.leakage_rel", self.leakage_rel),
        ] {
            for x in v {
                // Beyond +1 a phase's resistance or leakage is more than twice the mean: not an
                // asymmetry but another winding (or an edit gone wrong).
                if !(x.is_finite() && x > -1.0 && x <= 1.0) {
                    return Err(TwinError::InvalidParameter {
                        name,
                        value: x,
                        requirement: "each entry must lie in (-1, 1] (a deviation from the phases' mean, -100 % to +100 %)",
                    });
                }
            }
        }
        Ok(())
    }
}

impl Default for MotorParams {
    fn default() -> Self {
        Self::paper_500w()
    }
}

impl MotorParams {
    /// The paper's own twin: the 500 W preset of the Şahin–Bayazit–Keysan Simulink model
    /// (Rs 2.3 Ω, Rr' 3.1 Ω, Lls 5 mH, Llr' 1 mH, Lm 90 mH, 1 pole pair, J 0.005 kg·m²,
    /// 80 V peak phase voltage at 50 Hz).
    pub fn paper_500w() -> Self {
        Self {
            stator_resistance_ohm: 2.3,
            rotor_resistance_ohm: 3.1,
            stator_leakage_h: 5e-3,
            rotor_leakage_h: 1e-3,
            magnetizing_h: 90e-3,
            pole_pairs: 1,
            inertia_kg_m2: 0.005,
            friction_nm_s_per_rad: 0.0,
            rated_voltage_peak_v: 80.0,
            rated_frequency_hz: 50.0,
            asymmetry: StatorAsymmetry::default(),
            rated: None,
        }
    }

    /// The ABB 2.2 kW, 400 V (line, RMS), 50 Hz, 4-pole motor used as an example by public
    /// simulators: Rs 3.7 Ω, Rr' 2.296 Ω, Lls = Llr' = 10.7 mH, Lm 234.2 mH, J 0.0155 kg·m²;
    /// rated 14.6 N·m at 1436 rpm. Phase peak voltage 400·√2/√3 ≈ 326.6 V.
    pub fn abb_2k2() -> Self {
        Self {
            stator_resistance_ohm: 3.7,
            rotor_resistance_ohm: 2.296,
            stator_leakage_h: 10.7e-3,
            rotor_leakage_h: 10.7e-3,
            magnetizing_h: 234.2e-3,
            pole_pairs: 2,
            inertia_kg_m2: 0.0155,
            friction_nm_s_per_rad: 0.0,
            rated_voltage_peak_v: 400.0 * std::f64::consts::SQRT_2 / 3f64.sqrt(),
            rated_frequency_hz: 50.0,
            asymmetry: StatorAsymmetry::default(),
            rated: None,
        }
    }

    /// Parses parameters from TOML text (field names as in this struct).
    pub fn from_toml_str(text: &str) -> Result<Self, TwinError> {
        toml::from_str(text).map_err(|e| TwinError::Parse {
            format: "TOML",
            source: std::sync::Arc::new(e),
        })
    }

    /// Parses parameters from JSON text (field names as in this struct).
    pub fn from_json_str(text: &str) -> Result<Self, TwinError> {
        serde_json::from_str(text).map_err(|e| TwinError::Parse {
            format: "JSON",
            source: std::sync::Arc::new(e),
        })
    }

    /// Validates the parameters once and precomputes the derived inductances.
    pub fn check(&self) -> Result<Motor, TwinError> {
        positive("stator_resistance_ohm", self.stator_resistance_ohm)?;
        positive("rotor_resistance_ohm", self.rotor_resistance_ohm)?;
        positive("stator_leakage_h", self.stator_leakage_h)?;
        positive("rotor_leakage_h", self.rotor_leakage_h)?;
        positive("magnetizing_h", self.magnetizing_h)?;
        if self.pole_pairs == 0 {
            return Err(TwinError::InvalidParameter {
                name: "pole_pairs",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        positive("inertia_kg_m2", self.inertia_kg_m2)?;
        non_negative("friction_nm_s_per_rad", self.friction_nm_s_per_rad)?;
        positive("rated_voltage_peak_v", self.rated_voltage_peak_v)?;
        positive("rated_frequency_hz", self.rated_frequency_hz)?;
        self.asymmetry.check()?;
        let r_phase = self
            .asymmetry
            .resistance_rel
            .map(|x| self.stator_resistance_ohm * (1.0 + x));
        let l_phase = self
            .asymmetry
            .leakage_rel
            .map(|x| self.stator_leakage_h * (1.0 + x));
        let mean = |v: [f64; 3]| (v[0] + v[1] + v[2]) / 3.0;
        let rs = self.stator_resistance_ohm * (1.0 + mean(self.asymmetry.resistance_rel));
        let lls = self.stator_leakage_h * (1.0 + mean(self.asymmetry.leakage_rel));
        let ls = lls + self.magnetizing_h;
        let lr = self.rotor_leakage_h + self.magnetizing_h;
        let asym = (!self.asymmetry.is_symmetric())
            .then(|| Asymmetric::new(r_phase, l_phase, self.magnetizing_h, lr));
        Ok(Motor {
            params: self.clone(),
            rs,
            lls,
            r_phase,
            l_phase,
            ls,
            lr,
            det: ls * lr - self.magnetizing_h * self.magnetizing_h,
            inv_det: 1.0 / (ls * lr - self.magnetizing_h * self.magnetizing_h),
            asym,
        })
    }
}

/// Validated motor parameters with derived quantities. Obtain it from [`MotorParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    params: MotorParams,
    /// Mean stator resistance over the phases (Ω); `Rs` for a symmetric stator.
    pub(crate) rs: f64,
    /// Mean stator leakage over the phases (H); `Lls` for a symmetric stator.
    pub(crate) lls: f64,
    /// Stator resistance of phases a, b, c (Ω).
    pub(crate) r_phase: [f64; 3],
    /// Stator leakage of phases a, b, c (H).
    pub(crate) l_phase: [f64; 3],
    /// Ls = Lls + Lm (H).
    pub(crate) ls: f64,
    /// Lr = Llr + Lm (H).
    pub(crate) lr: f64,
    /// Ls·Lr − Lm² (H²), > 0.
    pub(crate) det: f64,
    /// 1 / det (1/H²).
    pub(crate) inv_det: f64,
    /// The αβ matrices of an asymmetric stator; `None` when symmetric.
    pub(crate) asym: Option<Asymmetric>,
}

/// The αβ images of a star winding's per-phase stator resistance and leakage,
/// `R_αβ = T diag(R_a, R_b, R_c) T⁺` (T the amplitude-invariant Clarke matrix, T⁺ its
/// inverse on zero-sum vectors; exact because the floating neutral forces i_a + i_b + i_c = 0
/// and T removes the neutral-point voltage), the same for the leakage, and the inverse of the
/// stator block of the inductance matrix after eliminating the rotor derivative. Derivation in
/// `docs/design.md` §1.9.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Asymmetric {
    /// R_αβ (Ω), symmetric 2×2.
    pub(crate) r: [[f64; 2]; 2],
    /// (L_σ,αβ + Lm I − Lm²/Lr I)⁻¹ (1/H).
    pub(crate) s_inv: [[f64; 2]; 2],
    /// Complex negative-sequence parts `R₂`, `L₂` of the mismatch: the traceless part of a
    /// symmetric 2×2 matrix `A` acts on `z = x_α + j x_β` as `A₂ z̄`,
    /// `A₂ = (A_αα − A_ββ)/2 + j A_αβ = (A_a + a² A_b + a A_c)/3`, a = e^{j2π/3}.
    pub(crate) r2: Complex64,
    pub(crate) l2: Complex64,
}

/// `T diag(x) T⁺` for the amplitude-invariant Clarke transform.
pub(crate) fn clarke_diag(x: [f64; 3]) -> [[f64; 2]; 2] {
    let [a, b, c] = x;
    let off = (c - b) / (2.0 * 3f64.sqrt());
    [
        [2.0 / 3.0 * (a + 0.25 * (b + c)), off],
        [off, 0.5 * (b + c)],
    ]
}

fn negative_part(m: [[f64; 2]; 2]) -> Complex64 {
    Complex64::new(0.5 * (m[0][0] - m[1][1]), m[0][1])
}

impl Asymmetric {
    fn new(r_phase: [f64; 3], l_phase: [f64; 3], lm: f64, lr: f64) -> Self {
        let r = clarke_diag(r_phase);
        let l = clarke_diag(l_phase);
        let d = lm - lm * lm / lr;
        let s = [[l[0][0] + d, l[0][1]], [l[1][0], l[1][1] + d]];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        Self {
            r,
            s_inv: [
                [s[1][1] / det, -s[0][1] / det],
                [-s[1][0] / det, s[0][0] / det],
            ],
            r2: negative_part(r),
            l2: negative_part(l),
        }
    }
}

impl Motor {
    /// The validated parameters.
    pub fn params(&self) -> &MotorParams {
        &self.params
    }

    /// Stator self inductance Ls = Lls + Lm (H).
    pub fn stator_inductance_h(&self) -> f64 {
        self.ls
    }

    /// Rotor self inductance Lr = Llr' + Lm (H).
    pub fn rotor_inductance_h(&self) -> f64 {
        self.lr
    }

    /// Pole pairs as a float.
    pub(crate) fn p(&self) -> f64 {
        f64::from(self.params.pole_pairs)
    }
}

/// Mechanical load on the shaft. `Default` is the paper's fan, T_L = ω_m / 400.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Load {
    /// Fan-like load T_L = k·ω_m (N·m), k ≥ 0 in N·m·s/rad.
    Fan {
        /// k (N·m·s/rad).
        coefficient_nm_s_per_rad: f64,
    },
    /// Constant torque T_L (N·m), ≥ 0.
    Constant {
        /// T_L (N·m).
        torque_nm: f64,
    },
}

impl Default for Load {
    fn default() -> Self {
        Load::Fan {
            coefficient_nm_s_per_rad: 1.0 / 400.0,
        }
    }
}

impl Load {
    /// A fan through a given operating point: k = torque / speed.
    pub fn fan_through(torque_nm: f64, speed_rpm: f64) -> Self {
        Load::Fan {
            coefficient_nm_s_per_rad: torque_nm / (speed_rpm * std::f64::consts::PI / 30.0),
        }
    }

    /// The ABB 2.2 kW preset's rated load as a fan: 14.6 N·m at 1436 rpm.
    pub fn abb_2k2_rated_fan() -> Self {
        Self::fan_through(14.6, 1436.0)
    }

    /// Load torque (N·m) at mechanical speed `speed_rad_s`.
    pub fn torque_nm(&self, speed_rad_s: f64) -> f64 {
        match *self {
            Load::Fan {
                coefficient_nm_s_per_rad: k,
            } => k * speed_rad_s,
            Load::Constant { torque_nm } => torque_nm,
        }
    }

    pub(crate) fn check(&self) -> Result<(), TwinError> {
        match *self {
            Load::Fan {
                coefficient_nm_s_per_rad,
            } => non_negative("load.coefficient_nm_s_per_rad", coefficient_nm_s_per_rad),
            Load::Constant { torque_nm } => non_negative("load.torque_nm", torque_nm),
        }
    }
}

/// Stator inter-turn short circuit: a fraction μ of one phase's turns shorted through r_f,
/// optionally switched in at a given time. `Default` is the healthy machine (μ = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fault {
    /// μ, fraction of the faulted phase's turns in the shorted section, in [0, 1];
    /// 0 = healthy.
    pub fraction: f64,
    /// r_f, resistance of the short (Ω), ≥ 0; `f64::INFINITY` is an open circuit (healthy).
    pub resistance_ohm: f64,
    /// The faulted phase (default a).
    #[serde(default)]
    pub phase: Phase,
    /// Clock time the short appears (s), finite and ≥ 0: before it the fault loop carries no
    /// current, at it the loop starts from i_f = 0 (a switch closing). `None` (default): the
    /// fault has been there all along (a steady start includes its steady fault current).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub onset_s: Option<f64>,
}

impl Default for Fault {
    fn default() -> Self {
        Self::healthy()
    }
}

impl Fault {
    /// No fault (μ = 0; r_f = 0.2 Ω is kept only as the value a later μ would use).
    pub fn healthy() -> Self {
        Self {
            fraction: 0.0,
            resistance_ohm: 0.2,
            phase: Phase::A,
            onset_s: None,
        }
    }

    /// A fault of `fraction` μ through `resistance_ohm` on `phase`, present from the start.
    pub fn on(phase: Phase, fraction: f64, resistance_ohm: f64) -> Self {
        Self {
            fraction,
            resistance_ohm,
            phase,
            onset_s: None,
        }
    }

    /// True when the fault loop carries no current (μ = 0 or r_f = ∞).
    pub fn is_healthy(&self) -> bool {
        self.fraction == 0.0 || self.resistance_ohm == f64::INFINITY
    }

    /// μ' = μ(1 − 2μ/3), the fraction that scales the fault loop's own impedance.
    pub fn effective_fraction(&self) -> f64 {
        self.fraction * (1.0 - 2.0 * self.fraction / 3.0)
    }

    pub(crate) fn check(&self) -> Result<(), TwinError> {
        let mu = self.fraction;
        if !(0.0..=1.0).contains(&mu) {
            return Err(TwinError::InvalidParameter {
                name: "fault.fraction",
                value: mu,
                requirement: "must be in [0, 1] (0 = healthy)",
            });
        }
        if self.resistance_ohm.is_nan() || self.resistance_ohm < 0.0 {
            return Err(TwinError::InvalidParameter {
                name: "fault.resistance_ohm",
                value: self.resistance_ohm,
                requirement: "must be >= 0 (infinity = open circuit)",
            });
        }
        if let Some(t) = self.onset_s {
            non_negative("fault.onset_s", t)?;
        }
        Ok(())
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), TwinError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TwinError::InvalidParameter {
            name,
            value,
            requirement: "must be positive and finite",
        })
    }
}

pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<(), TwinError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(TwinError::InvalidParameter {
            name,
            value,
            requirement: "must be finite and >= 0",
        })
    }
}
