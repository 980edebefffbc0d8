//! Verification of the model choices against independent references (test-only):
//! the full coupled 5-current fault model (`docs/design.md` §1.2) integrated by fine-step RK4,
//! and energy balance with losses computed from the physical winding sections.

use std::f64::consts::TAU;

use crate::machine::{FaultLoop, HealthyMachine};
use crate::ode::{midpoint, rk4_step, System};
use crate::params::Motor;
use crate::supply::SupplyModel;
use crate::{simulate, Fault, Load, MotorParams, SimConfig, Simulation, Supply};

/// Solves `a x = b` for 5×5 by Gauss–Jordan with partial pivoting (returns `a⁻¹`).
fn invert5(mut a: [[f64; 5]; 5]) -> [[f64; 5]; 5] {
    let mut inv = [[0.0; 5]; 5];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .expect("non-empty");
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        assert!(d.abs() > 1e-300, "singular");
        for k in 0..5 {
            a[c][k] /= d;
            inv[c][k] /= d;
        }
        for r in 0..5 {
            if r != c {
                let f = a[r][c];
                for k in 0..5 {
                    a[r][k] -= f * a[c][k];
                    inv[r][k] -= f * inv[c][k];
                }
            }
        }
    }
    inv
}

/// The coupled model of `docs/design.md` §2, states `[i_sα, i_sβ, i_rα, i_rβ, i_f, ω_m]`, with
/// `i_sα` the line current of phase a. With an asymmetric stator (per-phase `R_x`, `L_x`)
/// the stator rows carry the full `R_αβ`, `L_σ,αβ` and the shorted section `μ R_a`, `μ L_a`
/// (`docs/design.md §1.9`); for a symmetric stator these are the matrices of
/// `docs/design.md` §1.2.
struct Coupled<'a> {
    motor: &'a Motor,
    supply: &'a SupplyModel,
    load: Load,
    mu: f64,
    rf: f64,
    linv: [[f64; 5]; 5],
    /// R_αβ and phase a's resistance.
    r: [[f64; 2]; 2],
    ra: f64,
}

impl<'a> Coupled<'a> {
    fn new(motor: &'a Motor, supply: &'a SupplyModel, load: Load, fault: Fault) -> Self {
        let m = motor.params();
        let (lr, lm) = (motor.lr, m.magnetizing_h);
        let (ra, la) = (motor.r_phase[0], motor.l_phase[0]);
        let ls_ab = crate::params::clarke_diag(motor.l_phase);
        let mu = fault.fraction;
        let k = 2.0 * mu / 3.0;
        let mut l = [
            [ls_ab[0][0] + lm, ls_ab[0][1], lm, 0.0, -k * (la + lm)],
            [ls_ab[1][0], ls_ab[1][1] + lm, 0.0, lm, 0.0],
            [lm, 0.0, lr, 0.0, -k * lm],
            [0.0, lm, 0.0, lr, 0.0],
            [mu * (la + lm), 0.0, mu * lm, 0.0, -mu * (la + k * lm)],
        ];
        if mu == 0.0 {
            // Row 5 vanishes at μ = 0: keep i_f at zero (its row of b is zero too).
            l[4] = [0.0, 0.0, 0.0, 0.0, 1.0];
        }
        Self {
            motor,
            supply,
            load,
            mu,
            rf: fault.resistance_ohm,
            linv: invert5(l),
            r: crate::params::clarke_diag(motor.r_phase),
            ra,
        }
    }
    fn torque(&self, y: &[f64; 6]) -> f64 {
        let k = 2.0 * self.mu / 3.0;
        1.5 * self.motor.p()
            * self.motor.params().magnetizing_h
            * (y[1] * y[2] - (y[0] - k * y[4]) * y[3])
    }
}

impl System<6> for Coupled<'_> {
    fn derivative(&self, t: f64, y: &[f64; 6], d: &mut [f64; 6]) {
        let m = self.motor.params();
        let (rr, lm, lr) = (m.rotor_resistance_ohm, m.magnetizing_h, self.motor.lr);
        let (r, ra) = (&self.r, self.ra);
        let k = 2.0 * self.mu / 3.0;
        let [va, vb] = self.supply.voltage_ab(t);
        let wr = self.motor.p() * y[5];
        let psi_ra = lr * y[2] + lm * (y[0] - k * y[4]);
        let psi_rb = lr * y[3] + lm * y[1];
        let b = [
            va - r[0][0] * y[0] - r[0][1] * y[1] + k * ra * y[4],
            vb - r[1][0] * y[0] - r[1][1] * y[1],
            -rr * y[2] - wr * psi_rb,
            -rr * y[3] + wr * psi_ra,
            if self.mu == 0.0 {
                0.0
            } else {
                self.rf * y[4] - self.mu * ra * (y[0] - y[4])
            },
        ];
        for (di, row) in d.iter_mut().zip(&self.linv) {
            *di = row.iter().zip(&b).map(|(l, x)| l * x).sum();
        }
        d[5] = (self.torque(y) - self.load.torque_nm(y[5]) - m.friction_nm_s_per_rad * y[5])
            / m.inertia_kg_m2;
    }
}

