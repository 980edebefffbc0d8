//! Channel checks: what a window's phasors say about the wiring and the sensors before any
//! fault class is read from them (`docs/design.md` §11).
//!
//! A fault class is the nearest of the classes a model was trained on, so a channel mistake
//! that moves the features far from every class still gets one, confidently. Each check
//! here is a law of the three-wire motor that holds whatever the winding's state, so that
//! breaking it names the wiring, not the winding:
//!
//! - the line currents of a motor without a neutral sum to zero (Kirchhoff), so a zero
//!   sequence is the sensors' (a reversed sensor leaves 2/3 of I₊, a dead one 1/3, a gain
//!   off by g leaves g/3);
//! - a motor's currents turn in the supply's sequence: I₋ > I₊ is a swapped pair of channels
//!   (or a motor turning the other way, which the model has not seen labelled so);
//! - a phase's current far below the others' while the currents do not sum to zero, or a
//!   voltage far below the others', is a dead or open channel (a severe winding fault on a
//!   light-loaded motor can leave a phase's current at a third of the others', summing to
//!   zero still);
//! - a sensor leaves noise: a window with none has z-scores that divide by zero
//!   ([`noise_rel`], a reason of its own: [`crate::CannotTell::Noiseless`]);
//! - with voltages: a motor draws current lagging its voltage by 0–90°, and the voltages'
//!   unbalance stays within what the model was trained on.

use std::f64::consts::PI;
use std::fmt;

use motordiag_features::{Phasor, SequencePhasors, WindowFeatures};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::label::Phase;

/// Largest zero sequence |I₀|/|I₊| a model that does not state its own accepts. A gain off
/// by g on one phase leaves about g/3: split-core sensors as the real motor's (gains
/// 1.16 / 0.84 / 1.00) leave 9–11 %, a dead channel 50 %, a reversed one 200 %.
pub const MAX_ZERO_SEQUENCE_REL: f64 = 0.25;

/// A phase whose fundamental is below this fraction of the largest phase's is a dead or open
/// channel whatever the zero sequence says; below [`WEAK_PHASE_AMPLITUDE_REL`] it is one
/// when the currents also do not sum to zero (a severe fault on a light-loaded motor can
/// leave a phase at a third of the others, but its currents still sum to zero).
pub const MIN_PHASE_AMPLITUDE_REL: f64 = 0.1;

/// See [`MIN_PHASE_AMPLITUDE_REL`]; the voltages' only limit (a supply's phases stay within
/// a few per cent of each other).
pub const WEAK_PHASE_AMPLITUDE_REL: f64 = 0.5;

/// Smallest per-phase noise (the residual standard deviation after the fundamental and its
/// harmonics, relative to the fundamental's amplitude) a window may show: a 24-bit converter
/// at full scale leaves about 3·10⁻⁸, analogue sensors far more; below this the signal is
/// synthetic and the noise-scaled features divide by (almost) zero.
pub const MIN_NOISE_REL: f64 = 1e-6;

/// The current's lag behind the voltage (arg V₊ − arg I₊) accepted (degrees): a motoring
/// induction machine's power factor angle, 0–90° at any load, with 10° for the sensors' own
/// phase shifts. Voltage channels in another order move it by ±120°, all reversed by 180°.
pub const PHYSICAL_LAG_DEG: [f64; 2] = [-10.0, 100.0];

/// The largest voltage unbalance |V₋|/|V₊| accepted: beyond what any supply holds (EN 50160
/// allows 2 %, industrial networks 3 %).
pub const MAX_VOLTAGE_UNBALANCE: f64 = 0.05;

/// The negative-sequence current the voltages' unbalance should drive (`|Y₋V₋|/|I₊|`) is a
/// probe's mistake when it is above this and more than [`UNBALANCE_MISMATCH`] times what the
/// currents carry: a real unbalance draws its current.
pub const MIN_EXPECTED_NEGATIVE_REL: f64 = 0.05;

/// See [`MIN_EXPECTED_NEGATIVE_REL`].
pub const UNBALANCE_MISMATCH: f64 = 3.0;

/// The positive-sequence current must stand this many standard errors above zero for the
/// channels to be judged at all (a stopped motor's noise is for the other gates).
pub const MIN_POSITIVE_SNR: f64 = 10.0;

