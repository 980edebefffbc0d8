//! Voltage features: what a healthy motor should draw on the measured supply, and the rest.
//!
//! With the phase voltages logged beside the currents, the negative-sequence current a
//! healthy motor draws on an unbalanced supply is `Y₋ V₋`, with `Y₋` the T-equivalent circuit
//! at slip `2 − s` ([`NegativeSequenceCircuit`]). The fault indicator is the residual
//! `ΔI₋ = I₋ − Y₋ V₋`: supply unbalance, however large, is removed, and an inter-turn fault's
//! negative sequence (proportional to `V₊`, not `V₋`) is left, its angle relative to `V₊`
//! pointing at the faulted phase. Derivations in `docs/design.md` §9.
//!
//! Per window the voltages are fitted at the currents' f̂ with the same harmonic orders
//! ([`crate::sequence_phasors`]), so every phasor shares the window's time origin. The slip
//! is solved from the measured positive-sequence admittance `I₊ / V₊` against the same
//! circuit (a 1-D least-squares solve over `0 < s ≤ 1`), which needs no speed sensor and
//! gives `Y₋` to a fraction of a percent on a motor whose circuit is right.
//!
//! Standard errors: the residual's covariance is that of `I₋` plus `Y₋` applied to that of
//! `V₋` (voltage and current noise are independent); the uncertainty of `I₊`, `V₊` and of the
//! solved slip enters only through ratios of order `|ΔI₋|/|I₊|` and is neglected.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::error::{FeatureError, Result};
use crate::harmonics::{Phasor, SequencePhasors};
use crate::summary::ToneFit;

/// The complex numbers of the circuit algebra.
type C = num_complex::Complex64;

/// A fitted phasor as a complex number.
fn of(p: &Phasor) -> C {
    C::new(p.re, p.im)
}

/// The 2×2 real matrix of multiplication by `c`.
fn matrix(c: C) -> [[f64; 2]; 2] {
    [[c.re, -c.im], [c.im, c.re]]
}

/// The rotor's 2f speed ripple on an unbalanced supply: the cross torque of the positive
/// and negative sequences pulsates at 2f, the speed follows, and the modulated rotor EMF adds
/// to the negative-sequence current in proportion to `V₋` (`docs/design.md` §9.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedRipple {
    /// Pole pairs p.
    pub pole_pairs: u32,
    /// Moment of inertia of rotor and load (kg·m²), > 0.
    pub inertia_kg_m2: f64,
    /// `dT_L/dω_m` of the load plus viscous friction (N·m·s/rad), ≥ 0.
    pub damping_nm_s_per_rad: f64,
}

/// The motor's per-phase T-equivalent circuit (phase means, star equivalent), as the voltage
/// features need it: the healthy negative-sequence admittance `Y₋` at slip `2 − s`, and the
/// positive-sequence admittance the slip is solved from. Plain data (the features know
/// nothing of the twin); [`NegativeSequenceCircuit::check`] validates it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NegativeSequenceCircuit {
    /// Stator resistance Rs (Ω), > 0.
    pub stator_resistance_ohm: f64,
    /// Stator leakage inductance Lls (H), ≥ 0.
    pub stator_leakage_h: f64,
    /// Magnetising inductance Lm (H), > 0.
    pub magnetizing_h: f64,
    /// Rotor resistance referred to the stator Rr (Ω), > 0.
    pub rotor_resistance_ohm: f64,
    /// Rotor leakage inductance referred to the stator Llr (H), ≥ 0.
    pub rotor_leakage_h: f64,
    /// The 2f speed ripple's correction to `Y₋`; `None` treats the speed as constant
    /// (infinite inertia), which on the paper's 500 W twin leaves 1.4e-3 of `Y₋ V₋`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_ripple: Option<SpeedRipple>,
    /// A constant negative-sequence current `k I₊` the healthy motor draws besides `Y₋ V₋`
    /// (`[Re k, Im k]`): stator asymmetry (`docs/design.md` §1.9) and phase gain mismatch of
    /// the sensors. Zero by default; nothing fits it yet (training takes the circuit from the
    /// motor's parameters), so a value here is given by hand in the model file.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub asymmetry: [f64; 2],
}

