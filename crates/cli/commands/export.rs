//! `motordiag export`: MCAP current log to CSV.

use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::Context as _;
use motordiag_log::{AtomicFile, ReadConfig, ReadOutcome};

/// Arguments of `export`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The CSV has a header `time_ns,ia,ib,ic`: the sample times as integer
nanoseconds (as logged, not resampled) and the currents in amperes, printed in the shortest
form that reads back to the same f64. `motordiag import OUT.csv --time-column time_ns
--time-unit ns` reads it back.

Examples:
  motordiag export run.mcap -o run.csv
  motordiag export rig.mcap -o rig.csv --topic /drive/currents --fields iu,iv,iw --allow-gaps"
)]
pub struct Args {
    /// The MCAP file to read.
    pub file: PathBuf,
    /// The CSV file to write (replaced atomically; nothing is left on failure).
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
        fields: super::inspect::parse_fields(&args.fields)?,
        allow_gaps: args.allow_gaps,
        ..Default::default()
    }
    .check()?;
    let outcome = motordiag_log::read_currents_file(&args.file, &config)
        .with_context(|| format!("reading currents from {}", args.file.display()))?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    write_csv(&outcome, &args.output)
        .with_context(|| format!("writing {}", args.output.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary_json(&outcome))?);
    } else {
        print!("{}", render(&outcome, &args.output.display().to_string()));
    }
    Ok(())
}

fn write_csv(outcome: &ReadOutcome, path: &std::path::Path) -> anyhow::Result<()> {
    let mut file = AtomicFile::create(path)?;
    {
        let mut w = BufWriter::with_capacity(1 << 20, file.file());
        writeln!(w, "time_ns,ia,ib,ic")?;
        let log = &outcome.log;
        let mut line = String::with_capacity(96);
        for i in 0..log.len() {
            line.clear();
            // f64 Display is the shortest representation that round-trips.
            let _ = writeln!(
                line,
                "{},{},{},{}",
                outcome.time_ns[i], log.ia[i], log.ib[i], log.ic[i]
            );
            w.write_all(line.as_bytes())?;
        }
        w.flush()?;
    }
    file.commit()?;
    Ok(())
}

fn summary_json(o: &ReadOutcome) -> serde_json::Value {
    serde_json::json!({
        "topic": o.topic,
        "layout": o.layout,
        "samples": o.log.len(),
        "sample_rate_hz": o.log.sample_rate_hz,
        "duration_s": o.log.duration_s(),
        "warnings": o.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
    })
}

/// One-line human summary of an export.
pub fn render(o: &ReadOutcome, output: &str) -> String {
    format!(
        "exported {} samples ({} s at {} Hz) from {} ({} layout) to {output}\n",
        o.log.len(),
        o.log.duration_s(),
        o.log.sample_rate_hz,
        o.topic,
        o.layout
    )
}
