//! Windows of a signal that arrives in pieces, with the windows that cannot be read said so.

use rayon::prelude::*;

use crate::error::{FeatureError, Result};
use crate::extract::{span, FeatureExtractor, FeatureSet, WindowFeatures};
use crate::voltage::{NegativeSequenceCircuit, UnbalanceTracker};

/// Why a window of a stream has no features.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WindowIssue {
    /// A sample of the window is NaN or infinite.
    #[error("sample {index} of {signal} is not finite ({value})")]
    NonFinite {
        /// Which signal (`"ia"`, `"ib"`, `"ic"`, or `"va"`, `"vb"`, `"vc"`).
        signal: &'static str,
        /// Index of the first bad sample in the signal.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// The signal stopped (a gap in the record) before the window was complete.
    #[error("the record has a gap after sample {last_sample}; the window ends there with {len} of {needed} samples")]
    Gap {
        /// Index in the signal of the last sample before the gap.
        last_sample: usize,
        /// Samples the window holds.
        len: usize,
        /// Samples a window needs.
        needed: usize,
    },
    /// The window's samples are there but its features could not be computed (for example
    /// all three phases constant: a de-energised motor).
    #[error(transparent)]
    Features(FeatureError),
}

/// One window of a [`WindowStream`]: where it lies in the signal, and its features or why
/// it has none.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamWindow {
    /// Index in the signal of the window's first sample (samples pushed since the stream
    /// began; a gap does not advance it).
    pub start_sample: usize,
    /// Samples the window covers (a full window, or fewer when a gap ended it).
    pub len_samples: usize,
    /// The window's features, or why it has none.
    pub outcome: std::result::Result<WindowFeatures, WindowIssue>,
}

/// The windows of a signal that arrives in pieces: [`push`](Self::push) returns each window
/// as soon as its last sample is in, in order, the same windows (same starts, same features)
/// that [`FeatureExtractor::windows_for`] gives on the whole signal, whatever the sizes of
/// the pieces. It holds less than one window plus the last piece, whatever the length of the
/// signal; in steady state it allocates nothing per sample.
///
/// A window that cannot be read is returned too, with its [`WindowIssue`], and the stream
/// goes on: a window holding a non-finite sample, a window whose features fail, and (on
/// [`gap`](Self::gap)) the incomplete window before a gap in the record, after which the
/// windows start afresh.
#[derive(Debug, Clone)]
pub struct WindowStream {
    ex: FeatureExtractor,
    with_ami: bool,
    parallel: bool,
    /// Samples from `offset` on, not yet behind every window that needs them.
    buf: [Vec<f64>; 3],
    /// Index in the signal of `buf`'s first sample.
    offset: usize,
    /// Incoming samples to drop before `offset` (a hop longer than the window).
    skip: usize,
    /// Non-finite samples at or after `offset`, in order: (index, signal, value); signals
    /// 0–2 are the currents, 3–5 the voltages.
    bad: Vec<(usize, usize, f64)>,
    /// The voltages, aligned with `buf`, when the stream computes voltage features.
    vbuf: [Vec<f64>; 3],
    /// The motor's circuit, for the voltage features.
    circuit: Option<NegativeSequenceCircuit>,
    /// The running average of the supply's unbalance factor over the windows returned.
    unbalance: UnbalanceTracker,
}

const PHASE_NAMES: [&str; 6] = ["ia", "ib", "ic", "va", "vb", "vc"];

impl WindowStream {
    /// A stream of `ex`'s windows computing what `set` needs, one window after another on
    /// the calling thread.
    pub fn new(ex: FeatureExtractor, set: FeatureSet) -> Self {
        let unbalance = ex.unbalance_tracker();
        WindowStream {
            unbalance,
            ex,
            with_ami: set.uses_ami(),
            parallel: false,
            buf: Default::default(),
            offset: 0,
            skip: 0,
            bad: Vec::new(),
            vbuf: Default::default(),
            circuit: None,
        }
    }

    /// A stream of `ex`'s windows with the voltage features against `circuit` (checked):
    /// samples come with [`push_with_voltages`](Self::push_with_voltages), and every
    /// window carries [`WindowFeatures::voltage`], the same as
    /// [`FeatureExtractor::windows_with_voltages`] on the whole signal.
    pub fn with_voltages(
        ex: FeatureExtractor,
        set: FeatureSet,
        circuit: NegativeSequenceCircuit,
    ) -> Result<Self> {
        circuit.check()?;
        let mut s = Self::new(ex, set);
        s.circuit = Some(circuit);
        Ok(s)
    }

    /// Whether the stream computes voltage features (and so needs the voltages).
    pub fn uses_voltages(&self) -> bool {
        self.circuit.is_some()
    }

