//! Supply-frequency estimation over the three phases (eq. 6–9).

use std::cell::RefCell;
use std::f64::consts::PI;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use serde::{Deserialize, Serialize};

use crate::error::{check_phases, check_sample_rate, FeatureError, Result};
use crate::harmonics::{HarmonicFit, HarmonicOrders, JointFit, SequencePhasors};
use crate::park::{INV_SQRT_2, INV_SQRT_6, SQRT_2_3};
use crate::sinefit::{dft_sums, Gram};
use crate::sums::{give_f64, take_f64_len};

/// 1/√3.
const INV_SQRT_3: f64 = 0.577_350_269_189_625_8;

/// Fewest periods of the lowest searched frequency a window must span.
///
/// Below two periods the sinusoid and its negative-frequency image overlap within one DFT
/// bin of DC, the Gram matrix of {1, cos, sin} becomes ill conditioned, and the coarse FFT
/// peak no longer sits next to the maximum of J.
pub const MIN_PERIODS: f64 = 2.0;

/// How the maximum of J(ω) is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FreqMethod {
    /// FFT coarse search over the Park vector's spectrum at ±f, Candan's interpolator, then
    /// Newton steps on the exact J (default; ~100× cheaper than the grid).
    #[default]
    Fast,
    /// The paper's "simple search": J on `grid_points` evenly spaced frequencies from
    /// `min_hz` to `max_hz`, the best one wins (the reference implementation).
    Grid,
}

/// Configuration of the supply-frequency estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreqConfig {
    /// Lowest searched supply frequency, Hz (default 20).
    pub min_hz: f64,
    /// Highest searched supply frequency, Hz (default 60).
    pub max_hz: f64,
    /// Search method (default [`FreqMethod::Fast`]).
    pub method: FreqMethod,
    /// Grid points for [`FreqMethod::Grid`] (default 5000, at least 2).
    pub grid_points: usize,
    /// Fit a DC offset per phase together with the sinusoid (default true).
    ///
    /// With `false` the model is the paper's G(ω) = [g, g*] (eq. 8) and a sensor offset leaks
    /// into J near DC; with `true` the basis is {1, cos, sin}, the estimate is the exact
    /// maximum-likelihood one for a sinusoid plus offset in white noise, and the offset is
    /// reported. Removing the mean first is not the same: a window holding a non-integer
    /// number of periods has a non-zero mean of its own, which the subtraction would distort.
    pub fit_offset: bool,
    /// Harmonic orders fitted together with the fundamental for
    /// [`PhaseFit::harmonic_residual_rms`] and [`HarmonicFit`] (default 2..=15). They do not
    /// enter f̂ nor the single-tone fit; left out of the serialised form when default.
    #[serde(skip_serializing_if = "HarmonicOrders::is_default")]
    pub harmonics: HarmonicOrders,
}

impl Default for FreqConfig {
    fn default() -> Self {
        FreqConfig {
            min_hz: 20.0,
            max_hz: 60.0,
            method: FreqMethod::Fast,
            grid_points: 5000,
            fit_offset: true,
            harmonics: HarmonicOrders::default(),
        }
    }
}

/// Least-squares fit of one phase at the estimated frequency:
/// x\[n\] ≈ `offset` + `amplitude`·cos(2π f̂ n / Fs + `phase_rad`), n = 0 at the window's first
/// sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseFit {
    /// Peak amplitude, unit of the input (A).
    pub amplitude: f64,
    /// Phase angle at the window's first sample, rad, in (−π, π].
    pub phase_rad: f64,
    /// DC offset, unit of the input (0 when `fit_offset` is false).
    pub offset: f64,
    /// RMS of the residual after the fit, unit of the input.
    pub residual_rms: f64,
    /// RMS of the residual after a joint fit of the fundamental at f̂ and the configured
    /// harmonics ([`FreqConfig::harmonics`]) is removed, unit of the input. A real supply's
    /// 5th/7th/11th/13th harmonics count in `residual_rms` but not here; compare it with the
    /// fundamental to judge whether a window is readable.
    #[serde(default)]
    pub harmonic_residual_rms: f64,
}

