//! The streaming diagnosis: samples in, window verdicts out.

use std::collections::VecDeque;

use motordiag_features::{StreamWindow, WindowFeatures, WindowIssue, WindowStream};

use crate::channels::{check_channels, noise_rel, ChannelLimits, MIN_NOISE_REL};
use crate::model::DiagnosisModel;
use crate::verdict::{
    aggregate_with_hop, AggregateRule, CannotTell, LogVerdict, Verdict, WindowVerdict,
};
use crate::DiagnoseError;

/// The default of [`DiagnoserConfig::freq_margin_hz`] (Hz).
const FREQ_MARGIN_HZ: f64 = 2.0;

/// The default of [`DiagnoserConfig::sample_rate_tolerance`].
const SAMPLE_RATE_TOLERANCE: f64 = 0.01;

/// The default of [`DiagnoserConfig::max_residual_rel`] for a model that carries no limit of
/// its own: a real motor's harmonic content passes, broadband noise or an unrelated signal
/// does not.
const MAX_RESIDUAL_REL: f64 = 0.10;

/// The largest per-phase fit residual (RMS·√2 after the fundamental and its harmonics)
/// relative to that phase's fundamental: the measure of the generic gate
/// ([`DiagnoserConfig::max_residual_rel`] on a model without a limit of its own).
fn residual_rel(f: &WindowFeatures) -> f64 {
    f.supply
        .phases
        .iter()
        .map(|p| {
            p.harmonic_residual_rms * std::f64::consts::SQRT_2 / p.amplitude.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

/// The largest per-phase fit residual (RMS·√2 after the fundamental and its harmonics)
/// relative to the larger of that phase's fundamental and the mean fundamental of the three:
/// the measure of a motor's own gate ([`crate::ModelMeta::max_residual_rel`]). A fault moves
/// the phases' amplitudes apart; interference that stays (supply-side lines) is not raised
/// by it in the phase whose current fell, and interference that follows each phase's current
/// (eccentricity and slot lines modulate it) not in the phase whose current rose
/// (`docs/design.md` §10.4).
pub fn window_residual_rel(f: &WindowFeatures) -> f64 {
    let mean = f.supply.phases.iter().map(|p| p.amplitude).sum::<f64>() / 3.0;
    f.supply
        .phases
        .iter()
        .map(|p| {
            p.harmonic_residual_rms * std::f64::consts::SQRT_2
                / p.amplitude.max(mean).max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

/// Settings of a [`Diagnoser`]: every threshold of the diagnosis that a user may want to
/// move, with the defaults `motordiag diagnose` uses. Checked ([`check`](Self::check)) before
/// any diagnoser runs on it, as linfa's `ParamGuard`: [`Diagnoser::with_config`] refuses a
/// config out of range with [`DiagnoseError::BadConfig`].
///
/// ```
/// use motordiag_diagnose::{DiagnoserConfig, DiagnoseError};
///
/// // A stricter service: a window reads fault only when the fault classes together are at
/// // least 90 % probable; 5 consecutive fault windows flag the log.
/// let mut cfg = DiagnoserConfig {
///     fault_probability: Some(0.9),
///     ..DiagnoserConfig::default()
/// };
/// cfg.rule.min_fault_run = 5;
/// assert!(cfg.check().is_ok());
/// cfg.fault_probability = Some(1.5);
/// assert!(matches!(cfg.check(), Err(DiagnoseError::BadConfig { field: "fault_probability", .. })));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagnoserConfig {
    /// How window verdicts become a log verdict (`docs/design.md` §5: 3 consecutive fault
    /// windows, or most windows). A model that carries its own decision (one trained for one
    /// motor, [`crate::MotorDecision`]) sets [`AggregateRule::min_fault_s`] from it.
    pub rule: AggregateRule,
    /// Windows in the rolling verdict ([`Diagnoser::rolling`]).
    pub rolling_windows: usize,
    /// Extract the windows one push completes in parallel on rayon's pool (default: on the
    /// calling thread; an embedder owns its threads).
    pub parallel: bool,
    /// Estimated supply frequencies this far outside the model's training range are still
    /// classified (Hz, ≥ 0; default 2).
    pub freq_margin_hz: f64,
    /// Sample rates this far (relative, in [0, 1)) outside the model's training rates are
    /// still classified (default 0.01): the AMI lags, the noise bandwidth and aliasing change
    /// with the rate.
    pub sample_rate_tolerance: f64,
    /// The largest fit residual (RMS·√2 after the fundamental and its harmonics, worst phase,
    /// relative to the fundamental) a window may show and still be classified, above 0. `None`
    /// (the default): the model's own limit where it has one
    /// ([`crate::ModelMeta::max_residual_rel`]), else 0.10.
    pub max_residual_rel: Option<f64>,
    /// A window reads fault when the fault classes together have at least this probability
    /// (1 − P(healthy)), in (0, 1); the class is then the most probable fault class. `None`
    /// (the default): the model's own threshold where it has one
    /// ([`crate::MotorDecision::fault_probability`]), else the most probable class.
    pub fault_probability: Option<f64>,
}

impl Default for DiagnoserConfig {
    fn default() -> Self {
        DiagnoserConfig {
            rule: AggregateRule::default(),
            rolling_windows: 10,
            parallel: false,
            freq_margin_hz: FREQ_MARGIN_HZ,
            sample_rate_tolerance: SAMPLE_RATE_TOLERANCE,
            max_residual_rel: None,
            fault_probability: None,
        }
    }
}

impl DiagnoserConfig {
    /// Checks every field's range; the first one out of it is the error
    /// ([`DiagnoseError::BadConfig`]).
    pub fn check(&self) -> Result<&Self, DiagnoseError> {
        let bad = |field, value: f64, expected| {
            Err(DiagnoseError::BadConfig {
                field,
                value,
                expected,
            })
        };
        if self.rule.min_fault_run == 0 {
            return bad("rule.min_fault_run", 0.0, "at least 1 window");
        }
        if let Some(s) = self.rule.min_fault_s {
            if !(s.is_finite() && (0.0..=crate::MAX_WINDOW_S).contains(&s)) {
                return bad("rule.min_fault_s", s, "0 to 600 s");
            }
        }
        if !(self.freq_margin_hz.is_finite() && self.freq_margin_hz >= 0.0) {
            return bad(
                "freq_margin_hz",
                self.freq_margin_hz,
                "finite and at least 0 Hz",
            );
        }
        if !(0.0..1.0).contains(&self.sample_rate_tolerance) {
            return bad(
                "sample_rate_tolerance",
                self.sample_rate_tolerance,
                "in [0, 1)",
            );
        }
        if let Some(r) = self.max_residual_rel {
            if !(r.is_finite() && r > 0.0) {
                return bad("max_residual_rel", r, "finite and above 0");
            }
        }
        if let Some(p) = self.fault_probability {
            if !(p > 0.0 && p < 1.0) {
                return bad("fault_probability", p, "in (0, 1)");
            }
        }
        Ok(self)
    }
}

/// Diagnoses a stream of three-phase current samples with a [`DiagnosisModel`]:
/// [`push`](Self::push) chunks of any size and get each window's verdict as the window
/// completes; [`finish`](Self::finish) gives the verdict over everything pushed, and
/// [`rolling`](Self::rolling) the verdict over the last windows, for long-running
/// monitoring.
///
/// The windows and verdicts do not depend on how the samples are chunked. A window that
/// cannot be read (a non-finite sample, a dead motor, a supply outside the model's range)
/// gets a "cannot tell" verdict with its reason, and the stream goes on (every window does, on
/// a log sampled at a rate outside the model's training rates); [`gap`](Self::gap)
/// ends the current window at a gap in the record. In steady state nothing is allocated per
/// sample; the verdicts kept for [`finish`](Self::finish) grow by one per window.
#[derive(Debug, Clone)]
pub struct Diagnoser<'m> {
    model: &'m DiagnosisModel,
    stream: WindowStream,
    cfg: DiagnoserConfig,
    fs: f64,
    /// Why no window of this log gets a verdict, decided at construction (its sample rate).
    outside: Option<CannotTell>,
    /// What the channels are checked against (the model's own limits where it has them).
    limits: ChannelLimits,
    window_s: f64,
    hop_s: f64,
    /// Seconds of record missing before the samples now pushed (the sum of the gaps).
    gap_s: f64,
    samples: u64,
    scratch: Vec<StreamWindow>,
    windows: Vec<WindowVerdict>,
    recent: VecDeque<WindowVerdict>,
}

impl<'m> Diagnoser<'m> {
    /// A diagnoser for samples at `sample_rate_hz`, with the default settings.
    ///
    /// Errors when the rate lies outside [`crate::ANALYSIS_RATE_HZ`]
    /// ([`DiagnoseError::RateOutOfRange`]), or the model's features cannot be computed at
    /// this rate (a window too short for the frequency search or the AMI lags). A rate
    /// outside those of the model's
    /// training logs ([`DiagnoserConfig::sample_rate_tolerance`]) is no error: every window then says
    /// "cannot tell" ([`CannotTell::OutsideSampleRate`]).
    pub fn new(model: &'m DiagnosisModel, sample_rate_hz: f64) -> Result<Self, DiagnoseError> {
        Self::with_config(model, sample_rate_hz, DiagnoserConfig::default())
    }

    /// A diagnoser with explicit settings; errors as [`new`](Self::new), and with
    /// [`DiagnoseError::BadConfig`] when a setting is out of range
    /// ([`DiagnoserConfig::check`]).
    pub fn with_config(
        model: &'m DiagnosisModel,
        sample_rate_hz: f64,
        cfg: DiagnoserConfig,
    ) -> Result<Self, DiagnoseError> {
        cfg.check()?;
        // First: every buffer below is sized by the rate.
        if !crate::ANALYSIS_RATE_HZ.contains(&sample_rate_hz) {
            return Err(DiagnoseError::RateOutOfRange {
                what: None,
                sample_rate_hz,
            });
        }
        let spec = model.features();
        // Every feature changes with the rate: the AMI lags are counted in samples, the
        // ripple and noise statistics with the noise bandwidth, aliasing with the harmonics.
        let outside = model.sample_rate_range_hz().and_then(|(lo, hi)| {
            let tol = cfg.sample_rate_tolerance;
            (sample_rate_hz < lo * (1.0 - tol) || sample_rate_hz > hi * (1.0 + tol)).then_some(
                CannotTell::OutsideSampleRate {
                    sample_rate_hz,
                    trained_min_hz: lo,
                    trained_max_hz: hi,
                },
            )
        });
        let ex = spec.extractor(sample_rate_hz)?;
        if ex.window_len() > crate::model::MAX_WINDOW_SAMPLES {
            return Err(DiagnoseError::WindowTooLong {
                source_name: model.source().to_string(),
                samples: ex.window_len(),
                sample_rate_hz,
                max: crate::model::MAX_WINDOW_SAMPLES,
            });
        }
        let window_s = ex.window_len() as f64 / sample_rate_hz;
        let hop_s = ex.hop() as f64 / sample_rate_hz;
        let mut cfg = cfg;
        if let Some(d) = model.meta().decision {
            cfg.rule.min_fault_s = Some(d.min_fault_s);
        }
        let stream =
            match (&spec.circuit, spec.set.uses_voltages()) {
                (Some(circuit), true) => WindowStream::with_voltages(ex, spec.set, *circuit)
                    .map_err(|source| DiagnoseError::Setup {
                        sample_rate_hz,
                        source,
                    })?,
                _ => WindowStream::new(ex, spec.set),
            }
            .parallel(cfg.parallel);
        Ok(Diagnoser {
            model,
            stream,
            cfg,
            fs: sample_rate_hz,
            outside,
            limits: ChannelLimits::new(
                model.meta().max_zero_sequence_rel,
                model.meta().voltage_range.as_ref(),
            ),
            window_s,
            hop_s,
            gap_s: 0.0,
            samples: 0,
            scratch: Vec::new(),
            windows: Vec::new(),
            recent: VecDeque::with_capacity(cfg.rolling_windows.max(1)),
        })
    }

    /// The model.
    pub fn model(&self) -> &DiagnosisModel {
        self.model
    }

    /// The sample rate (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        self.fs
    }

    /// The analysis window (s).
    pub fn window_s(&self) -> f64 {
        self.window_s
    }

    /// Whether the model needs the phase voltages ([`push_with_voltages`](Self::push_with_voltages)).
    pub fn uses_voltages(&self) -> bool {
        self.stream.uses_voltages()
    }

    /// Samples pushed so far (per phase).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Appends samples of the three phases (equal lengths, any length) and returns the
    /// verdicts of the windows they complete, in order. Errors (and then nothing is
    /// appended) when the lengths differ, when a sample is too large to analyse
    /// ([`DiagnoseError::TooLarge`], [`crate::check_magnitudes`]: the refusal `motordiag
    /// diagnose` gives a file), and when the model uses the voltage features
    /// ([`DiagnoseError::NoVoltages`]; use [`push_with_voltages`](Self::push_with_voltages)).
    pub fn push(
        &mut self,
        ia: &[f64],
        ib: &[f64],
        ic: &[f64],
    ) -> Result<Vec<WindowVerdict>, DiagnoseError> {
        let mut out = Vec::new();
        self.push_into(ia, ib, ic, &mut out)?;
        Ok(out)
    }

    /// [`push`](Self::push) appending to `out`.
    pub fn push_into(
        &mut self,
        ia: &[f64],
        ib: &[f64],
        ic: &[f64],
        out: &mut Vec<WindowVerdict>,
    ) -> Result<(), DiagnoseError> {
        if self.stream.uses_voltages() {
            return Err(DiagnoseError::NoVoltages {
                source_name: self.model.source().to_string(),
            });
        }
        crate::check_magnitudes(self.samples, [ia, ib, ic], None)?;
        self.scratch.clear();
        self.stream
            .push_into([ia, ib, ic], &mut self.scratch)
            .map_err(DiagnoseError::Push)?;
        self.judge_scratch(ia.len(), out)
    }

    /// [`push`](Self::push) with the phase voltages of the same samples. A current-only
    /// model ignores them, but not their magnitudes: voltages too large to analyse are
    /// refused as currents are.
    pub fn push_with_voltages(
        &mut self,
        currents: [&[f64]; 3],
        voltages: [&[f64]; 3],
    ) -> Result<Vec<WindowVerdict>, DiagnoseError> {
        let mut out = Vec::new();
        self.push_into_with_voltages(currents, voltages, &mut out)?;
        Ok(out)
    }

    /// [`push_with_voltages`](Self::push_with_voltages) appending to `out`.
    pub fn push_into_with_voltages(
        &mut self,
        currents: [&[f64]; 3],
        voltages: [&[f64]; 3],
        out: &mut Vec<WindowVerdict>,
    ) -> Result<(), DiagnoseError> {
        crate::check_magnitudes(self.samples, currents, Some(voltages))?;
        self.scratch.clear();
        self.stream
            .push_into_with_voltages(currents, voltages, &mut self.scratch)
            .map_err(DiagnoseError::Push)?;
        self.judge_scratch(currents[0].len(), out)
    }

    fn judge_scratch(
        &mut self,
        pushed: usize,
        out: &mut Vec<WindowVerdict>,
    ) -> Result<(), DiagnoseError> {
        self.samples += pushed as u64;
        let windows = std::mem::take(&mut self.scratch);
        for w in &windows {
            let v = self.judge(w)?;
            self.keep(&v);
            out.push(v);
        }
        self.scratch = windows;
        Ok(())
    }

    /// Says that `missing_s` seconds of record are missing here (a gap or a clock jump): the
    /// incomplete window before it, if any, gets a "cannot tell" verdict (returned), and the
    /// next window starts with the next sample pushed, its time `missing_s` later.
    pub fn gap(&mut self, missing_s: f64) -> Result<Option<WindowVerdict>, DiagnoseError> {
        let w = self.stream.gap();
        let v = match w {
            Some(w) => {
                let v = self.judge(&w)?;
                self.keep(&v);
                Some(v)
            }
            None => None,
        };
        if missing_s.is_finite() && missing_s > 0.0 {
            self.gap_s += missing_s;
        }
        Ok(v)
    }

    /// Drops the window verdicts kept for [`finish`](Self::finish) (those of the rolling
    /// verdict stay), so that a service that runs for months and never finishes keeps its
    /// memory flat; [`finish`](Self::finish) then aggregates the windows since.
    pub fn forget_history(&mut self) {
        self.windows.clear();
    }

    /// The verdict over the last [`DiagnoserConfig::rolling_windows`] windows.
    pub fn rolling(&self) -> LogVerdict {
        let windows: Vec<WindowVerdict> = self.recent.iter().cloned().collect();
        let duration_s = windows.len() as f64 * self.window_s;
        aggregate_with_hop(
            self.model,
            windows,
            duration_s,
            self.window_s,
            self.hop_s,
            &self.cfg.rule,
        )
    }

    /// The verdict over everything pushed (a log shorter than one window: cannot tell).
    pub fn finish(self) -> LogVerdict {
        let duration_s = self.samples as f64 / self.fs + self.gap_s;
        aggregate_with_hop(
            self.model,
            self.windows,
            duration_s,
            self.window_s,
            self.hop_s,
            &self.cfg.rule,
        )
    }

    fn keep(&mut self, v: &WindowVerdict) {
        self.windows.push(v.clone());
        if self.cfg.rolling_windows > 0 {
            if self.recent.len() == self.cfg.rolling_windows {
                self.recent.pop_front();
            }
            self.recent.push_back(v.clone());
        }
    }

    fn judge(&self, w: &StreamWindow) -> Result<WindowVerdict, DiagnoseError> {
        let start_s = w.start_sample as f64 / self.fs + self.gap_s;
        let duration_s = w.len_samples as f64 / self.fs;
        let unread = |reason| WindowVerdict {
            start_s,
            duration_s,
            supply_hz: None,
            ripple_2f_rel: None,
            verdict: Verdict::cannot_tell(reason),
            probabilities: Vec::new(),
        };
        let f = match &w.outcome {
            Ok(f) => f,
            Err(WindowIssue::NonFinite { signal, index, .. }) => {
                return Ok(unread(CannotTell::NonFinite {
                    signal: signal.to_string(),
                    sample: *index,
                }))
            }
            Err(WindowIssue::Gap { len, needed, .. }) => {
                return Ok(unread(CannotTell::Gap {
                    samples: *len,
                    needed: *needed,
                }))
            }
            Err(e) => {
                return Ok(unread(CannotTell::Unreadable {
                    cause: e.to_string(),
                }))
            }
        };
        let supply_hz = f.supply.frequency_hz;
        let ripple = f.ripple_2f_rel();
        let judged = |verdict, probabilities| WindowVerdict {
            start_s,
            duration_s,
            supply_hz: Some(supply_hz),
            ripple_2f_rel: Some(ripple),
            verdict,
            probabilities,
        };
        if let Some(reason) = &self.outside {
            return Ok(judged(Verdict::cannot_tell(reason.clone()), Vec::new()));
        }
        if let Some(reason) = self.gate(f) {
            return Ok(judged(Verdict::cannot_tell(reason), Vec::new()));
        }
        // A feature that is not finite (the voltage features of a window whose voltages gave
        // none) would come out of the classifier as a NaN probability: no verdict.
        let x = self.model.classifier_input(f);
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let names = self.model.features().set.names(f.ami.values.len());
            let name = names.get(i).map_or("?", String::as_str);
            return Ok(judged(
                Verdict::cannot_tell(CannotTell::Unreadable {
                    cause: format!("feature {name} is {}", x[i]),
                }),
                Vec::new(),
            ));
        }
        let p = self
            .model
            .classifier()
            .predict(&x)
            .map_err(DiagnoseError::Classify)?;
        // The threshold on the fault classes together: the config's, else the model's own.
        let threshold =
            self.cfg
                .fault_probability
                .or(self.model.meta().decision.map(|d| d.fault_probability));
        let (class, probability) = match threshold {
            // Fault when the fault classes together pass the threshold, the class then the
            // most probable fault class.
            Some(threshold) if p.probabilities.len() == self.model.class_names().len() => {
                let h = self.model.healthy_class();
                let healthy = p.probabilities[h];
                let top_fault = p
                    .probabilities
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != h)
                    .max_by(|a, b| a.1.total_cmp(b.1));
                // The verdict's probability is the one the threshold is on: that of a fault
                // (all fault classes together), or of healthy.
                match top_fault {
                    Some((c, _)) if 1.0 - healthy >= threshold => (c, 1.0 - healthy),
                    _ => (h, healthy),
                }
            }
            _ => (p.class, p.confidence()),
        };
        let unreadable = |cause| {
            Ok(judged(
                Verdict::cannot_tell(CannotTell::Unreadable { cause }),
                Vec::new(),
            ))
        };
        if !(0.0..=1.0).contains(&probability) {
            return unreadable(format!(
                "the classifier gave a probability of {probability}"
            ));
        }
        let Some(verdict) = Verdict::of_class(self.model, class, probability) else {
            return unreadable(format!(
                "the classifier gave class {class} of a model with {}",
                self.model.class_names().len()
            ));
        };
        let probabilities = if p.probabilities.is_empty() {
            p.scores
        } else {
            p.probabilities
        };
        Ok(judged(verdict, probabilities))
    }

    /// Why the window's features are not to be classified, if they are not.
    fn gate(&self, f: &WindowFeatures) -> Option<CannotTell> {
        // The wiring first: a reversed or swapped channel makes every other reading wrong.
        if let Some(issue) = check_channels(f, &self.limits) {
            return Some(CannotTell::Wiring { issue });
        }
        let noise = noise_rel(f);
        if noise < MIN_NOISE_REL {
            return Some(CannotTell::Noiseless {
                noise_rel: noise,
                floor: MIN_NOISE_REL,
            });
        }
        let supply_hz = f.supply.frequency_hz;
        let search = &self.model.features().config.freq;
        // The search clips its estimate to the range: an estimate on an edge is the edge of
        // the search, not (or not only) the supply.
        let on = |edge: f64| (supply_hz - edge).abs() <= 1e-6 * edge;
        if f.supply.at_range_edge() || on(search.min_hz) || on(search.max_hz) {
            return Some(CannotTell::SupplyAtSearchEdge {
                supply_hz,
                search_min_hz: search.min_hz,
                search_max_hz: search.max_hz,
            });
        }
        let (lo, hi) = self.model.supply_range_hz();
        let margin = self.cfg.freq_margin_hz;
        if supply_hz < lo - margin || supply_hz > hi + margin {
            return Some(CannotTell::OutsideSupplyRange {
                supply_hz,
                trained_min_hz: lo,
                trained_max_hz: hi,
            });
        }
        // The model's own measure where it has a limit of its own (a motor's: against the
        // mean fundamental too), the generic one otherwise; the config's limit first.
        match self.model.meta().max_residual_rel {
            // A motor's own limit: what its healthy logs showed, with a margin.
            Some(own) => {
                let limit = self.cfg.max_residual_rel.unwrap_or(own);
                let residual_rel = window_residual_rel(f);
                if residual_rel > limit {
                    return Some(CannotTell::UnlikeHealthy {
                        residual_rel,
                        limit,
                    });
                }
            }
            None => {
                let limit = self.cfg.max_residual_rel.unwrap_or(MAX_RESIDUAL_REL);
                let residual_rel = residual_rel(f);
                if residual_rel > limit {
                    return Some(CannotTell::Distorted {
                        residual_rel,
                        limit,
                    });
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn a_feature_that_is_not_finite_is_no_verdict_and_never_a_nan_probability() {
        let model = DiagnosisModel::builtin();
        let fs = 10_000.0;
        let diag = Diagnoser::new(&model, fs).unwrap();
        let ex = model.features().extractor(fs).unwrap();
        let n = ex.window_len();
        // A sensor's noise (uniform, 0.3 % RMS, seeded): noiseless currents are no verdict.
        let mut state = 11u64;
        let mut noise = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.03
        };
        let mut phase = |k: f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let t = i as f64 / fs;
                    3.0 * (std::f64::consts::TAU * (40.0 * t - k / 3.0)).sin() + noise()
                })
                .collect()
        };
        let (a, b, c) = (phase(0.0), phase(1.0), phase(2.0));
        let good = ex.window([&a, &b, &c]).unwrap();
        let window = |f: WindowFeatures| StreamWindow {
            start_sample: 0,
            len_samples: n,
            outcome: Ok(f),
        };
        let read = diag.judge(&window(good.clone())).unwrap();
        assert!(read.verdict.class().is_some(), "{read:?}");
        let mut bad = good;
        bad.rms_imbalance = f64::NAN;
        bad.ami.values.iter_mut().for_each(|v| *v = f64::NAN);
        let v = diag.judge(&window(bad)).unwrap();
        match v.verdict.reason() {
            Some(CannotTell::Unreadable { cause }) => {
                assert!(
                    cause.starts_with("feature ") && cause.ends_with("NaN"),
                    "{cause}"
                )
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(v.verdict.probability(), 0.0);
    }
}
