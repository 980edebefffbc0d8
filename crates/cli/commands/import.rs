//! `motordiag import`: CSV (DAQ, oscilloscope) to an MCAP current log.

use std::io::{BufWriter, Cursor, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use motordiag_log::{Compression, CurrentWriter, Layout, MetadataRecord, ReadConfig, WriterConfig};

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

impl TimeUnit {
    fn ns_per_unit(self) -> f64 {
        match self {
            TimeUnit::S => 1e9,
            TimeUnit::Ms => 1e6,
            TimeUnit::Us => 1e3,
            TimeUnit::Ns => 1.0,
        }
    }
}

/// Arguments of `import`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "The CSV needs a header row naming its columns. Without --time-column,
sample i is placed at i / FS seconds (plus --start-time-ns). With --time-column, each row keeps
its own time (converted to ns; relative to the first row unless the first time is a
non-negative integer number of ns, which is kept as is), and the times must be strictly
increasing, without gaps, and agree with --sample-rate-hz within 1 %. NaN, empty cells and
text in numeric columns are errors. The output is written to a temporary file, checked by
reading it back, and renamed only on success.

Examples:
  motordiag import scope.csv --sample-rate-hz 10000 -o run.mcap
  motordiag import daq.csv --sample-rate-hz 5000 --columns I1,I2,I3 --delimiter ';' -o run.mcap
  motordiag import rig.csv --sample-rate-hz 10000 --time-column t --time-unit s -o run.mcap --encoding block"
)]
pub struct Args {
    /// The CSV file to read.
    pub file: PathBuf,
    /// Sample rate, Hz.
    #[arg(long)]
    pub sample_rate_hz: f64,
    /// Columns holding phases a, b, c (amperes), comma separated.
    #[arg(long, default_value = "ia,ib,ic")]
    pub columns: String,
    /// Field delimiter (one ASCII character; `\t` for tab).
    #[arg(long, default_value = ",")]
    pub delimiter: String,
    /// Column with sample times (see --time-unit).
    #[arg(long)]
    pub time_column: Option<String>,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value = "s")]
    pub time_unit: TimeUnit,
    /// Time of the first sample, ns (default 0, or the first integer-ns time).
    #[arg(long)]
    pub start_time_ns: Option<u64>,
    /// The MCAP file to write.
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
        print!("{text}");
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

fn delimiter_byte(s: &str) -> anyhow::Result<u8> {
    match s {
        "\\t" | "\t" => Ok(b'\t'),
        _ if s.len() == 1 && s.is_ascii() => Ok(s.as_bytes()[0]),
        _ => bail!("--delimiter must be one ASCII character (or \\t), got `{s}`"),
    }
}

