//! The simulation: configuration, validation, the integration loop, the output.

use serde::{Deserialize, Serialize};

use crate::machine::{electrical_eigenvalues, FaultLoop, HealthyMachine};
use crate::ode::{midpoint, rk4_max_stable_step, rk4_step};
use crate::params::Phase;
use crate::params::{non_negative, positive, Fault, Load, Motor};
use crate::steady::{component_torque, equivalent_circuit, mirrored_response, solve_slip};
use crate::supply::SupplyModel;
use crate::{CircuitPoint, Complex64, MotorParams, SensorModel, Supply, TwinError};

/// Largest internal step chosen automatically (s). The machine's fastest mode (≈ −900 s⁻¹
/// for the presets) and a 50 Hz supply are integrated to a few 1e-8 relative at this step
/// (2 steps per sample at 10 kHz).
pub const MAX_AUTO_STEP_S: f64 = 50e-6;

/// The most output samples one run may hold (≈ 5.5 h at 10 kHz).
pub const MAX_SAMPLES: usize = 200_000_000;

/// Initial state of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The equivalent-circuit steady state at the initial supply: speed from the operating
    /// point, currents (and fault current) from the phasors of every supply component.
    #[default]
    SteadyState,
    /// Standstill, zero currents (a direct-on-line start).
    Standstill,
}

/// Everything one simulation needs. `Default`: the paper's 500 W motor at 50 Hz with its fan
/// load, healthy, ideal sensor, 1 s at 10 kHz from steady state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// The motor.
    pub motor: MotorParams,
    /// The supply.
    pub supply: Supply,
    /// The shaft load.
    pub load: Load,
    /// The stator inter-turn fault (μ = 0: healthy).
    pub fault: Fault,
    /// The current sensor.
    pub sensor: SensorModel,
    /// Length of the recorded output (s), > 0; `round(duration_s · sample_rate_hz)` samples.
    pub duration_s: f64,
    /// Output sample rate (Hz), > 0.
    pub sample_rate_hz: f64,
    /// Internal RK4 step (s). `None`: the largest step ≤ [`MAX_AUTO_STEP_S`] that divides the
    /// output period. Must divide the output period and lie inside RK4's stability region.
    pub internal_step_s: Option<f64>,
    /// Simulated time discarded before the first output sample (s), ≥ 0, rounded to whole
    /// output samples. Output times are clock times, so they start at this value.
    pub settling_s: f64,
    /// Initial state.
    pub start: Start,
    /// Record the terminal voltages in [`SimOutput::va`], `vb`, `vc` (default false).
    pub record_voltages: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            motor: MotorParams::default(),
            supply: Supply::default(),
            load: Load::default(),
            fault: Fault::default(),
            sensor: SensorModel::default(),
            duration_s: 1.0,
            sample_rate_hz: 10_000.0,
            internal_step_s: None,
            settling_s: 0.0,
            start: Start::SteadyState,
            record_voltages: false,
        }
    }
}

/// The result of a run: samples at `sample_rate_hz`, sample k at clock time
/// `start_time_s + k / sample_rate_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimOutput {
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Clock time of sample 0 (s).
    pub start_time_s: f64,
    /// Internal RK4 step used (s).
    pub internal_step_s: f64,
    /// Line current of phase a, after the sensor model (A).
    pub ia: Vec<f64>,
    /// Line current of phase b, after the sensor model (A).
    pub ib: Vec<f64>,
    /// Line current of phase c, after the sensor model (A).
    pub ic: Vec<f64>,
    /// Mechanical rotor speed ω_m (rad/s).
    pub speed_rad_s: Vec<f64>,
    /// Electromagnetic torque T_e (N·m).
    pub torque_nm: Vec<f64>,
    /// Current in the shorted section's fault resistor i_f (A); zeros when healthy.
    pub fault_current_a: Vec<f64>,
    /// Phase-a terminal voltage (V) when [`SimConfig::record_voltages`] is set, else empty:
    /// the supply's phase voltage without its zero-sequence part, i.e. the voltage against
    /// the winding's star point for a symmetric stator (against a resistor-star virtual
    /// neutral in general), after the sensor's voltage noise.
    #[serde(default)]
    pub va: Vec<f64>,
    /// Phase-b terminal voltage (V), as [`SimOutput::va`].
    #[serde(default)]
    pub vb: Vec<f64>,
    /// Phase-c terminal voltage (V), as [`SimOutput::va`].
    #[serde(default)]
    pub vc: Vec<f64>,
}

