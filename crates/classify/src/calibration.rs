//! Class probabilities from one-vs-one decision values: Platt's sigmoid per class pair and
//! the pairwise coupling of Wu, Lin & Weng (LIBSVM's `-b 1`).
//!
//! * [`PlattSigmoid::fit`]: `P(y = +1 | f) = 1 / (1 + exp(A f + B))`, fitted by maximum
//!   likelihood on decision values `f` that the machine did not train on, with Platt's
//!   smoothed targets `t₊ = (N₊ + 1) / (N₊ + 2)` and `t₋ = 1 / (N₋ + 2)` (Platt 1999), by the
//!   Newton method with backtracking of Lin, Lin & Weng (2007), "A note on Platt's
//!   probabilistic outputs for support vector machines", which evaluates
//!   `log(1 + exp(·))` without overflow.
//! * [`couple_pairwise`]: from `r_ij ≈ P(y = i | y ∈ {i, j}, x)` the class probabilities
//!   `p` minimising `Σ_i Σ_{j≠i} (r_ji p_i − r_ij p_j)²` subject to `Σ p = 1`, `p ≥ 0`
//!   (Wu, Lin & Weng 2004, "Probability estimates for multi-class classification by pairwise
//!   coupling", method 2), by the fixed-point iteration that LIBSVM runs.

use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// Pairwise probabilities are clipped to `[MIN_PROB, 1 − MIN_PROB]` before coupling
/// (LIBSVM's `min_prob`), so that no class is ruled out by a single machine.
pub(crate) const MIN_PROB: f64 = 1e-7;

/// Platt's sigmoid `P(y = +1 | f) = 1 / (1 + exp(A f + B))` of one binary machine.
///
/// A machine whose positive side has larger decision values gets `A < 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlattSigmoid {
    /// Slope `A` (per unit decision value).
    pub a: f64,
    /// Offset `B`.
    pub b: f64,
}

impl PlattSigmoid {
    /// The sigmoid of a pair whose classes cannot be told apart: `P = 1/2` whatever the
    /// decision value.
    pub const INDISTINGUISHABLE: PlattSigmoid = PlattSigmoid { a: 0.0, b: 0.0 };
}

