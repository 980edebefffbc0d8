//! What a healthy log shows: per window the supply frequency, the per-phase fundamental and
//! harmonic phasors, offsets and the residual noise; averaged over the log.

use std::f64::consts::{PI, TAU};

use motordiag_diagnose::channels::ChannelIssue;
use motordiag_features::{
    fit_harmonics, fit_tone, FeatureConfig, FeatureError, FeatureExtractor, FeatureSet,
    HarmonicOrders, StreamWindow, WindowFeatures, WindowIssue, WindowStream,
};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::CalibrateError;

/// Harmonic orders fitted (those a three-phase motor on a distorted supply carries).
pub const HARMONIC_ORDERS: [u32; 4] = [5, 7, 11, 13];

/// The averages of one log's windows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogMeasurement {
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Windows measured.
    pub windows: usize,
    /// The window (s).
    #[serde(default)]
    pub window_s: f64,
    /// Mean estimated supply frequency (Hz).
    pub supply_hz: f64,
    /// Per phase the fundamental phasor (re, im; A, peak), phase a's angle rotated to 0.
    pub phasors: [[f64; 2]; 3],
    /// Per phase the offset (A).
    pub offsets_a: [f64; 3],
    /// Per order of [`HARMONIC_ORDERS`] (those below Nyquist): the order, its amplitude
    /// relative to the phase's fundamental, and its phase relative to h times the phase's
    /// fundamental angle (rad), averaged over the phases as a complex number. Referring each
    /// phase's harmonic to h times its own fundamental angle removes the ±120° sequence shift
    /// between the phases (the twin's harmonics of order h shift by h·2π/3 from phase to
    /// phase), so the three agree.
    pub harmonics: Vec<(u32, f64, f64)>,
    /// RMS left after the fundamental, the offset and the harmonics, mean over phases (A).
    pub noise_rms_a: f64,
    /// The physics feature vectors of the windows ([`FeatureSet::Physics`] order).
    pub physics: Vec<Vec<f64>>,
    /// Per window the fit residual a motor's model gates on
    /// ([`motordiag_diagnose::window_residual_rel`]).
    pub window_residual_rel: Vec<f64>,
    /// Per window the zero sequence |I₀|/|I₊| (the sensors' gain mismatch,
    /// [`motordiag_diagnose::channels::zero_sequence_rel`]).
    #[serde(default)]
    pub window_zero_sequence_rel: Vec<f64>,
    /// Per window the supply frequency (Hz) and phase a's fundamental phase at the
    /// window's first sample (rad).
    pub window_fundamental: Vec<[f64; 2]>,
    /// Per window the measured negative-to-positive sequence ratio (re, im).
    pub window_negative_sequence: Vec<[f64; 2]>,
    /// What is left of the log after, per window, its offset and fundamental (harmonics,
    /// interference, noise), per phase (unit of the input); the windows one after another
    /// (whole windows only): all of it from [`measure_log`], its first samples when
    /// [`crate::calibrate`] measures a [`crate::LogSource`] (as many as the profile's
    /// recorded interference can hold). Not serialised.
    #[serde(skip)]
    pub residual: [Vec<f64>; 3],
    /// Per phase the sum of the squares of the whole residual (of which [`Self::residual`]
    /// may hold only the first samples). Not serialised.
    #[serde(skip)]
    pub residual_sum_sq: [f64; 3],
    /// Samples per phase of the whole residual. Not serialised.
    #[serde(skip)]
    pub residual_len: usize,
    /// Largest magnitude of the whole residual over the phases. Not serialised.
    #[serde(skip)]
    pub residual_peak: f64,
    /// Samples per phase the log held. Not serialised.
    #[serde(skip)]
    pub samples: usize,
}

impl LogMeasurement {
    /// Positive-sequence amplitude (A, peak) of the mean phasors.
    pub fn positive_sequence_a(&self) -> f64 {
        self.sequence(1.0).norm()
    }

    /// Negative-to-positive sequence ratio I₋/I₊ of the mean phasors.
    pub fn negative_sequence_ratio(&self) -> Complex64 {
        self.sequence(-1.0) / self.sequence(1.0)
    }