/// Where f̂ lies relative to the searched range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RangeEdge {
    /// f̂ is an interior maximum of J (default).
    #[default]
    Inside,
    /// f̂ lies within one coarse bin (Fs/N) of `min_hz` and J still rises below it: the
    /// maximum is on or beyond the lower bound, f̂ is clipped.
    Min,
    /// f̂ lies within one coarse bin (Fs/N) of `max_hz` and J still rises above it: the
    /// maximum is on or beyond the upper bound, f̂ is clipped (e.g. 60.000 Hz read for a
    /// 60.03 Hz supply with `max_hz` = 60).
    Max,
}

/// The supply-frequency estimate of one window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupplyEstimate {
    /// Estimated supply frequency f̂, Hz.
    pub frequency_hz: f64,
    /// Per-phase fits at f̂ (a, b, c).
    pub phases: [PhaseFit; 3],
    /// J(ω̂) = (1/3) Σ_k x_kᵀ P x_k: mean projected energy per phase, unit² (summed over
    /// samples; the mean-removed part when `fit_offset` is true).
    pub cost: f64,
    /// Whether f̂ is clipped at an end of the search range: within one coarse bin of the
    /// bound with J(f̂ + 10⁻³ bin outward) > J(f̂). Refuse a clipped estimate, or widen the range.
    #[serde(default)]
    pub range_edge: RangeEdge,
}

impl SupplyEstimate {
    /// True when f̂ is clipped at `min_hz` or `max_hz` (see [`RangeEdge`]).
    pub fn at_range_edge(&self) -> bool {
        self.range_edge != RangeEdge::Inside
    }
}

/// A validated supply-frequency estimator for windows of one length at one sample rate.
///
/// Construct once (validates the configuration, plans the FFT), use for many windows; it is
/// `Send + Sync`, so windows can be estimated in parallel.
#[derive(Clone)]
pub struct FrequencyEstimator {
    cfg: FreqConfig,
    sample_rate_hz: f64,
    len: usize,
    /// The complex FFT of a window (the coarse search).
    fft: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for FrequencyEstimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrequencyEstimator")
            .field("cfg", &self.cfg)
            .field("sample_rate_hz", &self.sample_rate_hz)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

/// Highest admissible search bound at `fs` for `len` samples: Nyquist less two bins.
pub(crate) fn upper_limit_hz(fs: f64, len: usize) -> f64 {
    0.5 * fs - MIN_PERIODS * fs / len as f64
}

impl FrequencyEstimator {
    /// Validates `cfg` for windows of `len` samples at `sample_rate_hz`.
    ///
    /// Errors: bad sample rate; a range that is empty, not finite, or reaches DC or Nyquist
    /// less two bins; a window spanning fewer than [`MIN_PERIODS`] periods of `min_hz`;
    /// `grid_points < 2`.
    pub fn new(cfg: &FreqConfig, sample_rate_hz: f64, len: usize) -> Result<Self> {
        check_sample_rate(sample_rate_hz)?;
        let periods = len as f64 * cfg.min_hz / sample_rate_hz;
        let limit_hz = upper_limit_hz(sample_rate_hz, len.max(1));
        if !(cfg.min_hz.is_finite() && cfg.max_hz.is_finite())
            || cfg.min_hz <= 0.0
            || cfg.max_hz <= cfg.min_hz
            || cfg.max_hz > limit_hz
        {
            // A too-short window also shrinks the limit: report the cause that applies.
            if cfg.min_hz > 0.0 && cfg.min_hz.is_finite() && periods < MIN_PERIODS {
                return Err(too_short(len, sample_rate_hz, cfg.min_hz, periods));
            }
            return Err(FeatureError::BadFrequencyRange {
                min_hz: cfg.min_hz,
                max_hz: cfg.max_hz,
                sample_rate_hz,
                limit_hz,
            });
        }
        if periods < MIN_PERIODS {
            return Err(too_short(len, sample_rate_hz, cfg.min_hz, periods));
        }
        cfg.harmonics.check()?;
        if cfg.grid_points < 2 {
            return Err(FeatureError::BadConfig {
                field: "freq.grid_points",
                value: cfg.grid_points.to_string(),
                reason: "the grid needs at least 2 points",
            });
        }
        let fft = FftPlanner::<f64>::new().plan_fft_forward(len.max(1));
        Ok(FrequencyEstimator {
            cfg: cfg.clone(),
            sample_rate_hz,
            len,
            fft,
        })
    }

