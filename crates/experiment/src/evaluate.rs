//! Table 1 of a run (every classifier, every metric), confusion matrices, on grouped
//! cross-validation and on the splits that matter in practice, plus the detectability map.

use std::collections::BTreeMap;
use std::path::PathBuf;

use motordiag_classify::{
    detection_at_false_alarm, evaluate_folds, group_k_fold, leave_one_key_out, ClassifierKind,
    Dataset, EvaluationOptions, Fold, Report, SamplePrediction,
};
use motordiag_features::FeatureSet;
use serde::Serialize;

use crate::error::Result;
use crate::manifest::{Entry, Manifest};
use crate::pipeline::{
    self, classifier_config, feature_set_name, feature_spec, LogFeatures, RowOrigin,
};
use crate::{ExperimentError, Progress};

/// A way to split the logs into training and test folds. Windows of one log never straddle
/// train and test in any of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Grouped, class-stratified K-fold over logs.
    Cv,
    /// Leave one supply frequency out (manifest column `supply_hz`).
    Supply,
    /// Leave one fault resistance out (column `fault_resistance_ohm`; healthy logs are dealt
    /// to the folds in turn).
    Rf,
    /// Leave one noise level out (column `noise_pct`).
    Noise,
    /// Train on the first manifest, test on the second.
    Test,
}

impl Split {
    /// Every split, in command-line order.
    pub const ALL: [Split; 5] = [Self::Cv, Self::Supply, Self::Rf, Self::Noise, Self::Test];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cv => "cv",
            Self::Supply => "supply",
            Self::Rf => "rf",
            Self::Noise => "noise",
            Self::Test => "test",
        }
    }
}

impl std::fmt::Display for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateConfig {
    /// The dataset's manifest.csv.
    pub manifest: PathBuf,
    /// A second manifest to test on (train on the first; the split is then [`Split::Test`]).
    pub test: Option<PathBuf>,
    /// Folds of the grouped cross-validation.
    pub cv: usize,
    /// Splits to run.
    pub splits: Vec<Split>,
    /// Classifiers to compare.
    pub classifiers: Vec<ClassifierKind>,
    /// Feature sets to compare.
    pub features: Vec<FeatureSet>,
    /// Window length and hop (s).
    pub window_s: f64,
    /// Supply frequencies searched, (LO, HI) in Hz.
    pub supply_range_hz: (f64, f64),
    /// False-alarm rate for the detection rate and the detectability map.
    pub false_alarm: f64,
    /// Seed of the fold assignment and the inner cross-validation.
    pub seed: u64,
}

/// One classifier on one split with one feature set.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Feature set name.
    pub features: String,
    /// Split name.
    pub split: String,
    /// Table-1 row and confusion matrix.
    pub report: Report,
    /// The same predictions judged per log, as `diagnose` judges a log (when the classes
    /// include `healthy`).
    pub per_log: Option<PerLog>,
}

/// Per-log metrics: each tested log's windows (in time order) give one verdict by
/// [`motordiag_diagnose::AggregateRule`]: fault (the most frequent fault class from the
/// onset on) when a sustained run or a majority of its windows say fault, healthy otherwise.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerLog {
    /// Logs tested.
    pub logs: usize,
    /// Logs whose class is right.
    pub accuracy: f64,
    /// Mean over the true classes of the share of their logs with the right class.
    pub balanced_accuracy: f64,
    /// Faulty logs flagged as faulty (any fault class).
    pub detection: f64,
    /// Healthy logs flagged as faulty.
    pub false_alarms: f64,
}

