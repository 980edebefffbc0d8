//! The calibrated motor: a twin of this motor, what its recordings hold beyond the twin, its
//! healthy baseline and the fit report, as a TOML file.

use motordiag_twin::{Harmonic, Load, MotorParams, SensorModel, SimConfig, Supply};
use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::CalibrateError;

// The baseline's types live beside the model that carries them (a model trained for this
// motor records its baseline for its reports): one definition, one TOML and JSON form.
pub use motordiag_diagnose::{Baseline, FeatureStats};

/// Where the current scale came from (recording units per ampere).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScaleSource {
    /// Given by the user.
    Stated,
    /// Taken as amperes (1): the currents fit this motor's circuit at a load within its
    /// rating.
    #[default]
    Amperes,
    /// Fitted: the recording's level divided by what the twin draws at the stated or held
    /// load.
    Fitted,
}

/// Where each log's load came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LoadSource {
    /// Given by the user.
    Stated,
    /// From the current level on the equivalent circuit (the scale known).
    #[default]
    FromCurrent,
    /// Held unloaded: the current level could not be amperes of this motor within its
    /// rating, so it was taken as an unknown scale (the load then cannot be told).
    HeldUnloaded,
}

/// What was fitted for one healthy log, and how well.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogFit {
    /// Windows measured.
    pub windows: usize,
    /// Supply frequency (Hz, mean of the windows).
    pub supply_hz: f64,
    /// Positive-sequence current after the sensor gains (recording units, peak).
    pub current_peak: f64,
    /// Load torque (N·m).
    pub load_torque_nm: f64,
    /// Measured |I−|/|I+| (mean phasors).
    pub negative_sequence: f64,
    /// Spread of |I−|/|I+| between the log's windows, as the RMS distance of the windows'
    /// complex ratios from their mean.
    pub negative_sequence_window_spread: f64,
    /// The equivalent supply unbalance V−/V+ fitted to this log: fraction and angle (rad).
    pub unbalance: [f64; 2],
    /// Zero sequence left in the phasors with the shared sensor gains, relative to |I+|
    /// (0 for sensors that differ by their gains alone and did not move between logs).
    pub zero_sequence_left: f64,
    /// This log's own sensor gains (mean 1, the scale not included): those that leave its
    /// zero sequence smallest under the same prior.
    pub gains: [f64; 3],
    /// RMS misfit of the calibrated twin's per-phase phasors, relative to |I+|.
    pub phasor_residual_rel: f64,
    /// Largest window fit residual (the quantity the diagnosis gates on).
    pub max_window_residual_rel: f64,
}

/// One log left out of the calibration: calibrated and trained on the others, then
/// diagnosed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeldOut {
    /// Index of the log.
    pub log: usize,
    /// Windows with a verdict.
    pub decided: usize,
    /// Windows read as fault (fault probability 0.5 or more).
    pub fault_windows: usize,
    /// Largest fault probability (1 − P(healthy)) over its windows.
    pub max_fault_probability: f64,
    /// Whether the log was flagged faulty (at that threshold, by the log rule).
    pub flagged: bool,
}