struct CoupledRun {
    /// (t, i_a, i_b, i_c, i_f) at every output sample.
    samples: Vec<[f64; 5]>,
}

/// Runs the coupled model from the twin's steady initial state at step `h`, recording every
/// `every` steps.
fn run_coupled(cfg: &SimConfig, h: f64, steps: usize, every: usize) -> CoupledRun {
    let sim = Simulation::new(cfg).expect("valid");
    let motor = cfg.motor.check().expect("valid");
    let supply = cfg.supply.check(&cfg.motor).expect("valid");
    let model = Coupled::new(&motor, &supply, cfg.load, cfg.fault);
    let (y5, i_f) = sim.initial;
    let k = 2.0 * cfg.fault.fraction / 3.0;
    let mut y = [y5[0] + k * i_f, y5[1], y5[2], y5[3], i_f, y5[4]];
    let s3 = 3f64.sqrt() / 2.0;
    let mut samples = Vec::new();
    for n in 0..=steps {
        if n % every == 0 {
            samples.push([
                n as f64 * h,
                y[0],
                -0.5 * y[0] + s3 * y[1],
                -0.5 * y[0] - s3 * y[1],
                y[4],
            ]);
        }
        if n < steps {
            rk4_step(&model, n as f64 * h, (n + 1) as f64 * h, &mut y);
        }
    }
    CoupledRun { samples }
}

