//! CSV from oscilloscopes and DAQs: phase currents (and optionally voltages) in columns.
//!
//! [`CsvReader`] streams the rows of any reader (a file, standard input); [`read_csv`]
//! keeps them all. What real instruments write is handled explicitly, never guessed
//! silently:
//!
//! * instrument headers above the data: [`CsvConfig::skip_rows`] raw lines are skipped;
//! * the delimiter, `,` `;` or tab, is [detected](detect_delimiter) from the first row
//!   unless given;
//! * a header row naming the columns, or none ([`CsvConfig::has_header`] `false`): then the
//!   column list names the file's columns in order;
//! * columns by name or by 1-based index ([`Column`]), three currents and optionally three
//!   voltages;
//! * [`CsvConfig::scale`] amperes per unit for clamp or shunt outputs (volts, millivolts).
//!
//! Every data row becomes one sample: a cell that is not a finite number, a row of another
//! length or a blank line between rows is an error with its line number (counted in the
//! file, skipped rows included). A first row of numbers where a header is expected is an
//! error that suggests reading without a header.
//!
//! [`write_rows`] streams the rows into a log; [`import`] does that into an output file and
//! reads the log back with the reader's checks, refusing what a later read would refuse
//! (`motordiag import`).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Cursor, Read};

mod import;

pub use import::{import, Import, ImportConfig, ImportError, ImportSummary, ImportWarning};

/// Where a column is: its header name, or its 1-based position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Column {
    /// The header cell naming it (without a header: just a label, see [`CsvConfig::columns`]).
    Name(String),
    /// Its position, 1 for the first column.
    Index(usize),
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Name(n) => f.write_str(n),
            Column::Index(i) => write!(f, "{i}"),
        }
    }
}

impl Column {
    /// A number is a 1-based index, anything else a name.
    pub fn parse(s: &str) -> Self {
        match s.trim().parse::<usize>() {
            Ok(i) => Column::Index(i),
            Err(_) => Column::Name(s.trim().to_owned()),
        }
    }
}

/// Unit of a time column.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds.
    #[default]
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

/// How to read a CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvConfig {
    /// Columns of `ia, ib, ic` and optionally `va, vb, vc`, in that order (3 or 6 entries).
    /// With a header, a name is looked up in it; without one, entry `k` names the file's
    /// column `k` (so `ia,ib,ic` reads the first three), and when the entries are the phase
    /// names themselves in another order they say which column holds which phase (`ib,ic,ia`:
    /// the first column is ib). An index is a 1-based position either way.
    pub columns: Vec<Column>,
    /// The column of sample times, if any (without a header: by index only).
    pub time_column: Option<Column>,
    /// Unit of the time column.
    pub time_unit: TimeUnit,
    /// Field delimiter; `None` detects `,` `;` or tab from the first row.
    pub delimiter: Option<u8>,
    /// Whether the first row (after the skipped ones) names the columns.
    pub has_header: bool,
    /// Raw lines skipped before the header or the data (instrument preambles).
    pub skip_rows: usize,
    /// Amperes per unit of the current columns (1 for columns in amperes; e.g. 10 for a
    /// 100 mV/A clamp logged in volts). Voltages are not scaled.
    pub scale: f64,
}

impl Default for CsvConfig {
    fn default() -> Self {
        Self {
            columns: ["ia", "ib", "ic"]
                .map(|s| Column::Name(s.to_owned()))
                .to_vec(),
            time_column: None,
            time_unit: TimeUnit::S,
            delimiter: None,
            has_header: true,
            skip_rows: 0,
            scale: 1.0,
        }
    }
}