fn is_zero(k: &[f64; 2]) -> bool {
    k[0] == 0.0 && k[1] == 0.0
}

/// The constant-speed Y₋ a circuit gives.
fn phasor(c: C) -> Phasor {
    Phasor::new(c.re, c.im, [[0.0; 2]; 2])
}

impl NegativeSequenceCircuit {
    /// Checks every value is finite and in its domain.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(FeatureError::BadConfig {
                field,
                value: value.to_string(),
                reason,
            })
        };
        for (field, v) in [
            ("circuit.stator_resistance_ohm", self.stator_resistance_ohm),
            ("circuit.magnetizing_h", self.magnetizing_h),
            ("circuit.rotor_resistance_ohm", self.rotor_resistance_ohm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v, "must be a positive finite number");
            }
        }
        for (field, v) in [
            ("circuit.stator_leakage_h", self.stator_leakage_h),
            ("circuit.rotor_leakage_h", self.rotor_leakage_h),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "must be a finite number >= 0");
            }
        }
        for (field, v) in [
            ("circuit.asymmetry[0]", self.asymmetry[0]),
            ("circuit.asymmetry[1]", self.asymmetry[1]),
        ] {
            if !v.is_finite() {
                return bad(field, v, "must be finite");
            }
        }
        if let Some(r) = &self.speed_ripple {
            if r.pole_pairs == 0 {
                return bad("circuit.speed_ripple.pole_pairs", 0.0, "must be at least 1");
            }
            if !(r.inertia_kg_m2.is_finite() && r.inertia_kg_m2 > 0.0) {
                return bad(
                    "circuit.speed_ripple.inertia_kg_m2",
                    r.inertia_kg_m2,
                    "must be a positive finite number",
                );
            }
            if !(r.damping_nm_s_per_rad.is_finite() && r.damping_nm_s_per_rad >= 0.0) {
                return bad(
                    "circuit.speed_ripple.damping_nm_s_per_rad",
                    r.damping_nm_s_per_rad,
                    "must be a finite number >= 0",
                );
            }
        }
        Ok(())
    }

    /// Space-vector impedance `Z(ω)` and rotor ratio `ρ = I_r / I_s` at (signed) angular
    /// frequency `w` and electrical rotor speed `wr` (`docs/design.md` §9.1).
    fn impedance(&self, w: f64, wr: f64) -> (C, C) {
        let (lm, lr) = (
            self.magnetizing_h,
            self.rotor_leakage_h + self.magnetizing_h,
        );
        let ls = self.stator_leakage_h + lm;
        let dw = w - wr;
        let rho = C::new(0.0, -dw * lm) / C::new(self.rotor_resistance_ohm, dw * lr);
        let z = C::new(self.stator_resistance_ohm, w * ls) + C::new(0.0, w * lm) * rho;
        (z, rho)
    }

    fn positive(&self, frequency_hz: f64, slip: f64) -> C {
        let w = 2.0 * PI * frequency_hz;
        C::new(1.0, 0.0) / self.impedance(w, (1.0 - slip) * w).0
    }

    fn negative(&self, frequency_hz: f64, slip: f64) -> C {
        let w = 2.0 * PI * frequency_hz;
        C::new(1.0, 0.0) / self.impedance(-w, (1.0 - slip) * w).0.conj()
    }

    /// The healthy motor's negative-sequence admittance `Y₋ = I₋ / V₋` (1/Ω) at constant
    /// speed: the T circuit at slip `2 − s` for the positive-sequence slip `slip`.
    pub fn admittance(&self, frequency_hz: f64, slip: f64) -> Phasor {
        phasor(self.negative(frequency_hz, slip))
    }

    /// The positive-sequence admittance `I₊ / V₊` (1/Ω) at `slip`.
    pub fn positive_admittance(&self, frequency_hz: f64, slip: f64) -> Phasor {
        phasor(self.positive(frequency_hz, slip))
    }

    /// `Y₋` with the 2f speed ripple ([`SpeedRipple`]) when the circuit has it, for a
    /// positive-sequence phase voltage of `voltage_peak_v` (peak); [`Self::admittance`]
    /// otherwise. `docs/design.md` §9.3.
    pub fn admittance_at(&self, voltage_peak_v: f64, frequency_hz: f64, slip: f64) -> Phasor {
        phasor(self.negative_at(voltage_peak_v, frequency_hz, slip))
    }

    fn negative_at(&self, voltage_peak_v: f64, frequency_hz: f64, slip: f64) -> C {
        let Some(r) = self.speed_ripple else {
            return self.negative(frequency_hz, slip);
        };
        let w = 2.0 * PI * frequency_hz;
        let wr = (1.0 - slip) * w;
        let (z, rho) = self.impedance(w, wr);
        let i = C::new(voltage_peak_v, 0.0) / z;
        let ir = i * rho;
        let lm = self.magnetizing_h;
        let lr = self.rotor_leakage_h + lm;
        let psi = ir.scale(lr) + i.scale(lm);
        let p = f64::from(r.pole_pairs);
        let g = C::new(0.0, 1.5 * p * p * lm)
            / C::new(r.damping_nm_s_per_rad, -2.0 * w * r.inertia_kg_m2);
        let half = C::new(0.0, 0.5) * g * psi;
        let dw = -w - wr;
        let c1 = C::new(0.0, dw * lm) + half * ir.conj();
        let c2 = C::new(self.rotor_resistance_ohm, dw * lr) - half * i.conj();
        let ls = self.stator_leakage_h + lm;
        let zn = C::new(self.stator_resistance_ohm, -w * ls) + C::new(0.0, w * lm) * c1 / c2;
        C::new(1.0, 0.0) / zn.conj()
    }

    /// The slip in (0, 1] whose positive-sequence admittance is nearest (least squares) to
    /// the measured `I₊ / V₊` = `[re, im]` at `frequency_hz`: a geometric grid from 1e-6 to 1,
    /// refined by golden section between the best point's neighbours.
    pub fn slip_from_admittance(&self, frequency_hz: f64, admittance: [f64; 2]) -> f64 {
        let ym = C::new(admittance[0], admittance[1]);
        let cost = |s: f64| (self.positive(frequency_hz, s) - ym).norm_sqr();
        let n = 300;
        let grid = |i: usize| 1e-6 * (1e6f64).powf(i as f64 / n as f64);
        let best = (0..=n)
            .min_by(|&a, &b| cost(grid(a)).total_cmp(&cost(grid(b))))
            .unwrap_or(0);
        let (mut lo, mut hi) = (grid(best.saturating_sub(1)), grid((best + 1).min(n)));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (cost(x1), cost(x2));
        for _ in 0..80 {
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = cost(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = cost(x2);
            }
        }
        0.5 * (lo + hi)
    }
}

