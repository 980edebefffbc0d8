//! The paper's "wide neural network" (MATLAB `fitcnet`-like): one fully connected hidden
//! layer of ReLU units, a softmax output, cross-entropy with an L2 penalty, trained by L-BFGS
//! (argmin), the penalty chosen by grouped cross-validation.
//!
//! On standardised inputs `z ∈ ℝ^d` (the model's [`crate::Scaler`]):
//!
//! ```text
//! a = W₁ z + b₁ ∈ ℝ^h,   r = max(a, 0),   u = W₂ r + b₂ ∈ ℝ^K,   p = softmax(u)
//! J(θ) = (1/n) Σ_i −ln p_{y_i}(z_i) + (λ/2) (‖W₁‖² + ‖W₂‖²)
//! ```
//!
//! (biases are not penalised). The gradient is back-propagation:
//! `δ₂ = p − e_y`, `∂W₂ = δ₂ rᵀ`, `δ₁ = (W₂ᵀ δ₂) ⊙ 1[a > 0]`, `∂W₁ = δ₁ zᵀ`, averaged over
//! the rows, plus `λ W`. Rows are processed in fixed chunks whose partial sums are added in
//! chunk order, so the result does not depend on the thread count.

use std::cell::RefCell;

use argmin::core::{CostFunction, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cv::group_k_fold;
use crate::error::{ClassifyError, Result};
use crate::kernel::dot;
use crate::metrics::{ConfusionMatrix, Metrics};

/// Hyper-parameters of the wide neural network and of its penalty search.
///
/// The penalty is `λ = λ_n / n` for `λ_n` in `lambda_grid` and `n` training rows (MATLAB
/// searches `Lambda` on the same `1/n` scale). Each `λ` is scored by the balanced accuracy
/// of grouped `cv_folds`-fold cross-validation (ties: the lower held-out cross-entropy,
/// then the first in grid order); the best is refitted on all training rows. A one-value
/// grid skips the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NnConfig {
    /// Hidden ReLU units (≥ 1); `fitcnet`'s wide preset uses 100.
    pub hidden_units: usize,
    /// Candidate `λ · n` values (each ≥ 0 and finite).
    pub lambda_grid: Vec<f64>,
    /// Folds of the inner grouped cross-validation (≥ 2; reduced to the number of groups).
    pub cv_folds: usize,
    /// L-BFGS iteration limit (≥ 1).
    pub max_iterations: u64,
    /// Stop when the gradient's Euclidean norm falls below this (> 0; `fitcnet`'s
    /// `GradientTolerance`).
    pub gradient_tolerance: f64,
    /// Stop when the objective changes by less than this between two iterations (≥ 0, 0
    /// disables; `fitcnet`'s `LossTolerance`).
    pub loss_tolerance: f64,
    /// Seed of the weight initialisation and of the folds.
    pub seed: u64,
}

impl Default for NnConfig {
    fn default() -> Self {
        Self {
            hidden_units: 100,
            lambda_grid: vec![1e-4, 1e-3, 1e-2, 1e-1],
            cv_folds: 5,
            max_iterations: 1000,
            gradient_tolerance: 1e-6,
            loss_tolerance: 1e-6,
            seed: 0,
        }
    }
}

impl NnConfig {
    /// Checks every hyper-parameter; called before any fitting starts.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, value: String, reason: &'static str| {
            Err(ClassifyError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if self.hidden_units == 0 {
            return bad("nn.hidden_units", "0".into(), "at least one hidden unit");
        }
        if self.lambda_grid.is_empty() {
            return bad("nn.lambda", "[]".into(), "give at least one value");
        }
        if let Some(&v) = self
            .lambda_grid
            .iter()
            .find(|&&v| !(v.is_finite() && v >= 0.0))
        {
            return bad("nn.lambda", v.to_string(), "must be finite and ≥ 0");
        }
        if self.max_iterations == 0 {
            return bad("nn.max_iterations", "0".into(), "at least one iteration");
        }
        if !(self.gradient_tolerance.is_finite() && self.gradient_tolerance > 0.0) {
            return bad(
                "nn.gradient_tolerance",
                self.gradient_tolerance.to_string(),
                "must be finite and > 0",
            );
        }
        if !(self.loss_tolerance.is_finite() && self.loss_tolerance >= 0.0) {
            return bad(
                "nn.loss_tolerance",
                self.loss_tolerance.to_string(),
                "must be finite and ≥ 0",
            );
        }
        if self.cv_folds < 2 && self.lambda_grid.len() > 1 {
            return bad(
                "nn.cv_folds",
                self.cv_folds.to_string(),
                "the penalty search needs at least 2 folds",
            );
        }
        Ok(())
    }
}

