//! Streaming checks of sample times: spacing, jitter, gaps, duplicates, backwards time.

use serde::{Deserialize, Serialize};

/// Samples buffered to find the median spacing when no nominal rate is declared.
const WARMUP: usize = 1024;

/// Spacings per stretch over which the sample rate is measured (see [`SegmentRates`]).
pub const RATE_SEGMENT: u64 = 4096;

/// The sample rate measured over consecutive stretches of [`RATE_SEGMENT`] spacings (and the
/// last, shorter stretch when it has at least a quarter of that), each from its first and
/// last time: per-sample jitter averages out, a change of rate does not. Stretches with a
/// gap, a duplicate or a backward step are left out.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SegmentRates {
    /// Stretches measured.
    pub count: u64,
    /// Rate of the first stretch, Hz.
    pub first_hz: f64,
    /// Lowest stretch rate, Hz.
    pub min_hz: f64,
    /// Highest stretch rate, Hz.
    pub max_hz: f64,
    /// The first stretch whose rate differs from the first stretch's by more than 1 %: the
    /// index of its first sample and its rate, Hz.
    pub first_change: Option<(u64, f64)>,
}

impl SegmentRates {
    fn note(&mut self, first_index: u64, hz: f64) {
        if self.count == 0 {
            self.first_hz = hz;
            self.min_hz = hz;
            self.max_hz = hz;
        }
        self.count += 1;
        self.min_hz = self.min_hz.min(hz);
        self.max_hz = self.max_hz.max(hz);
        if self.first_change.is_none() && ((hz - self.first_hz) / self.first_hz).abs() > 0.01 {
            self.first_change = Some((first_index, hz));
        }
    }
}

/// Where the nominal sample spacing came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeriodSource {
    /// The channel metadata key `sample_rate_hz` (our writer puts it there).
    ChannelMetadata,
    /// The `sample_rate_hz` field of block messages.
    BlockField,
    /// The median of the first 1024 spacings between timestamps.
    MedianSpacing,
}

/// The first occurrence and count of one kind of time problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TimeEvents {
    /// How many spacings show the problem.
    pub count: u64,
    /// Index of the first sample after which it shows (the spacing `index → index + 1`).
    pub first_index: Option<u64>,
    /// Time of the sample at `first_index`, ns.
    pub first_time_ns: Option<u64>,
    /// Time of the sample at `first_index + 1`, ns.
    pub next_time_ns: Option<u64>,
}

impl TimeEvents {
    fn note(&mut self, index: u64, prev: u64, t: u64) {
        if self.count == 0 {
            self.first_index = Some(index);
            self.first_time_ns = Some(prev);
            self.next_time_ns = Some(t);
        }
        self.count += 1;
    }
}

/// What the time checks found on one channel.
///
/// A spacing `d = t[i+1] - t[i]` is compared with the nominal period `P`: `d < 0` is
/// backwards time, `d = 0` a duplicate, `d > gap_factor · P` a gap, and otherwise
/// `|d - P|` is jitter, counted as excessive when above `max(jitter_tolerance · P, 2 ns)`
/// (2 ns absorbs the rounding of times to whole nanoseconds).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TimingStats {
    /// Samples seen.
    pub sample_count: u64,
    /// Time of the first sample, ns.
    pub first_time_ns: u64,
    /// Time of the last sample, ns.
    pub last_time_ns: u64,
    /// Nominal spacing, ns (`None` with fewer than two samples and no declared rate).
    pub nominal_period_ns: Option<f64>,
    /// Where the nominal spacing came from.
    pub period_source: Option<PeriodSource>,
    /// Largest |spacing − nominal| among regular spacings, ns.
    pub max_jitter_ns: f64,
    /// Root mean square of (spacing − nominal) among regular spacings, ns.
    pub rms_jitter_ns: f64,
    /// Regular spacings whose jitter exceeds the tolerance.
    pub excess_jitter_count: u64,
    /// Spacings longer than `gap_factor` periods.
    pub gaps: TimeEvents,
    /// Largest spacing across a gap, ns.
    pub largest_gap_ns: u64,
    /// Spacings of zero.
    pub duplicates: TimeEvents,
    /// Negative spacings.
    pub backwards: TimeEvents,
    /// The rate over stretches of the log.
    #[serde(default)]
    pub segment_rates: SegmentRates,
}

