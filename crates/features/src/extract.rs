//! Per-window feature records and flat feature vectors (eq. 10 and the summary features).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ami::{AmiConfig, Binned};
use crate::error::{check_finite, check_phases, check_sample_rate, FeatureError, Result};
use crate::freq::{FreqConfig, FrequencyEstimator, SupplyEstimate};
use crate::harmonics::{HarmonicFit, SequencePhasors};
use crate::park::park_modulus_sum_unchecked;
use crate::stream::WindowStream;
use crate::summary::{
    fit_centred, rms_imbalance_of, rms_imbalance_valid, sequence_components, ModulusStats,
    SequenceComponents, ToneFit,
};
use crate::sums::{give_f64, take_f64, take_f64_len};
use crate::voltage::{
    voltage_features, NegativeSequenceCircuit, UnbalanceAverage, UnbalanceTracker, VoltageFeatures,
    VOLTAGE_FEATURES,
};

/// A length or hop, in samples or in seconds (rounded to the nearest sample).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Span {
    /// A number of samples.
    Samples(usize),
    /// A duration in seconds.
    Seconds(f64),
}

impl Span {
    /// The span in samples at `sample_rate_hz`.
    pub fn samples(&self, sample_rate_hz: f64) -> usize {
        match *self {
            Span::Samples(n) => n,
            Span::Seconds(s) if s.is_finite() && s > 0.0 => (s * sample_rate_hz).round() as usize,
            Span::Seconds(_) => 0,
        }
    }
}

/// How long signals are cut into windows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindowConfig {
    /// Window length (default 1 s).
    pub length: Span,
    /// Distance between window starts (default 1 s: adjacent, no overlap).
    pub hop: Span,
}

impl Default for WindowConfig {
    fn default() -> Self {
        WindowConfig {
            length: Span::Seconds(1.0),
            hop: Span::Seconds(1.0),
        }
    }
}

/// Which AMI lags form the fault-region feature vector (eq. 10).
///
/// The location is L = Fs / (2 f̂) lags: one period of the 2f ripple of the Park modulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum FaultWindow {
    /// The paper's window: integer lags c − h ..= c + h around c = round(L), 2h + 1 values.
    ///
    /// Low-rate rule: when c − h < 1 (e.g. Fs = 1 kHz, f̂ = 60 Hz gives c = 8), the half-width
    /// is clamped to c − 1 and the AMI curve, linearly interpolated between integer lags, is
    /// resampled onto 2h + 1 evenly spaced lags over [1, 2c − 1]. The vector keeps its length
    /// and stays centred on the ripple period; lag 0 (the entropy) is never used.
    Lags {
        /// Half-width h in lags (default 50, the paper's at 10 kHz).
        half_width: usize,
    },
    /// `points` evenly spaced lags over L·(1 − fraction) ..= L·(1 + fraction), AMI linearly
    /// interpolated between integer lags (lower end clamped to lag 1). The same share of the
    /// ripple period at every Fs and f̂.
    Period {
        /// Number of values (at least 2).
        points: usize,
        /// Half-width as a fraction of L, in (0, 1).
        fraction: f64,
    },
}

impl Default for FaultWindow {
    fn default() -> Self {
        FaultWindow::Lags { half_width: 50 }
    }
}

impl FaultWindow {
    /// Number of AMI values the window yields.
    pub fn len(&self) -> usize {
        match *self {
            FaultWindow::Lags { half_width } => 2 * half_width + 1,
            FaultWindow::Period { points, .. } => points,
        }
    }

    /// Always false: a window yields at least one value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The (fractional) lags sampled for a location of `location_lags`.
    pub fn lags(&self, location_lags: f64) -> Vec<f64> {
        let (lo, hi, points) = match *self {
            FaultWindow::Lags { half_width } => {
                let c = location_lags.round().max(1.0);
                let h = (half_width as f64).min(c - 1.0);
                (c - h, c + h, 2 * half_width + 1)
            }
            FaultWindow::Period { points, fraction } => (
                (location_lags * (1.0 - fraction)).max(1.0),
                (location_lags * (1.0 + fraction)).max(1.0),
                points,
            ),
        };
        if points == 1 {
            return vec![0.5 * (lo + hi)];
        }
        let step = (hi - lo) / (points - 1) as f64;
        (0..points)
            .map(|i| {
                if i + 1 == points {
                    hi
                } else {
                    lo + i as f64 * step
                }
            })
            .collect()
    }

