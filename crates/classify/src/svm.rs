//! Multi-class SVM: one-vs-one composition of linfa-svm's binary C-SVC with a Gaussian
//! kernel, and the (C, γ) grid search by grouped cross-validation.

use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::group_k_fold;
use crate::error::{ClassifyError, Result};
use crate::metrics::{ConfusionMatrix, Metrics};

/// Hyper-parameters of the SVM and of its grid search.
///
/// The kernel is `K(x, y) = exp(-γ ‖x − y‖²)` on standardised features, with
/// `γ = gamma_relative / n_features` (so `gamma_relative = 1` is scikit-learn's
/// `gamma="scale"` for unit-variance features). Every (C, γ) pair of the two grids is scored
/// by the balanced accuracy of grouped `cv_folds`-fold cross-validation on the training data
/// (folds dealt under `seed`); the best pair (first in grid order on ties) is refitted on all
/// training data. A 1 × 1 grid skips the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SvmConfig {
    /// Candidate box constraints C (each > 0).
    pub c_grid: Vec<f64>,
    /// Candidate γ · n_features values (each > 0).
    pub gamma_relative_grid: Vec<f64>,
    /// Folds of the inner grouped cross-validation (≥ 2; reduced to the number of groups).
    pub cv_folds: usize,
    /// Seed for dealing groups to folds.
    pub seed: u64,
    /// SMO stopping tolerance on the maximal KKT violation (LIBSVM's `-e`, default 1e-3).
    pub tolerance: f64,
}

impl Default for SvmConfig {
    fn default() -> Self {
        Self {
            c_grid: vec![1.0, 10.0, 100.0, 1000.0],
            gamma_relative_grid: vec![0.1, 0.3, 1.0, 3.0],
            cv_folds: 5,
            seed: 0,
            tolerance: 1e-3,
        }
    }
}

impl SvmConfig {
    /// Checks every hyper-parameter; called before any fitting starts.
    pub fn check(&self) -> Result<()> {
        let positive = |name: &'static str, v: &[f64]| -> Result<()> {
            if v.is_empty() {
                return Err(ClassifyError::InvalidParameter {
                    name,
                    value: "[]".into(),
                    reason: "give at least one value",
                });
            }
            if let Some(&bad) = v.iter().find(|&&x| !(x.is_finite() && x > 0.0)) {
                return Err(ClassifyError::InvalidParameter {
                    name,
                    value: bad.to_string(),
                    reason: "must be finite and > 0",
                });
            }
            Ok(())
        };
        positive("svm.c", &self.c_grid)?;
        positive("svm.gamma", &self.gamma_relative_grid)?;
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(ClassifyError::InvalidParameter {
                name: "svm.tolerance",
                value: self.tolerance.to_string(),
                reason: "must be finite and > 0",
            });
        }
        if self.cv_folds < 2 && self.c_grid.len() * self.gamma_relative_grid.len() > 1 {
            return Err(ClassifyError::InvalidParameter {
                name: "svm.cv_folds",
                value: self.cv_folds.to_string(),
                reason: "the grid search needs at least 2 folds",
            });
        }
        Ok(())
    }
}

/// One point of the grid search and its cross-validated score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// Box constraint C.
    pub c: f64,
    /// Kernel width γ in 1 / (standardised unit)².
    pub gamma: f64,
    /// Pooled balanced accuracy over the inner folds, in [0, 1].
    pub cv_balanced_accuracy: f64,
}

/// One binary machine of the one-vs-one set: `f(x) = Σ coef_j K(sv_j, x) − rho`,
/// `f ≥ 0` votes for `positive`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BinarySvm {
    positive: usize,
    negative: usize,
    rho: f64,
    /// Indices into the model's shared support-vector matrix.
    sv: Vec<u32>,
    /// Signed dual coefficients y_j α_j.
    coef: Vec<f64>,
}

