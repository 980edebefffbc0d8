//! Diagnoses an MCAP log of three-phase currents as an embedding service would: one
//! dependency (`motordiag-diagnose`), the built-in model, and a fault-probability threshold of
//! its own set through `DiagnoserConfig` (a window reads fault only when the fault classes
//! together are at least that probable).
//!
//! ```sh
//! cargo run --manifest-path examples/embed/Cargo.toml -- motor.mcap [THRESHOLD]
//! ```
//!
//! Prints the verdict over the file and one line per window; exits 0 when the log reads
//! healthy, 3 on a fault, 4 when it cannot tell, 1 with one `error:` line when the file is
//! refused (unreadable, a rate that changes, currents too large...), 2 on bad usage.

use std::process::ExitCode;

use motordiag_diagnose::{diagnose_file_with, DiagnoserConfig, DiagnosisModel};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (path, threshold) = match args.as_slice() {
        [path] => (path, 0.9),
        [path, t] => match t.parse::<f64>() {
            Ok(t) => (path, t),
            Err(_) => return usage(&format!("THRESHOLD {t:?} is not a number")),
        },
        _ => return usage("give one MCAP file and, optionally, a threshold"),
    };
    let cfg = DiagnoserConfig {
        fault_probability: Some(threshold),
        ..DiagnoserConfig::default()
    };
    // The threshold is checked before the file is read: (0, 1).
    if let Err(e) = cfg.check() {
        return usage(&e.to_string());
    }
    let model = DiagnosisModel::builtin();
    let file = match diagnose_file_with(path, &model, cfg) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            return ExitCode::FAILURE;
        }
    };
    let v = &file.verdict;
    println!("{}: {}", file.path, v.sentence);
    for w in &v.per_window {
        let what = match w.verdict.class() {
            Some(class) => format!("{class} (probability {:.2})", w.verdict.probability()),
            None => "cannot tell".to_string(),
        };
        println!("  t={:>7.2} s  {what}", w.start_s);
    }
    println!(
        "fault threshold {threshold}: {} of {} windows fault",
        v.fault_windows, v.windows
    );
    match v.verdict.is_fault() {
        Some(false) => ExitCode::SUCCESS,
        Some(true) => ExitCode::from(3),
        None => ExitCode::from(4),
    }
}

fn usage(why: &str) -> ExitCode {
    eprintln!("error: {why}\nusage: embed FILE.mcap [THRESHOLD in (0, 1), default 0.9]");
    ExitCode::from(2)
}

/// An error and its causes, `: `-separated.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}