    fn check(&self) -> Result<()> {
        match *self {
            FaultWindow::Lags { .. } => Ok(()),
            FaultWindow::Period { points, fraction } => {
                if points < 2 {
                    return Err(FeatureError::BadConfig {
                        field: "fault_window.points",
                        value: points.to_string(),
                        reason: "at least 2 points",
                    });
                }
                if !(fraction > 0.0 && fraction < 1.0) {
                    return Err(FeatureError::BadConfig {
                        field: "fault_window.fraction",
                        value: fraction.to_string(),
                        reason: "the half-width fraction must lie in (0, 1)",
                    });
                }
                Ok(())
            }
        }
    }

    /// Largest lag touched for any f̂ ≥ `min_hz`.
    fn max_lag(&self, sample_rate_hz: f64, min_hz: f64) -> usize {
        let l = sample_rate_hz / (2.0 * min_hz);
        let hi = match *self {
            FaultWindow::Lags { half_width } => l.round() + half_width as f64,
            FaultWindow::Period { fraction, .. } => l * (1.0 + fraction),
        };
        hi.ceil() as usize
    }
}

/// Everything that defines a feature vector; stored in the classifier's model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureConfig {
    /// Windowing of long signals.
    pub window: WindowConfig,
    /// Supply-frequency estimation.
    pub freq: FreqConfig,
    /// AMI estimator of the Park modulus.
    pub ami: AmiConfig,
    /// Which AMI lags form the feature vector.
    pub fault_window: FaultWindow,
    /// The averaging of the supply's unbalance factor over windows for the voltage features
    /// (not written when default, so current-only model files stay as they were).
    #[serde(skip_serializing_if = "UnbalanceAverage::is_default")]
    pub voltage: UnbalanceAverage,
}

/// The fault-region AMI values of one window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AmiWindow {
    /// L = Fs / (2 f̂), lags (fractional).
    pub location_lags: f64,
    /// The lags sampled, in samples (integers unless the low-rate rule or
    /// [`FaultWindow::Period`] applies).
    pub lags: Vec<f64>,
    /// AMI of the Park modulus at `lags`, nats.
    pub values: Vec<f64>,
}

/// One window's feature record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowFeatures {
    /// Index of the window's first sample in the whole signal.
    pub start_sample: usize,
    /// Samples in the window.
    pub len_samples: usize,
    /// f̂ and the per-phase amplitude, phase and offset.
    pub supply: SupplyEstimate,
    /// Park-modulus statistics, unit of the currents.
    pub modulus: ModulusStats,
    /// Fault-region AMI.
    pub ami: AmiWindow,
    /// The 2f̂ component of the Park modulus, fitted coherently (at its alias if 2f̂ ≥ Fs/2).
    pub twice_supply: ToneFit,
    /// Negative vs positive sequence of the per-phase fits.
    pub sequence: SequenceComponents,
    /// Per-phase RMS imbalance, dimensionless.
    pub rms_imbalance: f64,
    /// Joint fit of the fundamental at f̂ and its harmonics ([`FreqConfig::harmonics`]):
    /// per-phase amplitudes, phases, THD and the residual after both are removed.
    #[serde(default)]
    pub harmonics: HarmonicFit,
    /// Fundamental and sequence phasors of that joint fit, with standard errors.
    #[serde(default)]
    pub phasors: SequencePhasors,
    /// The voltage features, when the window was extracted with the phase voltages
    /// ([`FeatureExtractor::window_with_voltages`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub voltage: Option<VoltageFeatures>,
}

/// Named, ordered sets of features for the classifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FeatureSet {
    /// The paper's features: the fault-region AMI values `ami_000`, `ami_001`, … in lag order.
    #[default]
    Ami,
    /// [`FeatureSet::Ami`] then `ripple_pp_rel`, `ripple_rms_rel`, `twice_f_rel`.
    AmiRipple,
    /// The physics features, in this order: `ripple_pp_rel`, `ripple_rms_rel`, `twice_f_rel`,
    /// `twice_f_z`, `neg_seq_ratio`, `neg_seq_re`, `neg_seq_im`, `rms_imbalance`.
    Physics,
    /// `supply_hz`, then [`FeatureSet::Physics`], then [`FeatureSet::Ami`].
    All,
    /// The residual of the negative-sequence current after the healthy motor's `Y₋ V₋` is
    /// removed, from the phase voltages ([`crate::VoltageFeatures`]): `dneg_rel`, `dneg_re`,
    /// `dneg_im`, `dneg_z`, `dneg_re_z`, `dneg_im_z`, `ripple_residual_rel`. Needs the voltages and the motor's
    /// circuit ([`FeatureExtractor::window_with_voltages`]).
    Voltage,
}

