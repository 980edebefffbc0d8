//! The `evaluate --report` page: the conditions, Table 1 and the confusion matrices per
//! feature set and split, the detectability heat maps.

use std::collections::BTreeMap;

use motordiag_experiment::{
    feature_set_name, Cell, Detectability, EvaluateConfig, Evaluation, Row,
};

use crate::{Block, Confusion, HeatMap, MetricsRow, Section, Svg};

use super::{BuiltReport, Result};

/// A figure file stem from free text: `[A-Za-z0-9_-]` kept, `.` as `p`, anything else `-`.
fn stem(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            c if c.is_ascii_alphanumeric() || c == '_' || c == '-' => c,
            '.' => 'p',
            _ => '-',
        })
        .collect()
}

/// Orders two labels as numbers when both are, else as text.
fn number_order(a: &str, b: &str) -> std::cmp::Ordering {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.total_cmp(&y),
        _ => a.cmp(b),
    }
}

/// The detectability heat maps of one map, one per (noise, unbalance) level: rows μ (with
/// the class label, healthy at the bottom), columns r_f (healthy windows in a column of
/// their own), value the share of windows flagged \[%\].
fn heat_maps(d: &Detectability) -> Vec<((String, String), HeatMap)> {
    let mut levels: BTreeMap<(String, String), Vec<&Cell>> = BTreeMap::new();
    for c in &d.cells {
        levels
            .entry((c.noise_pct.clone(), c.unbalance_pct.clone()))
            .or_default()
            .push(c);
    }
    let healthy = |c: &Cell| c.fault_resistance_ohm.is_empty() || c.label == "healthy";
    levels
        .into_iter()
        .map(|((noise, unb), cells)| {
            let mut rf: Vec<String> = cells
                .iter()
                .filter(|c| !healthy(c))
                .map(|c| c.fault_resistance_ohm.clone())
                .collect();
            rf.sort_by(|a, b| number_order(a, b));
            rf.dedup();
            let has_healthy = cells.iter().any(|c| healthy(c));
            let mut rows: Vec<(String, String)> = cells
                .iter()
                .filter(|c| !healthy(c))
                .map(|c| (c.fault_fraction.clone(), c.label.clone()))
                .collect();
            rows.sort_by(|a, b| number_order(&a.0, &b.0).then(a.1.cmp(&b.1)));
            rows.dedup();
            let mut x_labels: Vec<String> = Vec::new();
            if has_healthy {
                x_labels.push("none".into());
            }
            x_labels.extend(rf.iter().cloned());
            let mut y_labels = Vec::new();
            let mut values = Vec::new();
            if has_healthy {
                y_labels.push("0 (healthy)".to_string());
                let mut row = vec![f64::NAN; x_labels.len()];
                let h: Vec<&&Cell> = cells.iter().filter(|c| healthy(c)).collect();
                let windows: usize = h.iter().map(|c| c.windows).sum();
                let flagged: f64 = h.iter().map(|c| c.flagged * c.windows as f64).sum();
                row[0] = 100.0 * flagged / windows.max(1) as f64;
                values.push(row);
            }
            for (mu, label) in &rows {
                y_labels.push(format!("{mu} ({label})"));
                let row = x_labels
                    .iter()
                    .map(|x| {
                        cells
                            .iter()
                            .find(|c| {
                                !healthy(c)
                                    && &c.fault_fraction == mu
                                    && &c.label == label
                                    && &c.fault_resistance_ohm == x
                            })
                            .map_or(f64::NAN, |c| 100.0 * c.flagged)
                    })
                    .collect();
                values.push(row);
            }
            let map = HeatMap {
                title: format!("Flagged windows: noise {noise} %, unbalance {unb} %"),
                x_labels,
                y_labels,
                values,
                x_title: "fault resistance r_f [Ω]".into(),
                y_title: "shorted fraction μ (class)".into(),
                value_title: "flagged windows [%]".into(),
                value_range: Some((0.0, 100.0)),
                decimals: 0,
            };
            ((noise, unb), map)
        })
        .collect()
}

