//! The sensor model: per-phase gain and offset, seeded Gaussian noise and ADC quantisation on
//! the currents; seeded noise on the recorded terminal voltages.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;
use serde::{Deserialize, Serialize};

use crate::params::non_negative;
use crate::TwinError;

/// Applied to the three phase currents (and, when recorded, the terminal voltages); speed,
/// torque and fault current stay ideal. Each current goes through
/// `x ↦ gain[x]·x + offset_a[x]`, then the noise, then the quantisation.
/// `Default`: an ideal sensor (unit gains, no offsets, no noise, no quantisation), seed 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// Standard deviation of the additive white Gaussian current noise (A), ≥ 0.
    pub noise_std_a: f64,
    /// ADC step (A), ≥ 0; 0 = no quantisation. Applied after the noise: `lsb·round(x/lsb)`.
    pub adc_lsb_a: f64,
    /// Seed of the ChaCha8 noise streams: same seed, same bytes, on every platform.
    pub seed: u64,
    /// Gain of the current sensors of phases a, b, c (finite; 1 = exact).
    pub gain: [f64; 3],
    /// Offset of the current sensors of phases a, b, c (A, finite).
    pub offset_a: [f64; 3],
    /// Standard deviation of the Gaussian noise on the recorded terminal voltages (V), ≥ 0.
    /// Drawn from its own stream of the same seed (ChaCha8 stream 1; the currents use
    /// stream 0), so the currents do not depend on whether voltages are recorded.
    pub voltage_noise_std_v: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        Self {
            noise_std_a: 0.0,
            adc_lsb_a: 0.0,
            seed: 0,
            gain: [1.0; 3],
            offset_a: [0.0; 3],
            voltage_noise_std_v: 0.0,
        }
    }
}

impl SensorModel {
    pub(crate) fn check(&self) -> Result<(), TwinError> {
        non_negative("sensor.noise_std_a", self.noise_std_a)?;
        non_negative("sensor.adc_lsb_a", self.adc_lsb_a)?;
        non_negative("sensor.voltage_noise_std_v", self.voltage_noise_std_v)?;
        for (name, v) in [
            ("sensor.gain", self.gain),
            ("sensor.offset_a", self.offset_a),
        ] {
            if let Some(&x) = v.iter().find(|x| !x.is_finite()) {
                return Err(TwinError::InvalidParameter {
                    name,
                    value: x,
                    requirement: "must be finite",
                });
            }
        }
        Ok(())
    }

    /// Applies the sensor to equal-length phase-current slices (A), in place: gain and
    /// offset, then noise with draws in the order `ia[0], ib[0], ic[0], ia[1], ...`, then
    /// quantisation.
    pub fn apply(&self, ia: &mut [f64], ib: &mut [f64], ic: &mut [f64]) -> Result<(), TwinError> {
        self.check()?;
        self.apply_with(&mut self.current_rng(), ia, ib, ic)
    }

    /// The noise stream of the currents (stream 0 of the seed).
    pub(crate) fn current_rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }

    /// The noise stream of the voltages (stream 1 of the seed).
    pub(crate) fn voltage_rng(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(1);
        rng
    }

    /// [`apply`](Self::apply) drawing from `rng` (checked sensor): consecutive slices of
    /// one run, each with the generator the previous one left, get the draws of one call
    /// on the whole run (every step is per sample, the draws in sample order).
    pub(crate) fn apply_with(
        &self,
        rng: &mut ChaCha8Rng,
        ia: &mut [f64],
        ib: &mut [f64],
        ic: &mut [f64],
    ) -> Result<(), TwinError> {
        for (x, (g, o)) in [ia.iter_mut(), ib.iter_mut(), ic.iter_mut()]
            .into_iter()
            .zip(self.gain.into_iter().zip(self.offset_a))
        {
            if g != 1.0 || o != 0.0 {
                x.for_each(|v| *v = g * *v + o);
            }
        }
        add_noise(rng, self.noise_std_a, "sensor.noise_std_a", ia, ib, ic)?;
        if self.adc_lsb_a > 0.0 {
            let q = self.adc_lsb_a;
            for x in ia.iter_mut().chain(ib.iter_mut()).chain(ic.iter_mut()) {
                *x = (*x / q).round() * q;
            }
        }
        Ok(())
    }

    /// Applies the voltage noise to equal-length terminal-voltage slices (V), in place,
    /// draws in the order `va[0], vb[0], vc[0], va[1], ...` from stream 1 of the seed.
    pub fn apply_voltages(
        &self,
        va: &mut [f64],
        vb: &mut [f64],
        vc: &mut [f64],
    ) -> Result<(), TwinError> {
        self.check()?;
        self.apply_voltages_with(&mut self.voltage_rng(), va, vb, vc)
    }

    /// [`apply_voltages`](Self::apply_voltages) drawing from `rng` (checked sensor).
    pub(crate) fn apply_voltages_with(
        &self,
        rng: &mut ChaCha8Rng,
        va: &mut [f64],
        vb: &mut [f64],
        vc: &mut [f64],
    ) -> Result<(), TwinError> {
        add_noise(
            rng,
            self.voltage_noise_std_v,
            "sensor.voltage_noise_std_v",
            va,
            vb,
            vc,
        )
    }
}

fn add_noise(
    rng: &mut ChaCha8Rng,
    sd: f64,
    name: &'static str,
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
) -> Result<(), TwinError> {
    if sd > 0.0 {
        let normal = Normal::new(0.0, sd).map_err(|_| TwinError::InvalidParameter {
            name,
            value: sd,
            requirement: "must be finite and >= 0",
        })?;
        for ((x, y), z) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()) {
            *x += rng.sample(normal);
            *y += rng.sample(normal);
            *z += rng.sample(normal);
        }
    }
    Ok(())
}
