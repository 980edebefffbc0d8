//! Steady state: the per-phase T-equivalent circuit, the operating point, the fault current.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::params::{Fault, Load, Motor};
use crate::{Complex64, TwinError};

/// The per-phase T-equivalent circuit solved at one slip. Phasors are peak values relative to
/// the phase voltage `V∠0`; powers are three-phase totals (W), `1.5·Re(V I*)` with peaks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CircuitPoint {
    /// Slip s = (ω − p ω_m) / ω.
    pub slip: f64,
    /// Supply frequency (Hz).
    pub frequency_hz: f64,
    /// Phase voltage, peak (V).
    pub voltage_peak_v: f64,
    /// Mechanical speed ω_m = (1 − s) ω / p (rad/s).
    pub speed_rad_s: f64,
    /// Stator (line) current phasor (A, peak).
    #[serde(with = "crate::complex")]
    pub stator_current: Complex64,
    /// Rotor current phasor, referred to the stator (A, peak).
    #[serde(with = "crate::complex")]
    pub rotor_current: Complex64,
    /// Electromagnetic torque (N·m).
    pub torque_nm: f64,
    /// Electrical input power (W).
    pub input_power_w: f64,
    /// Stator copper loss 1.5 Rs |I_s|² (W).
    pub stator_copper_loss_w: f64,
    /// Rotor copper loss 1.5 Rr |I_r|² (W).
    pub rotor_copper_loss_w: f64,
    /// Air-gap power T_e ω / p (W).
    pub airgap_power_w: f64,
    /// Mechanical power T_e ω_m (W).
    pub mechanical_power_w: f64,
}

impl CircuitPoint {
    /// RMS of the line current (A).
    pub fn stator_current_rms_a(&self) -> f64 {
        self.stator_current.norm() / std::f64::consts::SQRT_2
    }

    /// Power factor cos φ = P / (1.5 V |I|).
    pub fn power_factor(&self) -> f64 {
        self.input_power_w / (1.5 * self.voltage_peak_v * self.stator_current.norm())
    }
}

/// Steady-state stator and rotor space-vector amplitudes for a supply space vector
/// `A e^{jωt}` (any sign of ω) at constant electrical rotor speed `wr`:
/// `(Rs + jωLs) I_s + jωLm I_r = A`, `Rr I_r + j(ω − ω_r)(Lr I_r + Lm I_s) = 0`.
pub(crate) fn space_vector_response(
    motor: &Motor,
    a: Complex64,
    w: f64,
    wr: f64,
) -> (Complex64, Complex64) {
    let m = motor.params();
    let (rs, rr, lm) = (motor.rs, m.rotor_resistance_ohm, m.magnetizing_h);
    let dw = w - wr;
    // I_r = ρ I_s with ρ = −j Δω Lm / (Rr + j Δω Lr).
    let rho = Complex64::new(0.0, -dw * lm) / Complex64::new(rr, dw * motor.lr);
    let z = Complex64::new(rs, w * motor.ls) + Complex64::new(0.0, w * lm) * rho;
    let is = a / z;
    (is, is * rho)
}