/// One point of the penalty search and its cross-validated scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LambdaPoint {
    /// Penalty λ (already divided by the number of training rows).
    pub lambda: f64,
    /// Pooled balanced accuracy over the inner folds, in [0, 1].
    pub cv_balanced_accuracy: f64,
    /// Mean held-out cross-entropy (nats per sample).
    pub cv_cross_entropy: f64,
}

/// A trained wide network on standardised features (see the module docs of the formulas).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NnModel {
    /// Penalty λ used for the final fit.
    pub lambda: f64,
    /// The penalty search, in grid order (empty when the grid had one value).
    pub search: Vec<LambdaPoint>,
    /// L-BFGS iterations of the final fit.
    pub iterations: u64,
    n_features: usize,
    n_classes: usize,
    hidden_units: usize,
    /// Row-major `h × d`, then `b₁` (h), row-major `K × h`, then `b₂` (K).
    params: Vec<f64>,
}

/// Rows per chunk of the loss and gradient sums (chunks run in parallel, their sums are
/// added in chunk order).
const CHUNK_ROWS: usize = 64;
/// Rows per block of the hidden-layer gradient update (one pass over `∂W₁` per block).
const BLOCK_ROWS: usize = 4;

/// Shapes of the network and views into its flat parameter vector.
#[derive(Clone, Copy)]
pub(crate) struct Shape {
    pub d: usize,
    pub h: usize,
    pub k: usize,
}

impl Shape {
    pub(crate) fn len(self) -> usize {
        self.h * self.d + self.h + self.k * self.h + self.k
    }
    fn split(self, p: &[f64]) -> (&[f64], &[f64], &[f64], &[f64]) {
        let (w1, rest) = p.split_at(self.h * self.d);
        let (b1, rest) = rest.split_at(self.h);
        let (w2, b2) = rest.split_at(self.k * self.h);
        (w1, b1, w2, b2)
    }
    fn split_mut(self, p: &mut [f64]) -> (&mut [f64], &mut [f64], &mut [f64], &mut [f64]) {
        let (w1, rest) = p.split_at_mut(self.h * self.d);
        let (b1, rest) = rest.split_at_mut(self.h);
        let (w2, b2) = rest.split_at_mut(self.k * self.h);
        (w1, b1, w2, b2)
    }

    /// He-uniform hidden weights `U(±√(6/d))` (ReLU), Glorot-uniform output weights
    /// `U(±√(6/(h + K)))`, zero biases, all drawn from ChaCha8 under `seed`.
    pub(crate) fn initial(self, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut p = vec![0.0; self.len()];
        let (w1, _, w2, _) = self.split_mut(&mut p);
        let s1 = (6.0 / self.d as f64).sqrt();
        w1.iter_mut()
            .for_each(|w| *w = s1 * (2.0 * rng.random::<f64>() - 1.0));
        let s2 = (6.0 / (self.h + self.k) as f64).sqrt();
        w2.iter_mut()
            .for_each(|w| *w = s2 * (2.0 * rng.random::<f64>() - 1.0));
        p
    }

    /// Logits `u` of one row; `a` receives the hidden pre-activations.
    fn forward(self, p: &[f64], z: &[f64], a: &mut [f64], u: &mut [f64]) {
        let (w1, b1, _, _) = self.split(p);
        for (j, aj) in a.iter_mut().enumerate() {
            *aj = dot(&w1[j * self.d..(j + 1) * self.d], z) + b1[j];
        }
        self.output(p, a, u);
    }

