//! A minimal complex number for phasors (keeps external numeric types out of the API).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A complex number, used for phasors: a sinusoid `A cos(ωt + φ)` is the phasor
/// `A e^{jφ}` (peak amplitude, not RMS), and a rotating space vector `i_α + j i_β`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Phasor {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Phasor {
    /// `re + j im`.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }

    /// `r e^{jθ}`.
    pub fn from_polar(r: f64, theta_rad: f64) -> Self {
        let (s, c) = theta_rad.sin_cos();
        Self::new(r * c, r * s)
    }

    /// Modulus (peak amplitude of the sinusoid).
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    /// Argument in radians, in (-π, π].
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }

    /// Complex conjugate.
    pub fn conj(self) -> Self {
        Self::new(self.re, -self.im)
    }

    /// `|z|²`.
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    /// Multiplication by a real.
    pub fn scale(self, k: f64) -> Self {
        Self::new(self.re * k, self.im * k)
    }

    /// Principal square root.
    pub fn sqrt(self) -> Self {
        let r = self.abs();
        let re = ((r + self.re) * 0.5).max(0.0).sqrt();
        let im = ((r - self.re) * 0.5).max(0.0).sqrt();
        Self::new(re, if self.im < 0.0 { -im } else { im })
    }
}

impl Add for Phasor {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Phasor {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}

impl Neg for Phasor {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, -self.im)
    }
}

impl Mul for Phasor {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for Phasor {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let d = o.norm_sqr();
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

impl From<f64> for Phasor {
    fn from(re: f64) -> Self {
        Self::new(re, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_identities() {
        let a = Phasor::new(1.5, -2.0);
        let b = Phasor::new(-0.3, 0.7);
        let q = (a / b) * b - a;
        assert!(q.abs() < 1e-14);
        let s = a.sqrt();
        assert!((s * s - a).abs() < 1e-14);
        assert!(((a * a.conj()).re - a.norm_sqr()).abs() < 1e-14);
        let p = Phasor::from_polar(2.0, 0.4);
        assert!((p.abs() - 2.0).abs() < 1e-15 && (p.arg() - 0.4).abs() < 1e-15);
    }
}