    /// The positive (`s` = 1) or negative (`s` = −1) sequence phasor of the mean phasors:
    /// (a + α^s b + α^−s c)/3, α = e^{j2π/3}.
    fn sequence(&self, s: f64) -> Complex64 {
        let [a, b, c] = self.phasors.map(|[re, im]| Complex64::new(re, im));
        let rot = |ang: f64| Complex64::new(ang.cos(), ang.sin());
        let sum = a + b * rot(s * TAU / 3.0) + c * rot(-s * TAU / 3.0);
        Complex64::new(sum.re / 3.0, sum.im / 3.0)
    }
}

/// Measures a healthy log (three phases at `sample_rate_hz`) on 1 s windows, searching the
/// supply over `supply_range_hz`; `log` numbers it in the errors. The whole residual is kept
/// ([`LogMeasurement::residual`]). A log that arrives in pieces is measured the same way by
/// [`crate::calibrate`] from a [`crate::LogSource`].
pub fn measure_log(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    supply_range_hz: (f64, f64),
    log: usize,
) -> Result<LogMeasurement, CalibrateError> {
    let mut m = Measurer::new(supply_range_hz, log, usize::MAX);
    m.push(sample_rate_hz, phases);
    m.finish(sample_rate_hz)
}

/// What one window adds to its log's means, kept until the log's window count is known
/// (each mean is the sum of the windows' values divided by the count, in window order).
#[derive(Debug, Clone, Copy)]
struct WindowMeans {
    /// Supply frequency (Hz).
    supply_hz: f64,
    /// Per phase the fundamental phasor, phase a's angle rotated to 0.
    phasors: [Complex64; 3],
    /// Per phase the offset.
    offsets: [f64; 3],
    /// RMS left after the fundamental, the offset and the harmonics, mean over phases.
    noise_rms: f64,
}

/// The first error a log's windows gave, by precedence: the windows' features (as the
/// extraction of the whole log refuses it), then the wiring, then the harmonic fits.
#[derive(Debug, Default)]
struct FirstErrors {
    features: Option<FeatureError>,
    wiring: Option<ChannelIssue>,
    fits: Option<FeatureError>,
}

impl FirstErrors {
    fn any(&self) -> bool {
        self.features.is_some() || self.wiring.is_some() || self.fits.is_some()
    }
}

/// Measures a healthy log that arrives in pieces ([`Self::push`]), window by window: it
/// holds less than one window of samples, the per-window measures and the first `keep`
/// samples per phase of the residual, whatever the length of the log. The same windows
/// (a [`WindowStream`] of the physics features) and the same sums in the same order as on
/// the whole log, so the same bits.
pub(crate) struct Measurer {
    supply_range_hz: (f64, f64),
    log: usize,
    keep: usize,
    /// The windows, once the first piece gave the sample rate.
    stream: Option<WindowStream>,
    /// Their length (samples).
    window_len: usize,
    sample_rate_hz: f64,
    /// The first piece's rate, and a later piece's other rate (refused at the end).
    first_rate_hz: Option<f64>,
    other_rate_hz: Option<f64>,
    /// Samples pushed so far (per phase).
    pushed: usize,
    /// The samples from `hold_from` on that a window still to come may need.
    hold: [Vec<f64>; 3],
    hold_from: usize,
    /// A window's samples when it began in `hold`.
    joined: [Vec<f64>; 3],
    scratch: Vec<StreamWindow>,
    errors: FirstErrors,
    windows: Vec<WindowMeans>,
    harm: Vec<Complex64>,
    harm_n: Vec<usize>,
    m: LogMeasurement,
}

impl Measurer {
    /// A measurer of log `log` searching the supply over `supply_range_hz`, keeping the
    /// first `keep` samples per phase of the residual.
    pub(crate) fn new(supply_range_hz: (f64, f64), log: usize, keep: usize) -> Self {
        Measurer {
            supply_range_hz,
            log,
            keep,
            stream: None,
            window_len: 0,
            sample_rate_hz: 0.0,
            first_rate_hz: None,
            other_rate_hz: None,
            pushed: 0,
            hold: Default::default(),
            hold_from: 0,
            joined: Default::default(),
            scratch: Vec::new(),
            errors: FirstErrors::default(),
            windows: Vec::new(),
            harm: vec![Complex64::new(0.0, 0.0); HARMONIC_ORDERS.len()],
            harm_n: vec![0; HARMONIC_ORDERS.len()],
            m: LogMeasurement {
                sample_rate_hz: 0.0,
                windows: 0,
                window_s: 0.0,
                supply_hz: 0.0,
                phasors: [[0.0; 2]; 3],
                offsets_a: [0.0; 3],
                harmonics: Vec::new(),
                noise_rms_a: 0.0,
                physics: Vec::new(),
                window_residual_rel: Vec::new(),
                window_zero_sequence_rel: Vec::new(),
                window_negative_sequence: Vec::new(),
                window_fundamental: Vec::new(),
                residual: Default::default(),
                residual_sum_sq: [0.0; 3],
                residual_len: 0,
                residual_peak: 0.0,
                samples: 0,
            },
        }
    }