/// The per-log verdicts of a split's predictions (`healthy`: the healthy class index).
fn per_log(
    data: &Dataset,
    origins: &[RowOrigin],
    predictions: &[motordiag_classify::SamplePrediction],
    healthy: usize,
) -> PerLog {
    let rule = motordiag_diagnose::AggregateRule::default();
    let mut by_log: BTreeMap<usize, Vec<(usize, usize)>> = BTreeMap::new();
    for p in predictions {
        let o = origins[p.index];
        by_log
            .entry(o.entry)
            .or_default()
            .push((o.window, p.prediction.class));
    }
    let k = data.class_names().len();
    let (mut right, mut per_class, mut per_class_right) =
        (0usize, vec![0usize; k], vec![0usize; k]);
    let (mut faulty, mut flagged, mut healthy_logs, mut alarms) = (0usize, 0usize, 0usize, 0usize);
    for (&entry, windows) in &mut by_log {
        windows.sort_unstable();
        let truth = origins
            .iter()
            .position(|o| o.entry == entry)
            .map(|i| data.labels()[i])
            .unwrap_or(healthy);
        let faults: Vec<bool> = windows.iter().map(|&(_, c)| c != healthy).collect();
        let predicted = match rule.onset(&faults) {
            None => healthy,
            Some(first) => {
                let mut votes = vec![0usize; k];
                for &(_, c) in &windows[first..] {
                    if c != healthy {
                        votes[c] += 1;
                    }
                }
                (0..k)
                    .max_by_key(|&c| (votes[c], std::cmp::Reverse(c)))
                    .unwrap_or(healthy)
            }
        };
        right += usize::from(predicted == truth);
        per_class[truth] += 1;
        per_class_right[truth] += usize::from(predicted == truth);
        if truth == healthy {
            healthy_logs += 1;
            alarms += usize::from(predicted != healthy);
        } else {
            faulty += 1;
            flagged += usize::from(predicted != healthy);
        }
    }
    let n = by_log.len();
    let present: Vec<usize> = (0..k).filter(|&c| per_class[c] > 0).collect();
    let share = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    PerLog {
        logs: n,
        accuracy: share(right, n),
        balanced_accuracy: present
            .iter()
            .map(|&c| share(per_class_right[c], per_class[c]))
            .sum::<f64>()
            / present.len().max(1) as f64,
        detection: share(flagged, faulty),
        false_alarms: share(alarms, healthy_logs),
    }
}

/// One cell of the detectability map.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    /// Class label of the cell.
    pub label: String,
    /// Fault fraction μ (manifest value, empty for healthy).
    pub fault_fraction: String,
    /// Fault resistance (Ω) (manifest value, empty for healthy).
    pub fault_resistance_ohm: String,
    /// Noise level (% of peak).
    pub noise_pct: String,
    /// Supply unbalance (%).
    pub unbalance_pct: String,
    /// Windows in the cell.
    pub windows: usize,
    /// Fraction of windows flagged as faulty at the threshold (the false-alarm rate for
    /// healthy cells).
    pub flagged: f64,
    /// Fraction of windows whose class is right.
    pub class_right: f64,
    /// Mean and standard deviation of the relative 2f ripple of the Park modulus.
    pub ripple_2f_rel: (f64, f64),
}

/// The detectability map of one classifier on one split.
#[derive(Debug, Clone, Serialize)]
pub struct Detectability {
    /// Feature set.
    pub features: String,
    /// Split.
    pub split: String,
    /// Classifier.
    pub classifier: ClassifierKind,
    /// False-alarm rate the thresholds were set at (on healthy, balanced-supply windows of
    /// each noise level).
    pub false_alarm: f64,
    /// Cells.
    pub cells: Vec<Cell>,
}

/// Everything `evaluate` found.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// Classes, in order.
    pub classes: Vec<String>,
    /// Logs and windows used.
    pub logs: usize,
    /// Windows used.
    pub windows: usize,
    /// Windows per class.
    pub windows_per_class: Vec<usize>,
    /// Distinct values of the condition columns.
    pub conditions: BTreeMap<String, Vec<String>>,
    /// Skipped splits and why.
    pub notes: Vec<String>,
    /// Table 1 rows.
    pub rows: Vec<Row>,
    /// Detectability maps (first classifier of each feature set and split).
    pub detectability: Vec<Detectability>,
}

