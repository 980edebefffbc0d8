//! `motordiag publish`: replay a current log on an MQTT broker as a gateway would.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use motordiag_log::ReadConfig;
use motordiag_watch::{Encoding, PublishOptions, Samples, Speed};

/// The frame's form on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// The binary frame, float64 samples.
    Binary,
    /// The binary frame, float32 samples.
    BinaryF32,
    /// The JSON form (for debugging).
    Json,
}

/// Arguments of `publish`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Examples:
  motordiag publish motor.mcap --topic plant/m1/currents
  motordiag publish motor.mcap --broker mqtt://10.0.0.5 --topic plant/m1/currents --speed max

Each frame (QoS 1) holds --frame-ms of samples: the binary frame of motordiag-watch (or its
JSON form), with the log's rate, the first sample's time, a sequence number from
--first-seq, and the phase voltages when the log has them. --speed 1x replays in real
time, 2x twice as fast, max as fast as the broker acknowledges.")]
pub struct Args {
    /// The MCAP current log.
    pub log: PathBuf,
    /// The broker, `mqtt://host[:port]`.
    #[arg(long, default_value = "mqtt://127.0.0.1:1883", value_name = "URL")]
    pub broker: String,
    /// The motor's currents topic.
    #[arg(long, value_name = "TOPIC")]
    pub topic: String,
    /// How fast: 1x (real time), Nx, or max.
    #[arg(long, default_value = "1x", value_parser = parse_speed, value_name = "1x|Nx|max")]
    pub speed: Speed,
    /// Milliseconds of samples per frame.
    #[arg(long, default_value_t = 100.0, value_name = "MS")]
    pub frame_ms: f64,
    /// The frame's form.
    #[arg(long, value_enum, default_value = "binary")]
    pub format: FormatArg,
    /// The first frame's sequence number (go on where an earlier replay stopped).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub first_seq: u64,
    /// The first sample's time (ns) instead of the log's.
    #[arg(long, value_name = "NS")]
    pub start_ns: Option<u64>,
    /// The MQTT client id (default: motordiag-publish-PID).
    #[arg(long)]
    pub client_id: Option<String>,
    /// A file of two lines, the broker's user and password.
    #[arg(long, value_name = "FILE")]
    pub credentials: Option<PathBuf>,
}

fn parse_speed(s: &str) -> std::result::Result<Speed, String> {
    Speed::parse(s).ok_or_else(|| format!("{s:?} is not 1x, Nx (N > 0) or max"))
}

/// Runs `publish`.
pub fn run(args: Args) -> Result<()> {
    let broker = super::watch::broker(&args.broker, args.credentials.as_deref())?;
    let cfg = ReadConfig::default().check()?;
    let read = motordiag_log::read_currents_file(&args.log, &cfg)
        .with_context(|| format!("reading {}", args.log.display()))?;
    let log = &read.log;
    let fs = log.sample_rate_hz;
    if !(args.frame_ms.is_finite() && args.frame_ms > 0.0) {
        anyhow::bail!("--frame-ms {}: not a positive number", args.frame_ms);
    }
    let frame_samples = ((args.frame_ms * 1e-3 * fs).round() as usize).max(1);
    let opts = PublishOptions {
        broker,
        client_id: args
            .client_id
            .clone()
            .unwrap_or_else(|| format!("motordiag-publish-{}", std::process::id())),
        topic: args.topic.clone(),
        encoding: match args.format {
            FormatArg::Binary => Encoding::BinaryF64,
            FormatArg::BinaryF32 => Encoding::BinaryF32,
            FormatArg::Json => Encoding::Json,
        },
        frame_samples,
        speed: args.speed,
        first_seq: args.first_seq,
        ack_timeout: Duration::from_secs(60),
    };
    let samples = Samples {
        sample_rate_hz: fs,
        t0_ns: args.start_ns.unwrap_or(log.start_time_ns),
        ia: &log.ia,
        ib: &log.ib,
        ic: &log.ic,
        voltages: read
            .voltages
            .as_ref()
            .map(|[a, b, c]| [a.as_slice(), b.as_slice(), c.as_slice()]),
    };
    let report = motordiag_watch::publish_samples(samples, &opts)
        .with_context(|| format!("publishing {} to {}", args.log.display(), args.topic))?;
    eprintln!(
        "published {} frames ({} samples, {} bytes) to {} in {:.2} s",
        report.frames, report.samples, report.bytes, args.topic, report.elapsed_s
    );
    Ok(())
}
