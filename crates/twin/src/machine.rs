//! The machine models: the healthy 5-state machine integrated by RK4, and the exact update of
//! the decoupled fault loop.

use std::cell::Cell;

use crate::ode::System;
use crate::params::{Fault, Load, Motor};
use crate::supply::SupplyModel;
use crate::Complex64;

/// The healthy induction machine in the stationary αβ frame, states
/// `y = [i_sα, i_sβ, i_rα, i_rβ, ω_m]` (A, A, A, A, rad/s), driven by an ideal voltage supply.
///
/// With a fault, `i_sα` here is the *magnetising-side* current `i_sα − k i_f` (k = 2μ/3): the
/// coupled 5×5 fault model reduces exactly to this healthy machine in that variable plus the
/// scalar fault loop ([`FaultLoop`]), so torque and speed are those of the healthy machine.
#[derive(Debug)]
pub(crate) struct HealthyMachine<'a> {
    motor: &'a Motor,
    supply: &'a SupplyModel,
    load: Load,
    /// Three-entry cache of supply evaluations `(t, v_α, v_β)`: a step's start (the previous
    /// step's end), midpoint (evaluated twice by RK4) and end.
    cache: [Cell<(f64, f64, f64)>; 3],
    last: Cell<usize>,
    /// Per constant-frequency regime (before, after a ramp): `e^{−jωh/2}`, `e^{jωh/2}`,
    /// `e^{jωh}` as `(cos, sin)`, for [`Self::prepare_step`].
    rot: [[(f64, f64); 3]; 2],
    /// The fundamental's unit phasor at the end of the last prepared step:
    /// `(t, cos θ, sin θ, steps since the last exact sin/cos)`.
    unit: Cell<(f64, f64, f64, u32)>,
}

/// Steps advanced by rotation between two exact evaluations of the supply angle.
const REANCHOR_STEPS: u32 = 8;

impl<'a> HealthyMachine<'a> {
    /// The machine on `supply`; `h` is the RK4 step [`Self::prepare_step`] will be used with
    /// (any positive value when it is not used).
    pub(crate) fn new(motor: &'a Motor, supply: &'a SupplyModel, load: Load, h: f64) -> Self {
        let (f0, f1) = supply.end_frequencies_hz();
        let rots = |f: f64| {
            let w = std::f64::consts::TAU * f;
            [-0.5 * w * h, 0.5 * w * h, w * h].map(|x| {
                let (s, c) = x.sin_cos();
                (c, s)
            })
        };
        Self {
            motor,
            supply,
            load,
            cache: [
                Cell::new((f64::NAN, 0.0, 0.0)),
                Cell::new((f64::NAN, 0.0, 0.0)),
                Cell::new((f64::NAN, 0.0, 0.0)),
            ],
            last: Cell::new(0),
            rot: [rots(f0), rots(f1)],
            unit: Cell::new((f64::NAN, 1.0, 0.0, 0)),
        }
    }

    /// Supply voltage `[v_α, v_β]` at t, from the cache when t was just evaluated.
    #[inline]
    pub(crate) fn voltage(&self, t: f64) -> [f64; 2] {
        for c in &self.cache {
            let (tc, a, b) = c.get();
            if tc == t {
                return [a, b];
            }
        }
        let v = self.supply.voltage_ab(t);
        let slot = (self.last.get() + 1) % 3;
        self.cache[slot].set((t, v[0], v[1]));
        self.last.set(slot);
        v
    }