/// Which signals a check is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The phase currents.
    Current,
    /// The phase voltages.
    Voltage,
}

impl Quantity {
    fn name(self) -> &'static str {
        match self {
            Quantity::Current => "current",
            Quantity::Voltage => "voltage",
        }
    }
}

/// What the voltages of a model's training windows looked like against their currents
/// (a model trained with voltages).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VoltageRange {
    /// The largest |V₋|/|V₊| of a training window.
    pub max_unbalance: f64,
    /// The smallest and largest lag of I₊ behind V₊ of a training window (degrees).
    pub lag_deg: [f64; 2],
    /// The smallest and largest |I₊|/|V₊| of a training window (S): the channels' scales
    /// and the loads it was trained on.
    #[serde(default)]
    pub admittance_s: Option<[f64; 2]>,
}

impl VoltageRange {
    /// The range of `windows` (those with voltage features), `None` when none has them.
    pub fn of<'a>(windows: impl IntoIterator<Item = &'a WindowFeatures>) -> Option<Self> {
        let mut out: Option<VoltageRange> = None;
        for w in windows {
            let Some(v) = &w.voltage else { continue };
            let u = unbalance(&v.voltage);
            let lag = lag_deg(&w.phasors, &v.voltage);
            let y = admittance(&w.phasors, &v.voltage);
            if !(u.is_finite() && lag.is_finite() && y.is_finite()) {
                continue;
            }
            let r = out.get_or_insert(VoltageRange {
                max_unbalance: u,
                lag_deg: [lag, lag],
                admittance_s: Some([y, y]),
            });
            r.max_unbalance = r.max_unbalance.max(u);
            r.lag_deg = [r.lag_deg[0].min(lag), r.lag_deg[1].max(lag)];
            r.admittance_s = r.admittance_s.map(|[lo, hi]| [lo.min(y), hi.max(y)]);
        }
        out
    }
}

/// The limits a window's channels are checked against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelLimits {
    /// Largest |I₀|/|I₊|.
    pub max_zero_sequence_rel: f64,
    /// Largest |V₋|/|V₊|.
    pub max_voltage_unbalance: f64,
    /// Accepted lag of I₊ behind V₊ (degrees).
    pub lag_deg: [f64; 2],
    /// Accepted |I₊|/|V₊| (S), where the model recorded its training's.
    pub admittance_s: Option<[f64; 2]>,
}

impl ChannelLimits {
    /// The limits of a model: its own zero sequence where it states one (a calibrated
    /// motor's sensors), the physical lag and unbalance bounds, and |I₊|/|V₊| within a
    /// factor of 3 of its training windows' (a channel's scale, not a load: the load moves
    /// it by less).
    pub fn new(max_zero_sequence_rel: Option<f64>, voltage: Option<&VoltageRange>) -> Self {
        ChannelLimits {
            max_zero_sequence_rel: max_zero_sequence_rel.unwrap_or(MAX_ZERO_SEQUENCE_REL),
            max_voltage_unbalance: MAX_VOLTAGE_UNBALANCE,
            lag_deg: PHYSICAL_LAG_DEG,
            admittance_s: voltage
                .and_then(|r| r.admittance_s)
                .map(|[lo, hi]| [lo / 3.0, hi * 3.0]),
        }
    }
}