    /// Hidden pre-activations of a block of rows (`zs` row-major, `a` row-major
    /// `rows × h`): unit by unit, so that each weight row serves every row of the block
    /// while it is in cache. Same values as [`Shape::forward`].
    fn hidden_block(self, p: &[f64], zs: &[f64], a: &mut [f64]) {
        let (w1, b1, _, _) = self.split(p);
        let rows = zs.len() / self.d;
        for (j, w) in w1.chunks_exact(self.d).enumerate() {
            for r in 0..rows {
                a[r * self.h + j] = dot(w, &zs[r * self.d..(r + 1) * self.d]) + b1[j];
            }
        }
    }

    /// Logits `u` from the hidden pre-activations `a`.
    fn output(self, p: &[f64], a: &[f64], u: &mut [f64]) {
        let (_, _, w2, b2) = self.split(p);
        for (c, uc) in u.iter_mut().enumerate() {
            let row = &w2[c * self.h..(c + 1) * self.h];
            *uc = row
                .iter()
                .zip(a.iter())
                .map(|(w, &x)| if x > 0.0 { w * x } else { 0.0 })
                .sum::<f64>()
                + b2[c];
        }
    }
}

/// Softmax in place; returns `ln Σ exp(u)` (for the cross-entropy).
fn softmax(u: &mut [f64]) -> f64 {
    let max = u.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let mut s = 0.0;
    for v in u.iter_mut() {
        *v = (*v - max).exp();
        s += *v;
    }
    u.iter_mut().for_each(|v| *v /= s);
    max + s.ln()
}

/// Parameters with the cost and gradient there.
type Evaluated = (Vec<f64>, f64, Vec<f64>);

/// The penalised cross-entropy of a network on standardised rows, for argmin.
pub(crate) struct Objective<'a> {
    pub shape: Shape,
    /// Row-major `n × d`.
    pub x: &'a [f64],
    pub labels: &'a [usize],
    pub lambda: f64,
    /// The last (parameters, cost, gradient): L-BFGS asks for cost and gradient at the
    /// same point.
    cache: RefCell<Option<Evaluated>>,
}

impl<'a> Objective<'a> {
    pub(crate) fn new(shape: Shape, x: &'a [f64], labels: &'a [usize], lambda: f64) -> Self {
        Self {
            shape,
            x,
            labels,
            lambda,
            cache: RefCell::new(None),
        }
    }

    /// `(J(θ), ∇J(θ))`.
    pub(crate) fn cost_and_gradient(&self, p: &[f64]) -> (f64, Vec<f64>) {
        if let Some((q, c, g)) = self.cache.borrow().as_ref() {
            if q.as_slice() == p {
                return (*c, g.clone());
            }
        }
        let (c, g) = self.evaluate(p);
        *self.cache.borrow_mut() = Some((p.to_vec(), c, g.clone()));
        (c, g)
    }