    /// Fills the cache for the step `[t0, t1]` of length h (as given to [`Self::new`])
    /// without evaluating sin/cos on most steps: the fundamental's unit phasor `e^{jθ}` at
    /// the midpoint and the end is the one at `t0` rotated by `e^{jωh/2}` and `e^{jωh}`;
    /// every [`REANCHOR_STEPS`] steps (and after any gap) the end is evaluated exactly and
    /// the midpoint rotated back from it, so rounding cannot accumulate (a few ulp of the
    /// voltage). While the frequency ramps, does nothing (the step then evaluates the
    /// supply directly, angle in closed form).
    #[inline]
    pub(crate) fn prepare_step(&self, t0: f64, t1: f64) {
        let Some(r) = self.supply.constant_regime(t0, t1) else {
            return;
        };
        let tm = crate::ode::midpoint(t0, t1);
        let [back, half, full] = self.rot[r];
        let rotate = |(c, s): (f64, f64), (rc, rs): (f64, f64)| (c * rc - s * rs, s * rc + c * rs);
        let (tu, c0, s0, n) = self.unit.get();
        let (um, u1, n1) = if tu == t0 && n + 1 < REANCHOR_STEPS {
            (rotate((c0, s0), half), rotate((c0, s0), full), n + 1)
        } else {
            let (s1, c1) = self.supply.angle_rad(t1).sin_cos();
            (rotate((c1, s1), back), (c1, s1), 0)
        };
        self.unit.set((t1, u1.0, u1.1, n1));
        let vm = self.supply.voltage_from_unit(tm, um.0, um.1);
        let v1 = self.supply.voltage_from_unit(t1, u1.0, u1.1);
        let p = (0..3)
            .find(|&i| self.cache[i].get().0 == t0)
            .unwrap_or(self.last.get());
        let (sm, s1) = ((p + 1) % 3, (p + 2) % 3);
        self.cache[sm].set((tm, vm[0], vm[1]));
        self.cache[s1].set((t1, v1[0], v1[1]));
        self.last.set(s1);
    }

    /// Electromagnetic torque (N·m) of a state: `1.5 p Lm (i_sβ i_rα − i_sα i_rβ)`.
    #[inline]
    pub(crate) fn torque(&self, y: &[f64; 5]) -> f64 {
        1.5 * self.motor.p() * self.motor.params().magnetizing_h * (y[1] * y[2] - y[0] * y[3])
    }
}

impl System<5> for HealthyMachine<'_> {
    #[inline]
    fn derivative(&self, t: f64, y: &[f64; 5], d: &mut [f64; 5]) {
        let m = self.motor.params();
        let (rs, rr, lm) = (
            m.stator_resistance_ohm,
            m.rotor_resistance_ohm,
            m.magnetizing_h,
        );
        let (ls, lr) = (self.motor.ls, self.motor.lr);
        let [va, vb] = self.voltage(t);
        let wr = self.motor.p() * y[4];
        let psi_ra = lr * y[2] + lm * y[0];
        let psi_rb = lr * y[3] + lm * y[1];
        if let Some(asym) = &self.motor.asym {
            // Asymmetric stator: [L_σ,αβ + Lm I, Lm I; Lm I, Lr I] d[i_s; i_r]/dt = b with the
            // full 2×2 R_αβ; the rotor derivative is eliminated, the stator block inverted once.
            let r = &asym.r;
            let b1 = va - r[0][0] * y[0] - r[0][1] * y[1];
            let b2 = vb - r[1][0] * y[0] - r[1][1] * y[1];
            let b3 = -rr * y[2] - wr * psi_rb;
            let b4 = -rr * y[3] + wr * psi_ra;
            let g = lm / lr;
            let (c1, c2) = (b1 - g * b3, b2 - g * b4);
            let si = &asym.s_inv;
            d[0] = si[0][0] * c1 + si[0][1] * c2;
            d[1] = si[1][0] * c1 + si[1][1] * c2;
            d[2] = (b3 - lm * d[0]) / lr;
            d[3] = (b4 - lm * d[1]) / lr;
            let te = self.torque(y);
            d[4] =
                (te - self.load.torque_nm(y[4]) - m.friction_nm_s_per_rad * y[4]) / m.inertia_kg_m2;
            return;
        }
        let b1 = va - rs * y[0];
        let b2 = vb - rs * y[1];
        let b3 = -rr * y[2] - wr * psi_rb;
        let b4 = -rr * y[3] + wr * psi_ra;
        let inv = self.motor.inv_det;
        d[0] = (lr * b1 - lm * b3) * inv;
        d[1] = (lr * b2 - lm * b4) * inv;
        d[2] = (ls * b3 - lm * b1) * inv;
        d[3] = (ls * b4 - lm * b2) * inv;
        let te = self.torque(y);
        d[4] = (te - self.load.torque_nm(y[4]) - m.friction_nm_s_per_rad * y[4]) / m.inertia_kg_m2;
    }
}

