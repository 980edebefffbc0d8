//! Table-1 metrics: accuracy, macro precision/recall/F1, balanced accuracy, confusion matrix,
//! and the detection rate at a fixed false-alarm rate.

use serde::{Deserialize, Serialize};

use crate::error::{ClassifyError, Result};

/// Counts of (true class, predicted class): `counts[t][p]`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ConfusionMatrix {
    /// Class names; rows and columns follow this order.
    pub class_names: Vec<String>,
    /// `counts[t][p]` = samples of true class `t` predicted as `p`.
    pub counts: Vec<Vec<u64>>,
}

impl ConfusionMatrix {
    /// Tallies `truth` against `predicted` (equal lengths, labels below `class_names.len()`).
    pub fn new(class_names: &[String], truth: &[usize], predicted: &[usize]) -> Result<Self> {
        if truth.len() != predicted.len() {
            return Err(ClassifyError::LengthMismatch {
                what: "predictions",
                expected: truth.len(),
                found: predicted.len(),
            });
        }
        let k = class_names.len();
        let mut counts = vec![vec![0u64; k]; k];
        for (row, (&t, &p)) in truth.iter().zip(predicted).enumerate() {
            if t >= k || p >= k {
                return Err(ClassifyError::LabelOutOfRange {
                    row,
                    label: t.max(p),
                    n_classes: k,
                });
            }
            counts[t][p] += 1;
        }
        Ok(Self {
            class_names: class_names.to_vec(),
            counts,
        })
    }

    /// Total number of samples.
    pub fn total(&self) -> u64 {
        self.counts.iter().flatten().sum()
    }
}

/// Precision, recall and F1 of one class (one-vs-rest), as fractions in [0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassMetrics {
    /// Class name.
    pub class: String,
    /// TP / (TP + FP); 0 when the class was never predicted.
    pub precision: f64,
    /// TP / (TP + FN); 0 when the class has no samples.
    pub recall: f64,
    /// Harmonic mean of precision and recall; 0 when both are 0.
    pub f1: f64,
    /// Number of true samples of the class.
    pub support: u64,
}

/// The scalar metrics of Table 1 plus balanced accuracy, all fractions in [0, 1].
///
/// Macro averages run over the classes that occur in the truth or the predictions
/// (scikit-learn's convention, with 0 for undefined precision or recall); `f1` is the mean
/// of per-class F1 values. Balanced accuracy is the mean recall over classes with support.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Fraction of samples classified correctly.
    pub accuracy: f64,
    /// Macro-averaged precision.
    pub precision: f64,
    /// Macro-averaged recall.
    pub recall: f64,
    /// Macro-averaged F1.
    pub f1: f64,
    /// Mean per-class recall over classes present in the truth.
    pub balanced_accuracy: f64,
    /// Per-class breakdown, in class order (all classes, including absent ones).
    pub per_class: Vec<ClassMetrics>,
}

impl Metrics {
    /// Computes all metrics from a confusion matrix.
    pub fn from_confusion(cm: &ConfusionMatrix) -> Self {
        let k = cm.class_names.len();
        let total = cm.total();
        let diag: u64 = (0..k).map(|i| cm.counts[i][i]).sum();
        let mut per_class = Vec::with_capacity(k);
        let (mut p_sum, mut r_sum, mut f_sum, mut n_avg) = (0.0, 0.0, 0.0, 0usize);
        let (mut bal_sum, mut n_bal) = (0.0, 0usize);
        for c in 0..k {
            let tp = cm.counts[c][c] as f64;
            let support: u64 = cm.counts[c].iter().sum();
            let predicted: u64 = (0..k).map(|t| cm.counts[t][c]).sum();
            let precision = if predicted > 0 {
                tp / predicted as f64
            } else {
                0.0
            };
            let recall = if support > 0 {
                tp / support as f64
            } else {
                0.0
            };
            let f1 = if precision + recall > 0.0 {
                2.0 * precision * recall / (precision + recall)
            } else {
                0.0
            };
            if support > 0 || predicted > 0 {
                p_sum += precision;
                r_sum += recall;
                f_sum += f1;
                n_avg += 1;
            }
            if support > 0 {
                bal_sum += recall;
                n_bal += 1;
            }
            per_class.push(ClassMetrics {
                class: cm.class_names[c].clone(),
                precision,
                recall,
                f1,
                support,
            });
        }
        let avg = |s: f64, n: usize| if n > 0 { s / n as f64 } else { 0.0 };
        Self {
            accuracy: avg(diag as f64, total as usize),
            precision: avg(p_sum, n_avg),
            recall: avg(r_sum, n_avg),
            f1: avg(f_sum, n_avg),
            balanced_accuracy: avg(bal_sum, n_bal),
            per_class,
        }
    }
}

/// Detection of "any fault" against healthy at a fixed false-alarm rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// False-alarm rate asked for, in [0, 1).
    pub target_false_alarm_rate: f64,
    /// Fault-score threshold: a sample is flagged when its score is strictly above it.
    pub threshold: f64,
    /// Fraction of healthy samples flagged (≤ the target).
    pub false_alarm_rate: f64,
    /// Fraction of faulty samples flagged.
    pub detection_rate: f64,
    /// Number of healthy samples the threshold was chosen on.
    pub n_healthy: usize,
    /// Number of faulty samples.
    pub n_faulty: usize,
}

/// Detection rate at a false-alarm rate: the threshold is set on the healthy scores.
///
/// `healthy` and `faulty` are fault scores (higher = more likely faulty). The threshold is the
/// `(m+1)`-th largest healthy score with `m = floor(rate * n_healthy)`, so at most `m`
/// healthy samples lie strictly above it; a faulty sample counts as detected when its score
/// is strictly above the threshold. Ties therefore count against detection.
pub fn detection_at_false_alarm(
    healthy: &[f64],
    faulty: &[f64],
    false_alarm_rate: f64,
) -> Result<Detection> {
    if !(0.0..1.0).contains(&false_alarm_rate) {
        return Err(ClassifyError::InvalidParameter {
            name: "false_alarm_rate",
            value: false_alarm_rate.to_string(),
            reason: "must be in [0, 1)",
        });
    }
    if healthy.is_empty() || faulty.is_empty() {
        return Err(ClassifyError::DetectionNeedsBoth {
            healthy: healthy.len(),
            faulty: faulty.len(),
        });
    }
    if let Some((column, &value)) = healthy
        .iter()
        .chain(faulty)
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(ClassifyError::NonFiniteInput { column, value });
    }
    let mut sorted = healthy.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let m = (false_alarm_rate * healthy.len() as f64).floor() as usize;
    let threshold = sorted[m.min(sorted.len() - 1)];
    let above = |s: &[f64]| s.iter().filter(|&&x| x > threshold).count() as f64 / s.len() as f64;
    Ok(Detection {
        target_false_alarm_rate: false_alarm_rate,
        threshold,
        false_alarm_rate: above(healthy),
        detection_rate: above(faulty),
        n_healthy: healthy.len(),
        n_faulty: faulty.len(),
    })
}