/// A channel mistake: the wiring or a sensor, not the winding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ChannelIssue {
    /// One phase's fundamental is far below the others'.
    DeadChannel {
        /// Currents or voltages.
        quantity: Quantity,
        /// The phase.
        phase: Phase,
        /// Its fundamental relative to the largest phase's.
        amplitude_rel: f64,
    },
    /// One phase's sensor reads reversed: with its sign flipped the set is balanced.
    Reversed {
        /// Currents or voltages.
        quantity: Quantity,
        /// The phase.
        phase: Phase,
        /// |zero sequence| / |positive sequence| as recorded.
        zero_rel: f64,
        /// The same with the phase's sign flipped.
        flipped_zero_rel: f64,
    },
    /// The currents do not sum to zero, and no single reversal explains it.
    ZeroSequence {
        /// |I₀|/|I₊|.
        zero_rel: f64,
        /// The accepted limit.
        limit: f64,
    },
    /// The phases turn in negative sequence (I₋ > I₊): two channels are swapped.
    NegativeSequence {
        /// Currents or voltages.
        quantity: Quantity,
        /// |negative| / |positive|.
        negative_rel: f64,
    },
    /// The current's lag behind the voltage is not a motoring induction machine's (or not the
    /// training's).
    VoltageLag {
        /// arg V₊ − arg I₊ (degrees, in (−180, 180]).
        lag_deg: f64,
        /// The accepted range (degrees).
        accepted_deg: [f64; 2],
    },
    /// The voltages are more unbalanced than any supply.
    VoltageUnbalance {
        /// |V₋|/|V₊|.
        unbalance: f64,
        /// The accepted limit.
        limit: f64,
    },
    /// The voltages' unbalance should drive a negative-sequence current the currents do not
    /// carry: a voltage probe's scale or contact, not the supply.
    UnbalanceWithoutCurrent {
        /// |Y₋V₋|/|I₊|: what the voltages' unbalance should drive.
        expected_rel: f64,
        /// |I₋|/|I₊|: what the currents carry.
        measured_rel: f64,
    },
    /// |I₊|/|V₊| is far from the training windows': a channel's scale.
    Scale {
        /// |I₊|/|V₊| (S).
        admittance_s: f64,
        /// The accepted range (S).
        accepted_s: [f64; 2],
    },
}

impl fmt::Display for ChannelIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChannelIssue::DeadChannel {
                quantity,
                phase,
                amplitude_rel,
            } => write!(
                f,
                "phase {phase}'s {} is {:.0} % of the largest phase's: a dead, open, unplugged or mis-scaled channel",
                quantity.name(),
                100.0 * amplitude_rel
            ),
            ChannelIssue::Reversed {
                quantity: Quantity::Current,
                phase,
                zero_rel,
                flipped_zero_rel,
            } => write!(
                f,
                "phase {phase}'s current sensor reads reversed: the three currents sum to {:.0} % of the positive sequence (a motor without a neutral draws none), {:.1} % with phase {phase} negated; turn that sensor (or its leads) round",
                100.0 * zero_rel,
                100.0 * flipped_zero_rel
            ),
            ChannelIssue::Reversed {
                quantity: Quantity::Voltage,
                phase,
                zero_rel,
                flipped_zero_rel,
            } => write!(
                f,
                "phase {phase}'s voltage reads reversed: the three voltages sum to {:.0} % of the positive sequence, {:.1} % with phase {phase} negated; swap that voltage probe's leads",
                100.0 * zero_rel,
                100.0 * flipped_zero_rel
            ),
            ChannelIssue::ZeroSequence { zero_rel, limit } => write!(
                f,
                "the three currents do not sum to zero: their zero sequence is {:.0} % of the positive sequence (limit {:.0} %; a motor without a neutral draws none): a sensor's gain or placement is far off, or a channel holds another signal (a model calibrated for this motor knows its sensors: `motordiag calibrate`)",
                100.0 * zero_rel,
                100.0 * limit
            ),
            ChannelIssue::NegativeSequence {
                quantity,
                negative_rel,
            } => write!(
                f,
                "the {}s turn in negative sequence (the negative sequence is {negative_rel:.1} times the positive): two phase channels are swapped, or the motor turns the other way; map the channels so that b lags a by 120° (`import --columns`)",
                quantity.name()
            ),
            ChannelIssue::VoltageLag {
                lag_deg,
                accepted_deg,
            } => write!(
                f,
                "the current lags the voltage by {lag_deg:.0}°, outside {:.0}° to {:.0}° (a motor draws current lagging its voltage by 0–90°): the voltage channels are rotated (va, vb, vc in another order), or all three voltages or all three current sensors are reversed",
                accepted_deg[0], accepted_deg[1]
            ),
            ChannelIssue::VoltageUnbalance { unbalance, limit } => write!(
                f,
                "the voltages are {:.1} % unbalanced (V-/V+), beyond the {:.0} % of any supply: a voltage channel's scale is off or a probe is loose",
                100.0 * unbalance,
                100.0 * limit
            ),
            ChannelIssue::UnbalanceWithoutCurrent {
                expected_rel,
                measured_rel,
            } => write!(
                f,
                "the voltages' unbalance would drive a negative-sequence current of {:.1} % of I+, but the currents carry {:.1} %: a real unbalance draws its current, so a voltage channel's scale is off or a probe is loose",
                100.0 * expected_rel,
                100.0 * measured_rel
            ),
            ChannelIssue::Scale {
                admittance_s,
                accepted_s,
            } => write!(
                f,
                "the current over the voltage (|I+|/|V+| = {admittance_s:.3e} S) is outside {:.3e} to {:.3e} S, a factor of 3 around the model's training logs: a channel's scale (V against kV, a divider or clamp factor)",
                accepted_s[0], accepted_s[1]
            ),
        }
    }
}

