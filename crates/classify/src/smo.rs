//! A compact SMO solver for the binary C-SVC dual on a precomputed kernel matrix.
//!
//! This is LIBSVM's `Solver` (Fan, Chen & Lin 2005, "Working set selection using second
//! order information for training SVM", WSS 2), without shrinking: the whole kernel matrix
//! is in memory, so an iteration costs two row reads and an `O(m)` gradient update.
//! linfa-svm runs the same algorithm but keeps its solver entry point and kernel trait
//! private and rebuilds the kernel per problem with a scalar loop; the tests in
//! `svm.rs` check this solver against linfa-svm on the same problems.
//!
//! The dual, with `Q_ij = y_i y_j K_ij`:
//!
//! ```text
//! min_α ½ αᵀQα − eᵀα   s.t.  yᵀα = 0,  0 ≤ α_i ≤ C
//! ```
//!
//! Gradient `G = Qα − e`. The pair `(i, j)` maximally violating the KKT conditions to
//! first order picks `i = argmax_{t ∈ I_up} −y_t G_t`; `j` minimises the second-order
//! decrease `−b²/a` over `t ∈ I_low` with `b = m(α) + y_t G_t > 0`,
//! `a = K_ii + K_tt − 2K_it`. Stop when `m(α) − M(α) < ε`.

/// LIBSVM's floor for a non-positive curvature `a` (non-PD kernel rounding).
const TAU: f64 = 1e-12;

/// Result of one binary problem.
pub(crate) struct BinarySolution {
    /// Signed dual coefficients `y_i α_i` (positive for the positive class).
    pub coef: Vec<f64>,
    /// Threshold: `f(x) = Σ coef_i K(x_i, x) − rho`.
    pub rho: f64,
}

