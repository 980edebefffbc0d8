//! A monitoring service in miniature: reads three-phase current samples from standard input
//! at a given sample rate and prints one JSON line per analysis window (its verdict and the
//! rolling verdict over the last windows), then the verdict over everything read.
//!
//! ```sh
//! # text: one line per sample, `,` `;` tab or spaces between the fields; a header line names the
//! # columns ia, ib, ic (others, such as export's time_ns, are ignored); without one the
//! # first three fields are ia, ib, ic
//! motordiag export motor.mcap -o - | cargo run --release -p motordiag-diagnose --example monitor -- --rate 10000
//! # binary: little-endian f64 triples (ia, ib, ic) per sample
//! cargo run -p motordiag-diagnose --example monitor -- --rate 10000 --binary < samples.f64
//! ```
//!
//! Options: `--rate HZ` (required), `--model FILE` (default: the built-in model),
//! `--binary`, `--rolling N` (windows in the rolling verdict, default 10), `--chunk N`
//! (samples handed to the diagnoser at a time, default 4096).

use std::io::{BufRead, Read, Write};
use std::process::ExitCode;

use motordiag_diagnose::{Diagnoser, DiagnoserConfig, DiagnosisModel, LogVerdict};
use serde::Serialize;

struct Options {
    rate: f64,
    model: Option<String>,
    binary: bool,
    rolling: usize,
    chunk: usize,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        rate: f64::NAN,
        model: None,
        binary: false,
        rolling: 10,
        chunk: 4096,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--rate" => {
                let v = value("--rate")?;
                o.rate = v
                    .parse()
                    .map_err(|_| format!("--rate {v:?} is not a number"))?;
            }
            "--model" => o.model = Some(value("--model")?),
            "--binary" => o.binary = true,
            "--rolling" => {
                let v = value("--rolling")?;
                o.rolling = v
                    .parse()
                    .map_err(|_| format!("--rolling {v:?} is not a count"))?;
            }
            "--chunk" => {
                let v = value("--chunk")?;
                o.chunk = v
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or(format!("--chunk {v:?} is not a positive count"))?;
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if !(o.rate.is_finite() && o.rate > 0.0) {
        return Err("--rate HZ (a positive sample rate) is required".into());
    }
    Ok(o)
}

/// The rolling or final verdict without its windows (they were printed one by one).
#[derive(Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    verdict: &'a motordiag_diagnose::Verdict,
    windows: usize,
    decided: usize,
    fault_share: f64,
    onset_s: Option<f64>,
    sentence: &'a str,
}

impl<'a> From<&'a LogVerdict> for Summary<'a> {
    fn from(v: &'a LogVerdict) -> Self {
        Summary {
            verdict: &v.verdict,
            windows: v.windows,
            decided: v.decided,
            fault_share: v.fault_share,
            onset_s: v.onset_s,
            sentence: &v.sentence,
        }
    }
}

#[derive(Serialize)]
struct Line<'a> {
    window: &'a motordiag_diagnose::WindowVerdict,
    rolling: Summary<'a>,
}