/// How well the fit reproduces the healthy logs, what was fitted and what was held.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FitSummary {
    /// Iterations of the sensor-gain fit.
    pub iterations: usize,
    /// RMS of the phasor residual after the fit, relative to the mean current amplitude.
    pub residual_rel: f64,
    /// Measured negative-to-positive sequence ratio |I−|/|I+| (mean over logs).
    pub measured_negative_sequence: f64,
    /// The calibrated twin's |I−|/|I+| (mean over logs).
    pub fitted_negative_sequence: f64,
    /// Whether the magnetising inductance was refitted (an unloaded motor drawing less than
    /// the nameplate's no-load current).
    pub magnetizing_refitted: bool,
    /// Recording units per ampere, folded into the sensor gains.
    #[serde(default)]
    pub current_scale: f64,
    /// Where the scale came from.
    #[serde(default)]
    pub scale_source: ScaleSource,
    /// Where the loads came from.
    #[serde(default)]
    pub load_source: LoadSource,
    /// The motor's own negative sequence, common to its logs: the mean equivalent supply
    /// unbalance V−/V+ (fraction, angle in rad). From currents at one load point winding
    /// asymmetry and supply unbalance draw the same I−; this term carries both.
    #[serde(default)]
    pub common_unbalance: [f64; 2],
    /// RMS distance of the logs' equivalent unbalances from the common one (fraction): the
    /// drift of the mains between recordings.
    #[serde(default)]
    pub unbalance_spread: f64,
    /// RMS distance of the logs' complex I−/I+ from their mean: the healthy negative
    /// sequence's spread between recordings, the floor a fault must rise above.
    #[serde(default)]
    pub negative_sequence_spread: f64,
    /// Largest window fit residual over all healthy windows.
    #[serde(default)]
    pub max_window_residual_rel: f64,
    /// RMS of the recorded interference (what the twin does not model), relative to the
    /// mean fundamental, RMS·√2.
    #[serde(default)]
    pub interference_rel: f64,
    /// Per log.
    #[serde(default)]
    pub logs: Vec<LogFit>,
    /// Each log left out in turn (empty with one log).
    #[serde(default)]
    pub held_out: Vec<HeldOut>,
    /// What the fit found questionable, in words.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// What the recordings hold beyond the twin (slot and eccentricity lines, aliased content,
/// the sensors' own noise): the residual of each healthy log after its offset, fundamental
/// and harmonics, quantised to `lsb` per step, per phase, with the log's fundamental (its
/// frequency and phase a's phase per window), so that `train --motor` adds it to the twin's
/// runs in the same phase relation to the fundamental as it was recorded in: lines that
/// come in pairs f_x ± f (a modulation of the flux) keep their relation to it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Interference {
    /// Sample rate of the recordings (Hz).
    pub sample_rate_hz: f64,
    /// Quantisation step (recording units).
    pub lsb: f64,
    /// Per healthy log.
    pub logs: Vec<InterferenceLog>,
}

/// One healthy log's residual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct InterferenceLog {
    /// Samples per window of the fundamental's track.
    pub window_len: usize,
    /// Per window from the log's start: supply frequency (Hz) and phase a's fundamental
    /// phase at the window's first sample (rad, x = A cos(ωn + φ)).
    pub fundamental: Vec<[f64; 2]>,
    /// Phase a's residual in steps of `lsb`.
    pub ia: Vec<i16>,
    /// Phase b's.
    pub ib: Vec<i16>,
    /// Phase c's.
    pub ic: Vec<i16>,
}

impl Interference {
    /// Whether nothing usable was recorded.
    pub fn is_empty(&self) -> bool {
        (0..self.logs.len()).all(|k| self.usable(k).is_none())
    }

    /// Log `log` (wrapping over the logs), when it holds samples and a fundamental track.
    /// Logs are not skipped, so that log k stays paired with operating point k.
    fn usable(&self, log: usize) -> Option<&InterferenceLog> {
        let l = self.logs.get(log % self.logs.len().max(1))?;
        (!l.ia.is_empty()
            && l.ia.len() == l.ib.len()
            && l.ia.len() == l.ic.len()
            && l.fundamental.len() >= l.ia.len().div_ceil(l.window_len.max(1))
            && l.window_len > 0)
            .then_some(l)
    }

