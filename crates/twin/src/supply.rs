//! The V/f voltage supply: frequency ramp, unbalance, harmonics.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::params::{non_negative, positive};
use crate::{Complex64, MotorParams, TwinError};

/// An ideal three-phase voltage source feeding the star-connected motor (floating neutral).
///
/// Phase a's voltage is
/// `v_a(t) = V(t) [cos θ(t) + u cos(θ(t) + φ_u) + Σ_n h_n cos(n θ(t) + φ_n)]`, phases b and c
/// follow with the positive-sequence shift −2π/3, +2π/3 for the fundamental, the opposite
/// shift for the negative-sequence term, and the natural shift `n·2π/3` of each harmonic
/// (so orders 3, 6, 9... are zero-sequence and do not reach a floating-neutral winding).
///
/// - V/f: `V(t) = voltage_scale · rated_voltage_peak_v · f(t) / rated_frequency_hz`.
/// - Frequency `f(t)`: `frequency_hz`, optionally ramped linearly to `ramp.to_hz`;
///   the angle is the exact integral `θ(t) = 2π ∫₀ᵗ f dτ`, computed in closed form from `t`.
/// - Unbalance as the negative-sequence fraction `u` (the voltage unbalance factor
///   |V₋|/|V₊|; 0.01 = 1 %) and its angle `φ_u`. For a floating-neutral winding any
///   per-phase amplitude or angle unbalance reduces exactly to this positive plus negative
///   sequence pair (the zero sequence drives no current).
///
/// `Default`: 50 Hz, no ramp, rated V/f, balanced, no harmonics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Supply {
    /// Supply frequency at t = 0 (Hz), > 0.
    pub frequency_hz: f64,
    /// Optional linear frequency ramp (a drive changing speed).
    pub ramp: Option<Ramp>,
    /// Multiplier on the motor's rated V/f ratio, > 0 (1 = rated flux).
    pub voltage_scale: f64,
    /// Negative-sequence fraction u = |V₋| / |V₊|, in [0, 1).
    pub negative_sequence_fraction: f64,
    /// Angle φ_u of the negative-sequence term (rad).
    pub negative_sequence_angle_rad: f64,
    /// Voltage harmonics, each relative to the fundamental amplitude.
    pub harmonics: Vec<Harmonic>,
}

impl Default for Supply {
    fn default() -> Self {
        Self {
            frequency_hz: 50.0,
            ramp: None,
            voltage_scale: 1.0,
            negative_sequence_fraction: 0.0,
            negative_sequence_angle_rad: 0.0,
            harmonics: Vec::new(),
        }
    }
}

/// A linear frequency ramp from [`Supply::frequency_hz`] to `to_hz`, starting at `start_s`
/// and lasting `duration_s` (0 = a step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    /// Ramp start, simulation clock time (s), ≥ 0.
    pub start_s: f64,
    /// Ramp length (s), ≥ 0.
    pub duration_s: f64,
    /// Final frequency (Hz), > 0.
    pub to_hz: f64,
}

/// One voltage harmonic: `fraction` of the fundamental amplitude at `order` times its angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Harmonic order n ≥ 2 (5 and 7 are typical for a drive).
    pub order: u32,
    /// Amplitude relative to the fundamental, ≥ 0.
    pub fraction: f64,
    /// Phase φ_n (rad).
    #[serde(default)]
    pub phase_rad: f64,
}

/// `e^{jnθ}` from `e^{jθ} = (c, s)` for a signed integer-valued `n`, by squaring.
#[inline]
fn unit_power(c: f64, s: f64, n: f64) -> (f64, f64) {
    let mut k = n.abs() as u32;
    let (mut rc, mut rs) = (1.0, 0.0);
    let (mut bc, mut bs) = (c, s);
    while k > 0 {
        if k & 1 == 1 {
            (rc, rs) = (rc * bc - rs * bs, rc * bs + rs * bc);
        }
        k >>= 1;
        if k > 0 {
            (bc, bs) = (bc * bc - bs * bs, 2.0 * bc * bs);
        }
    }
    if n < 0.0 {
        (rc, -rs)
    } else {
        (rc, rs)
    }
}

