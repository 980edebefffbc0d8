//! # motordiag-twin: a digital twin of a three-phase induction motor
//!
//! Simulates a star-connected (floating neutral) squirrel-cage induction motor on a V/f
//! voltage supply, healthy or with a stator inter-turn short circuit, and returns the three
//! line currents a current sensor would see, plus speed, electromagnetic torque and the fault
//! current, sampled at an output rate (10 kHz by default).
//!
//! ## The model
//!
//! Stationary αβ frame (amplitude-invariant Clarke), rotor referred to the stator,
//! `Ls = Lls + Lm`, `Lr = Llr + Lm`, `ω_r = p ω_m`:
//!
//! ```text
//! v_s = Rs i_s + dψ_s/dt,           ψ_s = Ls i_s + Lm i_r
//! 0   = Rr i_r + dψ_r/dt − jω_r ψ_r, ψ_r = Lr i_r + Lm i_s
//! T_e = 1.5 p Lm (i_sβ i_rα − i_sα i_rβ),   J dω_m/dt = T_e − T_L(ω_m) − B ω_m
//! ```
//!
//! **Fault** (Tallam et al. 2002): a fraction μ of phase a's turns is shorted through r_f.
//! With `k = 2μ/3` the coupled 5-current model (states `i_sα, i_sβ, i_rα, i_rβ, i_f`, derived in
//! `docs/design.md` §1.2–1.3) has the exact property that, in the variable `i'_sα = i_sα − k i_f`,
//! its first four rows and the torque are *those of the healthy machine*, and its fifth row
//! becomes a scalar loop driven by the supply alone:
//!
//! ```text
//! μ' Lls di_f/dt = μ v_α − (r_f + μ' Rs) i_f,     μ' = μ (1 − 2μ/3)
//! i_a = i'_sα + (2/3) μ i_f,   i_b,c = healthy − (1/3) μ i_f
//! ```
//!
//! This holds for any ideal voltage supply (ramps, unbalance and harmonics included). The
//! twin uses it: the healthy machine is integrated by fixed-step RK4 ([`ode`]), and the fault
//! loop, whose time constant `τ_f = μ' Lls / (r_f + μ' Rs)` falls to 25 ns at μ = 0.5 %,
//! r_f = 1000 Ω (RK4 would need steps below 70 ns), is advanced by its exact exponential
//! solution for a supply voltage interpolated quadratically through the RK4 nodes, which is
//! stable for any step. μ = 0 or r_f = ∞ simply switch the loop off (no division by zero).
//! The tests check this against a fine-step RK4 of the full coupled model, stiff case
//! included. At constant frequency the supply's angle is advanced by a rotation
//! recurrence (`e^{jωh/2}` per half step, harmonics as integer powers of the fundamental's
//! unit phasor), re-anchored on an exact sin/cos every 8 RK4 steps: the voltages agree
//! with the closed form to 1e-12 relative, the currents of a 2 s run with those of a run
//! evaluating the closed form at every node to 4e-13. A consequence worth knowing: with an ideal voltage supply the fault changes
//! neither torque nor speed, only the line currents.
//!
//! **Fault on phase b or c** ([`Fault::phase`]). The machine is symmetric under a rotation
//! of the αβ frame by ±120°, so the fault on phase x is the phase-a fault with the faulted
//! winding's axis `u_x` (0°, +120°, −120° for a, b, c; [`Phase::axis`]) in place of the α
//! axis: the magnetising-side current is `i'_s = i_s − k i_f u_x`, the loop is driven by the
//! phase's own voltage `v_x = u_x · v_s`, and the line currents are
//! `i_x = healthy + (2/3) μ i_f` on the faulted phase and `healthy − (1/3) μ i_f` on the two
//! others. The reduction stays exact.
//!
//! **Onset** ([`Fault::onset_s`]). Before the onset the loop carries no current; at it the
//! loop starts from `i_f = 0` (a switch closing). The step that contains the onset advances
//! the loop by the same exact update built for the part of the step after the onset, so the
//! switch-in instant is exact, not rounded to the step. Since the healthy machine does not
//! see the loop, every sample before the onset is bit-identical to the healthy run.
//!
//! **Stator asymmetry** ([`StatorAsymmetry`]). Per-phase stator resistance and leakage of a
//! star winding with floating neutral map exactly to the αβ frame as the symmetric 2×2
//! matrices `T diag(R_a, R_b, R_c) T⁺` (the zero-sequence current is zero, and the Clarke
//! matrix T removes the neutral-point voltage); the twin integrates them with the full
//! matrices, and all-zero deviations take the symmetric path bit for bit. A healthy
//! asymmetric motor on a balanced supply draws the negative-sequence current of the sequence
//! networks, `I₂ = −ΔZ₁ I₁ / Z₂`. With a fault, the asymmetry breaks the exact reduction by
//! terms of first order in the mismatch: the twin keeps the decoupled loop with the faulted
//! phase's own resistance and leakage and drops those terms (for ±5 % mismatch and solid
//! faults, measured against the coupled model: 3.4e-3 of the fault current, 1.6e-3 of the
//! line currents). Derivations: `docs/design.md` §1.9.
//!
//! **Steady state.** For a supply space vector `A e^{jωt}` at constant `ω_r` the currents
//! are `I_s e^{jωt}`, `I_r e^{jωt}` with `Rr I_r + j(ω − ω_r) ψ_r = 0`, which, divided by the
//! slip `s = (ω − ω_r)/ω`, is the per-phase T-equivalent circuit ([`equivalent_circuit`]).
//! [`operating_point`] solves `T_e(s) = T_L + B ω_m` on the stable side of pull-out; the run
//! starts from it, so a short simulation is in steady state from sample 0. The fault loop's
//! steady state is `I_f = μ V / (r_f + μ'(Rs + jω Lls))` ([`fault_current_steady_state`]).
//! Its footprint on Park's vector is a modulus ripple at 2f of about `√1.5 · k · |I_f|`
//! peak to peak.
//!
//! **Supply** ([`Supply`]): V/f, `V = scale · V_rated · f / f_rated`, a linear frequency
//! ramp with the exact angle `θ = 2π ∫ f dt`, unbalance as a negative-sequence fraction,
//! harmonics. **Sensor** ([`SensorModel`]): per-phase gain and offset, seeded Gaussian noise
//! and ADC quantisation on the phase currents, seeded noise on the recorded terminal voltages
//! ([`SimConfig::record_voltages`]).
//!
//! **A motor from its nameplate** ([`MotorParams::from_nameplate`], [`Nameplate`]). The
//! rated-point method: the T circuit is fitted to draw the rated current and input power
//! (`P/η`) at the rated slip while delivering the rated torque, with the leakage set to a
//! typical 0.15 pu split 40/60 as for NEMA design B (IEEE Std 112), the stator resistance
//! carrying every loss but the rotor copper loss, and the magnetising reactance and rotor
//! resistance in closed form. Missing efficiency comes from the power factor or the IE3
//! minimum of IEC 60034-30-1; missing poles from the speed; a delta winding is replaced by
//! its equivalent star. [`Nameplate::rated_load`] is the rated torque `P/ω_m`.
//!
//! ## Example
//!
//! ```
//! use motordiag_twin::{simulate, Fault, SimConfig, SensorModel};
//!
//! let cfg = SimConfig {
//!     duration_s: 0.1,
//!     fault: Fault { fraction: 0.05, resistance_ohm: 0.2, ..Fault::healthy() },
//!     sensor: SensorModel { noise_std_a: 0.01, seed: 7, ..SensorModel::default() },
//!     ..SimConfig::default()
//! };
//! let out = simulate(&cfg)?;
//! assert_eq!(out.len(), 1000); // 0.1 s at 10 kHz
//! // The line currents of a star winding with a floating neutral sum to zero (up to noise).
//! let k = 500;
//! assert!((out.ia[k] + out.ib[k] + out.ic[k]).abs() < 0.1);
//! // Below synchronous speed of the 2-pole, 50 Hz default (314.16 rad/s): slip ≈ 9 %.
//! assert!(out.speed_rad_s[k] > 250.0 && out.speed_rad_s[k] < 314.16);
//! # Ok::<(), motordiag_twin::TwinError>(())
//! ```