/// Feeds the buffered samples to the diagnoser and prints a line per completed window.
fn flush(
    diag: &mut Diagnoser,
    buf: &mut [Vec<f64>; 3],
    out: &mut impl Write,
    verdicts: &mut Vec<motordiag_diagnose::WindowVerdict>,
) -> Result<(), String> {
    verdicts.clear();
    diag.push_into(&buf[0], &buf[1], &buf[2], verdicts)
        .map_err(|e| e.to_string())?;
    for b in buf.iter_mut() {
        b.clear();
    }
    for v in verdicts.iter() {
        let rolling = diag.rolling();
        let line = Line {
            window: v,
            rolling: Summary::from(&rolling),
        };
        let text = serde_json::to_string(&line).map_err(|e| e.to_string())?;
        writeln!(out, "{text}").map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn run() -> Result<(), String> {
    let o = parse_args()?;
    let model = match &o.model {
        Some(p) => std::sync::Arc::new(DiagnosisModel::from_path(p).map_err(|e| chain(&e))?),
        None => DiagnosisModel::builtin(),
    };
    let cfg = DiagnoserConfig {
        rolling_windows: o.rolling,
        ..DiagnoserConfig::default()
    };
    let mut diag = Diagnoser::with_config(&model, o.rate, cfg).map_err(|e| chain(&e))?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut buf: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(o.chunk));
    let mut verdicts = Vec::new();
    let stdin = std::io::stdin();
    let mut input = std::io::BufReader::new(stdin.lock());
    if o.binary {
        let mut rec = [0u8; 24];
        let mut records = 0u64;
        loop {
            // Filled by hand: read_exact's end of input would lose a partial record's count.
            let mut got = 0;
            while got < rec.len() {
                match input.read(&mut rec[got..]) {
                    Ok(0) => break,
                    Ok(n) => got += n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(format!("reading standard input: {e}")),
                }
            }
            if got < rec.len() {
                if got > 0 {
                    eprintln!(
                        "warning: standard input ends inside a record: its last {got} of 24 \
                         bytes were dropped (after {records} whole samples)"
                    );
                }
                break;
            }
            records += 1;
            for (k, b) in buf.iter_mut().enumerate() {
                let mut x = [0u8; 8];
                x.copy_from_slice(&rec[8 * k..8 * k + 8]);
                b.push(f64::from_le_bytes(x));
            }
            if buf[0].len() == o.chunk {
                flush(&mut diag, &mut buf, &mut out, &mut verdicts)?;
            }
        }
    } else {
        let mut line = String::new();
        let mut row = 0usize;
        // The delimiter and the columns of ia, ib, ic, from the first non-empty line.
        let mut layout: Option<(char, [usize; 3])> = None;
        loop {
            line.clear();
            let n = input
                .read_line(&mut line)
                .map_err(|e| format!("reading standard input: {e}"))?;
            if n == 0 {
                break;
            }
            row += 1;
            let text = line.trim();
            if text.is_empty() {
                continue;
            }
            let (delim, cols) = match layout {
                Some(l) => l,
                None => {
                    let delim = [';', '\t', ',']
                        .into_iter()
                        .find(|d| text.contains(*d))
                        .unwrap_or(' ');
                    let fields = split(text, delim);
                    let header = fields.iter().any(|f| f.parse::<f64>().is_err());
                    let find =
                        |name: &str| fields.iter().position(|f| f.eq_ignore_ascii_case(name));
                    let cols = match (header, find("ia"), find("ib"), find("ic")) {
                        (true, Some(a), Some(b), Some(c)) => [a, b, c],
                        (true, ..) => {
                            return Err(format!(
                                "the header line {text:?} does not name the columns ia, ib and ic"
                            ))
                        }
                        (false, ..) => [0, 1, 2],
                    };
                    layout = Some((delim, cols));
                    if header {
                        continue;
                    }
                    (delim, cols)
                }
            };
            let mut vals = [0.0; 3];
            let fields = split(text, delim);
            for (v, &col) in vals.iter_mut().zip(&cols) {
                *v = fields
                    .get(col)
                    .and_then(|f| f.parse::<f64>().ok())
                    .ok_or_else(|| {
                        format!(
                            "line {row} of standard input has no number in column {}: {text:?}",
                            col + 1
                        )
                    })?;
            }
            for (b, v) in buf.iter_mut().zip(vals) {
                b.push(v);
            }
            if buf[0].len() == o.chunk {
                flush(&mut diag, &mut buf, &mut out, &mut verdicts)?;
            }
        }
    }
    flush(&mut diag, &mut buf, &mut out, &mut verdicts)?;
    let total = diag.finish();
    #[derive(Serialize)]
    struct Final<'a> {
        #[serde(rename = "final")]
        verdict: Summary<'a>,
    }
    let text = serde_json::to_string(&Final {
        verdict: Summary::from(&total),
    })
    .map_err(|e| e.to_string())?;
    writeln!(out, "{text}").map_err(|e| e.to_string())?;
    out.flush().map_err(|e| e.to_string())
}

/// The fields of a line, trimmed: `delim` between them, or (`' '`) runs of blanks.
fn split(text: &str, delim: char) -> Vec<&str> {
    if delim == ' ' {
        text.split_whitespace().collect()
    } else {
        text.split(delim).map(str::trim).collect()
    }
}

/// An error with its causes, one after another.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        s.push_str(": ");
        s.push_str(&c.to_string());
        src = c.source();
    }
    s
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.contains("Broken pipe") => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