/// Parses a column list such as `ia,ib,ic`, `2,3,4` or `ia,ib,ic,va,vb,vc`.
pub fn parse_columns(s: &str) -> Result<Vec<Column>, CsvError> {
    let cols: Vec<Column> = s.split(',').map(Column::parse).collect();
    if cols.len() != 3 && cols.len() != 6 {
        return Err(CsvError::ColumnCount {
            given: s.to_owned(),
            count: cols.len(),
        });
    }
    for (i, c) in cols.iter().enumerate() {
        if matches!(c, Column::Name(n) if n.trim().parse::<f64>().is_ok()) {
            return Err(CsvError::BadColumn {
                given: s.to_owned(),
                reason: format!(
                    "entry {} is a number but not a 1-based index (1, 2, 3, ...)",
                    i + 1
                ),
            });
        }
        if matches!(c, Column::Name(n) if n.is_empty()) || *c == Column::Index(0) {
            return Err(CsvError::BadColumn {
                given: s.to_owned(),
                reason: format!("entry {} is empty or 0 (indices start at 1)", i + 1),
            });
        }
        if cols[..i].contains(c) {
            return Err(CsvError::DuplicateColumn {
                column: format!("`{c}`"),
            });
        }
    }
    Ok(cols)
}

/// Parses a delimiter: one ASCII character, or `\t` / `tab` for a tab.
pub fn parse_delimiter(s: &str) -> Result<u8, CsvError> {
    match s {
        "\\t" | "\t" | "tab" => Ok(b'\t'),
        _ if s.len() == 1 && s.is_ascii() => Ok(s.as_bytes()[0]),
        _ => Err(CsvError::BadDelimiter {
            given: s.to_owned(),
        }),
    }
}

/// The delimiter of a first row: tab if it has one, else `;` if it has one, else `,`.
///
/// Tab and semicolon come first because a row separated by them may hold decimal commas.
pub fn detect_delimiter(first_row: &str) -> u8 {
    if first_row.contains('\t') {
        b'\t'
    } else if first_row.contains(';') {
        b';'
    } else {
        b','
    }
}

/// What can go wrong reading a CSV. Line numbers count the file's lines from 1.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// Reading the input failed.
    #[error("I/O error while reading the CSV")]
    Io(#[source] std::io::Error),
    /// Nothing to read.
    #[error("the CSV is empty{}", if *.skipped > 0 { format!(" after the {skipped} skipped row(s)") } else { String::new() })]
    Empty {
        /// Rows skipped before finding nothing.
        skipped: usize,
    },
    /// A header, then nothing.
    #[error("the CSV has a header but no data rows")]
    NoDataRows,
    /// A row of numbers where the header should be.
    #[error("line {line} should name the columns but holds numbers (`{row}`); if the CSV has no header, read it without one (--no-header) and name its columns in order (--columns ia,ib,ic)")]
    NumericHeader {
        /// Its line.
        line: u64,
        /// The row as read.
        row: String,
    },
    /// A named column is not in the header.
    #[error("the CSV has no column `{name}`; its columns: {}", .available.join(", "))]
    MissingColumn {
        /// The name asked for.
        name: String,
        /// The header's names.
        available: Vec<String>,
    },
    /// A column index beyond the row.
    #[error("column {index} does not exist: the CSV has {columns} column(s)")]
    IndexOutOfRange {
        /// The 1-based index asked for.
        index: usize,
        /// Columns in the CSV.
        columns: usize,
    },
    /// One column given twice.
    #[error("column {column} is given twice; each phase needs its own column")]
    DuplicateColumn {
        /// The repeated column, as given in backquotes (both spellings for a name and an
        /// index of one column).
        column: String,
    },
    /// Not 3 or 6 columns.
    #[error("`{given}` lists {count} column(s); give 3 (ia,ib,ic) or 6 (ia,ib,ic,va,vb,vc)")]
    ColumnCount {
        /// The list as given.
        given: String,
        /// Its entries.
        count: usize,
    },
    /// An entry of the column list is unusable.
    #[error("column list `{given}`: {reason}")]
    BadColumn {
        /// The list as given.
        given: String,
        /// What is wrong.
        reason: String,
    },
    /// A named time column without a header to find it in.
    #[error("the time column `{name}` cannot be found without a header; give its 1-based index")]
    TimeColumnNeedsHeader {
        /// The name given.
        name: String,
    },
    /// The delimiter is not one ASCII character.
    #[error("the delimiter must be one ASCII character (or \\t), got `{given}`")]
    BadDelimiter {
        /// As given.
        given: String,
    },
    /// The scale is not a finite non-zero number.
    #[error("the scale must be a finite, non-zero number of amperes per unit, got {scale}")]
    BadScale {
        /// As given.
        scale: f64,
    },
    /// A cell is not a number.
    #[error("line {line}, column `{column}`: `{cell}` is not a number")]
    NotANumber {
        /// Its line.
        line: u64,
        /// The column, as named.
        column: String,
        /// The cell.
        cell: String,
    },
    /// A cell is NaN or infinite.
    #[error("line {line}, column `{column}`: {value} is not a finite value; fix or cut the rows with missing data")]
    NotFinite {
        /// Its line.
        line: u64,
        /// The column, as named.
        column: String,
        /// The value.
        value: f64,
    },
    /// A time cell is not a time.
    #[error("line {line}, time column: `{cell}` is not a time in the given unit")]
    BadTime {
        /// Its line.
        line: u64,
        /// The cell.
        cell: String,
    },
    /// A row has another number of fields than the first.
    #[error("line {line}: the row has {got} field(s) where the first row has {expected}")]
    RowLength {
        /// Its line.
        line: u64,
        /// Fields of the first row.
        expected: u64,
        /// Fields of this one.
        got: u64,
    },
    /// A blank line between data rows (a lost sample?).
    #[error("line {line} is blank, between data rows; remove it if no sample is missing there")]
    BlankLine {
        /// Its line.
        line: u64,
    },
    /// The CSV parser failed otherwise (bad quoting, invalid UTF-8).
    #[error("line {line} of the CSV cannot be parsed")]
    Parse {
        /// Its line (or the last line read).
        line: u64,
        /// The parser's reason.
        #[source]
        source: ::csv::Error,
    },
}

