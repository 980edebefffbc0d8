//! A CSV of currents (and voltages) into a checked MCAP log: what `motordiag import` does,
//! without its command line.
//!
//! The rows are streamed into the log ([`write_rows`]); the log is then read back with the
//! checks every reader of it gets (gaps, jitter, the declared rate against the timestamps),
//! so that a file that would be refused later is refused now, before it replaces anything.
//! An output that cannot be read back (standard output, a pipe) is built and checked in
//! memory first.

use std::io::{Cursor, Read, Write};

use serde::{Deserialize, Serialize};

use super::{write_rows, CsvConfig, CsvError, CsvLogError, CsvReader, TimeUnit};
use crate::{Layout, LogError, MetadataRecord, ReadConfig, Warning, WriterConfig};
use motordiag_output::AtomicFile;

/// What [`import`] reads and writes.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportConfig {
    /// How to read the CSV.
    pub csv: CsvConfig,
    /// The sample rate of the rows (Hz).
    pub sample_rate_hz: f64,
    /// Time of the first sample (ns); `None`: 0, or the first row's time when the time
    /// column holds non-negative integer nanoseconds ([`TimeUnit::Ns`]).
    pub start_time_ns: Option<u64>,
    /// The log to write: topic, layout, compression. Its `voltages` is decided by
    /// [`import`]: voltage columns go into the log when the layout can hold them.
    pub writer: WriterConfig,
    /// The source's name for the log's `import` Metadata record (a file name, or
    /// `(standard input)`).
    pub source_name: String,
}

/// Something worth knowing about an import that does not stop it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ImportWarning {
    /// What reading the written log back found (jitter, gaps, a rate that changes).
    Read(Warning),
    /// The CSV's voltage columns were read and checked but not written: the layout holds
    /// currents only.
    VoltagesNotWritten {
        /// The voltage columns as the CSV names them.
        columns: Vec<String>,
        /// Samples per phase.
        samples: u64,
        /// The layout written.
        layout: Layout,
    },
}

impl std::fmt::Display for ImportWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImportWarning::Read(w) => w.fmt(f),
            ImportWarning::VoltagesNotWritten {
                columns,
                samples,
                layout,
            } => write!(
                f,
                "the voltage columns {} were read and checked ({samples} samples) but not written: the {layout} layout holds currents only (use --encoding cdr)",
                columns.join(", ")
            ),
        }
    }
}

/// What an import wrote.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportSummary {
    /// Samples per phase.
    pub samples: u64,
    /// Sample rate (Hz).
    pub sample_rate_hz: f64,
    /// Layout written.
    pub layout: Layout,
    /// Topic written.
    pub topic: String,
    /// Whether the log holds the voltages too.
    pub voltages: bool,
    /// Warnings.
    pub warnings: Vec<ImportWarning>,
}

