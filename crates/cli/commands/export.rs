//! `motordiag export`: MCAP current log to CSV.

use std::io::BufWriter;
use std::path::PathBuf;

use anyhow::Context as _;
use motordiag_log::csv::BatchCsvWriter;
use motordiag_log::{LogError, ReadConfig, StreamOutcome};

/// Arguments of `export`.
#[derive(Debug, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "The CSV has a header `time_ns,ia,ib,ic` (`time_ns,ia,ib,ic,va,vb,vc` when the
log has phase voltages): the sample times as integer nanoseconds (as logged, not resampled),
the currents in amperes and the voltages in volts, printed in the shortest form that reads
back to the same f64. `motordiag import OUT.csv --time-column time_ns --time-unit ns` reads
it back (with voltages: `--columns ia,ib,ic,va,vb,vc`, without the time column).

Examples:
  motordiag export run.mcap -o run.csv
  motordiag export rig.mcap -o rig.csv --topic /drive/currents --fields iu,iv,iw --allow-gaps"
)]
pub struct Args {
    /// The MCAP file to read.
    pub file: PathBuf,
    /// The CSV file to write (replaced atomically; nothing is left on failure); `-` for
    /// standard output (the summary then goes to standard error).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Topic of the currents (default: the one channel with the three fields).
    #[arg(long)]
    pub topic: Option<String>,
    /// Field names of phases a, b, c in the MCAP messages, comma separated.
    #[arg(long, default_value = "ia,ib,ic")]
    pub fields: String,
    /// Accept gaps in time (they stay gaps in the CSV) instead of failing.
    #[arg(long)]
    pub allow_gaps: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `export`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let config = ReadConfig {
        topic: args.topic.clone(),
        fields: crate::pipeline::parse_fields(&args.fields)?,
        allow_gaps: args.allow_gaps,
        ..Default::default()
    }
    .check()?;
    crate::files::check_distinct(&[&args.file], &[&args.output])?;
    // Streams: memory stays at one chunk plus a batch, whatever the length of the log.
    let mut file = crate::files::AtomicFile::create(&args.output)?;
    let to_stdout = file.is_direct() && args.output.as_os_str() == "-";
    let outcome = {
        let mut w = BatchCsvWriter::new(BufWriter::with_capacity(1 << 20, file.file()));
        motordiag_log::stream_currents_file(&args.file, &config, |batch| {
            w.write(&batch).map_err(LogError::sink)
        })
        .and_then(|outcome| w.finish().map(|_| outcome).map_err(LogError::sink))
        .map_err(|e| {
            // The one command that can keep gaps says how.
            let hint = if matches!(e, LogError::Gap { .. }) && !args.allow_gaps {
                " (--allow-gaps keeps them as gaps in the CSV)"
            } else {
                ""
            };
            anyhow::Error::new(e).context(format!(
                "exporting currents from {} to {}{hint}",
                args.file.display(),
                args.output.display()
            ))
        })?
    };
    file.commit()
        .with_context(|| format!("writing {}", args.output.display()))?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    let summary = if args.json {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&summary_json(&outcome))?
        )
    } else {
        render(&outcome, &args.output.display().to_string())
    };
    // The CSV owns standard output when it goes there.
    if to_stdout {
        eprint!("{summary}");
    } else {
        crate::out::out!("{summary}")?;
    }
    Ok(())
}

fn duration_s(o: &StreamOutcome) -> f64 {
    o.samples as f64 / o.sample_rate_hz
}

fn summary_json(o: &StreamOutcome) -> serde_json::Value {
    serde_json::json!({
        "topic": o.topic,
        "layout": o.layout,
        "samples": o.samples,
        "sample_rate_hz": o.sample_rate_hz,
        "duration_s": duration_s(o),
        "voltages": o.has_voltages,
        "warnings": o.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
    })
}

/// One-line human summary of an export.
pub fn render(o: &StreamOutcome, output: &str) -> String {
    format!(
        "exported {} samples{} ({} s at {} Hz) from {} ({} layout) to {output}\n",
        o.samples,
        if o.has_voltages { " with voltages" } else { "" },
        duration_s(o),
        o.sample_rate_hz,
        o.topic,
        o.layout
    )
}