mod complex;
mod error;
mod machine;
mod nameplate;
pub mod ode;
mod params;
mod sensor;
mod sim;
mod steady;
mod supply;

pub use error::TwinError;
pub use nameplate::{
    ie3_efficiency, Connection, Nameplate, KW_PER_HP, LEAKAGE_PU, MAX_POWER_RATIO,
    MIN_RATED_PF_ETA, RATED_SLIP_RANGE, STATOR_LEAKAGE_SHARE,
};
/// The complex type of the twin's phasors and eigenvalues (num-complex's, re-exported so that
/// a user of the twin names it without a second dependency).
pub use num_complex::Complex64;
pub use params::{Fault, Load, Motor, MotorParams, Phase, RatedPoint, StatorAsymmetry};
pub use sensor::SensorModel;
pub use sim::{
    simulate, SimChunk, SimChunks, SimConfig, SimOutput, Simulation, Start, MAX_AUTO_STEP_S,
    MAX_SAMPLES,
};
pub use steady::{
    equivalent_circuit, fault_current_steady_state, fault_sequence_currents,
    negative_sequence_admittance, negative_sequence_admittance_with_speed_ripple, operating_point,
    CircuitPoint,
};
pub use supply::{Harmonic, Ramp, Supply};
#[cfg(test)]
mod verify;
