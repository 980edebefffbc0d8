//! `WindowStream`: the same windows whatever the chunking, and unreadable windows said so
//! without stopping the stream.

use motordiag_features::{
    FeatureConfig, FeatureExtractor, FeatureSet, StreamWindow, WindowIssue, WindowStream,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::{refs, unbalanced};

/// The windows tests' signal at 10 kHz, 47 Hz.
fn signal(n: usize, seed: u64) -> [Vec<f64>; 3] {
    unbalanced(10_000.0, 47.0, n, seed)
}

/// Pushes `x` in pieces of random size (1 to `max` samples) and collects every window.
fn stream_in_pieces(
    stream: &mut WindowStream,
    x: &[Vec<f64>; 3],
    max: usize,
    seed: u64,
) -> Vec<StreamWindow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    let mut at = 0;
    while at < x[0].len() {
        let end = (at + rng.random_range(1..=max)).min(x[0].len());
        stream
            .push_into([&x[0][at..end], &x[1][at..end], &x[2][at..end]], &mut out)
            .expect("equal lengths");
        at = end;
    }
    out
}

#[test]
fn random_chunk_sizes_give_the_windows_of_the_whole_signal() {
    let x = signal(42_000, 3);
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let whole = fx.windows_for(refs(&x), FeatureSet::Ami).expect("whole");
    assert_eq!(whole.len(), 4);
    for (seed, max) in [(1, 7), (2, 1000), (3, 30_000), (4, 100_000)] {
        let mut stream = fx.stream(FeatureSet::Ami);
        let got = stream_in_pieces(&mut stream, &x, max, seed);
        let got: Vec<_> = got
            .into_iter()
            .map(|w| w.outcome.expect("readable"))
            .collect();
        assert_eq!(got, whole, "pieces up to {max}");
    }
    // Parallel extraction gives the same windows.
    let mut par = fx.stream(FeatureSet::Ami).parallel(true);
    let got = par.push(refs(&x)).expect("push");
    assert_eq!(got.len(), whole.len());
    for (g, w) in got.iter().zip(&whole) {
        assert_eq!(g.outcome.as_ref().expect("readable"), w);
    }
}

#[test]
fn a_dead_window_is_reported_and_the_stream_goes_on() {
    // Window 1 of 4 has all three phases exactly zero (a de-energised motor).
    let mut x = signal(40_000, 5);
    for p in &mut x {
        p[10_000..20_000].fill(0.0);
    }
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let mut stream = fx.stream(FeatureSet::Physics);
    let got = stream_in_pieces(&mut stream, &x, 3000, 9);
    assert_eq!(got.len(), 4);
    assert_eq!(
        got.iter().map(|w| w.start_sample).collect::<Vec<_>>(),
        [0, 10_000, 20_000, 30_000]
    );
    assert!(matches!(got[1].outcome, Err(WindowIssue::Features(_))));
    for i in [0, 2, 3] {
        let w = got[i].outcome.as_ref().expect("readable");
        // The readable windows are those of the signal alone.
        let s = 10_000 * i;
        let alone = fx
            .window([
                &x[0][s..s + 10_000],
                &x[1][s..s + 10_000],
                &x[2][s..s + 10_000],
            ])
            .expect("window");
        assert_eq!(
            w.vector(FeatureSet::Physics),
            alone.vector(FeatureSet::Physics)
        );
    }
    // Nothing is held beyond the tail after the last window.
    assert_eq!(stream.held(), 0);
}

#[test]
fn a_non_finite_sample_spoils_only_its_window() {
    let mut x = signal(30_000, 6);
    x[1][14_321] = f64::NAN;
    x[2][14_000] = f64::INFINITY;
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let mut stream = fx.stream(FeatureSet::Physics);
    let got = stream_in_pieces(&mut stream, &x, 777, 1);
    assert_eq!(got.len(), 3);
    assert!(got[0].outcome.is_ok() && got[2].outcome.is_ok());
    match &got[1].outcome {
        Err(WindowIssue::NonFinite { signal, index, .. }) => {
            assert_eq!((*signal, *index), ("ic", 14_000));
        }
        other => panic!("expected a non-finite window, got {other:?}"),
    }
    let msg = got[1].outcome.as_ref().unwrap_err().to_string();
    assert!(msg.contains("sample 14000 of ic"), "{msg}");
}

#[test]
fn a_gap_ends_the_window_and_the_next_starts_after_it() {
    let x = signal(35_000, 7);
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let mut stream = fx.stream(FeatureSet::Physics);
    let first = stream.push([&x[0][..15_000], &x[1][..15_000], &x[2][..15_000]]);
    assert_eq!(first.expect("push").len(), 1);
    let gap = stream.gap().expect("an incomplete window before the gap");
    assert_eq!((gap.start_sample, gap.len_samples), (10_000, 5000));
    assert!(matches!(
        gap.outcome,
        Err(WindowIssue::Gap {
            last_sample: 14_999,
            len: 5000,
            needed: 10_000
        })
    ));
    assert!(stream.gap().is_none(), "nothing held after a gap");
    let after = stream
        .push([&x[0][15_000..], &x[1][15_000..], &x[2][15_000..]])
        .expect("push");
    // The windows after the gap start at the first sample after it.
    assert_eq!(
        after.iter().map(|w| w.start_sample).collect::<Vec<_>>(),
        [15_000, 25_000]
    );
    let alone = fx
        .window([
            &x[0][15_000..25_000],
            &x[1][15_000..25_000],
            &x[2][15_000..25_000],
        ])
        .expect("window");
    assert_eq!(
        after[0]
            .outcome
            .as_ref()
            .expect("readable")
            .vector(FeatureSet::Physics),
        alone.vector(FeatureSet::Physics)
    );
}

#[test]
fn unequal_phases_are_refused_and_nothing_is_appended() {
    let fx = FeatureExtractor::new(&FeatureConfig::default(), 10_000.0).expect("valid");
    let mut stream = fx.stream(FeatureSet::Physics);
    let err = stream.push([&[1.0, 2.0], &[1.0], &[1.0, 2.0]]).unwrap_err();
    assert!(err.to_string().contains("ib 1"), "{err}");
    assert_eq!(stream.held(), 0);
}

#[test]
fn a_gap_after_skipped_samples_keeps_the_sample_count() {
    // Hop longer than the window: after 12 000 samples the stream waits to skip 3000 more
    // before the next window; a gap then means those never come, and the window after the
    // gap starts at sample 12 000, the next sample pushed.
    let x = signal(30_000, 8);
    let cfg = FeatureConfig {
        window: motordiag_features::WindowConfig {
            length: motordiag_features::Span::Samples(5000),
            hop: motordiag_features::Span::Samples(15_000),
        },
        ..FeatureConfig::default()
    };
    let fx = FeatureExtractor::new(&cfg, 10_000.0).expect("valid");
    let mut stream = fx.stream(FeatureSet::Physics);
    let first = stream
        .push([&x[0][..12_000], &x[1][..12_000], &x[2][..12_000]])
        .expect("push");
    assert_eq!(first.len(), 1);
    assert!(stream.gap().is_none());
    assert_eq!(stream.held_from(), 12_000);
    let after = stream
        .push([
            &x[0][12_000..18_000],
            &x[1][12_000..18_000],
            &x[2][12_000..18_000],
        ])
        .expect("push");
    assert_eq!(after.len(), 1);
    assert_eq!(after[0].start_sample, 12_000);
}
