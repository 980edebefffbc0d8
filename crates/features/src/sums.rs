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
        let zeros = [-0.0f64; 3];
        let z = sum3([&zeros, &zeros, &zeros], |_, v| v);
        let want: f64 = zeros.iter().sum();
        assert_eq!(z[0].to_bits(), want.to_bits());
    }
}
