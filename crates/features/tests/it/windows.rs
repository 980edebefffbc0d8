//! Fault-region window (eq. 10), feature sets, windowing, the coherent 2f estimate.

use motordiag_features::{
    fit_tone, park_modulus, AmiConfig, Binned, FaultWindow, FeatureConfig, FeatureExtractor,
    FeatureSet, FreqConfig, Span, WindowConfig, WindowFeatures,
};
use rand_distr::{Distribution, Normal};

use crate::common::{refs, rng, unbalanced};

#[test]
fn default_window_is_the_papers_integer_lags_around_fs_over_2f() {
    let x = unbalanced(10_000.0, 50.0, 10_000, 1);
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let w = fx.window(refs(&x)).expect("window");
    assert!((w.supply.frequency_hz - 50.0).abs() < 1e-3);
    assert!((w.ami.location_lags - 100.0).abs() < 1e-2);
    let want: Vec<f64> = (50..=150).map(|l| l as f64).collect();
    assert_eq!(w.ami.lags, want);
    let m = park_modulus(&x[0], &x[1], &x[2]).expect("valid");
    let b = Binned::new(&m, &AmiConfig::default()).expect("valid");
    for (l, v) in w.ami.lags.iter().zip(&w.ami.values) {
        assert_eq!(*v, b.at_lag(*l as usize).expect("lag"));
    }
    // The modulus ripples at 2f with period L = 100 lags: the AMI at the window's centre
    // (one ripple period) is above the quarter periods (lags 75 and 125), where the ripple
    // is in quadrature with itself; at the ends (half periods) it is mirrored, informative again.
    let centre = w.ami.values[50];
    assert!(
        centre > w.ami.values[25] + 0.1 && centre > w.ami.values[75] + 0.1,
        "{:?}",
        w.ami.values
    );
}

#[test]
fn low_rate_rule_clamps_then_resamples_to_the_same_length() {
    // 1 kHz, 60 Hz: L = 8.33, c = 8 < 50. Half-width clamps to 7, 101 lags over [1, 15].
    let cfg = FeatureConfig {
        freq: FreqConfig {
            min_hz: 40.0,
            max_hz: 70.0,
            ..FreqConfig::default()
        },
        ..FeatureConfig::default()
    };
    let x = unbalanced(1_000.0, 60.0, 1_000, 2);
    let fx = FeatureExtractor::new(&cfg, 1_000.0).expect("valid");
    let w = fx.window(refs(&x)).expect("window");
    assert_eq!(w.ami.values.len(), 101);
    assert_eq!(w.ami.lags.first().copied(), Some(1.0));
    assert_eq!(w.ami.lags.last().copied(), Some(15.0));
    assert!(w.ami.lags.windows(2).all(|p| p[1] > p[0]));
    let m = park_modulus(&x[0], &x[1], &x[2]).expect("valid");
    let b = Binned::new(&m, &AmiConfig::default()).expect("valid");
    // Every 50/7-th point is an integer lag: 0, 50/7·… only the ends and the centre are
    // exactly integral (lags 1, 8, 15); interpolated points lie between their neighbours.
    for (i, lag) in [(0usize, 1usize), (50, 8), (100, 15)] {
        assert!((w.ami.lags[i] - lag as f64).abs() < 1e-12);
        assert!((w.ami.values[i] - b.at_lag(lag).expect("lag")).abs() < 1e-12);
    }
    for (l, v) in w.ami.lags.iter().zip(&w.ami.values) {
        let (a, c) = (
            b.at_lag(l.floor() as usize).expect("lag"),
            b.at_lag(l.ceil() as usize).expect("lag"),
        );
        assert!(*v >= a.min(c) - 1e-12 && *v <= a.max(c) + 1e-12);
    }
    // The same rule on the unclamped case changes nothing: checked by the default test.
}

#[test]
fn period_window_spans_a_fixed_share_of_the_ripple_period() {
    let cfg = FeatureConfig {
        fault_window: FaultWindow::Period {
            points: 21,
            fraction: 0.25,
        },
        ..FeatureConfig::default()
    };
    let x = unbalanced(10_000.0, 40.0, 10_000, 3);
    let w = FeatureExtractor::new(&cfg, 10_000.0)
        .expect("valid")
        .window(refs(&x))
        .expect("window");
    let l = w.ami.location_lags;
    assert!((l - 125.0).abs() < 1e-2);
    assert_eq!(w.ami.values.len(), 21);
    assert!((w.ami.lags[0] - 0.75 * l).abs() < 1e-9);
    assert!((w.ami.lags[20] - 1.25 * l).abs() < 1e-9);
}

