//! The MCAP conformance suite: `inspect` of every `X.mcap` agrees with upstream's expected
//! records in `X.json` (see the suite's README): header, schemas, channels, messages per
//! channel with their first and last log times, metadata, attachments, chunk indexes and
//! whether there is a summary; and it finds no problem other than the absent currents.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use motordiag_log::{inspect_file, Inspection, ReadConfig};
use serde_json::Value;

/// The suite's folder: `$MCAP_CONFORMANCE_DIR`, or `shared/mcap-conformance` beside the
/// repository (`../../../shared` from this crate, as CI lays it out).
pub fn conformance_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MCAP_CONFORMANCE_DIR") {
        return Some(PathBuf::from(dir));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mcap-conformance");
    dir.is_dir().then_some(dir)
}

/// A channel: id, topic, schema id, message encoding, metadata.
type ChannelRow = (u16, String, u16, String, BTreeMap<String, String>);

/// What the expected records say, in the shape of an [`Inspection`].
#[derive(Debug, Default, PartialEq)]
struct Expected {
    profile: String,
    library: String,
    /// id → (name, encoding, data size).
    schemas: Vec<(u16, String, String, u64)>,
    channels: Vec<ChannelRow>,
    /// channel id → (count, first log time, last log time).
    messages: BTreeMap<u16, (u64, u64, u64)>,
    message_count: u64,
    chunk_indexes: u64,
    has_summary: bool,
    metadata: Vec<(String, BTreeMap<String, String>)>,
    /// (name, media type, size, log time).
    attachments: Vec<(String, String, u64, u64)>,
}

fn fields(r: &Value) -> BTreeMap<String, Value> {
    r["fields"]
        .as_array()
        .expect("fields")
        .iter()
        .map(|kv| (kv[0].as_str().expect("key").to_owned(), kv[1].clone()))
        .collect()
}

fn num(v: &Value) -> u64 {
    v.as_str()
        .expect("number as string")
        .parse()
        .expect("number")
}

fn text(v: &Value) -> String {
    v.as_str().expect("string").to_owned()
}

fn map(v: &Value) -> BTreeMap<String, String> {
    v.as_object()
        .expect("map")
        .iter()
        .map(|(k, v)| (k.clone(), text(v)))
        .collect()
}

fn expected(json: &Value) -> Expected {
    let mut e = Expected::default();
    for r in json["records"].as_array().expect("records") {
        let f = fields(r);
        match r["type"].as_str().expect("type") {
            "Header" => {
                e.profile = text(&f["profile"]);
                e.library = text(&f["library"]);
            }
            "Schema" => {
                let id = num(&f["id"]) as u16;
                if !e.schemas.iter().any(|s| s.0 == id) {
                    let size = f["data"].as_array().expect("data").len() as u64;
                    e.schemas
                        .push((id, text(&f["name"]), text(&f["encoding"]), size));
                }
            }
            "Channel" => {
                let id = num(&f["id"]) as u16;
                if !e.channels.iter().any(|c| c.0 == id) {
                    e.channels.push((
                        id,
                        text(&f["topic"]),
                        num(&f["schema_id"]) as u16,
                        text(&f["message_encoding"]),
                        map(&f["metadata"]),
                    ));
                }
            }
            "Message" => {
                let t = num(&f["log_time"]);
                let m = e
                    .messages
                    .entry(num(&f["channel_id"]) as u16)
                    .or_insert((0, t, t));
                m.0 += 1;
                m.2 = t;
                e.message_count += 1;
            }
            "Metadata" => e.metadata.push((text(&f["name"]), map(&f["metadata"]))),
            "Attachment" => e.attachments.push((
                text(&f["name"]),
                text(&f["media_type"]),
                f["data"].as_array().expect("data").len() as u64,
                num(&f["log_time"]),
            )),
            "ChunkIndex" => e.chunk_indexes += 1,
            "Footer" => e.has_summary = num(&f["summary_start"]) != 0,
            _ => {}
        }
    }
    e
}

fn actual(i: &Inspection) -> Expected {
    Expected {
        profile: i.profile.clone(),
        library: i.library.clone(),
        schemas: i
            .schemas
            .iter()
            .map(|s| (s.id, s.name.clone(), s.encoding.clone(), s.size_bytes))
            .collect(),
        channels: i
            .channels
            .iter()
            .map(|c| {
                (
                    c.id,
                    c.topic.clone(),
                    c.schema_id,
                    c.message_encoding.clone(),
                    c.metadata.clone(),
                )
            })
            .collect(),
        messages: i
            .channels
            .iter()
            .filter(|c| c.message_count > 0)
            .map(|c| {
                let t = |x: Option<u64>| x.expect("a channel with messages has times");
                (
                    c.id,
                    (
                        c.message_count,
                        t(c.first_log_time_ns),
                        t(c.last_log_time_ns),
                    ),
                )
            })
            .collect(),
        message_count: i.message_count,
        chunk_indexes: i.chunk_count,
        has_summary: i.has_summary,
        metadata: i
            .metadata
            .iter()
            .map(|m| (m.name.clone(), m.entries.clone()))
            .collect(),
        attachments: i
            .attachments
            .iter()
            .map(|a| {
                (
                    a.name.clone(),
                    a.media_type.clone(),
                    a.size_bytes,
                    a.log_time_ns,
                )
            })
            .collect(),
    }
}

#[test]
fn inspect_agrees_with_the_expected_records_of_every_conformance_file() {
    let Some(dir) = conformance_dir() else {
        crate::missing_environment(&format!(
            "no MCAP conformance folder (../../../shared/mcap-conformance from {}, or $MCAP_CONFORMANCE_DIR)",
            env!("CARGO_MANIFEST_DIR")
        ));
        return;
    };
    let config = ReadConfig::default().check().expect("config");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("ls")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    paths.sort();
    let mut failures = Vec::new();
    for path in &paths {
        let name = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        let json: Value = serde_json::from_slice(
            &std::fs::read(path.with_extension("json")).expect("the X.json beside X.mcap"),
        )
        .expect("JSON");
        let want = expected(&json);
        let info = match inspect_file(path, &config) {
            Ok(i) => i,
            Err(e) => {
                failures.push(format!("{name}: inspect failed: {e}"));
                continue;
            }
        };
        let got = actual(&info);
        if got != want {
            failures.push(format!("{name}:\n  expected {want:?}\n  inspect  {got:?}"));
        }
        let other: Vec<&String> = info
            .problems
            .iter()
            .filter(|p| !p.starts_with("no three-phase current channel found"))
            .collect();
        if !other.is_empty() {
            failures.push(format!("{name}: problems {other:?}"));
        }
        if info.currents.is_some() {
            failures.push(format!("{name}: currents found in a file that has none"));
        }
    }
    let passed = paths.len() - failures.len().min(paths.len());
    eprintln!(
        "conformance: {} files, {} with a difference",
        paths.len(),
        failures.len()
    );
    assert!(
        paths.len() >= 416,
        "only {} files in {}",
        paths.len(),
        dir.display()
    );
    assert!(
        failures.is_empty(),
        "{passed} pass; differences:\n{}",
        failures.join("\n")
    );
}
