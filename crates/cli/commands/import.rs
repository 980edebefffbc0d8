//! `motordiag import`: CSV (DAQ, oscilloscope) to an MCAP current log.

use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use motordiag_log::csv::{self as logcsv, CsvConfig, ImportConfig, ImportSummary};
use motordiag_log::{Compression, Layout, WriterConfig};

/// Message layout on the command line (`--encoding`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Encoding {
    /// One ROS 2 CDR message per sample (Foxglove plots it).
    Cdr,
    /// One JSON message per sample.
    Json,
    /// CDR messages of sample blocks (compact, fast).
    Block,
}

impl From<Encoding> for Layout {
    fn from(e: Encoding) -> Self {
        match e {
            Encoding::Cdr => Layout::Cdr,
            Encoding::Json => Layout::Json,
            Encoding::Block => Layout::Block,
        }
    }
}

/// Unit of the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds (integers are read exactly).
    Ns,
}

impl From<TimeUnit> for logcsv::TimeUnit {
    fn from(u: TimeUnit) -> Self {
        match u {
            TimeUnit::S => logcsv::TimeUnit::S,
            TimeUnit::Ms => logcsv::TimeUnit::Ms,
            TimeUnit::Us => logcsv::TimeUnit::Us,
            TimeUnit::Ns => logcsv::TimeUnit::Ns,
        }
    }
}

/// Arguments of `import`.
#[derive(Debug, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "The CSV has a header row naming its columns, unless --no-header: then
--columns names the file's columns in order (ia,ib,ic: the first three). Columns may also be
given by 1-based index (--columns 2,3,4), and six columns add the voltages va,vb,vc (stored
in the cdr layout, without --time-column). The delimiter (, ; or tab) is detected from the
first row unless given; --skip-rows skips an instrument's preamble; `-` reads standard input.
Without --time-column, sample i is placed at i / FS seconds (plus --start-time-ns). With
--time-column, each row keeps
its own time (converted to ns; relative to the first row unless the first time is a
non-negative integer number of ns, which is kept as is), and the times must be strictly
increasing, without gaps, and agree with --sample-rate-hz within 1 %. NaN, empty cells and
text in numeric columns are errors. The output is written to a temporary file, checked by
reading it back, and renamed only on success.

Examples:
  motordiag import scope.csv --sample-rate-hz 10000 -o run.mcap
  motordiag import daq.csv --sample-rate-hz 5000 --columns I1,I2,I3 --delimiter ';' -o run.mcap
  motordiag import scope.csv --skip-rows 12 --no-header --columns 2,3,4 --scale 10 --sample-rate-hz 20000 -o run.mcap
  daq-dump | motordiag import - --sample-rate-hz 10000 -o run.mcap
  motordiag import rig.csv --sample-rate-hz 10000 --time-column t --time-unit s -o run.mcap --encoding block"
)]
pub struct Args {
    /// The CSV file to read (`-` for standard input).
    pub file: PathBuf,
    /// Sample rate, Hz.
    #[arg(long)]
    pub sample_rate_hz: f64,
    /// Columns of phases a, b, c (and optionally va, vb, vc), comma separated: header names,
    /// or 1-based indices; with --no-header, names of the file's columns in order.
    #[arg(long, default_value = "ia,ib,ic")]
    pub columns: String,
    /// The CSV has no header row (see --columns).
    #[arg(long)]
    pub no_header: bool,
    /// Lines skipped before the header or the data (an instrument's preamble).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub skip_rows: usize,
    /// Amperes per unit of the current columns (e.g. 10 for a 100 mV/A clamp logged in V).
    #[arg(long, default_value_t = 1.0, value_name = "A_PER_UNIT")]
    pub scale: f64,
    /// Field delimiter (one ASCII character; `\t` for tab); detected when not given.
    #[arg(long)]
    pub delimiter: Option<String>,
    /// Column with sample times (see --time-unit): a header name or a 1-based index.
    #[arg(long)]
    pub time_column: Option<String>,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value = "s")]
    pub time_unit: TimeUnit,
    /// Time of the first sample, ns (default 0, or the first integer-ns time).
    #[arg(long)]
    pub start_time_ns: Option<u64>,
    /// The MCAP file to write (`-` for standard output).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Message layout.
    #[arg(long, value_enum, default_value = "cdr")]
    pub encoding: Encoding,
    /// MCAP chunk compression: zstd, or none (1.5× larger, ~2× faster to write and read).
    #[arg(long, default_value = "zstd", value_name = "zstd|none")]
    pub compression: Compression,
    /// Topic of the currents.
    #[arg(long, default_value = motordiag_log::DEFAULT_TOPIC)]
    pub topic: String,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The summary `--json` prints: the import's, the output's name and the warnings as
