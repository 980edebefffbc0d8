//! Auto mutual information of a series (eq. 4), histogram (plug-in) estimator, in nats.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, FeatureError, Result};

/// Largest supported bin count (indices are stored as `u16`).
pub const MAX_BINS: usize = 1024;

/// Joint-histogram cells above which lags are computed in parallel: below it the work per
/// lag is too small for rayon's hand-off to pay (measured: a 10 000-sample series, 101
/// lags, 16 bins takes about 0.4 ms sequentially).
const PARALLEL_MIN_WORK: usize = 4_000_000;

/// Lags per pass of the grouped AMI kernel.
const GROUP: usize = 8;

/// Joint-histogram cells (B²) up to which the grouped kernel is used: GROUP histograms of
/// u32 stay within L1 (64 bins: 128 KiB would not, 32 bins: 32 KiB does).
const GROUPED_MAX_CELLS: usize = 32 * 32;

/// Bytes per sample of the one-hot table, and the largest bin count of the one-hot kernel.
const ONE_HOT_ROW: usize = 16;

/// Lags per pass of the one-hot kernel: eight 32-byte registers of 4-bit counts, four lags
/// (16 bins each) per register.
const PASS_LAGS: usize = 32;

/// One-hot rows per 32-byte register (8 bytes a row: 16 bins of 4 bits).
const LINE_ROWS: usize = 4;

/// Samples counted in 4-bit lanes before they are moved to u8 lanes (a nibble holds 15).
const NIBBLE_RUN: usize = 15;

/// Samples counted in u8 lanes before the counts are widened (a u8 holds 255 = 17 × 15).
const U8_RUN: usize = 255;

/// Entries of the cached c ln c table (32 KiB).
const XLNX_TABLE: usize = 4096;

/// Where the histogram bin edges come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum BinEdges {
    /// `bins` equal bins spanning the window's own minimum to maximum (default). Invariant
    /// to the signal's offset and scale, so the AMI measures shape only.
    #[default]
    PerWindow,
    /// `bins` equal bins over [`min`, `max`] in the unit of the series (after mean removal,
    /// if configured); samples outside go to the end bins. Keeps amplitude information,
    /// so windows of different loads are binned alike.
    Fixed {
        /// Lower edge of the first bin.
        min: f64,
        /// Upper edge of the last bin.
        max: f64,
    },
}

/// Configuration of the AMI estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AmiConfig {
    /// Number of equal-width bins B per axis (default 16, 2..=[`MAX_BINS`]).
    ///
    /// The plug-in estimator's bias for independent samples is about (B−1)²/(2N) nats
    /// (0.011 nats at B = 16, N = 10 000; 0.048 at B = 32): 16 keeps it two orders of
    /// magnitude below the AMI of the Park modulus at its ripple period (about 1 nat) while
    /// resolving a ripple a few percent of the bin range deep.
    pub bins: usize,
    /// Bin edges per window or fixed (default per window).
    pub edges: BinEdges,
    /// Subtract the series mean before binning (default false). Irrelevant for
    /// [`BinEdges::PerWindow`]; with fixed edges it makes them relative to the mean.
    pub remove_mean: bool,
}

impl Default for AmiConfig {
    fn default() -> Self {
        AmiConfig {
            bins: 16,
            edges: BinEdges::PerWindow,
            remove_mean: false,
        }
    }
}

impl AmiConfig {
    /// Validates the configuration.
    pub fn check(&self) -> Result<()> {
        if !(2..=MAX_BINS).contains(&self.bins) {
            return Err(FeatureError::BadConfig {
                field: "ami.bins",
                value: self.bins.to_string(),
                reason: "the bin count must be between 2 and 1024",
            });
        }
        if let BinEdges::Fixed { min, max } = self.edges {
            if !(min.is_finite() && max.is_finite() && max > min) {
                return Err(FeatureError::BadConfig {
                    field: "ami.edges",
                    value: format!("{min}..{max}"),
                    reason: "fixed edges need finite min < max",
                });
            }
        }
        Ok(())
    }
}

