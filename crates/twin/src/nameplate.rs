//! A motor from its nameplate: the rated-point method.

use std::f64::consts::{PI, SQRT_2, TAU};

use serde::{Deserialize, Serialize};

use crate::params::positive;
use crate::{Complex64, Load, MotorParams, RatedPoint, StatorAsymmetry, TwinError};

/// How the stator winding is connected to the three lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Connection {
    /// Star (Y): the twin's own topology.
    #[default]
    Star,
    /// Delta (Δ): the twin uses the equivalent star (same line voltage and current, a third
    /// of the delta phase impedance).
    Delta,
}

/// The rating plate of a three-phase squirrel-cage induction motor, as printed (RMS values,
/// line quantities). See [`MotorParams::from_nameplate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nameplate {
    /// Rated shaft power (kW), > 0.
    pub power_kw: f64,
    /// Rated line-to-line voltage, RMS (V), > 0 (for a 230/400 V Δ/Y plate: the voltage of
    /// the connection given in `connection`).
    pub voltage_v: f64,
    /// Rated line current, RMS (A), > 0.
    pub current_a: f64,
    /// Rated speed (rpm), below synchronous speed.
    pub speed_rpm: f64,
    /// Rated supply frequency (Hz), > 0.
    pub supply_hz: f64,
    /// Number of poles (2, 4, 6...); `None`: inferred from the rated speed as the pole count
    /// whose synchronous speed is the nearest above it.
    #[serde(default)]
    pub poles: Option<u32>,
    /// Winding connection (default star).
    #[serde(default)]
    pub connection: Connection,
    /// Rated power factor cos φ in (0, 1]; used only when `efficiency` is not given.
    #[serde(default)]
    pub power_factor: Option<f64>,
    /// Rated efficiency in (0, 1); `None`: from `power_factor` when given, else the IE3
    /// minimum of IEC 60034-30-1 for the power (4-pole, 50 Hz table).
    #[serde(default)]
    pub efficiency: Option<f64>,
    /// Moment of inertia of the rotor (kg·m²), from the catalogue; `None`: a rough size fit
    /// (see [`MotorParams::from_nameplate`]).
    #[serde(default)]
    pub inertia_kg_m2: Option<f64>,
}

/// Total leakage reactance `X_ls + X_lr` in per unit of the rated impedance `V_ph / I`: a
/// typical value for NEMA design B / IEC design N motors.
pub const LEAKAGE_PU: f64 = 0.15;

/// Stator share of the total leakage reactance, NEMA design B (IEEE Std 112, the empirical
/// split of the locked-rotor reactance: 0.4 stator, 0.6 rotor).
pub const STATOR_LEAKAGE_SHARE: f64 = 0.4;

/// Kilowatts per (mechanical) horsepower, as US nameplates rate power: 745.699872 W.
pub const KW_PER_HP: f64 = 0.745_699_872;

/// The rated slips a nameplate may state, (0.1 %, 15 %): squirrel-cage motors run at 0.5-4 %
/// above a few kW and up to about 10-13 % at a hundred watts; a plate outside this range
/// holds a wrong speed, frequency or pole count.
pub const RATED_SLIP_RANGE: (f64, f64) = (0.001, 0.15);

/// The lowest rated power factor or efficiency a plate may imply (0.3): below it the power,
/// voltage and current cannot belong to one motor (small motors reach 0.5-0.7).
pub const MIN_RATED_PF_ETA: f64 = 0.3;

/// How far the rated power may lie from `√3 V I cos φ η` when the plate states both the
/// power factor and the efficiency: within a factor 1.5 either way (real plates agree to a
/// few percent up to about 20 %).
pub const MAX_POWER_RATIO: f64 = 1.5;

/// IE3 minimum efficiencies of IEC 60034-30-1:2014, 4-pole, 50 Hz: (kW, %).
const IE3_4POLE: [(f64, f64); 29] = [
    (0.12, 64.8),
    (0.18, 69.9),
    (0.20, 71.1),
    (0.25, 74.3),
    (0.37, 77.3),
    (0.40, 78.0),
    (0.55, 80.8),
    (0.75, 82.5),
    (1.1, 84.1),
    (1.5, 85.3),
    (2.2, 86.7),
    (3.0, 87.7),
    (4.0, 88.6),
    (5.5, 89.6),
    (7.5, 90.4),
    (11.0, 91.4),
    (15.0, 92.1),
    (18.5, 92.6),
    (22.0, 93.0),
    (30.0, 93.6),
    (37.0, 93.9),
    (45.0, 94.2),
    (55.0, 94.6),
    (75.0, 95.0),
    (90.0, 95.2),
    (110.0, 95.4),
    (132.0, 95.6),
    (160.0, 95.8),
    (200.0, 96.0),
];