    /// The validated configuration.
    pub fn config(&self) -> &FreqConfig {
        &self.cfg
    }

    /// Window length in samples this estimator accepts.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a valid estimator has a window of at least a few samples.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Estimates f̂ and the per-phase fits with the configured method.
    pub fn estimate(&self, phases: [&[f64]; 3]) -> Result<SupplyEstimate> {
        check_phases(phases)?;
        self.estimate_valid(phases)
    }

    /// [`estimate`](Self::estimate) on phases already checked (equal lengths, finite).
    pub(crate) fn estimate_valid(&self, phases: [&[f64]; 3]) -> Result<SupplyEstimate> {
        Ok(self.estimate_full_valid(phases)?.0)
    }

    /// f̂ with the per-phase fits, the joint harmonic fit at f̂ ([`FreqConfig::harmonics`])
    /// and the sequence phasors of that fit with their standard errors.
    pub fn estimate_harmonics(
        &self,
        phases: [&[f64]; 3],
    ) -> Result<(SupplyEstimate, HarmonicFit, SequencePhasors)> {
        check_phases(phases)?;
        self.estimate_full_valid(phases)
    }

    /// [`estimate_harmonics`](Self::estimate_harmonics) on phases already checked.
    pub(crate) fn estimate_full_valid(
        &self,
        phases: [&[f64]; 3],
    ) -> Result<(SupplyEstimate, HarmonicFit, SequencePhasors)> {
        let (est, harmonics, phasors, _) = self.estimate_window_valid(phases)?;
        Ok((est, harmonics, phasors))
    }

    /// [`estimate_full_valid`](Self::estimate_full_valid), and with `fit_offset` the
    /// per-phase sums of squared deviations from the mean, Σ (x − x̄)², that the fit computed
    /// (`None` without the offset fit).
    pub(crate) fn estimate_window_valid(
        &self,
        phases: [&[f64]; 3],
    ) -> Result<(
        SupplyEstimate,
        HarmonicFit,
        SequencePhasors,
        Option<[f64; 3]>,
    )> {
        let p = self.prepare_valid(phases)?;
        let w = match self.cfg.method {
            FreqMethod::Fast => self.fast(&p)?,
            FreqMethod::Grid => self.grid(&p),
        };
        let (est, harmonics, phasors, totals) = self.conclude_totals(&p, w)?;
        Ok((
            est,
            harmonics,
            phasors,
            self.cfg.fit_offset.then_some(totals),
        ))
    }

    /// The estimate at the maximiser `w`: fits, range edge, harmonics.
    fn conclude(
        &self,
        p: &Prepared<'_>,
        w: f64,
    ) -> Result<(SupplyEstimate, HarmonicFit, SequencePhasors)> {
        let (est, harmonics, phasors, _) = self.conclude_totals(p, w)?;
        Ok((est, harmonics, phasors))
    }

    /// [`conclude`](Self::conclude) and Σx² of the fitted series.
    fn conclude_totals(
        &self,
        p: &Prepared<'_>,
        w: f64,
    ) -> Result<(SupplyEstimate, HarmonicFit, SequencePhasors, [f64; 3])> {
        let (mut est, joint, totals) = p.finish(w, self.sample_rate_hz, &self.cfg.harmonics)?;
        est.range_edge = self.range_edge(p, w, est.cost);
        Ok((est, joint.harmonics(), joint.phasors(), totals))
    }

    fn range_edge(&self, p: &Prepared<'_>, w: f64, cost: f64) -> RangeEdge {
        let bin = 2.0 * PI / self.len as f64;
        let (w_lo, w_hi) = (self.omega(self.cfg.min_hz), self.omega(self.cfg.max_hz));
        let step = 1e-3 * bin;
        if w - w_lo <= bin && p.cost_many([w - step])[0] > cost {
            RangeEdge::Min
        } else if w_hi - w <= bin && p.cost_many([w + step])[0] > cost {
            RangeEdge::Max
        } else {
            RangeEdge::Inside
        }
    }

