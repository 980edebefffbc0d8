//! The crate's error type.

use crate::model::Phase;

/// Everything that can go wrong while writing, reading or inspecting a current log.
///
/// Messages say what happened and, where there is one, what to try. Reading and writing
/// errors carry no file path (the library is handed readers and writers; callers add the
/// path as context); the errors of [`motordiag_output`] (an output file, an input that is
/// not a regular file) name the paths as they were given.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// An operating-system I/O call failed (the system's reason is the `source()`).
    #[error("I/O error while {action}")]
    Io {
        /// What was being done, e.g. "reading the MCAP file".
        action: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The input holds no bytes at all.
    #[error(
        "the file is empty (0 bytes); an MCAP file starts with the 8-byte magic \\x89MCAP0\\r\\n"
    )]
    EmptyFile,
    /// The input does not start with the MCAP magic bytes.
    #[error(
        "not an MCAP file (the first 8 bytes are not the MCAP magic \\x89MCAP0\\r\\n); a CSV \
         of currents converts to one with `motordiag import FILE.csv --sample-rate-hz FS -o \
         FILE.mcap`"
    )]
    NotMcap,
    /// The input ends in the middle of a record.
    #[error("the MCAP file ends in the middle of a record (truncated or still being written); re-copy it, or recover what is readable with `mcap recover`")]
    Truncated,
    /// A chunk is compressed with an algorithm this build cannot decode.
    #[error("chunk compression `{compression}` is not supported (this build reads zstd and uncompressed chunks); re-compress the file, e.g. `mcap compress --compression zstd`")]
    UnsupportedCompression {
        /// The chunk's compression string, e.g. `lz4`.
        compression: String,
    },
    /// The MCAP structure is invalid (bad CRC, malformed record, ...; the `source()` says
    /// which).
    #[error("invalid MCAP data")]
    Mcap {
        /// The `mcap` crate's description.
        #[source]
        source: mcap::McapError,
    },
    /// A record could not be parsed.
    #[error("malformed {record} record: {reason}")]
    MalformedRecord {
        /// Record kind, e.g. "attachment".
        record: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The requested topic is not in the file.
    #[error(
        "no channel on topic `{topic}`; topics in the file: {}",
        list(available)
    )]
    TopicNotFound {
        /// The topic asked for.
        topic: String,
        /// Topics that do exist.
        available: Vec<String>,
    },
    /// No channel looks like three-phase currents, and no topic was named.
    #[error("no three-phase current channel found (a channel whose schema has numeric fields {fields}); channels in the file: {}; name one with a topic option and check the field names", list(channels))]
    NoCurrentChannel {
        /// The field names looked for, e.g. `ia, ib, ic`.
        fields: String,
        /// `topic (encoding): why it does not qualify` for each channel.
        channels: Vec<String>,
    },
    /// More than one channel carries currents and none is the default topic.
    #[error(
        "several channels carry three-phase currents ({}); choose one with a topic option",
        list(topics)
    )]
    AmbiguousChannel {
        /// The candidate topics.
        topics: Vec<String>,
    },
    /// The channel's schema or encoding cannot be read as currents (includes a missing phase).
    #[error("channel `{topic}` cannot be read as three-phase currents: {reason}")]
    WrongSchema {
        /// The channel's topic.
        topic: String,
        /// What does not fit.
        reason: String,
    },
    /// One message could not be decoded (wrong size, missing phase field, text in a number...).
    #[error(
        "message {index} on `{topic}` (log time {log_time_ns} ns) cannot be decoded: {reason}"
    )]
    BadMessage {
        /// The channel's topic.
        topic: String,
        /// Zero-based index of the message on its channel.
        index: u64,
        /// The message's log time, ns.
        log_time_ns: u64,
        /// What is wrong.
        reason: String,
    },
    /// The current channel exists but holds no samples.
    #[error("channel `{topic}` holds no samples")]
    NoSamples {
        /// The channel's topic.
        topic: String,
    },
    /// A single sample and no declared rate: the rate cannot be inferred.
    #[error("cannot infer the sample rate of `{topic}`: it has a single sample and no `sample_rate_hz` channel metadata")]
    RateUnknown {
        /// The channel's topic.
        topic: String,
    },
    /// Time runs backwards.
    #[error("time goes backwards at sample {index}: {time_ns} ns after {previous_ns} ns ({count} time(s) in all); samples must be in time order")]
    BackwardsTime {
        /// Zero-based index of the first offending sample.
        index: u64,
        /// Time of the sample before it, ns.
        previous_ns: u64,
        /// Its time, ns.
        time_ns: u64,
        /// How many samples go backwards.
        count: u64,
    },
    /// Two samples share one timestamp.
    #[error("duplicate timestamp {time_ns} ns at sample {index} ({count} duplicate(s) in all); each sample needs its own time")]
    DuplicateTime {
        /// Zero-based index of the first repeated sample.
        index: u64,
        /// The repeated time, ns.
        time_ns: u64,
        /// How many samples repeat their predecessor's time.
        count: u64,
    },
    /// Samples are missing: the spacing jumps.
    #[error("{count} gap(s) in the samples; the first after sample {index}: {gap_ns} ns between samples where {expected_ns:.1} ns is expected: samples are missing there, or the sample rate is not the one the times have")]
    Gap {
        /// Zero-based index of the sample before the first gap.
        index: u64,
        /// Spacing across the first gap, ns.
        gap_ns: u64,
        /// The nominal sample spacing, ns.
        expected_ns: f64,
        /// Number of gaps.
        count: u64,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} of phase {phase} is {value} (not finite; {count} non-finite value(s) in all)")]
    NonFinite {
        /// The phase.
        phase: Phase,
        /// Zero-based sample index.
        index: u64,
        /// The value.
        value: f64,
        /// How many non-finite values in all phases.
        count: u64,
    },
    /// A phase voltage is NaN or infinite.
    #[error("sample {index} of voltage v{phase} is {value} (not finite)")]
    NonFiniteVoltage {
        /// The phase.
        phase: Phase,
        /// Zero-based sample index.
        index: u64,
        /// The value.
        value: f64,
    },
    /// Block messages disagree on the sample rate.
    #[error("the sample rate changes from {first_hz} Hz to {other_hz} Hz at message {index}; split the log")]
    RateChanges {
        /// The rate of the first block, Hz.
        first_hz: f64,
        /// The different rate, Hz.
        other_hz: f64,
        /// Zero-based message index.
        index: u64,
    },
    /// A configuration value is out of range.
    #[error("invalid configuration: `{field}` {reason}")]
    InvalidConfig {
        /// The field's name.
        field: &'static str,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The three phases have different lengths.
    #[error("phase arrays differ in length (ia {ia}, ib {ib}, ic {ic}); pass equally long slices")]
    LengthMismatch {
        /// Samples of phase a.
        ia: usize,
        /// Samples of phase b.
        ib: usize,
        /// Samples of phase c.
        ic: usize,
    },
    /// Explicit timestamps were given to a block-layout writer.
    #[error("explicit timestamps need a per-sample layout (cdr or json); the block layout stores a sample rate, not per-sample times")]
    TimedBlock,
    /// A timestamp does not fit in u64 nanoseconds.
    #[error("timestamp overflow: sample {index} would be later than u64::MAX ns")]
    TimeOverflow {
        /// Zero-based sample index.
        index: u64,
    },
    /// The sink of a streaming read failed (see [`LogError::sink`]).
    #[error("the sample sink failed")]
    Sink {
        /// What the sink reported.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An output could not be made or written, or an input is not a regular file (see
    /// [`motordiag_output`]; its message names the path).
    #[error(transparent)]
    Output(#[from] motordiag_output::OutputError),
}

impl LogError {
    /// The error a [`stream_currents`](crate::stream_currents) sink returns to stop the pass.
    pub fn sink(source: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Self {
        Self::Sink {
            source: source.into(),
        }
    }

    pub(crate) fn io(action: &'static str, source: std::io::Error) -> Self {
        Self::Io { action, source }
    }

    /// Maps an `mcap` crate error onto the crate's clearer variants.
    pub(crate) fn from_mcap(source: mcap::McapError) -> Self {
        match source {
            mcap::McapError::UnexpectedEof | mcap::McapError::UnexpectedEoc => Self::Truncated,
            mcap::McapError::BadMagic => Self::NotMcap,
            mcap::McapError::UnsupportedCompression(compression) => {
                Self::UnsupportedCompression { compression }
            }
            mcap::McapError::Io(source) => Self::io("reading or writing MCAP data", source),
            source => Self::Mcap { source },
        }
    }
}

fn list(items: &[String]) -> String {
    if items.is_empty() {
        "(none)".to_owned()
    } else {
        items.join(", ")
    }
}

/// A number for a message, short whatever its size: as Rust writes it when it is 0 or its
/// magnitude lies in [1e-4, 1e9), else in scientific notation (`1e-300`, not 300 digits).
/// (`motordiag_features::readable`, which this crate does not depend on.)
pub(crate) fn shown(x: &f64) -> String {
    let a = x.abs();
    if *x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