const PHYSICS: [&str; 8] = [
    "ripple_pp_rel",
    "ripple_rms_rel",
    "twice_f_rel",
    "twice_f_z",
    "neg_seq_ratio",
    "neg_seq_re",
    "neg_seq_im",
    "rms_imbalance",
];

impl FeatureSet {
    /// Whether the vector holds AMI values.
    pub fn uses_ami(&self) -> bool {
        !matches!(self, FeatureSet::Physics | FeatureSet::Voltage)
    }

    /// Whether the vector needs the phase voltages.
    pub fn uses_voltages(&self) -> bool {
        matches!(self, FeatureSet::Voltage)
    }

    /// Feature names in vector order, for AMI windows of `ami_len` values.
    pub fn names(&self, ami_len: usize) -> Vec<String> {
        let ami = (0..ami_len).map(|i| format!("ami_{i:03}"));
        let physics = PHYSICS.iter().map(|s| s.to_string());
        match self {
            FeatureSet::Ami => ami.collect(),
            FeatureSet::AmiRipple => ami.chain(physics.take(3)).collect(),
            FeatureSet::Physics => physics.collect(),
            FeatureSet::All => std::iter::once("supply_hz".to_string())
                .chain(physics)
                .chain(ami)
                .collect(),
            FeatureSet::Voltage => VOLTAGE_FEATURES.iter().map(|s| s.to_string()).collect(),
        }
    }
}

impl WindowFeatures {
    /// The physics features in [`FeatureSet::Physics`] order.
    pub fn physics(&self) -> [f64; 8] {
        let t = &self.twice_supply;
        let s = &self.sequence;
        [
            self.modulus.ripple_pp_rel(),
            self.modulus.ripple_rms_rel(),
            t.amplitude / self.modulus.mean,
            if t.amplitude_se > 0.0 {
                t.amplitude / t.amplitude_se
            } else {
                0.0
            },
            s.ratio,
            s.ratio * s.angle_rad.cos(),
            s.ratio * s.angle_rad.sin(),
            self.rms_imbalance,
        ]
    }

    /// The flat feature vector of `set`, matching [`FeatureSet::names`]; for
    /// [`FeatureSet::Voltage`] NaNs when the window has no voltage features.
    pub fn vector(&self, set: FeatureSet) -> Vec<f64> {
        let p = self.physics();
        let ami = self.ami.values.iter().copied();
        match set {
            FeatureSet::Ami => ami.collect(),
            FeatureSet::AmiRipple => ami.chain(p[..3].iter().copied()).collect(),
            FeatureSet::Physics => p.to_vec(),
            FeatureSet::All => std::iter::once(self.supply.frequency_hz)
                .chain(p)
                .chain(ami)
                .collect(),
            FeatureSet::Voltage => match &self.voltage {
                Some(v) => v.vector().to_vec(),
                None => vec![f64::NAN; VOLTAGE_FEATURES.len()],
            },
        }
    }
}

/// A validated feature extractor for one sample rate: build once, run on many windows.
#[derive(Debug, Clone)]
pub struct FeatureExtractor {
    cfg: FeatureConfig,
    sample_rate_hz: f64,
    len: usize,
    hop: usize,
    freq: FrequencyEstimator,
}

