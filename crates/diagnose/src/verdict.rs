//! Verdicts: per window, and over a log (or the last N windows) by a rule that a fault switched
//! in partway through a recording still flags.

use std::fmt;

use motordiag_features::{mean_se, MeanSe};
use serde::{Deserialize, Serialize};

use crate::channels::ChannelIssue;
use crate::label::{ClassLabel, Phase};
use crate::model::DiagnosisModel;

/// Why a window (or a log) gets no verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum CannotTell {
    /// The estimated supply frequency lies outside the range the model was trained on.
    OutsideSupplyRange {
        /// This window's estimate (Hz).
        supply_hz: f64,
        /// The training range (Hz).
        trained_min_hz: f64,
        /// The training range (Hz).
        trained_max_hz: f64,
    },
    /// The log's sample rate lies outside the rates of the model's training logs: the
    /// features (noise bandwidth, aliasing, AMI lags) are not those it learned. Decided once
    /// for the whole log, every window says it.
    OutsideSampleRate {
        /// The log's sample rate (Hz).
        sample_rate_hz: f64,
        /// The training logs' rates (Hz).
        trained_min_hz: f64,
        /// The training logs' rates (Hz).
        trained_max_hz: f64,
    },
    /// The estimate sits at an edge of the searched frequency range: the true supply may lie
    /// beyond it.
    SupplyAtSearchEdge {
        /// This window's estimate (Hz).
        supply_hz: f64,
        /// The searched range (Hz).
        search_min_hz: f64,
        /// The searched range (Hz).
        search_max_hz: f64,
    },
    /// What is left after the fitted fundamental and its harmonics is too large for the
    /// features to mean what they mean on a motor's currents.
    Distorted {
        /// The largest per-phase residual RMS·√2 relative to that phase's fundamental.
        residual_rel: f64,
        /// The accepted limit.
        limit: f64,
    },
    /// What is left after the fitted fundamental and its harmonics is well beyond what this
    /// motor's healthy logs showed (a model calibrated for one motor): something else is in
    /// the currents than the model has seen.
    UnlikeHealthy {
        /// The largest per-phase residual RMS·√2 relative to that phase's fundamental.
        residual_rel: f64,
        /// The model's limit (its healthy logs' largest, with a margin).
        limit: f64,
    },
    /// A sample of the window is NaN or infinite.
    NonFinite {
        /// The phase (`ia`, `ib`, `ic`).
        signal: String,
        /// Index of the sample in the log.
        sample: usize,
    },
    /// The record has a gap; the window before it was incomplete.
    Gap {
        /// Samples the window held.
        samples: usize,
        /// Samples a window needs.
        needed: usize,
    },
    /// The window's features could not be computed (for example a de-energised motor).
    Unreadable {
        /// What the feature extraction found.
        cause: String,
    },
    /// The channels break a law of the three-wire motor (a reversed, dead or swapped sensor,
    /// currents with no noise, voltages that do not belong to the currents): the wiring or
    /// the sensors, not the winding ([`crate::channels`]).
    Wiring {
        /// What the channels show.
        issue: ChannelIssue,
    },
    /// The currents carry no noise: a synthetic signal, whose noise-scaled features (the
    /// z-scores) divide by almost zero.
    Noiseless {
        /// The largest per-phase residual standard deviation relative to its fundamental
        /// ([`crate::channels::noise_rel`]).
        noise_rel: f64,
        /// The smallest accepted ([`crate::channels::MIN_NOISE_REL`]).
        floor: f64,
    },
    /// The log is shorter than one analysis window.
    TooShort {
        /// The log's duration (s).
        duration_s: f64,
        /// The window's duration (s).
        window_s: f64,
    },
}

/// What to do when a log lies outside what a model knows (its supply, its sample rate).
const CALIBRATE_HINT: &str = "calibrate a model for this motor: `motordiag calibrate HEALTHY.mcap... --motor motor.toml -o my-motor.toml && motordiag train --motor my-motor.toml -o model.json`";