/// `log(1 + exp(x))` without overflow or cancellation.
fn log1p_exp(x: f64) -> f64 {
    if x >= 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

impl PlattSigmoid {
    /// `P(y = +1 | f)`, evaluated on the side of `A f + B` where `exp` cannot overflow.
    pub fn probability(&self, f: f64) -> f64 {
        let t = self.a * f + self.b;
        if t >= 0.0 {
            let e = (-t).exp();
            e / (1.0 + e)
        } else {
            1.0 / (1.0 + t.exp())
        }
    }

    /// Fits `A`, `B` to decision values `f` with labels `positive` (true for `y = +1`).
    ///
    /// Minimises the cross-entropy `Σ −t_i log p_i − (1 − t_i) log(1 − p_i)` with Platt's
    /// targets (module docs) by Newton steps on `H + 10⁻¹² I`, halving the step until the
    /// Armijo condition holds (at most 100 iterations, stop when both gradient components are
    /// below 10⁻⁵). Errors on empty or mismatched input or a non-finite decision value.
    pub fn fit(f: &[f64], positive: &[bool]) -> Result<Self> {
        if f.is_empty() {
            return Err(ClassifyError::EmptyDataset);
        }
        if f.len() != positive.len() {
            return Err(ClassifyError::LengthMismatch {
                what: "Platt labels",
                expected: f.len(),
                found: positive.len(),
            });
        }
        if let Some((row, &value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ClassifyError::NonFinite {
                row,
                column: 0,
                value,
            });
        }
        let n_pos = positive.iter().filter(|&&p| p).count() as f64;
        let n_neg = f.len() as f64 - n_pos;
        let hi = (n_pos + 1.0) / (n_pos + 2.0);
        let lo = 1.0 / (n_neg + 2.0);
        let t: Vec<f64> = positive.iter().map(|&p| if p { hi } else { lo }).collect();
        // Cross-entropy at (A, B): with u = A f + B, p = 1/(1+e^u), the term is
        // t u + log(1 + e^{−u}) = (t − 1) u + log(1 + e^u).
        let objective = |a: f64, b: f64| -> f64 {
            f.iter()
                .zip(&t)
                .map(|(&fi, &ti)| {
                    let u = fi * a + b;
                    if u >= 0.0 {
                        ti * u + log1p_exp(-u)
                    } else {
                        (ti - 1.0) * u + log1p_exp(u)
                    }
                })
                .sum()
        };
        const MAX_ITER: usize = 100;
        const MIN_STEP: f64 = 1e-10;
        const SIGMA: f64 = 1e-12;
        const EPS: f64 = 1e-5;
        let mut a = 0.0;
        let mut b = ((n_neg + 1.0) / (n_pos + 1.0)).ln();
        let mut fval = objective(a, b);
        for _ in 0..MAX_ITER {
            let (mut h11, mut h22, mut h21, mut g1, mut g2) = (SIGMA, SIGMA, 0.0, 0.0, 0.0);
            for (&fi, &ti) in f.iter().zip(&t) {
                let p = Self { a, b }.probability(fi);
                let q = 1.0 - p;
                let d2 = p * q;
                h11 += fi * fi * d2;
                h22 += d2;
                h21 += fi * d2;
                let d1 = ti - p;
                g1 += fi * d1;
                g2 += d1;
            }
            if g1.abs() < EPS && g2.abs() < EPS {
                break;
            }
            let det = h11 * h22 - h21 * h21;
            let da = -(h22 * g1 - h21 * g2) / det;
            let db = -(-h21 * g1 + h11 * g2) / det;
            let gd = g1 * da + g2 * db;
            let mut step = 1.0;
            while step >= MIN_STEP {
                let (na, nb) = (a + step * da, b + step * db);
                let nf = objective(na, nb);
                if nf < fval + 1e-4 * step * gd {
                    (a, b, fval) = (na, nb, nf);
                    break;
                }
                step /= 2.0;
            }
            if step < MIN_STEP {
                break; // no further decrease along the Newton direction
            }
        }
        Ok(Self { a, b })
    }

    pub(crate) fn is_finite(&self) -> bool {
        self.a.is_finite() && self.b.is_finite()
    }
}

/// Couples pairwise probabilities into class probabilities (Wu, Lin & Weng 2004, method 2).
///
/// `r` is `k × k` with `r[i][j] ≈ P(y = i | y ∈ {i, j}, x)` for `i ≠ j` (the diagonal is
/// ignored), and should satisfy `r[i][j] + r[j][i] = 1`. The result minimises
/// `Σ_i Σ_{j≠i} (r_ji p_i − r_ij p_j)²` over the simplex: the fixed point of
/// `p_t ← p_t + (pᵀQp − (Qp)_t) / Q_tt` followed by renormalisation, with
/// `Q_tt = Σ_{j≠t} r_jt²` and `Q_tj = −r_jt r_tj`, iterated until
/// `max_t |(Qp)_t − pᵀQp| < 0.005 / k` (at most `max(100, k)` sweeps). Errors if `r` is not
/// square, has fewer than 2 classes, or holds values outside `[0, 1]`.
pub fn couple_pairwise(r: &[Vec<f64>]) -> Result<Vec<f64>> {
    let k = r.len();
    if k < 2 {
        return Err(ClassifyError::TooFewClasses { found: k });
    }
    for (i, row) in r.iter().enumerate() {
        if row.len() != k {
            return Err(ClassifyError::LengthMismatch {
                what: "pairwise probability row",
                expected: k,
                found: row.len(),
            });
        }
        if let Some((j, &v)) = row
            .iter()
            .enumerate()
            .find(|&(j, v)| j != i && !(0.0..=1.0).contains(v))
        {
            return Err(ClassifyError::InvalidParameter {
                name: "pairwise probability",
                value: format!("r[{i}][{j}] = {v}"),
                reason: "must be in [0, 1]",
            });
        }
    }
    Ok(couple(k, |i, j| r[i][j]))
}

/// [`couple_pairwise`] on validated input given as a function.
pub(crate) fn couple(k: usize, r: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    let mut q = vec![0.0; k * k];
    for t in 0..k {
        for j in 0..k {
            if j != t {
                q[t * k + t] += r(j, t) * r(j, t);
                q[t * k + j] = -r(j, t) * r(t, j);
            }
        }
    }
    let mut p = vec![1.0 / k as f64; k];
    let mut qp = vec![0.0; k];
    let eps = 0.005 / k as f64;
    for _ in 0..k.max(100) {
        let mut pqp = 0.0;
        for t in 0..k {
            qp[t] = (0..k).map(|j| q[t * k + j] * p[j]).sum();
            pqp += p[t] * qp[t];
        }
        let max_error = qp.iter().map(|v| (v - pqp).abs()).fold(0.0, f64::max);
        if max_error < eps {
            break;
        }
        for t in 0..k {
            let qtt = q[t * k + t];
            if qtt <= 0.0 {
                continue; // all r_jt = 0: nothing pulls p_t up
            }
            let diff = (-qp[t] + pqp) / qtt;
            p[t] += diff;
            pqp = (pqp + diff * (diff * qtt + 2.0 * qp[t])) / (1.0 + diff) / (1.0 + diff);
            for j in 0..k {
                qp[j] = (qp[j] + diff * q[t * k + j]) / (1.0 + diff);
                p[j] /= 1.0 + diff;
            }
        }
    }
    // The fixed point stays in the simplex for clipped r; guard the last bits anyway.
    p.iter_mut().for_each(|v| *v = v.max(0.0));
    let sum: f64 = p.iter().sum();
    p.iter_mut().for_each(|v| *v /= sum);
    p
}