/// A series binned once: one bin index per sample.
#[derive(Debug, Clone)]
pub struct Binned {
    idx: Vec<u16>,
    bins: usize,
}

impl Binned {
    /// Bins `series` under `cfg`. Errors on an invalid config, non-finite samples, an empty
    /// series, or a constant series with per-window edges.
    pub fn new(series: &[f64], cfg: &AmiConfig) -> Result<Self> {
        cfg.check()?;
        check_finite("series", series)?;
        if series.is_empty() {
            return Err(FeatureError::TooShort {
                samples: 0,
                needed: 1,
                what: "AMI of an empty series",
            });
        }
        let mean = if cfg.remove_mean {
            series.iter().sum::<f64>() / series.len() as f64
        } else {
            0.0
        };
        let (lo, hi) = match cfg.edges {
            BinEdges::PerWindow => series
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v - mean), b.max(v - mean))
                }),
            BinEdges::Fixed { min, max } => (min, max),
        };
        Self::from_edges(series, cfg, mean, lo, hi)
    }

    /// [`Binned::new`] of a series whose extrema the caller folded from ±∞ by `f64::min`
    /// and `f64::max` in index order: with per-window edges and no mean removal they are the
    /// edges (the same values as the fold of `new`, since v − 0 = v).
    pub(crate) fn with_extrema(
        series: &[f64],
        cfg: &AmiConfig,
        min: f64,
        max: f64,
    ) -> Result<Self> {
        if cfg.edges != BinEdges::PerWindow || cfg.remove_mean || series.is_empty() {
            return Self::new(series, cfg);
        }
        cfg.check()?;
        check_finite("series", series)?;
        Self::from_edges(series, cfg, 0.0, min, max)
    }

    /// Bins `series` − `mean` into `cfg.bins` equal bins over [lo, hi].
    fn from_edges(series: &[f64], cfg: &AmiConfig, mean: f64, lo: f64, hi: f64) -> Result<Self> {
        if hi <= lo {
            return Err(FeatureError::ConstantSignal {
                signal: "series",
                value: series[0],
            });
        }
        let scale = cfg.bins as f64 / (hi - lo);
        let top = (cfg.bins - 1) as f64;
        let idx = series
            .iter()
            .map(|&v| ((v - mean - lo) * scale).clamp(0.0, top) as u16)
            .collect();
        Ok(Binned {
            idx,
            bins: cfg.bins,
        })
    }

    /// Bin index of every sample.
    pub fn indices(&self) -> &[u16] {
        &self.idx
    }

    /// Samples in the series.
    pub fn len(&self) -> usize {
        self.idx.len()
    }

    /// True for an empty series (never, for a successfully built one).
    pub fn is_empty(&self) -> bool {
        self.idx.is_empty()
    }

    /// Bin count per axis.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Mutual information between x\[n\] and x\[n+lag\] over the N − lag pairs, nats.
    ///
    /// Uses the pairs' own marginals, so the value is the mutual information of the empirical
    /// joint distribution: non-negative, and at lag 0 the entropy of the binned series.
    pub fn at_lag(&self, lag: usize) -> Result<f64> {
        if lag >= self.idx.len() {
            return Err(FeatureError::TooShort {
                samples: self.idx.len(),
                needed: lag + 1,
                what: "AMI at this lag",
            });
        }
        Ok(self.mi(lag, &mut Vec::new()))
    }

    /// AMI at every lag in `lags`, in order; lags computed in parallel when the work is large.
    pub fn at_lags(&self, lags: std::ops::RangeInclusive<usize>) -> Result<Vec<f64>> {
        let (first, last) = (*lags.start(), *lags.end());
        if last >= self.idx.len() {
            return Err(FeatureError::TooShort {
                samples: self.idx.len(),
                needed: last + 1,
                what: "AMI up to the largest requested lag",
            });
        }
        if last < first {
            return Ok(Vec::new());
        }
        let work = (last - first + 1) * self.idx.len();
        let parallel = work >= PARALLEL_MIN_WORK && rayon::current_num_threads() > 1;
        if self.bins <= ONE_HOT_ROW && self.idx.len() <= u32::MAX as usize {
            return Ok(self.at_lags_one_hot(first, last, parallel));
        }
        let cells = self.bins * self.bins;
        if cells <= GROUPED_MAX_CELLS {
            // Lag groups are independent: in parallel when the work is large.
            let groups: Vec<usize> = (first..=last).step_by(GROUP).collect();
            let run = |buf: &mut Vec<u32>, start: usize| {
                let end = (start + GROUP - 1).min(last);
                self.mi_group(start, end, buf)
            };
            let curves: Vec<Vec<f64>> = if parallel {
                groups
                    .into_par_iter()
                    .map_init(Default::default, run)
                    .collect()
            } else {
                let mut bufs = Default::default();
                groups.into_iter().map(|g| run(&mut bufs, g)).collect()
            };
            return Ok(curves.concat());
        }
        if parallel {
            Ok(lags
                .into_par_iter()
                .map_init(Vec::new, |buf, lag| self.mi(lag, buf))
                .collect())
        } else {
            let mut buf = Vec::new();
            Ok(lags.map(|lag| self.mi(lag, &mut buf)).collect())
        }
    }

    /// AMI at lags `first..=last` (at most [`GROUP`] of them) in one pass over the series:
    /// for each sample n the pairs (b\[n\], b\[n+τ\]) of every lag of the group go to that
    /// lag's own joint histogram, so consecutive updates of one histogram are a group apart
    /// (no store-to-load chain) and b\[n\] is read once. Counts, and the reduction of
    /// [`mi`](Self::mi), are the same: so is every value, bit for bit.
    fn mi_group(&self, first: usize, last: usize, buf: &mut Vec<u32>) -> Vec<f64> {
        let b = self.bins;
        let cells = b * b;
        let len = self.idx.len();
        let g = last - first + 1;
        buf.clear();
        buf.resize(GROUP * (cells.max(1024) + 16), 0);
        // Pairs common to every lag of the group: n < len − last.
        let common = len - last;
        let x = &self.idx[..common];
        let ys = &self.idx[first..];
        let stride = if g == GROUP && cells <= 1024 {
            count_group::<1024, 1040>(x, ys, b, &mut buf[..GROUP * 1040]);
            1040
        } else {
            for (n, &xi) in x.iter().enumerate() {
                let r = xi as usize * b;
                for (k, &yi) in ys[n..n + g].iter().enumerate() {
                    buf[k * cells + r + yi as usize] += 1;
                }
            }
            cells
        };
        // The tails: lag first + k has len − first − k pairs.
        for k in 0..g {
            let lag = first + k;
            let h = &mut buf[k * stride..k * stride + cells];
            for n in common..len - lag {
                h[self.idx[n] as usize * b + self.idx[n + lag] as usize] += 1;
            }
        }
        let mut rows = vec![0u32; b];
        let mut cols = vec![0u32; b];
        (0..g)
            .map(|k| {
                let h = &buf[k * stride..k * stride + cells];
                let m = len - (first + k);
                reduce(h, b, m, &mut rows, &mut cols)
            })
            .collect()
    }

    /// AMI at lags `first..=last` for b ≤ [`ONE_HOT_ROW`] bins (series shorter than 2³²),
    /// counted row by row of the joint histograms.
    ///
    /// Row a of the histogram of lag τ is the histogram of b\[n + τ\] over the samples n in
    /// bin a. With one-hot rows O\[m\] (bin j of sample m a 4-bit 1 at nibble j, 8 bytes), the
    /// rows a of 32 consecutive lags τ₀..τ₀+31 at once are Σ_{n in bin a} (O\[n + τ₀\], …,
    /// O\[n + τ₀ + 31\]): eight 32-byte lines per sample, added into eight registers of 4-bit
    /// counts, moved to u8 counts every [`NIBBLE_RUN`] samples and widened to u32 every
    /// [`U8_RUN`]. No histogram is stored to while it is counted (no store-to-load chain), and a sample
    /// costs one vector add per four lags. Table rows past the series are zero: the tails
    /// (lag τ has len − τ pairs) count themselves. The counts equal the plain ones and
    /// [`reduce_pass`] sums them in [`reduce`]'s order: every value is that of
    /// [`mi`](Self::mi), bit for bit.
    fn at_lags_one_hot(&self, first: usize, last: usize, parallel: bool) -> Vec<f64> {
        let len = self.idx.len();
        let b = self.bins;
        let passes = (last - first + 1).div_ceil(PASS_LAGS);
        // Samples with a partner at some lag of the range: n < len − first.
        let pairs = len - first;
        // Row j is sample first + j (zero past the series), as far as the last pass reads.
        let lines = pairs + passes * PASS_LAGS;
        // The table and the sample lists are reused by the thread's next call (a fresh
        // 300 KiB allocation per window costs its page faults).
        let (mut table, mut pos) = ONE_HOT_SCRATCH.take();
        let tail = &self.idx[first..];
        table.clear();
        table.extend(tail.iter().map(|&i| 1u64 << (4 * (i as u32 & 15))));
        table.resize(lines, 0);
        // The samples n < pairs grouped by bin, ascending (a counting sort): the samples of
        // a bin come in runs, and their table lines overlap.
        let mut count = [[0usize; ONE_HOT_ROW]; 4];
        for (n, &i) in self.idx[..pairs].iter().enumerate() {
            // Four sets of counters: a smooth series puts consecutive samples into one bin,
            // whose counter would carry a store-to-load chain.
            count[n % 4][i as usize & 15] += 1;
        }
        let mut start = vec![0usize; b + 1];
        let mut next = [0usize; ONE_HOT_ROW];
        for a in 0..b {
            next[a] = start[a];
            start[a + 1] = start[a] + (0..4).map(|r| count[r][a]).sum::<usize>();
        }
        pos.clear();
        pos.resize(pairs, 0u32);
        for (n, &i) in self.idx[..pairs].iter().enumerate() {
            let slot = &mut next[i as usize & 15];
            if let Some(p) = pos.get_mut(*slot) {
                *p = n as u32;
            }
            *slot += 1;
        }
        let run = |p: usize| -> Vec<f64> {
            let lag0 = first + p * PASS_LAGS;
            let width = (last + 1 - lag0).min(PASS_LAGS);
            let regs = width.div_ceil(LINE_ROWS);
            let row_len = LINE_ROWS * ONE_HOT_ROW * regs;
            let mut counts = vec![0u32; b * row_len];
            for (a, out) in counts.chunks_exact_mut(row_len).enumerate() {
                let samples = &pos[start[a]..start[a + 1]];
                count_rows(&table, samples, p * PASS_LAGS, regs, out);
            }
            reduce_pass(&counts, b, row_len, width, len - lag0)
        };
        let curves: Vec<Vec<f64>> = if parallel {
            (0..passes).into_par_iter().map(run).collect()
        } else {
            (0..passes).map(run).collect()
        };
        ONE_HOT_SCRATCH.set((table, pos));
        curves.concat()
    }

    /// The estimator kernel. `buf` is reused joint-histogram storage.
    fn mi(&self, lag: usize, buf: &mut Vec<u32>) -> f64 {
        let b = self.bins;
        let m = self.idx.len() - lag;
        let x = &self.idx[..m];
        let y = &self.idx[lag..];
        // Four interleaved sub-histograms: a smooth series puts consecutive pairs into the
        // same cell, and one histogram would serialise on store-to-load forwarding.
        let cells = b * b;
        buf.clear();
        buf.resize(4 * cells, 0);
        let (h0, rest) = buf.split_at_mut(cells);
        let (h1, rest) = rest.split_at_mut(cells);
        let (h2, h3) = rest.split_at_mut(cells);
        let mut xc = x.chunks_exact(4);
        let mut yc = y.chunks_exact(4);
        for (xs, ys) in (&mut xc).zip(&mut yc) {
            h0[xs[0] as usize * b + ys[0] as usize] += 1;
            h1[xs[1] as usize * b + ys[1] as usize] += 1;
            h2[xs[2] as usize * b + ys[2] as usize] += 1;
            h3[xs[3] as usize * b + ys[3] as usize] += 1;
        }
        for (&xi, &yi) in xc.remainder().iter().zip(yc.remainder()) {
            h0[xi as usize * b + yi as usize] += 1;
        }
        for k in 0..cells {
            h0[k] += h1[k] + h2[k] + h3[k];
        }
        let mut rows = vec![0u32; b];
        let mut cols = vec![0u32; b];
        reduce(h0, b, m, &mut rows, &mut cols)
    }
}