impl fmt::Display for CannotTell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CannotTell::OutsideSupplyRange {
                supply_hz,
                trained_min_hz,
                trained_max_hz,
            } => write!(
                f,
                "outside the model's range (trained {trained_min_hz:.1}-{trained_max_hz:.1} Hz, this window {supply_hz:.2} Hz); {CALIBRATE_HINT}"
            ),
            CannotTell::OutsideSampleRate {
                sample_rate_hz,
                trained_min_hz,
                trained_max_hz,
            } => write!(
                f,
                "the log is sampled at {} Hz, outside the model's training rates ({}); {CALIBRATE_HINT}",
                motordiag_features::trim_float(*sample_rate_hz),
                if trained_min_hz == trained_max_hz {
                    format!("{} Hz", motordiag_features::trim_float(*trained_min_hz))
                } else {
                    format!(
                        "{}-{} Hz",
                        motordiag_features::trim_float(*trained_min_hz),
                        motordiag_features::trim_float(*trained_max_hz)
                    )
                }
            ),
            CannotTell::SupplyAtSearchEdge {
                supply_hz,
                search_min_hz,
                search_max_hz,
            } => write!(
                f,
                "the supply estimate {supply_hz:.3} Hz sits at an edge of the searched range {search_min_hz}-{search_max_hz} Hz; the supply may lie outside it"
            ),
            CannotTell::Distorted {
                residual_rel,
                limit,
            } => write!(
                f,
                "currents too noisy or distorted: {:.0} % of the fundamental left after the fundamental and its harmonics (limit {:.0} %)",
                residual_rel * 100.0,
                limit * 100.0
            ),
            CannotTell::UnlikeHealthy {
                residual_rel,
                limit,
            } => write!(
                f,
                "unlike this motor's healthy logs: {:.0} % of the fundamental left after the fundamental and its harmonics, beyond the {:.0} % its healthy logs allow (interference, a loose sensor or another machine on the channel?)",
                residual_rel * 100.0,
                limit * 100.0
            ),
            CannotTell::NonFinite { signal, sample } => {
                write!(f, "sample {sample} of {signal} is not a finite number")
            }
            CannotTell::Gap { samples, needed } => write!(
                f,
                "the record has a gap; the window before it holds {samples} of the {needed} samples it needs"
            ),
            CannotTell::Unreadable { cause } => write!(f, "no features: {cause}"),
            CannotTell::Wiring { issue } => write!(f, "check the wiring: {issue}"),
            CannotTell::Noiseless { noise_rel, floor } => write!(
                f,
                "the currents carry no sensor noise ({} of the fundamental left after the fit, below the {floor:.0e} any sensor leaves): the features scaled by the noise divide by almost zero; a synthetic signal? add sensor noise (`simulate --noise-pct`)",
                if *noise_rel > 0.0 { format!("{noise_rel:.1e}") } else { "nothing".to_string() }
            ),
            CannotTell::TooShort {
                duration_s,
                window_s,
            } => write!(
                f,
                "the log is {duration_s:.2} s long, shorter than one {window_s:.2} s analysis window"
            ),
        }
    }
}

/// A verdict: healthy, a fault with its class, or cannot tell with its reason.
///
/// In JSON the kind is the `verdict` field (`"healthy"`, `"fault"`, `"cannot_tell"`) beside
/// the variant's fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// No stator inter-turn fault seen.
    Healthy {
        /// The healthy class's name.
        class: String,
        /// Probability of the healthy class (window), or its mean over the healthy windows
        /// (log).
        probability: f64,
    },
    /// A stator inter-turn fault.
    Fault {
        /// The fault class's name (`mu5`, `b:mu20`): the training fault that looks alike.
        class: String,
        /// The faulted phase, where the class names it.
        phase: Option<Phase>,
        /// The class's severity in % of one phase's turns, where it states one.
        severity_pct: Option<f64>,
        /// Probability of the class (window), or its mean over the windows of that class
        /// (log); for a model of one motor ([`crate::MotorDecision`]) the fault
        /// probability, all fault classes together, which its threshold is on.
        probability: f64,
    },
    /// No verdict.
    CannotTell {
        /// Why, typed.
        reason: CannotTell,
        /// Why, in words.
        message: String,
    },
}

impl Verdict {
    /// The verdict for `reason`.
    pub fn cannot_tell(reason: CannotTell) -> Self {
        Verdict::CannotTell {
            message: reason.to_string(),
            reason,
        }
    }