/// Steady response of a possibly asymmetric stator to one supply space vector `A e^{jωt}` at
/// constant `wr`: the stator current is `I e^{jωt} + J e^{−jωt}` (J = 0 for a symmetric
/// stator), returned as `[(I, I_r), (J, J_r)]` with the rotor currents `ρ(±ω) I`, `ρ(−ω) J`.
///
/// The mismatch acts on `i_s` as `R₂ ī_s + d/dt(L₂ ī_s)` (see [`crate::params`]'s
/// `Asymmetric`), which couples exactly the pair ±ω:
/// `A = Z(ω) I + (R₂ + jωL₂) J̄` and `0 = Z(−ω) J + (R₂ − jωL₂) Ī`, so
/// `I = A / (Z(ω) − (R₂ + jωL₂) conj(R₂ − jωL₂) / conj(Z(−ω)))`, `J = −(R₂ − jωL₂) Ī / Z(−ω)`,
/// with `Z(ω)` the mean machine's space-vector impedance. Exact at constant speed.
pub(crate) fn mirrored_response(
    motor: &Motor,
    a: Complex64,
    w: f64,
    wr: f64,
) -> [(Complex64, Complex64); 2] {
    let Some(asym) = &motor.asym else {
        return [
            space_vector_response(motor, a, w, wr),
            (Complex64::default(), Complex64::default()),
        ];
    };
    let (zp, rp) = impedance(motor, w, wr);
    let (zm, rm) = impedance(motor, -w, wr);
    let jw = Complex64::new(0.0, w);
    let m = asym.r2 + jw * asym.l2;
    let n = asym.r2 - jw * asym.l2;
    let i = a / (zp - m * n.conj() / zm.conj());
    let j = -(n * i.conj()) / zm;
    [(i, i * rp), (j, j * rm)]
}

/// The mean machine's space-vector impedance `Z(ω) = Rs + jωLs + jωLm ρ` and the rotor
/// current ratio `ρ = I_r / I_s = −jΔωLm / (Rr + jΔωLr)`, Δω = ω − ω_r.
fn impedance(motor: &Motor, w: f64, wr: f64) -> (Complex64, Complex64) {
    let lm = motor.params().magnetizing_h;
    let dw = w - wr;
    let rho = Complex64::new(0.0, -dw * lm)
        / Complex64::new(motor.params().rotor_resistance_ohm, dw * motor.lr);
    let z = Complex64::new(motor.rs, w * motor.ls) + Complex64::new(0.0, w * lm) * rho;
    (z, rho)
}

/// Torque of one steady rotating component: `1.5 p Lm Im(I_s conj(I_r))` (N·m).
pub(crate) fn component_torque(motor: &Motor, is: Complex64, ir: Complex64) -> f64 {
    1.5 * motor.p() * motor.params().magnetizing_h * (is * ir.conj()).im
}

/// Solves the per-phase T-equivalent circuit (Rs + jωLls, jωLm, Rr/s + jωLlr) at `slip` for
/// a balanced supply of `voltage_peak_v` (phase, peak) at `frequency_hz`. `slip = 0` is
/// synchronous speed (no rotor current; no division by zero). For an asymmetric stator
/// ([`crate::StatorAsymmetry`]) this is the positive-sequence circuit with the phase means of
/// Rs and Lls; the negative-sequence current the mismatch adds is in `docs/design.md §1.9`.
pub fn equivalent_circuit(
    motor: &Motor,
    voltage_peak_v: f64,
    frequency_hz: f64,
    slip: f64,
) -> CircuitPoint {
    let w = TAU * frequency_hz;
    let wr = (1.0 - slip) * w;
    let v = Complex64::new(voltage_peak_v, 0.0);
    let (is, ir) = space_vector_response(motor, v, w, wr);
    let m = motor.params();
    let torque = component_torque(motor, is, ir);
    let speed = wr / motor.p();
    CircuitPoint {
        slip,
        frequency_hz,
        voltage_peak_v,
        speed_rad_s: speed,
        stator_current: is,
        rotor_current: ir,
        torque_nm: torque,
        input_power_w: 1.5 * (v * is.conj()).re,
        stator_copper_loss_w: 1.5 * motor.rs * is.norm_sqr(),
        rotor_copper_loss_w: 1.5 * m.rotor_resistance_ohm * ir.norm_sqr(),
        airgap_power_w: torque * w / motor.p(),
        mechanical_power_w: torque * speed,
    }
}