/// One data row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvRow {
    /// Its line in the file (from 1).
    pub line: u64,
    /// `ia, ib, ic`, A (scaled).
    pub currents: [f64; 3],
    /// `va, vb, vc` as in the file, when six columns are read.
    pub voltages: Option<[f64; 3]>,
    /// The time cell in ns, when there is a time column.
    pub time_ns: Option<i128>,
}

type Input<R> = BlankWatch<std::io::Chain<Cursor<Vec<u8>>, BufReader<R>>>;

/// Passes bytes through and notes the first blank line that has a non-blank line after it
/// (the CSV parser skips blank lines without a trace).
struct BlankWatch<R> {
    inner: R,
    /// Current line, from 1.
    line: u64,
    /// Whether the current line holds only whitespace so far.
    line_blank: bool,
    /// First blank line of the current run of blank lines.
    pending: Option<u64>,
    /// First blank line followed by a non-blank one.
    found: Option<u64>,
}

impl<R: Read> Read for BlankWatch<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if self.found.is_none() {
            for &b in &buf[..n] {
                match b {
                    b'\n' => {
                        if self.line_blank {
                            self.pending.get_or_insert(self.line);
                        }
                        self.line += 1;
                        self.line_blank = true;
                    }
                    b' ' | b'\t' | b'\r' => {}
                    _ => {
                        if self.line_blank {
                            if let Some(p) = self.pending.take() {
                                self.found = Some(p);
                                break;
                            }
                        }
                        self.line_blank = false;
                    }
                }
            }
        }
        Ok(n)
    }
}

/// Streams the rows of a CSV (see the module docs).
pub struct CsvReader<R: Read> {
    inner: ::csv::Reader<Input<R>>,
    cols: Vec<usize>,
    names: Vec<String>,
    time: Option<usize>,
    unit: TimeUnit,
    scale: f64,
    delimiter: u8,
    /// Lines before the csv reader's line 1.
    line_offset: u64,
    last_line: u64,
    record: ::csv::StringRecord,
    first: Option<CsvRow>,
    rows: u64,
    /// Fields per row (the header's, or the first data row's).
    width: u64,
}

impl<R: Read> std::fmt::Debug for CsvReader<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvReader")
            .field("columns", &self.names)
            .field("delimiter", &(self.delimiter as char))
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