/// sentences.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Shown<'a> {
    /// Samples per phase.
    pub samples: u64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Layout written.
    pub layout: Layout,
    /// Topic written.
    pub topic: &'a str,
    /// The output file.
    pub output: String,
    /// Warnings of the read-back check.
    pub warnings: Vec<String>,
}

/// Runs `import`.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::files::check_distinct(&[&args.file], &[&args.output])?;
    let summary = import(&args).with_context(|| {
        format!(
            "importing {} into {}",
            args.file.display(),
            args.output.display()
        )
    })?;
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    let shown = Shown {
        samples: summary.samples,
        sample_rate_hz: summary.sample_rate_hz,
        layout: summary.layout,
        topic: &summary.topic,
        output: args.output.display().to_string(),
        warnings: summary.warnings.iter().map(ToString::to_string).collect(),
    };
    let text = if args.json {
        format!("{}\n", serde_json::to_string_pretty(&shown)?)
    } else {
        render(&shown)
    };
    // The MCAP file owns standard output when it goes there.
    if args.output.as_os_str() == "-" {
        eprint!("{text}");
    } else {
        crate::out::out!("{text}")?;
    }
    Ok(())
}

/// One-line human summary.
pub fn render(s: &Shown<'_>) -> String {
    format!(
        "imported {} samples ({} s at {} Hz) into {} ({} layout, topic {})\n",
        s.samples,
        s.samples as f64 / s.sample_rate_hz,
        s.sample_rate_hz,
        s.output,
        s.layout,
        s.topic
    )
}

/// The CSV reading options of `args`.
fn csv_config(args: &Args) -> anyhow::Result<CsvConfig> {
    let columns = logcsv::parse_columns(&args.columns).context("--columns")?;
    let delimiter = args
        .delimiter
        .as_deref()
        .map(logcsv::parse_delimiter)
        .transpose()
        .context("--delimiter")?;
    Ok(CsvConfig {
        columns,
        time_column: args.time_column.as_deref().map(logcsv::Column::parse),
        time_unit: args.time_unit.into(),
        delimiter,
        has_header: !args.no_header,
        skip_rows: args.skip_rows,
        scale: args.scale,
    })
}

fn import(args: &Args) -> anyhow::Result<ImportSummary> {
    // A log motordiag cannot analyse is not written.
    motordiag_diagnose::check_analysis_rate("--sample-rate-hz", args.sample_rate_hz)?;
    let config = ImportConfig {
        csv: csv_config(args)?,
        sample_rate_hz: args.sample_rate_hz,
        start_time_ns: args.start_time_ns,
        writer: WriterConfig {
            topic: args.topic.clone(),
            layout: args.encoding.into(),
            compression: args.compression,
            ..Default::default()
        },
        source_name: source_name(&args.file),
    };
    let input: Box<dyn Read> = if args.file.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::fs::File::open(&args.file).context("opening the CSV file")?)
    };
    // The options and the CSV's header are checked before the output is created.
    let import = logcsv::Import::new(input, &config)?;
    let mut out = crate::files::AtomicFile::create(&args.output)?;
    let summary = import.write(&mut out)?;
    out.commit()?;
    Ok(summary)
}

/// The input's name for the log's provenance record.
fn source_name(file: &Path) -> String {
    if file.as_os_str() == "-" {
        "(standard input)".to_owned()
    } else {
        file.file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}