impl SimOutput {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.ia.len()
    }

    /// True when no samples were produced.
    pub fn is_empty(&self) -> bool {
        self.ia.is_empty()
    }

    /// Clock time of sample `k` (s).
    pub fn time_s(&self, k: usize) -> f64 {
        self.start_time_s + k as f64 / self.sample_rate_hz
    }
}

/// A validated simulation, ready to [`run`](Simulation::run).
#[derive(Debug, Clone)]
pub struct Simulation {
    motor: Motor,
    supply: SupplyModel,
    load: Load,
    fault: Fault,
    sensor: SensorModel,
    sample_rate_hz: f64,
    substeps: usize,
    h: f64,
    settle_samples: usize,
    samples: usize,
    start: Start,
    record_voltages: bool,
    pub(crate) initial: ([f64; 5], f64),
    operating_point: Option<CircuitPoint>,
}

impl Simulation {
    /// Validates the configuration once: parameters, step divisibility and RK4 stability,
    /// and (for [`Start::SteadyState`]) the operating point.
    pub fn new(cfg: &SimConfig) -> Result<Self, TwinError> {
        let motor = cfg.motor.check()?;
        let supply = cfg.supply.check(&cfg.motor)?;
        cfg.load.check()?;
        cfg.fault.check()?;
        cfg.sensor.check()?;
        positive("duration_s", cfg.duration_s)?;
        positive("sample_rate_hz", cfg.sample_rate_hz)?;
        non_negative("settling_s", cfg.settling_s)?;
        let period = 1.0 / cfg.sample_rate_hz;
        let (substeps, h) = match cfg.internal_step_s {
            None => {
                let n = (period / MAX_AUTO_STEP_S).ceil().max(1.0);
                (n as usize, period / n)
            }
            Some(h) => {
                positive("internal_step_s", h)?;
                let n = (period / h).round();
                if n < 1.0 || (n * h - period).abs() > 1e-9 * period {
                    return Err(TwinError::StepNotDivisor {
                        internal_step_s: h,
                        output_period_s: period,
                    });
                }
                (n as usize, period / n)
            }
        };
        let max_h = max_stable_step(&motor, &supply);
        if h > max_h {
            return Err(TwinError::UnstableStep {
                internal_step_s: h,
                max_stable_step_s: max_h,
            });
        }
        let samples_f = (cfg.duration_s * cfg.sample_rate_hz).round();
        let settle_f = (cfg.settling_s * cfg.sample_rate_hz).round();
        if samples_f < 1.0 {
            return Err(TwinError::InvalidParameter {
                name: "duration_s",
                value: cfg.duration_s,
                requirement:
                    "must cover at least one output sample (duration_s x sample_rate_hz >= 0.5)",
            });
        }
        if samples_f + settle_f > MAX_SAMPLES as f64 {
            return Err(TwinError::TooManySamples {
                samples: samples_f,
                limit: MAX_SAMPLES,
            });
        }
        let mut sim = Self {
            motor,
            supply,
            load: cfg.load,
            fault: cfg.fault,
            sensor: cfg.sensor,
            sample_rate_hz: cfg.sample_rate_hz,
            substeps,
            h,
            settle_samples: settle_f as usize,
            samples: samples_f as usize,
            start: cfg.start,
            record_voltages: cfg.record_voltages,
            initial: ([0.0; 5], 0.0),
            operating_point: None,
        };
        if sim.start == Start::SteadyState {
            sim.steady_initial_state()?;
        }
        Ok(sim)
    }

    /// The internal RK4 step (s).
    pub fn internal_step_s(&self) -> f64 {
        self.h
    }

    /// The fundamental's equivalent-circuit operating point the run starts from
    /// (`None` for [`Start::Standstill`]).
    pub fn operating_point(&self) -> Option<&CircuitPoint> {
        self.operating_point.as_ref()
    }

