//! Summary ("physics") features: Park-modulus ripple, its coherent 2f component, negative
//! sequence, RMS imbalance.

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, FeatureError, Result};
use crate::freq::PhaseFit;
use crate::sinefit::{dft_sums, Gram};

/// A sinusoid fitted by least squares at a known frequency, with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ToneFit {
    /// Fitted frequency, Hz.
    pub frequency_hz: f64,
    /// Peak amplitude, unit of the series.
    pub amplitude: f64,
    /// Phase at the first sample, rad: x ≈ offset + amplitude·cos(2π f n/Fs + phase_rad).
    pub phase_rad: f64,
    /// Fitted offset, unit of the series.
    pub offset: f64,
    /// Standard error of `amplitude` from the residual variance, assuming white residuals:
    /// √(σ̂² uᵀM⁻¹u) with u the unit vector along (a, b) and σ̂² = RSS/(N − 3). About
    /// σ̂·√(2/N) for many periods. Meaningful when `amplitude` is several times larger
    /// (a pure-noise amplitude is Rayleigh distributed, not Gaussian).
    pub amplitude_se: f64,
}

/// Least-squares fit of offset + sinusoid at the known `frequency_hz` to `series`.
///
/// Near-optimal for a sinusoid in white noise (it is the maximum-likelihood estimate of
/// amplitude and phase when the frequency is known). Errors: non-finite samples, a bad
/// sample rate, fewer than 4 samples, or a frequency outside (0, Fs/2).
pub fn fit_tone(series: &[f64], sample_rate_hz: f64, frequency_hz: f64) -> Result<ToneFit> {
    crate::error::check_sample_rate(sample_rate_hz)?;
    check_finite("series", series)?;
    let n = series.len();
    if n < 4 {
        return Err(FeatureError::TooShort {
            samples: n,
            needed: 4,
            what: "a three-parameter sinusoid fit with a residual",
        });
    }
    if !(frequency_hz > 0.0 && frequency_hz < 0.5 * sample_rate_hz) {
        return Err(FeatureError::BadConfig {
            field: "frequency_hz",
            value: frequency_hz.to_string(),
            reason: "the tone must lie strictly between 0 and Nyquist",
        });
    }
    let mean = series.iter().sum::<f64>() / n as f64;
    let centred: Vec<f64> = series.iter().map(|v| v - mean).collect();
    let total: f64 = centred.iter().map(|v| v * v).sum();
    Ok(fit_centred(
        &centred,
        sample_rate_hz,
        frequency_hz,
        mean,
        total,
    ))
}

/// [`fit_tone`] of `series` − `mean` (`centred`, at least 4 samples, a frequency in (0, Fs/2)),
/// whose sum of squares is `total`.
pub(crate) fn fit_centred(
    centred: &[f64],
    sample_rate_hz: f64,
    frequency_hz: f64,
    mean: f64,
    total: f64,
) -> ToneFit {
    let n = centred.len();
    let w = 2.0 * PI * frequency_hz / sample_rate_hz;
    let [[(sxc, sxs)]] = dft_sums([centred], [w]);
    let fit = Gram::new(w, n).solve(0.0, sxc, sxs, true);
    let sigma2 = (total - fit.energy).max(0.0) / (n - 3) as f64;
    let amp = fit.amplitude();
    let [vaa, vab, vbb] = fit.cov_unit;
    let var_amp = if amp > 0.0 {
        let (ua, ub) = (fit.cos / amp, fit.sin / amp);
        sigma2 * (ua * ua * vaa + 2.0 * ua * ub * vab + ub * ub * vbb)
    } else {
        sigma2 * 0.5 * (vaa + vbb)
    };
    ToneFit {
        frequency_hz,
        amplitude: amp,
        phase_rad: fit.phase(),
        offset: mean + fit.offset,
        amplitude_se: var_amp.max(0.0).sqrt(),
    }
}

/// Symmetrical components of the fundamental, from the per-phase phasors A_k e^{jφ_k}.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SequenceComponents {
    /// |I1|, positive-sequence peak amplitude, unit of the currents.
    pub positive: f64,
    /// |I2|, negative-sequence peak amplitude, unit of the currents.
    pub negative: f64,
    /// |I2| / |I1| (dimensionless; 0 for a balanced a-b-c set).
    pub ratio: f64,
    /// arg(I2 / I1), rad, in (−π, π].
    pub angle_rad: f64,
}