fn c(p: &Phasor) -> Complex64 {
    Complex64::new(p.re, p.im)
}

/// The zero, positive and negative sequence of three phasors (a-b-c order).
fn sequences(p: [Complex64; 3]) -> [Complex64; 3] {
    let a = Complex64::from_polar(1.0, 2.0 * PI / 3.0);
    let a2 = a * a;
    [
        (p[0] + p[1] + p[2]) / 3.0,
        (p[0] + a * p[1] + a2 * p[2]) / 3.0,
        (p[0] + a2 * p[1] + a * p[2]) / 3.0,
    ]
}

/// |I₀|/|I₊| of a window's current phasors: the sensors' gain mismatch (a three-wire motor's
/// line currents sum to zero).
pub fn zero_sequence_rel(s: &SequencePhasors) -> f64 {
    s.zero.magnitude / s.positive.magnitude.max(f64::MIN_POSITIVE)
}

fn unbalance(v: &SequencePhasors) -> f64 {
    v.negative.magnitude / v.positive.magnitude
}

/// |I₊|/|V₊| (S).
fn admittance(i: &SequencePhasors, v: &SequencePhasors) -> f64 {
    i.positive.magnitude / v.positive.magnitude
}

/// arg V₊ − arg I₊ (degrees, in (−180, 180]).
fn lag_deg(i: &SequencePhasors, v: &SequencePhasors) -> f64 {
    (c(&v.positive) / c(&i.positive)).arg().to_degrees()
}

/// |I₀|/|I₊| with phase `k` brought to the mean amplitude of the other two (its angle kept):
/// small when phase `k`'s own scale is what breaks Kirchhoff.
fn restored_zero_rel(p: [Complex64; 3], k: usize) -> f64 {
    let others = (0..3).filter(|&j| j != k).map(|j| p[j].norm()).sum::<f64>() / 2.0;
    let mut q = p;
    q[k] = Complex64::from_polar(others, p[k].arg());
    let [z, pos, _] = sequences(q);
    z.norm() / pos.norm().max(f64::MIN_POSITIVE)
}

