//! The current-sensor model: seeded Gaussian noise and ADC quantisation.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;
use serde::{Deserialize, Serialize};

use crate::params::non_negative;
use crate::TwinError;

/// Applied to the three phase currents only (speed, torque and fault current stay ideal).
/// `Default`: an ideal sensor (no noise, no quantisation), seed 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// Standard deviation of the additive white Gaussian noise (A), ≥ 0.
    pub noise_std_a: f64,
    /// ADC step (A), ≥ 0; 0 = no quantisation. Applied after the noise: `lsb·round(x/lsb)`.
    pub adc_lsb_a: f64,
    /// Seed of the ChaCha8 noise stream: same seed, same bytes, on every platform.
    pub seed: u64,
}

impl SensorModel {
    pub(crate) fn check(&self) -> Result<(), TwinError> {
        non_negative("sensor.noise_std_a", self.noise_std_a)?;
        non_negative("sensor.adc_lsb_a", self.adc_lsb_a)
    }

    /// Applies the sensor to equal-length phase-current slices (A), in place. Noise draws
    /// are taken in the order `ia[0], ib[0], ic[0], ia[1], ...`.
    pub fn apply(&self, ia: &mut [f64], ib: &mut [f64], ic: &mut [f64]) -> Result<(), TwinError> {
        self.check()?;
        if self.noise_std_a > 0.0 {
            let normal =
                Normal::new(0.0, self.noise_std_a).map_err(|_| TwinError::InvalidParameter {
                    name: "sensor.noise_std_a",
                    value: self.noise_std_a,
                    requirement: "must be finite and >= 0",
                })?;
            let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
            for ((a, b), c) in ia.iter_mut().zip(ib.iter_mut()).zip(ic.iter_mut()) {
                *a += rng.sample(normal);
                *b += rng.sample(normal);
                *c += rng.sample(normal);
            }
        }
        if self.adc_lsb_a > 0.0 {
            let q = self.adc_lsb_a;
            for x in ia.iter_mut().chain(ib.iter_mut()).chain(ic.iter_mut()) {
                *x = (*x / q).round() * q;
            }
        }
        Ok(())
    }
}
