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
            ..SensorModel::default()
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
            ..SensorModel::default()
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

#[test]
fn gain_and_offset_are_the_exact_linear_map_before_the_noise() {
    let gain = [1.02, 0.97, 1.0];
    let offset_a = [0.05, -0.03, 0.0];
    let run = |sensor: SensorModel| {
        simulate(&SimConfig {
            duration_s: 0.02,
            sensor,
            ..SimConfig::default()
        })
        .expect("runs")
    };
    let clean = run(SensorModel::default());
    let mapped = run(SensorModel {
        gain,
        offset_a,
        ..SensorModel::default()
    });
    for (x, (got, base)) in [
        (&mapped.ia, &clean.ia),
        (&mapped.ib, &clean.ib),
        (&mapped.ic, &clean.ic),
    ]
    .into_iter()
    .enumerate()
    {
        for k in 0..got.len() {
            assert_eq!(got[k], gain[x] * base[k] + offset_a[x]);
        }
    }
    // With noise: the same draws are added after the map.
    let noise = SensorModel {
        noise_std_a: 0.05,
        seed: 3,
        ..SensorModel::default()
    };
    let noisy = run(noise);
    let both = run(SensorModel {
        gain,
        offset_a,
        ..noise
    });
    for k in 0..both.len() {
        let n = noisy.ib[k] - clean.ib[k];
        let want = gain[1] * clean.ib[k] + offset_a[1] + n;
        assert!((both.ib[k] - want).abs() < 1e-12);
    }
    let e = simulate(&SimConfig {
        sensor: SensorModel {
            gain: [1.0, f64::NAN, 1.0],
            ..SensorModel::default()
        },
        ..SimConfig::default()
    })
    .expect_err("NaN gain");
    assert!(e.to_string().contains("sensor.gain"), "{e}");
}

#[test]
fn recorded_voltages_are_the_supplys_and_leave_the_currents_alone() {
    let (u, phi_u, h5, phi5) = (0.02, 0.4, 0.04, 0.3);
    let supply = Supply {
        negative_sequence_fraction: u,
        negative_sequence_angle_rad: phi_u,
        harmonics: vec![Harmonic {
            order: 5,
            fraction: h5,
            phase_rad: phi5,
        }],
        ..Supply::default()
    };
    let sensor = SensorModel {
        noise_std_a: 0.02,
        seed: 11,
        ..SensorModel::default()
    };
    let cfg = SimConfig {
        supply,
        sensor,
        duration_s: 0.04,
        ..SimConfig::default()
    };
    let plain = simulate(&cfg).expect("runs");
    assert!(plain.va.is_empty() && plain.vb.is_empty() && plain.vc.is_empty());
    let rec = simulate(&SimConfig {
        record_voltages: true,
        ..cfg.clone()
    })
    .expect("runs");
    assert_eq!(rec.ia, plain.ia);
    assert_eq!(rec.ib, plain.ib);
    assert_eq!(rec.ic, plain.ic);
    // The documented phase voltages, written out per phase (80 V peak at 50 Hz).
    for k in 0..rec.len() {
        let th = TAU * 50.0 * rec.time_s(k);
        for (x, got) in [&rec.va, &rec.vb, &rec.vc].into_iter().enumerate() {
            let sh = -(x as f64) * TAU / 3.0;
            let want = 80.0
                * ((th + sh).cos()
                    + u * (th + phi_u - sh).cos()
                    + h5 * (5.0 * (th + sh) + phi5).cos());
            assert!((got[k] - want).abs() < 1e-9, "k {k} phase {x}");
        }
    }
    // Voltage noise: its own stream, the requested size, currents untouched.
    let noisy = simulate(&SimConfig {
        record_voltages: true,
        sensor: SensorModel {
            voltage_noise_std_v: 0.5,
            ..sensor
        },
        ..cfg
    })
    .expect("runs");
    assert_eq!(noisy.ia, plain.ia);
    let d: Vec<f64> = (0..noisy.len())
        .flat_map(|k| {
            [
                noisy.va[k] - rec.va[k],
                noisy.vb[k] - rec.vb[k],
                noisy.vc[k] - rec.vc[k],
            ]
        })
        .collect();
    // 1200 draws: relative standard error of the sd ≈ 2 %.
    assert!((rms(&d) - 0.5).abs() < 0.1 * 0.5, "{}", rms(&d));
}