    /// The verdict of class `class` of `model` with probability `probability` (`None`: the
    /// model has no such class).
    pub(crate) fn of_class(model: &DiagnosisModel, class: usize, probability: f64) -> Option<Self> {
        let name = model.class_names().get(class)?.clone();
        Some(match model.classes().get(class)? {
            ClassLabel::Healthy => Verdict::Healthy {
                class: name,
                probability,
            },
            ClassLabel::Fault {
                phase,
                severity_pct,
            } => Verdict::Fault {
                class: name,
                phase: *phase,
                severity_pct: *severity_pct,
                probability,
            },
        })
    }

    /// The class name, when there is a verdict.
    pub fn class(&self) -> Option<&str> {
        match self {
            Verdict::Healthy { class, .. } | Verdict::Fault { class, .. } => Some(class),
            Verdict::CannotTell { .. } => None,
        }
    }

    /// Whether this is a fault verdict (`None`: cannot tell).
    pub fn is_fault(&self) -> Option<bool> {
        match self {
            Verdict::Healthy { .. } => Some(false),
            Verdict::Fault { .. } => Some(true),
            Verdict::CannotTell { .. } => None,
        }
    }

    /// The probability of the verdict's class (0 when cannot tell).
    pub fn probability(&self) -> f64 {
        match self {
            Verdict::Healthy { probability, .. } | Verdict::Fault { probability, .. } => {
                *probability
            }
            Verdict::CannotTell { .. } => 0.0,
        }
    }

    /// The reason, when cannot tell.
    pub fn reason(&self) -> Option<&CannotTell> {
        match self {
            Verdict::CannotTell { reason, .. } => Some(reason),
            _ => None,
        }
    }
}

/// The verdict of one analysis window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowVerdict {
    /// Window start (s from the first sample, gaps included).
    pub start_s: f64,
    /// Window length (s).
    pub duration_s: f64,
    /// Estimated supply frequency (Hz), when the window could be read.
    pub supply_hz: Option<f64>,
    /// Relative 2f ripple of the Park modulus (amplitude / mean), the severity the currents
    /// identify (μ and r_f are not separately identifiable), when the window could be read.
    pub ripple_2f_rel: Option<f64>,
    /// The verdict.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// The classifier's probability of every class, in the model's class order (empty when
    /// there is no verdict).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probabilities: Vec<f64>,
}

/// The verdict over a log, or over the last windows of a stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogVerdict {
    /// The verdict.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// Windows considered.
    pub windows: usize,
    /// Windows with a verdict (healthy or fault).
    pub decided: usize,
    /// Windows with a fault verdict.
    pub fault_windows: usize,
    /// `fault_windows / decided` (0 when nothing was decided).
    pub fault_share: f64,
    /// Windows of the verdict's class / windows with a verdict (for a fault verdict: those
    /// from the onset on).
    pub agreement: f64,
    /// When the log is flagged: the start of the first sustained run of fault windows (s), or,
    /// flagged by a majority of fault windows without such a run, the first fault window's.
    pub onset_s: Option<f64>,
    /// When the flagging run of fault windows ends before the last window with a verdict
    /// (the fault went away again, or was switched off): its end (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// Mean estimated supply frequency over the readable windows (Hz).
    pub supply_hz: Option<f64>,
    /// Mean relative 2f ripple of the Park modulus over the readable windows, with its
    /// standard error.
    pub ripple_2f_rel: Option<MeanSe>,
    /// One sentence for a maintenance engineer.
    pub sentence: String,
    /// The windows' verdicts.
    pub per_window: Vec<WindowVerdict>,
}

/// How window verdicts become a log verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AggregateRule {
    /// A run of this many consecutive fault windows (windows without a verdict skipped)
    /// flags the log; with fewer decided windows than this, all of them must be faults.
    /// Unused when [`Self::min_fault_s`] is set.
    pub min_fault_run: usize,
    /// Instead of a count: a run of consecutive fault windows flags the log when the fault
    /// time it stands for, its windows times the hop between them, reaches this many seconds
    /// (windows overlap by more than half when the hop is short; a window reads fault when
    /// most of it is, so the estimate is the run's window count times the hop). A model
    /// trained for one motor sets it ([`crate::MotorDecision`]).
    pub min_fault_s: Option<f64>,
}