/// The streaming analyser.
#[derive(Debug, Clone)]
pub(crate) struct Timing {
    stats: TimingStats,
    gap_factor: f64,
    jitter_tolerance: f64,
    warmup: Vec<u64>,
    prev: u64,
    sum_sq: f64,
    regular: u64,
    /// Time of the first sample of the current stretch, ns.
    seg_start_ns: u64,
    /// Sample count at which the current stretch ends.
    seg_end: u64,
    /// Whether the current stretch has a gap, duplicate or backward step.
    seg_dirty: bool,
}

impl Timing {
    pub(crate) fn new(gap_factor: f64, jitter_tolerance: f64) -> Self {
        Self {
            stats: TimingStats::default(),
            gap_factor,
            jitter_tolerance,
            warmup: Vec::new(),
            prev: 0,
            sum_sq: 0.0,
            regular: 0,
            seg_start_ns: 0,
            seg_end: 0,
            seg_dirty: false,
        }
    }

    /// Where the nominal period came from, once it is known.
    pub(crate) fn period_source(&self) -> Option<PeriodSource> {
        self.stats.period_source
    }

    /// Declares the nominal period before (or while) samples arrive.
    pub(crate) fn set_nominal(&mut self, period_ns: f64, source: PeriodSource) {
        if self.stats.nominal_period_ns.is_none() {
            self.stats.nominal_period_ns = Some(period_ns);
            self.stats.period_source = Some(source);
            self.replay_warmup();
        }
    }

    /// Feeds the next sample time.
    #[inline]
    pub(crate) fn push(&mut self, t: u64) {
        if self.stats.nominal_period_ns.is_none() {
            self.warmup.push(t);
            if self.warmup.len() > WARMUP {
                self.nominal_from_median();
            }
            return;
        }
        self.check(t);
    }

    /// Feeds consecutive sample times; the same results as [`push`](Self::push) on each,
    /// in the same order (so the jitter sums are bit-identical), with the state in registers.
    pub(crate) fn push_slice(&mut self, times: &[u64]) {
        let mut rest = times;
        // Warm-up, and the first sample, go the general way.
        while let Some((&t, tail)) = rest.split_first() {
            if self.stats.nominal_period_ns.is_some() && self.stats.sample_count > 0 {
                break;
            }
            self.push(t);
            rest = tail;
        }
        if rest.is_empty() || self.push_regular(rest) {
            return;
        }
        let period = self.stats.nominal_period_ns.unwrap_or(f64::NAN);
        let gap_limit = self.gap_factor * period;
        let jitter_limit = (self.jitter_tolerance * period).max(2.0);
        let mut prev = self.prev;
        let mut n = self.stats.sample_count;
        let mut sum_sq = self.sum_sq;
        let mut regular = self.regular;
        let mut max_jitter = self.stats.max_jitter_ns;
        let mut excess = self.stats.excess_jitter_count;
        let mut seg_end = self.seg_end;
        let mut seg_dirty = self.seg_dirty;
        for &t in rest {
            let index = n - 1;
            n += 1;
            if t <= prev {
                seg_dirty = true;
                if t < prev {
                    self.stats.backwards.note(index, prev, t);
                } else {
                    self.stats.duplicates.note(index, prev, t);
                }
            } else {
                let d = t - prev;
                if d as f64 > gap_limit {
                    seg_dirty = true;
                    self.stats.gaps.note(index, prev, t);
                    self.stats.largest_gap_ns = self.stats.largest_gap_ns.max(d);
                } else {
                    let dev = d as f64 - period;
                    sum_sq += dev * dev;
                    regular += 1;
                    let abs = dev.abs();
                    if abs > max_jitter {
                        max_jitter = abs;
                    }
                    if abs > jitter_limit {
                        excess += 1;
                    }
                }
            }
            prev = t;
            if n == seg_end {
                self.seg_dirty = seg_dirty;
                self.close_segment(n, t, RATE_SEGMENT);
                seg_end = self.seg_end;
                seg_dirty = false;
            }
        }
        self.seg_end = seg_end;
        self.seg_dirty = seg_dirty;
        self.prev = prev;
        self.stats.sample_count = n;
        self.stats.last_time_ns = prev;
        self.sum_sq = sum_sq;
        self.regular = regular;
        self.stats.max_jitter_ns = max_jitter;
        self.stats.excess_jitter_count = excess;
    }