#[test]
fn feature_sets_have_names_matching_vectors() {
    let x = unbalanced(10_000.0, 30.0, 10_000, 4);
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let w = fx.window(refs(&x)).expect("window");
    for set in [
        FeatureSet::Ami,
        FeatureSet::AmiRipple,
        FeatureSet::Physics,
        FeatureSet::All,
    ] {
        let names = fx.names(set);
        let v = w.vector(set);
        assert_eq!(names.len(), v.len(), "{set:?}");
        assert!(v.iter().all(|x| x.is_finite()), "{set:?}");
    }
    let all = fx.names(FeatureSet::All);
    assert_eq!(all[0], "supply_hz");
    assert_eq!(all[1], "ripple_pp_rel");
    assert_eq!(all[9], "ami_000");
    let v = w.vector(FeatureSet::All);
    assert_eq!(v[0], w.supply.frequency_hz);
    assert_eq!(&v[9..], &w.ami.values[..]);
    // Physics features see the 3 % negative sequence.
    let p = w.physics();
    assert!((p[4] - 0.03).abs() < 1e-3, "neg seq ratio {}", p[4]);
    // Ripple p-p over the mean: √6·I2 / (√(3/2)·I1) = 2·I2/I1, plus noise peaks.
    assert!((p[0] - 0.06).abs() < 0.01, "ripple {}", p[0]);
    // Coherent 2f over the mean: I2/I1.
    assert!((p[2] - 0.03).abs() < 5e-4, "2f {}", p[2]);
}

