//! `motordiag import`: CSV (DAQ, oscilloscope) to an MCAP current log.

use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use motordiag_log::csv::{self as logcsv, CsvConfig, CsvReader};
use motordiag_log::{Compression, Layout, MetadataRecord, ReadConfig, WriterConfig};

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

/// What an import wrote.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ImportSummary {
    /// Samples per phase.
    pub samples: u64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Layout written.
    pub layout: Layout,
    /// Topic written.
    pub topic: String,
    /// The output file.
    pub output: String,
    /// Warnings of the read-back check.
    pub warnings: Vec<String>,
}

/// Runs `import`.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::files::install_cleanup_on_signal()?;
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
    let text = if args.json {
        format!("{}\n", serde_json::to_string_pretty(&summary)?)
    } else {
        render(&summary)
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
pub fn render(s: &ImportSummary) -> String {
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
    let csv_config = csv_config(args)?;
    let input: Box<dyn Read> = if args.file.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::fs::File::open(&args.file).context("opening the CSV file")?)
    };
    let layout: Layout = args.encoding.into();
    if csv_config.time_column.is_some() && layout == Layout::Block {
        bail!("--time-column keeps per-sample times, which the block layout cannot store; use --encoding cdr or json, or drop --time-column");
    }
    let mut rows = CsvReader::new(input, &csv_config)?;
    // Voltages go into the log when the layout can hold them (one CDR message per sample).
    let store_voltages = rows.has_voltages() && layout == Layout::Cdr;
    if store_voltages && csv_config.time_column.is_some() {
        bail!("--time-column with voltage columns is not supported: a log with voltages is uniformly sampled; drop --time-column, or list three columns");
    }
    let config = WriterConfig {
        topic: args.topic.clone(),
        layout,
        compression: args.compression,
        voltages: store_voltages,
        ..Default::default()
    };
    let mut out = crate::files::create(&args.output)?;
    // A pipe or stdout cannot be read back: the file is built and checked in memory first.
    let mut staged: Option<Cursor<Vec<u8>>> = out.is_direct().then(|| Cursor::new(Vec::new()));
    let first = rows.next_row()?.context("the CSV has no data rows")?;
    // Integer ns times that are non-negative are kept as they are; others become relative.
    let t0 = first.time_ns.unwrap_or(0);
    let start_ns = match args.start_time_ns {
        Some(s) => s,
        None if args.time_unit == TimeUnit::Ns && t0 >= 0 => t0 as u64,
        None => 0,
    };
    let samples = {
        let sink: &mut dyn Write = match staged.as_mut() {
            Some(mem) => mem,
            None => out.file(),
        };
        let meta = provenance(args, rows.columns());
        logcsv::write_rows(
            &mut rows,
            first,
            sink,
            &config,
            args.sample_rate_hz,
            start_ns,
            t0,
            &meta,
        )?
    };
    // Read the result back with the same checks users get: gaps, jitter, declared rate.
    let check = ReadConfig {
        topic: Some(args.topic.clone()),
        ..Default::default()
    }
    .check()?;
    let info = match &staged {
        Some(mem) => motordiag_log::inspect(Cursor::new(mem.get_ref()), &check),
        None => motordiag_log::inspect_file(out.temp_path(), &check),
    }
    .context("reading the written file back")?;
    let currents = info
        .currents
        .context("the written file has no current channel (a bug)")?;
    if let Some(err) = currents.error {
        // Most spacings "gaps": the rate given is not the one the times have.
        let t = &currents.timing;
        let span_ns = t.last_time_ns.saturating_sub(t.first_time_ns);
        if args.time_column.is_some() && span_ns > 0 && 2 * t.gaps.count > t.sample_count {
            let measured_hz = (t.sample_count - 1) as f64 * 1e9 / span_ns as f64;
            bail!(
                "--sample-rate-hz {} disagrees with the time column, whose times give {} Hz \
                 over the file: give the rate the times have ({err})",
                motordiag_diagnose::readable(args.sample_rate_hz),
                motordiag_diagnose::readable((measured_hz * 1e3).round() / 1e3)
            );
        }
        bail!("the samples do not form a usable log: {err}");
    }
    if let Some(w) = currents
        .warnings
        .iter()
        .find(|w| w.starts_with("declared sample rate"))
    {
        bail!("--sample-rate-hz disagrees with the time column: {w}");
    }
    if let Some(mem) = staged {
        out.file()
            .write_all(mem.get_ref())
            .context("writing the output")?;
    }
    out.commit()?;
    let mut warnings = currents.warnings;
    if rows.has_voltages() && !store_voltages {
        let names = &rows.columns()[3..];
        warnings.push(format!(
            "the voltage columns {} were read and checked ({samples} samples) but not written: the {layout} layout holds currents only (use --encoding cdr)",
            names.join(", ")
        ));
    }
    Ok(ImportSummary {
        samples,
        sample_rate_hz: args.sample_rate_hz,
        layout,
        topic: args.topic.clone(),
        output: args.output.display().to_string(),
        warnings,
    })
}

/// Where the data came from, as a Metadata record.
fn provenance(args: &Args, columns: &[String]) -> MetadataRecord {
    let mut r = MetadataRecord {
        name: "import".to_owned(),
        ..Default::default()
    };
    let file = if args.file.as_os_str() == "-" {
        "(standard input)".to_owned()
    } else {
        Path::new(&args.file)
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    r.entries.insert("source_file".into(), file);
    r.entries.insert("columns".into(), columns.join(","));
    if args.scale != 1.0 {
        r.entries
            .insert("scale_a_per_unit".into(), format!("{}", args.scale));
    }
    if let Some(t) = &args.time_column {
        r.entries.insert("time_column".into(), t.clone());
    }
    r.entries.insert(
        "software".into(),
        concat!("motordiag ", env!("CARGO_PKG_VERSION")).to_owned(),
    );
    r
}