/// The first of a dead channel, a reversed one, a zero sequence beyond `max_zero` (when
/// `Some`) or a negative sequence in one set of phasors.
fn check_set(
    s: &SequencePhasors,
    quantity: Quantity,
    max_zero: Option<f64>,
) -> Option<ChannelIssue> {
    let p = s.phases.each_ref().map(c);
    let largest = p.iter().map(|x| x.norm()).fold(0.0, f64::max);
    if !(largest.is_finite() && largest > 0.0) {
        return None;
    }
    // The window's own sequences (the fit's); `sequences` only for the sets edited below.
    let zero_rel = zero_sequence_rel(s);
    if let Some(k) = (0..3).min_by(|&i, &j| p[i].norm().total_cmp(&p[j].norm())) {
        let rel = p[k].norm() / largest;
        // Currents: a weak phase is a dead channel when Kirchhoff says so too; voltages have
        // no such law here, and a supply's phases do not sag by half.
        let dead = match max_zero {
            Some(limit) => {
                rel < MIN_PHASE_AMPLITUDE_REL
                    || (rel < WEAK_PHASE_AMPLITUDE_REL
                        && zero_rel > limit
                        && restored_zero_rel(p, k) < (limit / 2.0).min(zero_rel / 3.0))
            }
            None => rel < WEAK_PHASE_AMPLITUDE_REL,
        };
        if dead {
            return Some(ChannelIssue::DeadChannel {
                quantity,
                phase: Phase::ALL[k],
                amplitude_rel: rel,
            });
        }
    }
    // A reversed channel: flipping it leaves a balanced positive-sequence set.
    let reversal_limit = max_zero.unwrap_or(0.2);
    if zero_rel > reversal_limit {
        let flipped = (0..3)
            .map(|k| {
                let mut q = p;
                q[k] = -q[k];
                let [z, pp, nn] = sequences(q);
                (
                    k,
                    z.norm() / pp.norm().max(f64::MIN_POSITIVE),
                    nn.norm() < pp.norm(),
                )
            })
            .filter(|&(_, _, positive)| positive)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, rel, _)) = flipped {
            if rel <= reversal_limit && rel < zero_rel / 3.0 {
                return Some(ChannelIssue::Reversed {
                    quantity,
                    phase: Phase::ALL[k],
                    zero_rel,
                    flipped_zero_rel: rel,
                });
            }
        }
    }
    if s.negative.magnitude > s.positive.magnitude {
        return Some(ChannelIssue::NegativeSequence {
            quantity,
            negative_rel: s.negative.magnitude / s.positive.magnitude.max(f64::MIN_POSITIVE),
        });
    }
    match max_zero {
        Some(limit) if zero_rel > limit => Some(ChannelIssue::ZeroSequence { zero_rel, limit }),
        _ => None,
    }
}

/// The largest per-phase noise of a window's currents: the residual standard deviation after
/// the fundamental and its harmonics, relative to the phase's fundamental (compare
/// [`MIN_NOISE_REL`]).
pub fn noise_rel(f: &WindowFeatures) -> f64 {
    let i = &f.phasors;
    (0..3)
        .map(|k| i.residual_sigma[k] / i.phases[k].magnitude.max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

/// The first channel mistake `f` shows against `limits`, if any: the currents first, then
/// the voltages (where the window has them).
pub fn check_channels(f: &WindowFeatures, limits: &ChannelLimits) -> Option<ChannelIssue> {
    let i = &f.phasors;
    // The stronger of the two sequences (a swapped pair turns the set into a negative one).
    let (strong, se) = if i.positive.magnitude >= i.negative.magnitude {
        (i.positive.magnitude, i.positive.magnitude_se)
    } else {
        (i.negative.magnitude, i.negative.magnitude_se)
    };
    if !(strong.is_finite() && strong > MIN_POSITIVE_SNR * se) {
        return None;
    }
    if let Some(issue) = check_set(i, Quantity::Current, Some(limits.max_zero_sequence_rel)) {
        return Some(issue);
    }
    let vf = f.voltage.as_ref()?;
    let v = &vf.voltage;
    // Phase voltages measured to a neutral may carry a zero sequence the motor ignores: only
    // a reversal is named from it.
    if let Some(issue) = check_set(v, Quantity::Voltage, None) {
        return Some(issue);
    }
    let lag = lag_deg(i, v);
    if !(limits.lag_deg[0]..=limits.lag_deg[1]).contains(&lag) {
        return Some(ChannelIssue::VoltageLag {
            lag_deg: lag,
            accepted_deg: limits.lag_deg,
        });
    }
    if let Some(accepted) = limits.admittance_s {
        let y = admittance(i, v);
        if !(accepted[0]..=accepted[1]).contains(&y) {
            return Some(ChannelIssue::Scale {
                admittance_s: y,
                accepted_s: accepted,
            });
        }
    }
    let u = unbalance(v);
    if u > limits.max_voltage_unbalance {
        return Some(ChannelIssue::VoltageUnbalance {
            unbalance: u,
            limit: limits.max_voltage_unbalance,
        });
    }
    let pos = i.positive.magnitude;
    let expected_rel = vf.expected_negative.magnitude / pos;
    let measured_rel = i.negative.magnitude / pos;
    if expected_rel > MIN_EXPECTED_NEGATIVE_REL && expected_rel > UNBALANCE_MISMATCH * measured_rel
    {
        return Some(ChannelIssue::UnbalanceWithoutCurrent {
            expected_rel,
            measured_rel,
        });
    }
    None
}