    fn evaluate(&self, p: &[f64]) -> (f64, Vec<f64>) {
        let s = self.shape;
        let n = self.labels.len();
        let partial: Vec<(f64, Vec<f64>)> = self
            .x
            .par_chunks(CHUNK_ROWS * s.d)
            .zip(self.labels.par_chunks(CHUNK_ROWS))
            .map(|(xs, ys)| {
                let mut g = vec![0.0; s.len()];
                let mut loss = 0.0;
                let mut u = vec![0.0; s.k];
                // Per block of rows: hidden activations and hidden deltas, row-major.
                let mut a = vec![0.0; BLOCK_ROWS * s.h];
                let mut d1 = vec![0.0; BLOCK_ROWS * s.h];
                let zero = vec![0.0; s.d];
                let (_, _, w2, _) = s.split(p);
                for (zb, yb) in xs.chunks(BLOCK_ROWS * s.d).zip(ys.chunks(BLOCK_ROWS)) {
                    let (gw1, gb1, gw2, gb2) = s.split_mut(&mut g);
                    d1.iter_mut().for_each(|v| *v = 0.0);
                    s.hidden_block(p, zb, &mut a);
                    for (r, &y) in yb.iter().enumerate() {
                        let ar = &a[r * s.h..(r + 1) * s.h];
                        s.output(p, ar, &mut u);
                        let uy = u[y];
                        // −ln p_y = ln Σ exp(u) − u_y, exact however small p_y is.
                        loss += softmax(&mut u) - uy;
                        u[y] -= 1.0; // δ₂ = p − e_y
                        let dr = &mut d1[r * s.h..(r + 1) * s.h];
                        for (c, &dc) in u.iter().enumerate() {
                            gb2[c] += dc;
                            let grow = &mut gw2[c * s.h..(c + 1) * s.h];
                            let wrow = &w2[c * s.h..(c + 1) * s.h];
                            for (((gw, dj), &aj), &w) in
                                grow.iter_mut().zip(dr.iter_mut()).zip(ar.iter()).zip(wrow)
                            {
                                if aj > 0.0 {
                                    *gw += dc * aj;
                                    *dj += dc * w; // δ₁ = (W₂ᵀδ₂) ⊙ 1[a > 0]
                                }
                            }
                        }
                    }
                    // ∂W₁ += Σ_r δ₁ᵣ zᵣᵀ, four rows per pass over each weight row (rows past
                    // the block's end are zero rows with zero deltas).
                    let nb = yb.len();
                    let z_of = |r: usize| {
                        if r < nb {
                            &zb[r * s.d..(r + 1) * s.d]
                        } else {
                            &zero[..]
                        }
                    };
                    let (z0, z1, z2, z3) = (z_of(0), z_of(1), z_of(2), z_of(3));
                    for j in 0..s.h {
                        let c = [d1[j], d1[s.h + j], d1[2 * s.h + j], d1[3 * s.h + j]];
                        if c == [0.0; 4] {
                            continue;
                        }
                        gb1[j] += (c[0] + c[1]) + (c[2] + c[3]);
                        let row = &mut gw1[j * s.d..(j + 1) * s.d];
                        for ((((gw, &x0), &x1), &x2), &x3) in
                            row.iter_mut().zip(z0).zip(z1).zip(z2).zip(z3)
                        {
                            *gw += (c[0] * x0 + c[1] * x1) + (c[2] * x2 + c[3] * x3);
                        }
                    }
                }
                (loss, g)
            })
            .collect();
        let mut loss = 0.0;
        let mut g = vec![0.0; s.len()];
        for (l, gc) in partial {
            loss += l;
            g.iter_mut().zip(&gc).for_each(|(a, b)| *a += b);
        }
        let inv_n = 1.0 / n.max(1) as f64;
        loss *= inv_n;
        g.iter_mut().for_each(|v| *v *= inv_n);
        // L2 penalty on the weights (not the biases).
        let (w1, _, w2, _) = s.split(p);
        let (gw1, _, gw2, _) = s.split_mut(&mut g);
        let mut sq = 0.0;
        for (gw, &w) in gw1.iter_mut().zip(w1).chain(gw2.iter_mut().zip(w2)) {
            *gw += self.lambda * w;
            sq += w * w;
        }
        (loss + 0.5 * self.lambda * sq, g)
    }
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.cost_and_gradient(p).0)
    }
}

impl Gradient for Objective<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        Ok(self.cost_and_gradient(p).1)
    }
}

/// L-BFGS memory (MATLAB's `fitcnet` keeps 15 pairs).
const LBFGS_MEMORY: usize = 15;