/// Names of [`crate::FeatureSet::Voltage`], in vector order ([`VoltageFeatures::vector`]).
pub const VOLTAGE_FEATURES: [&str; 7] = [
    "dneg_rel",
    "dneg_re",
    "dneg_im",
    "dneg_z",
    "dneg_re_z",
    "dneg_im_z",
    "ripple_residual_rel",
];

/// One window's voltage features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VoltageFeatures {
    /// Fundamental and sequence phasors of the phase voltages at the currents' f̂ (V).
    pub voltage: SequencePhasors,
    /// Slip solved from `I₊ / V₊` against the circuit.
    pub slip: f64,
    /// The `Y₋` used (1/Ω; with the speed ripple when the circuit has it).
    pub admittance: Phasor,
    /// The healthy motor's negative-sequence current `Y₋ V₋ + k I₊` (A), with its error.
    pub expected_negative: Phasor,
    /// The residual `ΔI₋ = I₋ − Y₋ V₋ − k I₊` (A), with its error.
    pub residual: Phasor,
    /// `ΔI₋ / I₊` turned to the reference of `V₊`: magnitude `|ΔI₋| / |I₊|`, angle
    /// `arg ΔI₋ − arg V₊` (near −arg Z_f for a fault on a, +120° on b, −120° on c;
    /// `docs/design.md` §9.2). Independent of the time origin.
    pub residual_ratio: Phasor,
    /// `|ΔI₋|` over its standard error `√(tr C / 2)`: about Rayleigh(1) when healthy.
    pub residual_z: f64,
    /// Expected 2f component of Park's modulus, relative to the modulus mean: `|Y₋V₋|/|I₊|`.
    pub ripple_expected_rel: f64,
    /// The measured 2f component of Park's modulus less the expected one (complex), relative
    /// to the modulus mean; when 2f̂ aliases, the difference of the amplitudes.
    pub ripple_residual_rel: f64,
    /// The supply's unbalance factor `V₋/V₊` the expectation used, with its error: the mean
    /// over [`Self::unbalance_windows`] windows ([`UnbalanceAverage`]).
    #[serde(default)]
    pub unbalance: Phasor,
    /// Windows averaged into [`Self::unbalance`] (1: this window's own).
    #[serde(default)]
    pub unbalance_windows: usize,
}