/// The IE3 minimum efficiency (IEC 60034-30-1, 4-pole, 50 Hz) at `power_kw`, interpolated
/// linearly in log(power) and held constant outside 0.12–200 kW.
pub fn ie3_efficiency(power_kw: f64) -> f64 {
    let t = &IE3_4POLE;
    if power_kw <= t[0].0 {
        return t[0].1 / 100.0;
    }
    for w in t.windows(2) {
        let ((p0, e0), (p1, e1)) = (w[0], w[1]);
        if power_kw <= p1 {
            let x = (power_kw / p0).ln() / (p1 / p0).ln();
            return (e0 + x * (e1 - e0)) / 100.0;
        }
    }
    t[t.len() - 1].1 / 100.0
}

/// `x` in percent, to 3 significant digits.
fn pct(x: f64) -> String {
    trim3(100.0 * x)
}

/// `x` to 3 significant digits, without trailing zeros (error messages).
fn trim3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    trim(format!("{x:.digits$}").parse().unwrap_or(x))
}

/// `x` as printed, without a trailing `.0`.
fn trim(x: f64) -> String {
    let t = format!("{x}");
    t.strip_suffix(".0").map(str::to_string).unwrap_or(t)
}

fn inconsistent(reason: String) -> TwinError {
    TwinError::InconsistentNameplate { reason }
}

impl Nameplate {
    fn check(&self) -> Result<(), TwinError> {
        positive("nameplate.power_kw", self.power_kw)?;
        positive("nameplate.voltage_v", self.voltage_v)?;
        positive("nameplate.current_a", self.current_a)?;
        positive("nameplate.speed_rpm", self.speed_rpm)?;
        positive("nameplate.supply_hz", self.supply_hz)?;
        if let Some(p) = self.poles {
            if p < 2 || p % 2 != 0 {
                return Err(TwinError::InvalidParameter {
                    name: "nameplate.poles",
                    value: f64::from(p),
                    requirement: "must be an even number >= 2",
                });
            }
        }
        if let Some(pf) = self.power_factor {
            if !(pf > 0.0 && pf <= 1.0) {
                return Err(TwinError::InvalidParameter {
                    name: "nameplate.power_factor",
                    value: pf,
                    requirement: "must be in (0, 1]",
                });
            }
        }
        if let Some(eta) = self.efficiency {
            if !(eta > 0.0 && eta < 1.0) {
                return Err(TwinError::InvalidParameter {
                    name: "nameplate.efficiency",
                    value: eta,
                    requirement: "must be in (0, 1)",
                });
            }
        }
        if let Some(j) = self.inertia_kg_m2 {
            positive("nameplate.inertia_kg_m2", j)?;
        }
        Ok(())
    }

    /// Pole pairs: `poles / 2`, or the largest p whose synchronous speed `60 f / p` is above
    /// the rated speed.
    pub fn pole_pairs(&self) -> Result<u32, TwinError> {
        self.check()?;
        let p = match self.poles {
            Some(poles) => poles / 2,
            None => {
                let p = (60.0 * self.supply_hz / self.speed_rpm).floor();
                if !(1.0..=1000.0).contains(&p) {
                    return Err(inconsistent(format!(
                        "rated speed {} rpm is at or above the 2-pole synchronous speed {} rpm",
                        self.speed_rpm,
                        60.0 * self.supply_hz
                    )));
                }
                p as u32
            }
        };
        Ok(p)
    }

    /// Synchronous speed `60 f / p` (rpm).
    pub fn synchronous_speed_rpm(&self) -> Result<f64, TwinError> {
        Ok(60.0 * self.supply_hz / f64::from(self.pole_pairs()?))
    }

    /// Rated slip `(n_s − n) / n_s`, inside [`RATED_SLIP_RANGE`] (a speed at or above the
    /// synchronous one, or too far below it, is an error naming the speed, frequency and
    /// poles).
    pub fn rated_slip(&self) -> Result<f64, TwinError> {
        let p = self.pole_pairs()?;
        let ns = self.synchronous_speed_rpm()?;
        let s = (ns - self.speed_rpm) / ns;
        let (lo, hi) = RATED_SLIP_RANGE;
        if !(s > lo && s < hi) {
            let what = if s <= 0.0 {
                format!("at or above it (slip {} %)", pct(s))
            } else {
                format!(
                    "{} % below it (slip), outside {}-{} %",
                    pct(s),
                    pct(lo),
                    pct(hi)
                )
            };
            return Err(inconsistent(format!(
                "rated speed {} rpm, supply {} Hz and {} poles disagree: the synchronous speed is \
                 {} rpm, so the rated speed is {what}; check the speed, frequency and poles",
                self.speed_rpm,
                self.supply_hz,
                2 * p,
                trim(ns)
            )));
        }
        Ok(s)
    }