fn key_column(manifest: &Manifest, origins: &[RowOrigin], column: &str) -> Vec<String> {
    origins
        .iter()
        .map(|o| {
            manifest.entries[o.entry]
                .get(column)
                .unwrap_or("")
                .to_string()
        })
        .collect()
}

/// Folds of a named split, or `Ok(None)` with a note when it does not apply.
fn folds_for(
    split: Split,
    args: &EvaluateConfig,
    manifest: &Manifest,
    data: &Dataset,
    origins: &[RowOrigin],
    n_train: usize,
) -> Result<std::result::Result<Vec<Fold>, String>> {
    let leave_out =
        |column: &str, fill_empty: bool| -> Result<std::result::Result<Vec<Fold>, String>> {
            let mut keys = key_column(manifest, origins, column);
            let distinct: std::collections::BTreeSet<&String> =
                keys.iter().filter(|k| !k.is_empty()).collect();
            if distinct.len() < 2 {
                return Ok(Err(format!(
                    "split {split}: column {column} has {} distinct value(s); skipped",
                    distinct.len()
                )));
            }
            if keys.iter().any(String::is_empty) {
                if !fill_empty {
                    return Ok(Err(format!(
                        "split {split}: some logs have no {column}; skipped"
                    )));
                }
                // Logs without a value (healthy logs have no fault resistance) are dealt to the
                // folds in turn, one whole log at a time.
                let values: Vec<String> = distinct.into_iter().cloned().collect();
                let mut group_fold: BTreeMap<String, String> = BTreeMap::new();
                for (i, k) in keys.iter_mut().enumerate() {
                    if k.is_empty() {
                        let g = &data.groups()[i];
                        let next = group_fold.len();
                        let v = group_fold
                            .entry(g.clone())
                            .or_insert_with(|| values[next % values.len()].clone());
                        *k = v.clone();
                    }
                }
            }
            Ok(Ok(leave_one_key_out(&keys)?))
        };
    match split {
        Split::Cv => Ok(Ok(group_k_fold(
            data.labels(),
            data.groups(),
            args.cv,
            args.seed,
        )?)),
        Split::Supply => leave_out("supply_hz", false),
        Split::Rf => leave_out("fault_resistance_ohm", true),
        Split::Noise => leave_out("noise_pct", false),
        Split::Test => {
            let (train, test): (Vec<usize>, Vec<usize>) =
                (0..origins.len()).partition(|&i| origins[i].entry < n_train);
            if train.is_empty() || test.is_empty() {
                return Err(ExperimentError::EmptySplit);
            }
            Ok(Ok(vec![Fold {
                name: "test".into(),
                train,
                test,
            }]))
        }
    }
}

/// One manifest of the training logs followed by the test logs (paths resolved, groups
/// prefixed so that the two sides never share one), and the number of training entries.
fn merged(train: &Manifest, test: &Manifest) -> (Manifest, usize) {
    let mut columns = train.columns.clone();
    for c in &test.columns {
        if !columns.contains(c) {
            columns.push(c.clone());
        }
    }
    let side = |m: &Manifest, tag: &str| -> Vec<Entry> {
        m.entries
            .iter()
            .map(|e| Entry {
                path: m.resolve(e).display().to_string(),
                group: format!("{tag}:{}", e.group),
                ..e.clone()
            })
            .collect()
    };
    let mut entries = side(train, "train");
    let n = entries.len();
    entries.extend(side(test, "test"));
    (
        Manifest {
            base: std::path::PathBuf::new(),
            columns,
            entries,
        },
        n,
    )
}