/// Minimises the objective from the seeded initialisation; returns the best parameters and
/// the iterations taken.
fn train(
    shape: Shape,
    x: &[f64],
    labels: &[usize],
    lambda: f64,
    cfg: &NnConfig,
) -> Result<(Vec<f64>, u64)> {
    let init = shape.initial(cfg.seed);
    let problem = Objective::new(shape, x, labels, lambda);
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), LBFGS_MEMORY)
        .with_tolerance_grad(cfg.gradient_tolerance)
        .and_then(|s| s.with_tolerance_cost(cfg.loss_tolerance))
        .map_err(|e| ClassifyError::Network { source: e.into() })?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.param(init).max_iters(cfg.max_iterations))
        .run()
        .map_err(|e| ClassifyError::Network { source: e.into() })?;
    let iterations = result.state().get_iter();
    let best = result
        .state()
        .get_best_param()
        .or_else(|| result.state().get_param())
        .cloned()
        .ok_or_else(|| ClassifyError::Network {
            source: "L-BFGS returned no parameters".into(),
        })?;
    if best.iter().any(|v| !v.is_finite()) {
        return Err(ClassifyError::Network {
            source: "L-BFGS diverged to non-finite weights".into(),
        });
    }
    Ok((best, iterations))
}

impl NnModel {
    /// Penalty search by grouped CV, then the final fit on all rows.
    pub(crate) fn fit(
        cfg: &NnConfig,
        x: &[f64],
        d: usize,
        labels: &[usize],
        groups: &[String],
        n_classes: usize,
    ) -> Result<Self> {
        let n = labels.len();
        let shape = Shape {
            d,
            h: cfg.hidden_units,
            k: n_classes,
        };
        let lambdas: Vec<f64> = cfg.lambda_grid.iter().map(|&l| l / n as f64).collect();
        let mut search = Vec::new();
        let mut lambda = lambdas[0];
        if lambdas.len() > 1 {
            let n_groups = {
                let mut g: Vec<&String> = groups.iter().collect();
                g.sort_unstable();
                g.dedup();
                g.len()
            };
            let folds = group_k_fold(labels, groups, cfg.cv_folds.min(n_groups), cfg.seed)?;
            let jobs: Vec<(usize, usize)> = (0..lambdas.len())
                .flat_map(|li| (0..folds.len()).map(move |fi| (li, fi)))
                .collect();
            // Per job: (truth, predicted class, −ln p_truth) of the held-out rows.
            type Held = Vec<(usize, usize, f64)>;
            let per_job: Vec<Held> = jobs
                .par_iter()
                .map(|&(li, fi)| -> Result<Held> {
                    let f = &folds[fi];
                    let xs: Vec<f64> = f
                        .train
                        .iter()
                        .flat_map(|&i| x[i * d..(i + 1) * d].iter().copied())
                        .collect();
                    let ys: Vec<usize> = f.train.iter().map(|&i| labels[i]).collect();
                    let (params, _) = train(shape, &xs, &ys, lambdas[li], cfg)?;
                    let model = Self::from_parts(shape, params, lambdas[li]);
                    Ok(f.test
                        .iter()
                        .map(|&i| {
                            let (c, p) = model.predict_std(&x[i * d..(i + 1) * d]);
                            (labels[i], c, -p[labels[i]].max(1e-300).ln())
                        })
                        .collect())
                })
                .collect::<Result<_>>()?;
            let class_names: Vec<String> = (0..n_classes).map(|c| c.to_string()).collect();
            for (li, &l) in lambdas.iter().enumerate() {
                let held: Vec<&(usize, usize, f64)> = jobs
                    .iter()
                    .zip(&per_job)
                    .filter(|((lj, _), _)| *lj == li)
                    .flat_map(|(_, h)| h.iter())
                    .collect();
                let truth: Vec<usize> = held.iter().map(|h| h.0).collect();
                let pred: Vec<usize> = held.iter().map(|h| h.1).collect();
                let cm = ConfusionMatrix::new(&class_names, &truth, &pred)?;
                search.push(LambdaPoint {
                    lambda: l,
                    cv_balanced_accuracy: Metrics::from_confusion(&cm).balanced_accuracy,
                    cv_cross_entropy: held.iter().map(|h| h.2).sum::<f64>()
                        / held.len().max(1) as f64,
                });
            }
            let mut best = 0;
            for (i, p) in search.iter().enumerate() {
                let b = &search[best];
                if p.cv_balanced_accuracy > b.cv_balanced_accuracy
                    || (p.cv_balanced_accuracy == b.cv_balanced_accuracy
                        && p.cv_cross_entropy < b.cv_cross_entropy)
                {
                    best = i;
                }
            }
            lambda = search[best].lambda;
        }
        let (params, iterations) = train(shape, x, labels, lambda, cfg)?;
        let mut model = Self::from_parts(shape, params, lambda);
        model.search = search;
        model.iterations = iterations;
        Ok(model)
    }