    /// The rated efficiency the circuit is fitted to: `P / P_in` ([`Nameplate::input_power_w`]:
    /// the plate's, else implied by its power factor, else the IE3 minimum).
    pub fn rated_efficiency(&self) -> Result<f64, TwinError> {
        Ok(1000.0 * self.power_kw / self.input_power_w()?)
    }

    /// The rated power factor the circuit is fitted to: `P_in / (√3 V I)` (the plate's when it
    /// gives no efficiency, else implied by the efficiency).
    pub fn rated_power_factor(&self) -> Result<f64, TwinError> {
        Ok(self.input_power_w()? / (3f64.sqrt() * self.voltage_v * self.current_a))
    }

    /// Whether the power, voltage, current, power factor and efficiency can belong to one
    /// motor: the power factor and efficiency the circuit would take (given or implied) are
    /// at least [`MIN_RATED_PF_ETA`], and when the plate gives both, its power lies within
    /// [`MAX_POWER_RATIO`] of `√3 V I cos φ η`. The error names the numbers that disagree.
    pub fn check_power(&self) -> Result<(), TwinError> {
        let s_kva = 3f64.sqrt() * self.voltage_v * self.current_a / 1000.0;
        let given = format!(
            "rated power {} kW, {} V and {} A (apparent power {} kVA)",
            trim(self.power_kw),
            trim(self.voltage_v),
            trim(self.current_a),
            trim3(s_kva)
        );
        if let (Some(pf), Some(eta)) = (self.power_factor, self.efficiency) {
            let implied = s_kva * pf * eta;
            let ratio = self.power_kw / implied;
            if !(1.0 / MAX_POWER_RATIO..=MAX_POWER_RATIO).contains(&ratio) {
                return Err(inconsistent(format!(
                    "{given} disagree with power factor {pf} and efficiency {eta}: \
                     √3·V·I·pf·η = {} kW, {} times the rated power; check the power (kW or hp), \
                     voltage and current",
                    trim3(implied),
                    trim3(1.0 / ratio)
                )));
            }
        }
        let eta = self.rated_efficiency()?;
        let pf = self.rated_power_factor()?;
        let low = |x: f64| x < MIN_RATED_PF_ETA;
        if low(pf) || low(eta) {
            let (what, value, from) = if low(pf) {
                let from = if self.power_factor.is_some() {
                    "as given"
                } else if self.efficiency.is_some() {
                    "implied by the given efficiency"
                } else {
                    "implied by the IE3 efficiency for the power"
                };
                ("power factor", pf, from)
            } else {
                ("efficiency", eta, "implied by the given power factor")
            };
            return Err(inconsistent(format!(
                "{given} cannot belong to one motor: they leave {what} {} ({from}), below \
                 {MIN_RATED_PF_ETA}; check the power (kW or hp), voltage and current",
                trim3(value)
            )));
        }
        Ok(())
    }

    /// Rated torque `P / ω_m` (N·m).
    pub fn rated_torque_nm(&self) -> Result<f64, TwinError> {
        self.check()?;
        Ok(1000.0 * self.power_kw / (self.speed_rpm * PI / 30.0))
    }

    /// The rated load: a constant torque `P / ω_m`.
    pub fn rated_load(&self) -> Result<Load, TwinError> {
        Ok(Load::Constant {
            torque_nm: self.rated_torque_nm()?,
        })
    }

    /// Electrical input power at the rated point (W): `P / η` with the given efficiency,
    /// else `√3 V I cos φ` with the given power factor, else `P / η_IE3(P)`.
    pub fn input_power_w(&self) -> Result<f64, TwinError> {
        self.check()?;
        let p = 1000.0 * self.power_kw;
        Ok(match (self.efficiency, self.power_factor) {
            (Some(eta), _) => p / eta,
            (None, Some(pf)) => 3f64.sqrt() * self.voltage_v * self.current_a * pf,
            (None, None) => p / ie3_efficiency(self.power_kw),
        })
    }
}