    /// The cost J at `frequency_hz`: (1/3) Σ_k x_kᵀ P(ω) x_k (eq. 6), unit² summed over samples.
    pub fn cost(&self, phases: [&[f64]; 3], frequency_hz: f64) -> Result<f64> {
        let p = self.prepare(phases)?;
        let w = self.omega(frequency_hz);
        Ok(p.cost_many([w])[0])
    }

    /// The fast path: FFT coarse search, Candan interpolation, Newton refinement on J.
    pub fn estimate_fast(&self, phases: [&[f64]; 3]) -> Result<SupplyEstimate> {
        let p = self.prepare(phases)?;
        let w = self.fast(&p)?;
        Ok(self.conclude(&p, w)?.0)
    }

    /// The maximiser ω̂ of J by the fast path.
    fn fast(&self, p: &Prepared<'_>) -> Result<f64> {
        let n = self.len;
        let bin = 2.0 * PI / n as f64;
        let (w_lo, w_hi) = (self.omega(self.cfg.min_hz), self.omega(self.cfg.max_hz));

        // Coarse: the bin of the range (one bin of slack each side) with the most power of
        // the centred phases' Park vector at ±f, |P[k]|² + |P[N−k]|², plus 2|Z[k]|² of their
        // zero sequence when it carries any: together twice Σ_phases |X[k]|² (docs/design.md
        // §3.5).
        let (spectrum, zero) = self.park_spectrum(p);
        let s = &spectrum[..];
        let z = zero.as_deref();
        let at = |k: usize| s[k % n];
        let k_lo = ((w_lo / bin).floor() as usize).max(1);
        let k_hi = ((w_hi / bin).ceil() as usize).min(n / 2 - 1);
        let power = |k: usize| {
            at(k).norm_sqr() + at(n - k).norm_sqr() + z.map_or(0.0, |z| 2.0 * z[k].norm_sqr())
        };
        let mut k_best = k_lo;
        let mut p_best = f64::NEG_INFINITY;
        for k in k_lo..=k_hi {
            let pk = power(k);
            if pk > p_best {
                p_best = pk;
                k_best = k;
            }
        }
        // Candan (2011): Jacobsen's estimator with the tan(π/N)/(π/N) bias correction, on
        // the positive-sequence peak at +f, the negative-sequence one at −f (its bins
        // mirrored) and the zero sequence's, weighted by their peak power.
        let corr = (PI / n as f64).tan() / (PI / n as f64);
        let (mut num, mut den) = (0.0, 0.0);
        let k = k_best;
        let peaks = [
            Some((at(k - 1), at(k), at(k + 1), 1.0)),
            Some((at(n - k + 1), at(n - k), at(n - k - 1), 1.0)),
            z.map(|z| (z[k - 1], z[k], z[k + 1], 2.0)),
        ];
        for (xm, x0, xp, share) in peaks.into_iter().flatten() {
            let d = 2.0 * x0 - xm - xp;
            if d.norm_sqr() > 0.0 {
                let delta = corr * ((xm - xp) / d).re;
                let wgt = share * x0.norm_sqr();
                num += wgt * delta.clamp(-1.0, 1.0);
                den += wgt;
            }
        }
        give_c64(spectrum);
        if let Some(z) = zero {
            give_c64(z);
        }
        let delta = if den > 0.0 { num / den } else { 0.0 };
        let w0 = ((k_best as f64 + delta) * bin).clamp(w_lo, w_hi);

        // Newton on the exact J with central differences, safeguarded: uphill steps of a
        // quarter bin where J is not concave, steps capped at half a bin, best point kept.
        // Central differences with a small step: their bias h^2 J'''/(6 J'') does not vanish
        // at the maximum near DC, where the negative-frequency image makes J asymmetric, so
        // h starts at 1e-3 bin (bias ~1e-7 bin) and follows the Newton step down to 1e-4 bin;
        // round-off stays ~1e-13 bin.
        let mut h = 1e-3 * bin;
        let mut w = w0;
        let mut best = (f64::NEG_INFINITY, w0);
        for _ in 0..12 {
            let [jm, j0, jp] = p.cost_many([w - h, w, w + h]);
            if j0 > best.0 {
                best = (j0, w);
            }
            let d1 = (jp - jm) / (2.0 * h);
            let d2 = (jp - 2.0 * j0 + jm) / (h * h);
            let step = if d2 < 0.0 {
                (-d1 / d2).clamp(-0.5 * bin, 0.5 * bin)
            } else {
                0.25 * bin * d1.signum()
            };
            let next = (w + step).clamp(w_lo, w_hi);
            let moved = (next - w).abs();
            w = next;
            // Newton converges quadratically: after a step of 1e-4 bin the remaining error
            // is of order 1e-8 bin, far below the Cramer-Rao spread at any realistic SNR.
            if moved < 1e-4 * bin {
                break;
            }
            h = moved.clamp(1e-4 * bin, 1e-3 * bin);
        }
        let [jw] = p.cost_many([w]);
        Ok(if jw >= best.0 { w } else { best.1 })
    }

