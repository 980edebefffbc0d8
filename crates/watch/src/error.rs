//! The error type of the crate.

use std::path::PathBuf;

use motordiag_diagnose::DiagnoseError;

use crate::payload::{FRAME_VERSION, HEADER_LEN, MAX_FRAME_SAMPLES};

/// Everything that can go wrong in `motordiag watch` and `publish`.
///
/// What a motor's data does wrong (a malformed payload, a rate change) is not an error of
/// the service: it is counted, reported on the status and verdict topics, and the service
/// goes on; these variants are what [`crate::Monitor::handle`] reports for one payload.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WatchError {
    /// A payload is not a current frame (the reason says what is wrong, in full: the status
    /// topic shows this message's text).
    #[error("malformed payload: {0}")]
    Payload(PayloadError),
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
    #[error("shard {given:?} is not i/n with 0 <= i < n")]
    Shard {
        /// The value as given.
        given: String,
    },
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
    #[error("--models {}: not a folder", path.display())]
    ModelsDir {
        /// The folder as given.
        path: PathBuf,
    },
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

/// Why a payload is not a current frame (see [`crate::Frame::decode`] and
/// [`crate::Frame::check`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PayloadError {
    /// A sample rate that is not finite in (0, 1 GHz].
    #[error("sample rate {rate_hz} Hz is not finite in (0, 1e9]")]
    Rate {
        /// The rate (Hz).
        rate_hz: f64,
    },
    /// No samples, or more than [`MAX_FRAME_SAMPLES`].
    #[error("{samples} samples; a frame holds 1 to {MAX_FRAME_SAMPLES}")]
    Samples {
        /// Samples per phase.
        samples: usize,
    },
    /// Phases of different lengths.
    #[error("phases of {ia}, {ib} and {ic} samples")]
    PhaseLengths {
        /// Samples of phase a.
        ia: usize,
        /// Samples of phase b.
        ib: usize,
        /// Samples of phase c.
        ic: usize,
    },
    /// Voltages of another length than the currents.
    #[error("voltages not of the currents' {samples} samples")]
    VoltageLengths {
        /// Samples per phase of the currents.
        samples: usize,
    },
    /// A JSON payload that does not parse as a frame (the parser's reason in the message,
    /// which the status topic shows as text).
    #[error("JSON frame: {0}")]
    Json(serde_json::Error),
    /// A frame of another version.
    #[error("{}frame of version {version}; this motordiag reads version {FRAME_VERSION}", if *json { "JSON " } else { "" })]
    Version {
        /// The version it declares.
        version: u8,
        /// Whether the frame is JSON (else binary).
        json: bool,
    },
    /// A JSON frame with one or two of the voltages.
    #[error("JSON frame with some of va, vb, vc: give all three or none")]
    SomeVoltages,
    /// A binary payload shorter than the frame header.
    #[error("{bytes} bytes, shorter than the {HEADER_LEN}-byte frame header")]
    Short {
        /// Its length.
        bytes: usize,
    },
    /// Neither JSON nor the binary frame's magic.
    #[error("not a current frame (no MDCF magic, not JSON)")]
    NoMagic,
    /// Flags this version does not define.
    #[error("unknown flags {flags:#04x}")]
    Flags {
        /// The flags byte.
        flags: u8,
    },
    /// A binary frame whose length is not that of its sample count.
    #[error("{bytes} bytes; a frame of {samples} samples is {want}")]
    Length {
        /// Its length.
        bytes: usize,
        /// The samples its header declares.
        samples: usize,
        /// The length of such a frame.
        want: usize,
    },
}