/// Why an import failed. Nothing is left at the output: [`import`] writes into an
/// [`AtomicFile`] that only its caller commits.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// Per-sample times in the block layout, which has one time per block.
    #[error("--time-column keeps per-sample times, which the block layout cannot store; use --encoding cdr or json, or drop --time-column")]
    TimesInBlock,
    /// Per-sample times with voltages, which make a uniformly sampled log.
    #[error("--time-column with voltage columns is not supported: a log with voltages is uniformly sampled; drop --time-column, or list three columns")]
    TimesWithVoltages,
    /// A CSV without a data row.
    #[error("the CSV has no data rows")]
    NoRows,
    /// The CSV does not read.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The rows do not make a log.
    #[error(transparent)]
    Write(#[from] CsvLogError),
    /// The read-back's configuration is refused (an empty topic).
    #[error(transparent)]
    ReadConfig(LogError),
    /// The written log does not read back.
    #[error("reading the written file back")]
    ReadBack(#[source] LogError),
    /// The written log has no current channel.
    #[error("the written file has no current channel (a bug)")]
    NoCurrents,
    /// Most sample spacings are gaps: the rate given is not the one the times have.
    #[error("--sample-rate-hz {} disagrees with the time column, whose times give {} Hz over the file: give the rate the times have ({reason})", crate::error::shown(given_hz), crate::error::shown(measured_hz))]
    RateNotTimes {
        /// The rate given (Hz).
        given_hz: f64,
        /// The rate of the times over the file (Hz, to 1 mHz).
        measured_hz: f64,
        /// What the read-back found.
        reason: String,
    },
    /// The read-back refuses the samples.
    #[error("the samples do not form a usable log: {reason}")]
    Unusable {
        /// What the read-back found.
        reason: String,
    },
    /// The rate given disagrees with the time column by more than 1 %.
    #[error("--sample-rate-hz disagrees with the time column: {0}")]
    DeclaredRate(Warning),
    /// Writing the log checked in memory to the output failed.
    #[error("writing the output")]
    Output(#[source] std::io::Error),
}

/// Reads the CSV `input` and writes its samples as a log into `out`, checked by reading it
/// back (see the module's documentation); the caller commits `out` on success. The same as
/// [`Import::new`] then [`Import::write`].
///
/// # Errors
/// The CSV's ([`CsvError`]), the writer's ([`CsvLogError`]), and the refusals of
/// [`ImportError`]: options that cannot go together, and a log the read-back refuses
/// (its reason kept) or whose rate the time column contradicts.
pub fn import<R: Read>(
    input: R,
    out: &mut AtomicFile,
    config: &ImportConfig,
) -> Result<ImportSummary, ImportError> {
    Import::new(input, config)?.write(out)
}

/// An import in two steps, so that a caller opens its output only once the options and the
/// CSV's header are known to be good: [`Import::new`] checks the options and reads the
/// header, [`Import::write`] streams the rows into the output and reads the log back.
pub struct Import<'a, R: Read> {
    rows: CsvReader<R>,
    config: &'a ImportConfig,
    store_voltages: bool,
}

impl<R: Read> std::fmt::Debug for Import<'_, R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Import")
            .field("rows", &self.rows)
            .field("config", self.config)
            .field("store_voltages", &self.store_voltages)
            .finish()
    }
}

impl<'a, R: Read> Import<'a, R> {
    /// Checks the options against each other and reads the CSV's header (see
    /// [`CsvReader::new`]).
    ///
    /// # Errors
    /// [`ImportError::TimesInBlock`], [`ImportError::TimesWithVoltages`], and the CSV's.
    pub fn new(input: R, config: &'a ImportConfig) -> Result<Self, ImportError> {
        let csv = &config.csv;
        let layout = config.writer.layout;
        if csv.time_column.is_some() && layout == Layout::Block {
            return Err(ImportError::TimesInBlock);
        }
        let rows = CsvReader::new(input, csv)?;
        // Voltages go into the log when the layout can hold them (one CDR message per
        // sample).
        let store_voltages = rows.has_voltages() && layout == Layout::Cdr;
        if store_voltages && csv.time_column.is_some() {
            return Err(ImportError::TimesWithVoltages);
        }
        Ok(Self {
            rows,
            config,
            store_voltages,
        })
    }

