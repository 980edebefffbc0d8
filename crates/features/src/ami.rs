//! Auto mutual information of a series (eq. 4), histogram (plug-in) estimator, in nats.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, FeatureError, Result};

/// Largest supported bin count (indices are stored as `u16`).
pub const MAX_BINS: usize = 1024;

/// Joint-histogram cells above which lags are computed in parallel: below it the work per
/// lag is too small for rayon's hand-off to pay (measured: a 10 000-sample series, 101
/// lags, 16 bins takes about 0.5 ms sequentially).
const PARALLEL_MIN_WORK: usize = 4_000_000;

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
        let mut rows = vec![0u32; b];
        let mut cols = vec![0u32; b];
        let mut sum_joint = 0.0;
        for (i, row) in rows.iter_mut().enumerate() {
            for (j, col) in cols.iter_mut().enumerate() {
                let k = i * b + j;
                let c = h0[k] + h1[k] + h2[k] + h3[k];
                if c > 0 {
                    *row += c;
                    *col += c;
                    sum_joint += xlnx(c);
                }
            }
        }
        let sum_rows: f64 = rows.iter().map(|&c| xlnx(c)).sum();
        let sum_cols: f64 = cols.iter().map(|&c| xlnx(c)).sum();
        // I = Σ p_ij ln(p_ij / (p_i p_j)) = ln M + (Σ c ln c − Σ a ln a − Σ b ln b) / M.
        let mf = m as f64;
        (mf.ln() + (sum_joint - sum_rows - sum_cols) / mf).max(0.0)
    }
}

fn xlnx(c: u32) -> f64 {
    if c == 0 {
        0.0
    } else {
        let c = c as f64;
        c * c.ln()
    }
}

/// Auto mutual information of `series` at lags 0..=`max_lag`, nats (eq. 4).
///
/// Errors on an invalid config, non-finite samples, a constant series (per-window edges),
/// or `max_lag >= series.len()`.
pub fn ami(series: &[f64], max_lag: usize, cfg: &AmiConfig) -> Result<Vec<f64>> {
    Binned::new(series, cfg)?.at_lags(0..=max_lag)
}
