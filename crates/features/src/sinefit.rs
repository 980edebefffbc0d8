//! Least-squares sinusoid fits at a given angular frequency, in closed form.
//!
//! For a series x[n], n = 0..N−1, and angular frequency ω (rad/sample), the model is
//! x[n] ≈ c + a·cos(ωn) + b·sin(ωn) (or without c). The normal equations need only the sums
//! Σx, Σx·cos ωn, Σx·sin ωn (one pass over the data) and the Gram matrix of the basis, whose
//! entries are geometric series with closed forms:
//! Σ cos ωn = cos(ω(N−1)/2)·sin(Nω/2)/sin(ω/2), Σ sin ωn likewise with sin, and
//! Σ cos² ωn = (N + Σ cos 2ωn)/2, Σ sin² ωn = (N − Σ cos 2ωn)/2, Σ cos·sin = Σ sin 2ωn / 2.
//! The projected energy xᵀP x = bᵀθ with Mθ = b is the paper's x_kᵀ P_G(ω) x_k (eq. 7).

/// Samples per block: the phasor e^{jωn} of a block is e^{jω·start}·e^{jωi}, with the
/// table e^{jωi}, i < BLOCK, shared by all blocks and the block's base phasor exact.
const BLOCK: usize = 512;

/// Σ x·cos(ωn) and Σ x·sin(ωn) for K series at M angular frequencies.
///
/// Per block, Σ_i x[s+i] e^{jω(s+i)} = e^{jωs} · Σ_i x[s+i] e^{jωi}: the inner sums are
/// plain dot products with a table (they vectorise), and the base phasor comes from
/// `sin_cos`, so the round-off stays near machine precision for any N. The table is built
/// by a complex rotation, re-seeded exactly every 64 entries. The blocks' dot products are
/// taken two at a time ([`dot2_pair`]), each with its own accumulators, then combined in
/// block order: the same bits as one block of one series at a time.
pub(crate) fn dft_sums<const K: usize, const M: usize>(
    series: [&[f64]; K],
    omegas: [f64; M],
) -> [[(f64, f64); K]; M] {
    let n = series.first().map_or(0, |s| s.len());
    let mut acc = [[(0.0f64, 0.0f64); K]; M];
    let width = BLOCK.min(n);
    let mut tc = vec![0.0; width];
    let mut ts = vec![0.0; width];
    let blocks = n.div_ceil(BLOCK);
    // Task t is block t / K of series t % K.
    let task = |t: usize| {
        let start = (t / K) * BLOCK;
        series[t % K]
            .get(start..(start + BLOCK).min(n))
            .unwrap_or(&[])
    };
    let mut sums = vec![(0.0, 0.0); blocks * K];
    for (m, &w) in omegas.iter().enumerate() {
        rotation_table(w, &mut tc, &mut ts);
        let mut t = 0;
        while t < sums.len() {
            let xa = task(t);
            if t + 1 < sums.len() && task(t + 1).len() == xa.len() {
                (sums[t], sums[t + 1]) = dot2_pair(xa, task(t + 1), &tc, &ts);
                t += 2;
            } else {
                sums[t] = dot2(xa, &tc, &ts);
                t += 1;
            }
        }
        for (b, block) in sums.chunks_exact(K.max(1)).enumerate() {
            let (bs, bc) = (w * (b * BLOCK) as f64).sin_cos();
            for (a, &(sc, ss)) in acc[m].iter_mut().zip(block) {
                a.0 += bc * sc - bs * ss;
                a.1 += bs * sc + bc * ss;
            }
        }
    }
    acc
}

/// Entries of the rotation table between exact seeds.
const SEED_EVERY: usize = 64;

/// (cos ωi, sin ωi) for i < `tc.len()`: `sin_cos` every [`SEED_EVERY`] entries, a complex
/// rotation by ω in between. The segments between seeds are independent recurrences, advanced
/// in lockstep so that their dependency chains overlap (each entry is the same expression).
fn rotation_table(w: f64, tc: &mut [f64], ts: &mut [f64]) {
    let width = tc.len().min(ts.len());
    let (sw, cw) = w.sin_cos();
    for i in (0..width).step_by(SEED_EVERY) {
        (ts[i], tc[i]) = (w * i as f64).sin_cos();
    }
    for r in 1..SEED_EVERY {
        for i in (r..width).step_by(SEED_EVERY) {
            let (c, s) = (tc[i - 1], ts[i - 1]);
            tc[i] = c * cw - s * sw;
            ts[i] = s * cw + c * sw;
        }
    }
}