    /// Makes the window stream at `fs` unless made or refused: an extractor that refuses
    /// the rate is the log's first error.
    fn start(&mut self, fs: f64) {
        if self.stream.is_none() && self.errors.features.is_none() {
            self.sample_rate_hz = fs;
            match extractor(self.supply_range_hz, fs) {
                Ok(ex) => {
                    self.window_len = ex.window_len();
                    // The windows one piece completes are extracted in parallel, as those
                    // of a whole log.
                    self.stream = Some(WindowStream::new(ex, FeatureSet::Physics).parallel(true));
                }
                Err(e) => self.errors.features = Some(e),
            }
        }
    }

    /// Appends the next samples of the three phases (equal lengths, any length) at the
    /// log's sample rate `fs` and measures the windows they complete. An error is kept for
    /// [`Self::finish`], after which the pieces are only checked for the errors that come
    /// first.
    pub(crate) fn push(&mut self, fs: f64, phases: [&[f64]; 3]) {
        match self.first_rate_hz {
            None => self.first_rate_hz = Some(fs),
            Some(f0) if f0 != fs => {
                self.other_rate_hz.get_or_insert(fs);
                return;
            }
            Some(_) => {}
        }
        if self.other_rate_hz.is_some() {
            return;
        }
        self.start(fs);
        // The whole log's extraction refuses unequal phases or a non-finite sample before
        // any window.
        if self.errors.features.is_none() {
            self.errors.features = check_phases(phases, self.pushed).err();
        }
        if self.errors.features.is_some() {
            return;
        }
        let Some(stream) = self.stream.as_mut() else {
            return;
        };
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        if let Err(e) = stream.push_into(phases, &mut out) {
            self.errors.features = Some(e);
            self.scratch = out;
            return;
        }
        let held_from = stream.held_from();
        let piece_from = self.pushed;
        for w in &out {
            self.window(w, phases, piece_from);
        }
        self.scratch = out;
        self.pushed += phases[0].len();
        self.keep_hold(phases, piece_from, held_from);
    }

    /// Keeps the samples from `held_from` on: what is left of the hold, then of the piece
    /// (which starts at sample `piece_from`).
    fn keep_hold(&mut self, phases: [&[f64]; 3], piece_from: usize, held_from: usize) {
        let held_from = held_from.min(self.pushed);
        for (h, p) in self.hold.iter_mut().zip(phases) {
            let from_hold = held_from.saturating_sub(self.hold_from).min(h.len());
            h.drain(..from_hold);
            h.extend_from_slice(&p[held_from.saturating_sub(piece_from).min(p.len())..]);
        }
        self.hold_from = held_from;
    }

    /// Measures one window of the stream: its samples lie in the piece (from sample
    /// `piece_from` on) or begin in the hold.
    fn window(&mut self, w: &StreamWindow, phases: [&[f64]; 3], piece_from: usize) {
        let f = match &w.outcome {
            Ok(f) => f,
            Err(issue) => {
                let e = match issue {
                    WindowIssue::NonFinite {
                        signal,
                        index,
                        value,
                    } => FeatureError::NonFinite {
                        signal,
                        index: *index,
                        value: *value,
                    },
                    WindowIssue::Features(e) => e.clone(),
                    // A gap: never declared on a healthy log's stream.
                    _ => return,
                };
                self.errors.features.get_or_insert(e);
                return;
            }
        };
        // A healthy log must be wired as a motor's currents are: a reversed, dead or swapped
        // sensor would become the motor's "own" and switch its checks off (docs/design.md §11).
        if self.errors.wiring.is_none() {
            let limits = motordiag_diagnose::channels::ChannelLimits::new(None, None);
            self.errors.wiring = motordiag_diagnose::channels::check_channels(f, &limits);
        }
        if self.errors.any() {
            return;
        }
        let (s, len) = (w.start_sample, w.len_samples);
        let samples: [&[f64]; 3] = if s >= piece_from {
            std::array::from_fn(|k| &phases[k][s - piece_from..s - piece_from + len])
        } else {
            for ((j, h), p) in self.joined.iter_mut().zip(&self.hold).zip(phases) {
                j.clear();
                j.extend_from_slice(&h[s - self.hold_from..]);
                j.extend_from_slice(&p[..s + len - piece_from]);
            }
            let [a, b, c] = &self.joined;
            [&a[..], &b[..], &c[..]]
        };
        match measure_window(
            f,
            samples,
            self.sample_rate_hz,
            &mut self.harm,
            &mut self.harm_n,
            &mut self.m,
            self.keep,
        ) {
            Ok(means) => self.windows.push(means),
            Err(e) => self.errors.fits = Some(e),
        }
    }