/// The checks of a configuration before anything is read: a finite, non-zero scale and 3
/// or 6 columns.
fn check_config(config: &CsvConfig) -> Result<(), CsvError> {
    if !config.scale.is_finite() || config.scale == 0.0 {
        return Err(CsvError::BadScale {
            scale: config.scale,
        });
    }
    if config.columns.len() != 3 && config.columns.len() != 6 {
        let given: Vec<String> = config.columns.iter().map(ToString::to_string).collect();
        return Err(CsvError::ColumnCount {
            given: given.join(","),
            count: config.columns.len(),
        });
    }
    Ok(())
}

/// Skips the preamble (`skip_rows`) and the blank lines after it; returns the input, the
/// first row (which decides the delimiter; it is handed back to the parser) and the blank
/// lines skipped.
fn first_row<R: Read>(
    input: R,
    config: &CsvConfig,
) -> Result<(BufReader<R>, Vec<u8>, u64), CsvError> {
    let mut input = BufReader::with_capacity(1 << 16, input);
    let mut line = Vec::new();
    for _ in 0..config.skip_rows {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(CsvError::Io)? == 0 {
            return Err(CsvError::Empty {
                skipped: config.skip_rows,
            });
        }
    }
    let mut first = Vec::new();
    let mut blank_lines = 0u64;
    loop {
        first.clear();
        if input.read_until(b'\n', &mut first).map_err(CsvError::Io)? == 0 {
            return Err(CsvError::Empty {
                skipped: config.skip_rows,
            });
        }
        if !first.iter().all(u8::is_ascii_whitespace) {
            break;
        }
        blank_lines += 1;
    }
    Ok((input, first, blank_lines))
}

/// The CSV parser on the first row and the rest of the input, watched for blank lines.
fn parser<R: Read>(first: Vec<u8>, input: BufReader<R>, delimiter: u8) -> ::csv::Reader<Input<R>> {
    // Rows end at `\n` (a `\r` before it is trimmed with the last cell): with the
    // parser's CRLF default, a row ended at its `\r` and the `\n` was counted with the
    // next, so every line number of a CRLF file came one too low. A file of `\r` alone
    // (classic Mac) keeps the default, which reads it.
    let cr_only = first.windows(2).any(|w| w[0] == b'\r' && w[1] != b'\n');
    let terminator = if cr_only {
        ::csv::Terminator::CRLF
    } else {
        ::csv::Terminator::Any(b'\n')
    };
    ::csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .terminator(terminator)
        .has_headers(false)
        .trim(::csv::Trim::All)
        .flexible(true)
        .from_reader(BlankWatch {
            inner: Cursor::new(first).chain(input),
            line: 1,
            line_blank: true,
            pending: None,
            found: None,
        })
}

/// Where column `c` (entry `k` of the list) is in rows of `width` fields, and its name: an
/// index within the width (named by the header or `column N`), a name in the header, or
/// without a header a name standing for its place in the list.
fn resolve_column(
    c: &Column,
    k: usize,
    header: Option<&[String]>,
    width: usize,
) -> Result<(usize, String), CsvError> {
    match (c, header) {
        (Column::Index(i), _) => {
            if *i == 0 || *i > width {
                return Err(CsvError::IndexOutOfRange {
                    index: *i,
                    columns: width,
                });
            }
            let name = header.map_or_else(|| format!("column {i}"), |h| h[i - 1].clone());
            Ok((i - 1, name))
        }
        (Column::Name(n), Some(h)) => h
            .iter()
            .position(|x| x == n)
            .map(|p| (p, n.clone()))
            .ok_or_else(|| CsvError::MissingColumn {
                name: n.clone(),
                available: h.to_vec(),
            }),
        (Column::Name(n), None) => {
            if k >= width {
                return Err(CsvError::IndexOutOfRange {
                    index: k + 1,
                    columns: width,
                });
            }
            Ok((k, n.clone()))
        }
    }
}