/// Sequence of a harmonic in the αβ frame: +1 positive, −1 negative, 0 zero sequence.
fn sequence(order: u32) -> i32 {
    match order % 3 {
        1 => 1,
        2 => -1,
        _ => 0,
    }
}

/// A validated supply bound to a motor's V/f ratio.
#[derive(Debug, Clone)]
pub(crate) struct SupplyModel {
    f0: f64,
    f1: f64,
    ramp_start_s: f64,
    ramp_duration_s: f64,
    volts_per_hz: f64,
    neg: Complex64,
    /// (sequence-signed order, complex amplitude factor).
    harmonics: Vec<(f64, Complex64)>,
}

impl Supply {
    pub(crate) fn check(&self, motor: &MotorParams) -> Result<SupplyModel, TwinError> {
        positive("supply.frequency_hz", self.frequency_hz)?;
        positive("supply.voltage_scale", self.voltage_scale)?;
        let u = self.negative_sequence_fraction;
        if !(u.is_finite() && (0.0..1.0).contains(&u)) {
            return Err(TwinError::InvalidParameter {
                name: "supply.negative_sequence_fraction",
                value: u,
                requirement: "must be in [0, 1)",
            });
        }
        if !self.negative_sequence_angle_rad.is_finite() {
            return Err(TwinError::InvalidParameter {
                name: "supply.negative_sequence_angle_rad",
                value: self.negative_sequence_angle_rad,
                requirement: "must be finite",
            });
        }
        let (f1, start, dur) = match self.ramp {
            None => (self.frequency_hz, 0.0, 0.0),
            Some(r) => {
                positive("supply.ramp.to_hz", r.to_hz)?;
                non_negative("supply.ramp.start_s", r.start_s)?;
                non_negative("supply.ramp.duration_s", r.duration_s)?;
                (r.to_hz, r.start_s, r.duration_s)
            }
        };
        let mut harmonics = Vec::new();
        for h in &self.harmonics {
            if h.order < 2 {
                return Err(TwinError::InvalidParameter {
                    name: "supply.harmonics.order",
                    value: f64::from(h.order),
                    requirement: "must be at least 2",
                });
            }
            if !(h.fraction.is_finite() && (0.0..=1.0).contains(&h.fraction)) {
                return Err(TwinError::InvalidParameter {
                    name: "supply.harmonics.fraction",
                    value: h.fraction,
                    requirement: "must lie in [0, 1] (a harmonic as a fraction of the fundamental)",
                });
            }
            if !h.phase_rad.is_finite() {
                return Err(TwinError::InvalidParameter {
                    name: "supply.harmonics.phase_rad",
                    value: h.phase_rad,
                    requirement: "must be finite",
                });
            }
            let seq = sequence(h.order);
            if seq != 0 && h.fraction > 0.0 {
                // v_αβ term h e^{± j (nθ + φ)} = (h e^{± jφ}) e^{± j nθ}.
                let a = Complex64::from_polar(h.fraction, f64::from(seq) * h.phase_rad);
                harmonics.push((f64::from(seq) * f64::from(h.order), a));
            }
        }
        Ok(SupplyModel {
            f0: self.frequency_hz,
            f1,
            ramp_start_s: start,
            ramp_duration_s: dur,
            volts_per_hz: self.voltage_scale * motor.rated_voltage_peak_v
                / motor.rated_frequency_hz,
            // u e^{-j(θ + φ_u)} = (u e^{-jφ_u}) e^{-jθ}.
            neg: Complex64::from_polar(u, -self.negative_sequence_angle_rad),
            harmonics,
        })
    }

    /// The αβ (amplitude-invariant Clarke) supply voltage the winding sees at clock time
    /// `t_s`, in V: `[v_α, v_β]`, with `v_α` the line-to-neutral voltage of phase a without
    /// its zero-sequence part.
    pub fn voltage_alpha_beta_v(
        &self,
        motor: &MotorParams,
        t_s: f64,
    ) -> Result<[f64; 2], TwinError> {
        Ok(self.check(motor)?.voltage_ab(t_s))
    }
}