    /// [`push_slice`](Self::push_slice) past the first sample when every spacing is
    /// regular and the period a whole number of nanoseconds: the deviations are then exact
    /// integers, and so are their squares and the running sum of squares while they stay
    /// below 2⁵³, so integer arithmetic gives the floating-point results bit for bit.
    /// Returns `false`, changing nothing, when that does not hold (a gap, a duplicate, a
    /// backward step, a fractional period, a sum that could round).
    fn push_regular(&mut self, times: &[u64]) -> bool {
        /// 2⁵³: integers below it are exact in f64.
        const EXACT: f64 = 9_007_199_254_740_992.0;
        let Some(period) = self.stats.nominal_period_ns else {
            return false;
        };
        let gap_limit = self.gap_factor * period;
        let jitter_limit = (self.jitter_tolerance * period).max(2.0);
        let exact = period >= 1.0
            && period.fract() == 0.0
            && gap_limit < EXACT / 2.0
            && jitter_limit.is_finite()
            && (0.0..EXACT).contains(&self.sum_sq);
        if !exact {
            return false;
        }
        let p = period as u64;
        // For whole d: `d as f64 > gap_limit` ⇔ d > ⌊gap_limit⌋ (and d ≥ 2⁵³ is beyond both),
        // `|dev| as f64 > jitter_limit` ⇔ |dev| > ⌊jitter_limit⌋.
        let gap = gap_limit.floor() as u64;
        let jitter = jitter_limit.min(EXACT).floor() as u64;
        let (mut prev, mut regular) = (self.prev, true);
        let (mut sum, mut max_dev, mut excess) = (0u64, 0u64, 0u64);
        // Every spacing exactly the period (a writer's clock, a block's sample times): each
        // deviation is 0, so the loop below would add nothing but the counts. Checked in one
        // branch-free pass of subtractions, several times cheaper than that loop.
        let exact_spacing = |t: &[u64]| {
            t.windows(2)
                .fold(true, |ok, w| ok & (w[1].wrapping_sub(w[0]) == p))
        };
        // Steps of p modulo 2⁶⁴ that end where unwrapped steps would have not wrapped.
        let unwrapped = |first: u64, last: u64| {
            ((times.len() - 1) as u64)
                .checked_mul(p)
                .and_then(|span| first.checked_add(span))
                == Some(last)
        };
        let periodic = 0 < p
            && p <= gap
            && times
                .first()
                .is_some_and(|&t| t.wrapping_sub(prev) == p && t > prev)
            && times.last().is_some_and(|&l| unwrapped(times[0], l))
            && exact_spacing(times);
        if periodic {
            prev = times[times.len() - 1];
        } else {
            for &t in times {
                let d = t.wrapping_sub(prev);
                regular &= (t > prev) & (d <= gap);
                let dev = d.abs_diff(p);
                sum = sum.wrapping_add(dev.wrapping_mul(dev));
                max_dev = max_dev.max(dev);
                excess += u64::from(dev > jitter);
                prev = t;
            }
        }
        // Regular spacings keep |dev| ≤ max(p, gap − p) < 2⁵², but the squares and their
        // sum (from the sum so far) must stay exact, and the u64 sum must not have wrapped.
        if !regular {
            return false;
        }
        let bound = (u128::from(max_dev) * u128::from(max_dev))
            .saturating_mul(times.len() as u128)
            .saturating_add(self.sum_sq as u128);
        if bound >= 1u128 << 53 {
            return false;
        }
        // Regular spacings leave the rate stretches clean: close those the slice completes.
        let before = self.stats.sample_count;
        let after = before + times.len() as u64;
        while self.seg_end > before && self.seg_end <= after {
            let end = self.seg_end;
            self.close_segment(end, times[(end - before - 1) as usize], RATE_SEGMENT);
        }
        self.sum_sq += sum as f64;
        self.regular += times.len() as u64;
        let max_dev = max_dev as f64;
        if max_dev > self.stats.max_jitter_ns {
            self.stats.max_jitter_ns = max_dev;
        }
        self.stats.excess_jitter_count += excess;
        self.prev = prev;
        self.stats.sample_count += times.len() as u64;
        self.stats.last_time_ns = prev;
        true
    }

    #[inline]
    fn check(&mut self, t: u64) {
        let n = self.stats.sample_count;
        self.stats.sample_count += 1;
        if n == 0 {
            self.stats.first_time_ns = t;
            self.stats.last_time_ns = t;
            self.prev = t;
            self.seg_start_ns = t;
            self.seg_end = 1 + RATE_SEGMENT;
            return;
        }
        self.check_spacing(t);
        if self.stats.sample_count == self.seg_end {
            self.close_segment(self.stats.sample_count, t, RATE_SEGMENT);
        }
    }