/// The field of each configured column and its name, in the order of
/// [`CsvConfig::columns`], each field at most once.
fn resolve_columns(
    config: &CsvConfig,
    header: Option<&[String]>,
    width: usize,
) -> Result<(Vec<usize>, Vec<String>), CsvError> {
    // Without a header, the phase names themselves in another order say where each phase
    // is: `ib,ic,ia` is a file whose first column is ib.
    const ROLES: [&str; 6] = ["ia", "ib", "ic", "va", "vb", "vc"];
    let roles = &ROLES[..config.columns.len().min(ROLES.len())];
    let names_roles = header.is_none()
        && config.columns.len() == roles.len()
        && roles.iter().all(|r| {
            config
                .columns
                .iter()
                .filter(|c| matches!(c, Column::Name(n) if n.eq_ignore_ascii_case(r)))
                .count()
                == 1
        });
    let mut cols = Vec::new();
    let mut names = Vec::new();
    let mut seen: BTreeMap<usize, String> = BTreeMap::new();
    for (k, c) in config.columns.iter().enumerate() {
        let (idx, name) = if names_roles {
            let pos = config
                .columns
                .iter()
                .position(|c| matches!(c, Column::Name(n) if n.eq_ignore_ascii_case(roles[k])))
                .unwrap_or(k);
            resolve_column(&config.columns[pos], pos, header, width)?
        } else {
            resolve_column(c, k, header, width)?
        };
        if let Some(prev) = seen.get(&idx) {
            return Err(CsvError::DuplicateColumn {
                column: if *prev == c.to_string() {
                    format!("`{prev}`")
                } else {
                    format!("`{prev}` (also given as `{c}`)")
                },
            });
        }
        seen.insert(idx, c.to_string());
        cols.push(idx);
        names.push(name);
    }
    Ok((cols, names))
}

impl<R: Read> CsvReader<R> {
    /// Skips the preamble, reads the header (if any) and the first data row: the
    /// configuration checked (`check_config`), the first row found (`first_row`) and its
    /// delimiter, the parser set up on it (`parser`), the header read (`read_header`), the
    /// columns resolved against it (`resolve_columns`), the time column too, and the first
    /// data row parsed.
    pub fn new(input: R, config: &CsvConfig) -> Result<Self, CsvError> {
        check_config(config)?;
        let (input, first, blank_lines) = first_row(input, config)?;
        let delimiter = config
            .delimiter
            .unwrap_or_else(|| detect_delimiter(&String::from_utf8_lossy(&first)));
        let line_offset = config.skip_rows as u64 + blank_lines;
        let mut record = ::csv::StringRecord::new();
        let mut this = Self {
            inner: parser(first, input, delimiter),
            cols: Vec::new(),
            names: Vec::new(),
            time: None,
            unit: config.time_unit,
            scale: config.scale,
            delimiter,
            line_offset,
            last_line: line_offset,
            record: ::csv::StringRecord::new(),
            first: None,
            rows: 0,
            width: 0,
        };
        let header = this.read_header(&mut record, config)?;
        // The first data row fixes the width that the indices are checked against.
        let has_row = this.read(&mut record)?;
        if !has_row {
            return Err(match header {
                Some(_) => CsvError::NoDataRows,
                None => CsvError::Empty {
                    skipped: config.skip_rows,
                },
            });
        }
        let width = header.as_ref().map_or(record.len(), Vec::len);
        this.width = width as u64;
        let header = header.as_deref();
        (this.cols, this.names) = resolve_columns(config, header, width)?;
        this.time = match (&config.time_column, header) {
            (None, _) => None,
            (Some(Column::Name(n)), None) => {
                return Err(CsvError::TimeColumnNeedsHeader { name: n.clone() })
            }
            (Some(c), _) => Some(resolve_column(c, usize::MAX, header, width)?.0),
        };
        this.record = record;
        let row = this.parse_current()?;
        this.first = Some(row);
        Ok(this)
    }