/// Positive and negative sequence of three phasors (a-b-c order: b lags a by 120°).
///
/// I1 = (Ia + α Ib + α² Ic)/3, I2 = (Ia + α² Ib + α Ic)/3, α = e^{j2π/3}. Reversed phase
/// order makes I1 ≈ 0 and the ratio large: check the channel mapping then.
pub fn sequence_components(phases: &[PhaseFit; 3]) -> SequenceComponents {
    let ph = phases.map(|p| Complex64::from_polar(p.amplitude, p.phase_rad));
    let rot = |z: Complex64, ang: f64| z * Complex64::from_polar(1.0, ang);
    let a = 2.0 * PI / 3.0;
    let i1 = (ph[0] + rot(ph[1], a) + rot(ph[2], 2.0 * a)) / 3.0;
    let i2 = (ph[0] + rot(ph[1], 2.0 * a) + rot(ph[2], a)) / 3.0;
    let (p, q) = (i1.norm(), i2.norm());
    SequenceComponents {
        positive: p,
        negative: q,
        ratio: if p > 0.0 { q / p } else { f64::INFINITY },
        angle_rad: (i2.arg() - i1.arg() + PI).rem_euclid(2.0 * PI) - PI,
    }
}

/// Per-phase RMS imbalance: max_k |RMS_k − mean RMS| / mean RMS, RMS of the mean-removed
/// samples (so sensor offsets do not count). Dimensionless; 0 when balanced.
pub fn rms_imbalance(phases: [&[f64]; 3]) -> Result<f64> {
    crate::error::check_phases(phases)?;
    rms_imbalance_valid(phases)
}

/// [`rms_imbalance`] on phases already checked (equal lengths, finite).
pub(crate) fn rms_imbalance_valid(phases: [&[f64]; 3]) -> Result<f64> {
    let n = phases[0].len();
    if n == 0 {
        return Err(FeatureError::TooShort {
            samples: 0,
            needed: 1,
            what: "RMS of a phase",
        });
    }
    let m = crate::sums::sum3(phases, |_, v| v).map(|s| s / n as f64);
    let sq_dev = crate::sums::sum3(phases, |k, v| (v - m[k]) * (v - m[k]));
    rms_imbalance_of(sq_dev, phases)
}

/// [`rms_imbalance`] from the per-phase sums of squared deviations from the mean,
/// Σ (x − x̄)², of phases already checked (equal lengths, finite, non-empty).
pub(crate) fn rms_imbalance_of(sq_dev: [f64; 3], phases: [&[f64]; 3]) -> Result<f64> {
    let n = phases[0].len();
    let rms = sq_dev.map(|s| (s / n as f64).sqrt());
    let mean = rms.iter().sum::<f64>() / 3.0;
    if mean == 0.0 {
        return Err(FeatureError::ConstantSignal {
            signal: "ia, ib and ic",
            value: phases[0].first().copied().unwrap_or(0.0),
        });
    }
    Ok(rms.iter().map(|r| (r - mean).abs()).fold(0.0, f64::max) / mean)
}

/// Statistics of the Park modulus over a window, unit of the currents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModulusStats {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (population, 1/N).
    pub std: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl ModulusStats {
    /// Statistics of a non-empty series whose sum (in index order from −0.0), minimum and
    /// maximum are known, and its sum of squared deviations from the mean (in index order).
    pub(crate) fn of_parts(x: &[f64], sum: f64, min: f64, max: f64) -> (Self, f64) {
        let n = x.len() as f64;
        let mean = sum / n;
        let ss = x.iter().fold(-0.0f64, |s, &v| s + (v - mean) * (v - mean));
        let stats = ModulusStats {
            mean,
            std: (ss / n).sqrt(),
            min,
            max,
        };
        (stats, ss)
    }

    /// Peak-to-peak ripple over the mean, (max − min)/mean.
    pub fn ripple_pp_rel(&self) -> f64 {
        (self.max - self.min) / self.mean
    }

    /// RMS ripple over the mean, std/mean.
    pub fn ripple_rms_rel(&self) -> f64 {
        self.std / self.mean
    }
}