#[test]
fn configs_and_records_round_trip_through_json() {
    let cfg = FeatureConfig {
        window: WindowConfig {
            length: Span::Seconds(0.5),
            hop: Span::Samples(2500),
        },
        fault_window: FaultWindow::Period {
            points: 33,
            fraction: 0.4,
        },
        ..FeatureConfig::default()
    };
    let s = serde_json::to_string(&cfg).expect("serialise");
    let back: FeatureConfig = serde_json::from_str(&s).expect("deserialise");
    assert_eq!(back, cfg);
    let partial: FeatureConfig = serde_json::from_str(r#"{"ami": {"bins": 8}}"#).expect("defaults");
    assert_eq!(partial.ami.bins, 8);
    assert_eq!(partial.freq, FreqConfig::default());
    assert!(serde_json::from_str::<FeatureConfig>(r#"{"amy": {}}"#).is_err());

    let x = unbalanced(10_000.0, 30.0, 10_000, 5);
    let w = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0)
        .expect("valid")
        .window(refs(&x))
        .expect("window");
    let s = serde_json::to_string(&w).expect("serialise");
    let back: WindowFeatures = serde_json::from_str(&s).expect("deserialise");
    assert_eq!(back, w);
}

#[test]
fn windows_hop_over_the_signal_and_match_single_windows() {
    let (fs, n) = (10_000.0, 35_000);
    let x = unbalanced(fs, 45.0, n, 6);
    let cfg = FeatureConfig {
        window: WindowConfig {
            length: Span::Seconds(1.0),
            hop: Span::Seconds(0.5),
        },
        ..FeatureConfig::default()
    };
    let fx = FeatureExtractor::new(&cfg, fs).expect("valid");
    let ws = fx.windows(refs(&x)).expect("windows");
    // (35 000 − 10 000) / 5000 + 1 = 6 whole windows; the tail is dropped.
    assert_eq!(ws.len(), 6);
    for (i, w) in ws.iter().enumerate() {
        assert_eq!(w.start_sample, i * 5000);
        let s = w.start_sample;
        let one = fx
            .window([
                &x[0][s..s + 10_000],
                &x[1][s..s + 10_000],
                &x[2][s..s + 10_000],
            ])
            .expect("window");
        assert_eq!(one.supply, w.supply);
        assert_eq!(one.ami, w.ami);
    }
    assert!(fx
        .windows([&x[0][..500], &x[1][..500], &x[2][..500]])
        .expect("short")
        .is_empty());
}

#[test]
fn coherent_2f_standard_error_matches_monte_carlo_spread() {
    let (fs, n, f2, amp, sigma) = (10_000.0, 10_000, 87.3, 0.01, 0.05);
    // Expected spread σ√(2/N) = 7.1e-4: amplitude is 14 standard errors, Gaussian regime.
    let normal = Normal::new(0.0, sigma).expect("normal");
    let mut r = rng(77);
    let trials = 300;
    let (mut amps, mut ses) = (Vec::new(), Vec::new());
    for _ in 0..trials {
        let x: Vec<f64> = (0..n)
            .map(|i| {
                1.2 + amp * (2.0 * std::f64::consts::PI * f2 * i as f64 / fs + 0.9).cos()
                    + normal.sample(&mut r)
            })
            .collect();
        let t = fit_tone(&x, fs, f2).expect("fit");
        amps.push(t.amplitude);
        ses.push(t.amplitude_se);
    }
    let mean = amps.iter().sum::<f64>() / trials as f64;
    let spread =
        (amps.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (trials - 1) as f64).sqrt();
    let se = ses.iter().sum::<f64>() / trials as f64;
    // Standard deviation from 300 trials is good to about 4 %.
    assert!(
        (spread / se - 1.0).abs() < 0.15,
        "spread {spread:e} vs se {se:e}"
    );
    assert!(
        (se / (sigma * (2.0 / n as f64).sqrt()) - 1.0).abs() < 0.02,
        "se {se:e}"
    );
    assert!(
        (mean - amp).abs() < 4.0 * se / (trials as f64).sqrt(),
        "mean {mean} vs {amp}"
    );
}

#[test]
fn pipeline_2f_standard_error_reflects_phase_noise() {
    // White phase noise σ maps to white radial noise σ on the Park modulus (the transform
    // is orthonormal), so the 2f standard error is about σ·√(2/N).
    let x = unbalanced(10_000.0, 50.0, 10_000, 8);
    let w = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0)
        .expect("valid")
        .window(refs(&x))
        .expect("window");
    let want = 0.002 * (2.0f64 / 10_000.0).sqrt();
    assert!(
        (w.twice_supply.amplitude_se / want - 1.0).abs() < 0.1,
        "{:?}",
        w.twice_supply
    );
}

#[test]
fn windows_for_physics_skips_only_the_ami_window() {
    let fs = 10_000.0;
    let n = 20_000;
    let w = std::f64::consts::TAU * 43.0 / fs;
    let ph = |k: f64, amp: f64| -> Vec<f64> {
        (0..n)
            .map(|i| amp * (w * i as f64 - k * std::f64::consts::TAU / 3.0).cos())
            .collect()
    };
    let (a, b, c) = (ph(0.0, 3.0), ph(1.0, 2.9), ph(2.0, 3.05));
    let ex = FeatureExtractor::new(&FeatureConfig::default(), fs).unwrap();
    let all = ex.windows([&a, &b, &c]).unwrap();
    let lean = ex.windows_for([&a, &b, &c], FeatureSet::Physics).unwrap();
    assert_eq!(all.len(), 2);
    for (x, y) in all.iter().zip(&lean) {
        assert_eq!(x.vector(FeatureSet::Physics), y.vector(FeatureSet::Physics));
        assert!(y.ami.values.is_empty());
        assert_eq!(x.ami.values.len(), 101);
        assert_eq!(x.ami.location_lags, y.ami.location_lags);
    }
    let with_ami = ex.windows_for([&a, &b, &c], FeatureSet::Ami).unwrap();
    assert_eq!(with_ami, all);
}

#[test]
fn window_stream_gives_the_windows_of_the_whole_signal() {
    // Overlapping, adjacent and gapped windows; pieces of uneven size, some shorter than a
    // hop, one longer than several windows.
    let x = unbalanced(10_000.0, 47.0, 47_000, 9);
    let cases = [(5000, 2500), (5000, 5000), (4000, 7000)];
    for (length, hop) in cases {
        let cfg = FeatureConfig {
            window: WindowConfig {
                length: Span::Samples(length),
                hop: Span::Samples(hop),
            },
            ..FeatureConfig::default()
        };
        let fx = FeatureExtractor::new(&cfg, 10_000.0).expect("valid");
        for set in [FeatureSet::Ami, FeatureSet::Physics] {
            let whole = fx.windows_for(refs(&x), set).expect("whole");
            let mut stream = fx.stream(set);
            let mut got: Vec<WindowFeatures> = Vec::new();
            let mut at = 0;
            for (i, piece) in [1, 999, 2500, 3001, 20_000, 7].iter().cycle().enumerate() {
                if at >= x[0].len() || i > 100 {
                    break;
                }
                let end = (at + piece).min(x[0].len());
                let part = [&x[0][at..end], &x[1][at..end], &x[2][at..end]];
                got.extend(
                    stream
                        .push(part)
                        .expect("push")
                        .into_iter()
                        .map(|w| w.outcome.expect("a readable window")),
                );
                at = end;
                // Held: less than a window plus the piece just pushed.
                assert!(
                    at - stream.held_from().min(at) < length + piece,
                    "{length}/{hop}"
                );
            }
            assert_eq!(got.len(), whole.len(), "{length}/{hop} {set:?}");
            assert!(!got.is_empty());
            assert_eq!(got, whole, "{length}/{hop} {set:?}");
        }
    }
}

#[test]
fn window_ami_values_are_the_reference_estimator_bit_for_bit() {
    // The record's fault-region AMI (integer lags at 10 kHz) against the one-histogram-per-lag
    // reference on the same binned modulus, for windows at 20, 43 and 60 Hz.
    for (f, seed) in [(20.5, 1), (43.21, 2), (59.5, 3)] {
        let x = unbalanced(10_000.0, f, 10_000, seed);
        let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
        let w = fx.window(refs(&x)).expect("window");
        let m = park_modulus(&x[0], &x[1], &x[2]).expect("valid");
        let b = Binned::new(&m, &AmiConfig::default()).expect("valid");
        for (&lag, &v) in w.ami.lags.iter().zip(&w.ami.values) {
            assert_eq!(lag.fract(), 0.0);
            let want = crate::ami::reference_ami(b.indices(), 16, lag as usize);
            assert_eq!(v.to_bits(), want.to_bits(), "{f} Hz, lag {lag}");
        }
    }
}