    /// The header row, when the configuration says there is one: refused when empty or
    /// when every cell is a number (a data row where the names should be).
    fn read_header(
        &mut self,
        record: &mut ::csv::StringRecord,
        config: &CsvConfig,
    ) -> Result<Option<Vec<String>>, CsvError> {
        if !config.has_header {
            return Ok(None);
        }
        if !self.read(record)? {
            return Err(CsvError::Empty {
                skipped: config.skip_rows,
            });
        }
        let cells: Vec<String> = record.iter().map(str::to_owned).collect();
        if cells.iter().all(|c| c.parse::<f64>().is_ok()) {
            return Err(CsvError::NumericHeader {
                line: self.last_line,
                row: cells.join(&(self.delimiter as char).to_string()),
            });
        }
        Ok(Some(cells))
    }

    /// Names of the columns read, in the order of [`CsvConfig::columns`] (header names, or
    /// the names given, or `column N`).
    pub fn columns(&self) -> &[String] {
        &self.names
    }

    /// The delimiter used (given or detected).
    pub fn delimiter(&self) -> u8 {
        self.delimiter
    }

    /// Whether the rows carry voltages.
    pub fn has_voltages(&self) -> bool {
        self.cols.len() == 6
    }

    /// Data rows handed out so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The next data row, `None` at the end (the first call always gives one).
    pub fn next_row(&mut self) -> Result<Option<CsvRow>, CsvError> {
        if let Some(row) = self.first.take() {
            self.rows += 1;
            return Ok(Some(row));
        }
        let mut record = std::mem::take(&mut self.record);
        let more = self.read(&mut record);
        self.record = record;
        if !more? {
            return Ok(None);
        }
        let row = self.parse_current()?;
        self.rows += 1;
        Ok(Some(row))
    }

    /// Reads one record; a blank line before it (or before the end) is an error.
    fn read(&mut self, record: &mut ::csv::StringRecord) -> Result<bool, CsvError> {
        let more = loop {
            let more = self
                .inner
                .read_record(record)
                .map_err(|e| self.csv_error(e))?;
            // A line of only `\r` (or blanks) at the end of a CRLF file: one empty cell,
            // skipped as the parser skips an empty line (one between rows is an error below).
            let blank = more && record.len() == 1 && record.get(0) == Some("");
            if !blank || self.inner.get_ref().found.is_some() {
                break more;
            }
        };
        // The parser reports the line of a record after blank lines as that of the first
        // blank line; records before the first blank line have their true lines.
        let reported = record.position().map_or(0, |p| p.line());
        if let Some(blank) = self.inner.get_ref().found {
            if !more || reported >= blank {
                return Err(CsvError::BlankLine {
                    line: self.line_offset + blank,
                });
            }
        }
        if !more {
            return Ok(false);
        }
        self.last_line = self.line_offset + reported;
        Ok(true)
    }

    fn csv_error(&self, e: ::csv::Error) -> CsvError {
        let line = e
            .position()
            .map_or(self.last_line + 1, |p| self.line_offset + p.line());
        CsvError::Parse { line, source: e }
    }

    fn parse_current(&self) -> Result<CsvRow, CsvError> {
        let r = &self.record;
        let line = self.last_line;
        let expected = self.width;
        if r.len() as u64 != expected {
            return Err(CsvError::RowLength {
                line,
                expected,
                got: r.len() as u64,
            });
        }
        let mut v = [0.0; 6];
        for (k, &c) in self.cols.iter().enumerate() {
            let cell = r.get(c).unwrap_or("");
            let x: f64 = cell.parse().map_err(|_| CsvError::NotANumber {
                line,
                column: self.names[k].clone(),
                cell: cell.to_owned(),
            })?;
            if !x.is_finite() {
                return Err(CsvError::NotFinite {
                    line,
                    column: self.names[k].clone(),
                    value: x,
                });
            }
            v[k] = if k < 3 { x * self.scale } else { x };
        }
        let time_ns = match self.time {
            None => None,
            Some(tc) => {
                let cell = r.get(tc).unwrap_or("");
                Some(
                    parse_time_ns(cell, self.unit).ok_or_else(|| CsvError::BadTime {
                        line,
                        cell: cell.to_owned(),
                    })?,
                )
            }
        };
        Ok(CsvRow {
            line,
            currents: [v[0], v[1], v[2]],
            voltages: (self.cols.len() == 6).then_some([v[3], v[4], v[5]]),
            time_ns,
        })
    }
}