    /// Initial state from the steady state of every supply component at constant speed.
    fn steady_initial_state(&mut self) -> Result<(), TwinError> {
        let comps = self.supply.components_at_start();
        let w0 = comps[0].1;
        let f0 = w0 / std::f64::consts::TAU;
        let motor = &self.motor;
        // Average torque of all components at the speed of slip s (cross terms average out).
        let torque_at = |s: f64| {
            let wr = (1.0 - s) * w0;
            comps
                .iter()
                .map(|&(a, w)| {
                    mirrored_response(motor, a, w, wr)
                        .iter()
                        .map(|&(is, ir)| component_torque(motor, is, ir))
                        .sum::<f64>()
                })
                .sum::<f64>()
        };
        let s = solve_slip(motor, f0, &self.load, torque_at)?;
        let wr = (1.0 - s) * w0;
        let mut y = [0.0; 5];
        y[4] = wr / motor.p();
        let mut i_f = 0.0;
        // A fault with an onset is switched off at the start.
        let fl =
            FaultLoop::new(motor, &self.fault, self.h).filter(|_| self.fault.onset_s.is_none());
        for &(a, w) in &comps {
            for (is, ir) in mirrored_response(motor, a, w, wr) {
                y[0] += is.re;
                y[1] += is.im;
                y[2] += ir.re;
                y[3] += ir.im;
            }
            if let Some(fl) = &fl {
                // The faulted phase's voltage Re(ū_x A e^{jωt}) drives the loop.
                let drive = match self.fault.phase {
                    Phase::A => a,
                    p => {
                        let (c, sn) = p.axis();
                        Complex64::new(c, -sn) * a
                    }
                };
                i_f += (fl.response(w) * drive).re;
            }
        }
        self.initial = (y, i_f);
        self.operating_point = Some(equivalent_circuit(
            motor,
            self.supply.amplitude_at(f0),
            f0,
            s,
        ));
        Ok(())
    }

    /// Runs the simulation: RK4 on the healthy machine, the exact update of the decoupled
    /// fault loop, decimation to the output rate, then the sensor model.
    pub fn run(&self) -> Result<SimOutput, TwinError> {
        let mut stepper = Stepper::new(self);
        let mut out = self.empty_output(self.samples, 0);
        stepper.advance(self.samples, &mut out)?;
        self.sensor.apply(&mut out.ia, &mut out.ib, &mut out.ic)?;
        if self.record_voltages {
            self.sensor
                .apply_voltages(&mut out.va, &mut out.vb, &mut out.vc)?;
        }
        Ok(out)
    }

    /// The run in consecutive pieces of at most `chunk_samples` output samples (at least
    /// 1), so that memory stays at one piece whatever the duration: the samples, pieces
    /// joined, are bit for bit those of [`run`](Self::run) (the same integration, the
    /// sensor's noise drawn from one generator in the same order).
    pub fn chunks(&self, chunk_samples: usize) -> SimChunks<'_> {
        SimChunks {
            stepper: Stepper::new(self),
            chunk: chunk_samples.max(1),
            done: 0,
            current_rng: self.sensor.current_rng(),
            voltage_rng: self.sensor.voltage_rng(),
            failed: false,
            spare: None,
        }
    }

    /// Number of output samples of the run.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// An output with room for `n` samples, its first one output sample `first`.
    fn empty_output(&self, n: usize, first: usize) -> SimOutput {
        let mut out = SimOutput {
            sample_rate_hz: self.sample_rate_hz,
            start_time_s: 0.0,
            internal_step_s: self.h,
            ia: Vec::new(),
            ib: Vec::new(),
            ic: Vec::new(),
            speed_rad_s: Vec::new(),
            torque_nm: Vec::new(),
            fault_current_a: Vec::new(),
            va: Vec::new(),
            vb: Vec::new(),
            vc: Vec::new(),
        };
        self.reset_output(&mut out, n, first);
        out
    }

    /// Empties `out` (keeping its vectors' memory) and makes it the output of `n` samples
    /// from output sample `first`, as [`empty_output`](Self::empty_output) makes one.
    fn reset_output(&self, out: &mut SimOutput, n: usize, first: usize) {
        let nv = if self.record_voltages { n } else { 0 };
        out.sample_rate_hz = self.sample_rate_hz;
        // As SimOutput::time_s of the whole run gives sample `first`, to the bit.
        out.start_time_s =
            self.settle_samples as f64 / self.sample_rate_hz + first as f64 / self.sample_rate_hz;
        out.internal_step_s = self.h;
        for (v, room) in [
            (&mut out.ia, n),
            (&mut out.ib, n),
            (&mut out.ic, n),
            (&mut out.speed_rad_s, n),
            (&mut out.torque_nm, n),
            (&mut out.fault_current_a, n),
            (&mut out.va, nv),
            (&mut out.vb, nv),
            (&mut out.vc, nv),
        ] {
            v.clear();
            v.reserve(room);
        }
    }
}