/// [`dot2`] of two equally long series against one table, in one pass: twice the
/// independent accumulator chains of one, each fed the same products in the same order.
fn dot2_pair(xa: &[f64], xb: &[f64], c: &[f64], s: &[f64]) -> ((f64, f64), (f64, f64)) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = v3() {
        if xa.len() == xb.len() {
            return simd.vectorize(Dot2PairAvx {
                simd,
                x: [xa, xb],
                c,
                s,
            });
        }
    }
    (dot2(xa, c, s), dot2(xb, c, s))
}

/// [`dot2_pair`] on AVX2: per series, the two registers of [`Dot2Avx`] per sum.
#[cfg(target_arch = "x86_64")]
struct Dot2PairAvx<'a> {
    simd: pulp::x86::V3,
    x: [&'a [f64]; 2],
    c: &'a [f64],
    s: &'a [f64],
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Dot2PairAvx<'_> {
    type Output = ((f64, f64), (f64, f64));

    #[inline(always)]
    fn call(self) -> ((f64, f64), (f64, f64)) {
        use pulp::f64x4;
        let Dot2PairAvx { simd, x, c, s } = self;
        let len = x[0].len().min(x[1].len());
        let (c, s) = (&c[..len], &s[..len]);
        let zero = simd.splat_f64x4(0.0);
        let (mut ac0, mut ac1, mut as0, mut as1) = (zero, zero, zero, zero);
        let (mut bc0, mut bc1, mut bs0, mut bs1) = (zero, zero, zero, zero);
        let lo = |a: &[f64; 8]| f64x4(a[0], a[1], a[2], a[3]);
        let hi = |a: &[f64; 8]| f64x4(a[4], a[5], a[6], a[7]);
        let (cs, cr) = pulp::as_arrays::<8, f64>(c);
        let (ss, sr) = pulp::as_arrays::<8, f64>(s);
        let (xas, xar) = pulp::as_arrays::<8, f64>(&x[0][..len]);
        let (xbs, xbr) = pulp::as_arrays::<8, f64>(&x[1][..len]);
        for (((xa, xb), cc), sc) in xas.iter().zip(xbs).zip(cs).zip(ss) {
            let (a0, a1, b0, b1) = (lo(xa), hi(xa), lo(xb), hi(xb));
            let (cl, ch, sl, sh) = (lo(cc), hi(cc), lo(sc), hi(sc));
            ac0 = simd.add_f64x4(ac0, simd.mul_f64x4(a0, cl));
            ac1 = simd.add_f64x4(ac1, simd.mul_f64x4(a1, ch));
            as0 = simd.add_f64x4(as0, simd.mul_f64x4(a0, sl));
            as1 = simd.add_f64x4(as1, simd.mul_f64x4(a1, sh));
            bc0 = simd.add_f64x4(bc0, simd.mul_f64x4(b0, cl));
            bc1 = simd.add_f64x4(bc1, simd.mul_f64x4(b1, ch));
            bs0 = simd.add_f64x4(bs0, simd.mul_f64x4(b0, sl));
            bs1 = simd.add_f64x4(bs1, simd.mul_f64x4(b1, sh));
        }
        let lanes = |a: f64x4, b: f64x4| [a.0, a.1, a.2, a.3, b.0, b.1, b.2, b.3];
        let finish = |c0, c1, s0, s1, xr: &[f64]| {
            let mut rc: f64 = lanes(c0, c1).iter().sum();
            let mut rs: f64 = lanes(s0, s1).iter().sum();
            for ((&xv, &cv), &sv) in xr.iter().zip(cr).zip(sr) {
                rc += xv * cv;
                rs += xv * sv;
            }
            (rc, rs)
        };
        (
            finish(ac0, ac1, as0, as1, xar),
            finish(bc0, bc1, bs0, bs1, xbr),
        )
    }
}

/// (Σ x·c, Σ x·s) over the length of `x` (`c`, `s` at least as long), with eight independent
/// accumulators per sum so that the compiler can vectorise without reassociating.
///
/// On a CPU with AVX2 the eight accumulators are two 4-lane registers (run-time dispatch):
/// every lane does the same multiplication, then addition (no fused multiply-add, which
/// would round differently), in the same order, so both paths give the same bits.
fn dot2(x: &[f64], c: &[f64], s: &[f64]) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = v3() {
        return simd.vectorize(Dot2Avx { simd, x, c, s });
    }
    dot2_portable(x, c, s)
}