/// A trained one-vs-one Gaussian SVM on standardised features.
///
/// The support vectors of all binary machines are stored once (LIBSVM's layout), so that
/// prediction evaluates each kernel value once per window however many pairs share it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmModel {
    /// Chosen box constraint.
    pub c: f64,
    /// Chosen kernel width γ.
    pub gamma: f64,
    /// The grid search, in grid order (empty when the grid had one point).
    pub search: Vec<GridPoint>,
    n_features: usize,
    support_vectors: Vec<f64>,
    machines: Vec<BinarySvm>,
}

/// Row-major training matrix (already standardised) with labels and groups.
pub(crate) struct TrainView<'a> {
    pub x: &'a [f64],
    pub d: usize,
    pub labels: &'a [usize],
    pub groups: &'a [String],
    pub n_classes: usize,
}

impl TrainView<'_> {
    fn n(&self) -> usize {
        self.labels.len()
    }
    fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.d..(i + 1) * self.d]
    }
    fn present(&self, rows: &[usize]) -> Vec<usize> {
        let mut seen = vec![false; self.n_classes];
        for &i in rows {
            seen[self.labels[i]] = true;
        }
        (0..self.n_classes).filter(|&c| seen[c]).collect()
    }
}

/// Squared Euclidean distance with eight independent accumulators: breaks the add latency
/// chain and lets the compiler use SIMD (a plain `.sum()` is a serial chain).
#[inline]
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            let t = x[k] - y[k];
            acc[k] += t * t;
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += (x - y) * (x - y);
    }
    s
}

/// Inner product with eight independent accumulators (see [`sq_dist`]).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// linfa-svm's own threshold for "this α is a support vector".
const ALPHA_EPS: f64 = 100.0 * f64::EPSILON;

fn fit_binary(
    data: &TrainView<'_>,
    rows: &[usize],
    positive: usize,
    negative: usize,
    c: f64,
    gamma: f64,
    tolerance: f64,
) -> Result<(f64, Vec<(usize, f64)>)> {
    let sub: Vec<usize> = rows
        .iter()
        .copied()
        .filter(|&i| data.labels[i] == positive || data.labels[i] == negative)
        .collect();
    let mut records = Array2::<f64>::zeros((sub.len(), data.d));
    for (r, &i) in sub.iter().enumerate() {
        records
            .row_mut(r)
            .iter_mut()
            .zip(data.row(i))
            .for_each(|(o, v)| *o = *v);
    }
    let targets: Array1<bool> = sub.iter().map(|&i| data.labels[i] == positive).collect();
    let ds = linfa::DatasetBase::new(records, targets);
    let params = Svm::<f64, bool>::params()
        .pos_neg_weights(c, c)
        .gaussian_kernel(1.0 / gamma)
        .eps(tolerance)
        // linfa-svm 0.8.1's shrinking underflows `nactive` (solver_smo.rs:655, `attempt to
        // subtract with overflow`) on easy problems, so it stays off.
        .shrinking(false)
        .check()
        .map_err(|e| ClassifyError::Svm(e.to_string()))?;
    let svm = params
        .fit(&ds)
        .map_err(|e| ClassifyError::Svm(e.to_string()))?;
    let svs = svm
        .alpha
        .iter()
        .zip(&sub)
        .filter(|(a, _)| a.abs() > ALPHA_EPS)
        .map(|(&a, &i)| (i, a))
        .collect();
    Ok((svm.rho, svs))
}

