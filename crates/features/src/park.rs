//! Park's vector (eq. 1) and its modulus (eq. 3).

use crate::error::{check_phases, Result};

/// √(2/3): weight of phase a in the d component.
pub(crate) const SQRT_2_3: f64 = 0.816_496_580_927_726;
/// 1/√6: weight of phases b and c in the d component.
pub(crate) const INV_SQRT_6: f64 = 0.408_248_290_463_863;
/// 1/√2: weight of phases b and c in the q component.
pub(crate) const INV_SQRT_2: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Park's vector components of a three-phase current set, same unit as the currents (A).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Park {
    /// Direct component I_d = √(2/3) i_a − i_b/√6 − i_c/√6.
    pub d: Vec<f64>,
    /// Quadrature component I_q = (i_b − i_c)/√2.
    pub q: Vec<f64>,
}

/// Park's vector (eq. 1) of three equally long phase-current slices.
///
/// The transform is power invariant: balanced sinusoids of amplitude i_M give a circle of
/// radius (√6/2)·i_M (eq. 2). Errors on mismatched lengths and non-finite samples.
pub fn park(ia: &[f64], ib: &[f64], ic: &[f64]) -> Result<Park> {
    check_phases([ia, ib, ic])?;
    let d = ia
        .iter()
        .zip(ib)
        .zip(ic)
        .map(|((&a, &b), &c)| SQRT_2_3 * a - INV_SQRT_6 * (b + c))
        .collect();
    let q = ib
        .iter()
        .zip(ic)
        .map(|(&b, &c)| INV_SQRT_2 * (b - c))
        .collect();
    Ok(Park { d, q })
}

/// Park's vector modulus I_M = √(I_d² + I_q²) (eq. 3), in the unit of the currents.
///
/// Errors on mismatched lengths and non-finite samples.
pub fn park_modulus(ia: &[f64], ib: &[f64], ic: &[f64]) -> Result<Vec<f64>> {
    check_phases([ia, ib, ic])?;
    let mut out = vec![0.0; ia.len()];
    park_modulus_unchecked(ia, ib, ic, &mut out);
    Ok(out)
}

/// The modulus kernel: the caller guarantees four equally long slices. Written as one zip
/// over slices without bounds checks so that it vectorises (sqrt included).
pub(crate) fn park_modulus_unchecked(ia: &[f64], ib: &[f64], ic: &[f64], out: &mut [f64]) {
    for (((o, &a), &b), &c) in out.iter_mut().zip(ia).zip(ib).zip(ic) {
        let d = SQRT_2_3 * a - INV_SQRT_6 * (b + c);
        let q = INV_SQRT_2 * (b - c);
        *o = (d * d + q * q).sqrt();
    }
}

/// [`park_modulus_unchecked`], also returning the modulus's sum in index order from −0.0
/// (the bits of `Iterator::sum`), minimum and maximum. The sum's chain of dependent additions
/// runs beside the vectorised modulus instead of after it; the extrema are taken per lane
/// (the modulus is never NaN nor −0, so they do not depend on the order).
pub(crate) fn park_modulus_sum_unchecked(
    ia: &[f64],
    ib: &[f64],
    ic: &[f64],
    out: &mut [f64],
) -> (f64, f64, f64) {
    const W: usize = 8;
    let n = out.len().min(ia.len()).min(ib.len()).min(ic.len());
    let (mut sum, mut lo, mut hi) = (-0.0f64, [f64::INFINITY; W], [f64::NEG_INFINITY; W]);
    let chunks = n / W;
    for j in 0..chunks {
        let r = j * W..(j + 1) * W;
        let o = &mut out[r.clone()];
        park_modulus_unchecked(&ia[r.clone()], &ib[r.clone()], &ic[r], o);
        for (l, &m) in o.iter().enumerate() {
            sum += m;
            lo[l] = lo[l].min(m);
            hi[l] = hi[l].max(m);
        }
    }
    let r = chunks * W..n;
    let o = &mut out[r.clone()];
    park_modulus_unchecked(&ia[r.clone()], &ib[r.clone()], &ic[r], o);
    for (l, &m) in o.iter().enumerate() {
        sum += m;
        lo[l] = lo[l].min(m);
        hi[l] = hi[l].max(m);
    }
    let min = lo.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let max = hi.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    (sum, min, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_are_what_they_say() {
        assert!((SQRT_2_3 - (2.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((INV_SQRT_6 - 1.0 / 6.0f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn fused_sum_and_extrema_equal_the_separate_ones() {
        let n = 1_003;
        let ph: [Vec<f64>; 3] = std::array::from_fn(|k| {
            (0..n)
                .map(|i| (0.031 * i as f64 + 2.1 * k as f64).cos() * (1.0 + 1e-3 * i as f64))
                .collect()
        });
        let want = park_modulus(&ph[0], &ph[1], &ph[2]).expect("equal lengths");
        for len in [0, 5, 8, 1_003] {
            let mut got = vec![0.0; len];
            let (sum, min, max) =
                park_modulus_sum_unchecked(&ph[0][..len], &ph[1][..len], &ph[2][..len], &mut got);
            assert_eq!(got, want[..len]);
            let s: f64 = want[..len].iter().sum();
            assert_eq!(sum.to_bits(), s.to_bits(), "len {len}");
            let mn = want[..len].iter().fold(f64::INFINITY, |a, &b| a.min(b));
            let mx = want[..len].iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
            assert_eq!((min.to_bits(), max.to_bits()), (mn.to_bits(), mx.to_bits()));
        }
    }

    #[test]
    fn modulus_equals_norm_of_vector() {
        let ia = [1.0, -0.3, 2.0];
        let ib = [0.5, 0.1, -1.0];
        let ic = [-2.0, 0.7, 0.25];
        let p = park(&ia, &ib, &ic).expect("equal lengths");
        let m = park_modulus(&ia, &ib, &ic).expect("equal lengths");
        for ((m, d), q) in m.iter().zip(&p.d).zip(&p.q) {
            assert!((m - d.hypot(*q)).abs() < 1e-14);
        }
    }
}