/// AVX2 (x86-64-v3), detected once.
#[cfg(target_arch = "x86_64")]
pub(crate) fn v3() -> Option<pulp::x86::V3> {
    static V3: std::sync::OnceLock<Option<pulp::x86::V3>> = std::sync::OnceLock::new();
    *V3.get_or_init(pulp::x86::V3::try_new)
}

/// [`dot2`] on AVX2: lanes 0–3 and 4–7 of the portable accumulators as two registers.
#[cfg(target_arch = "x86_64")]
struct Dot2Avx<'a> {
    simd: pulp::x86::V3,
    x: &'a [f64],
    c: &'a [f64],
    s: &'a [f64],
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Dot2Avx<'_> {
    type Output = (f64, f64);

    #[inline(always)]
    fn call(self) -> (f64, f64) {
        use pulp::f64x4;
        let Dot2Avx { simd, x, c, s } = self;
        let (c, s) = (&c[..x.len()], &s[..x.len()]);
        let zero = simd.splat_f64x4(0.0);
        let (mut c0, mut c1, mut s0, mut s1) = (zero, zero, zero, zero);
        let (xs, xr) = pulp::as_arrays::<8, f64>(x);
        let (cs, cr) = pulp::as_arrays::<8, f64>(c);
        let (ss, sr) = pulp::as_arrays::<8, f64>(s);
        let lo = |a: &[f64; 8]| f64x4(a[0], a[1], a[2], a[3]);
        let hi = |a: &[f64; 8]| f64x4(a[4], a[5], a[6], a[7]);
        for ((xx, cc), sc) in xs.iter().zip(cs).zip(ss) {
            let (x0, x1) = (lo(xx), hi(xx));
            c0 = simd.add_f64x4(c0, simd.mul_f64x4(x0, lo(cc)));
            c1 = simd.add_f64x4(c1, simd.mul_f64x4(x1, hi(cc)));
            s0 = simd.add_f64x4(s0, simd.mul_f64x4(x0, lo(sc)));
            s1 = simd.add_f64x4(s1, simd.mul_f64x4(x1, hi(sc)));
        }
        let lanes = |a: f64x4, b: f64x4| [a.0, a.1, a.2, a.3, b.0, b.1, b.2, b.3];
        let mut rc: f64 = lanes(c0, c1).iter().sum();
        let mut rs: f64 = lanes(s0, s1).iter().sum();
        for ((&xv, &cv), &sv) in xr.iter().zip(cr).zip(sr) {
            rc += xv * cv;
            rs += xv * sv;
        }
        (rc, rs)
    }
}

/// The portable kernel (also the reference the AVX2 path must equal).
fn dot2_portable(x: &[f64], c: &[f64], s: &[f64]) -> (f64, f64) {
    let (c, s) = (&c[..x.len()], &s[..x.len()]);
    let mut ac = [0.0f64; 8];
    let mut as_ = [0.0f64; 8];
    let (xs, cs, ss) = (x.chunks_exact(8), c.chunks_exact(8), s.chunks_exact(8));
    let (xr, cr, sr) = (xs.remainder(), cs.remainder(), ss.remainder());
    for ((xx, cc), sc) in xs.zip(cs).zip(ss) {
        for l in 0..8 {
            ac[l] += xx[l] * cc[l];
            as_[l] += xx[l] * sc[l];
        }
    }
    let mut rc: f64 = ac.iter().sum();
    let mut rs: f64 = as_.iter().sum();
    for ((&xv, &cv), &sv) in xr.iter().zip(cr).zip(sr) {
        rc += xv * cv;
        rs += xv * sv;
    }
    (rc, rs)
}

/// Gram matrix entries of the basis {1, cos ωn, sin ωn} over n = 0..N−1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Gram {
    n: f64,
    sc: f64,
    ss: f64,
    scc: f64,
    sss: f64,
    scs: f64,
}

/// Σ_{n<N} cos(θn) and Σ_{n<N} sin(θn) in closed form.
pub(crate) fn geometric(theta: f64, n: f64) -> (f64, f64) {
    let half = 0.5 * theta;
    let den = half.sin();
    if den.abs() < 1e-300 {
        // θ a multiple of 2π: every term is 1 (cos) and 0 (sin).
        return (n, 0.0);
    }
    let amp = (n * half).sin() / den;
    let (s, c) = ((n - 1.0) * half).sin_cos();
    (c * amp, s * amp)
}

