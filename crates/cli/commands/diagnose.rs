//! `motordiag diagnose`: per window and per file, a verdict a maintenance engineer can read.

use std::path::PathBuf;

use anyhow::Result;

use crate::pipeline::{self, FileVerdict};

/// Arguments of `diagnose`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Examples:
  motordiag diagnose motor.mcap
  motordiag diagnose logs/*.mcap --model model.json --json

Without --model the built-in model is used (trained on the paper's 500 W twin, 20-50 Hz,
0.5 % noise; see crates/diagnose/models/README.md). A window gets no verdict (\"cannot
tell\") when it cannot be read (a non-finite sample, a dead motor), when its estimated supply
frequency lies outside the model's training range or on the edge of the searched range, or
when the currents are too noisy or distorted for the fit (residual above 10 % of the
fundamental). A log is flagged faulty when 3 consecutive windows (or most windows) say fault;
its onset is the start of that run. The probability is the classifier's probability of the
verdict class, averaged over the windows of that class. The relative 2f ripple of the Park
modulus is the severity the currents identify; the class names the training fault that looks
alike.")]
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

/// Runs `diagnose`.
pub fn run(args: Args) -> Result<()> {
    let model = pipeline::load_model(args.model.as_deref())?;
    let verdicts: Vec<FileVerdict> = args
        .files
        .iter()
        .map(|f| pipeline::diagnose_file(&model, f))
        .collect::<Result<_>>()?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&verdicts)?);
    } else {
        print!("{}", pipeline::render_verdicts(&verdicts));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{diagnose_file, diagnose_log, load_model};
    use motordiag_diagnose::Verdict;
    use motordiag_log::CurrentLog;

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
        assert_eq!(streamed.verdict.windows, 3);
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
        assert!(matches!(v.verdict.verdict, Verdict::CannotTell { .. }));
        assert!(
            v.verdict.sentence.contains("0.50 s long"),
            "{}",
            v.verdict.sentence
        );
    }
}