    /// `n` samples per phase of log `log`'s interference (wrapping over the logs) for run
    /// `run` of a twin whose phase a's fundamental has phase `phase_rad` at the run's first
    /// sample and runs at `supply_hz`. The piece starts at a sample where the recorded
    /// fundamental had the twin's phase (within a degree where the log has such samples, the
    /// closest otherwise), chosen among those by the golden ratio of `run`; a run longer
    /// than the log goes on from another aligned sample. `None` when nothing was recorded.
    pub fn segment(
        &self,
        log: usize,
        run: usize,
        n: usize,
        phase_rad: f64,
        supply_hz: f64,
    ) -> Option<[Vec<f64>; 3]> {
        let spans = self.spans(log, run, n, phase_rad, supply_hz)?;
        let l = self.usable(log)?;
        let mut out: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(n));
        for r in spans {
            self.add_span(l, r, &mut out);
        }
        Some(out)
    }

    /// Appends the samples `r` of log `l`, in amperes (the recording's units).
    fn add_span(&self, l: &InterferenceLog, r: Range<usize>, out: &mut [Vec<f64>; 3]) {
        for (o, src) in out.iter_mut().zip([&l.ia, &l.ib, &l.ic]) {
            o.extend(src[r.clone()].iter().map(|&v| f64::from(v) * self.lsb));
        }
    }

    /// Where [`Interference::segment`]'s `n` samples come from: the ranges of the recording
    /// it joins, in order, their lengths summing to `n`. Which start each range takes depends
    /// on the whole run's `n`, so a run replayed piece by piece ([`InterferenceReplay`]) is
    /// the run replayed at once.
    fn spans(
        &self,
        log: usize,
        run: usize,
        n: usize,
        phase_rad: f64,
        supply_hz: f64,
    ) -> Option<Vec<Range<usize>>> {
        let l = self.usable(log)?;
        let len = l.ia.len();
        let fs = self.sample_rate_hz;
        let tau = std::f64::consts::TAU;
        let golden = 0.618_033_988_749_894_9;
        let mut spans = Vec::new();
        let mut j = 0usize;
        while j < n {
            let piece = spans.len();
            let want = phase_rad + tau * supply_hz * j as f64 / fs;
            let error = |i: usize| {
                let e = (l.phase_at(i, fs) - want).rem_euclid(tau);
                e.min(tau - e)
            };
            let tol = 1f64.to_radians();
            // A start within a degree of the twin's phase that leaves room for the rest of the
            // run; else the closest start with room, if within 5° (a log sampled at 1 kHz
            // holds a 60 Hz phase only every 7.2°); else, when no start with room is close
            // (the run is about as long as the log), an aligned start anywhere, the rest
            // coming from another aligned piece. Never a start far off the recorded phase:
            // replayed there, the interference's relation to the fundamental breaks and the
            // Park modulus ripples unlike the recording (a 5 s run of a 5 s log read a 2f
            // ripple of 10 % against the recording's 3.5 %).
            let room = if len >= n - j { len - (n - j) + 1 } else { len };
            let pick = |c: &[usize]| {
                c[(((run + piece) as f64 * golden).fract() * c.len() as f64) as usize % c.len()]
            };
            let closest = |r: std::ops::Range<usize>| {
                r.min_by(|&a, &b| error(a).total_cmp(&error(b)))
                    .unwrap_or(0)
            };
            let with_room: Vec<usize> = (0..room).filter(|&i| error(i) <= tol).collect();
            let from = if !with_room.is_empty() {
                pick(&with_room)
            } else {
                let nearest_with_room = closest(0..room);
                if error(nearest_with_room) <= 5f64.to_radians() {
                    nearest_with_room
                } else {
                    let anywhere: Vec<usize> = (0..len).filter(|&i| error(i) <= tol).collect();
                    if anywhere.is_empty() {
                        closest(0..len)
                    } else {
                        pick(&anywhere)
                    }
                }
            };
            let take = (len - from).min(n - j);
            spans.push(from..from + take);
            j += take;
        }
        Some(spans)
    }
}

/// A motor's recorded interference replayed onto a twin run piece by piece, in the phase
/// relation to the fundamental it was recorded in (`docs/design.md` §10.3): what
/// `simulate --motor PROFILE` adds to the twin, as `train --motor` adds it to its runs.
#[derive(Debug, Clone)]
pub struct InterferenceReplay<'a> {
    interference: &'a Interference,
    /// Where the run's samples come from in log 0, chosen for the whole run.
    spans: Vec<Range<usize>>,
}