/// Eigenvalues (1/s) of the healthy machine's electrical system at electrical rotor speed
/// `wr` (rad/s): those of the 2×2 complex space-vector system; the real 4×4 system has these
/// and their conjugates.
pub(crate) fn electrical_eigenvalues(motor: &Motor, wr: f64) -> [Complex64; 2] {
    let m = motor.params();
    let (rs, rr, lm) = (motor.rs, m.rotor_resistance_ohm, m.magnetizing_h);
    let (ls, lr, det) = (motor.ls, motor.lr, motor.det);
    // L d/dt [i_s; i_r] = -R [i_s; i_r], R = [[Rs, 0], [-j wr Lm, Rr - j wr Lr]].
    let j = Complex64::new(0.0, 1.0);
    let r = [
        [Complex64::from(rs), Complex64::default()],
        [-(j.scale(wr * lm)), Complex64::from(rr) - j.scale(wr * lr)],
    ];
    let linv = [[lr / det, -lm / det], [-lm / det, ls / det]];
    let mut a = [[Complex64::default(); 2]; 2];
    for (i, row) in a.iter_mut().enumerate() {
        for (k, e) in row.iter_mut().enumerate() {
            *e = -(r[0][k].scale(linv[i][0]) + r[1][k].scale(linv[i][1]));
        }
    }
    let tr = a[0][0] + a[1][1];
    let dt = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let half = tr.scale(0.5);
    let disc = principal_sqrt(half * half - dt);
    [half + disc, half - disc]
}

/// Principal square root in the algebraic form `√((|z| + x)/2) ± j√((|z| − x)/2)`, the sign
/// of `y`: the step bound of [`electrical_eigenvalues`] depends on its last bits, and this form
/// keeps them (num-complex's `sqrt` goes through polar form and rounds differently).
fn principal_sqrt(z: Complex64) -> Complex64 {
    let r = z.norm();
    let re = ((r + z.re) * 0.5).max(0.0).sqrt();
    let im = ((r - z.re) * 0.5).max(0.0).sqrt();
    Complex64::new(re, if z.im < 0.0 { -im } else { im })
}

/// The decoupled fault loop `μ' Lls di_f/dt = μ v_α − (r_f + μ' Rs) i_f`, i.e.
/// `di_f/dt = −a i_f + c v_α(t)`, advanced exactly for a v_α that is quadratic over the step
/// (interpolated through the RK4 nodes t₀, t₀+h/2, t₀+h). The update
/// `i_f ← e^{−ah} i_f + w₀ v₀ + w_m v_m + w₁ v₁` is unconditionally stable, however stiff the
/// loop (τ_f = 1/a down to nanoseconds).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaultLoop {
    /// k = 2μ/3: line-current share of i_f in phase a.
    pub(crate) k: f64,
    decay: f64,
    w0: f64,
    wm: f64,
    w1: f64,
    /// a (1/s) and c (1/H) of the ODE.
    pub(crate) a: f64,
    pub(crate) c: f64,
}

/// `I_n(z) = ∫₀¹ e^{−z(1−σ)} σⁿ dσ` for n = 0, 1, 2.
fn exp_moments(z: f64) -> [f64; 3] {
    if z < 1.0 {
        // Series I_n = Σ_m (−z)^m n! / (m+n+1)!, converges fast for z < 1.
        let mut out = [0.0; 3];
        for (n, o) in out.iter_mut().enumerate() {
            let nf: f64 = (1..=n).map(|x| x as f64).product();
            // term_m = (−z)^m / (m+n+1)!
            let mut denom: f64 = (1..=n + 1).map(|x| x as f64).product();
            let mut pow = 1.0;
            let mut sum = 0.0;
            for m in 0..30 {
                if m > 0 {
                    pow *= -z;
                    denom *= (m + n + 1) as f64;
                }
                sum += pow / denom;
            }
            *o = nf * sum;
        }
        out
    } else {
        // Recurrence I_n = (1 − n I_{n−1}) / z, stable for z ≥ 1.
        let i0 = -(-z).exp_m1() / z;
        let i1 = (1.0 - i0) / z;
        let i2 = (1.0 - 2.0 * i1) / z;
        [i0, i1, i2]
    }
}