    /// The reference: J on the configured grid, the best grid point wins (no polishing).
    pub fn estimate_grid(&self, phases: [&[f64]; 3]) -> Result<SupplyEstimate> {
        let p = self.prepare(phases)?;
        let w = self.grid(&p);
        Ok(self.conclude(&p, w)?.0)
    }

    /// The maximiser ω̂ of J on the grid.
    fn grid(&self, p: &Prepared<'_>) -> f64 {
        let (w_lo, w_hi) = (self.omega(self.cfg.min_hz), self.omega(self.cfg.max_hz));
        let g = self.cfg.grid_points;
        let step = (w_hi - w_lo) / (g - 1) as f64;
        let at = |i: usize| {
            if i + 1 == g {
                w_hi
            } else {
                w_lo + i as f64 * step
            }
        };
        let mut best = (f64::NEG_INFINITY, w_lo);
        let mut i = 0;
        // Four frequencies per pass over the data: independent dependency chains.
        while i < g {
            let ws = [
                at(i),
                at((i + 1).min(g - 1)),
                at((i + 2).min(g - 1)),
                at((i + 3).min(g - 1)),
            ];
            for (j, w) in p.cost_many(ws).into_iter().zip(ws) {
                if j > best.0 {
                    best = (j, w);
                }
            }
            i += 4;
        }
        best.1
    }

    fn omega(&self, f_hz: f64) -> f64 {
        2.0 * PI * f_hz / self.sample_rate_hz
    }

    fn prepare<'a>(&self, phases: [&'a [f64]; 3]) -> Result<Prepared<'a>> {
        check_phases(phases)?;
        self.prepare_valid(phases)
    }

    /// [`prepare`](Self::prepare) on phases already checked (equal lengths, finite).
    fn prepare_valid<'a>(&self, phases: [&'a [f64]; 3]) -> Result<Prepared<'a>> {
        let n = phases[0].len();
        if n != self.len {
            return Err(FeatureError::TooShort {
                samples: n,
                needed: self.len,
                what: "the window length the frequency estimator was built for",
            });
        }
        let means = crate::sums::sum3(phases, |_, v| v).map(|s| s / n as f64);
        let (centred, with_zero) = centre(phases, means);
        if centred.iter().all(|c| c.iter().all(|&v| v == 0.0)) {
            return Err(FeatureError::ConstantSignal {
                signal: "ia, ib and ic",
                value: phases[0][0],
            });
        }
        Ok(Prepared {
            raw: phases,
            centred,
            means,
            with_zero,
            fit_offset: self.cfg.fit_offset,
            last: std::cell::Cell::new(None),
        })
    }

    /// The DFT of the Park vector i_d + j·i_q of the three centred phases (eq. 1, as
    /// [`crate::park_modulus`]): one complex FFT instead of a real one per phase. With it
    /// the DFT of their zero sequence (a + b + c)/√3, which the Park vector leaves out, when
    /// that holds more than 1 % of the Park vector's energy (never for the line currents of
    /// a three-wire motor; always for three copies of one signal). Buffers of the thread's
    /// pool (give them back).
    fn park_spectrum(&self, p: &Prepared<'_>) -> (Vec<Complex64>, Option<Vec<Complex64>>) {
        let [a, b, c] = &p.centred;
        let mut buf = take_c64_len(0);
        buf.extend(a.iter().zip(b).zip(c).map(|((&a, &b), &c)| {
            Complex64::new(SQRT_2_3 * a - INV_SQRT_6 * (b + c), INV_SQRT_2 * (b - c))
        }));
        let mut scratch = take_c64_len(self.fft.get_inplace_scratch_len());
        self.fft.process_with_scratch(&mut buf, &mut scratch);
        let zero = p.with_zero.then(|| {
            let mut z = take_c64_len(0);
            z.extend(
                a.iter()
                    .zip(b)
                    .zip(c)
                    .map(|((&a, &b), &c)| Complex64::new((a + b + c) * INV_SQRT_3, 0.0)),
            );
            self.fft.process_with_scratch(&mut z, &mut scratch);
            z
        });
        give_c64(scratch);
        (buf, zero)
    }
}

