//! Least-squares fits of a fundamental and its harmonics, and sequence phasors with standard
//! errors.
//!
//! At a known angular frequency ω the model of one series is
//! x\[n\] ≈ c + Σ_h (a_h cos hωn + b_h sin hωn), h over the fundamental (1) and the fitted
//! harmonic orders. The normal equations M θ = r need the sums Σx, Σx cos hωn, Σx sin hωn (one
//! pass per order) and the Gram matrix M, whose entries are geometric series in closed form:
//! ⟨cos hω, cos gω⟩ = ½[C((h−g)ω) + C((h+g)ω)], ⟨sin hω, sin gω⟩ = ½[C((h−g)ω) − C((h+g)ω)],
//! ⟨cos hω, sin gω⟩ = ½[S((h+g)ω) − S((h−g)ω)], ⟨1, cos hω⟩ = C(hω), ⟨1, sin hω⟩ = S(hω), with
//! C(θ) = Σ_{n<N} cos θn and S(θ) = Σ_{n<N} sin θn (see `sinefit`). M is solved by Cholesky;
//! the residual energy is Σx² − rᵀθ.
//!
//! Standard errors (docs/design.md §7): with white residuals of variance σ_k² in phase k,
//! Cov(θ_k) = σ_k² M⁻¹, and σ_k² is estimated by σ̂_k² = RSS_k / (N − p), p the number of
//! fitted parameters. The phasor of x = A cos(ωn + φ) is P = A e^{jφ} = a − jb, so
//! Cov(Re P, Im P) = σ̂² [[M⁻¹_aa, −M⁻¹_ab], [−M⁻¹_ab, M⁻¹_bb]]. The sequence phasors are linear
//! in the three (independent) phase phasors, I_s = (1/3) Σ_k α^{s·k} P_k (α = e^{j2π/3}), so
//! Cov(I_s, I_t) = (1/9) Σ_k R(2πsk/3) C_k R(2πtk/3)ᵀ with R(θ) the 2×2 rotation. Magnitude and
//! angle errors, and those of the ratio z = I₂/I₁, follow by linearisation (delta method):
//! they hold when the magnitude is several standard errors away from zero.

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{check_phases, check_sample_rate, FeatureError, Result};
use crate::sinefit::{dft_sums, geometric};

/// Highest harmonic order a configuration may name.
pub const MAX_HARMONIC_ORDER: u32 = 64;

/// Which harmonics of the supply frequency are fitted together with the fundamental.
///
/// Orders whose frequency h·f̂ exceeds Nyquist less two frequency bins (Fs/2 − 2·Fs/N) are
/// left out of the fit of that window, so the fit never aliases.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum HarmonicOrders {
    /// Every order 2..=`max_order` (default 15: the 5th, 7th, 11th and 13th of a real supply
    /// and saturation, the even and triplen ones an asymmetry leaves).
    UpTo {
        /// Highest order, 2..=[`MAX_HARMONIC_ORDER`] (1 fits the fundamental alone).
        max_order: u32,
    },
    /// An explicit list of orders, each 2..=[`MAX_HARMONIC_ORDER`] (sorted and deduplicated
    /// before use; empty fits the fundamental alone).
    List {
        /// The orders.
        orders: Vec<u32>,
    },
}

impl Default for HarmonicOrders {
    fn default() -> Self {
        HarmonicOrders::UpTo { max_order: 15 }
    }
}

impl HarmonicOrders {
    /// Whether this is the default (orders 2..=15).
    pub fn is_default(&self) -> bool {
        *self == HarmonicOrders::default()
    }

    /// Validates the orders.
    pub fn check(&self) -> Result<()> {
        match self {
            HarmonicOrders::UpTo { max_order } => {
                if !(1..=MAX_HARMONIC_ORDER).contains(max_order) {
                    return Err(FeatureError::BadConfig {
                        field: "freq.harmonics.max_order",
                        value: max_order.to_string(),
                        reason: "the highest harmonic order must be between 1 and 64",
                    });
                }
            }
            HarmonicOrders::List { orders } => {
                if let Some(bad) = orders
                    .iter()
                    .find(|&&h| !(2..=MAX_HARMONIC_ORDER).contains(&h))
                {
                    return Err(FeatureError::BadConfig {
                        field: "freq.harmonics.orders",
                        value: bad.to_string(),
                        reason: "harmonic orders must be between 2 and 64",
                    });
                }
            }
        }
        Ok(())
    }