impl MotorParams {
    /// Equivalent-circuit parameters of the motor on `plate`, by the rated-point method: the
    /// T circuit is fitted so that, at the rated slip and rated voltage, it draws exactly
    /// the rated current and input power and delivers the rated torque.
    ///
    /// 1. Star equivalent (a delta winding is replaced by the star with the same line
    ///    voltage and current): `V_ph = V/√3`, line current `I`.
    /// 2. Pole pairs and slip from the speed ([`Nameplate::pole_pairs`]); rated torque
    ///    `T = P/ω_m`; air-gap power `P_ag = T ω_s = P/(1 − s)`.
    /// 3. Input power ([`Nameplate::input_power_w`]) and reactive power
    ///    `Q = √((√3 V I)² − P_in²)`: the per-phase input impedance `Z = (P_in + jQ)/(3 I²)`.
    /// 4. `Rs = (P_in − P_ag)/(3 I²)`: the twin has no iron-loss branch and no friction, so
    ///    the stator resistance carries all losses but the rotor copper loss `s P_ag`
    ///    (an effective resistance, above the DC value of the winding).
    /// 5. Leakage: total `X_ls + X_lr = 0.15 pu` of `V_ph/I` ([`LEAKAGE_PU`]), split 40/60
    ///    as for NEMA design B in IEEE Std 112 ([`STATOR_LEAKAGE_SHARE`]).
    /// 6. Magnetising reactance and rotor resistance in closed form from what remains of Z
    ///    after `Rs + jX_ls`, the parallel of `jX_m` and `Rr/s + jX_lr`: with
    ///    `G + jB = 1/(Z − Rs − jX_ls)` the rotor branch has admittance `G − jy`,
    ///    `y = (1 − √(1 − 4 X_lr² G²))/(2 X_lr)` (the small-reactance root), so
    ///    `1/X_m = −B − y` (the reactive power left for magnetising after the leakage) and
    ///    `Rr = s G/(G² + y²)`.
    /// 7. Inertia from the plate when given, else the rough size fit of 4-pole IEC motors
    ///    `J ≈ 0.0032 (P/kW)^1.27 · p/2` kg·m² (set it from the catalogue when known).
    ///
    /// Errors: out-of-range fields ([`TwinError::InvalidParameter`]) and plates no such
    /// circuit reproduces ([`TwinError::InconsistentNameplate`]: power factor above 1,
    /// efficiency above `1 − s`, no room for the magnetising reactance).
    pub fn from_nameplate(plate: &Nameplate) -> Result<MotorParams, TwinError> {
        plate.check()?;
        let p = plate.pole_pairs()?;
        let s = plate.rated_slip()?;
        plate.check_power()?;
        let f = plate.supply_hz;
        let w = TAU * f;
        let v_ph = plate.voltage_v / 3f64.sqrt();
        let i = plate.current_a;
        let p_shaft = 1000.0 * plate.power_kw;
        let p_in = plate.input_power_w()?;
        let s_va = 3.0 * v_ph * i;
        if p_in >= s_va {
            return Err(inconsistent(format!(
                "input power {p_in:.1} W is not below the apparent power √3·V·I = {s_va:.1} VA \
                 (power factor would be {:.3})",
                p_in / s_va
            )));
        }
        let p_ag = p_shaft / (1.0 - s);
        if p_ag >= p_in {
            return Err(inconsistent(format!(
                "input power {p_in:.1} W does not cover the air-gap power P/(1 - s) = \
                 {p_ag:.1} W (efficiency above 1 - slip)"
            )));
        }
        let q = (s_va * s_va - p_in * p_in).sqrt();
        let z = Complex64::new(p_in, q).scale(1.0 / (3.0 * i * i));
        let rs = (p_in - p_ag) / (3.0 * i * i);
        let x_total = LEAKAGE_PU * v_ph / i;
        let x_ls = STATOR_LEAKAGE_SHARE * x_total;
        let x_lr = x_total - x_ls;
        let y_p = Complex64::from(1.0) / (z - Complex64::new(rs, x_ls));
        let (g, b) = (y_p.re, y_p.im);
        let disc = 1.0 - 4.0 * x_lr * x_lr * g * g;
        let y = if disc >= 0.0 {
            (1.0 - disc.sqrt()) / (2.0 * x_lr)
        } else {
            f64::NAN
        };
        let inv_xm = -b - y;
        if !(inv_xm.is_finite() && inv_xm > 0.0) {
            return Err(inconsistent(format!(
                "the rated reactive power {q:.1} var leaves no magnetising reactance after the \
                 leakage ({LEAKAGE_PU} pu); check the current and power factor"
            )));
        }
        let xm = 1.0 / inv_xm;
        let rr = s * g / (g * g + y * y);
        let inertia = plate
            .inertia_kg_m2
            .unwrap_or_else(|| 0.0032 * plate.power_kw.powf(1.27) * f64::from(p) / 2.0);
        let params = MotorParams {
            stator_resistance_ohm: rs,
            rotor_resistance_ohm: rr,
            stator_leakage_h: x_ls / w,
            rotor_leakage_h: x_lr / w,
            magnetizing_h: xm / w,
            pole_pairs: p,
            inertia_kg_m2: inertia,
            friction_nm_s_per_rad: 0.0,
            rated_voltage_peak_v: v_ph * SQRT_2,
            rated_frequency_hz: f,
            asymmetry: StatorAsymmetry::default(),
            rated: Some(RatedPoint {
                torque_nm: plate.rated_torque_nm()?,
                current_a: plate.current_a,
                speed_rpm: plate.speed_rpm,
            }),
        };
        params.check()?;
        Ok(params)
    }
}
