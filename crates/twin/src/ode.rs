//! Fixed-step classical Runge–Kutta (RK4), generic over the state size.

use crate::Complex64;

/// A first-order ODE system `dy/dt = f(t, y)` with `N` states.
pub trait System<const N: usize> {
    /// Writes `f(t, y)` into `dydt`. Must not allocate (it runs in the hot loop).
    fn derivative(&self, t: f64, y: &[f64; N], dydt: &mut [f64; N]);
}

/// The midpoint of a step, exactly as [`rk4_step`] computes it (so that callers can share
/// input evaluations with the integrator).
#[inline]
pub fn midpoint(t0: f64, t1: f64) -> f64 {
    t0 + 0.5 * (t1 - t0)
}

/// Advances `y` from `t0` to `t1` with one classical RK4 step (local error O(h⁵), global
/// O(h⁴)). Stack only, no allocation. Passing both end times (computed from a step index by
/// the caller) keeps the clock free of accumulated rounding.
#[inline]
pub fn rk4_step<S: System<N>, const N: usize>(system: &S, t0: f64, t1: f64, y: &mut [f64; N]) {
    let h = t1 - t0;
    let tm = midpoint(t0, t1);
    let mut k1 = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    let mut tmp = [0.0; N];
    system.derivative(t0, y, &mut k1);
    for i in 0..N {
        tmp[i] = y[i] + 0.5 * h * k1[i];
    }
    system.derivative(tm, &tmp, &mut k2);
    for i in 0..N {
        tmp[i] = y[i] + 0.5 * h * k2[i];
    }
    system.derivative(tm, &tmp, &mut k3);
    for i in 0..N {
        tmp[i] = y[i] + h * k3[i];
    }
    system.derivative(t1, &tmp, &mut k4);
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

/// RK4's amplification factor `|1 + z + z²/2 + z³/6 + z⁴/24|` for `z = λh`: the step is
/// stable on the mode λ when it is at most 1 (on the negative real axis: `h ≤ 2.785/|λ|`).
pub fn rk4_amplification(z: Complex64) -> f64 {
    let one = Complex64::new(1.0, 0.0);
    // Horner: 1 + z(1 + z/2 (1 + z/3 (1 + z/4)))
    let p = one + z.scale(0.25);
    let p = one + (z * p).scale(1.0 / 3.0);
    let p = one + (z * p).scale(0.5);
    (one + z * p).norm()
}

/// Largest step `h` with `rk4_amplification(λh) ≤ 1`, by bisection along the ray of λ
/// (Re λ < 0; the RK4 region is star-shaped along such rays).
pub fn rk4_max_stable_step(lambda: Complex64) -> f64 {
    let r = lambda.norm();
    if r == 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 4.0 / r);
    if rk4_amplification(lambda.scale(hi)) <= 1.0 {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rk4_amplification(lambda.scale(mid)) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Damped, driven oscillator with a known solution: x'' + 2ζω x' + ω² x = 0 plus a
    /// scalar y' = -y + cos t (solution (cos t + sin t)/2 + (y0 - 1/2) e^{-t}).
    struct Test {
        w: f64,
        z: f64,
    }
    impl System<3> for Test {
        fn derivative(&self, t: f64, y: &[f64; 3], d: &mut [f64; 3]) {
            d[0] = y[1];
            d[1] = -2.0 * self.z * self.w * y[1] - self.w * self.w * y[0];
            d[2] = -y[2] + t.cos();
        }
    }
    fn exact(s: &Test, t: f64) -> [f64; 3] {
        let wd = s.w * (1.0 - s.z * s.z).sqrt();
        let e = (-s.z * s.w * t).exp();
        // x(0)=1, x'(0)=0
        let x = e * ((wd * t).cos() + s.z * s.w / wd * (wd * t).sin());
        let v = -e * (s.w * s.w / wd) * (wd * t).sin();
        let y = 0.5 * (t.cos() + t.sin()) + (1.0 - 0.5) * (-t).exp();
        [x, v, y]
    }
    fn error(h_count: usize) -> f64 {
        let s = Test { w: 3.0, z: 0.1 };
        let t_end = 2.0;
        let h = t_end / h_count as f64;
        let mut y = [1.0, 0.0, 1.0];
        for i in 0..h_count {
            rk4_step(&s, i as f64 * h, (i + 1) as f64 * h, &mut y);
        }
        let e = exact(&s, t_end);
        (0..3).map(|i| (y[i] - e[i]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn halving_the_step_cuts_the_error_16x() {
        for n in [40, 80, 160] {
            let ratio = error(n) / error(2 * n);
            assert!((14.0..18.5).contains(&ratio), "n={n} ratio={ratio}");
        }
    }

    #[test]
    fn stability_limit_on_the_real_axis_is_2_785() {
        let h = rk4_max_stable_step(Complex64::new(-1.0, 0.0));
        assert!((h - 2.7853).abs() < 1e-3, "{h}");
        // Imaginary axis: 2√2.
        let h = rk4_max_stable_step(Complex64::new(-1e-12, 1.0));
        assert!((h - 2.0 * 2f64.sqrt()).abs() < 1e-3, "{h}");
    }
}