impl FeatureExtractor {
    /// Validates `cfg` at `sample_rate_hz`: window length and hop, the frequency range
    /// against the window, the AMI config, and that the window holds the largest lag the
    /// fault region can reach (at f̂ = `freq.min_hz`).
    pub fn new(cfg: &FeatureConfig, sample_rate_hz: f64) -> Result<Self> {
        check_sample_rate(sample_rate_hz)?;
        let len = cfg.window.length.samples(sample_rate_hz);
        let hop = cfg.window.hop.samples(sample_rate_hz);
        if hop == 0 {
            return Err(FeatureError::BadConfig {
                field: "window.hop",
                value: format!("{:?}", cfg.window.hop),
                reason: "the hop must be at least one sample",
            });
        }
        let freq = FrequencyEstimator::new(&cfg.freq, sample_rate_hz, len)?;
        cfg.ami.check()?;
        cfg.fault_window.check()?;
        cfg.voltage.check()?;
        let max_lag = cfg.fault_window.max_lag(sample_rate_hz, cfg.freq.min_hz) + 1;
        if max_lag + 1 >= len {
            return Err(FeatureError::TooShort {
                samples: len,
                needed: max_lag + 2,
                what: "a window holding the fault-region lags at the lowest searched frequency",
            });
        }
        Ok(FeatureExtractor {
            cfg: cfg.clone(),
            sample_rate_hz,
            len,
            hop,
            freq,
        })
    }

    /// The validated configuration.
    pub fn config(&self) -> &FeatureConfig {
        &self.cfg
    }

    /// How many whole windows `samples` consecutive samples hold (window i starts i hops in).
    pub(crate) fn window_count(&self, samples: usize) -> usize {
        if samples < self.len {
            0
        } else {
            (samples - self.len) / self.hop + 1
        }
    }

    /// Window length, samples.
    pub fn window_len(&self) -> usize {
        self.len
    }

    /// Hop between windows, samples.
    pub fn hop(&self) -> usize {
        self.hop
    }

    /// Feature names of `set` under this configuration.
    pub fn names(&self, set: FeatureSet) -> Vec<String> {
        set.names(self.cfg.fault_window.len())
    }

    /// Features of one window; the phases must be exactly [`Self::window_len`] samples.
    pub fn window(&self, phases: [&[f64]; 3]) -> Result<WindowFeatures> {
        check_phases(phases)?;
        self.window_at(phases, 0, true)
    }

    /// The fault-region AMI values: lags and AMI (nats) interpolated between integer lags.
    fn ami_window(
        &self,
        modulus: &[f64],
        location_lags: f64,
        stats: &ModulusStats,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let lags = self.cfg.fault_window.lags(location_lags);
        let lo = lags.iter().fold(f64::INFINITY, |a, &b| a.min(b)).floor() as usize;
        let hi = lags.iter().fold(0.0f64, |a, &b| a.max(b)).ceil() as usize;
        let binned = Binned::with_extrema(modulus, &self.cfg.ami, stats.min, stats.max)?;
        let curve = binned.at_lags(lo..=hi)?;
        let values = lags
            .iter()
            .map(|&l| {
                let i = (l.floor() as usize - lo).min(curve.len() - 1);
                let frac = l - l.floor();
                match curve.get(i + 1) {
                    Some(&next) if frac > 0.0 => curve[i] + frac * (next - curve[i]),
                    _ => curve[i],
                }
            })
            .collect();
        Ok((lags, values))
    }

    /// Features of one window whose phases are checked (equal lengths, finite).
    fn window_at(
        &self,
        phases: [&[f64]; 3],
        start_sample: usize,
        with_ami: bool,
    ) -> Result<WindowFeatures> {
        // The callers checked the phases (equal lengths, finite) once for all windows.
        let n = phases[0].len();
        let (supply, harmonics, phasors, sq_dev) = self.freq.estimate_window_valid(phases)?;
        let fs = self.sample_rate_hz;
        // Park writes every entry.
        let mut modulus = take_f64_len(n);
        let (sum, min, max) =
            park_modulus_sum_unchecked(phases[0], phases[1], phases[2], &mut modulus);
        let (stats, sum_sq_dev) = ModulusStats::of_parts(&modulus, sum, min, max);

        let location_lags = fs / (2.0 * supply.frequency_hz);
        let (lags, values) = if with_ami {
            self.ami_window(&modulus, location_lags, &stats)?
        } else {
            (Vec::new(), Vec::new())
        };

        // The ripple sits at 2f̂; above Nyquist it aliases. Keep the fit resolvable.
        let bin_hz = fs / n as f64;
        let alias = {
            let f2 = (2.0 * supply.frequency_hz) % fs;
            if f2 > 0.5 * fs {
                fs - f2
            } else {
                f2
            }
        };
        let f_fit = alias.clamp(2.0 * bin_hz, 0.5 * fs - 2.0 * bin_hz);
        // fit_tone(&modulus, fs, f_fit) with the mean and the sum of squared deviations the
        // statistics computed (the same expressions, the same bits).
        check_finite("series", &modulus)?;
        let mut centred = take_f64();
        centred.extend(modulus.iter().map(|v| v - stats.mean));
        let twice_supply = fit_centred(&centred, fs, f_fit, stats.mean, sum_sq_dev);
        give_f64(centred);
        give_f64(modulus);

        Ok(WindowFeatures {
            start_sample,
            len_samples: n,
            supply,
            modulus: stats,
            ami: AmiWindow {
                location_lags,
                lags,
                values,
            },
            twice_supply,
            sequence: sequence_components(&supply.phases),
            rms_imbalance: match sq_dev {
                Some(sq_dev) => rms_imbalance_of(sq_dev, phases)?,
                None => rms_imbalance_valid(phases)?,
            },
            harmonics,
            phasors,
            voltage: None,
        })
    }