/// Finds the stable motoring slip where `torque(s) = load(ω_m) + B ω_m`: the first sign
/// change scanning up from s = 0 (the small-slip side of pull-out), refined by bisection.
pub(crate) fn solve_slip(
    motor: &Motor,
    frequency_hz: f64,
    load: &Load,
    torque_at: impl Fn(f64) -> f64,
) -> Result<f64, TwinError> {
    let w = TAU * frequency_hz;
    let b = motor.params().friction_nm_s_per_rad;
    let excess = |s: f64| {
        let wm = (1.0 - s) * w / motor.p();
        torque_at(s) - load.torque_nm(wm) - b * wm
    };
    let mut s_prev = 0.0;
    let mut f_prev = excess(0.0);
    if f_prev >= 0.0 {
        return Ok(0.0);
    }
    let mut best = f64::NEG_INFINITY;
    // Geometric grid from 1e-7 to 1: fine where the torque–slip curve is steep.
    let n = 600;
    for i in 0..=n {
        let s = 1e-7 * (1e7f64).powf(i as f64 / n as f64);
        let f = excess(s);
        best = best.max(torque_at(s));
        if f >= 0.0 {
            let (mut lo, mut hi) = (s_prev, s);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if excess(mid) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(0.5 * (lo + hi));
        }
        s_prev = s;
        f_prev = f;
    }
    let _ = f_prev;
    Err(TwinError::NoOperatingPoint {
        frequency_hz,
        load_torque_nm: -excess(1.0) + torque_at(1.0),
        pullout_torque_nm: best,
    })
}

/// The steady operating point of the motor on a balanced sinusoidal supply
/// (`voltage_peak_v` phase peak at `frequency_hz`) driving `load`: the slip where the
/// equivalent-circuit torque equals load plus friction torque, then the circuit at that slip.
pub fn operating_point(
    motor: &Motor,
    voltage_peak_v: f64,
    frequency_hz: f64,
    load: &Load,
) -> Result<CircuitPoint, TwinError> {
    crate::params::positive("voltage_peak_v", voltage_peak_v)?;
    crate::params::positive("frequency_hz", frequency_hz)?;
    load.check()?;
    let s = solve_slip(motor, frequency_hz, load, |s| {
        equivalent_circuit(motor, voltage_peak_v, frequency_hz, s).torque_nm
    })?;
    Ok(equivalent_circuit(motor, voltage_peak_v, frequency_hz, s))
}

/// Steady-state fault current phasor of the decoupled fault loop (A, peak, relative to the
/// faulted phase's own voltage `V∠0`): `I_f = μ V / (r_f + μ'(R_x + jω L_x))`,
/// μ' = μ(1 − 2μ/3), with R_x, L_x the faulted phase's stator resistance and leakage (Rs, Lls
/// for a symmetric stator). On a positive-sequence supply phase b's voltage is phase a's
/// rotated by −120°, phase c's by +120°. Zero for a healthy fault (μ = 0 or r_f = ∞).
pub fn fault_current_steady_state(
    motor: &Motor,
    fault: &Fault,
    voltage_peak_v: f64,
    frequency_hz: f64,
) -> Result<Complex64, TwinError> {
    fault.check()?;
    if fault.is_healthy() {
        return Ok(Complex64::default());
    }
    let x = fault.phase.index();
    let mup = fault.effective_fraction();
    let z = Complex64::new(
        fault.resistance_ohm + mup * motor.r_phase[x],
        mup * TAU * frequency_hz * motor.l_phase[x],
    );
    Ok(Complex64::from(fault.fraction * voltage_peak_v) / z)
}