/// The phases less their means, in buffers of the thread's pool, and whether their zero
/// sequence's energy Σ(a + b + c)²/3 exceeds 1 % of their Park vector's Σ(i_d² + i_q²) (the
/// two add up to Σ(a² + b² + c²)), so that the coarse search needs the zero sequence's
/// spectrum. For three copies of one signal the Park vector is exactly zero and the
/// difference that gives its energy is rounding of either sign: the comparison, not a
/// ratio, takes that as "the zero sequence holds it all". (Samples beyond ~1e154 overflow
/// the energies to NaN, which answers no, as the spectra overflow anyway.)
fn centre(phases: [&[f64]; 3], means: [f64; 3]) -> ([Vec<f64>; 3], bool) {
    let centred: [Vec<f64>; 3] = std::array::from_fn(|k| {
        let mut c = take_f64_len(0);
        c.extend(phases[k].iter().map(|v| v - means[k]));
        c
    });
    let [a, b, c] = &centred;
    let (total, zero) = crate::sums::energy_and_zero_sequence([a, b, c]);
    (centred, zero > 1e-2 * (total - zero))
}

thread_local! {
    static C64_POOL: RefCell<Vec<Vec<Complex64>>> = const { RefCell::new(Vec::new()) };
}

/// A complex buffer of `n` entries from the thread's pool, for a caller that writes every
/// entry before reading it (see [`crate::sums::take_f64_len`]).
fn take_c64_len(n: usize) -> Vec<Complex64> {
    let mut v = C64_POOL
        .try_with(|p| p.borrow_mut().pop())
        .ok()
        .flatten()
        .unwrap_or_default();
    v.truncate(n);
    v.resize(n, Complex64::default());
    v
}

/// Returns a buffer from [`take_c64_len`] to the thread's pool.
fn give_c64(v: Vec<Complex64>) {
    let _ = C64_POOL.try_with(|p| {
        let mut p = p.borrow_mut();
        if p.len() < 8 {
            p.push(v);
        }
    });
}

fn too_short(len: usize, fs: f64, min_hz: f64, periods: f64) -> FeatureError {
    FeatureError::WindowTooShort {
        samples: len,
        sample_rate_hz: fs,
        min_hz,
        periods,
        min_periods: MIN_PERIODS,
    }
}

/// (Σ x cos ωn, Σ x sin ωn) of the three phases at one ω.
type PhaseSums = [(f64, f64); 3];

/// Checked phases of one window, centred copies ready for the fits.
struct Prepared<'a> {
    raw: [&'a [f64]; 3],
    centred: [Vec<f64>; 3],
    means: [f64; 3],
    /// Whether the centred phases' zero sequence holds over 1 % of their Park vector's
    /// energy, so that the coarse search adds its spectrum (see [`centre`]).
    with_zero: bool,
    fit_offset: bool,
    /// The last single-frequency sums (see [`Prepared::sums_at`]).
    last: std::cell::Cell<Option<(f64, PhaseSums)>>,
}

