//! `motordiag watch`: the monitoring service on an MQTT broker (motordiag-watch does the work).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result};
use motordiag_watch::{
    Broker, Credentials, ModelArena, ModelChoice, Monitor, MonitorConfig, Shard, TopicPattern,
    WatchEvent, WatchOptions,
};

/// Arguments of `watch`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Examples:
  motordiag watch --broker mqtt://127.0.0.1:1883
  motordiag watch --topic 'plant/+/currents' --models models/ --shard 0/2

Subscribes (QoS 1) to the currents of every motor on the pattern, the `+` level the motor
id; frames are the binary frame of motordiag-watch (or its JSON form; docs/design.md). Per
motor it publishes, QoS 1: each window's verdict on plant/<id>/verdict/window (the JSON of
`diagnose --json`'s windows), and its state (live, stale, error) with the rolling verdict
over the last windows on plant/<id>/verdict, retained. The service's counters go to the
status topic every few seconds, retained; its last will there says offline.

A lost broker is retried with a back-off (100 ms doubling to --reconnect-max-s); the
motors' state is kept, frames missed meanwhile are a gap. User and password: a file of two
lines (--credentials) or MOTORDIAG_MQTT_USER and MOTORDIAG_MQTT_PASSWORD, never arguments.")]
pub struct Args {
    /// The broker, `mqtt://host[:port]`.
    #[arg(long, default_value = "mqtt://127.0.0.1:1883", value_name = "URL")]
    pub broker: String,
    /// The currents' topic pattern; its one `+` level is the motor id.
    #[arg(long, default_value = "plant/+/currents", value_name = "PATTERN")]
    pub topic: String,
    /// The model of every motor (default: the built-in model; with --models, of the motors
    /// without their own file).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// A folder of models, `<id>.json` per motor (from `motordiag train --motor`).
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,
    /// Follow only the motors of this share, i/n, by a stable hash of the id (run n processes).
    #[arg(long, default_value = "0/1", value_name = "i/n")]
    pub shard: String,
    /// The service's name: its MQTT client id is motordiag-NAME, its status topic
    /// motordiag/NAME/status (default: watch, or watch-I-of-N with --shard).
    #[arg(long)]
    pub name: Option<String>,
    /// The status topic (default: motordiag/NAME/status).
    #[arg(long, value_name = "TOPIC")]
    pub status_topic: Option<String>,
    /// Seconds between status messages.
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    pub status_every_s: f64,
    /// A motor silent this long is published stale (s).
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    pub stale_after_s: f64,
    /// Windows in the rolling verdict.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub rolling_windows: usize,
    /// Frames waiting for the diagnosis at most; more are dropped (and counted).
    #[arg(long, default_value_t = 4096, value_name = "N")]
    pub queue: usize,
    /// The longest wait between reconnection attempts (s).
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    pub reconnect_max_s: f64,
    /// A file of two lines, the broker's user and password.
    #[arg(long, value_name = "FILE")]
    pub credentials: Option<PathBuf>,
    /// Stop after this long (s) and print the status as JSON (default: run until stopped).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
}

fn seconds(what: &str, s: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| !d.is_zero())
        .with_context(|| format!("--{what} {s}: not a positive number of seconds"))
}

/// The broker of `url` with the credentials of `file` or the environment.
pub fn broker(url: &str, credentials: Option<&std::path::Path>) -> Result<Broker> {
    let mut broker = Broker::parse(url)?;
    broker.credentials = match credentials {
        Some(f) => Some(Credentials::from_file(f)?),
        None => Credentials::from_env(),
    };
    Ok(broker)
}

/// Runs `watch`.
pub fn run(args: Args) -> Result<()> {
    let shard = Shard::parse(&args.shard)?;
    let mut cfg = MonitorConfig::new(TopicPattern::parse(&args.topic)?);
    cfg.shard = shard;
    cfg.stale_after = seconds("stale-after-s", args.stale_after_s)?;
    cfg.rolling_windows = args.rolling_windows.max(1);
    cfg.models = ModelChoice {
        dir: args.models.clone(),
        file: args.model.clone(),
    };
    let name = args.name.clone().unwrap_or_else(|| match shard.count {
        1 => "watch".to_string(),
        n => format!("watch-{}-of-{n}", shard.index),
    });
    let mut opts = WatchOptions::new(broker(&args.broker, args.credentials.as_deref())?);
    opts.client_id = format!("motordiag-{name}");
    opts.status_topic = args
        .status_topic
        .clone()
        .unwrap_or_else(|| format!("motordiag/{name}/status"));
    opts.status_every = seconds("status-every-s", args.status_every_s)?;
    opts.queue = args.queue.max(1);
    opts.reconnect_max = seconds("reconnect-max-s", args.reconnect_max_s)?;
    let stop_after = args
        .duration_s
        .map(|s| seconds("duration-s", s))
        .transpose()?;

    let arena = ModelArena::new();
    let started = std::time::Instant::now();
    let mut monitor = Monitor::new(cfg, &arena, started)?;
    let stop = AtomicBool::new(false);
    let address = format!("{}:{}", opts.broker.host, opts.broker.port);
    std::thread::scope(|s| {
        if let Some(d) = stop_after {
            let stop = &stop;
            s.spawn(move || {
                while started.elapsed() < d && !stop.load(Ordering::SeqCst) {
                    std::thread::sleep(Duration::from_millis(20));
                }
                stop.store(true, Ordering::SeqCst);
            });
        }
        let result = motordiag_watch::watch(&mut monitor, &opts, &stop, |ev| match ev {
            WatchEvent::Connected { reconnect } => eprintln!(
                "watch: {} {address}, subscribed to {} (status on {})",
                if reconnect {
                    "reconnected to"
                } else {
                    "connected to"
                },
                args.topic,
                opts.status_topic
            ),
            WatchEvent::Disconnected { reason, retry_in } => eprintln!(
                "watch: broker {address}: {reason}; retrying in {:.1} s",
                retry_in.as_secs_f64()
            ),
            WatchEvent::Problem(e) => eprintln!("watch: {}", chain(e)),
            _ => {}
        });
        stop.store(true, Ordering::SeqCst);
        result
    })
    .with_context(|| format!("watching on {address}"))?;
    if stop_after.is_some() {
        crate::out::outln!(
            "{}",
            serde_json::to_string_pretty(&monitor.status(std::time::Instant::now()))?
        )?;
    }
    Ok(())
}

/// An error and its causes on one line, `: `-separated (as `error:` lines are).
fn chain(e: &motordiag_watch::WatchError) -> String {
    let mut text = e.to_string();
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}
