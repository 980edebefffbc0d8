//! The labelled feature matrix and the standardiser.

use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// A labelled feature matrix: one row per window, plus its class and group.
///
/// Invariants (checked once by [`Dataset::new`]): at least one sample, every row has
/// `feature_names.len()` finite values, every label indexes `class_names`, there are at least
/// two class names, and `labels` and `groups` have one entry per row. Rows are stored
/// row-major in one buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    features: Vec<f64>,
    n_features: usize,
    labels: Vec<usize>,
    class_names: Vec<String>,
    groups: Vec<String>,
    feature_names: Vec<String>,
}

impl Dataset {
    /// Builds and validates a dataset.
    ///
    /// `features[i]` is sample `i`'s feature vector, `labels[i]` its class index into
    /// `class_names`, `groups[i]` the unit that must never straddle train and test (for
    /// example the log file the window came from).
    pub fn new(
        features: Vec<Vec<f64>>,
        labels: Vec<usize>,
        class_names: Vec<String>,
        groups: Vec<String>,
        feature_names: Vec<String>,
    ) -> Result<Self> {
        if features.is_empty() {
            return Err(ClassifyError::EmptyDataset);
        }
        if class_names.len() < 2 {
            return Err(ClassifyError::TooFewClasses {
                found: class_names.len(),
            });
        }
        let n = features.len();
        for (what, len) in [("labels", labels.len()), ("groups", groups.len())] {
            if len != n {
                return Err(ClassifyError::LengthMismatch {
                    what,
                    expected: n,
                    found: len,
                });
            }
        }
        let n_features = feature_names.len();
        if n_features == 0 {
            return Err(ClassifyError::LengthMismatch {
                what: "feature_names",
                expected: features[0].len().max(1),
                found: 0,
            });
        }
        let mut flat = Vec::with_capacity(n * n_features);
        for (row, x) in features.iter().enumerate() {
            if x.len() != n_features {
                return Err(ClassifyError::RaggedRow {
                    row,
                    expected: n_features,
                    found: x.len(),
                });
            }
            if let Some((column, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(ClassifyError::NonFinite { row, column, value });
            }
            flat.extend_from_slice(x);
        }
        if let Some((row, &label)) = labels
            .iter()
            .enumerate()
            .find(|(_, &l)| l >= class_names.len())
        {
            return Err(ClassifyError::LabelOutOfRange {
                row,
                label,
                n_classes: class_names.len(),
            });
        }
        Ok(Self {
            features: flat,
            n_features,
            labels,
            class_names,
            groups,
            feature_names,
        })
    }

    /// Number of samples (rows).
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Always false: a valid dataset has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Number of features per sample.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Number of classes (the length of [`Dataset::class_names`]).
    pub fn n_classes(&self) -> usize {
        self.class_names.len()
    }

    /// Feature vector of sample `i`. Panics if `i >= len()`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.features[i * self.n_features..(i + 1) * self.n_features]
    }

    /// All rows, row-major (`len() * n_features()` values).
    pub fn features_row_major(&self) -> &[f64] {
        &self.features
    }

    /// Class index of every sample.
    pub fn labels(&self) -> &[usize] {
        &self.labels
    }

    /// Class names; labels index into this list.
    pub fn class_names(&self) -> &[String] {
        &self.class_names
    }

    /// Group of every sample.
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// Feature names, one per column.
    pub fn feature_names(&self) -> &[String] {
        &self.feature_names
    }

    /// Number of samples of each class.
    pub fn class_counts(&self) -> Vec<usize> {
        let mut counts = vec![0; self.n_classes()];
        for &l in &self.labels {
            counts[l] += 1;
        }
        counts
    }

    /// The samples at `indices` (in that order), keeping class and feature names.
    ///
    /// Errors if `indices` is empty or holds an index `>= len()`.
    pub fn subset(&self, indices: &[usize]) -> Result<Self> {
        if indices.is_empty() {
            return Err(ClassifyError::EmptyDataset);
        }
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.len()) {
            return Err(ClassifyError::LengthMismatch {
                what: "subset index (must be below the number of samples)",
                expected: self.len(),
                found: bad,
            });
        }
        let mut features = Vec::with_capacity(indices.len() * self.n_features);
        for &i in indices {
            features.extend_from_slice(self.row(i));
        }
        Ok(Self {
            features,
            n_features: self.n_features,
            labels: indices.iter().map(|&i| self.labels[i]).collect(),
            class_names: self.class_names.clone(),
            groups: indices.iter().map(|&i| self.groups[i].clone()).collect(),
            feature_names: self.feature_names.clone(),
        })
    }
}

/// Per-feature standardisation `z = (x - mean) / std`, fitted on training data only.
///
/// Features with zero spread keep `std = 1` so that they map to 0 instead of dividing by 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    /// Mean of each feature over the training samples.
    pub mean: Vec<f64>,
    /// Population standard deviation of each feature (1 where it was 0).
    pub std: Vec<f64>,
}

impl Scaler {
    /// Fits means and standard deviations on all rows of `data`.
    pub fn fit(data: &Dataset) -> Self {
        let d = data.n_features();
        let n = data.len() as f64;
        let mut mean = vec![0.0; d];
        for i in 0..data.len() {
            for (m, x) in mean.iter_mut().zip(data.row(i)) {
                *m += x;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        // Two-pass variance: exact enough for features whose mean dwarfs their spread.
        let mut var = vec![0.0; d];
        for i in 0..data.len() {
            for ((v, x), m) in var.iter_mut().zip(data.row(i)).zip(&mean) {
                *v += (x - m) * (x - m);
            }
        }
        let std = var
            .iter()
            .zip(&mean)
            .map(|(v, m)| {
                let s = (v / n).sqrt();
                // Spread below rounding of the mean is no spread.
                if s > 1e-12 * m.abs().max(f64::MIN_POSITIVE) && s > 0.0 {
                    s
                } else {
                    1.0
                }
            })
            .collect();
        Self { mean, std }
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// True when the scaler has no features.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// Writes the standardised `x` into `out` (both of length `len()`).
    pub fn transform_into(&self, x: &[f64], out: &mut [f64]) {
        for (((o, x), m), s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.std) {
            *o = (x - m) / s;
        }
    }

    /// Standardises every row of `data`, returning a row-major buffer.
    pub(crate) fn transform_dataset(&self, data: &Dataset) -> Vec<f64> {
        let d = data.n_features();
        let mut out = vec![0.0; data.len() * d];
        for (i, chunk) in out.chunks_exact_mut(d).enumerate() {
            self.transform_into(data.row(i), chunk);
        }
        out
    }
}
