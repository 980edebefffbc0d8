//! # motordiag-watch: live monitoring of many motors over MQTT
//!
//! The service a plant runs: gateways beside the drives publish the phase currents of each
//! motor as [`Frame`]s on `plant/<id>/currents`; `motordiag watch` ([`watch`]) subscribes
//! to `plant/+/currents`, runs one `motordiag_diagnose::Diagnoser` per motor id and
//! publishes, QoS 1:
//!
//! | topic | retained | payload |
//! |---|---|---|
//! | `plant/<id>/verdict/window` | no | each window's `WindowVerdict`, as `motordiag diagnose --json` prints it |
//! | `plant/<id>/verdict` | yes | the motor's state (`live`, `stale`, `error`), counters and rolling verdict |
//! | the status topic | yes | the service's counters ([`Status`]); its last will says `offline` |
//!
//! - [`Frame`]: the payload, a documented binary frame (or JSON for debugging).
//! - [`Monitor`]: the logic without the network, deterministic: payloads in, [`Outgoing`]
//!   messages out. A sequence number or time jump between a motor's frames reaches its
//!   diagnoser as a gap; a rate change is an error of that motor only; a malformed payload
//!   is counted and touches no motor; a motor silent for [`MonitorConfig::stale_after`] is
//!   published `stale`; model files are reloaded when they change.
//! - [`watch`]: the monitor on a broker (rumqttc): reconnects with back-off, subscribes again,
//!   keeps every motor's state; a bounded queue between the network and the diagnosis
//!   drops (and counts) frames when the service cannot keep up.
//! - [`publish_samples`]: a gateway replaying a log (`motordiag publish`).
//! - [`Shard`]: `--shard i/n` splits the motors between processes by a stable hash of the id.
//!
//! ## Example (no broker)
//!
//! ```
//! use std::time::Instant;
//! use motordiag_watch::{Encoding, Frame, ModelArena, Monitor, MonitorConfig, TopicPattern};
//!
//! let fs = 10_000.0;
//! let phase = |k: f64, a: usize, b: usize| -> Vec<f64> {
//!     let third = 2.0 * std::f64::consts::PI / 3.0;
//!     (a..b).map(|i| 3.0 * (2.0 * std::f64::consts::PI * 47.0 * i as f64 / fs - k * third).sin()).collect()
//! };
//! let arena = ModelArena::new();
//! let cfg = MonitorConfig::new(TopicPattern::parse("plant/+/currents")?);
//! let mut monitor = Monitor::new(cfg, &arena, Instant::now())?;
//! let mut out = Vec::new();
//! for seq in 0..11u64 {
//!     let (a, b) = (seq as usize * 1000, seq as usize * 1000 + 1000);
//!     let frame = Frame {
//!         sample_rate_hz: fs,
//!         t0_ns: seq * 100_000_000,
//!         seq,
//!         ia: phase(0.0, a, b),
//!         ib: phase(1.0, a, b),
//!         ic: phase(2.0, a, b),
//!         voltages: None,
//!     };
//!     let payload = frame.encode(Encoding::BinaryF64)?;
//!     monitor.handle("plant/m1/currents", &payload, Instant::now(), &mut out)?;
//! }
//! // 1.1 s at 10 kHz: one window, its verdict, then the rolling verdict (retained).
//! assert_eq!(out[0].topic, "plant/m1/verdict/window");
//! assert_eq!(out[1].topic, "plant/m1/verdict");
//! assert!(out[1].retain);
//! # Ok::<(), motordiag_watch::WatchError>(())
//! ```

mod error;
mod monitor;
mod mqtt;
mod payload;
mod route;

pub use error::{PayloadError, WatchError};
pub use monitor::{
    ModelArena, ModelChoice, Monitor, MonitorConfig, MotorState, Outgoing, Problem, Status,
};
pub use mqtt::{
    publish_samples, watch, Broker, Credentials, PublishOptions, PublishReport, Samples, Speed,
    WatchEvent, WatchOptions, PASSWORD_ENV, USER_ENV,
};
pub use payload::{Encoding, Frame, FRAME_MAGIC, FRAME_VERSION, HEADER_LEN, MAX_FRAME_SAMPLES};
pub use route::{stable_hash, Shard, TopicPattern, MAX_ID_LEN};