    /// Adds the voltage features to a window extracted from the currents: the voltages
    /// (checked: same length, finite) fitted at the window's f̂.
    fn add_voltages(
        &self,
        w: &mut WindowFeatures,
        voltages: [&[f64]; 3],
        circuit: &NegativeSequenceCircuit,
    ) -> Result<()> {
        let f = w.supply.frequency_hz;
        let v = crate::harmonics::sequence_phasors(
            voltages,
            self.sample_rate_hz,
            f,
            &self.cfg.freq.harmonics,
        )?;
        for (signal, p) in [("voltages", &v.positive), ("currents", &w.phasors.positive)] {
            if !(p.magnitude > 3.0 * p.magnitude_se && p.magnitude.is_finite()) {
                return Err(FeatureError::NoPositiveSequence {
                    signal,
                    frequency_hz: f,
                });
            }
        }
        let vf = voltage_features(&w.phasors, &v, &w.twice_supply, w.modulus.mean, circuit);
        let values = vf.vector();
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(FeatureError::VoltageFeatureNotFinite {
                feature: VOLTAGE_FEATURES[k],
                value: values[k],
            });
        }
        w.voltage = Some(vf);
        Ok(())
    }

    /// Features of one window with the phase voltages `va, vb, vc` (same samples as the
    /// currents): [`Self::window`] plus [`WindowFeatures::voltage`] against `circuit`. The
    /// AMI is computed too; [`Self::windows_with_voltages`] skips it for sets without it.
    pub fn window_with_voltages(
        &self,
        phases: [&[f64]; 3],
        voltages: [&[f64]; 3],
        circuit: &NegativeSequenceCircuit,
    ) -> Result<WindowFeatures> {
        check_phases(phases)?;
        check_voltages(phases[0].len(), voltages)?;
        circuit.check()?;
        let mut w = self.window_at(phases, 0, true)?;
        self.add_voltages(&mut w, voltages, circuit)?;
        Ok(w)
    }

    /// Every whole window of the currents and voltages (as [`Self::windows_for`]), each with
    /// its voltage features against `circuit`, in parallel; the supply's unbalance factor
    /// is then averaged over windows in order ([`FeatureConfig::voltage`], `docs/design.md`
    /// §9.5), as a [`WindowStream`] does.
    pub fn windows_with_voltages<'a>(
        &self,
        phases: [&'a [f64]; 3],
        voltages: [&'a [f64]; 3],
        circuit: &NegativeSequenceCircuit,
        set: FeatureSet,
    ) -> Result<Vec<WindowFeatures>> {
        let total = check_phases(phases)?;
        check_voltages(total, voltages)?;
        circuit.check()?;
        let count = self.window_count(total);
        (0..count)
            .into_par_iter()
            .map(|i| {
                let s = i * self.hop;
                let mut w = self.window_at(span(phases, s, self.len), s, set.uses_ami())?;
                self.add_voltages(&mut w, span(voltages, s, self.len), circuit)?;
                Ok(w)
            })
            .collect::<Result<Vec<_>>>()
            .map(|mut windows| {
                let mut tracker = self.unbalance_tracker();
                for w in &mut windows {
                    tracker.apply_window(w, circuit);
                }
                windows
            })
    }

    /// The running average of the unbalance factor for this extractor's windows.
    pub(crate) fn unbalance_tracker(&self) -> UnbalanceTracker {
        UnbalanceTracker::new(self.cfg.voltage, self.len, self.hop)
    }

    /// [`Self::window_checked`] with the voltages (checked by the caller) and `circuit`
    /// (checked).
    pub(crate) fn window_checked_with_voltages(
        &self,
        phases: [&[f64]; 3],
        voltages: [&[f64]; 3],
        circuit: &NegativeSequenceCircuit,
        start_sample: usize,
        with_ami: bool,
    ) -> Result<WindowFeatures> {
        let mut w = self.window_at(phases, start_sample, with_ami)?;
        self.add_voltages(&mut w, voltages, circuit)?;
        Ok(w)
    }

    /// Cuts three equally long phases into windows (start = i·hop, only whole windows; a
    /// tail shorter than a window is dropped) and extracts every window, in parallel.
    /// Returns an empty vector when the signal is shorter than one window.
    pub fn windows(&self, phases: [&[f64]; 3]) -> Result<Vec<WindowFeatures>> {
        self.windows_with(phases, true)
    }

    /// Like [`windows`](Self::windows), computing only what the feature vector of `set`
    /// needs: without AMI features ([`FeatureSet::uses_ami`] false) the AMI window, the
    /// costliest part, is skipped and left empty (its `location_lags` is still set).
    pub fn windows_for(&self, phases: [&[f64]; 3], set: FeatureSet) -> Result<Vec<WindowFeatures>> {
        self.windows_with(phases, set.uses_ami())
    }

    fn windows_with(&self, phases: [&[f64]; 3], with_ami: bool) -> Result<Vec<WindowFeatures>> {
        self.windows_offset(phases, 0, with_ami)
    }

    /// The whole windows of `phases`, whose first sample is sample `offset` of the signal
    /// (window starts stay on multiples of the hop when `offset` is one).
    fn windows_offset(
        &self,
        phases: [&[f64]; 3],
        offset: usize,
        with_ami: bool,
    ) -> Result<Vec<WindowFeatures>> {
        let total = check_phases(phases)?;
        let count = self.window_count(total);
        (0..count)
            .into_par_iter()
            .map(|i| {
                let s = i * self.hop;
                self.window_at(span(phases, s, self.len), offset + s, with_ami)
            })
            .collect()
    }

    /// A [`WindowStream`] with (a copy of) this extractor, computing what `set` needs.
    pub fn stream(&self, set: FeatureSet) -> WindowStream {
        WindowStream::new(self.clone(), set)
    }

    /// Features of one window whose phases the caller checked (equal lengths, finite),
    /// starting at sample `start_sample` of the signal.
    pub(crate) fn window_checked(
        &self,
        phases: [&[f64]; 3],
        start_sample: usize,
        with_ami: bool,
    ) -> Result<WindowFeatures> {
        self.window_at(phases, start_sample, with_ami)
    }
}