    /// The orders (without the fundamental) fitted at `frequency_hz` for `len` samples at
    /// `sample_rate_hz`, ascending: those at most Nyquist less two bins.
    pub fn orders_below(&self, frequency_hz: f64, sample_rate_hz: f64, len: usize) -> Vec<u32> {
        let limit = crate::freq::upper_limit_hz(sample_rate_hz, len.max(1));
        let mut orders: Vec<u32> = match self {
            HarmonicOrders::UpTo { max_order } => (2..=*max_order).collect(),
            HarmonicOrders::List { orders } => orders.iter().copied().filter(|&h| h >= 2).collect(),
        };
        orders.sort_unstable();
        orders.dedup();
        orders.retain(|&h| h as f64 * frequency_hz <= limit);
        orders
    }
}

/// The harmonic content of one phase at the fitted frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct PhaseHarmonics {
    /// Peak amplitude of the fundamental in the joint fit, unit of the input.
    pub fundamental: f64,
    /// Phase of the fundamental at the window's first sample, rad, in (−π, π].
    pub fundamental_phase_rad: f64,
    /// Peak amplitude of each fitted order (same order as [`HarmonicFit::orders`]).
    pub amplitudes: Vec<f64>,
    /// Phase of each fitted order at the first sample, rad: x ⊃ A_h cos(h ω n + φ_h).
    pub phases_rad: Vec<f64>,
    /// Total harmonic distortion over the fitted orders, √(Σ_h A_h²) / A_1 (0 when none
    /// were fitted; infinite for a zero fundamental).
    pub thd: f64,
    /// RMS of the residual after the fundamental and the harmonics are removed, unit of the
    /// input: what a sinusoid fit cannot explain once the supply's distortion is accounted for.
    pub residual_rms: f64,
}

/// A joint least-squares fit of the fundamental and its harmonics, per phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct HarmonicFit {
    /// Fundamental frequency of the fit, Hz.
    pub frequency_hz: f64,
    /// The fitted harmonic orders (without the fundamental), ascending.
    pub orders: Vec<u32>,
    /// Per-phase results (a, b, c).
    pub phases: [PhaseHarmonics; 3],
}

/// A complex phasor with its standard errors: x ≈ `magnitude`·cos(ωn + `angle_rad`) for a
/// phase, peak amplitude, n = 0 at the window's first sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Phasor {
    /// Real part, unit of the input.
    pub re: f64,
    /// Imaginary part, unit of the input.
    pub im: f64,
    /// |P|.
    pub magnitude: f64,
    /// arg P, rad, in (−π, π].
    pub angle_rad: f64,
    /// Standard error of `re`.
    pub re_se: f64,
    /// Standard error of `im`.
    pub im_se: f64,
    /// Covariance of `re` and `im`, unit².
    pub re_im_cov: f64,
    /// Standard error of `magnitude` (linearised: √(uᵀCu), u = P/|P|; √(tr C / 2) at 0).
    pub magnitude_se: f64,
    /// Standard error of `angle_rad` (linearised, capped at π/√3, the spread of a uniform
    /// angle, which it also is at |P| = 0).
    pub angle_se_rad: f64,
}

impl Phasor {
    /// The phasor `re + j im` with covariance [[c00, c01], [c01, c11]].
    pub(crate) fn new(re: f64, im: f64, c: [[f64; 2]; 2]) -> Self {
        let magnitude = re.hypot(im);
        let uniform = PI / 3f64.sqrt();
        let (magnitude_se, angle_se_rad) = if magnitude > 0.0 {
            let (ur, ui) = (re / magnitude, im / magnitude);
            let vm = ur * ur * c[0][0] + 2.0 * ur * ui * c[0][1] + ui * ui * c[1][1];
            let va = ui * ui * c[0][0] - 2.0 * ur * ui * c[0][1] + ur * ur * c[1][1];
            (
                vm.max(0.0).sqrt(),
                (va.max(0.0).sqrt() / magnitude).min(uniform),
            )
        } else {
            ((0.5 * (c[0][0] + c[1][1])).max(0.0).sqrt(), uniform)
        };
        Phasor {
            re,
            im,
            magnitude,
            angle_rad: im.atan2(re),
            re_se: c[0][0].max(0.0).sqrt(),
            im_se: c[1][1].max(0.0).sqrt(),
            re_im_cov: c[0][1],
            magnitude_se,
            angle_se_rad,
        }
    }
}