impl InterferenceReplay<'_> {
    /// Adds the interference to samples `first..first + n` of the run (`n` the phases'
    /// length): the samples the whole run would get at once, whatever its pieces' sizes.
    pub fn add_to(&self, first: usize, phases: [&mut [f64]; 3]) {
        let Some(l) = self.interference.usable(0) else {
            return;
        };
        let n = phases[0].len();
        let mut at = 0usize;
        let [pa, pb, pc] = phases;
        for r in &self.spans {
            let (lo, hi) = (at.max(first), (at + r.len()).min(first + n));
            if lo < hi {
                let src = r.start + (lo - at)..r.start + (hi - at);
                for (x, rec) in [&mut *pa, &mut *pb, &mut *pc]
                    .into_iter()
                    .zip([&l.ia, &l.ib, &l.ic])
                {
                    x[lo - first..hi - first]
                        .iter_mut()
                        .zip(&rec[src.clone()])
                        .for_each(|(v, &e)| *v += f64::from(e) * self.interference.lsb);
                }
            }
            at += r.len();
            if at >= first + n {
                break;
            }
        }
    }
}

impl InterferenceLog {
    /// The recorded fundamental's phase (phase a, rad) at sample `i`: its window's phase at
    /// the window's start, advanced at the window's frequency.
    pub fn phase_at(&self, i: usize, sample_rate_hz: f64) -> f64 {
        let w = (i / self.window_len.max(1)).min(self.fundamental.len().saturating_sub(1));
        let [f, phi] = self.fundamental[w];
        phi + std::f64::consts::TAU * f * (i - w * self.window_len) as f64 / sample_rate_hz
    }
}

/// One healthy log's operating point, as the twin reproduces it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Supply frequency (Hz).
    pub supply_hz: f64,
    /// Load torque (N·m).
    pub load_torque_nm: f64,
    /// Equivalent supply unbalance V−/V+: fraction and angle (rad).
    pub unbalance: [f64; 2],
    /// Sensor gains, the current scale included.
    pub gain: [f64; 3],
}

/// A motor calibrated from its healthy logs: its twin and its healthy baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorProfile {
    /// The motor's parameters.
    pub motor: MotorParams,
    /// The supply frequency of the healthy logs (Hz, mean).
    pub supply_hz: f64,
    /// The sample rate of the healthy logs (Hz).
    pub sample_rate_hz: f64,
    /// The load torque found per healthy log (N·m); [`MotorProfile::sim_config`] runs at
    /// their mean.
    pub load_torque_nm: Vec<f64>,
    /// The supply frequency per healthy log (Hz), beside `load_torque_nm`.
    #[serde(default)]
    pub supply_hz_per_log: Vec<f64>,
    /// The equivalent supply unbalance per healthy log: V−/V+ fraction and angle (rad).
    #[serde(default)]
    pub unbalance_per_log: Vec<[f64; 2]>,
    /// The current sensors: per-phase gains (the current scale included) and offsets;
    /// the noise is in the recorded interference when there is one.
    pub sensor: SensorModel,
    /// Supply voltage harmonics (fractions of the fundamental, phases).
    pub harmonics: Vec<Harmonic>,
    /// The features of the healthy windows.
    pub baseline: Baseline,
    /// How well the fit reproduces the logs.
    pub fit: FitSummary,
    /// A window is "cannot tell" when its fit residual exceeds this (the healthy logs'
    /// largest, with a margin).
    #[serde(default)]
    pub max_residual_rel: Option<f64>,
    /// A window is "cannot tell, check the wiring" when its currents' zero sequence
    /// |I₀|/|I₊| exceeds this (the healthy logs' largest, with a margin).
    #[serde(default)]
    pub max_zero_sequence_rel: Option<f64>,
    /// A window reads fault when its fault probability (1 − P(healthy)) reaches this (set
    /// above what the healthy logs left out of calibration reached); `None`: 0.5.
    #[serde(default)]
    pub fault_probability: Option<f64>,
    /// What the recordings hold beyond the twin.
    #[serde(default)]
    pub interference: Interference,
}