impl SupplyModel {
    /// Instantaneous frequency (Hz).
    pub(crate) fn frequency_hz(&self, t: f64) -> f64 {
        if t <= self.ramp_start_s {
            self.f0
        } else if t >= self.ramp_start_s + self.ramp_duration_s {
            self.f1
        } else {
            self.f0 + (self.f1 - self.f0) * (t - self.ramp_start_s) / self.ramp_duration_s
        }
    }

    /// Electrical angle θ(t) = 2π ∫₀ᵗ f dτ (rad), closed form.
    pub(crate) fn angle_rad(&self, t: f64) -> f64 {
        let df = self.f1 - self.f0;
        let cycles = if t <= self.ramp_start_s {
            self.f0 * t
        } else if t >= self.ramp_start_s + self.ramp_duration_s {
            self.f0 * t + df * (t - self.ramp_start_s - 0.5 * self.ramp_duration_s)
        } else {
            let x = t - self.ramp_start_s;
            self.f0 * t + df * x * x / (2.0 * self.ramp_duration_s)
        };
        TAU * cycles
    }

    /// Largest frequency reached (Hz).
    pub(crate) fn max_frequency_hz(&self) -> f64 {
        self.f0.max(self.f1)
    }

    /// Fundamental amplitude at frequency `f` (V peak).
    pub(crate) fn amplitude_at(&self, f: f64) -> f64 {
        self.volts_per_hz * f
    }

    /// `[v_α, v_β]` at clock time t (V).
    #[inline]
    pub(crate) fn voltage_ab(&self, t: f64) -> [f64; 2] {
        let v = self.amplitude_at(self.frequency_hz(t));
        let theta = self.angle_rad(t);
        let (s, c) = theta.sin_cos();
        let [mut a, mut b] = self.fundamental_and_negative(c, s);
        for &(n, h) in &self.harmonics {
            let (sn, cn) = (n * theta).sin_cos();
            a += h.re * cn - h.im * sn;
            b += h.re * sn + h.im * cn;
        }
        [v * a, v * b]
    }

    /// `e^{jθ} + neg·e^{−jθ}` from `(cos θ, sin θ)`.
    #[inline]
    fn fundamental_and_negative(&self, c: f64, s: f64) -> [f64; 2] {
        let mut a = c;
        let mut b = s;
        if self.neg.re != 0.0 || self.neg.im != 0.0 {
            // neg · e^{-jθ}
            a += self.neg.re * c + self.neg.im * s;
            b += self.neg.im * c - self.neg.re * s;
        }
        [a, b]
    }

    /// `[v_α, v_β]` from the amplitude and the fundamental's unit phasor `e^{jθ} = (c, s)`,
    /// the harmonics' `e^{jnθ}` as integer powers of it (no further sin/cos; rounding grows
    /// like n ulp).
    #[inline]
    fn compose(&self, v: f64, c: f64, s: f64) -> [f64; 2] {
        let [mut a, mut b] = self.fundamental_and_negative(c, s);
        for &(n, h) in &self.harmonics {
            let (cn, sn) = unit_power(c, s, n);
            a += h.re * cn - h.im * sn;
            b += h.re * sn + h.im * cn;
        }
        [v * a, v * b]
    }

    /// Which constant-frequency regime `[t0, t1]` lies in: `Some(0)` before the ramp (or
    /// without one), `Some(1)` after it, `None` while the frequency ramps.
    #[inline]
    pub(crate) fn constant_regime(&self, t0: f64, t1: f64) -> Option<usize> {
        if t1 <= self.ramp_start_s {
            Some(0)
        } else if t0 >= self.ramp_start_s + self.ramp_duration_s {
            Some(1)
        } else {
            None
        }
    }

