//! Bad input gives typed errors with helpful messages.

use motordiag_features::{
    ami, estimate_supply, extract_window, park_modulus, AmiConfig, FeatureConfig, FeatureError,
    FreqConfig,
};

use crate::common::{refs, Signal};

fn good() -> [Vec<f64>; 3] {
    Signal::balanced(10_000.0, 50.0, 10_000, 1.0, 0.0).generate()
}

#[test]
fn nan_and_inf_are_rejected_with_their_position() {
    let mut x = good();
    x[1][123] = f64::NAN;
    let e = estimate_supply(refs(&x), 10_000.0, &FreqConfig::default()).expect_err("NaN");
    assert!(
        matches!(
            e,
            FeatureError::NonFinite {
                signal: "ib",
                index: 123,
                ..
            }
        ),
        "{e}"
    );
    x[1][123] = 0.0;
    x[2][7] = f64::INFINITY;
    let e = park_modulus(&x[0], &x[1], &x[2]).expect_err("inf");
    assert!(
        matches!(
            e,
            FeatureError::NonFinite {
                signal: "ic",
                index: 7,
                ..
            }
        ),
        "{e}"
    );
    let e = ami(&[1.0, f64::NAN, 2.0], 1, &AmiConfig::default()).expect_err("NaN");
    assert!(e.to_string().contains("sample 1"), "{e}");
}

#[test]
fn mismatched_lengths_are_rejected() {
    let x = good();
    let e = estimate_supply(
        [&x[0], &x[1][..9999], &x[2]],
        10_000.0,
        &FreqConfig::default(),
    )
    .expect_err("mismatch");
    assert_eq!(
        e,
        FeatureError::LengthMismatch {
            ia: 10_000,
            ib: 9999,
            ic: 10_000
        }
    );
    assert!(e.to_string().contains("equally long"));
    let e = park_modulus(&x[0], &x[1], &x[2][..5]).expect_err("mismatch");
    assert!(matches!(e, FeatureError::LengthMismatch { ic: 5, .. }));
}

#[test]
fn constant_signals_are_rejected() {
    let c = vec![2.5; 10_000];
    let e = estimate_supply([&c, &c, &c], 10_000.0, &FreqConfig::default()).expect_err("constant");
    assert!(matches!(e, FeatureError::ConstantSignal { .. }), "{e}");
    let e = ami(&c, 3, &AmiConfig::default()).expect_err("constant");
    assert!(
        matches!(e, FeatureError::ConstantSignal { value, .. } if value == 2.5),
        "{e}"
    );
    assert!(e.to_string().contains("check the sensor"));
}

#[test]
fn too_short_windows_are_rejected() {
    // 20 Hz needs 2 periods = 1000 samples at 10 kHz.
    let x = Signal::balanced(10_000.0, 50.0, 999, 1.0, 0.0).generate();
    let e = estimate_supply(refs(&x), 10_000.0, &FreqConfig::default()).expect_err("short");
    assert!(
        matches!(e, FeatureError::WindowTooShort { samples: 999, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("longer window"), "{e}");
    let x = Signal::balanced(10_000.0, 50.0, 1000, 1.0, 0.0).generate();
    assert!(estimate_supply(refs(&x), 10_000.0, &FreqConfig::default()).is_ok());
    let e = ami(&[1.0, 2.0, 3.0], 3, &AmiConfig::default()).expect_err("lag");
    assert!(matches!(e, FeatureError::TooShort { .. }), "{e}");
    // The fault-region window must fit: at 20 Hz, L = 250 and lag 300 is needed.
    let x = Signal::balanced(10_000.0, 50.0, 300, 1.0, 0.0).generate();
    let e = extract_window(refs(&x), 10_000.0, &FeatureConfig::default()).expect_err("short");
    assert!(matches!(e, FeatureError::WindowTooShort { .. }), "{e}");
    let x = Signal::balanced(10_000.0, 50.0, 1200, 1.0, 0.0).generate();
    let cfg = FeatureConfig {
        fault_window: motordiag_features::FaultWindow::Lags { half_width: 1000 },
        ..FeatureConfig::default()
    };
    let e = extract_window(refs(&x), 10_000.0, &cfg).expect_err("lags beyond the window");
    assert!(
        matches!(e, FeatureError::TooShort { samples: 1200, .. }),
        "{e}"
    );
}

#[test]
fn bad_sample_rates_and_ranges_are_rejected() {
    let x = good();
    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = estimate_supply(refs(&x), fs, &FreqConfig::default()).expect_err("fs");
        assert!(matches!(e, FeatureError::BadSampleRate { .. }), "{e}");
    }
    for (lo, hi) in [(60.0, 20.0), (0.0, 50.0), (20.0, 4999.0), (f64::NAN, 50.0)] {
        let cfg = FreqConfig {
            min_hz: lo,
            max_hz: hi,
            ..FreqConfig::default()
        };
        let e = estimate_supply(refs(&x), 10_000.0, &cfg).expect_err("range");
        assert!(
            matches!(e, FeatureError::BadFrequencyRange { .. }),
            "{lo}..{hi}: {e}"
        );
    }
    let cfg = AmiConfig {
        bins: 1,
        ..AmiConfig::default()
    };
    let e = ami(&x[0], 3, &cfg).expect_err("bins");
    assert!(
        matches!(
            e,
            FeatureError::BadConfig {
                field: "ami.bins",
                ..
            }
        ),
        "{e}"
    );
}
