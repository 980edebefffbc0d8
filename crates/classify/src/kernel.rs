//! Gaussian kernel matrices: squared distances in parallel and a branch-free `exp` that the
//! compiler vectorises, both bit-reproducible.

use rayon::prelude::*;

/// Squared Euclidean distances between all pairs of `m` rows of length `d` (`x` row-major,
/// `m × d`), as an `m × m` row-major matrix, rows in parallel.
///
/// Each entry is the direct sum `Σ_k (a_k − b_k)²` ([`sq_dist`]; no `‖a‖² + ‖b‖² − 2a·b`
/// cancellation) in a fixed order in plain IEEE arithmetic: the same bits on every machine,
/// thread count and optimisation level (a BLAS-style product would pick FMA or AVX-512
/// kernels at run time and change the last bits, and with them the trained model). The
/// matrix is exactly symmetric with a zero diagonal.
pub(crate) fn sq_dist_matrix(x: &[f64], m: usize, d: usize) -> Vec<f64> {
    debug_assert_eq!(x.len(), m * d);
    let row = |i: usize| &x[i * d..(i + 1) * d];
    let mut out = vec![0.0; m * m];
    out.par_chunks_mut(m.max(1)).enumerate().for_each(|(i, o)| {
        for (j, v) in o.iter_mut().enumerate().skip(i + 1) {
            *v = sq_dist(row(i), row(j));
        }
    });
    for i in 0..m {
        for j in 0..i {
            out[i * m + j] = out[j * m + i];
        }
    }
    out
}

/// `Σ term(a_k, b_k)` with eight independent accumulators: breaks the add latency chain and
/// lets the compiler use SIMD (a plain `.sum()` is a serial chain).
#[inline(always)]
fn sum8(a: &[f64], b: &[f64], term: impl Fn(f64, f64) -> f64) -> f64 {
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += term(x[k], y[k]);
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (&x, &y) in ra.iter().zip(rb) {
        s += term(x, y);
    }
    s
}

/// Squared Euclidean distance ([`sum8`] of `(a − b)²`).
#[inline]
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    sum8(a, b, |x, y| (x - y) * (x - y))
}

/// Inner product ([`sum8`] of `a · b`).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    sum8(a, b, |x, y| x * y)
}

/// `out[i] = exp(−γ · d2[i])` for every element, with [`exp_nonpos`].
pub(crate) fn gaussian_from_sq_dist(gamma: f64, d2: &[f64], out: &mut [f64]) {
    debug_assert_eq!(d2.len(), out.len());
    for (o, &v) in out.iter_mut().zip(d2) {
        *o = exp_nonpos(-gamma * v);
    }
}

/// 1.5 · 2⁵²: adding it rounds a double of magnitude < 2⁵¹ to an integer (round to nearest
/// even) and leaves that integer in the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// ln 2 split in a high part with trailing zero bits (exact products with small integers)
/// and the remainder, as in Cody & Waite's range reduction.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // 0.693147180369123816490
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // 1.90821492927058770002e-10

/// `exp(x)` for `x ≤ 0` (any `x` below −708 gives 0, NaN stays NaN), with a relative error
/// of a few ulp, without branches or calls so that loops over slices vectorise.
///
/// Range reduction `x = k ln 2 + r` with integer `k` and `|r| ≤ ln 2 / 2`, then
/// `exp(r)` by its Taylor series to degree 13 (truncation below 2·10⁻¹⁷ relative) and
/// `2ᵏ` built directly in the exponent bits. Positive `x` up to about 709 also work.
#[inline]
pub(crate) fn exp_nonpos(x: f64) -> f64 {
    let t = x * std::f64::consts::LOG2_E + ROUND_MAGIC;
    let k = t - ROUND_MAGIC;
    let ki = (t.to_bits() as i64).wrapping_sub(ROUND_MAGIC.to_bits() as i64);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Horner on 1/n! coefficients, degree 13.
    let mut p = 1.0 / 6_227_020_800.0;
    p = p * r + 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    let scale = f64::from_bits((ki.wrapping_add(1023) as u64) << 52);
    let y = p * scale;
    if x < -708.0 {
        0.0
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exp_matches_std_exp() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -708.0 * i as f64 / 200_000.0;
            let (a, b) = (exp_nonpos(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
        }
        for x in [
            0.0,
            -1e-300,
            -1e-12,
            -0.5 * std::f64::consts::LN_2,
            1.0,
            50.0,
            700.0,
        ] {
            let (a, b) = (exp_nonpos(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
        }
        assert!(worst < 5e-16, "worst relative error {worst:e}");
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-1e6), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
        assert!(exp_nonpos(f64::NAN).is_nan());
    }

    #[test]
    fn distance_matrix_matches_direct_sums() {
        let (m, d) = (7, 5);
        let x: Vec<f64> = (0..m * d)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.7 + if i % d == 0 { 100.0 } else { 0.0 })
            .collect();
        let d2 = sq_dist_matrix(&x, m, d);
        for i in 0..m {
            for j in 0..m {
                let direct: f64 = (0..d).map(|k| (x[i * d + k] - x[j * d + k]).powi(2)).sum();
                let got = d2[i * m + j];
                assert!(
                    (got - direct).abs() <= 1e-13 * direct,
                    "{i},{j}: {got} vs {direct}"
                );
                assert_eq!(got, d2[j * m + i]);
            }
            assert_eq!(d2[i * m + i], 0.0);
        }
    }
}