/// Counts the pairs (x\[n\], ys\[n + k\]), k < [`GROUP`], into histogram k of `hist`
/// (GROUP blocks of `STRIDE` counters, the first b² used, row stride b). Fixed-size blocks
/// and a mask that never changes an index (r + y < b² ≤ CELLS, CELLS a power of two) let the
/// compiler drop the bounds checks and keep the block addresses in registers; STRIDE is
/// CELLS plus 64 bytes, so that no two blocks sit a multiple of 4 KiB apart (4K aliasing
/// would make the stores of different lags wait on each other).
fn count_group<const CELLS: usize, const STRIDE: usize>(
    x: &[u16],
    ys: &[u16],
    b: usize,
    hist: &mut [u32],
) {
    let mut blocks = hist.chunks_exact_mut(STRIDE);
    let mut next = || {
        blocks
            .next()
            .and_then(|c| <&mut [u32; STRIDE]>::try_from(c).ok())
    };
    let (Some(h0), Some(h1), Some(h2), Some(h3), Some(h4), Some(h5), Some(h6), Some(h7)) = (
        next(),
        next(),
        next(),
        next(),
        next(),
        next(),
        next(),
        next(),
    ) else {
        return;
    };
    let mask = CELLS - 1;
    for (&xi, y) in x.iter().zip(ys.windows(GROUP)) {
        let r = xi as usize * b;
        h0[(r + y[0] as usize) & mask] += 1;
        h1[(r + y[1] as usize) & mask] += 1;
        h2[(r + y[2] as usize) & mask] += 1;
        h3[(r + y[3] as usize) & mask] += 1;
        h4[(r + y[4] as usize) & mask] += 1;
        h5[(r + y[5] as usize) & mask] += 1;
        h6[(r + y[6] as usize) & mask] += 1;
        h7[(r + y[7] as usize) & mask] += 1;
    }
}