/// Solves the C-SVC dual for `m = y.len()` points.
///
/// `kernel(i)` returns row `i` of the `m × m` kernel matrix (length `m`); `diag` its
/// diagonal. `y[i]` is true for the positive class. `c > 0`, `eps > 0`.
pub(crate) fn solve_c_svc<'k>(
    kernel: impl Fn(usize) -> &'k [f64],
    diag: &[f64],
    y: &[bool],
    c: f64,
    eps: f64,
) -> BinarySolution {
    let m = y.len();
    let sign = |t: usize| if y[t] { 1.0 } else { -1.0 };
    let mut alpha = vec![0.0f64; m];
    // f_t = y_t G_t: the sign-free form of the gradient (LIBSVM's `-y_t G_t` is `-f_t`),
    // so that the update is a plain axpy, f += Δ_i K_i + Δ_j K_j with Δ = y Δα.
    let mut f: Vec<f64> = (0..m).map(|t| -sign(t)).collect();
    // I_up and I_low membership, kept up to date for the two changed variables.
    let up_of = |a: f64, p: bool| if p { a < c } else { a > 0.0 };
    let low_of = |a: f64, p: bool| if p { a > 0.0 } else { a < c };
    let mut up: Vec<bool> = y.iter().map(|&p| up_of(0.0, p)).collect();
    let mut low: Vec<bool> = y.iter().map(|&p| low_of(0.0, p)).collect();
    let mut obj = vec![0.0f64; m];
    let max_iter = (100 * m).max(10_000_000);
    for _ in 0..max_iter {
        // Working set selection 2 (second-order), as LIBSVM's select_working_set.
        let mut gmax = f64::NEG_INFINITY;
        let mut i_sel = usize::MAX;
        for (t, (&u, &ft)) in up.iter().zip(&f).enumerate() {
            if u && -ft >= gmax {
                gmax = -ft;
                i_sel = t;
            }
        }
        if i_sel == usize::MAX {
            break;
        }
        let i = i_sel;
        let k_i = kernel(i);
        let yi = sign(i);
        // −b²/a for every candidate in one branch-free (vectorisable) pass, +∞ elsewhere;
        // then the scalar arg-min (last index on ties, as LIBSVM's `<=`).
        let kii = diag[i];
        for ((((o, &l), &ft), &kit), &dt) in obj.iter_mut().zip(&low).zip(&f).zip(k_i).zip(diag) {
            let b = gmax + ft;
            let a = kii + dt - 2.0 * kit;
            let v = -(b * b) / if a > 0.0 { a } else { TAU };
            *o = if l && b > 0.0 { v } else { f64::INFINITY };
        }
        let mut gmax2 = f64::NEG_INFINITY;
        for (&l, &ft) in low.iter().zip(&f) {
            if l && ft >= gmax2 {
                gmax2 = ft;
            }
        }
        let mut j_sel = usize::MAX;
        let mut obj_min = f64::INFINITY;
        for (t, &v) in obj.iter().enumerate() {
            if v <= obj_min && v < f64::INFINITY {
                j_sel = t;
                obj_min = v;
            }
        }
        if gmax + gmax2 < eps || j_sel == usize::MAX {
            break;
        }
        let j = j_sel;
        let k_j = kernel(j);
        let yj = sign(j);
        // Two-variable sub-problem, clipped to the box (LIBSVM's update).
        let (old_i, old_j) = (alpha[i], alpha[j]);
        let (grad_i, grad_j) = (yi * f[i], yj * f[j]);
        let q_ij = yi * yj * k_i[j];
        if y[i] != y[j] {
            let quad = diag[i] + diag[j] + 2.0 * q_ij;
            let delta = (-grad_i - grad_j) / if quad > 0.0 { quad } else { TAU };
            let diff = alpha[i] - alpha[j];
            alpha[i] += delta;
            alpha[j] += delta;
            if diff > 0.0 {
                if alpha[j] < 0.0 {
                    alpha[j] = 0.0;
                    alpha[i] = diff;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = -diff;
            }
            // Equal bounds for both classes: C_i − C_j = 0.
            if diff > 0.0 {
                if alpha[i] > c {
                    alpha[i] = c;
                    alpha[j] = c - diff;
                }
            } else if alpha[j] > c {
                alpha[j] = c;
                alpha[i] = c + diff;
            }
        } else {
            let quad = diag[i] + diag[j] - 2.0 * q_ij;
            let delta = (grad_i - grad_j) / if quad > 0.0 { quad } else { TAU };
            let sum = alpha[i] + alpha[j];
            alpha[i] -= delta;
            alpha[j] += delta;
            if sum > c {
                if alpha[i] > c {
                    alpha[i] = c;
                    alpha[j] = sum - c;
                }
            } else if alpha[j] < 0.0 {
                alpha[j] = 0.0;
                alpha[i] = sum;
            }
            if sum > c {
                if alpha[j] > c {
                    alpha[j] = c;
                    alpha[i] = sum - c;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = sum;
            }
        }
        // G += Q_i Δα_i + Q_j Δα_j with Q_it = y_i y_t K_it, i.e. f += Δ_i K_i + Δ_j K_j.
        let di = yi * (alpha[i] - old_i);
        let dj = yj * (alpha[j] - old_j);
        for ((ft, &a), &b) in f.iter_mut().zip(k_i).zip(k_j) {
            *ft += di * a + dj * b;
        }
        for t in [i, j] {
            up[t] = up_of(alpha[t], y[t]);
            low[t] = low_of(alpha[t], y[t]);
        }
    }
    // ρ: mean of y_t G_t over free α, else the middle of the feasible interval.
    let (mut ub, mut lb) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut n_free, mut sum_free) = (0usize, 0.0f64);
    for t in 0..m {
        let yg = f[t];
        if alpha[t] >= c {
            if y[t] {
                lb = lb.max(yg);
            } else {
                ub = ub.min(yg);
            }
        } else if alpha[t] <= 0.0 {
            if y[t] {
                ub = ub.min(yg);
            } else {
                lb = lb.max(yg);
            }
        } else {
            n_free += 1;
            sum_free += yg;
        }
    }
    let rho = if n_free > 0 {
        sum_free / n_free as f64
    } else {
        (ub + lb) / 2.0
    };
    let coef = alpha
        .iter()
        .zip(y)
        .map(|(&a, &p)| if p { a } else { -a })
        .collect();
    BinarySolution { coef, rho }
}