fn amplitude(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Max deviation of the twin (decoupled, exact fault loop, default step) from the coupled
/// fine-step reference, relative to each signal's amplitude.
fn compare(fault: Fault, h_ref: f64, duration_s: f64) -> (f64, f64, f64) {
    compare_on(MotorParams::default(), fault, h_ref, duration_s)
}

fn compare_on(motor: MotorParams, fault: Fault, h_ref: f64, duration_s: f64) -> (f64, f64, f64) {
    let cfg = SimConfig {
        motor,
        fault,
        duration_s,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let every = ((1.0 / cfg.sample_rate_hz) / h_ref).round() as usize;
    let steps = every * (out.len() - 1);
    let r = run_coupled(&cfg, h_ref, steps, every);
    assert_eq!(r.samples.len(), out.len());
    let mut dmax_line: f64 = 0.0;
    let mut dmax_f: f64 = 0.0;
    for (k, s) in r.samples.iter().enumerate() {
        dmax_line = dmax_line
            .max((s[1] - out.ia[k]).abs())
            .max((s[2] - out.ib[k]).abs())
            .max((s[3] - out.ic[k]).abs());
        dmax_f = dmax_f.max((s[4] - out.fault_current_a[k]).abs());
    }
    let i_amp = amplitude(&out.ia);
    let f_amp = amplitude(&out.fault_current_a);
    // The twin's fault current against the closed-form steady state Re(I_f e^{jωt}).
    let m = cfg.motor.check().expect("valid");
    let want = crate::fault_current_steady_state(&m, &fault, 80.0, 50.0).expect("valid");
    let mut dmax_closed: f64 = 0.0;
    for (k, x) in out.fault_current_a.iter().enumerate() {
        let e = (want * crate::Complex64::from_polar(1.0, TAU * 50.0 * out.time_s(k))).re;
        dmax_closed = dmax_closed.max((x - e).abs());
    }
    (dmax_line / i_amp, dmax_f / f_amp, dmax_closed / want.norm())
}

#[test]
fn coupled_model_agrees_with_decoupled_exact_loop() {
    // Non-stiff faults: τ_f ≈ 0.8 ms and 0.4 ms. Reference RK4 at 1 µs.
    for (mu, rf) in [(0.05, 0.2), (0.10, 1.0)] {
        let fault = Fault {
            fraction: mu,
            resistance_ohm: rf,
            ..Fault::healthy()
        };
        let (dl, df, dc) = compare(fault, 1e-6, 0.06);
        assert!(
            dl < 1e-7 && df < 1e-8,
            "mu={mu} rf={rf}: line {dl:e}, fault {df:e}"
        );
        assert!(dc < 1e-8, "mu={mu} rf={rf}: closed form {dc:e}");
    }
}

#[test]
fn asymmetric_stator_fault_approximation_is_within_its_documented_size() {
    // With per-phase mismatch the reduction drops terms of first order in the mismatch
    // (docs/design.md §1.9). Against the coupled model with the full R_αβ, L_σ,αβ: the fault
    // current within a few 1e-3, the line currents within 1e-4 of their amplitude.
    let motor = MotorParams {
        asymmetry: crate::StatorAsymmetry {
            resistance_rel: [0.04, -0.01, -0.03],
            leakage_rel: [-0.02, 0.05, 0.0],
        },
        ..MotorParams::default()
    };
    // The symmetric reference first: the generalised coupled model is the old one.
    let (dl, df, _) = compare_on(
        MotorParams::default(),
        Fault::on(crate::Phase::A, 0.05, 0.2),
        1e-6,
        0.02,
    );
    assert!(
        dl < 1e-7 && df < 1e-8,
        "symmetric: line {dl:e}, fault {df:e}"
    );
    // Healthy: the twin's asymmetric machine (2×2 stator block) is the coupled model's.
    let (dl, _, _) = compare_on(motor.clone(), Fault::healthy(), 1e-6, 0.02);
    assert!(dl < 1e-7, "healthy asymmetric: line {dl:e}");
    for (mu, rf) in [(0.05, 0.2), (0.10, 1.0)] {
        let (dl, df, _) = compare_on(
            motor.clone(),
            Fault::on(crate::Phase::A, mu, rf),
            1e-6,
            0.06,
        );
        assert!(
            dl < 3e-3 && df < 5e-3,
            "mu={mu} rf={rf}: line {dl:e}, fault {df:e}"
        );
    }
}

#[test]
fn coupled_model_agrees_in_the_stiff_case() {
    // μ = 0.5 %, r_f = 1000 Ω: τ_f ≈ 25 ns. The reference needs a 5 ns step; the twin runs at
    // its default step (50 µs) with the exact loop update.
    let fault = Fault {
        fraction: 0.005,
        resistance_ohm: 1000.0,
        ..Fault::healthy()
    };
    let (dl, df, dc) = compare(fault, 5e-9, 0.0101);
    assert!(
        dl < 1e-7 && df < 1e-8 && dc < 1e-8,
        "line {dl:e}, fault {df:e}, closed {dc:e}"
    );
}

#[test]
fn plain_rk4_on_the_coupled_model_is_unstable_at_the_twin_step() {
    // Why the exact update: RK4 on the coupled stiff model at 25 µs blows up at once.
    let cfg = SimConfig {
        fault: Fault {
            fraction: 0.005,
            resistance_ohm: 1000.0,
            ..Fault::healthy()
        },
        ..SimConfig::default()
    };
    let r = run_coupled(&cfg, 25e-6, 40, 1);
    let last = r.samples.last().expect("samples")[4];
    assert!(!last.is_finite() || last.abs() > 1e6, "{last}");
}

/// Mean powers over `periods` whole supply periods after `settle_s`, from the coupled model
/// at a fine step: (input, winding + fault losses, mechanical) in W.
fn coupled_powers(
    params: MotorParams,
    load: Load,
    fault: Fault,
    periods: usize,
) -> (f64, f64, f64) {
    let cfg = SimConfig {
        motor: params.clone(),
        load,
        fault,
        ..SimConfig::default()
    };
    let sim = Simulation::new(&cfg).expect("valid");
    let motor = params.check().expect("valid");
    let supply = cfg.supply.check(&params).expect("valid");
    let model = Coupled::new(&motor, &supply, load, fault);
    let h = 1e-6;
    let steps = (periods as f64 / 50.0 / h).round() as usize;
    let (y5, i_f) = sim.initial;
    let k = 2.0 * fault.fraction / 3.0;
    let mut y = [y5[0] + k * i_f, y5[1], y5[2], y5[3], i_f, y5[4]];
    let m = motor.params();
    let (rs, rr) = (m.stator_resistance_ohm, m.rotor_resistance_ohm);
    let s3 = 3f64.sqrt() / 2.0;
    let mut acc = [0.0; 3];
    let pw = |t: f64, y: &[f64; 6]| {
        let [va, vb] = supply.voltage_ab(t);
        let p_in = 1.5 * (va * y[0] + vb * y[1]);
        let (ia, ib, ic) = (y[0], -0.5 * y[0] + s3 * y[1], -0.5 * y[0] - s3 * y[1]);
        let mu = fault.fraction;
        // Phase a: the healthy section (1 − μ) Rs carries i_a, the shorted one μ Rs carries
        // i_a − i_f; r_f carries i_f.
        let stator = rs * ((1.0 - mu) * ia * ia + mu * (ia - y[4]).powi(2) + ib * ib + ic * ic);
        let loss =
            stator + 1.5 * rr * (y[2] * y[2] + y[3] * y[3]) + fault.resistance_ohm * y[4] * y[4];
        [p_in, loss, model.torque(y) * y[5]]
    };
    for n in 0..steps {
        let (t0, t1) = (n as f64 * h, (n + 1) as f64 * h);
        let a = pw(t0, &y);
        rk4_step(&model, t0, t1, &mut y);
        let b = pw(t1, &y);
        for i in 0..3 {
            acc[i] += 0.5 * (a[i] + b[i]) * h;
        }
    }
    let t = steps as f64 * h;
    (acc[0] / t, acc[1] / t, acc[2] / t)
}

#[test]
fn energy_balance_in_steady_state() {
    // Input = copper losses (stator sections, rotor, fault resistor) + mechanical power;
    // the stored magnetic and kinetic energy is periodic, so its mean derivative vanishes.
    let cases = [
        (MotorParams::paper_500w(), Load::default(), Fault::healthy()),
        (
            MotorParams::paper_500w(),
            Load::default(),
            Fault {
                fraction: 0.1,
                resistance_ohm: 0.2,
                ..Fault::healthy()
            },
        ),
        (
            MotorParams::abb_2k2(),
            Load::abb_2k2_rated_fan(),
            Fault {
                fraction: 0.05,
                resistance_ohm: 0.5,
                ..Fault::healthy()
            },
        ),
    ];
    for (p, l, f) in cases {
        let (pin, loss, mech) = coupled_powers(p, l, f, 5);
        let err = (pin - loss - mech).abs() / pin;
        assert!(
            err < 1e-6,
            "{f:?}: in {pin} loss {loss} mech {mech} rel {err:e}"
        );
    }
}

#[test]
fn energy_balance_instantaneous_healthy() {
    // d/dt (magnetic + kinetic energy) = p_in − losses − T_L ω_m at every instant, checked by
    // central differences along the twin's own trajectory.
    let p = MotorParams::paper_500w();
    let motor = p.check().expect("valid");
    let supply = Supply::default().check(&p).expect("valid");
    let load = Load::default();
    let cfg = SimConfig {
        start: crate::Start::Standstill,
        ..SimConfig::default()
    };
    let _ = Simulation::new(&cfg).expect("valid");
    let mach = HealthyMachine::new(&motor, &supply, load, 5e-6);
    let h = 5e-6;
    let (ls, lr, lm) = (motor.ls, motor.lr, p.magnetizing_h);
    let w = |y: &[f64; 5]| {
        1.5 * 0.5
            * (ls * (y[0] * y[0] + y[1] * y[1])
                + 2.0 * lm * (y[0] * y[2] + y[1] * y[3])
                + lr * (y[2] * y[2] + y[3] * y[3]))
            + 0.5 * p.inertia_kg_m2 * y[4] * y[4]
    };
    let mut y = [0.0; 5];
    let mut prev = y;
    let mut worst: f64 = 0.0;
    for n in 0..20_000 {
        let mut next = y;
        rk4_step(&mach, n as f64 * h, (n + 1) as f64 * h, &mut next);
        // From 1 ms on: right after the switch-on the energy grows like t² and a central
        // difference over 2h is not yet accurate.
        if n > 200 {
            let t = n as f64 * h;
            let [va, vb] = supply.voltage_ab(t);
            let p_in = 1.5 * (va * y[0] + vb * y[1]);
            let loss = 1.5 * p.stator_resistance_ohm * (y[0] * y[0] + y[1] * y[1])
                + 1.5 * p.rotor_resistance_ohm * (y[2] * y[2] + y[3] * y[3]);
            let dwdt = (w(&next) - w(&prev)) / (2.0 * h);
            let resid = p_in - loss - load.torque_nm(y[4]) * y[4] - dwdt;
            worst = worst.max(resid.abs() / p_in.abs().max(loss).max(1.0));
        }
        prev = y;
        y = next;
    }
    assert!(worst < 1e-3, "{worst:e}");
}

#[test]
fn fault_loop_update_matches_closed_form_for_a_sinusoid() {
    let m = MotorParams::default().check().expect("valid");
    for (mu, rf) in [(0.05, 0.2), (0.005, 1000.0), (1.0, 0.0)] {
        let fault = Fault {
            fraction: mu,
            resistance_ohm: rf,
            ..Fault::healthy()
        };
        let h = 20e-6;
        let fl = FaultLoop::new(&m, &fault, h).expect("faulty");
        let w = TAU * 50.0;
        let want = crate::fault_current_steady_state(&m, &fault, 80.0, 50.0).expect("ok");
        let mut i_f = want.re;
        let mut worst: f64 = 0.0;
        for n in 0..2000 {
            let (t0, t1) = (n as f64 * h, (n + 1) as f64 * h);
            let v = |t: f64| 80.0 * (w * t).cos();
            i_f = fl.step(i_f, v(t0), v(midpoint(t0, t1)), v(t1));
            let exact = (want * crate::Complex64::from_polar(1.0, w * t1)).re;
            worst = worst.max((i_f - exact).abs() / want.norm());
        }
        assert!(worst < 1e-7, "mu={mu} rf={rf}: {worst:e}");
    }
}