/// A flagging run of fault windows, indices into the decided windows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    first: usize,
    /// Last window of the run when [`AggregateRule::min_fault_s`] found it (a timed run);
    /// `None` for the count rule and the majority.
    last: Option<usize>,
}

impl AggregateRule {
    /// The window that flags a log, given whether each decided window (in time order) says
    /// fault: the first window of the first run of [`Self::min_fault_run`] fault windows (all
    /// of them when fewer are decided), else, when fault windows are the majority, the first
    /// fault window; `None`: not flagged.
    pub fn onset(&self, faults: &[bool]) -> Option<usize> {
        if faults.is_empty() {
            return None;
        }
        let need = self.min_fault_run.max(1).min(faults.len());
        let mut run = 0;
        for (i, &f) in faults.iter().enumerate() {
            run = if f { run + 1 } else { 0 };
            if run >= need {
                return Some(i + 1 - run);
            }
        }
        let n_fault = faults.iter().filter(|&&f| f).count();
        if 2 * n_fault > faults.len() {
            faults.iter().position(|&f| f)
        } else {
            None
        }
    }
}

impl Default for AggregateRule {
    fn default() -> Self {
        AggregateRule {
            min_fault_run: 3,
            min_fault_s: None,
        }
    }
}

impl AggregateRule {
    /// The flagging run among decided windows `(start_s, is_fault)` in time order, `hop_s`
    /// apart: with [`Self::min_fault_s`], the first run of consecutive fault windows whose
    /// count times `hop_s` reaches it (or, with fewer windows than that in the log, all of
    /// them); else [`Self::onset`]. Either way a majority of fault windows flags too.
    fn flagging_run(&self, faults: &[bool], hop_s: f64) -> Option<Run> {
        let Some(need_s) = self.min_fault_s else {
            return self.onset(faults).map(|first| Run { first, last: None });
        };
        if faults.is_empty() {
            return None;
        }
        let hop = if hop_s > 0.0 { hop_s } else { 1.0 };
        // Windows a run needs; never more than the log holds.
        let need = ((need_s / hop) - 1e-9).ceil().max(1.0) as usize;
        let need = need.min(faults.len());
        let mut i = 0;
        while i < faults.len() {
            if !faults[i] {
                i += 1;
                continue;
            }
            let mut j = i;
            while j + 1 < faults.len() && faults[j + 1] {
                j += 1;
            }
            if j + 1 - i >= need {
                return Some(Run {
                    first: i,
                    last: Some(j),
                });
            }
            i = j + 1;
        }
        let n_fault = faults.iter().filter(|&&f| f).count();
        (2 * n_fault > faults.len())
            .then(|| faults.iter().position(|&f| f))
            .flatten()
            .map(|first| Run { first, last: None })
    }
}

