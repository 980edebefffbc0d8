//! The error type of the crate.

use motordiag_diagnose::DiagnoseError;

/// Everything that can go wrong in `motordiag watch` and `publish`.
///
/// What a motor's data does wrong (a malformed payload, a rate change) is not an error of
/// the service: it is counted, reported on the status and verdict topics, and the service
/// goes on; these variants are what [`crate::Monitor::handle`] reports for one payload.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WatchError {
    /// A payload is not a current frame (the reason says what is wrong).
    #[error("malformed payload: {0}")]
    Payload(String),
    /// A topic pattern is not `prefix/+/suffix` with one `+` level.
    #[error("topic pattern {pattern:?}: {reason}")]
    TopicPattern {
        /// The pattern as given.
        pattern: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A topic does not name a motor the service can follow.
    #[error("topic {topic:?}: {reason}")]
    Topic {
        /// The topic.
        topic: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A `--shard` value is not `i/n` with `i < n`.
    #[error("shard {0:?} is not i/n with 0 <= i < n")]
    Shard(String),
    /// A broker address is not `mqtt://host[:port]`.
    #[error("broker {url:?}: {reason}")]
    BrokerUrl {
        /// The address as given.
        url: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The credentials file cannot be read or is not `user` and `password` lines.
    #[error("credentials {path}: {reason}")]
    Credentials {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// A model cannot be loaded.
    #[error("model of motor {motor:?}")]
    Model {
        /// The motor.
        motor: String,
        /// What the loader found.
        #[source]
        source: DiagnoseError,
    },
    /// No model for a motor (`--models DIR` without its `<id>.json`, and no `--model`), or
    /// its model does not load.
    #[error("motor {motor:?}: {reason}")]
    NoModel {
        /// The motor.
        motor: String,
        /// Why (the file missing, or what the loader found).
        reason: String,
    },
    /// A model folder given is not a folder.
    #[error("--models {0}: not a folder")]
    ModelsDir(String),
    /// A motor's frame is at a sample rate other than that of its earlier frames.
    #[error("motor {motor:?}: sample rate changed from {was_hz} Hz to {now_hz} Hz; its frames are refused until they return to {was_hz} Hz (or the service restarts)")]
    RateChange {
        /// The motor.
        motor: String,
        /// The rate of its first frames (Hz).
        was_hz: f64,
        /// The rate of this frame (Hz).
        now_hz: f64,
    },
    /// The diagnosis of a motor failed (its rate does not suit the model, voltages missing).
    #[error("motor {motor:?}")]
    Diagnose {
        /// The motor.
        motor: String,
        /// What the diagnoser found.
        #[source]
        source: DiagnoseError,
    },
    /// The MQTT client refused a request (its channel closed: the connection is gone).
    #[error("MQTT client")]
    Client(#[source] rumqttc::ClientError),
    /// The broker cannot be reached, or the connection failed.
    #[error("MQTT connection to {broker}")]
    Connection {
        /// host:port.
        broker: String,
        /// What the client found.
        #[source]
        source: Box<rumqttc::ConnectionError>,
    },
    /// Publishing did not complete (acknowledgements missing at the deadline).
    #[error("publishing: {acked} of {sent} frames acknowledged by the broker after {waited_s} s")]
    Unacknowledged {
        /// Frames sent.
        sent: u64,
        /// Frames acknowledged.
        acked: u64,
        /// How long it waited (s).
        waited_s: f64,
    },
    /// Encoding a message failed.
    #[error("encoding JSON")]
    Json(#[source] serde_json::Error),
}