    /// Ends the stretch that closes at sample count `n` (time `t`) after `spacings`
    /// spacings, measures it when clean, and starts the next one there.
    fn close_segment(&mut self, n: u64, t: u64, spacings: u64) {
        if !self.seg_dirty && t > self.seg_start_ns {
            let hz = spacings as f64 * 1e9 / (t - self.seg_start_ns) as f64;
            self.stats.segment_rates.note(n - 1 - spacings, hz);
        }
        self.seg_start_ns = t;
        self.seg_end = n + RATE_SEGMENT;
        self.seg_dirty = false;
    }

    #[inline]
    fn check_spacing(&mut self, t: u64) {
        let n = self.stats.sample_count - 1;
        let prev = self.prev;
        self.prev = t;
        self.stats.last_time_ns = t;
        let period = self.stats.nominal_period_ns.unwrap_or(f64::NAN);
        let index = n - 1;
        if t < prev {
            self.seg_dirty = true;
            self.stats.backwards.note(index, prev, t);
            return;
        }
        let d = t - prev;
        if d == 0 {
            self.seg_dirty = true;
            self.stats.duplicates.note(index, prev, t);
        } else if d as f64 > self.gap_factor * period {
            self.seg_dirty = true;
            self.stats.gaps.note(index, prev, t);
            self.stats.largest_gap_ns = self.stats.largest_gap_ns.max(d);
        } else {
            let dev = d as f64 - period;
            self.sum_sq += dev * dev;
            self.regular += 1;
            let abs = dev.abs();
            if abs > self.stats.max_jitter_ns {
                self.stats.max_jitter_ns = abs;
            }
            if abs > (self.jitter_tolerance * period).max(2.0) {
                self.stats.excess_jitter_count += 1;
            }
        }
    }

    fn nominal_from_median(&mut self) {
        let mut deltas: Vec<i128> = self
            .warmup
            .windows(2)
            .map(|w| i128::from(w[1]) - i128::from(w[0]))
            .collect();
        if deltas.is_empty() {
            return;
        }
        let mid = deltas.len() / 2;
        let (_, median, _) = deltas.select_nth_unstable(mid);
        // A non-positive median leaves the period at 1 ns so that the checks still count the
        // duplicates and backward steps that caused it.
        let median = (*median).max(1) as f64;
        self.stats.nominal_period_ns = Some(median);
        self.stats.period_source = Some(PeriodSource::MedianSpacing);
        self.replay_warmup();
    }

    fn replay_warmup(&mut self) {
        for t in std::mem::take(&mut self.warmup) {
            self.check(t);
        }
    }

