//! What a healthy log shows: per window the supply frequency, the per-phase fundamental and
//! harmonic phasors, offsets and the residual noise; averaged over the log.

use std::f64::consts::{PI, TAU};

use motordiag_features::{
    fit_harmonics, fit_tone, FeatureConfig, FeatureExtractor, FeatureSet, HarmonicOrders,
};
use motordiag_twin::Complex64;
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
    /// (whole windows only). Not serialised.
    #[serde(skip)]
    pub residual: [Vec<f64>; 3],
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
/// supply over `supply_range_hz`.
pub fn measure_log(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    supply_range_hz: (f64, f64),
    log: usize,
) -> Result<LogMeasurement, CalibrateError> {
    let feat = |source| CalibrateError::Features { log, source };
    let mut cfg = FeatureConfig::default();
    (cfg.freq.min_hz, cfg.freq.max_hz) = supply_range_hz;
    let ex = FeatureExtractor::new(&cfg, sample_rate_hz).map_err(feat)?;
    let windows = ex.windows_for(phases, FeatureSet::Physics).map_err(feat)?;
    if windows.is_empty() {
        return Err(CalibrateError::LogTooShort {
            log,
            windows: 0,
            window_s: ex.window_len() as f64 / sample_rate_hz,
        });
    }
    let n = windows.len() as f64;
    let mut m = LogMeasurement {
        sample_rate_hz,
        windows: windows.len(),
        window_s: ex.window_len() as f64 / sample_rate_hz,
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
    };
    // The residual keeps the harmonics: recorded with the interference, they keep their
    // phase relation to the fundamental (docs/design.md §10.3).
    let fundamental_only = HarmonicOrders::List { orders: Vec::new() };
    let orders: Vec<u32> = HARMONIC_ORDERS.to_vec();
    let mut harm = vec![(0.0f64, 0.0f64); orders.len()];
    let mut harm_n = vec![0usize; orders.len()];
    // A healthy log must be wired as a motor's currents are: a reversed, dead or swapped
    // sensor would become the motor's "own" and switch its checks off (docs/design.md §11).
    let limits = motordiag_diagnose::channels::ChannelLimits::new(None, None);
    if let Some(issue) = windows
        .iter()
        .find_map(|w| motordiag_diagnose::channels::check_channels(w, &limits))
    {
        return Err(CalibrateError::Wiring { log, issue });
    }
    for w in &windows {
        let f = w.supply.frequency_hz;
        m.supply_hz += f / n;
        let pa = w.supply.phases[0].phase_rad;
        for (k, p) in w.supply.phases.iter().enumerate() {
            let ang = p.phase_rad - pa;
            m.phasors[k][0] += p.amplitude * ang.cos() / n;
            m.phasors[k][1] += p.amplitude * ang.sin() / n;
            m.offsets_a[k] += p.offset / n;
        }
        // Harmonics of each phase at h·f̂, referred to h times that phase's fundamental angle,
        // then averaged over phases and windows as a complex number.
        let s = w.start_sample;
        let e = s + w.len_samples;
        let mut noise = 0.0;
        for (k, p) in w.supply.phases.iter().enumerate() {
            let x = &phases[k][s..e];
            let mut harmonic_power = 0.0;
            for (i, &h) in orders.iter().enumerate() {
                let fh = h as f64 * f;
                if fh >= 0.45 * sample_rate_hz {
                    continue;
                }
                let t = fit_tone(x, sample_rate_hz, fh).map_err(feat)?;
                harmonic_power += 0.5 * t.amplitude * t.amplitude;
                let rel = t.amplitude / p.amplitude.max(f64::MIN_POSITIVE);
                let ang = t.phase_rad - h as f64 * p.phase_rad;
                harm[i].0 += rel * ang.cos();
                harm[i].1 += rel * ang.sin();
                harm_n[i] += 1;
            }
            let r2 = p.residual_rms * p.residual_rms - harmonic_power;
            noise += r2.max(0.0).sqrt() / 3.0;
        }
        m.noise_rms_a += noise / n;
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
        // The residual: the window less its offset, fundamental and the twin's harmonics.
        let window: [&[f64]; 3] = std::array::from_fn(|k| &phases[k][s..e]);
        let fit = fit_harmonics(window, sample_rate_hz, f, &fundamental_only).map_err(feat)?;
        m.window_fundamental
            .push([f, fit.phases[0].fundamental_phase_rad]);
        let dw = TAU * f / sample_rate_hz;
        for (k, ph) in fit.phases.iter().enumerate() {
            let model = |i: usize| {
                let t = dw * i as f64;
                let mut v = ph.fundamental * (t + ph.fundamental_phase_rad).cos();
                for ((&h, a), p) in fit.orders.iter().zip(&ph.amplitudes).zip(&ph.phases_rad) {
                    v += a * (h as f64 * t + p).cos();
                }
                v
            };
            let start = m.residual[k].len();
            m.residual[k].extend(window[k].iter().enumerate().map(|(i, x)| x - model(i)));
            let part = &mut m.residual[k][start..];
            let offset = part.iter().sum::<f64>() / part.len() as f64;
            part.iter_mut().for_each(|v| *v -= offset);
        }
    }
    for (i, &h) in orders.iter().enumerate() {
        if harm_n[i] > 0 {
            let k = harm_n[i] as f64;
            let (re, im) = (harm[i].0 / k, harm[i].1 / k);
            m.harmonics.push((h, re.hypot(im), wrap(im.atan2(re))));
        }
    }
    Ok(m)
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
