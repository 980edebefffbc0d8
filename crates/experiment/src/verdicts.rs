//! The verdicts of `diagnose` as text.

use motordiag_diagnose::{FileVerdict, Verdict};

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
