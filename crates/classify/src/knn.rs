//! k nearest neighbours under cosine distance (MATLAB's "Cosine KNN" preset of Table 1).

use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// Hyper-parameters of cosine kNN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct KnnConfig {
    /// Number of neighbours that vote (≥ 1); MATLAB's preset uses 10.
    pub k: usize,
}

impl Default for KnnConfig {
    fn default() -> Self {
        Self { k: 10 }
    }
}

impl KnnConfig {
    /// Checks the hyper-parameters.
    pub fn check(&self) -> Result<()> {
        if self.k == 0 {
            return Err(ClassifyError::InvalidParameter {
                name: "knn.k",
                value: "0".into(),
                reason: "at least one neighbour must vote",
            });
        }
        Ok(())
    }
}

/// A fitted cosine kNN: the unit-normalised standardised training rows and their labels.
///
/// Cosine distance `1 − ⟨x, y⟩ / (‖x‖ ‖y‖)` ranks neighbours exactly as the inner product of
/// unit vectors, so the rows are normalised once at fit time. A zero row stays zero
/// (similarity 0 to everything).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnnModel {
    /// Neighbours that vote (at most the number of training rows).
    pub k: usize,
    n_features: usize,
    rows: Vec<f64>,
    labels: Vec<usize>,
}

fn normalise(x: &mut [f64]) {
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n > 0.0 {
        x.iter_mut().for_each(|v| *v /= n);
    }
}

impl KnnModel {
    pub(crate) fn fit(cfg: &KnnConfig, x: &[f64], d: usize, labels: &[usize]) -> Self {
        let mut rows = x.to_vec();
        rows.chunks_exact_mut(d).for_each(normalise);
        Self {
            k: cfg.k.min(labels.len()),
            n_features: d,
            rows,
            labels: labels.to_vec(),
        }
    }

    /// Majority vote of the `k` most cosine-similar training rows; ties go to the class with
    /// the larger summed similarity, then the lower index. Scores are vote fractions.
    pub(crate) fn predict_std(&self, z: &[f64], n_classes: usize) -> (usize, Vec<f64>) {
        let mut q = z.to_vec();
        normalise(&mut q);
        let mut sims: Vec<(f64, usize)> = self
            .rows
            .chunks_exact(self.n_features)
            .map(|r| crate::kernel::dot(r, &q))
            .zip(0..)
            .collect();
        // Total order (similarity descending, index ascending) keeps the result deterministic.
        let order = |a: &(f64, usize), b: &(f64, usize)| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1));
        let k = self.k.min(sims.len());
        if k < sims.len() {
            sims.select_nth_unstable_by(k - 1, order);
        }
        let mut votes = vec![0.0f64; n_classes];
        let mut sim_sum = vec![0.0f64; n_classes];
        for &(s, i) in &sims[..k] {
            votes[self.labels[i]] += 1.0;
            sim_sum[self.labels[i]] += s;
        }
        let class = (0..n_classes)
            .max_by(|&a, &b| {
                votes[a]
                    .total_cmp(&votes[b])
                    .then(sim_sum[a].total_cmp(&sim_sum[b]))
                    .then(b.cmp(&a))
            })
            .unwrap_or(0);
        votes.iter_mut().for_each(|v| *v /= k as f64);
        (class, votes)
    }

    pub(crate) fn validate(&self, n_features: usize, n_classes: usize) -> Result<()> {
        let ok = self.n_features == n_features
            && n_features > 0
            && self.k >= 1
            && self.rows.len() == self.labels.len() * n_features
            && !self.labels.is_empty()
            && self.labels.iter().all(|&l| l < n_classes)
            && self.rows.iter().all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(ClassifyError::CorruptModel {
                reason: "kNN rows, labels or k do not fit together".into(),
            })
        }
    }
}