/// The verdict over `windows` of a log `duration_s` long (windows of `window_s`).
///
/// The log is flagged faulty when a sustained run of fault windows appears
/// ([`AggregateRule::min_fault_run`]) or when fault windows are the majority of the decided
/// ones; its onset is the start of the first such run, its class the most frequent fault
/// class from the onset on. Otherwise it is healthy when any window was decided, and cannot
/// tell (with the most frequent reason) when none was.
///
/// Windows are `hop_s` apart (overlapping when `hop_s < window_s`). With
/// [`AggregateRule::min_fault_s`] the onset and end are those of the fault the run stands
/// for: three quarters into the run's first window, a quarter into its last (a window reads
/// fault once part of it is faulty, `docs/design.md` §10.7).
pub(crate) fn aggregate_with_hop(
    model: &DiagnosisModel,
    windows: Vec<WindowVerdict>,
    duration_s: f64,
    window_s: f64,
    hop_s: f64,
    rule: &AggregateRule,
) -> LogVerdict {
    let n = windows.len();
    let readable: Vec<&WindowVerdict> = windows.iter().filter(|w| w.supply_hz.is_some()).collect();
    let supply_hz = (!readable.is_empty())
        .then(|| readable.iter().filter_map(|w| w.supply_hz).sum::<f64>() / readable.len() as f64);
    let ripples: Vec<f64> = windows.iter().filter_map(|w| w.ripple_2f_rel).collect();
    let ripple = (!ripples.is_empty()).then(|| mean_se(&ripples));
    let decided: Vec<&WindowVerdict> = windows
        .iter()
        .filter(|w| w.verdict.class().is_some())
        .collect();
    let fault_windows = decided
        .iter()
        .filter(|w| w.verdict.is_fault() == Some(true))
        .count();
    let fault_share = if decided.is_empty() {
        0.0
    } else {
        fault_windows as f64 / decided.len() as f64
    };
    let base = |verdict: Verdict,
                agreement: f64,
                onset_s: Option<f64>,
                end_s: Option<f64>,
                sentence: String| LogVerdict {
        verdict,
        windows: n,
        decided: decided.len(),
        fault_windows,
        fault_share,
        agreement,
        onset_s,
        end_s,
        supply_hz,
        ripple_2f_rel: ripple,
        sentence,
        per_window: Vec::new(),
    };
    let mut out = if decided.is_empty() {
        let reason = match most_frequent_reason(&windows) {
            Some(r) => r,
            None => CannotTell::TooShort {
                duration_s,
                window_s,
            },
        };
        let sentence = format!("Cannot tell: {reason}.");
        base(Verdict::cannot_tell(reason), 0.0, None, None, sentence)
    } else {
        let faults: Vec<bool> = decided
            .iter()
            .map(|w| w.verdict.is_fault() == Some(true))
            .collect();
        match rule.flagging_run(&faults, hop_s) {
            Some(run) => {
                let first = run.first;
                let timed = run.last.is_some();
                // A timed run's class and agreement are those of the run itself (the fault
                // may have gone away after it).
                let from = match run.last {
                    Some(last) if timed => &decided[first..=last],
                    _ => &decided[first..],
                };
                let class = run_class(model, from);
                let voters: Vec<&&WindowVerdict> = from
                    .iter()
                    .filter(|w| class_of(model, w) == Some(class))
                    .collect();
                let probability = mean(voters.iter().map(|w| w.verdict.probability()));
                let verdict = of_class(model, class, probability);
                let agreement = voters.len() as f64 / from.len() as f64;
                // A window reads fault once a share θ of it is faulty: a few per cent of a
                // large short, about half of a small one. With θ taken as 1/4 the onset is
                // three quarters into the run's first window and the end a quarter into its
                // last (a quarter window off at θ = 1/2 or θ → 0).
                // A run from the log's first decided window: the fault was there from the
                // start.
                let onset_s = if timed && first > 0 {
                    from[0].start_s + 0.75 * from[0].duration_s
                } else {
                    from[0].start_s
                };
                // The fault went away when healthy windows follow the run.
                let end_s = match run.last {
                    Some(last) if timed && last + 1 < decided.len() => Some(
                        (decided[last].start_s + hop_s)
                            .min(decided[last].start_s + decided[last].duration_s),
                    ),
                    _ => None,
                };
                let sentence = fault_sentence(
                    &verdict,
                    voters.len(),
                    from.len(),
                    (onset_s, end_s),
                    supply_hz,
                    ripple,
                );
                base(verdict, agreement, Some(onset_s), end_s, sentence)
            }
            None => {
                let h = model.healthy_class();
                let voters: Vec<&&WindowVerdict> = decided
                    .iter()
                    .filter(|w| class_of(model, w) == Some(h))
                    .collect();
                let probability = mean(voters.iter().map(|w| w.verdict.probability()));
                let verdict = of_class(model, h, probability);
                let agreement = voters.len() as f64 / decided.len() as f64;
                let sentence = format!(
                    "Healthy: no stator inter-turn fault seen in {} of {} windows ({}probability {probability:.2}{}).",
                    voters.len(),
                    decided.len(),
                    supply_hz.map(|f| format!("supply {f:.2} Hz, ")).unwrap_or_default(),
                    ripple_text(ripple)
                );
                base(verdict, agreement, None, None, sentence)
            }
        }
    };
    out.per_window = windows;
    out
}