fn import(args: &Args) -> anyhow::Result<ImportSummary> {
    let names = super::inspect::parse_fields(&args.columns)?;
    let delimiter = delimiter_byte(&args.delimiter)?;
    let input = std::fs::File::open(&args.file).context("opening the CSV file")?;
    let mut csv = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(true)
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(std::io::BufReader::new(input));
    let headers = csv.headers().context("reading the CSV header row")?.clone();
    let find = |name: &str| -> anyhow::Result<usize> {
        headers.iter().position(|h| h == name).with_context(|| {
            format!(
                "the CSV has no column `{name}`; its columns: {} (choose with --columns a,b,c)",
                headers.iter().collect::<Vec<_>>().join(", ")
            )
        })
    };
    let cols = [find(&names.ia)?, find(&names.ib)?, find(&names.ic)?];
    let col_names = [names.ia.clone(), names.ib.clone(), names.ic.clone()];
    let time_col = args.time_column.as_deref().map(find).transpose()?;

    let layout: Layout = args.encoding.into();
    let config = WriterConfig {
        topic: args.topic.clone(),
        layout,
        compression: args.compression,
        ..Default::default()
    };
    if time_col.is_some() && layout == Layout::Block {
        bail!("--time-column keeps per-sample times, which the block layout cannot store; use --encoding cdr or json, or drop --time-column");
    }
    let mut out = crate::files::create(&args.output)?;
    // A pipe or stdout cannot be read back: the file is built and checked in memory first.
    let mut staged: Option<Cursor<Vec<u8>>> = out.is_direct().then(|| Cursor::new(Vec::new()));
    let parser = RowParser {
        cols,
        col_names,
        time_col,
        unit: args.time_unit,
    };
    let mut record = csv::StringRecord::new();
    let mut row = 1u64; // the header is row 1
    let mut next = |record: &mut csv::StringRecord| -> anyhow::Result<bool> {
        row += 1;
        csv.read_record(record)
            .with_context(|| format!("reading CSV row {row}"))
    };
    if !next(&mut record)? {
        bail!("the CSV has a header but no data rows");
    }
    let (first_values, first_time) = parser.parse(&record, 2)?;
    // Integer ns times that are non-negative are kept as they are; others become relative.
    let t0 = first_time.unwrap_or(0);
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
        let buffered = BufWriter::with_capacity(1 << 20, sink);
        let mut writer = CurrentWriter::new(buffered, &config, args.sample_rate_hz, start_ns)?;
        writer.write_metadata(&provenance(args))?;
        const BATCH: usize = 1 << 16;
        let mut batch: [Vec<f64>; 3] = Default::default();
        let mut times: Vec<u64> = Vec::new();
        let mut values = first_values;
        let mut time = first_time;
        let mut line = 2u64;
        loop {
            for (b, v) in batch.iter_mut().zip(values) {
                b.push(v);
            }
            if let Some(t) = time {
                let rel = u64::try_from(t - t0).map_err(|_| {
                    anyhow::anyhow!("row {line}: its time is before the first row's; rows must be in time order")
                })?;
                times.push(start_ns.checked_add(rel).context("time overflows u64 ns")?);
            }
            let more = next(&mut record)?;
            if batch[0].len() >= BATCH || !more {
                if time_col.is_some() {
                    writer.push_timed(&times, &batch[0], &batch[1], &batch[2])?;
                } else {
                    writer.push(&batch[0], &batch[1], &batch[2])?;
                }
                for b in batch.iter_mut() {
                    b.clear();
                }
                times.clear();
            }
            if !more {
                break;
            }
            line += 1;
            (values, time) = parser.parse(&record, line)?;
        }
        let (mut buffered, stats) = writer.finish()?;
        buffered.flush().context("writing the output")?;
        stats.samples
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
    Ok(ImportSummary {
        samples,
        sample_rate_hz: args.sample_rate_hz,
        layout,
        topic: args.topic.clone(),
        output: args.output.display().to_string(),
        warnings: currents.warnings,
    })
}

/// Column positions and how to read a row.
struct RowParser {
    cols: [usize; 3],
    col_names: [String; 3],
    time_col: Option<usize>,
    unit: TimeUnit,
}

impl RowParser {
    /// The three currents and the time (ns) of one row; `row` is its 1-based line.
    fn parse(
        &self,
        record: &csv::StringRecord,
        row: u64,
    ) -> anyhow::Result<([f64; 3], Option<i128>)> {
        let mut values = [0.0; 3];
        for (k, &c) in self.cols.iter().enumerate() {
            let cell = record.get(c).unwrap_or("");
            let v: f64 = cell.parse().map_err(|_| {
                anyhow::anyhow!(
                    "row {row}, column `{}`: `{cell}` is not a number",
                    self.col_names[k]
                )
            })?;
            if !v.is_finite() {
                bail!(
                    "row {row}, column `{}`: {v} is not a finite current; fix or cut the rows with missing data",
                    self.col_names[k]
                );
            }
            values[k] = v;
        }
        let time =
            match self.time_col {
                None => None,
                Some(tc) => {
                    let cell = record.get(tc).unwrap_or("");
                    Some(parse_time_ns(cell, self.unit).with_context(|| {
                        format!("row {row}, time column: `{cell}` is not a time")
                    })?)
                }
            };
        Ok((values, time))
    }
}

/// Parses a time cell into ns (i128 so that times before the epoch or a negative start work).
fn parse_time_ns(cell: &str, unit: TimeUnit) -> anyhow::Result<i128> {
    if unit == TimeUnit::Ns {
        if let Ok(t) = cell.parse::<i128>() {
            return Ok(t);
        }
    }
    let v: f64 = cell.parse().context("not a number")?;
    let ns = (v * unit.ns_per_unit()).round();
    if !ns.is_finite() || ns.abs() > 1.8e19 {
        bail!("out of range");
    }
    Ok(ns as i128)
}

/// Where the data came from, as a Metadata record.
fn provenance(args: &Args) -> MetadataRecord {
    let mut r = MetadataRecord {
        name: "import".to_owned(),
        ..Default::default()
    };
    let file = Path::new(&args.file)
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    r.entries.insert("source_file".into(), file);
    r.entries.insert("columns".into(), args.columns.clone());
    if let Some(t) = &args.time_column {
        r.entries.insert("time_column".into(), t.clone());
    }
    r.entries.insert(
        "software".into(),
        concat!("motordiag ", env!("CARGO_PKG_VERSION")).to_owned(),
    );
    r
}