thread_local! {
    /// The one-hot table and sample lists of [`Binned::at_lags_one_hot`], kept per thread.
    static ONE_HOT_SCRATCH: std::cell::Cell<(Vec<u64>, Vec<u32>)> =
        const { std::cell::Cell::new((Vec::new(), Vec::new())) };
}

/// Adds the one-hot rows row0 + n .. row0 + n + 4·`regs` (bin j of a row at nibble j) of
/// every sample n in `samples` into `out`: 64·`regs` counters, lag row0 + t and bin j at
/// t·16 + j; `regs` in 1..=8.
fn count_rows(table: &[u64], samples: &[u32], row0: usize, regs: usize, out: &mut [u32]) {
    match regs {
        1 => count_rows_n::<1>(table, samples, row0, out),
        2 => count_rows_n::<2>(table, samples, row0, out),
        3 => count_rows_n::<3>(table, samples, row0, out),
        4 => count_rows_n::<4>(table, samples, row0, out),
        5 => count_rows_n::<5>(table, samples, row0, out),
        6 => count_rows_n::<6>(table, samples, row0, out),
        7 => count_rows_n::<7>(table, samples, row0, out),
        _ => count_rows_n::<8>(table, samples, row0, out),
    }
}

/// [`count_rows`] with `R` registers: AVX2 when the CPU has it, else portable (same counts).
fn count_rows_n<const R: usize>(table: &[u64], samples: &[u32], row0: usize, out: &mut [u32]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = crate::sinefit::v3() {
        return simd.vectorize(RowsAvx::<R> {
            simd,
            table,
            samples,
            row0,
            out,
        });
    }
    count_rows_portable::<R>(table, samples, row0, out);
}