/// Features of one window of any length (the window config's length is ignored).
///
/// Convenience for single windows; use [`FeatureExtractor`] for many.
pub fn extract_window(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    cfg: &FeatureConfig,
) -> Result<WindowFeatures> {
    let mut cfg = cfg.clone();
    cfg.window.length = Span::Samples(phases[0].len());
    FeatureExtractor::new(&cfg, sample_rate_hz)?.window(phases)
}

/// Features of every window of a long signal (see [`FeatureExtractor::windows`]).
pub fn extract_windows(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    cfg: &FeatureConfig,
) -> Result<Vec<WindowFeatures>> {
    FeatureExtractor::new(cfg, sample_rate_hz)?.windows(phases)
}

/// Checks that the three voltages have the currents' `len` samples and are finite.
fn check_voltages(len: usize, voltages: [&[f64]; 3]) -> Result<()> {
    let [a, b, c] = voltages;
    if a.len() != len || b.len() != len || c.len() != len {
        return Err(FeatureError::VoltageLengthMismatch {
            currents: len,
            va: a.len(),
            vb: b.len(),
            vc: c.len(),
        });
    }
    check_finite("va", a)?;
    check_finite("vb", b)?;
    check_finite("vc", c)
}

/// Samples `at..at + len` of each of three signals.
pub(crate) fn span(x: [&[f64]; 3], at: usize, len: usize) -> [&[f64]; 3] {
    x.map(|p| &p[at..at + len])
}
