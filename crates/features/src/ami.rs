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
        let cells = self.bins * self.bins;
        if cells <= GROUPED_MAX_CELLS {
            // Lag groups are independent: in parallel when the work is large.
            let groups: Vec<usize> = (first..=last).step_by(GROUP).collect();
            let run = |(buf, cube): &mut (Vec<u32>, Vec<u16>), start: usize| {
                let end = (start + GROUP - 1).min(last);
                self.mi_group(start, end, buf, cube)
            };
            let curves: Vec<Vec<f64>> =
                if work >= PARALLEL_MIN_WORK && rayon::current_num_threads() > 1 {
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
        if work >= PARALLEL_MIN_WORK && rayon::current_num_threads() > 1 {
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
    fn mi_group(
        &self,
        first: usize,
        last: usize,
        buf: &mut Vec<u32>,
        cube: &mut Vec<u16>,
    ) -> Vec<f64> {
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
        if g == GROUP && b <= 16 && len <= u16::MAX as usize {
            count_group3(x, ys, b, &mut buf[..GROUP * 272], cube);
        } else if g == GROUP && cells <= 256 {
            count_group::<256, 272>(x, ys, b, &mut buf[..GROUP * 272]);
        } else if g == GROUP && cells <= 1024 {
            count_group::<1024, 1040>(x, ys, b, &mut buf[..GROUP * 1040]);
        } else {
            for (n, &xi) in x.iter().enumerate() {
                let r = xi as usize * b;
                for (k, &yi) in ys[n..n + g].iter().enumerate() {
                    buf[k * cells + r + yi as usize] += 1;
                }
            }
        }
        let stride = if g == GROUP && cells <= 256 {
            272
        } else if g == GROUP && cells <= 1024 {
            1040
        } else {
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

/// Stride of one pair-of-lags cube in [`count_group3`]: 16³ counters plus 64 bytes (no
/// 4K aliasing between cubes).
const CUBE_STRIDE: usize = 4096 + 32;

/// [`count_group`] for b ≤ 16 and series shorter than 65 536 samples, with half the
/// increments: lags 2p and 2p + 1 of the group share one cube of counts of
/// (x\[n\], ys\[n + 2p\], ys\[n + 2p + 1\]), b³ ≤ 4096 cells of u16 (a count never exceeds
/// the series length), and the two joint histograms are its marginals, exact integers.
fn count_group3(x: &[u16], ys: &[u16], b: usize, hist: &mut [u32], cube: &mut Vec<u16>) {
    cube.clear();
    cube.resize(GROUP / 2 * CUBE_STRIDE, 0);
    {
        let mut blocks = cube.chunks_exact_mut(CUBE_STRIDE);
        let mut next = || {
            blocks
                .next()
                .and_then(|c| <&mut [u16; CUBE_STRIDE]>::try_from(c).ok())
        };
        let (Some(c0), Some(c1), Some(c2), Some(c3)) = (next(), next(), next(), next()) else {
            return;
        };
        let bb = b * b;
        // A smooth series puts consecutive samples into the same cell, where each increment
        // waits for the previous one's store: the two halves of the series are interleaved,
        // so that dependent increments are two samples apart.
        let half = x.len() / 2;
        let (xa, xb) = x.split_at(half);
        // Windows of ys from sample 0 and from sample `half` (they run past `half`).
        let (ya, yb) = (ys, &ys[half..]);
        let cell =
            |r: usize, y: &[u16], i: usize| (r + y[i] as usize * b + y[i + 1] as usize) & 4095;
        for (((&xi, y), &xj), z) in xa
            .iter()
            .zip(ya.windows(GROUP))
            .zip(xb)
            .zip(yb.windows(GROUP))
        {
            let (r, q) = (xi as usize * bb, xj as usize * bb);
            c0[cell(r, y, 0)] += 1;
            c1[cell(r, y, 2)] += 1;
            c2[cell(r, y, 4)] += 1;
            c3[cell(r, y, 6)] += 1;
            c0[cell(q, z, 0)] += 1;
            c1[cell(q, z, 2)] += 1;
            c2[cell(q, z, 4)] += 1;
            c3[cell(q, z, 6)] += 1;
        }
        // An odd length leaves the last sample of the second half.
        for n in 2 * half..x.len() {
            let r = x[n] as usize * bb;
            let y = &ys[n..n + GROUP];
            c0[cell(r, y, 0)] += 1;
            c1[cell(r, y, 2)] += 1;
            c2[cell(r, y, 4)] += 1;
            c3[cell(r, y, 6)] += 1;
        }
    }
    // Marginals: h_{2p}[i·b + j] = Σ_k C[(i·b + j)·b + k], h_{2p+1}[i·b + k] = Σ_j C[…].
    for p in 0..GROUP / 2 {
        let c = &cube[p * CUBE_STRIDE..p * CUBE_STRIDE + b * b * b];
        let (lo, hi) = hist[2 * p * 272..(2 * p + 2) * 272].split_at_mut(272);
        for i in 0..b {
            for j in 0..b {
                let row = &c[(i * b + j) * b..(i * b + j + 1) * b];
                lo[i * b + j] = row.iter().map(|&v| v as u32).sum();
                for (h, &v) in hi[i * b..(i + 1) * b].iter_mut().zip(row) {
                    *h += v as u32;
                }
            }
        }
    }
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