/// The portable [`count_rows_n`] (also the reference the AVX2 path must equal).
fn count_rows_portable<const R: usize>(
    table: &[u64],
    samples: &[u32],
    row0: usize,
    out: &mut [u32],
) {
    let ops = LaneOps {
        zero: [0u8; 32],
        add: |a: [u8; 32], b: [u8; 32]| std::array::from_fn(|l| a[l].wrapping_add(b[l])),
        low: |a: [u8; 32]| a.map(|v| v & 15),
        high: |a: [u8; 32]| a.map(|v| v >> 4),
        load: |w| w,
        store: |a| a,
    };
    rows_kernel::<R, [u8; 32], _, _, _, _, _>(table, samples, row0, out, ops);
}

/// [`count_rows_n`] on AVX2: the `R` accumulators are `u8x32` registers.
#[cfg(target_arch = "x86_64")]
struct RowsAvx<'a, const R: usize> {
    simd: pulp::x86::V3,
    table: &'a [u64],
    samples: &'a [u32],
    row0: usize,
    out: &'a mut [u32],
}

#[cfg(target_arch = "x86_64")]
impl<const R: usize> pulp::NullaryFnOnce for RowsAvx<'_, R> {
    type Output = ();

    #[inline(always)]
    fn call(self) {
        use pulp::{u16x16, u8x32, Simd};
        let RowsAvx {
            simd,
            table,
            samples,
            row0,
            out,
        } = self;
        let mask = simd.splat_u8s(15);
        let ops = LaneOps {
            zero: simd.splat_u8s(0),
            add: |a, b| simd.add_u8s(a, b),
            low: |a| simd.and_u8s(a, mask),
            high: |a: u8x32| {
                let shifted: u16x16 = simd.shr_const_u16x16::<4>(pulp::cast(a));
                simd.and_u8s(pulp::cast(shifted), mask)
            },
            load: pulp::cast,
            store: pulp::cast,
        };
        rows_kernel::<R, u8x32, _, _, _, _, _>(table, samples, row0, out, ops);
    }
}