/// One piece of a run from [`Simulation::chunks`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimChunk {
    /// Index of the piece's first sample in the whole run.
    pub first_index: usize,
    /// The piece's samples. Its `start_time_s` is the clock time of its first sample, bit
    /// for bit as [`SimOutput::time_s`] of the whole run gives it (within a piece, times
    /// from its own `time_s` may differ from the whole run's in the last bit).
    pub output: SimOutput,
}

/// The pieces of a run, in order (see [`Simulation::chunks`]); after an error it ends.
#[derive(Debug)]
pub struct SimChunks<'a> {
    stepper: Stepper<'a>,
    chunk: usize,
    done: usize,
    current_rng: rand_chacha::ChaCha8Rng,
    voltage_rng: rand_chacha::ChaCha8Rng,
    failed: bool,
    /// An earlier piece's output given back ([`recycle`](Self::recycle)), filled next.
    spare: Option<SimOutput>,
}

impl SimChunks<'_> {
    /// Gives back the output of a piece the caller is done with: the next piece is written
    /// into its vectors instead of new ones. A caller that hands pieces to another thread
    /// and returns them keeps a fixed set of buffers, and the twin's thread no longer
    /// touches fresh memory (page faults were ≈ 9 % of its time in `simulate`,
    /// docs/results.md "Writing logs"). The samples are the same.
    pub fn recycle(&mut self, spent: SimOutput) {
        self.spare = Some(spent);
    }
}

impl Iterator for SimChunks<'_> {
    type Item = Result<SimChunk, TwinError>;

    fn next(&mut self) -> Option<Self::Item> {
        let sim = self.stepper.sim;
        if self.failed || self.done >= sim.samples {
            return None;
        }
        let n = self.chunk.min(sim.samples - self.done);
        let mut out = match self.spare.take() {
            Some(mut spent) => {
                sim.reset_output(&mut spent, n, self.done);
                spent
            }
            None => sim.empty_output(n, self.done),
        };
        let result = (|| {
            if self.done == 0 {
                sim.sensor.check()?;
            }
            self.stepper.advance(n, &mut out)?;
            sim.sensor
                .apply_with(&mut self.current_rng, &mut out.ia, &mut out.ib, &mut out.ic)?;
            if sim.record_voltages {
                sim.sensor.apply_voltages_with(
                    &mut self.voltage_rng,
                    &mut out.va,
                    &mut out.vb,
                    &mut out.vc,
                )?;
            }
            Ok(())
        })();
        if let Err(e) = result {
            self.failed = true;
            return Some(Err(e));
        }
        let first_index = self.done;
        self.done += n;
        Some(Ok(SimChunk {
            first_index,
            output: out,
        }))
    }
}

/// The state of a run between output samples: the integration of the healthy machine and
/// the fault loop, before the sensor.
#[derive(Debug)]
struct Stepper<'a> {
    sim: &'a Simulation,
    machine: HealthyMachine<'a>,
    fault: Option<FaultLoop>,
    /// The loop update for the part of the onset step after the onset.
    part: Option<FaultLoop>,
    onset: Option<f64>,
    y: [f64; 5],
    i_f: f64,
    step: u64,
    v0: f64,
    /// Next sample (settling samples included).
    k: usize,
}

impl<'a> Stepper<'a> {
    fn new(sim: &'a Simulation) -> Self {
        let machine = HealthyMachine::new(&sim.motor, &sim.supply, sim.load, sim.h);
        let fault = FaultLoop::new(&sim.motor, &sim.fault, sim.h);
        // The onset: the first step that reaches past it starts the loop at the onset time
        // (from i_f = 0) with a loop update built for the remaining part of that step.
        let onset = sim.fault.onset_s.filter(|_| fault.is_some());
        let part = onset.and_then(|t_on| {
            // The step n with n h < t_on < (n + 1) h, clock times computed as in the loop.
            let mut n = (t_on / sim.h).floor().max(0.0) as u64;
            if (n + 1) as f64 * sim.h <= t_on {
                n += 1;
            }
            let (t0, t1) = (n as f64 * sim.h, (n + 1) as f64 * sim.h);
            (t0 < t_on && t_on < t1)
                .then(|| FaultLoop::new(&sim.motor, &sim.fault, t1 - t_on))
                .flatten()
        });
        let (y, i_f) = sim.initial;
        let mut st = Self {
            sim,
            machine,
            fault,
            part,
            onset,
            y,
            i_f,
            step: 0,
            v0: 0.0,
            k: 0,
        };
        st.v0 = st.project(st.machine.voltage(0.0));
        st
    }