/// The healthy motor's negative-sequence admittance `Y₋ = I₋ / V₋` (1/Ω) at `frequency_hz`
/// when the rotor turns at the positive-sequence slip `slip`: the negative-sequence field
/// sees the rotor at slip `2 − s`, so `Y₋ = 1 / Z₂` with `Z₂` the T-equivalent circuit
/// (`Rs + jωLls`, `jωLm`, `Rr/(2 − s) + jωLlr`) of the phase means. `V₋`, `I₋` are the
/// negative-sequence phasors of phase a (`(X_a + a² X_b + a X_c)/3`, `a = e^{j2π/3}`).
/// In space vectors, `V₋` drives `conj(V₋) e^{−jωt}` and `Z₂ = conj(Z(−ω))`
/// (`docs/design.md` §1.9, §9.1). Exact at constant speed.
pub fn negative_sequence_admittance(motor: &Motor, frequency_hz: f64, slip: f64) -> Complex64 {
    let w = TAU * frequency_hz;
    let (z, _) = impedance(motor, -w, (1.0 - slip) * w);
    Complex64::from(1.0) / z.conj()
}

/// [`negative_sequence_admittance`] with the rotor's 2f speed ripple: the torque of the
/// positive- and negative-sequence currents pulsates at 2f, the speed follows through the
/// inertia J and the damping `D = dT_L/dω_m + B` of `load` and friction, and the modulated
/// rotor EMF `−j δω_r ψ_r` has a component at −f that adds to the negative-sequence current
/// in proportion to `V₋`. With `voltage_peak_v` the positive-sequence phase voltage (peak,
/// its angle is immaterial) the effective `Y₋ = I₋ / V₋` is exact to first order in `V₋`
/// (`docs/design.md` §9.3). A rotor of infinite inertia gives [`negative_sequence_admittance`].
pub fn negative_sequence_admittance_with_speed_ripple(
    motor: &Motor,
    load: &Load,
    voltage_peak_v: f64,
    frequency_hz: f64,
    slip: f64,
) -> Complex64 {
    let m = motor.params();
    let w = TAU * frequency_hz;
    let wr = (1.0 - slip) * w;
    let (i, ir) = space_vector_response(motor, Complex64::from(voltage_peak_v), w, wr);
    let lm = m.magnetizing_h;
    let psi = ir.scale(motor.lr) + i.scale(lm);
    let slope = match *load {
        Load::Fan {
            coefficient_nm_s_per_rad,
        } => coefficient_nm_s_per_rad,
        Load::Constant { .. } => 0.0,
    };
    let damping = slope + m.friction_nm_s_per_rad;
    let p = motor.p();
    // conj(W) = g (conj(I) J_r − conj(I_r) J): the −2f speed phasor of the rotor.
    let g =
        Complex64::new(0.0, 1.5 * p * p * lm) / Complex64::new(damping, -2.0 * w * m.inertia_kg_m2);
    let half = Complex64::new(0.0, 0.5) * g * psi;
    let dw = -w - wr;
    // Rotor at −ω: c1 J + c2 J_r = 0; stator: (Rs − jωLs) J − jωLm J_r = conj(V₋).
    let c1 = Complex64::new(0.0, dw * lm) + half * ir.conj();
    let c2 = Complex64::new(m.rotor_resistance_ohm, dw * motor.lr) - half * i.conj();
    let z = Complex64::new(motor.rs, -w * motor.ls) + Complex64::new(0.0, w * lm) * c1 / c2;
    Complex64::from(1.0) / z.conj()
}