impl Drop for Prepared<'_> {
    fn drop(&mut self) {
        for c in &mut self.centred {
            give_f64(std::mem::take(c));
        }
    }
}

impl Prepared<'_> {
    /// The series the fit works on: centred (the offset fit is invariant to a constant, and
    /// centring keeps the sums small) or raw (the paper's model without an offset).
    fn series(&self) -> [&[f64]; 3] {
        if self.fit_offset {
            [&self.centred[0], &self.centred[1], &self.centred[2]]
        } else {
            self.raw
        }
    }

    fn sum_x(&self) -> [f64; 3] {
        if self.fit_offset {
            [0.0; 3]
        } else {
            let n = self.centred[0].len() as f64;
            self.means.map(|m| m * n)
        }
    }

    /// The sums at one frequency, from the last single-frequency evaluation when it was at
    /// the same `w` (the fast path's final cost and the fit are).
    fn sums_at(&self, w: f64) -> [(f64, f64); 3] {
        if let Some((last, sums)) = self.last.get() {
            if last.to_bits() == w.to_bits() {
                return sums;
            }
        }
        let [sums] = dft_sums(self.series(), [w]);
        self.last.set(Some((w, sums)));
        sums
    }

    fn cost_many<const M: usize>(&self, ws: [f64; M]) -> [f64; M] {
        let sums: [[(f64, f64); 3]; M] = if M == 1 {
            std::array::from_fn(|m| self.sums_at(ws[m]))
        } else {
            dft_sums(self.series(), ws)
        };
        let sx = self.sum_x();
        let n = self.centred[0].len();
        std::array::from_fn(|m| {
            let g = Gram::new(ws[m], n);
            (0..3)
                .map(|k| {
                    g.solve(sx[k], sums[m][k].0, sums[m][k].1, self.fit_offset)
                        .energy
                })
                .sum::<f64>()
                / 3.0
        })
    }

    fn finish(
        &self,
        w: f64,
        fs: f64,
        harmonics: &HarmonicOrders,
    ) -> Result<(SupplyEstimate, JointFit, [f64; 3])> {
        let sums = self.sums_at(w);
        let sx = self.sum_x();
        let n = self.centred[0].len();
        let g = Gram::new(w, n);
        let totals = crate::sums::sum3(self.series(), |_, v| v * v);
        let f_hz = w * fs / (2.0 * PI);
        let orders = harmonics.orders_below(f_hz, fs, n);
        let joint = |orders| {
            JointFit::new(
                self.series(),
                sx,
                totals,
                w,
                f_hz,
                orders,
                sums,
                self.fit_offset,
            )
        };
        // A singular harmonic basis falls back to the fundamental alone.
        let joint = joint(orders)
            .or_else(|| joint(Vec::new()))
            .ok_or(FeatureError::BadConfig {
                field: "freq",
                value: format!("{f_hz} Hz over {n} samples"),
                reason: "the sinusoid basis is singular at this frequency and window length",
            })?;
        let mut cost = 0.0;
        let phases = std::array::from_fn(|k| {
            let fit = g.solve(sx[k], sums[k].0, sums[k].1, self.fit_offset);
            cost += fit.energy / 3.0;
            let total = totals[k];
            let offset = if self.fit_offset {
                self.means[k] + fit.offset
            } else {
                0.0
            };
            PhaseFit {
                amplitude: fit.amplitude(),
                phase_rad: fit.phase(),
                offset,
                residual_rms: ((total - fit.energy).max(0.0) / n as f64).sqrt(),
                harmonic_residual_rms: joint.residual_rms(k),
            }
        });
        let est = SupplyEstimate {
            frequency_hz: f_hz,
            phases,
            cost,
            range_edge: RangeEdge::Inside,
        };
        Ok((est, joint, totals))
    }
}

/// Estimates the supply frequency and per-phase fits of one window (validates `cfg` first).
///
/// For many windows of one length, build a [`FrequencyEstimator`] once instead.
pub fn estimate_supply(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    cfg: &FreqConfig,
) -> Result<SupplyEstimate> {
    FrequencyEstimator::new(cfg, sample_rate_hz, phases[0].len())?.estimate(phases)
}