/// Parses a time cell into ns (i128, so that times before the epoch or a negative start
/// work); integer nanoseconds are exact.
fn parse_time_ns(cell: &str, unit: TimeUnit) -> Option<i128> {
    if unit == TimeUnit::Ns {
        if let Ok(t) = cell.parse::<i128>() {
            return Some(t);
        }
    }
    let v: f64 = cell.parse().ok()?;
    let ns = (v * unit.ns_per_unit()).round();
    if !ns.is_finite() || ns.abs() > 1.8e19 {
        return None;
    }
    Some(ns as i128)
}

/// A whole CSV in memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvData {
    /// Phase currents, A.
    pub ia: Vec<f64>,
    /// Phase b.
    pub ib: Vec<f64>,
    /// Phase c.
    pub ic: Vec<f64>,
    /// `va, vb, vc`, when six columns were read.
    pub voltages: Option<[Vec<f64>; 3]>,
    /// Sample times, ns, when there is a time column.
    pub time_ns: Option<Vec<i128>>,
    /// Names of the columns read (see [`CsvReader::columns`]).
    pub columns: Vec<String>,
}

/// Reads every row of a CSV (see [`CsvReader`] to stream instead).
pub fn read_csv<R: Read>(input: R, config: &CsvConfig) -> Result<CsvData, CsvError> {
    let mut r = CsvReader::new(input, config)?;
    let mut d = CsvData {
        voltages: r.has_voltages().then(Default::default),
        time_ns: config.time_column.as_ref().map(|_| Vec::new()),
        columns: r.columns().to_vec(),
        ..Default::default()
    };
    while let Some(row) = r.next_row()? {
        d.ia.push(row.currents[0]);
        d.ib.push(row.currents[1]);
        d.ic.push(row.currents[2]);
        if let (Some(v), Some(x)) = (d.voltages.as_mut(), row.voltages) {
            for (col, value) in v.iter_mut().zip(x) {
                col.push(value);
            }
        }
        if let (Some(t), Some(x)) = (d.time_ns.as_mut(), row.time_ns) {
            t.push(x);
        }
    }
    Ok(d)
}