impl VoltageFeatures {
    /// The phase (0, 1, 2 for a, b, c) the residual's angle points at: the nearest of 0°,
    /// +120°, −120° to `arg ΔI₋ − arg V₊` (the fault loop's `−arg Z_f`, a few degrees to
    /// −20° for resistive to solid faults, stays well inside each ±60° sector).
    pub fn faulted_phase(&self) -> usize {
        let a = self.residual_ratio.angle_rad.to_degrees();
        let wrap = |x: f64| (x + 180.0).rem_euclid(360.0) - 180.0;
        (0..3)
            .min_by(|&i, &j| {
                let c = |k: usize| wrap(a - [0.0, 120.0, -120.0][k]).abs();
                c(i).total_cmp(&c(j))
            })
            .unwrap_or(0)
    }

    /// The features of [`crate::FeatureSet::Voltage`] in [`VOLTAGE_FEATURES`] order.
    pub fn vector(&self) -> [f64; 7] {
        let r = &self.residual_ratio;
        // The components over the same error as `residual_z`: a fault's direction (0°,
        // ±120° from V₊) tested against the noise at every supply frequency alike.
        let (re_z, im_z) = if r.magnitude > 0.0 && self.residual_z > 0.0 {
            let k = self.residual_z / r.magnitude;
            (k * r.re, k * r.im)
        } else {
            (0.0, 0.0)
        };
        [
            r.magnitude,
            r.re,
            r.im,
            self.residual_z,
            re_z,
            im_z,
            self.ripple_residual_rel,
        ]
    }
}

/// `M C Mᵀ` for 2×2 matrices.
fn congruence(m: [[f64; 2]; 2], c: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut out = [[0.0; 2]; 2];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            *o = (0..2)
                .flat_map(|k| (0..2).map(move |l| (k, l)))
                .map(|(k, l)| m[i][k] * c[k][l] * m[j][l])
                .sum();
        }
    }
    out
}

fn cov(p: &Phasor) -> [[f64; 2]; 2] {
    [
        [p.re_se * p.re_se, p.re_im_cov],
        [p.re_im_cov, p.im_se * p.im_se],
    ]
}

fn add(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}

