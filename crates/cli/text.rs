//! The terminal text of the library's results: `evaluate`'s tables, `diagnose`'s verdicts,
//! `dataset`'s summary (the libraries return data; the binary prints).

use std::fmt::Write as _;

use motordiag_diagnose::{FileVerdict, Verdict};
use motordiag_experiment::{Evaluation, Summary};

/// Renders the evaluation as text: conditions, Table 1 per feature set and split, confusion
/// matrices, detectability maps.
pub fn render_evaluation(ev: &Evaluation) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Data: {} logs, {} windows; classes {} (windows per class {:?})",
        ev.logs,
        ev.windows,
        ev.classes.join(", "),
        ev.windows_per_class
    );
    for (k, v) in &ev.conditions {
        let _ = writeln!(s, "  {k}: {}", v.join(", "));
    }
    for n in &ev.notes {
        let _ = writeln!(s, "note: {n}");
    }
    let mut last = (String::new(), String::new());
    let mut undefined_detection = false;
    for r in &ev.rows {
        if (r.features.clone(), r.split.clone()) != last {
            last = (r.features.clone(), r.split.clone());
            let _ = writeln!(
                s,
                "\nTable 1 — features {}, split {} (metrics in %, macro averages)",
                r.features, r.split
            );
            let _ = writeln!(
                s,
                "  {:<6} {:>7} {:>9} {:>7} {:>8} {:>8} {:>12} {:>22}",
                "method",
                "F1",
                "Precision",
                "Recall",
                "Accuracy",
                "BalAcc",
                "Det@FA",
                "per log: Acc/BalAcc"
            );
        }
        let m = &r.report.metrics;
        let det = r
            .report
            .detection
            .as_ref()
            .map(|d| match motordiag_experiment::detection_defined(d) {
                true => format!("{:.2}", d.detection_rate * 100.0),
                false => {
                    undefined_detection = true;
                    "n/a".into()
                }
            })
            .unwrap_or_else(|| "-".into());
        let per_log = r
            .per_log
            .as_ref()
            .map(|p| {
                format!(
                    "{:.2}/{:.2}",
                    p.accuracy * 100.0,
                    p.balanced_accuracy * 100.0
                )
            })
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "  {:<6} {:>7.2} {:>9.2} {:>7.2} {:>8.2} {:>8.2} {:>12} {:>22}",
            r.report.classifier.name(),
            m.f1 * 100.0,
            m.precision * 100.0,
            m.recall * 100.0,
            m.accuracy * 100.0,
            m.balanced_accuracy * 100.0,
            det,
            per_log
        );
    }
    if undefined_detection {
        let _ = writeln!(
            s,
            "  Det@FA n/a: more healthy windows than the false-alarm rate allows have the top fault \
             score, 1 (a tree's pure leaves), so no threshold flags any window at that rate"
        );
    }
    for r in &ev.rows {
        let cm = &r.report.confusion;
        let _ = writeln!(
            s,
            "\nConfusion matrix — {} on {} features, split {} (rows: true, columns: predicted)",
            r.report.classifier, r.features, r.split
        );
        let _ = write!(s, "  {:>10}", "");
        for c in &cm.class_names {
            let _ = write!(s, " {c:>8}");
        }
        s.push('\n');
        for (i, row) in cm.counts.iter().enumerate() {
            let _ = write!(s, "  {:>10}", cm.class_names[i]);
            for v in row {
                let _ = write!(s, " {v:>8}");
            }
            s.push('\n');
        }
    }
    for d in &ev.detectability {
        let _ = writeln!(
            s,
            "\nDetectability — {} on {} features, split {}: windows flagged at {:.1} % false alarms (threshold from healthy balanced windows of each noise level)",
            d.classifier,
            d.features,
            d.split,
            d.false_alarm * 100.0
        );
        let _ = writeln!(
            s,
            "  {:>6} {:>6} {:>8} {:>6} {:>7} {:>7} {:>9} {:>11} {:>18}",
            "noise%",
            "unbal%",
            "label",
            "mu",
            "rf_ohm",
            "windows",
            "flagged%",
            "class_ok%",
            "ripple_2f% (sd)"
        );
        for c in &d.cells {
            let _ = writeln!(
                s,
                "  {:>6} {:>6} {:>8} {:>6} {:>7} {:>7} {:>9.1} {:>11.1} {:>11.4} ({:.4})",
                c.noise_pct,
                c.unbalance_pct,
                c.label,
                if c.fault_fraction == "0" {
                    "-"
                } else {
                    &c.fault_fraction
                },
                if c.fault_resistance_ohm.is_empty() {
                    "-"
                } else {
                    &c.fault_resistance_ohm
                },
                c.windows,
                c.flagged * 100.0,
                c.class_right * 100.0,
                c.ripple_2f_rel.0 * 100.0,
                c.ripple_2f_rel.1 * 100.0
            );
        }
    }
    s
}

/// The verdicts as text: per file its verdict and sentence, then one line per window.
pub fn render_verdicts(verdicts: &[FileVerdict]) -> String {
    let mut s = String::new();
    for v in verdicts {
        let head = v.verdict.verdict.class().unwrap_or("cannot tell");
        s.push_str(&format!("{}: {}\n  {}\n", v.path, head, v.verdict.sentence));
        for w in &v.verdict.per_window {
            let what = match &w.verdict {
                Verdict::CannotTell { message, .. } => format!("{:<12} {message}", "cannot tell"),
                other => format!(
                    "{:<12} probability {:.2}",
                    other.class().unwrap_or_default(),
                    other.probability()
                ),
            };
            let f = w
                .supply_hz
                .map(|f| format!("{f:>6.2} Hz"))
                .unwrap_or_else(|| "     - Hz".into());
            s.push_str(&format!("    t={:>7.2} s  f={f}  {what}\n", w.start_s));
        }
    }
    s
}

/// The summary of a dataset run: logs in the folder, of them new, kept and redone.
pub fn dataset_summary(s: &Summary) -> String {
    format!(
        "{} logs ({} new, {} kept from an earlier run, {} redone: unreadable or of another condition)",
        s.written + s.kept,
        s.written - s.redone,
        s.kept,
        s.redone
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resumed_dataset_counts_its_logs_new_kept_and_redone() {
        let s = Summary {
            written: 2,
            kept: 2,
            redone: 2,
        };
        assert_eq!(
            dataset_summary(&s),
            "4 logs (0 new, 2 kept from an earlier run, 2 redone: unreadable or of another condition)"
        );
    }
}
