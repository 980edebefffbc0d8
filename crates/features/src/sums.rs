//! Sums of three series at once, each in index order (the bits of `Iterator::sum`), and
//! per-thread reusable sample buffers.
//!
//! A sequential f64 sum is a chain of dependent additions, bound by their latency; three
//! independent chains in one loop overlap, and every sum keeps its own order: the same
//! value, bit for bit, as summing each series alone.

use std::cell::RefCell;

/// Buffers kept per thread by [`give_f64`].
const POOL_LEN: usize = 16;

thread_local! {
    static F64_POOL: RefCell<Vec<Vec<f64>>> = const { RefCell::new(Vec::new()) };
}

/// An empty f64 buffer, with the capacity of one the thread returned earlier if any.
///
/// A window's working copies are a few 80 KB buffers: allocated afresh per window they cost
/// page faults each time the allocator returns the freed memory to the system.
pub(crate) fn take_f64() -> Vec<f64> {
    let mut v = F64_POOL
        .try_with(|p| p.borrow_mut().pop())
        .ok()
        .flatten()
        .unwrap_or_default();
    v.clear();
    v
}

/// A buffer of `n` entries from the thread's pool, for a caller that writes every entry
/// before reading it: a pooled buffer keeps the values of its last use (only the part it
/// grows by is zeroed), so that a window does not zero-fill memory it overwrites anyway.
pub(crate) fn take_f64_len(n: usize) -> Vec<f64> {
    let mut v = F64_POOL
        .try_with(|p| p.borrow_mut().pop())
        .ok()
        .flatten()
        .unwrap_or_default();
    v.truncate(n);
    v.resize(n, 0.0);
    v
}

/// Returns a buffer from [`take_f64`] to the thread's pool.
pub(crate) fn give_f64(v: Vec<f64>) {
    let _ = F64_POOL.try_with(|p| {
        let mut p = p.borrow_mut();
        if p.len() < POOL_LEN {
            p.push(v);
        }
    });
}

/// [Σ_n f(0, a\[n\]), Σ_n f(1, b\[n\]), Σ_n f(2, c\[n\])], each from −0.0 in index order like
/// `Iterator::sum`; the series are equally long.
#[inline]
pub(crate) fn sum3(s: [&[f64]; 3], f: impl Fn(usize, f64) -> f64) -> [f64; 3] {
    let [a, b, c] = s;
    let (mut sa, mut sb, mut sc) = (-0.0f64, -0.0f64, -0.0f64);
    for ((&x, &y), &z) in a.iter().zip(b).zip(c) {
        sa += f(0, x);
        sb += f(1, y);
        sc += f(2, z);
    }
    [sa, sb, sc]
}

/// (Σ(a² + b² + c²), Σ(a + b + c)²/3) of three equally long series: the energy of three
/// phases and their zero sequence's share of it. Sums in eight lanes, added up in lane
/// order at the end (not the bits of a sequential sum; the same bits on every CPU): a
/// single chain of dependent additions would be bound by their latency.
pub(crate) fn energy_and_zero_sequence(s: [&[f64]; 3]) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = crate::sinefit::v3() {
        return simd.vectorize(EnergyAvx { simd, s });
    }
    let (mut total, mut zero) = ([0.0f64; 8], [0.0f64; 8]);
    let [a, b, c] = s;
    let n = a.len().min(b.len()).min(c.len());
    for i in 0..n {
        let l = i % 8;
        let (x, y, z) = (a[i], b[i], c[i]);
        let s = x + y + z;
        zero[l] += s * s;
        total[l] += x * x + y * y + z * z;
    }
    (total.iter().sum(), zero.iter().sum::<f64>() / 3.0)
}

/// [`energy_and_zero_sequence`] on AVX2: lanes 0–3 and 4–7 as two registers per sum, the
/// same operations in the same order as the portable loop.
#[cfg(target_arch = "x86_64")]
struct EnergyAvx<'a> {
    simd: pulp::x86::V3,
    s: [&'a [f64]; 3],
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for EnergyAvx<'_> {
    type Output = (f64, f64);

    #[inline(always)]
    fn call(self) -> (f64, f64) {
        use pulp::f64x4;
        let EnergyAvx { simd, s } = self;
        let n = s[0].len().min(s[1].len()).min(s[2].len());
        let [a, b, c] = s.map(|x| &x[..n]);
        let zero4 = simd.splat_f64x4(0.0);
        let (mut t0, mut t1, mut z0, mut z1) = (zero4, zero4, zero4, zero4);
        let lo = |a: &[f64; 8]| f64x4(a[0], a[1], a[2], a[3]);
        let hi = |a: &[f64; 8]| f64x4(a[4], a[5], a[6], a[7]);
        let (as_, ar) = pulp::as_arrays::<8, f64>(a);
        let (bs, br) = pulp::as_arrays::<8, f64>(b);
        let (cs, cr) = pulp::as_arrays::<8, f64>(c);
        for ((x, y), w) in as_.iter().zip(bs).zip(cs) {
            for (t, z, x, y, w) in [
                (&mut t0, &mut z0, lo(x), lo(y), lo(w)),
                (&mut t1, &mut z1, hi(x), hi(y), hi(w)),
            ] {
                let s = simd.add_f64x4(simd.add_f64x4(x, y), w);
                let sq = simd.add_f64x4(
                    simd.add_f64x4(simd.mul_f64x4(x, x), simd.mul_f64x4(y, y)),
                    simd.mul_f64x4(w, w),
                );
                *t = simd.add_f64x4(*t, sq);
                *z = simd.add_f64x4(*z, simd.mul_f64x4(s, s));
            }
        }
        let lanes = |a: f64x4, b: f64x4| [a.0, a.1, a.2, a.3, b.0, b.1, b.2, b.3];
        let (mut total, mut zero) = (lanes(t0, t1), lanes(z0, z1));
        for (l, ((x, y), w)) in ar.iter().zip(br).zip(cr).enumerate() {
            let s = x + y + w;
            zero[l] += s * s;
            total[l] += x * x + y * y + w * w;
        }
        (total.iter().sum(), zero.iter().sum::<f64>() / 3.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_separate_sums_bit_for_bit() {
        let s: [Vec<f64>; 3] = std::array::from_fn(|k| {
            (0..1001)
                .map(|i| ((i * 7919 + k * 31) % 997) as f64 * 1e-3 - 0.4)
                .collect()
        });
        let got = sum3([&s[0], &s[1], &s[2]], |_, v| v * v);
        for k in 0..3 {
            let want: f64 = s[k].iter().map(|v| v * v).sum();
            assert_eq!(got[k].to_bits(), want.to_bits());
        }
        // The energies: the AVX2 path equals the portable loop, and the closed form.
        let [a, b, c] = [&s[0][..], &s[1][..], &s[2][..]];
        let (t, z) = energy_and_zero_sequence([a, b, c]);
        let (mut pt, mut pz) = ([0.0f64; 8], [0.0f64; 8]);
        for i in 0..a.len() {
            pz[i % 8] += (a[i] + b[i] + c[i]).powi(2);
            pt[i % 8] += a[i] * a[i] + b[i] * b[i] + c[i] * c[i];
        }
        assert_eq!(t.to_bits(), pt.iter().sum::<f64>().to_bits());
        assert_eq!(z.to_bits(), (pz.iter().sum::<f64>() / 3.0).to_bits());
        let zeros = [-0.0f64; 3];
        let z = sum3([&zeros, &zeros, &zeros], |_, v| v);
        let want: f64 = zeros.iter().sum();
        assert_eq!(z[0].to_bits(), want.to_bits());
    }
}