/// How the supply's unbalance factor `V₋/V₊` is averaged over windows before `Y₋ V₋` is
/// removed (`docs/design.md` §9.5): a causal mean over the last `average_windows` windows
/// (the current one included), restarted at a gap, at a window that could not be read, when
/// f̂ moves by more than `frequency_tolerance_hz` from the held windows' mean, and when the
/// window's `V₋/V₊` departs from the held mean by more than `reset_threshold_se` standard
/// errors of the difference (a change of the supply, not noise).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnbalanceAverage {
    /// Windows averaged, at least 1 (1: every window on its own); default 8.
    pub average_windows: usize,
    /// Largest departure of f̂ from the held windows' mean f̂ (Hz), > 0; default 0.5.
    pub frequency_tolerance_hz: f64,
    /// Departure of `V₋/V₊` from the held mean, in standard errors (√ of the Mahalanobis
    /// distance, 2 degrees of freedom), that restarts the average, > 0; default 4.
    pub reset_threshold_se: f64,
}

impl Default for UnbalanceAverage {
    fn default() -> Self {
        UnbalanceAverage {
            average_windows: 8,
            frequency_tolerance_hz: 0.5,
            reset_threshold_se: 4.0,
        }
    }
}

impl UnbalanceAverage {
    /// Checks every value is in its domain.
    pub fn check(&self) -> Result<()> {
        if self.average_windows == 0 {
            return Err(FeatureError::BadConfig {
                field: "voltage.average_windows",
                value: "0".into(),
                reason: "at least 1 window",
            });
        }
        for (field, v) in [
            (
                "voltage.frequency_tolerance_hz",
                self.frequency_tolerance_hz,
            ),
            ("voltage.reset_threshold_se", self.reset_threshold_se),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FeatureError::BadConfig {
                    field,
                    value: v.to_string(),
                    reason: "must be a positive finite number",
                });
            }
        }
        Ok(())
    }

    /// Whether this is the default (not written to model files, which then stay as they were).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// One window's unbalance factor, as the average holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    ratio: C,
    cov: [[f64; 2]; 2],
    frequency_hz: f64,
}

/// The running causal average of `V₋/V₊` over windows ([`UnbalanceAverage`]); feed it the
/// windows in signal order. The whole-log and the streaming paths share it, so both give the
/// same features for the same signal.
#[derive(Debug, Clone)]
pub(crate) struct UnbalanceTracker {
    cfg: UnbalanceAverage,
    /// Window length and hop (samples), for the overlap of consecutive windows.
    len: usize,
    hop: usize,
    held: std::collections::VecDeque<Held>,
}

impl UnbalanceTracker {
    pub(crate) fn new(cfg: UnbalanceAverage, len: usize, hop: usize) -> Self {
        UnbalanceTracker {
            cfg,
            len: len.max(1),
            hop,
            held: std::collections::VecDeque::new(),
        }
    }

    /// Forgets the held windows (a gap, or a window without voltage features).
    pub(crate) fn reset(&mut self) {
        self.held.clear();
    }

    /// The variance factor of the mean of `k` consecutive windows' estimates relative to one
    /// window's: `Σᵢⱼ overlap(i, j) / (k² len)` for estimates that weight their samples evenly
    /// (`1/k` without overlap).
    fn mean_factor(&self, k: usize) -> f64 {
        let mut sum = 0.0;
        for i in 0..k {
            for j in 0..k {
                let d = i.abs_diff(j).saturating_mul(self.hop);
                sum += self.len.saturating_sub(d) as f64;
            }
        }
        sum / ((k * k) as f64 * self.len as f64)
    }

    /// The mean ratio, its covariance and the mean f̂ of the held windows.
    fn mean(&self) -> Option<(C, [[f64; 2]; 2], f64)> {
        let k = self.held.len();
        if k == 0 {
            return None;
        }
        let (mut r, mut c, mut f) = (C::new(0.0, 0.0), [[0.0; 2]; 2], 0.0);
        for h in &self.held {
            r += h.ratio;
            c = add(c, h.cov);
            f += h.frequency_hz;
        }
        let inv = 1.0 / k as f64;
        let g = self.mean_factor(k) * inv;
        let c = [[c[0][0] * g, c[0][1] * g], [c[1][0] * g, c[1][1] * g]];
        Some((r.scale(inv), c, f * inv))
    }