/// Lane operations of [`rows_kernel`] on 32 u8 counters: wrapping add, the low and the high
/// nibble of each byte, load from and store to bytes.
struct LaneOps<L, A, Lo, Hi, Ld, St> {
    zero: L,
    add: A,
    low: Lo,
    high: Hi,
    load: Ld,
    store: St,
}

/// The row-count loop: [`NIBBLE_RUN`] samples summed in `R` accumulators of 4-bit counts,
/// moved to 2·`R` of u8 counts (even and odd bins), widened into `out` every [`U8_RUN`].
#[inline(always)]
fn rows_kernel<const R: usize, L, A, Lo, Hi, Ld, St>(
    table: &[u64],
    samples: &[u32],
    row0: usize,
    out: &mut [u32],
    ops: LaneOps<L, A, Lo, Hi, Ld, St>,
) where
    L: Copy,
    A: Fn(L, L) -> L,
    Lo: Fn(L) -> L,
    Hi: Fn(L) -> L,
    Ld: Fn([u8; 32]) -> L,
    St: Fn(L) -> [u8; 32],
{
    let bytes: &[u8] = pulp::bytemuck::cast_slice(table);
    for run in samples.chunks(U8_RUN) {
        let mut even = [ops.zero; R];
        let mut odd = [ops.zero; R];
        for short in run.chunks(NIBBLE_RUN) {
            let mut acc = [ops.zero; R];
            for &n in short {
                let s = (n as usize + row0) * 8;
                // Always in range: the table holds the rows of the last pass.
                let Some(w) = bytes.get(s..s + 32 * R) else {
                    continue;
                };
                let Ok(w) = <&[[u8; 32]; R]>::try_from(pulp::as_arrays::<32, u8>(w).0) else {
                    continue;
                };
                for (a, &v) in acc.iter_mut().zip(w) {
                    *a = (ops.add)(*a, (ops.load)(v));
                }
            }
            for k in 0..R {
                even[k] = (ops.add)(even[k], (ops.low)(acc[k]));
                odd[k] = (ops.add)(odd[k], (ops.high)(acc[k]));
            }
        }
        // Register k, byte q: lag 4k + q/8, bins 2(q mod 8) (even) and 2(q mod 8) + 1 (odd).
        for (k, o) in out.chunks_exact_mut(2 * 32).enumerate().take(R) {
            let (e, d) = ((ops.store)(even[k]), (ops.store)(odd[k]));
            for q in 0..32 {
                o[2 * q] += e[q] as u32;
                o[2 * q + 1] += d[q] as u32;
            }
        }
    }
}