impl MotorProfile {
    /// The load the twin runs at: constant torque at the mean fitted torque.
    pub fn load(&self) -> Load {
        let n = self.load_torque_nm.len().max(1) as f64;
        Load::Constant {
            torque_nm: self.load_torque_nm.iter().sum::<f64>() / n,
        }
    }

    /// A healthy twin run of this motor (`duration_s` long, noise from `seed`) at the mean
    /// operating point and the common unbalance, without the recorded interference; callers
    /// set the fault, the supply frequency or the duration on the result.
    pub fn sim_config(&self, duration_s: f64, seed: u64) -> SimConfig {
        let [u, angle] = self.fit.common_unbalance;
        SimConfig {
            motor: self.motor.clone(),
            supply: Supply {
                frequency_hz: self.supply_hz,
                harmonics: self.harmonics.clone(),
                negative_sequence_fraction: u,
                negative_sequence_angle_rad: angle,
                ..Supply::default()
            },
            load: self.load(),
            sensor: SensorModel {
                seed,
                ..self.sensor
            },
            duration_s,
            sample_rate_hz: self.sample_rate_hz,
            ..SimConfig::default()
        }
    }

    /// What a model trained for this motor records of it, and what `report --motor` draws:
    /// the healthy twin at the mean operating point ([`MotorProfile::sim_config`], seed 0)
    /// and the healthy baseline; `profile` names the file it was read from.
    pub fn record(&self, profile: Option<&str>) -> motordiag_diagnose::MotorRecord {
        motordiag_diagnose::MotorRecord {
            profile: profile.map(str::to_string),
            twin: self.sim_config(1.0, 0),
            baseline: self.baseline.clone(),
        }
    }