/// What can go wrong turning CSV rows into a log ([`write_rows`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvLogError {
    /// A row does not read.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The log writer refused the samples.
    #[error(transparent)]
    Log(#[from] crate::LogError),
    /// A row's time lies before the first row's.
    #[error("line {line}: its time is before the first row's; rows must be in time order")]
    TimeOrder {
        /// The row's line in the file.
        line: u64,
    },
    /// A row's time does not fit in u64 nanoseconds.
    #[error("line {line}: its time overflows u64 nanoseconds")]
    TimeOverflow {
        /// The row's line in the file.
        line: u64,
    },
    /// Flushing the output failed.
    #[error("writing the output")]
    Io(#[source] std::io::Error),
}

/// Writes `first` and every further row of `rows` into a log on `sink` (in batches of 64 Ki
/// samples, never all of them in memory): per-sample times from the time column when the
/// rows have one (relative to `t0`, the first row's time, from `start_ns` on), the voltages
/// when `config.voltages`, `metadata` first. Returns the samples written.
#[allow(clippy::too_many_arguments)]
pub fn write_rows<R: Read, W: std::io::Write>(
    rows: &mut CsvReader<R>,
    first: CsvRow,
    sink: W,
    config: &crate::WriterConfig,
    sample_rate_hz: f64,
    start_ns: u64,
    t0: i128,
    metadata: &crate::MetadataRecord,
) -> Result<u64, CsvLogError> {
    let buffered = std::io::BufWriter::with_capacity(1 << 20, sink);
    let mut writer = crate::CurrentWriter::new(buffered, config, sample_rate_hz, start_ns)?;
    writer.write_metadata(metadata)?;
    const BATCH: usize = 1 << 16;
    let timed = first.time_ns.is_some();
    let mut batch: [Vec<f64>; 3] = Default::default();
    let mut volts: [Vec<f64>; 3] = Default::default();
    let mut times: Vec<u64> = Vec::new();
    let mut row = Some(first);
    while let Some(r) = row {
        for (b, v) in batch.iter_mut().zip(r.currents) {
            b.push(v);
        }
        if let (true, Some(v)) = (config.voltages, r.voltages) {
            for (b, x) in volts.iter_mut().zip(v) {
                b.push(x);
            }
        }
        if let Some(t) = r.time_ns {
            let rel = u64::try_from(t - t0).map_err(|_| CsvLogError::TimeOrder { line: r.line })?;
            times.push(
                start_ns
                    .checked_add(rel)
                    .ok_or(CsvLogError::TimeOverflow { line: r.line })?,
            );
        }
        row = rows.next_row()?;
        if batch[0].len() >= BATCH || row.is_none() {
            if config.voltages {
                let [va, vb, vc] = &volts;
                writer.push_with_voltages(&batch[0], &batch[1], &batch[2], va, vb, vc)?;
            } else if timed {
                writer.push_timed(&times, &batch[0], &batch[1], &batch[2])?;
            } else {
                writer.push(&batch[0], &batch[1], &batch[2])?;
            }
            for b in batch.iter_mut().chain(volts.iter_mut()) {
                b.clear();
            }
            times.clear();
        }
    }
    let (mut buffered, stats) = writer.finish()?;
    std::io::Write::flush(&mut buffered).map_err(CsvLogError::Io)?;
    Ok(stats.samples)
}

/// Writes the batches of a streaming read ([`stream_currents`](crate::stream_currents)) as
/// CSV: a header `time_ns,ia,ib,ic`, with `,va,vb,vc` after it when the log has phase
/// voltages ([`SampleBatch::voltages`](crate::SampleBatch::voltages)), then one row per
/// sample, the times as integer nanoseconds and every value in the shortest form that parses
/// back to the same f64 (Rust's `{}`). `import --time-column time_ns --time-unit ns` (or
/// `--columns ia,ib,ic,va,vb,vc` without the time column) reads it back.
#[derive(Debug)]
pub struct BatchCsvWriter<W: std::io::Write> {
    out: W,
    line: String,
    header: bool,
}

impl<W: std::io::Write> BatchCsvWriter<W> {
    /// A writer onto `out` (buffer it: rows are written one at a time).
    pub fn new(out: W) -> Self {
        Self {
            out,
            line: String::with_capacity(160),
            header: false,
        }
    }

    /// Appends the rows of `batch`, after the header when it is the first batch.
    pub fn write(&mut self, batch: &crate::SampleBatch<'_>) -> std::io::Result<()> {
        use std::fmt::Write as _;
        if !self.header {
            self.write_header(batch.voltages.is_some())?;
        }
        for i in 0..batch.time_ns.len() {
            self.line.clear();
            let _ = write!(
                self.line,
                "{},{},{},{}",
                batch.time_ns[i], batch.ia[i], batch.ib[i], batch.ic[i]
            );
            if let Some([va, vb, vc]) = batch.voltages {
                let _ = write!(self.line, ",{},{},{}", va[i], vb[i], vc[i]);
            }
            self.line.push('\n');
            self.out.write_all(self.line.as_bytes())?;
        }
        Ok(())
    }

    /// Writes the header if no batch came, flushes, and returns the output.
    pub fn finish(mut self) -> std::io::Result<W> {
        if !self.header {
            self.write_header(false)?;
        }
        self.out.flush()?;
        Ok(self.out)
    }

    fn write_header(&mut self, voltages: bool) -> std::io::Result<()> {
        self.header = true;
        let head: &[u8] = if voltages {
            b"time_ns,ia,ib,ic,va,vb,vc\n"
        } else {
            b"time_ns,ia,ib,ic\n"
        };
        self.out.write_all(head)
    }
}