/// The mutual information of the `width` lags of one pass of [`Binned::at_lags_one_hot`]:
/// `counts` holds `b` rows of `row_len` counters (lag t, bin j at t·16 + j), and lag t has
/// `pairs0` − t pairs. The sums of every lag are [`reduce`]'s, term by term in its order,
/// the lags' chains interleaved (adding c ln c = +0 for an empty cell changes no sum of
/// non-negative terms).
fn reduce_pass(counts: &[u32], b: usize, row_len: usize, width: usize, pairs0: usize) -> Vec<f64> {
    let table = xlnx_table();
    let xl = |c: u32| match table.get(c as usize) {
        Some(&v) => v,
        None => xlnx(c),
    };
    let mut joint = [0.0f64; PASS_LAGS];
    let mut rows = [[0u32; ONE_HOT_ROW]; PASS_LAGS];
    let mut cols = [[0u32; ONE_HOT_ROW]; PASS_LAGS];
    for (i, row) in counts.chunks_exact(row_len).enumerate().take(b) {
        for (t, lag) in row.chunks_exact(ONE_HOT_ROW).enumerate().take(width) {
            rows[t][i] = lag[..b].iter().sum();
            for (c, &v) in cols[t].iter_mut().zip(lag) {
                *c += v;
            }
        }
    }
    // Four lags at a time, their sums in registers; a register's lags past `width` (counted
    // by the kernel, zero or beyond the range) are summed and dropped.
    for (g, sums) in joint
        .chunks_exact_mut(4)
        .enumerate()
        .take(width.div_ceil(4))
    {
        let mut acc = [0.0f64; 4];
        for row in counts.chunks_exact(row_len).take(b) {
            let Some(q) = row.get(64 * g..64 * g + 64) else {
                continue;
            };
            for j in 0..b.min(ONE_HOT_ROW) {
                for (u, a) in acc.iter_mut().enumerate() {
                    *a += xl(q[u * ONE_HOT_ROW + j]);
                }
            }
        }
        sums.copy_from_slice(&acc);
    }
    (0..width)
        .map(|t| {
            let sum_rows: f64 = rows[t][..b].iter().map(|&c| xl(c)).sum();
            let sum_cols: f64 = cols[t][..b].iter().map(|&c| xl(c)).sum();
            let mf = (pairs0 - t) as f64;
            (mf.ln() + (joint[t] - sum_rows - sum_cols) / mf).max(0.0)
        })
        .collect()
}