    fn from_parts(shape: Shape, params: Vec<f64>, lambda: f64) -> Self {
        Self {
            lambda,
            search: Vec::new(),
            iterations: 0,
            n_features: shape.d,
            n_classes: shape.k,
            hidden_units: shape.h,
            params,
        }
    }

    fn shape(&self) -> Shape {
        Shape {
            d: self.n_features,
            h: self.hidden_units,
            k: self.n_classes,
        }
    }

    /// Number of hidden units.
    pub fn hidden_units(&self) -> usize {
        self.hidden_units
    }

    /// Class (argmax, lower index on ties) and softmax posteriors for a standardised `z`.
    pub(crate) fn predict_std(&self, z: &[f64]) -> (usize, Vec<f64>) {
        let s = self.shape();
        let (mut a, mut u) = (vec![0.0; s.h], vec![0.0; s.k]);
        s.forward(&self.params, z, &mut a, &mut u);
        softmax(&mut u);
        (crate::model::argmax(&u), u)
    }

    pub(crate) fn validate(&self, n_features: usize, n_classes: usize) -> Result<()> {
        let ok = self.n_features == n_features
            && self.n_classes == n_classes
            && self.hidden_units > 0
            && self.params.len() == self.shape().len()
            && self.params.iter().all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(ClassifyError::CorruptModel {
                reason: "network weights do not fit the classes and features".into(),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic gradient against central differences `(J(θ + h e_i) − J(θ − h e_i)) / 2h`
    /// on every parameter of a small network (relative error < 1e-5). Inputs are drawn
    /// away from ReLU kinks by the continuous distribution, and the step is small enough that
    /// no pre-activation changes sign.
    #[test]
    fn gradient_matches_central_differences() {
        let shape = Shape { d: 4, h: 6, k: 3 };
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 25;
        let x: Vec<f64> = (0..n * shape.d)
            .map(|_| 2.0 * rng.random::<f64>() - 1.0)
            .collect();
        let y: Vec<usize> = (0..n).map(|i| i % 3).collect();
        let mut p = shape.initial(4);
        // Non-zero biases so that their gradients are exercised away from the start.
        let (_, b1, _, b2) = shape.split_mut(&mut p);
        b1.iter_mut()
            .for_each(|b| *b = 0.1 * (rng.random::<f64>() - 0.5));
        b2.iter_mut().for_each(|b| *b = rng.random::<f64>() - 0.5);
        let obj = Objective::new(shape, &x, &y, 0.03);
        let (_, g) = obj.evaluate(&p);
        let h = 1e-6;
        let mut worst = 0.0f64;
        for i in 0..p.len() {
            let mut q = p.clone();
            q[i] = p[i] + h;
            let fp = obj.evaluate(&q).0;
            q[i] = p[i] - h;
            let fm = obj.evaluate(&q).0;
            let fd = (fp - fm) / (2.0 * h);
            let rel = (g[i] - fd).abs() / (g[i].abs().max(fd.abs()).max(1e-3));
            worst = worst.max(rel);
        }
        assert!(worst < 1e-5, "worst relative gradient error {worst:e}");
    }

    /// The loss of a network with zero weights is ln K (uniform softmax) whatever the data.
    #[test]
    fn zero_network_loss_is_ln_k() {
        let shape = Shape { d: 3, h: 5, k: 4 };
        let x = vec![0.3, -1.0, 2.0, 0.0, 0.5, -0.2];
        let y = vec![1, 3];
        let obj = Objective::new(shape, &x, &y, 1.0);
        let (c, _) = obj.evaluate(&vec![0.0; shape.len()]);
        assert!((c - 4f64.ln()).abs() < 1e-14, "{c}");
    }
}
