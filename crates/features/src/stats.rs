//! Statistics over windows: the mean and its standard error, and the relative 2f ripple.

use serde::{Deserialize, Serialize};

use crate::extract::WindowFeatures;

/// A mean over samples (windows) with its standard error. In JSON a NaN is `null` (as
/// serde_json writes it), and reads back as NaN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanSe {
    /// Arithmetic mean (NaN for no samples).
    #[serde(deserialize_with = "nan_if_null")]
    pub mean: f64,
    /// Standard error of the mean, s/√n with the sample standard deviation s (n − 1 in the
    /// denominator); NaN for fewer than two samples.
    #[serde(deserialize_with = "nan_if_null")]
    pub se: f64,
}

/// A number, or NaN for `null` (what serde_json writes for a NaN).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The mean of `x` and its standard error (see [`MeanSe`]).
pub fn mean_se(x: &[f64]) -> MeanSe {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return MeanSe { mean, se: f64::NAN };
    }
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    MeanSe {
        mean,
        se: (var / n).sqrt(),
    }
}

impl WindowFeatures {
    /// The relative 2f ripple of the Park modulus: the amplitude of its coherent 2f̂
    /// component over its mean (dimensionless). About I₂/I₁, the negative-to-positive
    /// sequence ratio of the currents (see the crate docs), which is what a stator fault or
    /// a supply unbalance adds.
    pub fn ripple_2f_rel(&self) -> f64 {
        self.twice_supply.amplitude / self.modulus.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_standard_error_against_hand_values() {
        // mean 2.5, sample variance 5/3, se = sqrt(5/3 / 4).
        let m = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m.mean, 2.5);
        assert!((m.se - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        let one = mean_se(&[7.0]);
        assert_eq!(one.mean, 7.0);
        assert!(one.se.is_nan());
        assert!(mean_se(&[]).mean.is_nan());
    }
}
