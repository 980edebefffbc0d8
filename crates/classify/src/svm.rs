//! Multi-class SVM: one-vs-one composition of binary C-SVCs (LIBSVM's SMO on a precomputed
//! Gaussian kernel, [`crate::smo`]; linfa-svm is the reference in the tests), and the
//! (C, γ) grid search by grouped cross-validation.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::calibration::{couple, PlattSigmoid, MIN_PROB};
use crate::cv::group_k_fold;
use crate::error::{ClassifyError, Result};
use crate::kernel::{exp_nonpos, gaussian_from_sq_dist, sq_dist, sq_dist_matrix};
use crate::metrics::{ConfusionMatrix, Metrics};
use crate::smo::solve_c_svc;

/// Hyper-parameters of the SVM and of its grid search.
///
/// The kernel is `K(x, y) = exp(-γ ‖x − y‖²)` on standardised features, with
/// `γ = gamma_relative / n_features` (so `gamma_relative = 1` is scikit-learn's
/// `gamma="scale"` for unit-variance features). Every (C, γ) pair of the two grids is scored
/// by the balanced accuracy of grouped `cv_folds`-fold cross-validation on the training data
/// (folds dealt under `seed`); the best pair (first in grid order on ties) is refitted on all
/// training data. A 1 × 1 grid skips the search.
///
/// With `probability` (the default) every machine of the refit also gets Platt's sigmoid,
/// fitted on decision values from an internal 5-fold cross-validation at the chosen (C, γ)
/// ([`SvmModel`] explains the folds), and predictions carry calibrated class probabilities.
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
    /// Fit Platt sigmoids for calibrated probabilities (LIBSVM's `-b 1`); costs five more
    /// binary fits per class pair.
    pub probability: bool,
}