    /// `[v_α, v_β]` at t (in a constant-frequency regime) from the fundamental's unit
    /// phasor `e^{jθ(t)} = (c, s)`: the same sum as [`Self::voltage_ab`], the harmonics'
    /// `e^{jnθ}` as integer powers of the unit phasor (no further sin/cos).
    #[inline]
    pub(crate) fn voltage_from_unit(&self, t: f64, c: f64, s: f64) -> [f64; 2] {
        self.compose(self.amplitude_at(self.frequency_hz(t)), c, s)
    }

    /// Frequencies before and after the ramp (Hz).
    pub(crate) fn end_frequencies_hz(&self) -> (f64, f64) {
        (self.f0, self.f1)
    }

    /// The supply at t = 0 as a sum of rotating space vectors `A_k e^{j ω_k t}`:
    /// `(A_k in V, ω_k in rad/s)`, ω_k < 0 for negative sequences. Exact while the
    /// frequency is constant.
    pub(crate) fn components_at_start(&self) -> Vec<(Complex64, f64)> {
        let v = self.amplitude_at(self.f0);
        let w = TAU * self.f0;
        let mut out = vec![(Complex64::new(v, 0.0), w)];
        if self.neg.norm() > 0.0 {
            out.push((self.neg.scale(v), -w));
        }
        for &(n, h) in &self.harmonics {
            out.push((h.scale(v), n * w));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phase_voltages(s: &Supply, m: &MotorParams, t: f64) -> [f64; 3] {
        // Independent per-phase evaluation of the documented formula.
        let sm = s.check(m).expect("valid");
        let v = sm.amplitude_at(sm.frequency_hz(t));
        let th = sm.angle_rad(t);
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            let sh = -(k as f64) * TAU / 3.0; // 0, -2π/3, -4π/3 (= +2π/3)
            let mut x = (th + sh).cos()
                + s.negative_sequence_fraction * (th + s.negative_sequence_angle_rad - sh).cos();
            for h in &s.harmonics {
                x += h.fraction * (f64::from(h.order) * (th + sh) + h.phase_rad).cos();
            }
            *o = v * x;
        }
        out
    }

    #[test]
    fn alpha_beta_is_clarke_of_phase_voltages() {
        let m = MotorParams::default();
        let s = Supply {
            negative_sequence_fraction: 0.03,
            negative_sequence_angle_rad: 0.7,
            harmonics: vec![
                Harmonic {
                    order: 5,
                    fraction: 0.04,
                    phase_rad: 0.3,
                },
                Harmonic {
                    order: 7,
                    fraction: 0.02,
                    phase_rad: -1.1,
                },
                Harmonic {
                    order: 3,
                    fraction: 0.1,
                    phase_rad: 0.0,
                },
            ],
            ..Supply::default()
        };
        let sm = s.check(&m).expect("valid");
        for i in 0..50 {
            let t = i as f64 * 1.37e-3;
            let [va, vb, vc] = phase_voltages(&s, &m, t);
            let alpha = (2.0 * va - vb - vc) / 3.0;
            let beta = (vb - vc) / 3f64.sqrt();
            let [a, b] = sm.voltage_ab(t);
            assert!((a - alpha).abs() < 1e-9 && (b - beta).abs() < 1e-9, "t={t}");
        }
    }

    #[test]
    fn ramp_angle_is_integral_of_frequency() {
        let m = MotorParams::default();
        let s = Supply {
            frequency_hz: 20.0,
            ramp: Some(Ramp {
                start_s: 0.1,
                duration_s: 0.5,
                to_hz: 50.0,
            }),
            ..Supply::default()
        };
        let sm = s.check(&m).expect("valid");
        // Trapezoid integration of f on a fine grid.
        let n = 200_000;
        let dt = 1.0 / n as f64;
        let mut acc = 0.0;
        for i in 0..n {
            let t0 = i as f64 * dt;
            acc += 0.5 * (sm.frequency_hz(t0) + sm.frequency_hz(t0 + dt)) * dt;
        }
        assert!((TAU * acc - sm.angle_rad(1.0)).abs() < 1e-6);
        assert_eq!(sm.frequency_hz(0.35), 35.0);
        assert!((sm.amplitude_at(sm.frequency_hz(0.35)) - 56.0).abs() < 1e-12);
    }
}