    /// The faulted phase's voltage from [v_α, v_β] (phase a: v_α itself).
    #[inline]
    fn project(&self, v: [f64; 2]) -> f64 {
        match self.sim.fault.phase {
            Phase::A => v[0],
            p => {
                let (ux, uy) = p.axis();
                ux * v[0] + uy * v[1]
            }
        }
    }

    /// Appends the next `n` output samples (before the sensor) to `out`, integrating
    /// through the settling samples first.
    fn advance(&mut self, n: usize, out: &mut SimOutput) -> Result<(), TwinError> {
        let sim = self.sim;
        let total = sim.settle_samples + sim.samples;
        let sqrt3_2 = 3f64.sqrt() / 2.0;
        let phase = sim.fault.phase;
        let (ux, uy) = phase.axis();
        let end = (self.k.max(sim.settle_samples) + n).min(total);
        while self.k < end {
            let k = self.k;
            let y = &mut self.y;
            if !(y.iter().all(|v| v.is_finite()) && self.i_f.is_finite()) {
                return Err(TwinError::Diverged {
                    sample: k.saturating_sub(sim.settle_samples),
                    time_s: k as f64 / sim.sample_rate_hz,
                });
            }
            if k >= sim.settle_samples {
                let k_f = self.fault.map_or(0.0, |f| f.k);
                let i_f = self.i_f;
                let (ialpha, ibeta) = match phase {
                    Phase::A => (y[0] + k_f * i_f, y[1]),
                    _ => (y[0] + ux * k_f * i_f, y[1] + uy * k_f * i_f),
                };
                out.ia.push(ialpha);
                out.ib.push(-0.5 * ialpha + sqrt3_2 * ibeta);
                out.ic.push(-0.5 * ialpha - sqrt3_2 * ibeta);
                out.speed_rad_s.push(y[4]);
                out.torque_nm.push(self.machine.torque(y));
                out.fault_current_a.push(i_f);
                if sim.record_voltages {
                    let [va, vb] = self.machine.voltage(self.step as f64 * sim.h);
                    out.va.push(va);
                    out.vb.push(-0.5 * va + sqrt3_2 * vb);
                    out.vc.push(-0.5 * va - sqrt3_2 * vb);
                }
            }
            self.k += 1;
            if k + 1 == total {
                break;
            }
            for _ in 0..sim.substeps {
                let t0 = self.step as f64 * sim.h;
                let t1 = (self.step + 1) as f64 * sim.h;
                self.machine.prepare_step(t0, t1);
                rk4_step(&self.machine, t0, t1, &mut self.y);
                if let Some(f) = &self.fault {
                    // Both come from the machine's cache of this step's supply evaluations.
                    let vm = self.project(self.machine.voltage(midpoint(t0, t1)));
                    let v1 = self.project(self.machine.voltage(t1));
                    match self.onset {
                        Some(t_on) if t1 <= t_on => {}
                        Some(t_on) if t0 < t_on => {
                            if let Some(part) = &self.part {
                                let von = self.project(sim.supply.voltage_ab(t_on));
                                let vmid = self.project(sim.supply.voltage_ab(midpoint(t_on, t1)));
                                self.i_f = part.step(0.0, von, vmid, v1);
                            }
                        }
                        _ => self.i_f = f.step(self.i_f, self.v0, vm, v1),
                    }
                    self.v0 = v1;
                }
                self.step += 1;
            }
        }
        Ok(())
    }
}

/// Largest stable RK4 step over the electrical modes at rotor speeds from standstill to 10 %
/// above the highest synchronous speed the supply reaches (s).
fn max_stable_step(motor: &Motor, supply: &SupplyModel) -> f64 {
    let wmax = 1.1 * std::f64::consts::TAU * supply.max_frequency_hz();
    let mut h = f64::INFINITY;
    for i in 0..=32 {
        let wr = wmax * f64::from(i) / 32.0;
        for ev in electrical_eigenvalues(motor, wr) {
            h = h.min(rk4_max_stable_step(ev));
        }
    }
    h
}

/// Validates `cfg` and runs it: see [`Simulation::new`] and [`Simulation::run`].
pub fn simulate(cfg: &SimConfig) -> Result<SimOutput, TwinError> {
    Simulation::new(cfg)?.run()
}