/// Fundamental phasors of three phases and their symmetrical components, with standard
/// errors from the residual variance (see the module formula).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SequencePhasors {
    /// Fundamental frequency of the fit, Hz.
    pub frequency_hz: f64,
    /// The harmonic orders fitted together with the fundamental (their residual is removed
    /// from σ̂²).
    pub orders: Vec<u32>,
    /// Per-phase fundamental phasors (a, b, c).
    pub phases: [Phasor; 3],
    /// Zero sequence I₀ = (P_a + P_b + P_c)/3.
    pub zero: Phasor,
    /// Positive sequence I₁ = (P_a + α P_b + α² P_c)/3 (a-b-c order: b lags a by 120°).
    pub positive: Phasor,
    /// Negative sequence I₂ = (P_a + α² P_b + α P_c)/3.
    pub negative: Phasor,
    /// z = I₂ / I₁ (independent of the time origin), with errors from the joint covariance of
    /// I₁ and I₂; all zero with infinite errors when I₁ = 0.
    pub negative_ratio: Phasor,
    /// Per-phase residual standard deviation σ̂_k = √(RSS_k / (N − p)), unit of the input.
    pub residual_sigma: [f64; 3],
}

/// The Gram matrix of {1?, cos hωn, sin hωn : h ∈ orders} over n < N, factored by Cholesky.
pub(crate) struct ToneBasis {
    /// Parameter count.
    p: usize,
    /// Lower Cholesky factor, row-major p×p.
    l: Vec<f64>,
    offset: bool,
}

impl ToneBasis {
    /// Basis at `omega` (rad/sample) for orders 1 then `orders`; `None` when the Gram
    /// matrix is not numerically positive definite.
    pub(crate) fn new(omega: f64, orders: &[u32], n: usize, offset: bool) -> Option<Self> {
        let nf = n as f64;
        let hs: Vec<f64> = std::iter::once(1.0)
            .chain(orders.iter().map(|&h| h as f64))
            .collect();
        let o = usize::from(offset);
        let p = o + 2 * hs.len();
        let mut m = vec![0.0; p * p];
        let cs = |theta: f64| geometric(theta, nf);
        if offset {
            m[0] = nf;
            for (i, &h) in hs.iter().enumerate() {
                let (c, s) = cs(h * omega);
                // Column 0 (the lower triangle): ⟨cos hω, 1⟩, ⟨sin hω, 1⟩.
                m[(1 + 2 * i) * p] = c;
                m[(2 + 2 * i) * p] = s;
            }
        }
        for (i, &h) in hs.iter().enumerate() {
            for (j, &g) in hs.iter().enumerate().take(i + 1) {
                let (cd, sd) = cs((h - g) * omega);
                let (cp, sp) = cs((h + g) * omega);
                let (ci, si) = (o + 2 * i, o + 2 * i + 1);
                let (cj, sj) = (o + 2 * j, o + 2 * j + 1);
                m[ci * p + cj] = 0.5 * (cd + cp);
                m[si * p + sj] = 0.5 * (cd - cp);
                // ⟨sin hω, cos gω⟩ = ½[S((h+g)ω) + S((h−g)ω)].
                m[si * p + cj] = 0.5 * (sp + sd);
                // ⟨cos hω, sin gω⟩ = ½[S((h+g)ω) − S((h−g)ω)].
                m[ci * p + sj] = 0.5 * (sp - sd);
            }
        }
        // Symmetrise from the lower triangle, then factor.
        for i in 0..p {
            for j in 0..i {
                m[j * p + i] = m[i * p + j];
            }
        }
        let mut l = vec![0.0; p * p];
        for i in 0..p {
            for j in 0..=i {
                let mut s = m[i * p + j];
                for k in 0..j {
                    s -= l[i * p + k] * l[j * p + k];
                }
                if i == j {
                    // Also refuses NaN pivots.
                    if s.is_nan() || s <= 1e-9 * m[i * p + i].abs() {
                        return None;
                    }
                    l[i * p + i] = s.sqrt();
                } else {
                    l[i * p + j] = s / l[j * p + j];
                }
            }
        }
        Some(ToneBasis { p, l, offset })
    }

    /// Number of parameters.
    fn params(&self) -> usize {
        self.p
    }

