//! The current-sensor model.

use super::*;

#[test]
fn same_seed_same_bytes_different_seed_different_noise() {
    let cfg = |seed: u64| SimConfig {
        duration_s: 0.05,
        sensor: SensorModel {
            noise_std_a: 0.05,
            adc_lsb_a: 0.0,
            seed,
        },
        ..SimConfig::default()
    };
    let bits = |o: &SimOutput| -> Vec<u64> {
        o.ia.iter()
            .chain(&o.ib)
            .chain(&o.ic)
            .map(|x| x.to_bits())
            .collect()
    };
    let a = simulate(&cfg(1)).expect("runs");
    let b = simulate(&cfg(1)).expect("runs");
    let c = simulate(&cfg(2)).expect("runs");
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(a.ia, c.ia);
    // The noise has the requested standard deviation and no mean.
    let clean = simulate(&SimConfig {
        duration_s: 0.05,
        ..SimConfig::default()
    })
    .expect("runs");
    let noise: Vec<f64> = (0..a.len())
        .flat_map(|k| {
            [
                a.ia[k] - clean.ia[k],
                a.ib[k] - clean.ib[k],
                a.ic[k] - clean.ic[k],
            ]
        })
        .collect();
    let sd = rms(&noise);
    // 1500 draws: the sample sd has relative standard error ≈ 1/√3000 ≈ 1.8 %.
    assert!((sd - 0.05).abs() < 0.1 * 0.05, "{sd}");
    assert!(mean(&noise).abs() < 5.0 * 0.05 / (noise.len() as f64).sqrt());
    // Speed, torque and fault current are not touched by the sensor.
    assert_eq!(a.speed_rad_s, clean.speed_rad_s);
}

#[test]
fn quantisation_snaps_to_the_lsb() {
    let lsb = 0.01;
    let out = simulate(&SimConfig {
        duration_s: 0.02,
        sensor: SensorModel {
            noise_std_a: 0.0,
            adc_lsb_a: lsb,
            seed: 0,
        },
        ..SimConfig::default()
    })
    .expect("runs");
    let clean = simulate(&SimConfig {
        duration_s: 0.02,
        ..SimConfig::default()
    })
    .expect("runs");
    for k in 0..out.len() {
        let q = out.ia[k] / lsb;
        assert!((q - q.round()).abs() < 1e-9);
        assert!((out.ia[k] - clean.ia[k]).abs() <= 0.5 * lsb + 1e-12);
    }
}