    /// Ends the analysis.
    pub(crate) fn finish(mut self) -> TimingStats {
        if self.stats.nominal_period_ns.is_none() {
            if self.warmup.len() >= 2 {
                self.nominal_from_median();
            } else {
                // Zero or one sample and no declared rate: nothing to compare.
                for t in std::mem::take(&mut self.warmup) {
                    self.check(t);
                }
            }
        }
        if self.regular > 0 {
            self.stats.rms_jitter_ns = (self.sum_sq / self.regular as f64).sqrt();
        }
        // The last stretch counts when it has at least a quarter of the spacings of a whole one.
        let n = self.stats.sample_count;
        let tail = (n + RATE_SEGMENT).saturating_sub(self.seg_end);
        if n >= 2 && (RATE_SEGMENT / 4..RATE_SEGMENT).contains(&tail) {
            let t = self.stats.last_time_ns;
            self.close_segment(n, t, tail);
        }
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(times: &[u64], nominal: Option<f64>) -> TimingStats {
        let mut t = Timing::new(1.5, 1e-3);
        if let Some(p) = nominal {
            t.set_nominal(p, PeriodSource::ChannelMetadata);
        }
        for &x in times {
            t.push(x);
        }
        t.finish()
    }

    #[test]
    fn push_slice_matches_push_one_by_one() {
        // Jitter, a gap, a duplicate and a backward step, with and without a declared period,
        // fed in uneven slices: every statistic must agree bit for bit.
        let mut times = Vec::new();
        let mut t = 1_000u64;
        for i in 0..5000u64 {
            t += match i {
                1500 => 350,
                2500 => 0,
                _ => 100 + (i * 7919 % 13),
            };
            times.push(if i == 3500 { t - 250 } else { t });
        }
        for nominal in [None, Some(104.0)] {
            let one = run(&times, nominal);
            let mut s = Timing::new(1.5, 1e-3);
            if let Some(p) = nominal {
                s.set_nominal(p, PeriodSource::ChannelMetadata);
            }
            for part in times.chunks(777) {
                s.push_slice(part);
            }
            let sliced = s.finish();
            assert_eq!(sliced, one);
            assert_eq!(sliced.rms_jitter_ns.to_bits(), one.rms_jitter_ns.to_bits());
            assert!(one.gaps.count >= 1 && one.duplicates.count == 1, "{one:?}");
            assert_eq!(one.backwards.count, 1);
        }
    }

    #[test]
    fn exactly_periodic_slices_match_push_one_by_one() {
        // The shortcut for spacings of exactly the period: whole runs, a run that passes the
        // end of u64 (each step is +p modulo 2^64, but the clock wrapped: backward steps),
        // a run with one spacing off by 1 ns, and a slice that starts after a gap.
        let p = 100_000u64;
        let from = |start: u64, n: u64| (0..n).map(move |i| start.wrapping_add(i * p));
        let mut off: Vec<u64> = from(0, 9000).collect();
        off[4000] += 1;
        let mut gapped: Vec<u64> = from(0, 5000).collect();
        gapped.extend(from(600_000_000, 5000));
        let cases: [(&str, Vec<u64>); 4] = [
            ("whole", from(7, 12_000).collect()),
            ("wraps", from(u64::MAX - 3000 * p, 6000).collect()),
            ("off by one", off),
            ("gap", gapped),
        ];
        for (name, times) in cases {
            let one = run(&times, Some(p as f64));
            for part in [1usize, 999, 4096, 5000, 12_000] {
                let mut s = Timing::new(1.5, 1e-3);
                s.set_nominal(p as f64, PeriodSource::ChannelMetadata);
                for slice in times.chunks(part) {
                    s.push_slice(slice);
                }
                let sliced = s.finish();
                assert_eq!(sliced, one, "{name}, slices of {part}");
                assert_eq!(
                    sliced.rms_jitter_ns.to_bits(),
                    one.rms_jitter_ns.to_bits(),
                    "{name}"
                );
            }
            match name {
                "wraps" => assert!(one.backwards.count >= 1, "{one:?}"),
                "off by one" => assert_eq!(one.max_jitter_ns, 1.0),
                "gap" => assert_eq!(one.gaps.count, 1),
                _ => assert_eq!(one.max_jitter_ns, 0.0),
            }
        }
    }

    #[test]
    fn integer_fast_path_matches_push_one_by_one() {
        // Long regular runs (the fast path) with jitter, in slices, next to the general path:
        // whole and fractional periods, a sum of squares beyond 2^53 (where the floating-point
        // sum rounds), and irregular spacings in some slices.
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |m: u64| {
            rng = rng
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (rng >> 33) % m
        };
        for (period, jitter, nominal) in [
            (100_000u64, 0u64, Some(100_000.0)),
            (100_000, 7, Some(100_000.0)),
            (100_000, 40_000, Some(100_000.0)),
            (333_333, 3, Some(1e9 / 3000.0)),
            (1_000, 400, None),
            (90_000_000, 30_000_000, Some(90_000_000.0)),
        ] {
            let mut times = Vec::new();
            let mut t = 5_000u64;
            for i in 0..20_000u64 {
                t += period + next(2 * jitter + 1) - jitter;
                if i == 17_000 {
                    t += 10 * period; // a gap
                }
                times.push(t);
            }
            let one = run(&times, nominal);
            for part in [1usize, 977, 4096, 20_000] {
                let mut s = Timing::new(1.5, 1e-3);
                if let Some(p) = nominal {
                    s.set_nominal(p, PeriodSource::ChannelMetadata);
                }
                for slice in times.chunks(part) {
                    s.push_slice(slice);
                }
                let sliced = s.finish();
                assert_eq!(sliced, one, "period {period} jitter {jitter} part {part}");
                assert_eq!(
                    sliced.rms_jitter_ns.to_bits(),
                    one.rms_jitter_ns.to_bits(),
                    "period {period} jitter {jitter} part {part}"
                );
            }
            assert_eq!(one.gaps.count, 1);
            assert_eq!(
                one.excess_jitter_count > 0,
                jitter as f64 > 1e-3 * period as f64
            );
        }
        // The fast path is the one taken on regular spacings, and only on them.
        let mut s = Timing::new(1.5, 1e-3);
        s.set_nominal(100_000.0, PeriodSource::ChannelMetadata);
        s.push(0);
        assert!(s.push_regular(&[100_003, 199_998, 300_000]));
        assert!(!s.push_regular(&[400_000, 400_000]), "a duplicate");
        assert!(!s.push_regular(&[550_001]), "a gap");
        let mut f = Timing::new(1.5, 1e-3);
        f.set_nominal(1e9 / 3000.0, PeriodSource::ChannelMetadata);
        f.push(0);
        assert!(!f.push_regular(&[333_333]), "a fractional period");
    }

    #[test]
    fn segment_rates_find_a_rate_change_but_not_jitter() {
        // 10 kHz for 10 000 samples, then 12.5 kHz: the stretch that starts at sample 12 288
        // (the first wholly past the change at 10 000 ... 12 288 is 3 · 4096) runs at 12.5 kHz.
        let mut times = vec![0u64];
        for i in 1..20_000u64 {
            let step = if i <= 10_000 { 100_000 } else { 80_000 };
            times.push(times[i as usize - 1] + step);
        }
        for nominal in [None, Some(100_000.0)] {
            let s = run(&times, nominal);
            let r = s.segment_rates;
            assert!((r.first_hz - 10_000.0).abs() < 1e-6, "{r:?}");
            let (at, hz) = r.first_change.expect("a change");
            // The stretch across the change (samples 8 192 ... 12 288) is already off by
            // more than 1 %.
            assert_eq!(at, 8192);
            assert!(hz > 10_100.0 && hz < 12_500.0, "{hz}");
            assert!((r.max_hz - 12_500.0).abs() < 1e-6, "{r:?}");
            let mut sliced = Timing::new(1.5, 1e-3);
            if let Some(p) = nominal {
                sliced.set_nominal(p, PeriodSource::ChannelMetadata);
            }
            for part in times.chunks(1000) {
                sliced.push_slice(part);
            }
            assert_eq!(sliced.finish(), s);
        }
        // ±4 % jitter on every sample of a steady 10 kHz log averages out over a stretch.
        let jittered: Vec<u64> = (0..20_000u64)
            .map(|i| i * 100_000 + (i * 7919 % 9) * 1000)
            .collect();
        let r = run(&jittered, None).segment_rates;
        assert_eq!(r.first_change, None, "{r:?}");
        assert_eq!(r.count, 5, "{r:?}");
        assert!((r.max_hz / r.min_hz - 1.0) < 1e-3, "{r:?}");
    }

    #[test]
    fn median_ignores_a_few_gaps() {
        let mut times: Vec<u64> = (0..100).map(|i| i * 100).collect();
        times.extend((0..100).map(|i| 20_000 + i * 100));
        let s = run(&times, None);
        assert_eq!(s.nominal_period_ns, Some(100.0));
        assert_eq!(s.gaps.count, 1);
        assert_eq!(s.gaps.first_index, Some(99));
        assert_eq!(s.largest_gap_ns, 20_000 - 9_900);
        assert_eq!(s.sample_count, 200);
    }

    #[test]
    fn backwards_and_duplicates_are_located() {
        let s = run(&[0, 10, 20, 20, 30, 25, 40], Some(10.0));
        assert_eq!(s.duplicates.count, 1);
        assert_eq!(s.duplicates.first_index, Some(2));
        assert_eq!(s.backwards.count, 1);
        assert_eq!(s.backwards.first_index, Some(4));
        assert_eq!(s.backwards.next_time_ns, Some(25));
    }

    #[test]
    fn jitter_rms_matches_closed_form() {
        // Spacings alternate P+j and P-j: rms = max = j.
        let mut times = vec![0u64];
        for i in 0..2000u64 {
            let last = *times.last().unwrap();
            times.push(last + if i % 2 == 0 { 1030 } else { 970 });
        }
        let s = run(&times, None);
        // Median of alternating spacings is one of them: rms deviation from it is then the
        // rms of {0, 60}, i.e. 60/√2.
        let p = s.nominal_period_ns.unwrap();
        assert!(p == 970.0 || p == 1030.0);
        assert!((s.rms_jitter_ns - 60.0 / 2f64.sqrt()).abs() < 0.1, "{s:?}");
        assert_eq!(s.max_jitter_ns, 60.0);
    }
}
