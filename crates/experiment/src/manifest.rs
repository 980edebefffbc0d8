//! `manifest.csv`: the list of logs of a dataset, with their labels, groups and conditions.
//!
//! Columns `path` and `label` are required; `group` (the unit that never straddles train and
//! test) defaults to the path. Any other column is kept as a condition key (the dataset
//! command writes `supply_hz`, `sample_rate_hz`, `load`, `fault_fraction`, `fault_resistance_ohm`, `noise_pct`,
//! `unbalance_pct`, `seed`), so that a hand-written manifest of real logs works as well as a
//! generated one. Relative paths are relative to the manifest's folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use motordiag_diagnose::ClassLabel;

use crate::error::{ManifestError, Result};
use crate::ExperimentError;

/// One log of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The log's path as written in the manifest.
    pub path: String,
    /// The class label (`healthy`, `mu5`, ...).
    pub label: String,
    /// The group (defaults to the path).
    pub group: String,
    /// Every other column, by name (empty values kept as empty strings).
    pub extra: BTreeMap<String, String>,
}

impl Entry {
    /// A condition column, `None` when absent or empty.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.extra
            .get(key)
            .map(String::as_str)
            .filter(|v| !v.is_empty())
    }
}

/// A manifest read from (or to be written to) a file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Manifest {
    /// The folder relative paths are resolved against.
    pub base: PathBuf,
    /// The extra column names, in file order.
    pub columns: Vec<String>,
    /// The logs.
    pub entries: Vec<Entry>,
}

/// The condition columns the dataset command writes, in order.
pub const CONDITION_COLUMNS: [&str; 9] = [
    "supply_hz",
    "sample_rate_hz",
    "load",
    "fault_fraction",
    "fault_resistance_ohm",
    "noise_pct",
    "unbalance_pct",
    "unbalance_angle_deg",
    "seed",
];

impl Manifest {
    /// Reads a manifest file.
    pub fn read(path: &Path) -> Result<Self> {
        motordiag_output::check_input_file(path)?;
        let text =
            std::fs::read_to_string(path).map_err(|source| ExperimentError::ReadManifest {
                path: path.to_path_buf(),
                source,
            })?;
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Self::parse(&text, base).map_err(|source| ExperimentError::ParseManifest {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Parses manifest text; `base` is the folder of relative paths.
    pub fn parse(text: &str, base: PathBuf) -> Result<Self, ManifestError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers = reader.headers().map_err(ManifestError::Header)?.clone();
        let col = |column: &'static str| {
            headers
                .iter()
                .position(|h| h == column)
                .ok_or(ManifestError::MissingColumn { column })
        };
        let path_col = col("path")?;
        let label_col = col("label")?;
        let group_col = col("group").ok();
        let columns: Vec<String> = headers
            .iter()
            .enumerate()
            .filter(|(i, _)| ![Some(path_col), Some(label_col), group_col].contains(&Some(*i)))
            .map(|(_, h)| h.to_string())
            .collect();
        let mut entries = Vec::new();
        for (line, record) in reader.records().enumerate() {
            let row = line + 2;
            let record = record.map_err(|source| ManifestError::Row { row, source })?;
            let field = |i: usize| record.get(i).unwrap_or("").to_string();
            let path = field(path_col);
            let label = field(label_col);
            if path.is_empty() || label.is_empty() {
                return Err(ManifestError::EmptyCell { row });
            }
            let group = group_col
                .map(field)
                .filter(|g| !g.is_empty())
                .unwrap_or_else(|| path.clone());
            let extra = headers
                .iter()
                .enumerate()
                .filter(|(i, _)| ![Some(path_col), Some(label_col), group_col].contains(&Some(*i)))
                .map(|(i, h)| (h.to_string(), field(i)))
                .collect();
            entries.push(Entry {
                path,
                label,
                group,
                extra,
            });
        }
        if entries.is_empty() {
            return Err(ManifestError::NoLogs);
        }
        Ok(Self {
            base,
            columns,
            entries,
        })
    }

    /// The resolved path of an entry.
    pub fn resolve(&self, entry: &Entry) -> PathBuf {
        let p = Path::new(&entry.path);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base.join(p)
        }
    }

    /// The manifest as CSV text: `path,label,group`, then the extra columns.
    pub fn to_csv(&self) -> Result<String, ManifestError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["path", "label", "group"];
        header.extend(self.columns.iter().map(String::as_str));
        w.write_record(&header).map_err(ManifestError::Write)?;
        for e in &self.entries {
            let mut row = vec![e.path.as_str(), e.label.as_str(), e.group.as_str()];
            row.extend(
                self.columns
                    .iter()
                    .map(|c| e.extra.get(c).map(String::as_str).unwrap_or("")),
            );
            w.write_record(&row).map_err(ManifestError::Write)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| ManifestError::Write(e.into_error().into()))?;
        // Written from `String` fields only, the CSV is UTF-8; an error here is the CSV
        // writer's own.
        String::from_utf8(bytes).map_err(|e| {
            ManifestError::Write(std::io::Error::new(std::io::ErrorKind::InvalidData, e).into())
        })
    }

    /// The class names in a stable order: `healthy` first, then `mu<p>` by increasing p, then
    /// any other labels alphabetically.
    pub fn class_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.entries.iter().map(|e| e.label.clone()).collect();
        // Ties of the key (`mu5`, `mu5.0`) are broken by the text, so equal labels are
        // adjacent and `dedup` removes every repeat.
        names.sort_by(|a, b| {
            class_order(a)
                .partial_cmp(&class_order(b))
                .unwrap_or(std::cmp::Ordering::Equal)
                .then_with(|| a.cmp(b))
        });
        names.dedup();
        names
    }
}

/// Sort key of a label (parsed as a [`ClassLabel`]): healthy, then faults of unnamed phase
/// by severity, then the rest alphabetically.
fn class_order(label: &str) -> (u8, f64, String) {
    match label.parse::<ClassLabel>() {
        Ok(ClassLabel::Healthy) => (0, 0.0, String::new()),
        Ok(ClassLabel::Fault {
            phase: None,
            severity_pct: Some(p),
        }) => (1, p, String::new()),
        _ => (2, 0.0, label.to_string()),
    }
}
