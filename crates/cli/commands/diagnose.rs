//! `motordiag diagnose`: per window and per file, a verdict a maintenance engineer can read.

use std::path::PathBuf;

use anyhow::Result;
use motordiag_features::WindowFeatures;
use motordiag_log::CurrentLog;
use serde::Serialize;

use crate::pipeline::{self, LoadedModel};

/// The built-in model, trained on twin data (see `models/README.md` for how to rebuild it).
pub const BUILTIN_MODEL: &str = include_str!("../../../models/builtin.json");

/// Arguments of `diagnose`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Examples:
  motordiag diagnose motor.mcap
  motordiag diagnose logs/*.mcap --model model.json --json

Without --model the built-in model is used (trained on the paper's 500 W twin, 20-50 Hz,
0.5 % noise; see models/README.md). A window gets no verdict (\"cannot tell\") when its
estimated supply frequency lies outside the model's training range, or when the currents are
too noisy or distorted for the fit (residual above 10 % of the fundamental).
The confidence is the classifier's score of the verdict class, averaged over the windows
that voted for it (for the SVM: soft one-vs-one votes; 1/number of classes means no
preference). The relative 2f ripple of the Park modulus is the severity the currents
identify; the class names the training fault that looks alike.")]
pub struct Args {
    /// MCAP logs of three-phase currents.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Model file from `motordiag train` (default: the built-in model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// Supply frequencies this far outside the training range are still accepted (Hz).
const FREQ_MARGIN_HZ: f64 = 2.0;
/// Largest fit residual relative to the fundamental amplitude for a verdict.
const MAX_RESIDUAL_REL: f64 = 0.10;

/// The verdict of one window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowVerdict {
    /// Window start (s from the first sample).
    pub start_s: f64,
    /// Estimated supply frequency (Hz).
    pub supply_hz: f64,
    /// Predicted class, or `None` when the window cannot tell.
    pub class: Option<String>,
    /// Score of the predicted class in [0, 1].
    pub confidence: f64,
    /// Relative 2f ripple of the Park modulus (amplitude / mean), a severity that the
    /// currents identify (μ and r_f are not separately identifiable).
    pub ripple_2f_rel: f64,
    /// Why there is no verdict, if there is none.
    pub reason: Option<String>,
}

/// The verdict of one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileVerdict {
    /// The file.
    pub path: String,
    /// `healthy`, a fault class, or `cannot tell`.
    pub verdict: String,
    /// Whether a fault was found.
    pub fault: Option<bool>,
    /// Mean score of the verdict over the windows with a verdict.
    pub confidence: f64,
    /// Windows voting for the verdict / windows with a verdict.
    pub agreement: f64,
    /// Windows in the file.
    pub windows: usize,
    /// Mean estimated supply frequency (Hz).
    pub supply_hz: f64,
    /// Mean relative 2f ripple of the Park modulus and its standard error over windows.
    pub ripple_2f_rel: (f64, f64),
    /// One sentence for a maintenance engineer.
    pub sentence: String,
    /// Per-window verdicts.
    pub per_window: Vec<WindowVerdict>,
}

/// Loads the model given, or the built-in one.
pub fn load_model(path: Option<&std::path::Path>) -> Result<LoadedModel> {
    match path {
        Some(p) => LoadedModel::read(p),
        None => LoadedModel::from_json(BUILTIN_MODEL, "(built-in)"),
    }
}

fn window_verdict(model: &LoadedModel, w: &WindowFeatures, fs: f64) -> Result<WindowVerdict> {
    let f = w.supply.frequency_hz;
    let ripple = w.twice_supply.amplitude / w.modulus.mean;
    let residual = w
        .supply
        .phases
        .iter()
        .map(|p| p.residual_rms * std::f64::consts::SQRT_2 / p.amplitude.max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    let meta = &model.meta;
    let reason =
        if f < meta.supply_hz_min - FREQ_MARGIN_HZ || f > meta.supply_hz_max + FREQ_MARGIN_HZ {
            Some(format!(
                "supply {f:.2} Hz is outside the model's training range {:.1}-{:.1} Hz",
                meta.supply_hz_min, meta.supply_hz_max
            ))
        } else if residual > MAX_RESIDUAL_REL {
            Some(format!(
                "currents too noisy or distorted: fit residual {:.0} % of the fundamental",
                residual * 100.0
            ))
        } else {
            None
        };
    let start_s = w.start_sample as f64 / fs;
    if let Some(reason) = reason {
        return Ok(WindowVerdict {
            start_s,
            supply_hz: f,
            class: None,
            confidence: 0.0,
            ripple_2f_rel: ripple,
            reason: Some(reason),
        });
    }
    let p = model.file.model.predict(&w.vector(meta.features.set))?;
    Ok(WindowVerdict {
        start_s,
        supply_hz: f,
        class: Some(model.file.model.class_names()[p.class].clone()),
        confidence: p.confidence(),
        ripple_2f_rel: ripple,
        reason: None,
    })
}

/// Diagnoses one file.
///
/// Streams it when it declares its sample rate (our files do), so that memory does not grow
/// with the length of the log ([`pipeline::stream_windows`]). A file whose rate is only
/// measurable from all its timestamps is read whole first.
pub fn diagnose_file(model: &LoadedModel, path: &std::path::Path) -> Result<FileVerdict> {
    let name = path.display().to_string();
    let features = &model.meta.features;
    let mut per_window = Vec::new();
    let streamed = pipeline::stream_windows(path, &features.config, features.set, |w, fs| {
        per_window.push(window_verdict(model, &w, fs)?);
        Ok(())
    })?;
    let Some(s) = streamed else {
        let read = pipeline::read_log(path)?;
        return diagnose_log(model, &read.log, &name);
    };
    let fs = s.sample_rate_hz;
    let duration_s = s.samples as f64 / fs;
    Ok(verdict(
        model,
        name,
        per_window,
        duration_s,
        s.window_len as f64 / fs,
    ))
}

/// Diagnoses a log already in memory; `path` names it in the verdict.
pub fn diagnose_log(model: &LoadedModel, log: &CurrentLog, path: &str) -> Result<FileVerdict> {
    let ex = model.meta.features.extractor(log.sample_rate_hz)?;
    let windows = ex.windows_for([&log.ia, &log.ib, &log.ic], model.meta.features.set)?;
    let per_window: Vec<WindowVerdict> = windows
        .iter()
        .map(|w| window_verdict(model, w, log.sample_rate_hz))
        .collect::<Result<_>>()?;
    let window_s = ex.window_len() as f64 / log.sample_rate_hz;
    Ok(verdict(
        model,
        path.to_string(),
        per_window,
        log.duration_s(),
        window_s,
    ))
}

/// The file's verdict from its windows' (a log shorter than one window cannot tell).
fn verdict(
    model: &LoadedModel,
    path_s: String,
    per_window: Vec<WindowVerdict>,
    duration_s: f64,
    window_s: f64,
) -> FileVerdict {
    if per_window.is_empty() {
        let sentence = format!(
            "Cannot tell: the log is {duration_s:.2} s long, shorter than one {window_s:.2} s analysis window."
        );
        return FileVerdict {
            path: path_s,
            verdict: "cannot tell".into(),
            fault: None,
            confidence: 0.0,
            agreement: 0.0,
            windows: 0,
            supply_hz: f64::NAN,
            ripple_2f_rel: (f64::NAN, f64::NAN),
            sentence,
            per_window,
        };
    }
    aggregate(model, path_s, per_window)
}

fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (m, f64::NAN);
    }
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

fn aggregate(model: &LoadedModel, path: String, per_window: Vec<WindowVerdict>) -> FileVerdict {
    let classes = model.file.model.class_names();
    let n = per_window.len();
    let supply_hz = per_window.iter().map(|w| w.supply_hz).sum::<f64>() / n as f64;
    let ripples: Vec<f64> = per_window.iter().map(|w| w.ripple_2f_rel).collect();
    let ripple = mean_se(&ripples);
    let decided: Vec<&WindowVerdict> = per_window.iter().filter(|w| w.class.is_some()).collect();
    if decided.is_empty() {
        let why = per_window[0].reason.clone().unwrap_or_default();
        return FileVerdict {
            path,
            verdict: "cannot tell".into(),
            fault: None,
            confidence: 0.0,
            agreement: 0.0,
            windows: n,
            supply_hz,
            ripple_2f_rel: ripple,
            sentence: format!("Cannot tell: {why}."),
            per_window,
        };
    }
    let votes: Vec<usize> = classes
        .iter()
        .map(|c| {
            decided
                .iter()
                .filter(|w| w.class.as_ref() == Some(c))
                .count()
        })
        .collect();
    let best = (0..classes.len())
        .max_by_key(|&i| (votes[i], std::cmp::Reverse(i)))
        .unwrap_or(0);
    let verdict = classes[best].clone();
    let voters: Vec<&&WindowVerdict> = decided
        .iter()
        .filter(|w| w.class.as_ref() == Some(&verdict))
        .collect();
    let confidence = voters.iter().map(|w| w.confidence).sum::<f64>() / voters.len() as f64;
    let agreement = voters.len() as f64 / decided.len() as f64;
    let healthy = model.meta.healthy_label.as_deref();
    let fault = healthy.map(|h| verdict != h);
    let ripple_txt = if ripple.1.is_finite() {
        format!(
            "relative 2f ripple of the Park modulus {:.3} % ± {:.3} %",
            ripple.0 * 100.0,
            ripple.1 * 100.0
        )
    } else {
        // One window: no spread to give a standard error from.
        format!(
            "relative 2f ripple of the Park modulus {:.3} %",
            ripple.0 * 100.0
        )
    };
    let sentence = match fault {
        Some(false) => format!(
            "Healthy: no stator inter-turn fault seen in {} of {} windows (supply {supply_hz:.2} Hz, confidence {confidence:.2}, {ripple_txt}).",
            voters.len(),
            decided.len()
        ),
        Some(true) => format!(
            "Stator inter-turn fault, class {verdict}{}: {} of {} windows agree (supply {supply_hz:.2} Hz, confidence {confidence:.2}, {ripple_txt}). Check the stator winding insulation of the motor soon.",
            severity_phrase(&verdict),
            voters.len(),
            decided.len()
        ),
        None => format!(
            "Class {verdict}: {} of {} windows agree (supply {supply_hz:.2} Hz, confidence {confidence:.2}).",
            voters.len(),
            decided.len()
        ),
    };
    FileVerdict {
        path,
        verdict,
        fault,
        confidence,
        agreement,
        windows: n,
        supply_hz,
        ripple_2f_rel: ripple,
        sentence,
        per_window,
    }
}

/// `" (about 5 % of the turns of one phase shorted, at the training fault resistances)"` for
/// `mu5`; empty for other labels.
fn severity_phrase(label: &str) -> String {
    match label.strip_prefix("mu").and_then(|p| p.parse::<f64>().ok()) {
        Some(p) => format!(
            " (like {p} % of one phase's turns shorted through the training fault resistances)"
        ),
        None => String::new(),
    }
}

/// Renders the verdicts as text.
pub fn render(verdicts: &[FileVerdict]) -> String {
    let mut s = String::new();
    for v in verdicts {
        s.push_str(&format!("{}: {}\n  {}\n", v.path, v.verdict, v.sentence));
        for w in &v.per_window {
            s.push_str(&format!(
                "    t={:>7.2} s  f={:>6.2} Hz  {:<12} {}\n",
                w.start_s,
                w.supply_hz,
                w.class.as_deref().unwrap_or("cannot tell"),
                match &w.reason {
                    Some(r) => r.clone(),
                    None => format!("confidence {:.2}", w.confidence),
                }
            ));
        }
    }
    s
}

/// Runs `diagnose`.
pub fn run(args: Args) -> Result<()> {
    let model = load_model(args.model.as_deref())?;
    let verdicts: Vec<FileVerdict> = args
        .files
        .iter()
        .map(|f| diagnose_file(&model, f))
        .collect::<Result<_>>()?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&verdicts)?);
    } else {
        print!("{}", render(&verdicts));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3.5 s of 10 kHz currents at 47 Hz with a 2 % negative sequence.
    fn log() -> CurrentLog {
        let fs = 10_000.0;
        let n = 35_000;
        let w = 2.0 * std::f64::consts::PI * 47.0 / fs;
        let phase = |k: f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let t = w * i as f64;
                    let third = 2.0 * std::f64::consts::PI / 3.0;
                    3.0 * (t - k * third).sin() + 0.06 * (t + k * third + 0.3).sin()
                })
                .collect()
        };
        CurrentLog {
            sample_rate_hz: fs,
            start_time_ns: 0,
            ia: phase(0.0),
            ib: phase(1.0),
            ic: phase(2.0),
            metadata: Vec::new(),
        }
    }

    /// Writes `log` with the `mcap` crate's writer, which checks nothing (NaN passes), with
    /// or without the channel metadata that declares the sample rate.
    fn raw_mcap(path: &std::path::Path, log: &CurrentLog, declare_rate: bool) {
        let file = std::fs::File::create(path).expect("create");
        let mut w = mcap::Writer::new(std::io::BufWriter::new(file)).expect("writer");
        let schema = w
            .add_schema(
                motordiag_log::SAMPLE_SCHEMA_NAME,
                "ros2msg",
                b"float64 ia\nfloat64 ib\nfloat64 ic\n",
            )
            .expect("schema");
        let mut meta = std::collections::BTreeMap::new();
        if declare_rate {
            meta.insert("sample_rate_hz".to_string(), log.sample_rate_hz.to_string());
        }
        let ch = w
            .add_channel(schema, "/motor/currents", "cdr", &meta)
            .expect("channel");
        for i in 0..log.len() {
            let t = i as u64 * 100_000;
            let mut data = vec![0, 1, 0, 0];
            for x in [log.ia[i], log.ib[i], log.ic[i]] {
                data.extend_from_slice(&x.to_le_bytes());
            }
            let header = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: i as u32,
                log_time: t,
                publish_time: t,
            };
            w.write_to_known_channel(&header, &data).expect("message");
        }
        w.finish().expect("finish");
    }

    fn json(v: &FileVerdict) -> String {
        serde_json::to_string(v).expect("json")
    }

    #[test]
    fn streamed_diagnosis_is_the_whole_log_diagnosis() {
        let model = load_model(None).expect("builtin model");
        let dir = tempfile::tempdir().expect("tempdir");
        let log = log();
        let name = |p: &std::path::Path| p.display().to_string();

        // Declares its rate: streamed.
        let path = dir.path().join("declared.mcap");
        motordiag_log::write_log_file(&path, &log, &Default::default()).expect("write");
        let streamed = diagnose_file(&model, &path).expect("streamed");
        let whole = diagnose_log(&model, &log, &name(&path)).expect("whole");
        assert_eq!(streamed.windows, 3);
        assert_eq!(json(&streamed), json(&whole));

        // Rate only measurable from the timestamps: read whole, same verdict.
        let path = dir.path().join("undeclared.mcap");
        raw_mcap(&path, &log, false);
        let fallback = diagnose_file(&model, &path).expect("read whole");
        let whole = diagnose_log(&model, &log, &name(&path)).expect("whole");
        assert_eq!(json(&fallback), json(&whole));

        // NaN deep in a log that declares its rate: the reader's finding (with the sample
        // index in the log) is reported, not the feature thread's consequence of it.
        let mut nan = log.clone();
        nan.ib[20_000] = f64::NAN;
        let path = dir.path().join("nan.mcap");
        raw_mcap(&path, &nan, true);
        let err = format!("{:#}", diagnose_file(&model, &path).unwrap_err());
        assert!(err.contains("sample 20000 of phase b"), "{err}");

        // Shorter than a window: cannot tell, with its length.
        let short = CurrentLog {
            ia: log.ia[..5000].to_vec(),
            ib: log.ib[..5000].to_vec(),
            ic: log.ic[..5000].to_vec(),
            ..log
        };
        let path = dir.path().join("short.mcap");
        motordiag_log::write_log_file(&path, &short, &Default::default()).expect("write");
        let v = diagnose_file(&model, &path).expect("short");
        assert_eq!(v.verdict, "cannot tell");
        assert!(v.sentence.contains("0.50 s long"), "{}", v.sentence);
    }
}