/// Mean and (population) standard deviation: the spread of the ripple over a cell's windows,
/// not the uncertainty of its mean.
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// The detectability map from pooled test predictions.
fn detectability(
    manifest: &Manifest,
    logs: &[LogFeatures],
    origins: &[RowOrigin],
    data: &Dataset,
    predictions: &[SamplePrediction],
    false_alarm: f64,
) -> Result<Vec<Cell>> {
    let healthy = data
        .class_names()
        .iter()
        .position(|c| c == "healthy")
        .ok_or(ExperimentError::NoHealthyClass)?;
    let col = |row: usize, c: &str| -> String {
        manifest.entries[origins[row].entry]
            .get(c)
            .unwrap_or("")
            .to_string()
    };
    let unbalanced = |row: usize| col(row, "unbalance_pct").parse::<f64>().unwrap_or(0.0) != 0.0;
    // Thresholds per noise level, from healthy windows at balanced supply.
    let mut thresholds: BTreeMap<String, f64> = BTreeMap::new();
    let mut by_noise: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for p in predictions {
        if data.labels()[p.index] == healthy && !unbalanced(p.index) {
            by_noise
                .entry(col(p.index, "noise_pct"))
                .or_default()
                .push(p.prediction.fault_score(healthy));
        }
    }
    for (noise, scores) in &by_noise {
        // The faulty side is irrelevant for the threshold; pass a dummy score.
        let d = detection_at_false_alarm(scores, &[1.0], false_alarm)?;
        thresholds.insert(noise.clone(), d.threshold);
    }
    type Key = (String, String, String, String, String);
    let mut cells: BTreeMap<Key, (usize, usize, usize, Vec<f64>)> = BTreeMap::new();
    for p in predictions {
        let i = p.index;
        let noise = col(i, "noise_pct");
        let Some(&t) = thresholds.get(&noise) else {
            continue;
        };
        let key = (
            col(i, "noise_pct"),
            col(i, "unbalance_pct"),
            manifest.entries[origins[i].entry].label.clone(),
            col(i, "fault_fraction"),
            col(i, "fault_resistance_ohm"),
        );
        let w = &logs[origins[i].entry][origins[i].window];
        let e = cells.entry(key).or_insert((0, 0, 0, Vec::new()));
        e.0 += 1;
        e.1 += usize::from(p.prediction.fault_score(healthy) > t);
        e.2 += usize::from(p.prediction.class == data.labels()[i]);
        e.3.push(w.ripple_2f_rel());
    }
    Ok(cells
        .into_iter()
        .map(
            |((noise, unb, label, mu, rf), (n, flagged, right, ripples))| Cell {
                label,
                fault_fraction: mu,
                fault_resistance_ohm: rf,
                noise_pct: noise,
                unbalance_pct: unb,
                windows: n,
                flagged: flagged as f64 / n as f64,
                class_right: right as f64 / n as f64,
                ripple_2f_rel: mean_sd(&ripples),
            },
        )
        .collect())
}