impl Gram {
    /// The Gram matrix at angular frequency `omega` (rad/sample) for `n` samples.
    pub(crate) fn new(omega: f64, n: usize) -> Self {
        let nf = n as f64;
        let (sc, ss) = geometric(omega, nf);
        let (s2c, s2s) = geometric(2.0 * omega, nf);
        Gram {
            n: nf,
            sc,
            ss,
            scc: 0.5 * (nf + s2c),
            sss: 0.5 * (nf - s2c),
            scs: 0.5 * s2s,
        }
    }

    /// Least-squares coefficients and projected energy for one series.
    ///
    /// `sum_x` = Σx, `(sxc, sxs)` = (Σx cos ωn, Σx sin ωn). With `fit_offset` the basis is
    /// {1, cos, sin}, otherwise {cos, sin} (the paper's G(ω), eq. 8).
    pub(crate) fn solve(&self, sum_x: f64, sxc: f64, sxs: f64, fit_offset: bool) -> Fit {
        if fit_offset {
            let m = [
                [self.n, self.sc, self.ss],
                [self.sc, self.scc, self.scs],
                [self.ss, self.scs, self.sss],
            ];
            let rhs = [sum_x, sxc, sxs];
            let theta = solve3(m, rhs);
            Fit {
                offset: theta[0],
                cos: theta[1],
                sin: theta[2],
                energy: rhs[0] * theta[0] + rhs[1] * theta[1] + rhs[2] * theta[2],
                cov_unit: inverse_ab3(m),
            }
        } else {
            let det = self.scc * self.sss - self.scs * self.scs;
            let a = (self.sss * sxc - self.scs * sxs) / det;
            let b = (self.scc * sxs - self.scs * sxc) / det;
            Fit {
                offset: 0.0,
                cos: a,
                sin: b,
                energy: sxc * a + sxs * b,
                cov_unit: [self.sss / det, -self.scs / det, self.scc / det],
            }
        }
    }
}

/// One least-squares fit x ≈ offset + cos·cos(ωn) + sin·sin(ωn).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fit {
    pub offset: f64,
    pub cos: f64,
    pub sin: f64,
    /// Projected energy xᵀPx (unit of x squared, summed over samples).
    pub energy: f64,
    /// (M⁻¹)_{aa}, (M⁻¹)_{ab}, (M⁻¹)_{bb} of the cos/sin coefficients: times σ² gives
    /// their covariance under white noise.
    pub cov_unit: [f64; 3],
}

impl Fit {
    /// Amplitude √(a² + b²).
    pub fn amplitude(&self) -> f64 {
        self.cos.hypot(self.sin)
    }
    /// φ in x = A cos(ωn + φ): A cos φ = a, −A sin φ = b.
    pub fn phase(&self) -> f64 {
        (-self.sin).atan2(self.cos)
    }
}

/// Solves a 3×3 symmetric positive definite system by Cholesky.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let l00 = m[0][0].sqrt();
    let l10 = m[1][0] / l00;
    let l20 = m[2][0] / l00;
    let l11 = (m[1][1] - l10 * l10).sqrt();
    let l21 = (m[2][1] - l20 * l10) / l11;
    let l22 = (m[2][2] - l20 * l20 - l21 * l21).sqrt();
    let y0 = b[0] / l00;
    let y1 = (b[1] - l10 * y0) / l11;
    let y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
    let x2 = y2 / l22;
    let x1 = (y1 - l21 * x2) / l11;
    let x0 = (y0 - l10 * x1 - l20 * x2) / l00;
    [x0, x1, x2]
}