    /// Streams the rows into `out` and reads the log back; the caller commits `out` on
    /// success.
    ///
    /// # Errors
    /// See [`import`].
    pub fn write(self, out: &mut AtomicFile) -> Result<ImportSummary, ImportError> {
        let Self {
            mut rows,
            config,
            store_voltages,
        } = self;
        let csv = &config.csv;
        let layout = config.writer.layout;
        let writer = WriterConfig {
            voltages: store_voltages,
            ..config.writer.clone()
        };
        // A pipe or stdout cannot be read back: the file is built and checked in memory
        // first.
        let mut staged: Option<Cursor<Vec<u8>>> = out.is_direct().then(|| Cursor::new(Vec::new()));
        let first = rows.next_row()?.ok_or(ImportError::NoRows)?;
        // Integer ns times that are non-negative are kept as they are; others become
        // relative.
        let t0 = first.time_ns.unwrap_or(0);
        let start_ns = match config.start_time_ns {
            Some(s) => s,
            None if csv.time_unit == TimeUnit::Ns && t0 >= 0 => t0 as u64,
            None => 0,
        };
        let samples = {
            let sink: &mut dyn Write = match staged.as_mut() {
                Some(mem) => mem,
                None => out.file(),
            };
            let meta = provenance(config, rows.columns());
            write_rows(
                &mut rows,
                first,
                sink,
                &writer,
                config.sample_rate_hz,
                start_ns,
                t0,
                &meta,
            )?
        };
        let warnings = read_back(out, staged.as_ref(), config)?;
        if let Some(mem) = staged {
            out.file()
                .write_all(mem.get_ref())
                .map_err(ImportError::Output)?;
        }
        let mut warnings: Vec<ImportWarning> =
            warnings.into_iter().map(ImportWarning::Read).collect();
        if rows.has_voltages() && !store_voltages {
            warnings.push(ImportWarning::VoltagesNotWritten {
                columns: rows.columns()[3..].to_vec(),
                samples,
                layout,
            });
        }
        Ok(ImportSummary {
            samples,
            sample_rate_hz: config.sample_rate_hz,
            layout,
            topic: writer.topic,
            voltages: store_voltages,
            warnings,
        })
    }
}

/// Reads the written log back with the same checks users get (gaps, jitter, declared
/// rate): its warnings, or why it would be refused.
fn read_back(
    out: &AtomicFile,
    staged: Option<&Cursor<Vec<u8>>>,
    config: &ImportConfig,
) -> Result<Vec<Warning>, ImportError> {
    let check = ReadConfig {
        topic: Some(config.writer.topic.clone()),
        ..Default::default()
    }
    .check()
    .map_err(ImportError::ReadConfig)?;
    let info = match staged {
        Some(mem) => crate::inspect(Cursor::new(mem.get_ref()), &check),
        None => crate::inspect_file(out.temp_path(), &check),
    }
    .map_err(ImportError::ReadBack)?;
    let currents = info.currents.ok_or(ImportError::NoCurrents)?;
    if let Some(reason) = currents.error {
        // Most spacings "gaps": the rate given is not the one the times have.
        let t = &currents.timing;
        let span_ns = t.last_time_ns.saturating_sub(t.first_time_ns);
        if config.csv.time_column.is_some() && span_ns > 0 && 2 * t.gaps.count > t.sample_count {
            let measured_hz = (t.sample_count - 1) as f64 * 1e9 / span_ns as f64;
            return Err(ImportError::RateNotTimes {
                given_hz: config.sample_rate_hz,
                measured_hz: (measured_hz * 1e3).round() / 1e3,
                reason,
            });
        }
        return Err(ImportError::Unusable { reason });
    }
    if let Some(w) = currents
        .warnings
        .iter()
        .find(|w| matches!(w, Warning::DeclaredRateDisagrees { .. }))
    {
        return Err(ImportError::DeclaredRate(w.clone()));
    }
    Ok(currents.warnings)
}

/// Where the data came from, as the `import` Metadata record.
fn provenance(config: &ImportConfig, columns: &[String]) -> MetadataRecord {
    let mut r = MetadataRecord {
        name: "import".to_owned(),
        ..Default::default()
    };
    r.entries
        .insert("source_file".into(), config.source_name.clone());
    r.entries.insert("columns".into(), columns.join(","));
    if config.csv.scale != 1.0 {
        r.entries
            .insert("scale_a_per_unit".into(), format!("{}", config.csv.scale));
    }
    if let Some(t) = &config.csv.time_column {
        r.entries.insert("time_column".into(), t.to_string());
    }
    r.entries.insert(
        "software".into(),
        concat!("motordiag ", env!("CARGO_PKG_VERSION")).to_owned(),
    );
    r
}
