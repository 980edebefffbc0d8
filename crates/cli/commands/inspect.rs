//! `motordiag inspect`: describe any MCAP file, and the current log in it if there is one.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use motordiag_log::{Inspection, ReadConfig};

/// Arguments of `inspect`.
#[derive(Debug, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:
  motordiag inspect run.mcap
  motordiag inspect run.mcap --json | jq .currents.sample_rate_hz
  motordiag inspect rig.mcap --topic /drive/currents --fields iu,iv,iw"
)]
pub struct Args {
    /// The MCAP file to describe.
    pub file: PathBuf,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Topic of the currents (default: the one channel with the three fields).
    #[arg(long)]
    pub topic: Option<String>,
    /// Field names of phases a, b, c, comma separated.
    #[arg(long, default_value = "ia,ib,ic")]
    pub fields: String,
}

/// Runs `inspect`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let config = ReadConfig {
        topic: args.topic.clone(),
        fields: crate::pipeline::parse_fields(&args.fields)?,
        ..Default::default()
    }
    .check()?;
    let info = motordiag_log::inspect_file(&args.file, &config)
        .with_context(|| format!("inspecting {}", args.file.display()))?;
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&info)?)?;
    } else {
        crate::out::out!("{}", render(&info))?;
    }
    Ok(())
}

/// Human-readable description of an inspection.
pub fn render(info: &Inspection) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "file: {} bytes, library `{}`, profile `{}`, summary {}, {} chunk(s) [{}]",
        info.file_size_bytes,
        info.library,
        info.profile,
        if info.has_summary { "yes" } else { "no" },
        info.chunk_count,
        info.compressions.join(", ")
    );
    let _ = writeln!(s, "messages: {}", info.message_count);
    let _ = writeln!(s, "schemas: {}", info.schemas.len());
    for sc in &info.schemas {
        let _ = writeln!(
            s,
            "  [{}] {} ({}, {} bytes)",
            sc.id, sc.name, sc.encoding, sc.size_bytes
        );
    }
    let _ = writeln!(s, "channels: {}", info.channels.len());
    for c in &info.channels {
        let span = match (c.first_log_time_ns, c.last_log_time_ns) {
            (Some(a), Some(b)) => format!(", log time {a} .. {b} ns"),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "  [{}] {}: {} message(s), schema {} ({}), encoding {}{span}",
            c.id,
            c.topic,
            c.message_count,
            c.schema_name.as_deref().unwrap_or("-"),
            c.schema_encoding.as_deref().unwrap_or("none"),
            c.message_encoding,
        );
        for (k, v) in &c.metadata {
            let _ = writeln!(s, "      {k} = {v}");
        }
    }
    let _ = writeln!(s, "metadata records: {}", info.metadata.len());
    for m in &info.metadata {
        let _ = writeln!(s, "  {}", m.name);
        for (k, v) in &m.entries {
            let _ = writeln!(s, "      {k} = {v}");
        }
    }
    let _ = writeln!(s, "attachments: {}", info.attachments.len());
    for a in &info.attachments {
        let _ = writeln!(
            s,
            "  {} ({}, {} bytes, log time {} ns)",
            a.name, a.media_type, a.size_bytes, a.log_time_ns
        );
    }
    match &info.currents {
        None => {
            let _ = writeln!(s, "currents: none");
        }
        Some(c) => {
            let _ = writeln!(
                s,
                "currents: {} ({} layout): {} sample(s) in {} message(s)",
                c.topic, c.layout, c.sample_count, c.message_count
            );
            if c.has_voltages {
                let _ = writeln!(s, "  with phase voltages va, vb, vc");
            }
            if let (Some(fs), Some(d)) = (c.sample_rate_hz, c.duration_s) {
                let _ = writeln!(s, "  sample rate {fs} Hz, duration {d} s");
            }
            let t = &c.timing;
            let _ = writeln!(
                s,
                "  time {} .. {} ns, jitter max {:.1} ns rms {:.2} ns, gaps {}, duplicates {}, backwards {}",
                t.first_time_ns,
                t.last_time_ns,
                t.max_jitter_ns,
                t.rms_jitter_ns,
                t.gaps.count,
                t.duplicates.count,
                t.backwards.count
            );
            for w in &c.warnings {
                let _ = writeln!(s, "  warning: {w}");
            }
        }
    }
    if info.problems.is_empty() {
        let _ = writeln!(s, "problems: none");
    } else {
        let _ = writeln!(s, "problems:");
        for p in &info.problems {
            let _ = writeln!(s, "  - {p}");
        }
    }
    s
}