    /// Extracts the windows that one push completes in parallel on rayon's pool (`true`) or
    /// on the calling thread (`false`, the default). The windows are the same either way.
    pub fn parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }

    /// The extractor the windows come from.
    pub fn extractor(&self) -> &FeatureExtractor {
        &self.ex
    }

    /// Appends samples (three phases of equal length; any length, one sample to millions)
    /// and returns the windows they complete, in order. A trailing part shorter than a window
    /// is held for the next push. Errors only when the phases differ in length (then nothing
    /// is appended), and on a stream with voltage features ([`Self::with_voltages`]),
    /// which needs [`push_with_voltages`](Self::push_with_voltages).
    pub fn push(&mut self, phases: [&[f64]; 3]) -> Result<Vec<StreamWindow>> {
        let mut out = Vec::new();
        self.push_into(phases, &mut out)?;
        Ok(out)
    }

    /// [`push`](Self::push) appending to `out` instead of a new vector.
    pub fn push_into(&mut self, phases: [&[f64]; 3], out: &mut Vec<StreamWindow>) -> Result<()> {
        if self.circuit.is_some() {
            return Err(FeatureError::MissingVoltages);
        }
        self.push_all(phases, None, out)
    }

    /// [`push`](Self::push) with the phase voltages of the same samples. A stream without
    /// voltage features ignores them.
    pub fn push_with_voltages(
        &mut self,
        phases: [&[f64]; 3],
        voltages: [&[f64]; 3],
    ) -> Result<Vec<StreamWindow>> {
        let mut out = Vec::new();
        self.push_into_with_voltages(phases, voltages, &mut out)?;
        Ok(out)
    }

    /// [`push_with_voltages`](Self::push_with_voltages) appending to `out`.
    pub fn push_into_with_voltages(
        &mut self,
        phases: [&[f64]; 3],
        voltages: [&[f64]; 3],
        out: &mut Vec<StreamWindow>,
    ) -> Result<()> {
        let v = self.circuit.is_some().then_some(voltages);
        if let Some([va, vb, vc]) = v {
            let n = phases[0].len();
            if va.len() != n || vb.len() != n || vc.len() != n {
                return Err(FeatureError::VoltageLengthMismatch {
                    currents: n,
                    va: va.len(),
                    vb: vb.len(),
                    vc: vc.len(),
                });
            }
        }
        self.push_all(phases, v, out)
    }

    fn push_all(
        &mut self,
        phases: [&[f64]; 3],
        voltages: Option<[&[f64]; 3]>,
        out: &mut Vec<StreamWindow>,
    ) -> Result<()> {
        let [a, b, c] = phases;
        if a.len() != b.len() || a.len() != c.len() {
            return Err(FeatureError::LengthMismatch {
                ia: a.len(),
                ib: b.len(),
                ic: c.len(),
            });
        }
        let n = a.len();
        let skip = self.skip.min(n);
        self.skip -= skip;
        let first = self.offset + self.buf[0].len();
        // A branch-free pass per block vectorises; positions are searched only on failure.
        let finite = |p: &[f64]| {
            p.chunks(512)
                .all(|block| block.iter().fold(true, |ok, v| ok & v.is_finite()))
        };
        let [a, b, c] = [&a[skip..], &b[skip..], &c[skip..]];
        let v = voltages.map(|[x, y, z]| [&x[skip..], &y[skip..], &z[skip..]]);
        let v_ok = v.is_none_or(|[x, y, z]| finite(x) && finite(y) && finite(z));
        if !(finite(a) && finite(b) && finite(c) && v_ok) {
            // One entry per bad sample (its first bad signal), in sample order.
            for i in 0..a.len() {
                let mut row = [a[i], b[i], c[i], 0.0, 0.0, 0.0];
                if let Some([x, y, z]) = v {
                    row[3..].copy_from_slice(&[x[i], y[i], z[i]]);
                }
                if let Some(k) = row.iter().position(|v| !v.is_finite()) {
                    self.bad.push((first + i, k, row[k]));
                }
            }
        }
        self.take_windows([a, b, c], v, out);
        Ok(())
    }

    /// Says that the record has a gap here (samples missing, or the clock jumped): the
    /// incomplete window before it, if any, is returned with [`WindowIssue::Gap`], and the
    /// next window starts at the next sample pushed.
    pub fn gap(&mut self) -> Option<StreamWindow> {
        let held = self.buf[0].len();
        let out = (held > 0).then(|| StreamWindow {
            start_sample: self.offset,
            len_samples: held,
            outcome: Err(WindowIssue::Gap {
                last_sample: self.offset + held - 1,
                len: held,
                needed: self.ex.window_len(),
            }),
        });
        // With a hop longer than the window, `offset` already points past samples still to
        // be skipped; those never arrive now.
        self.offset = self.offset - self.skip + held;
        for b in self.buf.iter_mut().chain(&mut self.vbuf) {
            b.clear();
        }
        self.skip = 0;
        self.bad.clear();
        self.unbalance.reset();
        out
    }

    /// Index in the signal of the first sample still held (or still to come, when the hop
    /// is longer than a window).
    pub fn held_from(&self) -> usize {
        self.offset
    }

    /// Samples held, waiting for the window they complete.
    pub fn held(&self) -> usize {
        self.buf[0].len()
    }

    /// Returns the windows that the held samples followed by `inc` (and the voltages
    /// `vinc`, when the stream computes voltage features) complete, then holds what the next
    /// window needs.
    ///
    /// A window that starts in the held samples is completed in the hold from `inc`; a
    /// window that lies in `inc` is read there in place. Only the head of a piece that
    /// finishes a window begun before it, and the tail the next window starts in, are copied
    /// (at most two windows per piece, however long the piece).
    fn take_windows(
        &mut self,
        inc: [&[f64]; 3],
        vinc: Option<[&[f64]; 3]>,
        out: &mut Vec<StreamWindow>,
    ) {
        let (len, hop) = (self.ex.window_len(), self.ex.hop());
        let held = self.buf[0].len();
        let m = inc[0].len();
        let total = held + m;
        // Windows complete once the hold and the piece are joined, and those of them that
        // start in the hold (window i starts i·hop after the first held sample).
        let count = self.ex.window_count(total);
        let in_held = count.min(held.div_ceil(hop));
        let need = match (count, in_held) {
            (0, _) => m,
            (_, 0) => 0,
            _ => ((in_held - 1) * hop + len - held).min(m),
        };
        for (buf, p) in self.buf.iter_mut().zip(inc) {
            buf.extend_from_slice(&p[..need]);
        }
        if let Some(v) = vinc {
            for (buf, p) in self.vbuf.iter_mut().zip(v) {
                buf.extend_from_slice(&p[..need]);
            }
        }
        if count == 0 {
            // All held; a skip still pending stays so.
            return;
        }
        let [a, b, c] = &self.buf;
        let [va, vb, vc] = &self.vbuf;
        let hold = ([&a[..], &b[..], &c[..]], [&va[..], &vb[..], &vc[..]]);
        let piece = (inc, vinc.unwrap_or([&[], &[], &[]]));
        let (offset, bad, ex, with_ami) = (self.offset, &self.bad, &self.ex, self.with_ami);
        let circuit = self.circuit.as_ref();
        let one = |i: usize| -> StreamWindow {
            let start = offset + i * hop;
            // Where the window's samples are: the hold, or the piece.
            let (src, at) = if i < in_held {
                (&hold, i * hop)
            } else {
                (&piece, i * hop - held)
            };
            let (cur, volt) = *src;
            let k = bad.partition_point(|&(j, _, _)| j < start);
            let first_bad = bad.get(k).filter(|&&(j, _, _)| j < start + len).copied();
            let outcome = match first_bad {
                Some((index, k, value)) => Err(WindowIssue::NonFinite {
                    signal: PHASE_NAMES[k],
                    index,
                    value,
                }),
                None => match circuit {
                    Some(circuit) => ex.window_checked_with_voltages(
                        span(cur, at, len),
                        span(volt, at, len),
                        circuit,
                        start,
                        with_ami,
                    ),
                    None => ex.window_checked(span(cur, at, len), start, with_ami),
                }
                .map_err(WindowIssue::Features),
            };
            StreamWindow {
                start_sample: start,
                len_samples: len,
                outcome,
            }
        };
        let from = out.len();
        if self.parallel && count > 1 {
            let windows: Vec<StreamWindow> = (0..count).into_par_iter().map(one).collect();
            out.extend(windows);
        } else {
            out.extend((0..count).map(one));
        }
        // The unbalance factor is averaged in signal order; a window without features
        // restarts it.
        if let Some(circuit) = circuit {
            for w in &mut out[from..] {
                match &mut w.outcome {
                    Ok(f) => self.unbalance.apply_window(f, circuit),
                    Err(_) => self.unbalance.reset(),
                }
            }
        }
        // The next window starts one hop after the last one returned: hold the samples from
        // there on (of the hold joined with the piece), or skip to it.
        let done = count * hop;
        let kept = held + need;
        let keep = |buf: &mut Vec<f64>, p: &[f64]| {
            if done <= kept {
                buf.drain(..done);
                buf.extend_from_slice(&p[need..]);
            } else {
                buf.clear();
                buf.extend_from_slice(&p[(done - held).min(m)..]);
            }
        };
        for (buf, p) in self.buf.iter_mut().zip(inc) {
            keep(buf, p);
        }
        if let Some(v) = vinc {
            for (buf, p) in self.vbuf.iter_mut().zip(v) {
                keep(buf, p);
            }
        }
        self.skip = done.saturating_sub(total);
        self.offset += done;
        let offset = self.offset;
        let gone = self.bad.partition_point(|&(j, _, _)| j < offset);
        self.bad.drain(..gone);
    }
}