    /// [`Self::apply`] on a window's features; a window without voltage features restarts
    /// the average.
    pub(crate) fn apply_window(
        &mut self,
        w: &mut crate::WindowFeatures,
        circuit: &NegativeSequenceCircuit,
    ) {
        match w.voltage.as_mut() {
            Some(v) => self.apply(v, &w.phasors, &w.twice_supply, w.modulus.mean, circuit),
            None => self.reset(),
        }
    }

    /// Takes in one window's voltage features (per-window, from [`voltage_features`]) and
    /// rewrites them against the averaged `V₋/V₊`.
    pub(crate) fn apply(
        &mut self,
        v: &mut VoltageFeatures,
        currents: &SequencePhasors,
        twice_supply: &ToneFit,
        modulus_mean: f64,
        circuit: &NegativeSequenceCircuit,
    ) {
        let (ratio, cov) = window_unbalance(&v.voltage);
        let now = Held {
            ratio,
            cov,
            frequency_hz: currents.frequency_hz,
        };
        if let Some((r, c, f)) = self.mean() {
            let d = ratio - r;
            let s = add(cov, c);
            let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
            let m2 = if det > 0.0 {
                (s[1][1] * d.re * d.re - 2.0 * s[0][1] * d.re * d.im + s[0][0] * d.im * d.im) / det
            } else {
                f64::INFINITY
            };
            let t = self.cfg.reset_threshold_se;
            if (currents.frequency_hz - f).abs() > self.cfg.frequency_tolerance_hz
                || m2.is_nan()
                || m2 > t * t
            {
                self.held.clear();
            }
        }
        if self.held.len() >= self.cfg.average_windows {
            self.held.pop_front();
        }
        self.held.push_back(now);
        if self.held.len() == 1 {
            // One window: the per-window features as they are.
            v.unbalance = phasor_with(ratio, cov);
            v.unbalance_windows = 1;
            return;
        }
        let Some((r, c, _)) = self.mean() else {
            return;
        };
        *v = features_with_unbalance(
            currents,
            &v.voltage,
            twice_supply,
            modulus_mean,
            circuit,
            v.slip,
            (r, c),
            self.held.len(),
        );
    }
}

fn phasor_with(c: C, cov: [[f64; 2]; 2]) -> Phasor {
    Phasor::new(c.re, c.im, cov)
}

/// A window's `V₋/V₊` and its covariance (the error of `V₊`, relative `≲ 1e-4`, times
/// `|V₋/V₊| ≤ a few %` is neglected).
fn window_unbalance(voltages: &SequencePhasors) -> (C, [[f64; 2]; 2]) {
    let (vp, vn) = (of(&voltages.positive), of(&voltages.negative));
    let inv = C::new(1.0, 0.0) / vp;
    (vn * inv, congruence(matrix(inv), cov(&voltages.negative)))
}

/// The voltage features of one window from the current and voltage sequence phasors (fitted
/// at the same f̂ over the same samples), the 2f tone of Park's modulus and its mean, and the
/// motor's circuit (checked by the caller), with the window's own `V₋` (no averaging).
pub fn voltage_features(
    currents: &SequencePhasors,
    voltages: &SequencePhasors,
    twice_supply: &ToneFit,
    modulus_mean: f64,
    circuit: &NegativeSequenceCircuit,
) -> VoltageFeatures {
    let f = currents.frequency_hz;
    let (ip, vp) = (of(&currents.positive), of(&voltages.positive));
    let yp = ip / vp;
    let slip = circuit.slip_from_admittance(f, [yp.re, yp.im]);
    let own = (of(&voltages.negative), cov(&voltages.negative));
    let mut v = features_at(
        currents,
        voltages,
        twice_supply,
        modulus_mean,
        circuit,
        slip,
        own,
    );
    let (r, c) = window_unbalance(voltages);
    v.unbalance = phasor_with(r, c);
    v.unbalance_windows = 1;
    v
}