impl Default for SvmConfig {
    fn default() -> Self {
        Self {
            c_grid: vec![1.0, 10.0, 100.0, 1000.0],
            gamma_relative_grid: vec![0.1, 0.3, 1.0, 3.0],
            cv_folds: 5,
            seed: 0,
            tolerance: 1e-3,
            probability: true,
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
    /// `P(positive | f)`; absent in uncalibrated models (and in files written before
    /// calibration existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sigmoid: Option<PlattSigmoid>,
}

/// A trained one-vs-one Gaussian SVM on standardised features.
///
/// The support vectors of all binary machines are stored once (LIBSVM's layout), so that
/// prediction evaluates each kernel value once per window however many pairs share it.
///
/// In memory the support vectors are also held feature-major (`n_features × n_sv`), so that
/// the distances from a query to all of them are one vertical SIMD loop per feature; that
/// copy is derived on construction and loading and is not part of the file.
///
/// ## Calibration
///
/// With [`SvmConfig::probability`], every machine gets Platt's sigmoid
/// ([`crate::PlattSigmoid`]) fitted on held-out decision values at the chosen (C, γ): the
/// machine's training rows (its two classes) are dealt to 5 folds, stratified by class, and
/// each fold's decision values come from a machine trained on the other four. Whole groups
/// are dealt (shuffled under the seed and the class pair) when the pair has at least 5
/// groups and each class at least 2, so that near-identical windows of one run are never on
/// both sides; otherwise single rows, as LIBSVM does. A pair whose held-out decision values
/// do not order its classes (a fitted `A ≥ 0`: the classes cannot be told apart, as a
/// fault's μ and r_f) gets the flat [`crate::PlattSigmoid::INDISTINGUISHABLE`]. If a fold's
/// training side would lack a class, or a fit fails, the model stays uncalibrated and
/// predictions fall back to the soft votes. Predictions then couple the pairwise
/// probabilities ([`crate::couple_pairwise`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SvmModelFile", into = "SvmModelFile")]
pub struct SvmModel {
    /// Chosen box constraint.
    pub c: f64,
    /// Chosen kernel width γ.
    pub gamma: f64,
    /// The grid search, in grid order (empty when the grid had one point).
    pub search: Vec<GridPoint>,
    n_features: usize,
    /// Row-major `n_sv × n_features`.
    support_vectors: Vec<f64>,
    machines: Vec<BinarySvm>,
    /// Feature-major copy of `support_vectors` (empty if its shape is invalid, which
    /// [`SvmModel::validate`] reports).
    sv_by_feature: Vec<f64>,
}

/// The stored form of [`SvmModel`] (unchanged since model format 1).
#[derive(Clone, Serialize, Deserialize)]
struct SvmModelFile {
    c: f64,
    gamma: f64,
    search: Vec<GridPoint>,
    n_features: usize,
    support_vectors: Vec<f64>,
    machines: Vec<BinarySvm>,
}

impl From<SvmModelFile> for SvmModel {
    fn from(f: SvmModelFile) -> Self {
        let d = f.n_features;
        let mut sv_by_feature = Vec::new();
        if d > 0 && f.support_vectors.len() % d == 0 {
            let n_sv = f.support_vectors.len() / d;
            sv_by_feature = vec![0.0; n_sv * d];
            for (j, row) in f.support_vectors.chunks_exact(d).enumerate() {
                for (k, &v) in row.iter().enumerate() {
                    sv_by_feature[k * n_sv + j] = v;
                }
            }
        }
        Self {
            c: f.c,
            gamma: f.gamma,
            search: f.search,
            n_features: d,
            support_vectors: f.support_vectors,
            machines: f.machines,
            sv_by_feature,
        }
    }
}

impl From<SvmModel> for SvmModelFile {
    fn from(m: SvmModel) -> Self {
        Self {
            c: m.c,
            gamma: m.gamma,
            search: m.search,
            n_features: m.n_features,
            support_vectors: m.support_vectors,
            machines: m.machines,
        }
    }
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

/// Dual coefficients at or below this magnitude are not support vectors (linfa-svm's own
/// threshold).
const ALPHA_EPS: f64 = 100.0 * f64::EPSILON;

/// Folds of the internal cross-validation behind Platt's sigmoids (LIBSVM's choice).
pub(crate) const PLATT_FOLDS: usize = 5;

/// The Platt fold of each of `sub`'s rows, or `None` when some fold's training side would
/// lack one of the two classes (see [`SvmModel`]).
fn platt_folds(
    data: &TrainView<'_>,
    sub: &[usize],
    positive: usize,
    seed: u64,
) -> Option<Vec<usize>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Distinct groups in sorted order, with their first row's class.
    let mut groups: Vec<(&str, bool)> = sub
        .iter()
        .map(|&i| (data.groups[i].as_str(), data.labels[i] == positive))
        .collect();
    groups.sort_unstable();
    groups.dedup_by(|a, b| a.0 == b.0);
    let per_class = |p: bool| groups.iter().filter(|g| g.1 == p).count();
    let fold = if groups.len() >= PLATT_FOLDS && per_class(true) >= 2 && per_class(false) >= 2 {
        // Stratified deal of whole groups: shuffled, then by class, round robin.
        groups.shuffle(&mut rng);
        groups.sort_by_key(|g| !g.1);
        let fold_of_group: std::collections::HashMap<&str, usize> = groups
            .iter()
            .enumerate()
            .map(|(pos, g)| (g.0, pos % PLATT_FOLDS))
            .collect();
        sub.iter()
            .map(|&i| fold_of_group[data.groups[i].as_str()])
            .collect()
    } else {
        // Stratified deal of single rows.
        let mut order: Vec<usize> = (0..sub.len()).collect();
        order.shuffle(&mut rng);
        order.sort_by_key(|&t| data.labels[sub[t]] != positive);
        let mut fold = vec![0; sub.len()];
        for (pos, &t) in order.iter().enumerate() {
            fold[t] = pos % PLATT_FOLDS;
        }
        fold
    };
    // Every training side must hold both classes.
    for f in 0..PLATT_FOLDS {
        let mut seen = [false; 2];
        for (t, &i) in sub.iter().enumerate() {
            if fold[t] != f {
                seen[usize::from(data.labels[i] == positive)] = true;
            }
        }
        if seen != [true, true] {
            return None;
        }
    }
    Some(fold)
}

/// Training sets up to this many rows get one shared `n × n` kernel matrix per γ (8 n²
/// bytes, 72 MB at the limit, plus as much for the squared distances), sliced for every
/// class pair, fold and C. Larger sets compute each binary problem's own `m × m` matrix (as
/// linfa-svm does).
const SHARED_KERNEL_MAX_ROWS: usize = 3000;

/// The Gaussian kernel over all rows of a [`TrainView`], row-major `n × n`.
struct SharedKernel {
    n: usize,
    k: Vec<f64>,
}

impl SharedKernel {
    fn new(gamma: f64, d2: &[f64], n: usize) -> Self {
        let mut k = vec![0.0; n * n];
        gaussian_from_sq_dist(gamma, d2, &mut k);
        Self { n, k }
    }
    fn row(&self, i: usize) -> &[f64] {
        &self.k[i * self.n..(i + 1) * self.n]
    }
}

/// The listed rows of `data`, row-major.
fn gather_rows(data: &TrainView<'_>, rows: &[usize]) -> Vec<f64> {
    let mut x = Vec::with_capacity(rows.len() * data.d);
    for &i in rows {
        x.extend_from_slice(data.row(i));
    }
    x
}

/// One binary C-SVC on the rows of `rows` labelled `positive` or `negative`: returns `ρ`
/// and the support vectors as (row of `data`, signed coefficient).
#[allow(clippy::too_many_arguments)]
fn fit_binary(
    data: &TrainView<'_>,
    rows: &[usize],
    positive: usize,
    negative: usize,
    c: f64,
    gamma: f64,
    tolerance: f64,
    shared: Option<&SharedKernel>,
) -> (f64, Vec<(usize, f64)>) {
    let sub: Vec<usize> = rows
        .iter()
        .copied()
        .filter(|&i| data.labels[i] == positive || data.labels[i] == negative)
        .collect();
    let m = sub.len();
    let kmat = match shared {
        Some(s) => {
            let mut k = Vec::with_capacity(m * m);
            for &i in &sub {
                let row = s.row(i);
                k.extend(sub.iter().map(|&j| row[j]));
            }
            k
        }
        None => {
            let d2 = sq_dist_matrix(&gather_rows(data, &sub), m, data.d);
            let mut k = vec![0.0; m * m];
            gaussian_from_sq_dist(gamma, &d2, &mut k);
            k
        }
    };
    let diag: Vec<f64> = (0..m).map(|i| kmat[i * m + i]).collect();
    let y: Vec<bool> = sub.iter().map(|&i| data.labels[i] == positive).collect();
    let sol = solve_c_svc(|i| &kmat[i * m..(i + 1) * m], &diag, &y, c, tolerance);
    let svs = sol
        .coef
        .iter()
        .zip(&sub)
        .filter(|(a, _)| a.abs() > ALPHA_EPS)
        .map(|(&a, &i)| (i, a))
        .collect();
    (sol.rho, svs)
}

impl SvmModel {
    /// Fits the one-vs-one set on the given rows at fixed (C, γ); `shared`, when given, is
    /// the kernel at this γ over all rows of `data`. Also returns the row of `data` behind
    /// each support-vector slot.
    fn fit_fixed(
        data: &TrainView<'_>,
        rows: &[usize],
        c: f64,
        gamma: f64,
        tolerance: f64,
        shared: Option<&SharedKernel>,
    ) -> Result<(Self, Vec<usize>)> {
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
            .map(|&(a, b)| fit_binary(data, rows, a, b, c, gamma, tolerance, shared))
            .collect();
        // Shared support-vector matrix: union of all machines' support vectors.
        let mut slot = vec![u32::MAX; data.n()];
        let mut support_vectors = Vec::new();
        let mut sv_rows = Vec::new();
        let mut machines = Vec::with_capacity(pairs.len());
        for (&(a, b), (rho, svs)) in pairs.iter().zip(fitted) {
            let mut sv = Vec::with_capacity(svs.len());
            let mut coef = Vec::with_capacity(svs.len());
            for (i, alpha) in svs {
                if slot[i] == u32::MAX {
                    slot[i] = sv_rows.len() as u32;
                    sv_rows.push(i);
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
                sigmoid: None,
            });
        }
        let model = Self::from(SvmModelFile {
            c,
            gamma,
            search: Vec::new(),
            n_features: data.d,
            support_vectors,
            machines,
        });
        Ok((model, sv_rows))
    }

    /// Grid search by grouped CV on all rows of `data`, then a refit on all of them.
    ///
    /// The squared distances between all training rows are computed once, the kernel
    /// matrix once per γ; every fold, class pair and C reads its block,
    /// and the held-out predictions read their kernel values from it too.
    pub(crate) fn fit(cfg: &SvmConfig, data: &TrainView<'_>) -> Result<Self> {
        Self::fit_shared_up_to(cfg, data, SHARED_KERNEL_MAX_ROWS)
    }

    /// [`Self::fit`] with the shared kernel used only up to `max_shared_rows` rows.
    fn fit_shared_up_to(
        cfg: &SvmConfig,
        data: &TrainView<'_>,
        max_shared_rows: usize,
    ) -> Result<Self> {
        let n = data.n();
        let d = data.d as f64;
        let gammas: Vec<f64> = cfg.gamma_relative_grid.iter().map(|&g| g / d).collect();
        let all: Vec<usize> = (0..n).collect();
        let d2 = (n <= max_shared_rows).then(|| sq_dist_matrix(data.x, n, data.d));
        let kernel_at = |gamma: f64| d2.as_ref().map(|d2| SharedKernel::new(gamma, d2, n));
        if cfg.c_grid.len() * gammas.len() == 1 {
            let (c, gamma) = (cfg.c_grid[0], gammas[0]);
            let shared = kernel_at(gamma);
            let mut model =
                Self::fit_fixed(data, &all, c, gamma, cfg.tolerance, shared.as_ref())?.0;
            if cfg.probability {
                model.calibrate(data, cfg, shared.as_ref());
            }
            return Ok(model);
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
        // The grid search holds out whole groups: a class all in one group is then missing
        // from a fold's training side (two logs of two classes: each fold holds one class).
        for (fold, f) in folds.iter().enumerate() {
            let found = data.present(&f.train).len();
            if found < 2 {
                return Err(ClassifyError::InnerFoldTooFewClasses {
                    fold,
                    found,
                    groups: n_groups,
                });
            }
        }
        let class_names: Vec<String> = (0..data.n_classes).map(|c| c.to_string()).collect();
        // Grid order: C outer, γ inner.
        let mut search: Vec<Option<GridPoint>> = vec![None; cfg.c_grid.len() * gammas.len()];
        for (gi, &gamma) in gammas.iter().enumerate() {
            let shared = kernel_at(gamma);
            let jobs: Vec<(usize, usize)> = (0..cfg.c_grid.len())
                .flat_map(|ci| (0..folds.len()).map(move |fi| (ci, fi)))
                .collect();
            let per_job: Vec<(Vec<usize>, Vec<usize>)> = jobs
                .par_iter()
                .map(|&(ci, fi)| -> Result<(Vec<usize>, Vec<usize>)> {
                    let f = &folds[fi];
                    let (m, sv_rows) = Self::fit_fixed(
                        data,
                        &f.train,
                        cfg.c_grid[ci],
                        gamma,
                        cfg.tolerance,
                        shared.as_ref(),
                    )?;
                    let mut kbuf = Vec::new();
                    let pred = f
                        .test
                        .iter()
                        .map(|&i| match &shared {
                            Some(s) => {
                                let row = s.row(i);
                                kbuf.clear();
                                kbuf.extend(sv_rows.iter().map(|&j| row[j]));
                                m.vote(&kbuf, data.n_classes).0
                            }
                            None => m.predict_std(data.row(i), data.n_classes, &mut kbuf).0,
                        })
                        .collect();
                    Ok((f.test.iter().map(|&i| data.labels[i]).collect(), pred))
                })
                .collect::<Result<_>>()?;
            for (ci, &c) in cfg.c_grid.iter().enumerate() {
                let (truth, pred): (Vec<usize>, Vec<usize>) = jobs
                    .iter()
                    .zip(&per_job)
                    .filter(|((cj, _), _)| *cj == ci)
                    .flat_map(|(_, (t, p))| t.iter().copied().zip(p.iter().copied()))
                    .unzip();
                let cm = ConfusionMatrix::new(&class_names, &truth, &pred)?;
                search[ci * gammas.len() + gi] = Some(GridPoint {
                    c,
                    gamma,
                    cv_balanced_accuracy: Metrics::from_confusion(&cm).balanced_accuracy,
                });
            }
        }
        let search: Vec<GridPoint> = search.into_iter().flatten().collect();
        let mut best = 0;
        for (i, p) in search.iter().enumerate() {
            if p.cv_balanced_accuracy > search[best].cv_balanced_accuracy {
                best = i;
            }
        }
        let (c, gamma) = (search[best].c, search[best].gamma);
        let shared = kernel_at(gamma);
        let (mut model, _) = Self::fit_fixed(data, &all, c, gamma, cfg.tolerance, shared.as_ref())?;
        model.search = search;
        if cfg.probability {
            model.calibrate(data, cfg, shared.as_ref());
        }
        Ok(model)
    }

    /// Fits Platt's sigmoid of every machine (see [`SvmModel`]); leaves the model
    /// uncalibrated when any machine cannot be calibrated.
    fn calibrate(&mut self, data: &TrainView<'_>, cfg: &SvmConfig, shared: Option<&SharedKernel>) {
        let (c, gamma) = (self.c, self.gamma);
        let sigmoids: Vec<Option<PlattSigmoid>> = self
            .machines
            .par_iter()
            .map(|m| {
                let sub: Vec<usize> = (0..data.n())
                    .filter(|&i| data.labels[i] == m.positive || data.labels[i] == m.negative)
                    .collect();
                let seed = cfg.seed
                    ^ (m.positive as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ (m.negative as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
                let fold_of = platt_folds(data, &sub, m.positive, seed)?;
                let mut dec = vec![0.0; sub.len()];
                for fold in 0..PLATT_FOLDS {
                    let (test, train): (Vec<usize>, Vec<usize>) =
                        (0..sub.len()).partition(|&t| fold_of[t] == fold);
                    let train: Vec<usize> = train.iter().map(|&t| sub[t]).collect();
                    let (rho, svs) = fit_binary(
                        data,
                        &train,
                        m.positive,
                        m.negative,
                        c,
                        gamma,
                        cfg.tolerance,
                        shared,
                    );
                    for &t in &test {
                        let i = sub[t];
                        let k = |j: usize| match shared {
                            Some(s) => s.row(i)[j],
                            None => exp_nonpos(-gamma * sq_dist(data.row(i), data.row(j))),
                        };
                        dec[t] = svs.iter().map(|&(j, a)| a * k(j)).sum::<f64>() - rho;
                    }
                }
                let labels: Vec<bool> = sub.iter().map(|&i| data.labels[i] == m.positive).collect();
                match PlattSigmoid::fit(&dec, &labels) {
                    Ok(s) if s.is_finite() && s.a < 0.0 => Some(s),
                    // Held-out decision values that do not rise with the class: the two
                    // classes cannot be told apart (e.g. a fault's μ and r_f, which the
                    // currents confound). The pair then says 1/2 for either, and the
                    // coupling shares their probability.
                    Ok(s) if s.is_finite() => Some(PlattSigmoid::INDISTINGUISHABLE),
                    _ => None,
                }
            })
            .collect();
        if sigmoids.iter().all(Option::is_some) {
            for (m, s) in self.machines.iter_mut().zip(sigmoids) {
                m.sigmoid = s;
            }
        }
    }

    /// Whether every machine has a Platt sigmoid, so that predictions carry calibrated
    /// probabilities.
    pub fn is_calibrated(&self) -> bool {
        self.machines.iter().all(|m| m.sigmoid.is_some())
    }

    /// Number of distinct support vectors over all binary machines.
    pub fn n_support_vectors(&self) -> usize {
        self.support_vectors.len() / self.n_features.max(1)
    }

    /// Decision values of every binary machine for a standardised `z`, as
    /// `(positive class, negative class, f)`; `f ≥ 0` votes for the positive class.
    /// `z` has one value per feature (features beyond that are ignored, missing ones
    /// contribute nothing to the distances).
    pub fn decision_values(&self, z: &[f64]) -> Vec<(usize, usize, f64)> {
        let mut kbuf = Vec::new();
        self.kernel_values(z, &mut kbuf);
        self.machines
            .iter()
            .map(|m| (m.positive, m.negative, Self::machine_value(m, &kbuf)))
            .collect()
    }

    /// `kbuf[j] = K(sv_j, z)` for every distinct support vector: squared distances by
    /// vertical loops over the feature-major copy (four features per pass over `kbuf`),
    /// then one vectorised pass of [`exp_nonpos`].
    fn kernel_values(&self, z: &[f64], kbuf: &mut Vec<f64>) {
        let d = self.n_features.max(1);
        let n_sv = self.sv_by_feature.len() / d;
        let z = &z[..z.len().min(self.n_features)];
        kbuf.clear();
        kbuf.resize(n_sv, 0.0);
        let col = |k: usize| &self.sv_by_feature[k * n_sv..(k + 1) * n_sv];
        let mut quads = z.chunks_exact(4);
        for (q, zq) in quads.by_ref().enumerate() {
            let k = 4 * q;
            let (z0, z1, z2, z3) = (zq[0], zq[1], zq[2], zq[3]);
            for ((((o, &a), &b), &c), &e) in kbuf
                .iter_mut()
                .zip(col(k))
                .zip(col(k + 1))
                .zip(col(k + 2))
                .zip(col(k + 3))
            {
                let (a, b, c, e) = (a - z0, b - z1, c - z2, e - z3);
                *o += (a * a + b * b) + (c * c + e * e);
            }
        }
        let done = z.len() - quads.remainder().len();
        for (k, &zk) in quads.remainder().iter().enumerate() {
            for (o, &a) in kbuf.iter_mut().zip(col(done + k)) {
                let t = a - zk;
                *o += t * t;
            }
        }
        let g = self.gamma;
        kbuf.iter_mut().for_each(|v| *v = exp_nonpos(-g * *v));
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
        self.vote(kbuf, n_classes)
    }

    /// Voting class, soft-vote scores, and (for a calibrated model) the coupled Platt
    /// probabilities for a standardised `z`.
    pub(crate) fn predict_full(
        &self,
        z: &[f64],
        n_classes: usize,
        kbuf: &mut Vec<f64>,
    ) -> (usize, Vec<f64>, Option<Vec<f64>>) {
        self.kernel_values(z, kbuf);
        let (class, scores) = self.vote(kbuf, n_classes);
        (class, scores, self.probabilities(kbuf, n_classes))
    }

    /// Class probabilities by pairwise coupling ([`crate::couple_pairwise`]) of the machines'
    /// sigmoids, each clipped to `[10⁻⁷, 1 − 10⁻⁷]`, over the classes present in training
    /// (absent classes get 0). `None` for an uncalibrated model.
    fn probabilities(&self, kbuf: &[f64], n_classes: usize) -> Option<Vec<f64>> {
        let mut present = vec![usize::MAX; n_classes];
        let mut classes = Vec::new();
        for m in &self.machines {
            for c in [m.positive, m.negative] {
                if present[c] == usize::MAX {
                    present[c] = 0;
                    classes.push(c);
                }
            }
        }
        classes.sort_unstable();
        for (slot, &c) in classes.iter().enumerate() {
            present[c] = slot;
        }
        let k = classes.len();
        let mut r = vec![0.5; k * k];
        for m in &self.machines {
            let p = m
                .sigmoid?
                .probability(Self::machine_value(m, kbuf))
                .clamp(MIN_PROB, 1.0 - MIN_PROB);
            let (i, j) = (present[m.positive], present[m.negative]);
            r[i * k + j] = p;
            r[j * k + i] = 1.0 - p;
        }
        let p = couple(k, |i, j| r[i * k + j]);
        let mut out = vec![0.0; n_classes];
        for (&c, v) in classes.iter().zip(p) {
            out[c] = v;
        }
        Some(out)
    }

    /// Class and scores from the kernel values of all support vectors (see
    /// [`Self::predict_std`]).
    fn vote(&self, kbuf: &[f64], n_classes: usize) -> (usize, Vec<f64>) {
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
        // One-vs-one: one machine for each pair of classes, k(k − 1)/2 in all.
        let pairs = n_classes * n_classes.saturating_sub(1) / 2;
        if self.machines.len() != pairs {
            return bad(format!(
                "SVM has {} binary machines; one-vs-one over {n_classes} classes needs {pairs}",
                self.machines.len()
            ));
        }
        let mut seen = std::collections::BTreeSet::new();
        for m in &self.machines {
            if !seen.insert((m.positive.min(m.negative), m.positive.max(m.negative))) {
                return bad(format!(
                    "SVM has two machines for classes {} and {}",
                    m.positive, m.negative
                ));
            }
        }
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
            if m.sigmoid.is_some_and(|s| !s.is_finite()) {
                return bad("SVM Platt sigmoid is not finite".into());
            }
        }
        if self.support_vectors.iter().any(|v| !v.is_finite()) {
            return bad("support vectors are not finite".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use linfa::prelude::*;
    use ndarray::{Array1, Array2};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Two overlapping Gaussian classes in `d` dimensions (so that the solution has free,
    /// bounded and zero coefficients), `n` points each, plus `n` held-out points.
    fn overlapping(n: usize, d: usize, seed: u64) -> (Vec<f64>, Vec<usize>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut normal = || -> f64 {
            let u: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
            let v: f64 = rng.random();
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        let (mut x, mut y, mut test) = (vec![], vec![], vec![]);
        for i in 0..2 * n {
            let class = i % 2;
            for j in 0..d {
                x.push(normal() + if j == 0 { 1.5 * class as f64 } else { 0.0 });
            }
            y.push(class);
        }
        for _ in 0..n * d {
            test.push(1.5 * normal());
        }
        (x, y, test)
    }

    fn linfa_binary(
        x: &[f64],
        d: usize,
        y: &[usize],
        c: f64,
        gamma: f64,
        eps: f64,
    ) -> (f64, Vec<f64>) {
        let records = Array2::from_shape_vec((y.len(), d), x.to_vec()).expect("shape");
        let targets: Array1<bool> = y.iter().map(|&l| l == 0).collect();
        let svm = linfa_svm::Svm::<f64, bool>::params()
            .pos_neg_weights(c, c)
            .gaussian_kernel(1.0 / gamma)
            .eps(eps)
            .shrinking(false)
            .fit(&linfa::DatasetBase::new(records, targets))
            .expect("linfa fit");
        (svm.rho, svm.alpha.to_vec())
    }

    fn decision(
        x: &[f64],
        d: usize,
        coef: &[(usize, f64)],
        rho: f64,
        gamma: f64,
        z: &[f64],
    ) -> f64 {
        coef.iter()
            .map(|&(i, a)| {
                let s: f64 = (0..d).map(|k| (x[i * d + k] - z[k]).powi(2)).sum();
                a * (-gamma * s).exp()
            })
            .sum::<f64>()
            - rho
    }

    #[test]
    fn smo_matches_linfa_svm_decisions_and_support_set() {
        let (n, d) = (60, 4);
        let (x, y, test) = overlapping(n, d, 3);
        let groups: Vec<String> = (0..y.len()).map(|i| i.to_string()).collect();
        let view = TrainView {
            x: &x,
            d,
            labels: &y,
            groups: &groups,
            n_classes: 2,
        };
        let rows: Vec<usize> = (0..y.len()).collect();
        let d2 = sq_dist_matrix(&x, y.len(), d);
        for (c, gamma) in [(0.5, 0.2), (10.0, 0.25), (1000.0, 1.0)] {
            let eps = 1e-8;
            let shared = SharedKernel::new(gamma, &d2, y.len());
            for sk in [None, Some(&shared)] {
                let (rho, svs) = fit_binary(&view, &rows, 0, 1, c, gamma, eps, sk);
                let (rho_ref, alpha_ref) = linfa_binary(&x, d, &y, c, gamma, eps);
                let svs_ref: Vec<(usize, f64)> = alpha_ref
                    .iter()
                    .enumerate()
                    .filter(|(_, a)| a.abs() > ALPHA_EPS)
                    .map(|(i, &a)| (i, a))
                    .collect();
                let ours: Vec<usize> = svs.iter().map(|s| s.0).collect();
                let theirs: Vec<usize> = svs_ref.iter().map(|s| s.0).collect();
                assert_eq!(ours, theirs, "support set at C={c}, γ={gamma}");
                assert!((rho - rho_ref).abs() < 1e-5, "ρ {rho} vs {rho_ref}");
                for z in test.chunks_exact(d).chain(x.chunks_exact(d)) {
                    let f = decision(&x, d, &svs, rho, gamma, z);
                    let f_ref = decision(&x, d, &svs_ref, rho_ref, gamma, z);
                    assert!(
                        (f - f_ref).abs() < 1e-5,
                        "C={c}, γ={gamma}: f {f} vs {f_ref}"
                    );
                }
            }
        }
    }

    /// The KKT conditions of the C-SVC dual, checked on the solution independently of the
    /// solver: `Σ y_i α_i = 0`, `0 ≤ α_i ≤ C`, and `y_i f(x_i) ≥ 1` where `α_i = 0`, `= 1` where
    /// `0 < α_i < C`, `≤ 1` where `α_i = C` (each up to the stopping tolerance).
    #[test]
    fn smo_solution_satisfies_kkt_conditions() {
        let (n, d) = (80, 3);
        let (x, y, _) = overlapping(n, d, 11);
        let groups: Vec<String> = (0..y.len()).map(|i| i.to_string()).collect();
        let view = TrainView {
            x: &x,
            d,
            labels: &y,
            groups: &groups,
            n_classes: 2,
        };
        let rows: Vec<usize> = (0..y.len()).collect();
        let (c, gamma, eps) = (5.0, 0.3, 1e-6);
        let (rho, svs) = fit_binary(&view, &rows, 0, 1, c, gamma, eps, None);
        let sum: f64 = svs.iter().map(|s| s.1).sum();
        assert!(sum.abs() < 1e-9, "Σ y α = {sum}");
        let mut alpha = vec![0.0; y.len()];
        for &(i, a) in &svs {
            alpha[i] = a.abs();
            assert_eq!(a > 0.0, y[i] == 0, "sign of coefficient {i}");
        }
        let (mut n_free, mut n_bound) = (0, 0);
        for i in 0..y.len() {
            let yi = if y[i] == 0 { 1.0 } else { -1.0 };
            let m = yi * decision(&x, d, &svs, rho, gamma, &x[i * d..(i + 1) * d]);
            let a = alpha[i];
            assert!(a <= c + 1e-12, "α_{i} = {a} > C");
            if a <= ALPHA_EPS {
                assert!(m >= 1.0 - 2.0 * eps, "α_{i} = 0 but y f = {m}");
            } else if a >= c - 1e-12 {
                n_bound += 1;
                assert!(m <= 1.0 + 2.0 * eps, "α_{i} = C but y f = {m}");
            } else {
                n_free += 1;
                assert!((m - 1.0).abs() <= 2.0 * eps, "free α_{i} but y f = {m}");
            }
        }
        assert!(
            n_free > 0 && n_bound > 0,
            "free {n_free}, bounded {n_bound}"
        );
    }

    /// Prediction's kernel path (feature-major, four features per pass, fast exp) against a
    /// direct evaluation of `Σ coef_j exp(−γ‖sv_j − z‖²) − ρ` from the stored form, and the
    /// stored form survives a JSON round trip without the derived copy.
    #[test]
    fn decision_values_match_direct_kernel_sums_and_round_trip() {
        let (n, d) = (30, 7); // 7 = one block of four + a remainder of three
        let (x, y, test) = overlapping(n, d, 5);
        let y3: Vec<usize> = y
            .iter()
            .enumerate()
            .map(|(i, &l)| l + (i % 3 == 0) as usize)
            .collect();
        let groups: Vec<String> = (0..y.len()).map(|i| i.to_string()).collect();
        let view = TrainView {
            x: &x,
            d,
            labels: &y3,
            groups: &groups,
            n_classes: 3,
        };
        let rows: Vec<usize> = (0..y.len()).collect();
        let (model, _) = SvmModel::fit_fixed(&view, &rows, 3.0, 0.2, 1e-3, None).expect("fit");
        assert_eq!(model.machines.len(), 3);
        for z in test.chunks_exact(d) {
            let got = model.decision_values(z);
            for (m, &(p, q, f)) in model.machines.iter().zip(&got) {
                assert_eq!((m.positive, m.negative), (p, q));
                let direct =
                    m.sv.iter()
                        .zip(&m.coef)
                        .map(|(&j, &a)| {
                            let s = &model.support_vectors[j as usize * d..(j as usize + 1) * d];
                            let d2: f64 = s.iter().zip(z).map(|(u, v)| (u - v) * (u - v)).sum();
                            a * (-model.gamma * d2).exp()
                        })
                        .sum::<f64>()
                        - m.rho;
                assert!(
                    (f - direct).abs() < 1e-12 * (1.0 + direct.abs()),
                    "{f} vs {direct}"
                );
            }
        }
        let json = serde_json::to_value(&model).expect("serialise");
        assert!(
            json.get("sv_by_feature").is_none(),
            "derived copy is not stored"
        );
        assert!(json.get("support_vectors").is_some());
        let back: SvmModel = serde_json::from_value(json).expect("deserialise");
        assert_eq!(back, model);
    }

    /// The shared-kernel path (one matrix per γ, sliced) and the per-problem path give the
    /// same model bit for bit, grid search and CV predictions included.
    #[test]
    fn shared_and_per_problem_kernels_give_identical_models() {
        let (n, d) = (24, 5);
        let (x, y, _) = overlapping(n, d, 8);
        let y3: Vec<usize> = y
            .iter()
            .enumerate()
            .map(|(i, &l)| l + usize::from(i % 4 == 0))
            .collect();
        let groups: Vec<String> = (0..y.len()).map(|i| format!("g{}", i / 3)).collect();
        let view = TrainView {
            x: &x,
            d,
            labels: &y3,
            groups: &groups,
            n_classes: 3,
        };
        let cfg = SvmConfig {
            c_grid: vec![1.0, 30.0],
            gamma_relative_grid: vec![0.5, 2.0],
            cv_folds: 3,
            ..SvmConfig::default()
        };
        let shared = SvmModel::fit_shared_up_to(&cfg, &view, usize::MAX).expect("shared");
        let own = SvmModel::fit_shared_up_to(&cfg, &view, 0).expect("per problem");
        assert_eq!(shared.search.len(), 4);
        assert_eq!(shared, own);
    }
}
