//! A motor from its nameplate: the rated-point method.

use std::f64::consts::{PI, SQRT_2, TAU};

use serde::{Deserialize, Serialize};

use crate::params::positive;
use crate::{Load, MotorParams, Phasor, RatedPoint, StatorAsymmetry, TwinError};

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

    /// Rated slip `(n_s − n) / n_s`, in (0, 0.5).
    pub fn rated_slip(&self) -> Result<f64, TwinError> {
        let ns = self.synchronous_speed_rpm()?;
        let s = (ns - self.speed_rpm) / ns;
        if !(s > 0.0 && s < 0.5) {
            return Err(inconsistent(format!(
                "rated speed {} rpm against the synchronous {ns} rpm gives slip {s:.4}, outside \
                 (0, 0.5); check the speed, frequency and poles",
                self.speed_rpm
            )));
        }
        Ok(s)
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
        let z = Phasor::new(p_in, q).scale(1.0 / (3.0 * i * i));
        let rs = (p_in - p_ag) / (3.0 * i * i);
        let x_total = LEAKAGE_PU * v_ph / i;
        let x_ls = STATOR_LEAKAGE_SHARE * x_total;
        let x_lr = x_total - x_ls;
        let y_p = Phasor::from(1.0) / (z - Phasor::new(rs, x_ls));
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