/// Runs the evaluation; `progress` hears of each log's features.
///
/// # Errors
/// An unreadable manifest or log, no classifier or feature set, a split that yields no
/// windows, a classifier that fails.
pub fn evaluate(args: &EvaluateConfig, progress: &dyn Progress) -> Result<Evaluation> {
    let (manifest, n_train) = match &args.test {
        None => {
            let m = Manifest::read(&args.manifest)?;
            let n = m.entries.len();
            (m, n)
        }
        Some(test) => merged(&Manifest::read(&args.manifest)?, &Manifest::read(test)?),
    };
    let splits: Vec<Split> = if args.test.is_some() {
        vec![Split::Test]
    } else {
        args.splits.clone()
    };
    let base_spec =
        feature_spec(FeatureSet::Ami, args.window_s)?.with_supply_range(args.supply_range_hz);
    let (sets, kinds) = (&args.features, &args.classifiers);
    let logs = if sets.iter().any(FeatureSet::uses_voltages) {
        // One pass computes every set's features: the AMI too when another set needs it.
        let with = if sets.iter().any(FeatureSet::uses_ami) {
            FeatureSet::All
        } else {
            FeatureSet::Voltage
        };
        pipeline::manifest_windows_voltages(&manifest, &base_spec.config, with, progress)?.0
    } else {
        pipeline::manifest_windows(&manifest, &base_spec.config, progress)?
    };
    if kinds.is_empty() || sets.is_empty() {
        return Err(ExperimentError::NothingToEvaluate);
    }
    let mut conditions: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for c in &manifest.columns {
        let mut v: Vec<String> = manifest
            .entries
            .iter()
            .filter_map(|e| e.get(c).map(str::to_string))
            .collect();
        v.sort();
        v.dedup();
        if c != "seed" && c != "unbalance_angle_deg" {
            conditions.insert(c.clone(), v);
        }
    }
    let mut out = Evaluation {
        classes: manifest.class_names(),
        logs: manifest.entries.len(),
        windows: 0,
        windows_per_class: Vec::new(),
        conditions,
        notes: Vec::new(),
        rows: Vec::new(),
        detectability: Vec::new(),
    };
    let options = EvaluationOptions {
        healthy_class: out.classes.iter().position(|c| c == "healthy"),
        false_alarm_rate: args.false_alarm,
    };
    for &set in sets {
        let (data, origins) = pipeline::build_dataset(&manifest, &logs, set)?;
        out.windows = data.len();
        out.windows_per_class = data.class_counts();
        for &split in &splits {
            let folds = match folds_for(split, args, &manifest, &data, &origins, n_train)? {
                Ok(f) => f,
                Err(note) => {
                    if !out.notes.contains(&note) {
                        out.notes.push(note);
                    }
                    continue;
                }
            };
            for (ci, &kind) in kinds.iter().enumerate() {
                let cfg = classifier_config(kind, args.seed).check()?;
                let cv = evaluate_folds(&cfg, &data, &folds, &options).map_err(|source| {
                    ExperimentError::Evaluate {
                        classifier: kind,
                        split,
                        features: feature_set_name(set),
                        source,
                    }
                })?;
                if ci == 0 && options.healthy_class.is_some() {
                    out.detectability.push(Detectability {
                        features: feature_set_name(set).into(),
                        split: split.name().into(),
                        classifier: kind,
                        false_alarm: args.false_alarm,
                        cells: detectability(
                            &manifest,
                            &logs,
                            &origins,
                            &data,
                            &cv.predictions,
                            args.false_alarm,
                        )?,
                    });
                }
                let per_log = options
                    .healthy_class
                    .map(|h| per_log(&data, &origins, &cv.predictions, h));
                out.rows.push(Row {
                    features: feature_set_name(set).into(),
                    split: split.name().into(),
                    report: cv.report,
                    per_log,
                });
            }
        }
    }
    Ok(out)
}

/// Whether a detection rate at the false-alarm rate exists: the threshold on the fault
/// scores `1 − P(healthy)` lies below their top, 1 (else no window can be above it and the
/// rate is not the classifier's but the ties').
pub fn detection_defined(d: &motordiag_classify::Detection) -> bool {
    d.threshold < 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_detection_rate_at_a_threshold_of_the_top_score_is_not_a_rate() {
        // A tree's pure leaves: 3 of 100 healthy windows score 1, so at 1 % false alarms the
        // threshold is 1 and nothing can lie above it (the demo's "Det@FA 0.00").
        let mut healthy = vec![0.0; 97];
        healthy.extend([1.0; 3]);
        let d = detection_at_false_alarm(&healthy, &[1.0, 1.0, 0.0], 0.01).expect("detection");
        assert_eq!(d.detection_rate, 0.0);
        assert!(!detection_defined(&d));
        let d = detection_at_false_alarm(&healthy, &[1.0, 1.0, 0.0], 0.05).expect("detection");
        assert!(detection_defined(&d) && d.detection_rate > 0.6, "{d:?}");
    }
}