    /// Solves M θ = r.
    pub(crate) fn solve(&self, r: &[f64]) -> Vec<f64> {
        let (p, l) = (self.p, &self.l);
        let mut y = r.to_vec();
        for i in 0..p {
            let mut s = y[i];
            for k in 0..i {
                s -= l[i * p + k] * y[k];
            }
            y[i] = s / l[i * p + i];
        }
        for i in (0..p).rev() {
            let mut s = y[i];
            for k in i + 1..p {
                s -= l[k * p + i] * y[k];
            }
            y[i] = s / l[i * p + i];
        }
        y
    }

    /// The 2×2 block of M⁻¹ for the fundamental's (cos, sin) coefficients.
    fn fundamental_cov_unit(&self) -> [[f64; 2]; 2] {
        let o = usize::from(self.offset);
        let col = |i: usize| {
            let mut e = vec![0.0; self.p];
            e[i] = 1.0;
            self.solve(&e)
        };
        let (ca, cb) = (col(o), col(o + 1));
        let ab = 0.5 * (ca[o + 1] + cb[o]);
        [[ca[o], ab], [ab, cb[o + 1]]]
    }
}

/// Per-phase right-hand sides r = [Σx?, Σx cos hωn, Σx sin hωn, …] for orders 1 then
/// `orders`; `fundamental` gives the (Σx cos ωn, Σx sin ωn) sums already computed.
pub(crate) fn rhs(
    series: [&[f64]; 3],
    sum_x: [f64; 3],
    omega: f64,
    orders: &[u32],
    fundamental: [(f64, f64); 3],
    offset: bool,
) -> [Vec<f64>; 3] {
    let mut r: [Vec<f64>; 3] = std::array::from_fn(|k| {
        let mut v = Vec::with_capacity(1 + 2 * (orders.len() + 1));
        if offset {
            v.push(sum_x[k]);
        }
        v.push(fundamental[k].0);
        v.push(fundamental[k].1);
        v
    });
    for &h in orders {
        let [sums] = dft_sums(series, [h as f64 * omega]);
        for k in 0..3 {
            r[k].push(sums[k].0);
            r[k].push(sums[k].1);
        }
    }
    r
}

/// Amplitude and phase of x ⊃ a cos + b sin: A cos(· + φ) with A cos φ = a, −A sin φ = b.
fn amp_phase(a: f64, b: f64) -> (f64, f64) {
    (a.hypot(b), (-b).atan2(a))
}

/// The per-phase harmonic record from coefficients θ (layout of [`ToneBasis`]).
pub(crate) fn phase_harmonics(theta: &[f64], offset: bool, rss: f64, n: usize) -> PhaseHarmonics {
    let o = usize::from(offset);
    let (fundamental, fundamental_phase_rad) = amp_phase(theta[o], theta[o + 1]);
    let (amplitudes, phases_rad): (Vec<f64>, Vec<f64>) = theta[o + 2..]
        .chunks_exact(2)
        .map(|ab| amp_phase(ab[0], ab[1]))
        .unzip();
    let harm2: f64 = amplitudes.iter().map(|a| a * a).sum();
    let thd = if amplitudes.is_empty() {
        0.0
    } else if fundamental > 0.0 {
        harm2.sqrt() / fundamental
    } else {
        f64::INFINITY
    };
    PhaseHarmonics {
        fundamental,
        fundamental_phase_rad,
        amplitudes,
        phases_rad,
        thd,
        residual_rms: (rss.max(0.0) / n as f64).sqrt(),
    }
}

/// The per-phase joint fits of one window at one frequency.
pub(crate) struct JointFit {
    pub(crate) frequency_hz: f64,
    pub(crate) orders: Vec<u32>,
    pub(crate) basis: ToneBasis,
    pub(crate) theta: [Vec<f64>; 3],
    pub(crate) rss: [f64; 3],
    pub(crate) n: usize,
}

