//! Linear discriminant analysis with a shrunk pooled covariance, on nalgebra.
//!
//! linfa has no LDA, and its logistic regression pulls in the argmin optimiser stack; the
//! closed form below is a Cholesky solve.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// Hyper-parameters of the linear discriminant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LdaConfig {
    /// Shrinkage λ in (0, 1]: `Σ' = (1 − λ) Σ + λ (tr Σ / d) I`. Adjacent AMI lags are nearly
    /// collinear, so the raw pooled covariance is close to singular; a little shrinkage keeps
    /// the solve well-posed.
    pub shrinkage: f64,
}

impl Default for LdaConfig {
    fn default() -> Self {
        Self { shrinkage: 0.01 }
    }
}

impl LdaConfig {
    /// Checks the hyper-parameters.
    pub fn check(&self) -> Result<()> {
        if !(self.shrinkage > 0.0 && self.shrinkage <= 1.0) {
            return Err(ClassifyError::InvalidParameter {
                name: "lda.shrinkage",
                value: self.shrinkage.to_string(),
                reason: "must be in (0, 1]",
            });
        }
        Ok(())
    }
}

/// A fitted discriminant: `δ_k(z) = w_kᵀ z + b_k` with `w_k = Σ'⁻¹ μ_k`,
/// `b_k = −½ μ_kᵀ Σ'⁻¹ μ_k + ln π_k`. Scores are the softmax of the `δ_k` (the Gaussian
/// posterior under a shared covariance); classes absent from training get score 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LdaModel {
    /// Shrinkage used.
    pub shrinkage: f64,
    n_features: usize,
    /// Row-major `n_classes × n_features` weights.
    weights: Vec<f64>,
    /// Per-class offsets; `None` marks a class absent from training.
    offsets: Vec<Option<f64>>,
}

impl LdaModel {
    pub(crate) fn fit(
        cfg: &LdaConfig,
        x: &[f64],
        d: usize,
        labels: &[usize],
        n_classes: usize,
    ) -> Result<Self> {
        let n = labels.len();
        let mut counts = vec![0usize; n_classes];
        let mut means = vec![DVector::<f64>::zeros(d); n_classes];
        for (row, &l) in x.chunks_exact(d).zip(labels) {
            counts[l] += 1;
            means[l] += DVector::from_column_slice(row);
        }
        let present = counts.iter().filter(|&&c| c > 0).count();
        if present < 2 {
            return Err(ClassifyError::TooFewTrainingClasses { found: present });
        }
        for (m, &c) in means.iter_mut().zip(&counts) {
            if c > 0 {
                *m /= c as f64;
            }
        }
        let mut cov = DMatrix::<f64>::zeros(d, d);
        for (row, &l) in x.chunks_exact(d).zip(labels) {
            let r = DVector::from_column_slice(row) - &means[l];
            cov.ger(1.0, &r, &r, 1.0);
        }
        cov /= (n.saturating_sub(present)).max(1) as f64;
        let lambda = cfg.shrinkage;
        let mu = cov.trace() / d as f64;
        let mut shrunk = cov * (1.0 - lambda);
        for i in 0..d {
            shrunk[(i, i)] += lambda * mu.max(f64::MIN_POSITIVE);
        }
        let chol = shrunk
            .cholesky()
            .ok_or(ClassifyError::SingularCovariance { shrinkage: lambda })?;
        let mut weights = vec![0.0; n_classes * d];
        let mut offsets = vec![None; n_classes];
        for c in 0..n_classes {
            if counts[c] == 0 {
                continue;
            }
            let w = chol.solve(&means[c]);
            weights[c * d..(c + 1) * d].copy_from_slice(w.as_slice());
            let prior = counts[c] as f64 / n as f64;
            offsets[c] = Some(-0.5 * means[c].dot(&w) + prior.ln());
        }
        Ok(Self {
            shrinkage: lambda,
            n_features: d,
            weights,
            offsets,
        })
    }

    pub(crate) fn predict_std(&self, z: &[f64]) -> (usize, Vec<f64>) {
        let d = self.n_features;
        let delta: Vec<Option<f64>> = self
            .offsets
            .iter()
            .enumerate()
            .map(|(c, b)| {
                b.map(|b| {
                    self.weights[c * d..(c + 1) * d]
                        .iter()
                        .zip(z)
                        .map(|(w, x)| w * x)
                        .sum::<f64>()
                        + b
                })
            })
            .collect();
        let max = delta
            .iter()
            .flatten()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let mut scores: Vec<f64> = delta
            .iter()
            .map(|v| v.map_or(0.0, |v| (v - max).exp()))
            .collect();
        let sum: f64 = scores.iter().sum();
        scores.iter_mut().for_each(|s| *s /= sum);
        let class = (0..scores.len())
            .max_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        (class, scores)
    }

    pub(crate) fn validate(&self, n_features: usize, n_classes: usize) -> Result<()> {
        let ok = self.n_features == n_features
            && self.offsets.len() == n_classes
            && self.weights.len() == n_classes * n_features
            && self.offsets.iter().flatten().count() >= 2
            && self.offsets.iter().flatten().all(|b| b.is_finite())
            && self.weights.iter().all(|w| w.is_finite());
        if ok {
            Ok(())
        } else {
            Err(ClassifyError::CorruptModel {
                reason: "LDA weights or offsets do not fit the classes and features".into(),
            })
        }
    }
}