    /// The log's measurement, `fs` its sample rate (that of its pieces; a log without any
    /// sample has no window).
    pub(crate) fn finish(mut self, fs: f64) -> Result<LogMeasurement, CalibrateError> {
        let log = self.log;
        let feat = |source| CalibrateError::Features { log, source };
        if let Some(first_hz) = self.first_rate_hz {
            if let Some(rate_hz) = self.other_rate_hz.or((fs != first_hz).then_some(fs)) {
                return Err(CalibrateError::RateChanges {
                    log,
                    rate_hz,
                    first_hz,
                });
            }
        }
        self.start(fs);
        if let Some(e) = self.errors.features {
            return Err(feat(e));
        }
        let fs = self.sample_rate_hz;
        let window_s = self.window_len as f64 / fs;
        if self.windows.is_empty() && self.errors.wiring.is_none() && self.errors.fits.is_none() {
            return Err(CalibrateError::LogTooShort {
                log,
                windows: 0,
                window_s,
            });
        }
        if let Some(issue) = self.errors.wiring {
            return Err(CalibrateError::Wiring { log, issue });
        }
        if let Some(e) = self.errors.fits {
            return Err(feat(e));
        }
        let mut m = self.m;
        m.samples = self.pushed;
        m.sample_rate_hz = fs;
        m.windows = self.windows.len();
        m.window_s = window_s;
        let n = self.windows.len() as f64;
        for w in &self.windows {
            m.supply_hz += w.supply_hz / n;
            for k in 0..3 {
                let p = w.phasors[k] / n;
                m.phasors[k][0] += p.re;
                m.phasors[k][1] += p.im;
                m.offsets_a[k] += w.offsets[k] / n;
            }
            m.noise_rms_a += w.noise_rms / n;
        }
        for (i, &h) in HARMONIC_ORDERS.iter().enumerate() {
            if self.harm_n[i] > 0 {
                let mean = self.harm[i] / self.harm_n[i] as f64;
                m.harmonics.push((h, mean.norm(), wrap(mean.arg())));
            }
        }
        Ok(m)
    }
}

/// The feature extractor of a healthy log at `fs`: 1 s windows, the supply searched over
/// `supply_range_hz`.
fn extractor(supply_range_hz: (f64, f64), fs: f64) -> Result<FeatureExtractor, FeatureError> {
    let mut cfg = FeatureConfig::default();
    (cfg.freq.min_hz, cfg.freq.max_hz) = supply_range_hz;
    FeatureExtractor::new(&cfg, fs)
}

/// Refuses a piece whose phases differ in length (the lengths are the piece's), or its first
/// non-finite sample (phase a's first, then b's, then c's, as the extraction of a whole log
/// reports it), its index counted from sample `first`. The order holds within a piece: a
/// log in pieces reports the first piece's bad sample, whichever phase holds it.
fn check_phases(phases: [&[f64]; 3], first: usize) -> Result<(), FeatureError> {
    match motordiag_features::check_phases(phases) {
        Ok(_) => Ok(()),
        Err(FeatureError::NonFinite {
            signal,
            index,
            value,
        }) => Err(FeatureError::NonFinite {
            signal,
            index: first + index,
            value,
        }),
        Err(e) => Err(e),
    }
}