impl JointFit {
    /// Fits `series` (with per-phase sums `sum_x`, whose Σx² are `total`) at `omega`; the
    /// fundamental's sums are given. `None` when the basis is singular.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        series: [&[f64]; 3],
        sum_x: [f64; 3],
        total: [f64; 3],
        omega: f64,
        frequency_hz: f64,
        orders: Vec<u32>,
        fundamental: [(f64, f64); 3],
        offset: bool,
    ) -> Option<Self> {
        let n = series[0].len();
        let basis = ToneBasis::new(omega, &orders, n, offset)?;
        if n <= basis.params() {
            return None;
        }
        let r = rhs(series, sum_x, omega, &orders, fundamental, offset);
        let theta: [Vec<f64>; 3] = std::array::from_fn(|k| basis.solve(&r[k]));
        let rss = std::array::from_fn(|k| {
            let energy: f64 = r[k].iter().zip(&theta[k]).map(|(a, b)| a * b).sum();
            (total[k] - energy).max(0.0)
        });
        Some(JointFit {
            frequency_hz,
            orders,
            basis,
            theta,
            rss,
            n,
        })
    }

    /// The per-phase harmonic record.
    pub(crate) fn harmonics(&self) -> HarmonicFit {
        HarmonicFit {
            frequency_hz: self.frequency_hz,
            orders: self.orders.clone(),
            phases: std::array::from_fn(|k| {
                phase_harmonics(&self.theta[k], self.basis.offset, self.rss[k], self.n)
            }),
        }
    }

    /// RMS of phase `k`'s residual.
    pub(crate) fn residual_rms(&self, k: usize) -> f64 {
        (self.rss[k] / self.n as f64).sqrt()
    }
}

fn joint_fit(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    frequency_hz: f64,
    orders: &HarmonicOrders,
) -> Result<JointFit> {
    check_sample_rate(sample_rate_hz)?;
    orders.check()?;
    let n = check_phases(phases)?;
    let limit = crate::freq::upper_limit_hz(sample_rate_hz, n.max(1));
    let low = crate::freq::MIN_PERIODS * sample_rate_hz / n.max(1) as f64;
    if !(frequency_hz.is_finite() && frequency_hz >= low && frequency_hz <= limit) {
        return Err(FeatureError::BadConfig {
            field: "frequency_hz",
            value: frequency_hz.to_string(),
            reason: "the fundamental must span at least two periods of the window and lie \
                     below Nyquist less two frequency bins",
        });
    }
    let orders = orders.orders_below(frequency_hz, sample_rate_hz, n);
    let p = 1 + 2 * (orders.len() + 1);
    if n <= p {
        return Err(FeatureError::TooShort {
            samples: n,
            needed: p + 1,
            what: "a harmonic fit with a residual",
        });
    }
    let centred: [Vec<f64>; 3] = phases.map(|x| {
        let m = x.iter().sum::<f64>() / n as f64;
        x.iter().map(|v| v - m).collect()
    });
    let series: [&[f64]; 3] = [&centred[0], &centred[1], &centred[2]];
    let omega = 2.0 * PI * frequency_hz / sample_rate_hz;
    let [fund] = dft_sums(series, [omega]);
    let total = series.map(|x| x.iter().map(|v| v * v).sum::<f64>());
    JointFit::new(
        series,
        [0.0; 3],
        total,
        omega,
        frequency_hz,
        orders,
        fund,
        true,
    )
    .ok_or(FeatureError::BadConfig {
        field: "frequency_hz",
        value: frequency_hz.to_string(),
        reason: "the harmonic basis is singular at this frequency and window length",
    })
}

/// Joint least-squares fit of an offset, the fundamental at `frequency_hz` and its harmonic
/// `orders` to each of three phases (module docs: the model and the Gram matrix).
///
/// Errors: bad sample rate or orders, unequal or non-finite phases, a fundamental spanning
/// fewer than two periods or above Nyquist less two bins, too few samples for the parameters.
pub fn fit_harmonics(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    frequency_hz: f64,
    orders: &HarmonicOrders,
) -> Result<HarmonicFit> {
    Ok(joint_fit(phases, sample_rate_hz, frequency_hz, orders)?.harmonics())
}

/// 2×2 rotation by `theta`.
fn rot(theta: f64) -> [[f64; 2]; 2] {
    let (s, c) = theta.sin_cos();
    [[c, -s], [s, c]]
}

fn mul(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j]))
}