    /// The recorded interference replayed onto runs of `cfg` (this motor's twin at a constant
    /// supply frequency; its fault aside), the twin's phase measured on a healthy run of it
    /// without the supply harmonics, which the recording holds already; `None` when nothing
    /// was recorded or `cfg` is not at the recordings' sample rate.
    ///
    /// # Errors
    /// The twin's, or a run too short to measure the fundamental's phase on.
    pub fn interference_replay(
        &self,
        cfg: &SimConfig,
    ) -> Result<Option<InterferenceReplay<'_>>, CalibrateError> {
        // Nothing recorded at this rate, or a run too short to measure the twin's phase on
        // (the tone fit needs 4 samples): no replay.
        if self.interference.is_empty()
            || cfg.sample_rate_hz != self.interference.sample_rate_hz
            || cfg.duration_s.min(1.0) * cfg.sample_rate_hz < 4.0
        {
            return Ok(None);
        }
        let f = cfg.supply.frequency_hz;
        let mut probe = cfg.clone();
        probe.fault = motordiag_twin::Fault::healthy();
        probe.supply.harmonics.clear();
        probe.duration_s = cfg.duration_s.min(1.0);
        probe.sensor.noise_std_a = 0.0;
        probe.sensor.adc_lsb_a = 0.0;
        probe.record_voltages = false;
        let out = motordiag_twin::simulate(&probe).map_err(CalibrateError::Twin)?;
        let phase_rad = motordiag_features::fit_tone(&out.ia, cfg.sample_rate_hz, f)
            .map_err(CalibrateError::TwinResponse)?
            .phase_rad;
        // The twin's sample count (`motordiag_twin::Simulation::samples`).
        let n = (cfg.duration_s * cfg.sample_rate_hz).round() as usize;
        Ok(self
            .interference
            .spans(0, 0, n, phase_rad, f)
            .map(|spans| InterferenceReplay {
                interference: &self.interference,
                spans,
            }))
    }

    /// The operating points of the healthy logs, one per log.
    pub fn operating_points(&self) -> Vec<OperatingPoint> {
        self.load_torque_nm
            .iter()
            .enumerate()
            .map(|(i, &t)| OperatingPoint {
                supply_hz: self
                    .supply_hz_per_log
                    .get(i)
                    .copied()
                    .unwrap_or(self.supply_hz),
                load_torque_nm: t,
                unbalance: self
                    .unbalance_per_log
                    .get(i)
                    .copied()
                    .unwrap_or(self.fit.common_unbalance),
                gain: self
                    .fit
                    .logs
                    .get(i)
                    .map(|l| l.gains.map(|g| g * self.fit.current_scale))
                    .unwrap_or(self.sensor.gain),
            })
            .collect()
    }

    /// What the calibrated twin says a fault adds to this motor's recorded currents: its
    /// currents faulty (the fault on from `on_s` to `off_s`) less healthy, `n` samples at the
    /// mean operating point (sensor gains and scale included), turned onto a recording whose
    /// phase a's fundamental has phase `phase_rad` at its first sample. Added to a healthy
    /// recording of the motor, it puts the twin's fault on the real interference (the
    /// turning is exact for the fundamental, which carries the fault's current).
    pub fn fault_added_currents(
        &self,
        fault: motordiag_twin::Fault,
        (on_s, off_s): (f64, f64),
        n: usize,
        phase_rad: f64,
    ) -> Result<[Vec<f64>; 3], CalibrateError> {
        let fs = self.sample_rate_hz;
        let mut cfg = self.sim_config(n as f64 / fs, 0);
        cfg.supply.harmonics.clear();
        let healthy = motordiag_twin::simulate(&cfg).map_err(CalibrateError::Twin)?;
        cfg.fault = motordiag_twin::Fault {
            onset_s: Some(on_s.max(0.0)),
            ..fault
        };
        let faulty = motordiag_twin::simulate(&cfg).map_err(CalibrateError::Twin)?;
        let m = healthy.ia.len().min(n);
        let window = m
            .min((fs / self.supply_hz.max(1e-9) * 20.0) as usize)
            .max(4);
        let twin_phase = motordiag_features::fit_tone(&healthy.ia[..window], fs, self.supply_hz)
            .map_err(|source| CalibrateError::Features { log: 0, source })?
            .phase_rad;
        let end = ((off_s * fs).round().max(0.0) as usize).min(m);
        let phi = phase_rad - twin_phase;
        // x turned by φ at f: x cos φ − x_q sin φ, x_q the quadrature from the previous sample
        // (exact for a sinusoid at f).
        let wh = std::f64::consts::TAU * self.supply_hz / fs;
        let pairs = [
            (&faulty.ia, &healthy.ia),
            (&faulty.ib, &healthy.ib),
            (&faulty.ic, &healthy.ic),
        ];
        Ok(pairs.map(|(f, h)| {
            let d: Vec<f64> = (0..n)
                .map(|i| if i < end { f[i] - h[i] } else { 0.0 })
                .collect();
            (0..n)
                .map(|i| {
                    let prev = if i == 0 { d[0] } else { d[i - 1] };
                    let quad = (prev - wh.cos() * d[i]) / wh.sin();
                    phi.cos() * d[i] - phi.sin() * quad
                })
                .collect()
        }))
    }

    /// Parses a profile (TOML) and checks it ([`MotorProfile::check`]).
    pub fn from_toml_str(text: &str) -> Result<Self, CalibrateError> {
        let p: MotorProfile = toml::from_str(text).map_err(CalibrateError::Parse)?;
        p.check()?;
        Ok(p)
    }

    /// Checks what a hand edit could break: the twin's own parameters (motor, sensors,
    /// supply harmonics below Nyquist) through the twin's checks, the per-log lists of one
    /// length, every number finite and in its range, the recorded interference's shape.
    /// One error naming the field.
    pub fn check(&self) -> Result<(), CalibrateError> {
        self.check_logs()?;
        self.check_fit()?;
        self.interference.check(self.sample_rate_hz)?;
        self.check_twin()
    }

    /// [`Self::check`]'s first part: the sample rate, the supply, the per-log lists of one
    /// length and their values.
    fn check_logs(&self) -> Result<(), CalibrateError> {
        // The rates motordiag analyses: train --motor's runs and windows are sized by it.
        if !motordiag_diagnose::ANALYSIS_RATE_HZ.contains(&self.sample_rate_hz) {
            return Err(bad(
                "sample_rate_hz",
                format!(
                    "must be 100 Hz to 1 MHz, the rates motordiag analyses (found {} Hz)",
                    motordiag_diagnose::readable(self.sample_rate_hz)
                ),
            ));
        }
        positive("supply_hz", self.supply_hz)?;
        let n = self.load_torque_nm.len();
        if n == 0 {
            return Err(bad("load_torque_nm", "holds no log's load".into()));
        }
        for (field, len) in [
            ("supply_hz_per_log", self.supply_hz_per_log.len()),
            ("unbalance_per_log", self.unbalance_per_log.len()),
            ("fit.logs", self.fit.logs.len()),
        ] {
            if len != n && len != 0 {
                return Err(bad(
                    field,
                    format!("holds {len} entries for the {n} logs of load_torque_nm"),
                ));
            }
        }
        for (i, &t) in self.load_torque_nm.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                return Err(bad(
                    &format!("load_torque_nm[{i}]"),
                    format!("must be finite and at least 0 (found {t})"),
                ));
            }
        }
        for (i, &f) in self.supply_hz_per_log.iter().enumerate() {
            positive(&format!("supply_hz_per_log[{i}]"), f)?;
            if 2.0 * f >= self.sample_rate_hz {
                return Err(bad(
                    &format!("supply_hz_per_log[{i}]"),
                    format!("{f} Hz is not below Nyquist at {} Hz", self.sample_rate_hz),
                ));
            }
        }
        Ok(())
    }

    /// [`Self::check`]'s second part: the fit's unbalances, gains, scale and spreads, the
    /// gates and the threshold.
    fn check_fit(&self) -> Result<(), CalibrateError> {
        let unbalance = |field: &str, u: [f64; 2]| {
            if u[0].is_finite() && (0.0..0.5).contains(&u[0]) && u[1].is_finite() {
                Ok(())
            } else {
                Err(bad(
                    field,
                    format!("needs a fraction in [0, 0.5) and a finite angle (found {u:?})"),
                ))
            }
        };
        for (i, &u) in self.unbalance_per_log.iter().enumerate() {
            unbalance(&format!("unbalance_per_log[{i}]"), u)?;
        }
        unbalance("fit.common_unbalance", self.fit.common_unbalance)?;
        for (i, l) in self.fit.logs.iter().enumerate() {
            for (k, &g) in l.gains.iter().enumerate() {
                positive(&format!("fit.logs[{i}].gains[{k}]"), g)?;
            }
        }
        for (k, &g) in self.sensor.gain.iter().enumerate() {
            positive(&format!("sensor.gain[{k}]"), g)?;
        }
        if !self.fit.logs.is_empty() {
            positive("fit.current_scale", self.fit.current_scale)?;
        }
        for (field, v) in [
            ("fit.unbalance_spread", self.fit.unbalance_spread),
            (
                "fit.negative_sequence_spread",
                self.fit.negative_sequence_spread,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(
                    field,
                    format!("must be finite and at least 0 (found {v})"),
                ));
            }
        }
        if let Some(r) = self.max_residual_rel {
            positive("max_residual_rel", r)?;
        }
        if let Some(r) = self.max_zero_sequence_rel {
            positive("max_zero_sequence_rel", r)?;
        }
        if let Some(p) = self.fault_probability {
            if !(p > 0.0 && p < 1.0) {
                return Err(bad(
                    "fault_probability",
                    format!("must lie in (0, 1) (found {p})"),
                ));
            }
        }
        Ok(())
    }

    /// [`Self::check`]'s last part: the motor and the harmonics alone, then the twin's own
    /// checks at each log's point.
    fn check_twin(&self) -> Result<(), CalibrateError> {
        // The motor and the harmonics alone first, so that the error names their field rather
        // than what a wrong value makes of the twin at a log's point.
        self.motor
            .check()
            .map_err(|e| bad("motor", format!("is refused by the twin: {e}")))?;
        for (k, h) in self.harmonics.iter().enumerate() {
            if !(h.fraction.is_finite() && (0.0..=1.0).contains(&h.fraction)) {
                return Err(bad(
                    &format!("harmonics[{k}].fraction"),
                    format!(
                        "must lie in [0, 1], a fraction of the fundamental (found {})",
                        h.fraction
                    ),
                ));
            }
        }
        // The twin's own checks: motor, sensors, supply and its harmonics, at each log's point.
        for (k, point) in self.operating_points().iter().enumerate() {
            let mut cfg = self.sim_config(1.0, 0);
            cfg.supply.frequency_hz = point.supply_hz;
            cfg.sensor.gain = point.gain;
            cfg.supply.negative_sequence_fraction = point.unbalance[0];
            cfg.supply.negative_sequence_angle_rad = point.unbalance[1];
            motordiag_twin::Simulation::new(&cfg).map_err(|e| {
                bad(
                    &format!("(the twin of log {k})"),
                    format!("is refused by the twin: {e}"),
                )
            })?;
        }
        Ok(())
    }

    /// The profile as TOML.
    pub fn to_toml_string(&self) -> Result<String, CalibrateError> {
        toml::to_string(self).map_err(CalibrateError::Write)
    }
}

