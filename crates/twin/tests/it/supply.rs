//! Supply: ramps, unbalance, harmonics.

use super::*;

#[test]
fn frequency_ramp_ends_at_the_new_operating_point() {
    let motor = MotorParams::default();
    let cfg = SimConfig {
        supply: Supply {
            frequency_hz: 30.0,
            ramp: Some(Ramp {
                start_s: 0.05,
                duration_s: 0.5,
                to_hz: 50.0,
            }),
            ..Supply::default()
        },
        settling_s: 3.0,
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let m = motor.check().expect("valid");
    let op = operating_point(&m, 80.0, 50.0, &Load::default()).expect("op");
    let speed = mean(&out.speed_rad_s);
    assert!((speed - op.speed_rad_s).abs() < 0.01 * op.speed_rad_s);
    // Frequency of the currents from zero crossings of ia: 50 Hz.
    let ups: Vec<usize> = (1..out.len())
        .filter(|&k| out.ia[k - 1] < 0.0 && out.ia[k] >= 0.0)
        .collect();
    let periods = (ups.len() - 1) as f64;
    let f = periods * out.sample_rate_hz / (ups[ups.len() - 1] - ups[0]) as f64;
    assert!((f - 50.0).abs() < 0.1, "{f}");
    // Starting at 30 Hz, the V/f point at 30 Hz: lower speed.
    let op30 = operating_point(&m, 48.0, 30.0, &Load::default()).expect("op");
    assert!(op30.speed_rad_s < op.speed_rad_s * 0.7);
}

#[test]
fn unbalance_makes_a_healthy_ellipse() {
    // 1 % negative sequence: the modulus ripples at 2f by about 2·|I₋|·√1.5 even when healthy.
    let cfg = SimConfig {
        supply: Supply {
            negative_sequence_fraction: 0.01,
            ..Supply::default()
        },
        duration_s: 0.1,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let r = ripple_pp(&park_modulus(&out));
    let small_fault = ripple_pp(&park_modulus(&run_fault(0.005, 0.2)));
    assert!(r > 10.0 * small_fault, "{r} vs {small_fault}");
    // Steady from the start: the initial state includes the negative-sequence currents.
    let first = rms(&out.ia[..200]);
    let last = rms(&out.ia[out.len() - 200..]);
    assert!((first - last).abs() < 1e-3 * last, "{first} vs {last}");
}

#[test]
fn harmonics_start_steady_and_appear_in_the_currents() {
    use motordiag_twin::Harmonic;
    let cfg = SimConfig {
        supply: Supply {
            harmonics: vec![
                Harmonic {
                    order: 5,
                    fraction: 0.05,
                    phase_rad: 0.0,
                },
                Harmonic {
                    order: 7,
                    fraction: 0.03,
                    phase_rad: 1.0,
                },
            ],
            ..Supply::default()
        },
        duration_s: 0.2,
        ..SimConfig::default()
    };
    let out = simulate(&cfg).expect("runs");
    let first = rms(&out.ia[..200]);
    let last = rms(&out.ia[out.len() - 200..]);
    assert!((first - last).abs() < 1e-3 * last, "{first} vs {last}");
    // 5th-harmonic current amplitude by correlation over 10 whole periods, against the
    // T circuit at 250 Hz: the 5th is a negative sequence, so it sees the rotor turning
    // backwards, slip (5ω + ω_r)/(5ω).
    let n = out.len();
    let w5 = TAU * 250.0;
    let (mut c, mut s) = (0.0, 0.0);
    for k in 0..n {
        let t = out.time_s(k);
        c += out.ia[k] * (w5 * t).cos();
        s += out.ia[k] * (w5 * t).sin();
    }
    let amp5 = 2.0 * c.hypot(s) / n as f64;
    let m = MotorParams::default().check().expect("valid");
    let speed = mean(&out.speed_rad_s);
    let slip5_neg = (w5 + speed) / w5;
    let want = equivalent_circuit(&m, 0.05 * 80.0, 250.0, slip5_neg)
        .stator_current
        .norm();
    assert!(
        (amp5 - want).abs() < 0.02 * want,
        "{amp5} vs {want} (slip {slip5_neg})"
    );
}