fn transpose(a: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

/// Fundamental phasors of three phases (currents or voltages) at a known `frequency_hz`, by
/// least squares together with an offset and the harmonic `orders` (so that a distorted
/// supply does not inflate σ̂), and their zero, positive and negative sequence phasors with
/// standard errors (module docs: formulas). Same errors as [`fit_harmonics`].
pub fn sequence_phasors(
    phases: [&[f64]; 3],
    sample_rate_hz: f64,
    frequency_hz: f64,
    orders: &HarmonicOrders,
) -> Result<SequencePhasors> {
    Ok(joint_fit(phases, sample_rate_hz, frequency_hz, orders)?.phasors())
}

impl JointFit {
    /// Fundamental and sequence phasors with standard errors (module docs).
    pub(crate) fn phasors(&self) -> SequencePhasors {
        let j = self;
        let frequency_hz = j.frequency_hz;
        let o = usize::from(j.basis.offset);
        let dof = (j.n - j.basis.params()) as f64;
        let unit = j.basis.fundamental_cov_unit();
        let sigma2 = j.rss.map(|r| r / dof);
        // Phasor P = a − jb: the sign flip D = diag(1, −1) on the (a, b) covariance.
        let ph_cov: [[[f64; 2]; 2]; 3] = std::array::from_fn(|k| {
            let s = sigma2[k];
            [
                [s * unit[0][0], -s * unit[0][1]],
                [-s * unit[0][1], s * unit[1][1]],
            ]
        });
        let ph: [Complex64; 3] =
            std::array::from_fn(|k| Complex64::new(j.theta[k][o], -j.theta[k][o + 1]));
        let phases_out = std::array::from_fn(|k| Phasor::new(ph[k].re, ph[k].im, ph_cov[k]));
        // I_s = (1/3) Σ_k R(2π s k / 3) P_k.
        let angle = |s: usize, k: usize| 2.0 * PI * ((s * k) % 3) as f64 / 3.0;
        let seq = |s: usize| -> Complex64 {
            let sum = (ph.iter().enumerate()).fold(Complex64::default(), |sum, (k, &p)| {
                sum + p * Complex64::from_polar(1.0, angle(s, k))
            });
            sum / 3.0
        };
        let cross = |s: usize, t: usize| -> [[f64; 2]; 2] {
            let mut c = [[0.0; 2]; 2];
            for (k, ck) in ph_cov.iter().enumerate() {
                let m = mul(mul(rot(angle(s, k)), *ck), transpose(rot(angle(t, k))));
                for (ci, mi) in c.iter_mut().zip(m) {
                    for (cij, mij) in ci.iter_mut().zip(mi) {
                        *cij += mij / 9.0;
                    }
                }
            }
            c
        };
        let (i0, i1, i2) = (seq(0), seq(1), seq(2));
        let (c11, c22, c21) = (cross(1, 1), cross(2, 2), cross(2, 1));
        // z = I2 / I1: dz = u dI2 + v dI1, u = 1/I1, v = −I2/I1²; complex c as the 2×2 [[cr, −ci], [ci, cr]].
        let m1 = i1.norm_sqr();
        let negative_ratio = if m1 > 0.0 {
            // u = I1*/|I1|², z = I2 u, v = −z u (products, not quotients: the bits of before).
            let u = i1.conj() / m1;
            let z = i2 * u;
            let v = -(z * u);
            let cm = |c: Complex64| [[c.re, -c.im], [c.im, c.re]];
            let (ju, jv) = (cm(u), cm(v));
            let add = |a: [[f64; 2]; 2], b: [[f64; 2]; 2]| -> [[f64; 2]; 2] {
                std::array::from_fn(|i| std::array::from_fn(|k| a[i][k] + b[i][k]))
            };
            // J Σ Jᵀ with J = [ju | jv] over (I2, I1).
            let cov = add(
                add(
                    mul(mul(ju, c22), transpose(ju)),
                    mul(mul(jv, c11), transpose(jv)),
                ),
                add(
                    mul(mul(ju, c21), transpose(jv)),
                    mul(mul(jv, transpose(c21)), transpose(ju)),
                ),
            );
            Phasor::new(z.re, z.im, cov)
        } else {
            Phasor::new(0.0, 0.0, [[f64::INFINITY, 0.0], [0.0, f64::INFINITY]])
        };
        SequencePhasors {
            frequency_hz,
            orders: j.orders.clone(),
            phases: phases_out,
            zero: Phasor::new(i0.re, i0.im, cross(0, 0)),
            positive: Phasor::new(i1.re, i1.im, c11),
            negative: Phasor::new(i2.re, i2.im, c22),
            negative_ratio,
            residual_sigma: sigma2.map(f64::sqrt),
        }
    }
}