/// Builds the `evaluate --report` page from an [`Evaluation`] and the arguments that made
/// it: the conditions in text (`conditions_section`), Table 1 and the confusion matrices
/// per feature set and split (`table_section`), and the detectability heat maps
/// (`detectability_section`).
///
/// # Errors
/// A figure that cannot be drawn (inconsistent matrices).
pub fn evaluation_report(ev: &Evaluation, args: &EvaluateConfig) -> Result<BuiltReport> {
    let mut figures: Vec<(String, Svg)> = Vec::new();
    let mut sections = vec![conditions_section(ev, args)];
    // Table 1 and the confusion matrices, per feature set and split, in run order.
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &ev.rows {
        let key = (r.features.clone(), r.split.clone());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (features, split) in &groups {
        sections.push(table_section(ev, args, features, split, &mut figures)?);
    }
    for d in &ev.detectability {
        sections.push(detectability_section(d, &mut figures)?);
    }
    let page = crate::Report {
        title: format!("motordiag evaluation: {}", args.manifest.display()),
        subtitle: Some(format!(
            "{} logs, {} windows; classes {}",
            ev.logs,
            ev.windows,
            ev.classes.join(", ")
        )),
        verdict: None,
        sections,
    };
    Ok(BuiltReport {
        page,
        figures,
        not_drawn: Vec::new(),
    })
}

/// The section of the conditions every number was measured on: the data, the classes, the
/// manifest's condition columns, splits, classifiers, feature sets, the false-alarm rate,
/// the seed, and the evaluation's notes.
fn conditions_section(ev: &Evaluation, args: &EvaluateConfig) -> Section {
    let per_class: Vec<String> = ev
        .classes
        .iter()
        .zip(&ev.windows_per_class)
        .map(|(c, n)| format!("{c}: {n}"))
        .collect();
    let mut conditions = vec![
        (
            "data".to_string(),
            format!(
                "{} logs, {} windows of {} s (no overlap), from {}",
                ev.logs,
                ev.windows,
                args.window_s,
                args.manifest.display()
            ),
        ),
        ("classes (windows)".to_string(), per_class.join(", ")),
    ];
    let described = [
        ("supply_hz", "supply frequency [Hz]"),
        ("load", "load"),
        ("fault_fraction", "shorted fraction μ"),
        ("fault_resistance_ohm", "fault resistance r_f [Ω]"),
        ("noise_pct", "sensor noise [% of the healthy peak current]"),
        ("unbalance_pct", "supply voltage unbalance [%]"),
    ];
    for (column, values) in &ev.conditions {
        let name = described
            .iter()
            .find(|(c, _)| c == column)
            .map_or(column.as_str(), |(_, d)| d);
        let values: Vec<&str> = values
            .iter()
            .map(|v| if v.is_empty() { "-" } else { v.as_str() })
            .collect();
        conditions.push((name.to_string(), values.join(", ")));
    }
    conditions.extend([
        (
            "splits".to_string(),
            format!(
                "{} (cv: grouped {}-fold over logs; windows of one log never straddle train \
                 and test)",
                names(args.splits.iter().map(|s| s.name())),
                args.cv
            ),
        ),
        (
            "classifiers".to_string(),
            names(args.classifiers.iter().map(|c| c.name())),
        ),
        (
            "feature sets".to_string(),
            names(args.features.iter().map(|&f| feature_set_name(f))),
        ),
        (
            "false-alarm rate".to_string(),
            format!(
                "{:.1} % (detection rates and the detectability map)",
                100.0 * args.false_alarm
            ),
        ),
        ("seed".to_string(), args.seed.to_string()),
    ]);
    let mut blocks = vec![
        Block::Paragraph(
            "An accuracy means nothing without its conditions: these are the data, noise \
             levels and splits every number below was measured on."
                .into(),
        ),
        Block::Facts(conditions),
    ];
    for note in &ev.notes {
        blocks.push(Block::Paragraph(format!("Note: {note}")));
    }
    Section {
        heading: "Conditions".into(),
        blocks,
    }
}

/// The section of one feature set and split: Table 1 of its classifiers, their detection
/// rates, and their confusion matrices (added to `figures`).
fn table_section(
    ev: &Evaluation,
    args: &EvaluateConfig,
    features: &str,
    split: &str,
    figures: &mut Vec<(String, Svg)>,
) -> Result<Section> {
    let rows: Vec<&Row> = ev
        .rows
        .iter()
        .filter(|r| r.features == features && r.split == split)
        .collect();
    let metrics = rows
        .iter()
        .map(|r| {
            let m = &r.report.metrics;
            MetricsRow {
                classifier: r.report.classifier.to_string(),
                accuracy: m.accuracy,
                precision: m.precision,
                recall: m.recall,
                f1: m.f1,
                balanced_accuracy: m.balanced_accuracy,
            }
        })
        .collect();
    let detection: Vec<(String, String)> = rows
        .iter()
        .filter_map(|r| {
            r.report.detection.as_ref().map(|d| {
                (
                    format!("{}: detection rate", r.report.classifier),
                    format!(
                        "{:.1} % of faulty windows at {:.1} % false alarms",
                        100.0 * d.detection_rate,
                        100.0 * args.false_alarm
                    ),
                )
            })
        })
        .collect();
    let mut grid = Vec::new();
    for r in &rows {
        let name = r.report.classifier.to_string();
        let svg = crate::confusion_svg(&Confusion {
            title: format!("{name}, {features}, {split}"),
            class_names: r.report.confusion.class_names.clone(),
            counts: r.report.confusion.counts.clone(),
        })?;
        figures.push((
            stem(&format!(
                "confusion-{features}-{split}-{}",
                r.report.classifier.name()
            )),
            svg.clone(),
        ));
        grid.push((
            svg,
            format!(
                "{name} on {features} features, split {split}: {} test windows pooled over \
                 {} folds.",
                r.report.n_test, r.report.n_folds
            ),
        ));
    }
    let mut blocks = vec![Block::Metrics {
        caption: format!(
            "Table 1: {features} features, split {split} (macro averages over classes, \
             test windows pooled over folds)"
        ),
        rows: metrics,
    }];
    if !detection.is_empty() {
        blocks.push(Block::Facts(detection));
    }
    blocks.push(Block::FigureGrid(grid));
    Ok(Section {
        heading: format!("Table 1 and confusion matrices: {features} features, split {split}"),
        blocks,
    })
}

/// The section of one detectability map: its heat maps per (noise, unbalance) level (added
/// to `figures`).
fn detectability_section(d: &Detectability, figures: &mut Vec<(String, Svg)>) -> Result<Section> {
    let mut blocks = vec![Block::Paragraph(format!(
        "Share of windows flagged as faulty by {} on {} features (split {}), with the \
         threshold set for {:.1} % false alarms on the healthy, balanced-supply windows of \
         each noise level. The 'none' column is the healthy windows (the false-alarm rate \
         actually reached); grey cells were not in the data.",
        d.classifier,
        d.features,
        d.split,
        100.0 * d.false_alarm
    ))];
    let mut grid = Vec::new();
    for ((noise, unb), map) in heat_maps(d) {
        let svg = crate::heat_map_svg(&map)?;
        figures.push((
            stem(&format!(
                "detectability-{}-{}-noise{noise}-unbalance{unb}",
                d.features, d.split
            )),
            svg.clone(),
        ));
        grid.push((
            svg,
            format!(
                "{}, {} features, split {}: sensor noise {noise} % of the healthy peak, \
                 supply unbalance {unb} %.",
                d.classifier, d.features, d.split
            ),
        ));
    }
    blocks.push(Block::FigureGrid(grid));
    Ok(Section {
        heading: format!(
            "Detectability map: {}, {} features, split {}",
            d.classifier, d.features, d.split
        ),
        blocks,
    })
}

/// Names joined with commas.
fn names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names.collect::<Vec<_>>().join(", ")
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_are_plain_file_names() {
        assert_eq!(
            stem("confusion-ami+ripple-cv-svm"),
            "confusion-ami-ripple-cv-svm"
        );
        assert_eq!(stem("noise0.5 u/1"), "noise0p5-u-1");
    }

    #[test]
    fn numbers_sort_as_numbers() {
        let mut v = vec!["10", "0.2", "5", "1"];
        v.sort_by(|a, b| number_order(a, b));
        assert_eq!(v, ["0.2", "1", "5", "10"]);
    }
}