/// The mutual information of a joint histogram `h` (b×b, row-major) of `m` pairs;
/// `rows`, `cols` are scratch of length b.
fn reduce(h: &[u32], b: usize, m: usize, rows: &mut [u32], cols: &mut [u32]) -> f64 {
    rows.fill(0);
    cols.fill(0);
    let table = xlnx_table();
    let xl = |c: u32| match table.get(c as usize) {
        Some(&v) => v,
        None => xlnx(c),
    };
    let mut sum_joint = 0.0;
    for (i, row) in rows.iter_mut().enumerate() {
        for (j, col) in cols.iter_mut().enumerate() {
            let c = h[i * b + j];
            if c > 0 {
                *row += c;
                *col += c;
                sum_joint += xl(c);
            }
        }
    }
    let sum_rows: f64 = rows.iter().map(|&c| xl(c)).sum();
    let sum_cols: f64 = cols.iter().map(|&c| xl(c)).sum();
    // I = Σ p_ij ln(p_ij / (p_i p_j)) = ln M + (Σ c ln c − Σ a ln a − Σ b ln b) / M.
    let mf = m as f64;
    (mf.ln() + (sum_joint - sum_rows - sum_cols) / mf).max(0.0)
}

/// c ln c, 0 at c = 0.
fn xlnx(c: u32) -> f64 {
    if c == 0 {
        0.0
    } else {
        let c = c as f64;
        c * c.ln()
    }
}

/// [`xlnx`] for c < [`XLNX_TABLE`], computed once per process by the same expression (so
/// a lookup returns the same bits as the call).
fn xlnx_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| (0..XLNX_TABLE as u32).map(xlnx).collect())
}

/// Auto mutual information of `series` at lags 0..=`max_lag`, nats (eq. 4).
///
/// Errors on an invalid config, non-finite samples, a constant series (per-window edges),
/// or `max_lag >= series.len()`.
pub fn ami(series: &[f64], max_lag: usize, cfg: &AmiConfig) -> Result<Vec<f64>> {
    Binned::new(series, cfg)?.at_lags(0..=max_lag)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatched_row_kernel_equals_the_portable_one() {
        let idx: Vec<u16> = (0..2_000u32).map(|i| ((i * 7919) % 13) as u16).collect();
        let table: Vec<u64> = (0..2_100)
            .map(|j| idx.get(j).map_or(0, |&i| 1u64 << (4 * i)))
            .collect();
        // Runs longer than a nibble and than a u8 can count.
        let samples: Vec<u32> = (0..1_900).filter(|n| n % 3 != 1).collect();
        for regs in 1..=8 {
            let (mut got, mut want) = (vec![0u32; 64 * regs], vec![0u32; 64 * regs]);
            count_rows(&table, &samples, 16, regs, &mut got);
            match regs {
                1 => count_rows_portable::<1>(&table, &samples, 16, &mut want),
                2 => count_rows_portable::<2>(&table, &samples, 16, &mut want),
                3 => count_rows_portable::<3>(&table, &samples, 16, &mut want),
                4 => count_rows_portable::<4>(&table, &samples, 16, &mut want),
                5 => count_rows_portable::<5>(&table, &samples, 16, &mut want),
                6 => count_rows_portable::<6>(&table, &samples, 16, &mut want),
                7 => count_rows_portable::<7>(&table, &samples, 16, &mut want),
                _ => count_rows_portable::<8>(&table, &samples, 16, &mut want),
            }
            assert_eq!(got, want, "{regs} registers");
            // Lag 16 + t, bin j: the plain count over the samples.
            for t in 0..4 * regs {
                for j in 0..16u16 {
                    let plain = samples
                        .iter()
                        .filter(|&&n| idx.get(n as usize + 16 + t) == Some(&j))
                        .count() as u32;
                    assert_eq!(got[t * 16 + j as usize], plain, "lag {t} bin {j}");
                }
            }
        }
    }
}