/// The model's index of a window's class (`None`: no verdict). Class names are unique in a
/// model ([`DiagnosisModel`] checks it on loading), so the name gives the index.
fn class_of(model: &DiagnosisModel, w: &WindowVerdict) -> Option<usize> {
    let class = w.verdict.class()?;
    model.class_names().iter().position(|c| c == class)
}

/// [`Verdict::of_class`] of a class the aggregation found among the model's own: the most
/// frequent class of the windows, or the healthy class, always one of the model's.
fn of_class(model: &DiagnosisModel, class: usize, probability: f64) -> Verdict {
    Verdict::of_class(model, class, probability).unwrap_or_else(|| {
        Verdict::cannot_tell(CannotTell::Unreadable {
            cause: format!("no class {class} in the model"),
        })
    })
}

fn mean(x: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = x.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        s / n as f64
    }
}

/// The fault class of a flagged run of windows. Its phase comes first: the phase whose fault
/// classes hold the most probability summed over the run's fault windows (a window that straddles
/// the fault's switching is unlike any trained window and splits its probability over the
/// classes, while the windows inside the fault name their phase clearly; counting each
/// window's most probable class alone let the straddling ones outvote them,
/// `docs/design.md` §10.7). Its class is then the most frequent window class of that phase.
/// A model whose classes name no phase has one group, and its class is the most frequent.
fn run_class(model: &DiagnosisModel, run: &[&WindowVerdict]) -> usize {
    let classes = model.classes();
    let mut mass: Vec<(Option<Phase>, f64)> = Vec::new();
    for w in run.iter().filter(|w| w.verdict.is_fault() == Some(true)) {
        for (c, p) in w.probabilities.iter().enumerate() {
            let Some(label) = classes.get(c).filter(|l| !l.is_healthy()) else {
                continue;
            };
            match mass.iter_mut().find(|(ph, _)| *ph == label.phase()) {
                Some(entry) => entry.1 += p,
                None => mass.push((label.phase(), *p)),
            }
        }
    }
    // Ties go to the phase seen first (the lower class index), as everywhere else.
    let phase = mass
        .iter()
        .rev()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(ph, _)| *ph);
    let of_phase = run.iter().copied().filter(|w| {
        class_of(model, w)
            .and_then(|c| classes.get(c))
            .is_some_and(|l| phase.is_none_or(|ph| l.phase() == ph))
    });
    most_frequent_class(model, of_phase, true)
        .or_else(|| most_frequent_class(model, run.iter().copied(), true))
        .unwrap_or(model.healthy_class())
}

/// The most frequent class among `windows` (fault classes only when `faults`); ties go to
/// the lower class index.
fn most_frequent_class<'a>(
    model: &DiagnosisModel,
    windows: impl Iterator<Item = &'a WindowVerdict>,
    faults: bool,
) -> Option<usize> {
    let mut votes = vec![0usize; model.class_names().len()];
    for w in windows {
        if let Some(c) = class_of(model, w) {
            if !faults || !model.classes()[c].is_healthy() {
                votes[c] += 1;
            }
        }
    }
    (0..votes.len())
        .filter(|&i| votes[i] > 0)
        .max_by_key(|&i| (votes[i], std::cmp::Reverse(i)))
}

/// The most frequent kind of reason among windows without a verdict (its first window's
/// reason; the kind seen first on ties).
fn most_frequent_reason(windows: &[WindowVerdict]) -> Option<CannotTell> {
    let mut kinds: Vec<(std::mem::Discriminant<CannotTell>, usize, &CannotTell)> = Vec::new();
    for r in windows.iter().filter_map(|w| w.verdict.reason()) {
        let d = std::mem::discriminant(r);
        match kinds.iter_mut().find(|(k, _, _)| *k == d) {
            Some(entry) => entry.1 += 1,
            None => kinds.push((d, 1, r)),
        }
    }
    let mut best: Option<(usize, &CannotTell)> = None;
    for (_, count, r) in kinds {
        if best.is_none_or(|(c, _)| count > c) {
            best = Some((count, r));
        }
    }
    best.map(|(_, r)| r.clone())
}