impl SvmModel {
    /// Fits the one-vs-one set on the given rows at fixed (C, γ).
    fn fit_fixed(
        data: &TrainView<'_>,
        rows: &[usize],
        c: f64,
        gamma: f64,
        tolerance: f64,
    ) -> Result<Self> {
        let present = data.present(rows);
        if present.len() < 2 {
            return Err(ClassifyError::TooFewTrainingClasses {
                found: present.len(),
            });
        }
        let mut pairs = Vec::new();
        for (ia, &a) in present.iter().enumerate() {
            for &b in &present[ia + 1..] {
                pairs.push((a, b));
            }
        }
        let fitted: Vec<(f64, Vec<(usize, f64)>)> = pairs
            .par_iter()
            .map(|&(a, b)| fit_binary(data, rows, a, b, c, gamma, tolerance))
            .collect::<Result<_>>()?;
        // Shared support-vector matrix: union of all machines' support vectors.
        let mut slot = vec![u32::MAX; data.n()];
        let mut support_vectors = Vec::new();
        let mut n_sv = 0u32;
        let mut machines = Vec::with_capacity(pairs.len());
        for (&(a, b), (rho, svs)) in pairs.iter().zip(fitted) {
            let mut sv = Vec::with_capacity(svs.len());
            let mut coef = Vec::with_capacity(svs.len());
            for (i, alpha) in svs {
                if slot[i] == u32::MAX {
                    slot[i] = n_sv;
                    n_sv += 1;
                    support_vectors.extend_from_slice(data.row(i));
                }
                sv.push(slot[i]);
                coef.push(alpha);
            }
            machines.push(BinarySvm {
                positive: a,
                negative: b,
                rho,
                sv,
                coef,
            });
        }
        Ok(Self {
            c,
            gamma,
            search: Vec::new(),
            n_features: data.d,
            support_vectors,
            machines,
        })
    }

    /// Grid search by grouped CV on all rows of `data`, then a refit on all of them.
    pub(crate) fn fit(cfg: &SvmConfig, data: &TrainView<'_>) -> Result<Self> {
        let d = data.d as f64;
        let grid: Vec<(f64, f64)> = cfg
            .c_grid
            .iter()
            .flat_map(|&c| cfg.gamma_relative_grid.iter().map(move |&g| (c, g / d)))
            .collect();
        let all: Vec<usize> = (0..data.n()).collect();
        if grid.len() == 1 {
            let (c, gamma) = grid[0];
            return Self::fit_fixed(data, &all, c, gamma, cfg.tolerance);
        }
        let n_groups = {
            let mut g: Vec<&String> = data.groups.iter().collect();
            g.sort_unstable();
            g.dedup();
            g.len()
        };
        let folds = group_k_fold(
            data.labels,
            data.groups,
            cfg.cv_folds.min(n_groups),
            cfg.seed,
        )?;
        let class_names: Vec<String> = (0..data.n_classes).map(|c| c.to_string()).collect();
        let search: Vec<GridPoint> = grid
            .par_iter()
            .map(|&(c, gamma)| -> Result<GridPoint> {
                let per_fold: Vec<(Vec<usize>, Vec<usize>)> = folds
                    .par_iter()
                    .map(|f| -> Result<(Vec<usize>, Vec<usize>)> {
                        let m = Self::fit_fixed(data, &f.train, c, gamma, cfg.tolerance)?;
                        let mut kbuf = Vec::new();
                        let pred = f
                            .test
                            .iter()
                            .map(|&i| m.predict_std(data.row(i), data.n_classes, &mut kbuf).0)
                            .collect();
                        Ok((f.test.iter().map(|&i| data.labels[i]).collect(), pred))
                    })
                    .collect::<Result<_>>()?;
                let (truth, pred): (Vec<usize>, Vec<usize>) = per_fold
                    .into_iter()
                    .flat_map(|(t, p)| t.into_iter().zip(p))
                    .unzip();
                let cm = ConfusionMatrix::new(&class_names, &truth, &pred)?;
                Ok(GridPoint {
                    c,
                    gamma,
                    cv_balanced_accuracy: Metrics::from_confusion(&cm).balanced_accuracy,
                })
            })
            .collect::<Result<_>>()?;
        let mut best = 0;
        for (i, p) in search.iter().enumerate() {
            if p.cv_balanced_accuracy > search[best].cv_balanced_accuracy {
                best = i;
            }
        }
        let mut model = Self::fit_fixed(
            data,
            &all,
            search[best].c,
            search[best].gamma,
            cfg.tolerance,
        )?;
        model.search = search;
        Ok(model)
    }

    /// Number of distinct support vectors over all binary machines.
    pub fn n_support_vectors(&self) -> usize {
        self.support_vectors.len() / self.n_features.max(1)
    }

