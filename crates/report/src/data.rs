//! Plain input types of the figures and the page. No behaviour beyond small conveniences:
//! the renderers check the data once, when they draw it.

/// Three phase (line) currents sampled at the times `t_s`.
///
/// Invariant checked by the renderers: all four vectors have the same length, the values are
/// finite and `t_s` does not decrease.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Sample times \[s\].
    pub t_s: Vec<f64>,
    /// Phase a current \[A\].
    pub ia_amp: Vec<f64>,
    /// Phase b current \[A\].
    pub ib_amp: Vec<f64>,
    /// Phase c current \[A\].
    pub ic_amp: Vec<f64>,
}

impl Series {
    /// The samples with `start_s <= t < start_s + duration_s`, for a short excerpt (a few
    /// supply periods read better than a whole log).
    pub fn excerpt(&self, start_s: f64, duration_s: f64) -> Series {
        let end_s = start_s + duration_s;
        let keep: Vec<usize> = (0..self.t_s.len())
            .filter(|&i| self.t_s[i] >= start_s && self.t_s[i] < end_s)
            .collect();
        let pick = |v: &[f64]| keep.iter().filter_map(|&i| v.get(i).copied()).collect();
        Series {
            t_s: pick(&self.t_s),
            ia_amp: pick(&self.ia_amp),
            ib_amp: pick(&self.ib_amp),
            ic_amp: pick(&self.ic_amp),
        }
    }
}

/// One scalar signal over time, e.g. the Park modulus `|I|` \[A\].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    /// Sample times \[s\], non-decreasing.
    pub t_s: Vec<f64>,
    /// Values, one per time, in the unit the figure states (amperes for the modulus).
    pub values: Vec<f64>,
}

/// The Park's vector of a log: `(I_d[i], I_q[i])` per sample, eq. (1).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocusData {
    /// d-axis component `I_d` \[A\].
    pub id_amp: Vec<f64>,
    /// q-axis component `I_q` \[A\], same length as `id_amp`.
    pub iq_amp: Vec<f64>,
}

/// An auto mutual information curve, eq. (4).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AmiCurve {
    /// Lags τ \[samples\], increasing.
    pub lags: Vec<usize>,
    /// AMI at each lag \[nats\], same length as `lags`.
    pub ami_nats: Vec<f64>,
}

/// The fault region of eq. (10) drawn on the AMI figure.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FaultRegion {
    /// location = Fs / (2 f̂) \[lags\]: one period of the 2f ripple of the modulus.
    pub location_lags: f64,
    /// The window whose AMI values are the features, inclusive, \[lags\]: location ± 50 at
    /// 10 kHz (clamped or scaled by the features crate at other rates).
    pub window_lags: (usize, usize),
    /// The estimated supply frequency f̂ \[Hz\], written in the legend when given.
    pub supply_hz: Option<f64>,
}

/// A confusion matrix: `counts[true_class][predicted_class]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Confusion {
    /// Figure title, e.g. the classifier's name.
    pub title: String,
    /// Class names, in the order of the rows and of the columns.
    pub class_names: Vec<String>,
    /// Square matrix of counts, `class_names.len()` rows of `class_names.len()` values.
    pub counts: Vec<Vec<u64>>,
}

/// A heat map: `values[row][column]`, row `j` labelled `y_labels[j]`, column `i` labelled
/// `x_labels[i]`. Row 0 is drawn at the bottom (as on a y axis). NaN marks a cell without a
/// value (drawn grey, written "n/a").
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HeatMap {
    /// Figure title.
    pub title: String,
    /// Column labels (e.g. μ values).
    pub x_labels: Vec<String>,
    /// Row labels (e.g. r_f values).
    pub y_labels: Vec<String>,
    /// `y_labels.len()` rows of `x_labels.len()` values.
    pub values: Vec<Vec<f64>>,
    /// x-axis title with unit, e.g. "shorted fraction μ \[%\]".
    pub x_title: String,
    /// y-axis title with unit, e.g. "fault resistance r_f \[Ω\]".
    pub y_title: String,
    /// Title of the colour scale, e.g. "detection rate".
    pub value_title: String,
    /// Colour scale limits `(low, high)`; `None` takes the finite data's range.
    pub value_range: Option<(f64, f64)>,
    /// Number of decimals written in the cells.
    pub decimals: usize,
}

/// How the verdict is coloured.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum VerdictLevel {
    /// No fault found (green).
    Healthy,
    /// A fault found (red).
    Fault,
    /// Could not decide (amber): too short a log, frequency out of range...
    #[default]
    Unknown,
}

/// The verdict block at the top of the report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Verdict {
    /// One line, e.g. "Inter-turn fault, phase a".
    pub headline: String,
    /// Colour of the block.
    pub level: VerdictLevel,
    /// Label/value pairs shown under the headline (class, score, f̂ \[Hz\], model...).
    pub facts: Vec<(String, String)>,
    /// The machine-readable verdict (`diagnose --json`), shown verbatim in a `<pre>` with
    /// id `verdict-json`, so that a test can compare the two.
    pub json: Option<String>,
}

/// One row of the paper's Table 1. Metrics are fractions in \[0, 1\], shown as percentages;
/// NaN shows as "n/a" (e.g. precision of a class never predicted).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MetricsRow {
    /// Classifier name.
    pub classifier: String,
    /// Accuracy.
    pub accuracy: f64,
    /// Macro precision.
    pub precision: f64,
    /// Macro recall.
    pub recall: f64,
    /// Macro F1.
    pub f1: f64,
    /// Balanced accuracy (mean per-class recall).
    pub balanced_accuracy: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_keeps_the_half_open_interval() {
        let t: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        let s = Series {
            ia_amp: t.iter().map(|v| v * 10.0).collect(),
            ib_amp: t.iter().map(|v| -v).collect(),
            ic_amp: t.clone(),
            t_s: t,
        };
        let e = s.excerpt(0.25, 0.3);
        assert_eq!(e.t_s.len(), 3);
        assert!((e.t_s[0] - 0.3).abs() < 1e-12);
        assert!((e.ia_amp[2] - 5.0).abs() < 1e-12);
        assert!((e.ib_amp[1] + 0.4).abs() < 1e-12);
    }
}