/// A profile's field refused, and why ([`CalibrateError::BadProfile`]).
fn bad(field: &str, reason: String) -> CalibrateError {
    CalibrateError::BadProfile {
        field: field.to_string(),
        reason,
    }
}

/// Refuses a field that is not finite and above 0.
fn positive(field: &str, v: f64) -> Result<(), CalibrateError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("must be finite and above 0 (found {v})"),
        ))
    }
}

impl Interference {
    /// The recorded interference's shape, at the profile's `sample_rate_hz` (part of
    /// [`MotorProfile::check`]).
    fn check(&self, sample_rate_hz: f64) -> Result<(), CalibrateError> {
        let i = self;
        if !i.logs.is_empty() {
            positive("interference.lsb", i.lsb)?;
            if i.sample_rate_hz != sample_rate_hz {
                return Err(bad(
                    "interference.sample_rate_hz",
                    format!(
                        "is {} Hz, the profile's logs {} Hz",
                        i.sample_rate_hz, sample_rate_hz
                    ),
                ));
            }
            for (k, l) in i.logs.iter().enumerate() {
                let field = |f: &str| format!("interference.logs[{k}].{f}");
                if l.ia.len() != l.ib.len() || l.ia.len() != l.ic.len() {
                    return Err(bad(
                        &field("ia/ib/ic"),
                        format!(
                            "have {}, {} and {} samples: one length for the three phases",
                            l.ia.len(),
                            l.ib.len(),
                            l.ic.len()
                        ),
                    ));
                }
                if l.window_len == 0 && !l.ia.is_empty() {
                    return Err(bad(&field("window_len"), "must be at least 1".into()));
                }
                if l.fundamental.len() < l.ia.len().div_ceil(l.window_len.max(1)) {
                    return Err(bad(
                        &field("fundamental"),
                        format!(
                            "holds {} windows for {} samples of {} per window",
                            l.fundamental.len(),
                            l.ia.len(),
                            l.window_len
                        ),
                    ));
                }
                for (w, [f, phi]) in l.fundamental.iter().enumerate() {
                    if !(f.is_finite() && *f > 0.0 && phi.is_finite()) {
                        return Err(bad(
                            &field(&format!("fundamental[{w}]")),
                            format!(
                                "needs a frequency above 0 and a finite phase (found [{f}, {phi}])"
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