fn ripple_text(ripple: Option<MeanSe>) -> String {
    match ripple {
        Some(MeanSe { mean, se }) if se.is_finite() => format!(
            ", relative 2f ripple of the Park modulus {:.3} % ± {:.3} %",
            mean * 100.0,
            se * 100.0
        ),
        // One window: no spread to give a standard error from.
        Some(MeanSe { mean, .. }) => format!(
            ", relative 2f ripple of the Park modulus {:.3} %",
            mean * 100.0
        ),
        None => String::new(),
    }
}

fn fault_sentence(
    verdict: &Verdict,
    agree: usize,
    of: usize,
    (onset_s, end_s): (f64, Option<f64>),
    supply_hz: Option<f64>,
    ripple: Option<MeanSe>,
) -> String {
    let (class, phase, severity, probability) = match verdict {
        Verdict::Fault {
            class,
            phase,
            severity_pct,
            probability,
        } => (class.as_str(), *phase, *severity_pct, *probability),
        _ => ("", None, None, 0.0),
    };
    let like = match (severity, phase) {
        (Some(p), Some(ph)) => format!(
            " (like {} % of phase {ph}'s turns shorted through the training fault resistances)",
            motordiag_features::trim_float(p)
        ),
        (Some(p), None) => format!(
            " (like {} % of one phase's turns shorted through the training fault resistances)",
            motordiag_features::trim_float(p)
        ),
        (None, Some(ph)) => format!(" on phase {ph}"),
        (None, None) => String::new(),
    };
    let when = match end_s {
        Some(end) => format!("from {onset_s:.2} s to {end:.2} s"),
        None => format!("from {onset_s:.2} s on"),
    };
    format!(
        "Stator inter-turn fault, class {class}{like}, {when}: {agree} of {of} windows agree ({}probability {probability:.2}{}). Check the stator winding insulation of the motor soon.",
        supply_hz.map(|f| format!("supply {f:.2} Hz, ")).unwrap_or_default(),
        ripple_text(ripple)
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    /// Windows of 1 s, 0.25 s apart, healthy ('.') or fault ('F') of the built-in model's first
    /// fault class, aggregated by the rule of a motor's model (0.75 s of fault).
    fn timed(pattern: &str) -> LogVerdict {
        let model = DiagnosisModel::builtin();
        let h = model.healthy_class();
        let fault = (0..model.class_names().len())
            .find(|&c| c != h)
            .expect("a fault class");
        let windows: Vec<WindowVerdict> = pattern
            .chars()
            .enumerate()
            .map(|(i, c)| {
                let class = if c == 'F' { fault } else { h };
                WindowVerdict {
                    start_s: 0.25 * i as f64,
                    duration_s: 1.0,
                    supply_hz: Some(50.0),
                    ripple_2f_rel: Some(0.01),
                    verdict: Verdict::of_class(&model, class, 0.9).unwrap(),
                    probabilities: Vec::new(),
                }
            })
            .collect();
        let rule = AggregateRule {
            min_fault_s: Some(0.75),
            ..AggregateRule::default()
        };
        let n = windows.len();
        aggregate_with_hop(&model, windows, 0.25 * n as f64 + 0.75, 1.0, 0.25, &rule)
    }

    #[test]
    fn a_motor_models_rule_flags_a_fault_that_comes_and_goes_with_its_onset_and_end() {
        // Two fault windows stand for 0.5 s: not enough.
        assert_eq!(timed("....FF.........").verdict.is_fault(), Some(false));
        // Six windows from the fifth (1.0 s) on, healthy after: onset three quarters into the
        // first (1.75 s), end a quarter into the last (2.25 + 0.25 = 2.5 s).
        let v = timed("....FFFFFF.....");
        assert_eq!(v.verdict.is_fault(), Some(true));
        assert_eq!(v.onset_s, Some(1.75));
        assert_eq!(v.end_s, Some(2.5));
        assert_eq!(
            v.agreement, 1.0,
            "the run's own windows vote, not those after it"
        );
        // A run reaching the log's end has no end.
        let v = timed("..........FFFFF");
        assert_eq!((v.verdict.is_fault(), v.end_s), (Some(true), None));
        // Scattered single fault windows: neither a run nor a majority.
        assert_eq!(timed("F.F.F.F........").verdict.is_fault(), Some(false));
    }

    #[test]
    fn a_flagged_runs_phase_is_the_one_its_windows_give_the_most_probability() {
        // The built-in model with its fault classes renamed to name phases: healthy, a:mu5,
        // b:mu5, c:mu5 (the classifier is unchanged; only the labels matter here).
        let mut v: serde_json::Value = serde_json::from_str(crate::BUILTIN_MODEL_JSON).unwrap();
        v["model"]["class_names"] = serde_json::json!(["healthy", "a:mu5", "b:mu5", "c:mu5"]);
        let model = DiagnosisModel::from_json(&v.to_string(), "phases.json").unwrap();
        // A fault on phase a for part of the log: the windows that straddle its switching are
        // unlike any trained window and spread their probability (b barely first), the
        // windows inside it name a clearly. Seven straddling windows outnumber four clear ones.
        let window = |i: usize, p: [f64; 4]| {
            let class = (1..4).max_by(|&x, &y| p[x].total_cmp(&p[y])).unwrap();
            WindowVerdict {
                start_s: 0.25 * i as f64,
                duration_s: 1.0,
                supply_hz: Some(60.0),
                ripple_2f_rel: Some(0.05),
                verdict: Verdict::of_class(&model, class, 1.0 - p[0]).unwrap(),
                probabilities: p.to_vec(),
            }
        };
        let straddling = [0.06, 0.28, 0.34, 0.32];
        let inside = [0.04, 0.62, 0.18, 0.16];
        let pattern = [
            straddling, straddling, straddling, straddling, inside, inside, inside, inside,
            straddling, straddling, straddling,
        ];
        let windows: Vec<WindowVerdict> = pattern
            .iter()
            .enumerate()
            .map(|(i, p)| window(i, *p))
            .collect();
        // Most frequent window class: b (7 of 11); summed probability: a 4.44, b 3.10,
        // c 2.88.
        let rule = AggregateRule {
            min_fault_s: Some(0.75),
            ..AggregateRule::default()
        };
        let verdict = aggregate_with_hop(&model, windows, 3.5, 1.0, 0.25, &rule);
        match &verdict.verdict {
            Verdict::Fault { phase, class, .. } => {
                assert_eq!(phase.map(|p| p.name()), Some("a"), "{verdict:?}");
                assert_eq!(class, "a:mu5");
            }
            other => panic!("a flagged log, not {other:?}"),
        }
        assert_eq!(
            verdict.agreement,
            4.0 / 11.0,
            "the windows of its class vote"
        );
    }

    #[test]
    fn a_class_the_model_lacks_is_no_verdict_not_a_panic() {
        let model = DiagnosisModel::builtin();
        let n = model.class_names().len();
        assert!(Verdict::of_class(&model, n, 0.9).is_none());
        assert!(Verdict::of_class(&model, usize::MAX, 0.9).is_none());
        let v = Verdict::of_class(&model, model.healthy_class(), 0.9).unwrap();
        assert_eq!(v.is_fault(), Some(false));
    }

    #[test]
    fn verdicts_read_back_from_their_json_as_they_were() {
        let v = timed("....FFFFFF.....");
        let text = serde_json::to_string(&v).unwrap();
        let back: LogVerdict = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
        // Every kind: healthy, fault with its phase and end, cannot tell with its reason.
        let healthy = timed("...............");
        let cannot = aggregate_with_hop(
            &DiagnosisModel::builtin(),
            Vec::new(),
            0.5,
            1.0,
            1.0,
            &AggregateRule::default(),
        );
        assert!(cannot.verdict.reason().is_some());
        for v in [healthy, cannot] {
            let text = serde_json::to_string_pretty(&v).unwrap();
            let back: LogVerdict = serde_json::from_str(&text).unwrap();
            assert_eq!(back, v);
            assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);
        }
        // One window: the ripple's standard error is NaN, `null` in JSON, NaN again.
        let one = timed("F");
        let text = serde_json::to_string(&one).unwrap();
        assert!(text.contains(r#""se":null"#), "{text}");
        let back: LogVerdict = serde_json::from_str(&text).unwrap();
        assert!(back.ripple_2f_rel.unwrap().se.is_nan());
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
    }
}