/// The (1,1), (1,2), (2,2) entries of the inverse of a symmetric 3×3 matrix (cofactors).
fn inverse_ab3(m: [[f64; 3]; 3]) -> [f64; 3] {
    let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    let i11 = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
    let i12 = -(m[0][0] * m[1][2] - m[0][2] * m[1][0]) / det;
    let i22 = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
    [i11, i12, i22]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive sums with `cos`/`sin` per sample: an independent reference.
    fn naive(x: &[f64], w: f64) -> (f64, f64) {
        x.iter().enumerate().fold((0.0, 0.0), |(c, s), (i, &v)| {
            let t = w * i as f64;
            (c + v * t.cos(), s + v * t.sin())
        })
    }

    #[test]
    fn sums_match_naive_over_many_blocks() {
        let x: Vec<f64> = (0..5000)
            .map(|i| ((i * 7919) % 113) as f64 - 56.0)
            .collect();
        let w = 0.0314159;
        let [[(c, s)]] = dft_sums([&x], [w]);
        let (rc, rs) = naive(&x, w);
        assert!((c - rc).abs() < 1e-8 * rc.abs().max(1.0), "{c} vs {rc}");
        assert!((s - rs).abs() < 1e-8 * rs.abs().max(1.0), "{s} vs {rs}");
    }

    #[test]
    fn dispatched_kernel_equals_the_portable_one_bit_for_bit() {
        let x: Vec<f64> = (0..1003)
            .map(|i| ((i * 7919) % 113) as f64 * 0.37 - 20.0)
            .collect();
        let c: Vec<f64> = (0..1003).map(|i| (0.011 * i as f64).cos()).collect();
        let s: Vec<f64> = (0..1003).map(|i| (0.011 * i as f64).sin()).collect();
        for len in [0, 7, 8, 9, 512, 1003] {
            let (a, b) = dot2(&x[..len], &c, &s);
            let (ra, rb) = dot2_portable(&x[..len], &c, &s);
            assert_eq!(
                (a.to_bits(), b.to_bits()),
                (ra.to_bits(), rb.to_bits()),
                "len {len}"
            );
        }
    }

    #[test]
    fn many_series_and_lockstep_table_equal_one_at_a_time_bit_for_bit() {
        let x: [Vec<f64>; 3] = std::array::from_fn(|k| {
            (0..1003)
                .map(|i| ((i * 7919 + 31 * k) % 113) as f64 * 0.37 - 20.0)
                .collect()
        });
        let c: Vec<f64> = (0..1003).map(|i| (0.011 * i as f64).cos()).collect();
        let s: Vec<f64> = (0..1003).map(|i| (0.011 * i as f64).sin()).collect();
        for len in [0, 7, 8, 9, 512, 1003] {
            let (ga, gb) = dot2_pair(&x[0][..len], &x[1][..len], &c, &s);
            for (got, k) in [(ga, 0), (gb, 1)] {
                let want = dot2_portable(&x[k][..len], &c, &s);
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "len {len}");
                assert_eq!(got.1.to_bits(), want.1.to_bits(), "len {len}");
            }
        }
        // The table as one sequential recurrence re-seeded every 64 entries.
        let w = 0.0271;
        for width in [1, 63, 64, 65, 300, 512] {
            let (mut tc, mut ts) = (vec![0.0; width], vec![0.0; width]);
            rotation_table(w, &mut tc, &mut ts);
            let (sw, cw) = w.sin_cos();
            let (mut rc, mut rs) = (vec![0.0f64; width], vec![0.0f64; width]);
            for i in 0..width {
                if i % 64 == 0 {
                    (rs[i], rc[i]) = (w * i as f64).sin_cos();
                } else {
                    rc[i] = rc[i - 1] * cw - rs[i - 1] * sw;
                    rs[i] = rs[i - 1] * cw + rc[i - 1] * sw;
                }
            }
            assert_eq!(tc, rc);
            assert_eq!(ts, rs);
        }
    }

    #[test]
    fn gram_matches_direct_sums() {
        let n = 777;
        let w = 0.9;
        let g = Gram::new(w, n);
        let (mut sc, mut scc, mut scs) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (s, c) = (w * i as f64).sin_cos();
            sc += c;
            scc += c * c;
            scs += c * s;
        }
        assert!((g.sc - sc).abs() < 1e-9);
        assert!((g.scc - scc).abs() < 1e-9);
        assert!((g.scs - scs).abs() < 1e-9);
    }

    #[test]
    fn two_parameter_energy_matches_design_closed_form() {
        // DESIGN.md §3: xᵀP_G x = [2N|X|² − 2 Re(D* X²)] / (N² − |D|²).
        let n = 400;
        let x: Vec<f64> = (0..n)
            .map(|i| (0.13 * i as f64).cos() * 2.0 + ((i % 7) as f64) * 0.1)
            .collect();
        let w = 0.127;
        let [[(sxc, sxs)]] = dft_sums([&x], [w]);
        let fit = Gram::new(w, n).solve(x.iter().sum(), sxc, sxs, false);
        let (xr, xi) = (sxc, -sxs); // X = Σ x e^{-jωn}
        let (dr, di) = geometric(-2.0 * w, n as f64); // D = Σ e^{-j2ωn}
        let x2 = (xr * xr - xi * xi, 2.0 * xr * xi);
        let re_dconj_x2 = dr * x2.0 + di * x2.1;
        let nf = n as f64;
        let closed =
            (2.0 * nf * (xr * xr + xi * xi) - 2.0 * re_dconj_x2) / (nf * nf - dr * dr - di * di);
        assert!(
            (fit.energy - closed).abs() < 1e-9 * closed,
            "{} vs {closed}",
            fit.energy
        );
    }
}