/// The symmetrical components `[ΔI₊, ΔI₋]` (A, peak, phase-a reference) of the line currents
/// an inter-turn fault adds on a supply of positive- and negative-sequence phase voltages
/// `v_positive`, `v_negative` at `frequency_hz`, in steady state.
///
/// The fault loop of phase x is driven by that phase's own voltage
/// `V_x = a^{−x} V₊ + a^{x} V₋` (x = 0, 1, 2 for a, b, c), so `I_f = μ V_x / Z_f` with
/// `Z_f = r_f + μ'(R_x + jωL_x)` ([`fault_current_steady_state`]), and the added line
/// currents `μ I_f (2/3 on x, −1/3 on the others)` have `ΔI₊ = a^{x} μ I_f / 3` and
/// `ΔI₋ = a^{−x} μ I_f / 3` (`docs/design.md` §9.2). With an ideal voltage source the
/// healthy machine does not see the loop, so these add to the healthy motor's currents
/// exactly. Zero for a healthy fault.
pub fn fault_sequence_currents(
    motor: &Motor,
    fault: &Fault,
    v_positive: Complex64,
    v_negative: Complex64,
    frequency_hz: f64,
) -> Result<[Complex64; 2], TwinError> {
    crate::params::positive("frequency_hz", frequency_hz)?;
    fault.check()?;
    if fault.is_healthy() {
        return Ok([Complex64::default(); 2]);
    }
    let x = fault.phase.index();
    let ax = Complex64::from_polar(1.0, TAU * x as f64 / 3.0);
    let vx = ax.conj() * v_positive + ax * v_negative;
    let mup = fault.effective_fraction();
    let zf = Complex64::new(
        fault.resistance_ohm + mup * motor.r_phase[x],
        mup * TAU * frequency_hz * motor.l_phase[x],
    );
    let third = vx.scale(fault.fraction * fault.fraction / 3.0) / zf;
    Ok([ax * third, ax.conj() * third])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MotorParams;

    /// The textbook per-phase circuit written out independently.
    fn textbook(m: &MotorParams, v: f64, f: f64, s: f64) -> (f64, f64) {
        let w = TAU * f;
        let zs = Complex64::new(m.stator_resistance_ohm, w * m.stator_leakage_h);
        let zm = Complex64::new(0.0, w * m.magnetizing_h);
        let zr = Complex64::new(m.rotor_resistance_ohm / s, w * m.rotor_leakage_h);
        let z = zs + zm * zr / (zm + zr);
        let is = Complex64::from(v) / z;
        let ir = is * zm / (zm + zr);
        // T = 3 p |I_r,rms|² Rr / (s ω) with peak phasors -> 1.5.
        let t = 1.5 * f64::from(m.pole_pairs) * ir.norm_sqr() * m.rotor_resistance_ohm / (s * w);
        (is.norm(), t)
    }

    #[test]
    fn circuit_matches_textbook_and_balances_power() {
        for p in [MotorParams::paper_500w(), MotorParams::abb_2k2()] {
            let m = p.check().expect("valid");
            for s in [0.01, 0.05, 0.3, 1.0, 1.7] {
                let c = equivalent_circuit(&m, 200.0, 40.0, s);
                let (i, t) = textbook(&p, 200.0, 40.0, s);
                assert!((c.stator_current.norm() - i).abs() < 1e-9 * i);
                assert!((c.torque_nm - t).abs() < 1e-9 * t.abs());
                let lhs = c.input_power_w;
                let rhs = c.stator_copper_loss_w + c.airgap_power_w;
                assert!((lhs - rhs).abs() < 1e-9 * lhs.abs());
                let rhs2 = c.rotor_copper_loss_w + c.mechanical_power_w;
                assert!((c.airgap_power_w - rhs2).abs() < 1e-9 * c.airgap_power_w.abs());
            }
        }
    }

    #[test]
    fn operating_point_balances_torque() {
        let p = MotorParams::abb_2k2();
        let m = p.check().expect("valid");
        let load = crate::Load::abb_2k2_rated_fan();
        let op = operating_point(&m, p.rated_voltage_peak_v, 50.0, &load).expect("carries");
        assert!((op.torque_nm - load.torque_nm(op.speed_rad_s)).abs() < 1e-9);
        // Rated point within a few percent of the nameplate (1436 rpm, 14.6 N·m).
        let rpm = op.speed_rad_s * 30.0 / std::f64::consts::PI;
        assert!((rpm - 1436.0).abs() < 30.0, "{rpm}");
        let heavy = crate::Load::Constant { torque_nm: 500.0 };
        let e = operating_point(&m, p.rated_voltage_peak_v, 50.0, &heavy);
        assert!(
            matches!(e, Err(TwinError::NoOperatingPoint { .. })),
            "{e:?}"
        );
    }
}