/// [`voltage_features`] with `V₋ = r V₊` from an averaged unbalance factor `r` (with its
/// covariance) over `windows` windows.
#[allow(clippy::too_many_arguments)]
fn features_with_unbalance(
    currents: &SequencePhasors,
    voltages: &SequencePhasors,
    twice_supply: &ToneFit,
    modulus_mean: f64,
    circuit: &NegativeSequenceCircuit,
    slip: f64,
    (r, c_r): (C, [[f64; 2]; 2]),
    windows: usize,
) -> VoltageFeatures {
    let vp = of(&voltages.positive);
    let vn = (r * vp, congruence(matrix(vp), c_r));
    let mut v = features_at(
        currents,
        voltages,
        twice_supply,
        modulus_mean,
        circuit,
        slip,
        vn,
    );
    v.unbalance = phasor_with(r, c_r);
    v.unbalance_windows = windows;
    v
}

/// The features with the negative-sequence voltage `vn` (and its covariance) given.
fn features_at(
    currents: &SequencePhasors,
    voltages: &SequencePhasors,
    twice_supply: &ToneFit,
    modulus_mean: f64,
    circuit: &NegativeSequenceCircuit,
    slip: f64,
    (vn, c_vn): (C, [[f64; 2]; 2]),
) -> VoltageFeatures {
    let f = currents.frequency_hz;
    let (ip, im) = (of(&currents.positive), of(&currents.negative));
    let vp = of(&voltages.positive);
    let y = circuit.negative_at(vp.norm(), f, slip);
    let k = C::new(circuit.asymmetry[0], circuit.asymmetry[1]);
    let expected = y * vn + k * ip;
    let c_expected = congruence(matrix(y), c_vn);
    let d = im - expected;
    let c_d = add(cov(&currents.negative), c_expected);
    // ΔI₋ |V₊| / (V₊ |I₊|).
    let turn = C::from_polar(1.0 / ip.norm(), -vp.arg());
    let ratio = d * turn;
    let c_ratio = congruence(matrix(turn), c_d);
    let se = (0.5 * (c_ratio[0][0] + c_ratio[1][1])).max(0.0).sqrt();
    let residual_z = if se > 0.0 { ratio.norm() / se } else { 0.0 };
    // The 2f component of the modulus √1.5 |I₊ e^{jωn} + conj(I₋) e^{−jωn}| is
    // Re(√1.5 I₊ I₋ / |I₊| e^{j2ωn}) to first order (docs/design.md §1.5).
    let ripple = |i2: C| (ip * i2).scale(1.5f64.sqrt() / ip.norm());
    let expected_ripple = ripple(expected);
    let coherent = (twice_supply.frequency_hz - 2.0 * f).abs() <= 1e-9 * f;
    let measured = C::from_polar(twice_supply.amplitude, twice_supply.phase_rad);
    let ripple_residual = if coherent {
        (measured - expected_ripple).norm()
    } else {
        (twice_supply.amplitude - expected_ripple.norm()).abs()
    };
    let mean = if modulus_mean > 0.0 {
        modulus_mean
    } else {
        f64::NAN
    };
    VoltageFeatures {
        voltage: voltages.clone(),
        slip,
        admittance: phasor(y),
        expected_negative: Phasor::new(expected.re, expected.im, c_expected),
        residual: Phasor::new(d.re, d.im, c_d),
        residual_ratio: Phasor::new(ratio.re, ratio.im, c_ratio),
        residual_z,
        ripple_expected_rel: expected_ripple.norm() / mean,
        ripple_residual_rel: ripple_residual / mean,
        unbalance: Phasor::default(),
        unbalance_windows: 1,
    }
}