    /// Decision values of every binary machine for a standardised `z`, as
    /// `(positive class, negative class, f)`; `f ≥ 0` votes for the positive class.
    pub fn decision_values(&self, z: &[f64]) -> Vec<(usize, usize, f64)> {
        let mut kbuf = Vec::new();
        self.kernel_values(z, &mut kbuf);
        self.machines
            .iter()
            .map(|m| (m.positive, m.negative, Self::machine_value(m, &kbuf)))
            .collect()
    }

    fn kernel_values(&self, z: &[f64], kbuf: &mut Vec<f64>) {
        kbuf.clear();
        kbuf.extend(
            self.support_vectors
                .chunks_exact(self.n_features)
                .map(|s| (-self.gamma * sq_dist(s, z)).exp()),
        );
    }

    fn machine_value(m: &BinarySvm, kbuf: &[f64]) -> f64 {
        m.sv.iter()
            .zip(&m.coef)
            .map(|(&j, &a)| a * kbuf[j as usize])
            .sum::<f64>()
            - m.rho
    }

    /// Class and per-class scores for a standardised `z`.
    ///
    /// The class wins the most one-vs-one votes; ties go to the higher score. The score of
    /// class `c` is `Σ_{d≠c} σ(f_cd(z)) / (K (K − 1) / 2)` over the `K` trained classes, with
    /// `σ` the logistic function of the margin: scores lie in [0, 1] and sum to 1, but they
    /// are soft votes, not calibrated probabilities.
    pub(crate) fn predict_std(
        &self,
        z: &[f64],
        n_classes: usize,
        kbuf: &mut Vec<f64>,
    ) -> (usize, Vec<f64>) {
        self.kernel_values(z, kbuf);
        let mut votes = vec![0u32; n_classes];
        let mut scores = vec![0.0; n_classes];
        for m in &self.machines {
            let f = Self::machine_value(m, kbuf);
            let s = 1.0 / (1.0 + (-f).exp());
            scores[m.positive] += s;
            scores[m.negative] += 1.0 - s;
            if f >= 0.0 {
                votes[m.positive] += 1;
            } else {
                votes[m.negative] += 1;
            }
        }
        let norm = self.machines.len().max(1) as f64;
        scores.iter_mut().for_each(|s| *s /= norm);
        let class = (0..n_classes)
            .max_by(|&a, &b| {
                votes[a]
                    .cmp(&votes[b])
                    .then(scores[a].total_cmp(&scores[b]))
                    .then(b.cmp(&a))
            })
            .unwrap_or(0);
        (class, scores)
    }

    pub(crate) fn validate(&self, n_features: usize, n_classes: usize) -> Result<()> {
        let bad = |reason: String| Err(ClassifyError::CorruptModel { reason });
        if self.n_features != n_features {
            return bad(format!(
                "SVM trained on {} features, model declares {n_features}",
                self.n_features
            ));
        }
        if n_features == 0 || self.support_vectors.len() % n_features != 0 {
            return bad("support-vector matrix has a partial row".into());
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return bad(format!("SVM gamma {} is not positive", self.gamma));
        }
        if self.machines.is_empty() {
            return bad("SVM has no binary machines".into());
        }
        let n_sv = self.n_support_vectors();
        for m in &self.machines {
            if m.positive >= n_classes || m.negative >= n_classes || m.positive == m.negative {
                return bad(format!(
                    "SVM machine {} vs {} does not fit {n_classes} classes",
                    m.positive, m.negative
                ));
            }
            if m.sv.len() != m.coef.len() || m.sv.iter().any(|&j| j as usize >= n_sv) {
                return bad("SVM machine refers to missing support vectors".into());
            }
            if !m.rho.is_finite() || m.coef.iter().any(|c| !c.is_finite()) {
                return bad("SVM coefficients are not finite".into());
            }
        }
        if self.support_vectors.iter().any(|v| !v.is_finite()) {
            return bad("support vectors are not finite".into());
        }
        Ok(())
    }
}