impl FaultLoop {
    /// `None` when the fault carries no current (μ = 0 or r_f = ∞).
    pub(crate) fn new(motor: &Motor, fault: &Fault, h: f64) -> Option<Self> {
        if fault.is_healthy() {
            return None;
        }
        let x = fault.phase.index();
        let mu = fault.fraction;
        let mup = fault.effective_fraction();
        let l = mup * motor.l_phase[x];
        let a = (fault.resistance_ohm + mup * motor.r_phase[x]) / l;
        let c = mu / l;
        let z = a * h;
        let [i0, i1, i2] = exp_moments(z);
        // v(σ) = v0 + b1 σ + b2 σ², b1 = −3v0 + 4vm − v1, b2 = 2v0 − 4vm + 2v1.
        let ch = c * h;
        Some(Self {
            k: 2.0 * mu / 3.0,
            decay: (-z).exp(),
            w0: ch * (i0 - 3.0 * i1 + 2.0 * i2),
            wm: ch * (4.0 * i1 - 4.0 * i2),
            w1: ch * (2.0 * i2 - i1),
            a,
            c,
        })
    }

    /// One step: fault current after the step from the one before and v_α at the nodes.
    #[inline]
    pub(crate) fn step(&self, i_f: f64, v0: f64, vm: f64, v1: f64) -> f64 {
        self.decay * i_f + self.w0 * v0 + self.wm * vm + self.w1 * v1
    }

    /// Steady-state response to `v_α = Re(A e^{jωt})`: `i_f = Re(H A e^{jωt})`,
    /// `H = c / (a + jω)`.
    pub(crate) fn response(&self, w: f64) -> Complex64 {
        Complex64::from(self.c) / Complex64::new(self.a, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_recurrence_agree_at_the_switch() {
        let a = exp_moments(1.0 - 1e-12);
        let b = exp_moments(1.0);
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-12, "{i}: {a:?} {b:?}");
        }
        // Quadrature check at z = 0.3 and z = 7.
        for z in [0.3, 7.0] {
            let m = exp_moments(z);
            let n = 20000;
            for (k, mk) in m.iter().enumerate() {
                let mut s = 0.0;
                for i in 0..n {
                    let x = (i as f64 + 0.5) / n as f64;
                    s += (-z * (1.0 - x)).exp() * x.powi(k as i32) / n as f64;
                }
                assert!((s - mk).abs() < 1e-8, "z={z} k={k}");
            }
        }
    }

    #[test]
    fn prepared_steps_match_the_direct_supply_evaluation() {
        // The rotation recurrence of prepare_step against the closed-form supply, through
        // harmonics, unbalance, a ramp (direct evaluation) and the regime after it.
        let p = crate::MotorParams::default();
        let motor = p.check().expect("valid");
        let supply = crate::Supply {
            negative_sequence_fraction: 0.03,
            harmonics: [5, 7, 13]
                .map(|order| crate::Harmonic {
                    order,
                    fraction: 0.02,
                    phase_rad: 0.1 * f64::from(order),
                })
                .to_vec(),
            ramp: Some(crate::Ramp {
                start_s: 0.1,
                duration_s: 0.2,
                to_hz: 60.0,
            }),
            ..crate::Supply::default()
        }
        .check(&p)
        .expect("valid");
        let h = 50e-6;
        let mach = HealthyMachine::new(&motor, &supply, Load::default(), h);
        let mut worst: f64 = 0.0;
        for n in 0..10_000u32 {
            let (t0, t1) = (f64::from(n) * h, f64::from(n + 1) * h);
            mach.prepare_step(t0, t1);
            for t in [t0, crate::ode::midpoint(t0, t1), t1] {
                let (v, e) = (mach.voltage(t), supply.voltage_ab(t));
                worst = worst.max((v[0] - e[0]).abs()).max((v[1] - e[1]).abs());
            }
        }
        assert!(worst < 1e-12 * 80.0, "{worst:e}");
        assert!(worst > 0.0, "the recurrence is in use");
    }

    #[test]
    fn eigenvalues_match_the_design_notes() {
        let motor = crate::MotorParams::paper_500w().check().expect("valid");
        // Near synchronous speed of the default (slip a few %).
        let ev = electrical_eigenvalues(&motor, 2.0 * std::f64::consts::PI * 50.0 * 0.97);
        let mut re: Vec<f64> = ev.iter().map(|e| e.re).collect();
        re.sort_by(f64::total_cmp);
        // docs/design.md: about -883 ± 184j and -41 ± 126j s⁻¹.
        assert!((re[0] + 883.0).abs() < 30.0, "{ev:?}");
        assert!((re[1] + 41.0).abs() < 10.0, "{ev:?}");
    }
}