/// One window of a log (its features `w` and its samples `x`): the per-window series of
/// `m` and its residual are extended, the harmonics summed into `harm`/`harm_n`; returns
/// what the window adds to the log's means.
fn measure_window(
    w: &WindowFeatures,
    x: [&[f64]; 3],
    fs: f64,
    harm: &mut [Complex64],
    harm_n: &mut [usize],
    m: &mut LogMeasurement,
    keep: usize,
) -> Result<WindowMeans, FeatureError> {
    let f = w.supply.frequency_hz;
    let pa = w.supply.phases[0].phase_rad;
    let mut means = WindowMeans {
        supply_hz: f,
        phasors: [Complex64::new(0.0, 0.0); 3],
        offsets: [0.0; 3],
        noise_rms: 0.0,
    };
    for (k, p) in w.supply.phases.iter().enumerate() {
        let ang = p.phase_rad - pa;
        means.phasors[k] = Complex64::new(p.amplitude * ang.cos(), p.amplitude * ang.sin());
        means.offsets[k] = p.offset;
    }
    // Harmonics of each phase at h·f̂, referred to h times that phase's fundamental angle,
    // then averaged over phases and windows as a complex number.
    for (k, p) in w.supply.phases.iter().enumerate() {
        let mut harmonic_power = 0.0;
        for (i, &h) in HARMONIC_ORDERS.iter().enumerate() {
            let fh = h as f64 * f;
            if fh >= 0.45 * fs {
                continue;
            }
            let t = fit_tone(x[k], fs, fh)?;
            harmonic_power += 0.5 * t.amplitude * t.amplitude;
            let rel = t.amplitude / p.amplitude.max(f64::MIN_POSITIVE);
            let ang = t.phase_rad - h as f64 * p.phase_rad;
            harm[i] += Complex64::new(rel * ang.cos(), rel * ang.sin());
            harm_n[i] += 1;
        }
        let r2 = p.residual_rms * p.residual_rms - harmonic_power;
        means.noise_rms += r2.max(0.0).sqrt() / 3.0;
    }
    m.physics.push(w.vector(FeatureSet::Physics));
    m.window_residual_rel
        .push(motordiag_diagnose::window_residual_rel(w));
    m.window_zero_sequence_rel
        .push(motordiag_diagnose::channels::zero_sequence_rel(&w.phasors));
    let seq = &w.sequence;
    m.window_negative_sequence.push([
        seq.ratio * seq.angle_rad.cos(),
        seq.ratio * seq.angle_rad.sin(),
    ]);
    // The residual keeps the harmonics: recorded with the interference, they keep their
    // phase relation to the fundamental (docs/design.md §10.3). It is the window less its
    // offset and fundamental.
    let fundamental_only = HarmonicOrders::List { orders: Vec::new() };
    let fit = fit_harmonics(x, fs, f, &fundamental_only)?;
    m.window_fundamental
        .push([f, fit.phases[0].fundamental_phase_rad]);
    let dw = TAU * f / fs;
    let mut part = Vec::with_capacity(x[0].len());
    for (k, ph) in fit.phases.iter().enumerate() {
        let model = |i: usize| {
            let t = dw * i as f64;
            let mut v = ph.fundamental * (t + ph.fundamental_phase_rad).cos();
            for ((&h, a), p) in fit.orders.iter().zip(&ph.amplitudes).zip(&ph.phases_rad) {
                v += a * (h as f64 * t + p).cos();
            }
            v
        };
        part.clear();
        part.extend(x[k].iter().enumerate().map(|(i, x)| x - model(i)));
        let offset = part.iter().sum::<f64>() / part.len() as f64;
        part.iter_mut().for_each(|v| *v -= offset);
        // The residual's power and peak over the whole log, its first `keep` samples.
        m.residual_sum_sq[k] = part.iter().fold(m.residual_sum_sq[k], |s, v| s + v * v);
        m.residual_peak = part.iter().fold(m.residual_peak, |a, v| a.max(v.abs()));
        let room = keep.saturating_sub(m.residual[k].len());
        m.residual[k].extend_from_slice(&part[..room.min(part.len())]);
    }
    m.residual_len += x[0].len();
    Ok(means)
}

/// An angle in (−π, π].
pub(crate) fn wrap(a: f64) -> f64 {
    let mut x = a % TAU;
    if x > PI {
        x -= TAU;
    } else if x <= -PI {
        x += TAU;
    }
    x
}
