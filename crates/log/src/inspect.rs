//! A description of any MCAP file, with the currents channel when there is one.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::{Layout, MetadataRecord};
use crate::read::{self, ValidReadConfig, Warning};
use crate::scan::{self, AttachmentInfo, SchemaInfo};
use crate::source::Plain;
use crate::timing::TimingStats;
use crate::LogError;

/// One channel as found in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelInfo {
    /// Channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Schema id (0: schemaless).
    pub schema_id: u16,
    /// Schema name, when the schema is known.
    pub schema_name: Option<String>,
    /// Schema encoding, when the schema is known.
    pub schema_encoding: Option<String>,
    /// Message encoding.
    pub message_encoding: String,
    /// Channel metadata.
    pub metadata: BTreeMap<String, String>,
    /// Messages seen.
    pub message_count: u64,
    /// Log time of the first message, ns.
    pub first_log_time_ns: Option<u64>,
    /// Log time of the last message, ns.
    pub last_log_time_ns: Option<u64>,
    /// Why the channel cannot be read as three-phase currents (`None`: it can).
    pub not_currents: Option<String>,
}

/// The currents channel chosen by the reader and what its checks found.
///
/// It serialises with its warnings as sentences (the JSON of `motordiag inspect --json`),
/// which do not deserialise back into [`Warning`]s: hence `Serialize` only.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurrentsInfo {
    /// Topic.
    pub topic: String,
    /// Layout.
    pub layout: Layout,
    /// Messages on the topic.
    pub message_count: u64,
    /// Samples per phase.
    pub sample_count: u64,
    /// Sample rate, Hz (declared, or inferred from the timestamps), when known.
    pub sample_rate_hz: Option<f64>,
    /// `sample_count / sample_rate_hz`, s.
    pub duration_s: Option<f64>,
    /// Time checks.
    pub timing: TimingStats,
    /// Warnings (serialised as their `Display`, a sentence).
    #[serde(serialize_with = "sentences")]
    pub warnings: Vec<Warning>,
    /// The error a read of this channel would give, if any.
    pub error: Option<String>,
    /// Whether the messages also carry the phase voltages `va, vb, vc`.
    pub has_voltages: bool,
}

/// What [`inspect`] reports about a file (`Serialize` only, as [`CurrentsInfo`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// Bytes read.
    pub file_size_bytes: u64,
    /// Header profile (e.g. `ros2`, often empty).
    pub profile: String,
    /// Header library (the writer's name).
    pub library: String,
    /// Schemas.
    pub schemas: Vec<SchemaInfo>,
    /// Channels.
    pub channels: Vec<ChannelInfo>,
    /// Messages in the file.
    pub message_count: u64,
    /// Chunks listed in the summary's chunk indexes.
    pub chunk_count: u64,
    /// Chunk compressions found (`zstd`, `lz4`, `none`).
    pub compressions: Vec<String>,
    /// Whether the file has a summary section.
    pub has_summary: bool,
    /// Metadata records.
    pub metadata: Vec<MetadataRecord>,
    /// Attachments.
    pub attachments: Vec<AttachmentInfo>,
    /// The currents channel, if one was found.
    pub currents: Option<CurrentsInfo>,
    /// Problems found, as sentences (also "no current channel", which is not an error for
    /// inspection).
    pub problems: Vec<String>,
}

/// Serialises warnings as their sentences.
fn sentences<S: serde::Serializer>(warnings: &[Warning], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(warnings.iter().map(ToString::to_string))
}

/// Describes any readable MCAP stream in one pass (samples are checked, not kept).
///
/// Errors only when the file itself cannot be read (not MCAP, truncated, corrupt); a valid
/// file without currents gives `Ok` with a problem saying so.
pub fn inspect<R: Read>(input: R, config: &ValidReadConfig) -> Result<Inspection, LogError> {
    let mut scan = scan::scan(
        Plain(input),
        config,
        scan::Mode::Check,
        Default::default(),
        |_| Ok(()),
    )?;
    let mut problems = std::mem::take(&mut scan.problems);
    if scan.orphan_messages > 0 {
        problems.push(format!(
            "{} message(s) refer to channels that are not defined",
            scan.orphan_messages
        ));
    }
    let currents = match read::select(&scan, config) {
        Err(err) => {
            problems.push(err.to_string());
            None
        }
        Ok(idx) => {
            let ch = &mut scan.channels[idx];
            let topic = ch.topic.clone();
            let message_count = ch.message_count;
            ch.acc.take().map(|acc| {
                let layout = acc.decoder.layout();
                let has_voltages = acc.data.volt.is_some();
                let sample_count = acc.data.count;
                let timing_copy = acc.data.timing.clone().finish();
                match read::finish(acc, &topic, config) {
                    Ok(done) => CurrentsInfo {
                        topic,
                        layout,
                        message_count,
                        sample_count,
                        sample_rate_hz: Some(done.rate_hz),
                        duration_s: Some(sample_count as f64 / done.rate_hz),
                        timing: done.timing,
                        warnings: done.warnings,
                        error: None,
                        has_voltages,
                    },
                    Err(err) => {
                        problems.push(err.to_string());
                        CurrentsInfo {
                            topic,
                            layout,
                            message_count,
                            sample_count,
                            sample_rate_hz: None,
                            duration_s: None,
                            timing: timing_copy,
                            warnings: Vec::new(),
                            error: Some(err.to_string()),
                            has_voltages,
                        }
                    }
                }
            })
        }
    };
    let schema_of = |id: u16| scan.schemas.iter().find(|s| s.id == id);
    let channels = scan
        .channels
        .iter()
        .map(|c| ChannelInfo {
            id: c.id,
            topic: c.topic.clone(),
            schema_id: c.schema_id,
            schema_name: schema_of(c.schema_id).map(|s| s.name.clone()),
            schema_encoding: schema_of(c.schema_id).map(|s| s.encoding.clone()),
            message_encoding: c.message_encoding.clone(),
            metadata: c.metadata.clone(),
            message_count: c.message_count,
            first_log_time_ns: c.first_log_time_ns,
            last_log_time_ns: c.last_log_time_ns,
            not_currents: c.decoder.clone().err(),
        })
        .collect();
    Ok(Inspection {
        file_size_bytes: scan.file_size_bytes,
        profile: scan.profile.clone().unwrap_or_default(),
        library: scan.library.clone().unwrap_or_default(),
        schemas: scan.schemas.clone(),
        channels,
        message_count: scan.message_count,
        chunk_count: scan.chunk_count,
        compressions: scan.compressions.clone(),
        has_summary: scan.has_summary,
        metadata: scan.metadata.clone(),
        attachments: scan.attachments.clone(),
        currents,
        problems,
    })
}

/// Opens `path` and describes it with [`inspect`].
pub fn inspect_file(path: &Path, config: &ValidReadConfig) -> Result<Inspection, LogError> {
    motordiag_output::check_input_file(path)?;
    let file = File::open(path).map_err(|e| LogError::io("opening the MCAP file", e))?;
    inspect(BufReader::with_capacity(1 << 20, file), config)
}
