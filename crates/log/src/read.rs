//! Reading currents back: channel selection, decoding, and the time checks.

use std::fmt;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::{self, CurrentLog, FieldNames, Layout, MetadataRecord};
use mcap::records::op;

use crate::records;
use crate::scan::{self, Acc, ChannelState, Scan, Sizing};
use crate::source::{Input, Plain, Seekable};
use crate::timing::{PeriodSource, TimingStats};
use crate::LogError;

/// How to read currents from an MCAP file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadConfig {
    /// Topic to read; `None` picks the one channel whose schema has the three numeric
    /// fields (preferring [`DEFAULT_TOPIC`](crate::DEFAULT_TOPIC) when several do).
    pub topic: Option<String>,
    /// Field names of the three phases (default `ia`, `ib`, `ic`).
    pub fields: FieldNames,
    /// Accept gaps (report them as a warning) instead of failing (default `false`).
    pub allow_gaps: bool,
    /// A spacing above `gap_factor` nominal periods is a gap (default 1.5; > 1).
    pub gap_factor: f64,
    /// Jitter above this fraction of the period is warned about (default 0.01; 0 ≤ x < 1).
    pub jitter_tolerance: f64,
    /// Largest record the reader buffers, bytes (default 256 MiB; guards memory against
    /// corrupt lengths).
    pub max_record_bytes: usize,
}

impl Default for ReadConfig {
    fn default() -> Self {
        Self {
            topic: None,
            fields: FieldNames::default(),
            allow_gaps: false,
            gap_factor: 1.5,
            jitter_tolerance: 0.01,
            max_record_bytes: 256 << 20,
        }
    }
}

/// A [`ReadConfig`] that passed [`ReadConfig::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidReadConfig(pub(crate) ReadConfig);

impl ReadConfig {
    /// Validates the configuration once.
    pub fn check(&self) -> Result<ValidReadConfig, LogError> {
        if self.topic.as_deref().is_some_and(str::is_empty) {
            return Err(LogError::InvalidConfig {
                field: "topic",
                reason: "is empty; leave it unset to auto-detect".to_owned(),
            });
        }
        self.fields.check()?;
        if !(self.gap_factor.is_finite() && self.gap_factor > 1.0) {
            return Err(LogError::InvalidConfig {
                field: "gap_factor",
                reason: format!("is {}; it must be finite and > 1", self.gap_factor),
            });
        }
        if !(0.0..1.0).contains(&self.jitter_tolerance) {
            return Err(LogError::InvalidConfig {
                field: "jitter_tolerance",
                reason: format!("is {}; use 0 ≤ x < 1", self.jitter_tolerance),
            });
        }
        if self.max_record_bytes < 4096 {
            return Err(LogError::InvalidConfig {
                field: "max_record_bytes",
                reason: format!("is {}; use at least 4096", self.max_record_bytes),
            });
        }
        Ok(ValidReadConfig(self.clone()))
    }
}

/// Something worth knowing that does not stop the read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Warning {
    /// Sample spacings deviate from the nominal period by more than the tolerance.
    Jitter {
        /// Spacings beyond the tolerance.
        count: u64,
        /// Largest deviation, ns.
        max_jitter_ns: f64,
        /// RMS deviation over all regular spacings, ns.
        rms_jitter_ns: f64,
        /// Nominal period, ns.
        nominal_period_ns: f64,
    },
    /// Gaps, accepted because [`ReadConfig::allow_gaps`] is set.
    Gaps {
        /// Number of gaps.
        count: u64,
        /// Sample before the first gap.
        first_index: u64,
        /// Largest spacing across a gap, ns.
        largest_gap_ns: u64,
        /// Nominal period, ns.
        nominal_period_ns: f64,
    },
    /// The declared rate and the timestamps disagree by more than 1 %.
    DeclaredRateDisagrees {
        /// Rate in the channel metadata or block messages, Hz.
        declared_hz: f64,
        /// Rate from the first and last timestamps, Hz.
        measured_hz: f64,
    },
    /// The rate the timestamps give changes by more than 1 % within the file (measured over
    /// stretches of [`RATE_SEGMENT`](crate::RATE_SEGMENT) samples, see
    /// [`SegmentRates`](crate::SegmentRates)).
    RateChanges {
        /// Rate over the first stretch, Hz.
        first_hz: f64,
        /// First sample of the first stretch at another rate.
        at_index: u64,
        /// Rate over that stretch, Hz.
        then_hz: f64,
        /// Lowest and highest stretch rate, Hz.
        range_hz: (f64, f64),
    },
}

impl Warning {
    /// Whether the warning says the samples' time base is not the one analysis would assume
    /// (a declared rate the timestamps contradict, a rate that changes within the file): a
    /// frequency computed from these samples at one rate would be wrong somewhere.
    pub fn is_rate_inconsistency(&self) -> bool {
        matches!(
            self,
            Warning::DeclaredRateDisagrees { .. } | Warning::RateChanges { .. }
        )
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::Jitter {
                count,
                max_jitter_ns,
                rms_jitter_ns,
                nominal_period_ns,
            } => write!(
                f,
                "timing jitter: {count} spacing(s) off the {nominal_period_ns:.1} ns period by more than the tolerance (max {max_jitter_ns:.1} ns, rms {rms_jitter_ns:.2} ns); samples were kept as they are, not resampled"
            ),
            Warning::Gaps {
                count,
                first_index,
                largest_gap_ns,
                nominal_period_ns,
            } => write!(
                f,
                "{count} gap(s) accepted; the first after sample {first_index}, the largest {largest_gap_ns} ns (period {nominal_period_ns:.1} ns); nothing was filled in"
            ),
            Warning::DeclaredRateDisagrees {
                declared_hz,
                measured_hz,
            } => write!(
                f,
                "declared sample rate {declared_hz} Hz but the timestamps give {measured_hz:.6} Hz; the declared rate is used"
            ),
            Warning::RateChanges {
                first_hz,
                at_index,
                then_hz,
                range_hz: (lo, hi),
            } => write!(
                f,
                "the sample rate changes within the file: the timestamps give {first_hz:.3} Hz at first, {then_hz:.3} Hz from sample {at_index} on ({lo:.3} to {hi:.3} Hz); samples were kept as they are, not resampled"
            ),
        }
    }
}

/// What [`read_currents`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadOutcome {
    /// The samples, the rate and every Metadata record of the file.
    pub log: CurrentLog,
    /// The time of each sample as found (per-sample layouts) or derived from the block time
    /// and rate (block layout), ns.
    pub time_ns: Vec<u64>,
    /// The topic read.
    pub topic: String,
    /// The layout found.
    pub layout: Layout,
    /// Messages on the topic.
    pub message_count: u64,
    /// Results of the time checks.
    pub timing: TimingStats,
    /// Non-fatal findings.
    pub warnings: Vec<Warning>,
    /// The phase voltages `va, vb, vc` (V), one per sample, when the channel's schema has
    /// them (see [`WriterConfig::voltages`](crate::WriterConfig::voltages)).
    #[serde(default)]
    pub voltages: Option<[Vec<f64>; 3]>,
}

/// Reads three-phase currents from an MCAP stream in one pass.
///
/// Memory: the decoded samples and their times (32 bytes per sample) plus one chunk.
///
/// Errors (the file is not usable as it is): no or several candidate channels, a wrong
/// schema or missing phase, an undecodable message, NaN or infinite values, duplicate or
/// backwards time, and gaps unless [`ReadConfig::allow_gaps`]. Warnings: jitter beyond the
/// tolerance, accepted gaps, a declared rate the timestamps contradict. Nothing is
/// resampled, filled or dropped.
pub fn read_currents<R: Read>(input: R, config: &ValidReadConfig) -> Result<ReadOutcome, LogError> {
    read_sized(Plain(input), config, Sizing::default())
}

/// [`read_currents`] on a seekable input (a file, an in-memory buffer): it first reads the
/// message counts from the file's summary, when it has one, and sizes the sample buffers of
/// a per-sample log exactly. That saves the copies of growing them and keeps peak memory at
/// the samples themselves instead of up to twice that. The input is read from its current
/// position; a missing or unreadable summary only loses the sizing (the pass that follows
/// reports what is wrong with the file).
pub fn read_currents_seekable<R: Read + Seek>(
    mut input: R,
    config: &ValidReadConfig,
) -> Result<ReadOutcome, LogError> {
    // An input that cannot tell its position (a pipe) is read without the sizing.
    let Ok(start) = input.stream_position() else {
        return read_sized(Plain(input), config, Sizing::default());
    };
    let sizing = summary_message_counts(&mut input, start).unwrap_or_default();
    input
        .seek(SeekFrom::Start(start))
        .map_err(|e| LogError::io("seeking in the MCAP file", e))?;
    read_sized(Seekable(input), config, sizing)
}

/// Largest summary section read for the message counts (a 1 MiB-chunk log needs ~80 bytes
/// of chunk index per MiB of file).
const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// The Statistics record's per-channel message counts, with a reservation budget of one
/// sample per 16 bytes of file over all channels (a per-sample message costs at least its
/// 16-byte message index entry), so that a corrupt summary cannot make the reader reserve
/// more than twice the file's size (and a reservation that fails is skipped).
fn summary_message_counts<R: Read + Seek>(input: &mut R, start: u64) -> Option<Sizing> {
    // Footer record (opcode, length 20, summary start, summary offset start, CRC) + magic.
    const TAIL: u64 = 9 + 20 + 8;
    let end = input.seek(SeekFrom::End(0)).ok()?;
    let len = end.checked_sub(start)?;
    if len < 8 + TAIL {
        return None;
    }
    input.seek(SeekFrom::Start(end - TAIL)).ok()?;
    let mut tail = [0u8; TAIL as usize];
    input.read_exact(&mut tail).ok()?;
    if tail[0] != op::FOOTER || tail[1..9] != 20u64.to_le_bytes() || tail[29..] != *mcap::MAGIC {
        return None;
    }
    let (summary_start, offsets_start) = records::footer(&tail[9..29]).ok()?;
    let to = match offsets_start {
        0 => len - TAIL,
        o => o,
    };
    if summary_start == 0 || summary_start >= to || to > len - TAIL {
        return None;
    }
    if to - summary_start > MAX_SUMMARY_BYTES {
        return None;
    }
    input.seek(SeekFrom::Start(start + summary_start)).ok()?;
    let mut summary = vec![0u8; usize::try_from(to - summary_start).ok()?];
    input.read_exact(&mut summary).ok()?;
    let mut rest = summary.as_slice();
    while rest.len() >= 9 {
        let mut l = [0u8; 8];
        l.copy_from_slice(&rest[1..9]);
        let body_len = usize::try_from(u64::from_le_bytes(l)).ok()?;
        let body = rest.get(9..9usize.checked_add(body_len)?)?;
        if rest[0] == op::STATISTICS {
            let counts = records::statistics_channel_counts(body).ok()?;
            return Some(Sizing {
                counts: counts.into_iter().collect(),
                budget: len / 16,
            });
        }
        rest = &rest[9 + body_len..];
    }
    None
}

fn read_sized(
    input: impl Input,
    config: &ValidReadConfig,
    sizing: Sizing,
) -> Result<ReadOutcome, LogError> {
    let mut scan = scan::scan(input, config, scan::Mode::Keep, sizing, |_| Ok(()))?;
    let idx = select(&scan, config)?;
    let Taken {
        metadata,
        message_count,
        topic,
        layout,
        mut done,
    } = take(&mut scan, idx, config)?;
    let [ia, ib, ic] = std::mem::take(&mut done.samples);
    Ok(ReadOutcome {
        log: CurrentLog {
            sample_rate_hz: done.rate_hz,
            start_time_ns: done.timing.first_time_ns,
            ia,
            ib,
            ic,
            metadata,
        },
        time_ns: done.times,
        topic,
        layout,
        message_count,
        timing: done.timing,
        warnings: done.warnings,
        voltages: done.voltages,
    })
}

/// Consecutive samples of a streaming read (see [`stream_currents`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleBatch<'a> {
    /// Index of the batch's first sample in the whole log.
    pub first_index: u64,
    /// Time of each sample, ns, as [`ReadOutcome::time_ns`] gives it.
    pub time_ns: &'a [u64],
    /// Phase a, amperes.
    pub ia: &'a [f64],
    /// Phase b, amperes.
    pub ib: &'a [f64],
    /// Phase c, amperes.
    pub ic: &'a [f64],
    /// The sample rate the file declares for the channel (its block field, else the channel
    /// metadata `sample_rate_hz`), Hz: the rate the outcome reports. `None` when the rate
    /// is only measured from the timestamps, which [`StreamOutcome`] gives at the end.
    pub declared_rate_hz: Option<f64>,
    /// The phase voltages `va, vb, vc` (V) of the same samples, when the channel's schema
    /// has them (as [`ReadOutcome::voltages`]); `None` for a current-only log.
    pub voltages: Option<[&'a [f64]; 3]>,
}

/// What a streaming read found: a [`ReadOutcome`] without the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamOutcome {
    /// Sample rate, Hz (declared, or measured from the timestamps).
    pub sample_rate_hz: f64,
    /// Time of the first sample, ns.
    pub start_time_ns: u64,
    /// Samples per phase handed to the sink.
    pub samples: u64,
    /// The file's Metadata records.
    pub metadata: Vec<MetadataRecord>,
    /// Topic read.
    pub topic: String,
    /// Layout found.
    pub layout: Layout,
    /// Messages on that topic.
    pub message_count: u64,
    /// Timing statistics.
    pub timing: TimingStats,
    /// Findings that did not stop the read.
    pub warnings: Vec<Warning>,
    /// Whether the batches carried the phase voltages ([`SampleBatch::voltages`]).
    #[serde(default)]
    pub has_voltages: bool,
}

/// Reads the currents like [`read_currents`], handing them to `sink` in batches of
/// consecutive samples instead of keeping them: memory stays at one chunk plus up to
/// 65 536 samples, whatever the length of the log.
///
/// The checks are those of [`read_currents`], and so are the errors, but a finding in the
/// middle or at the end of the file (a gap, NaN, a second channel of currents) is known only
/// when the pass gets there: batches already handed out belong to a log that is then
/// refused, so on `Err` discard what the sink made of them (write to an
/// [`AtomicFile`](motordiag_output::AtomicFile), for instance). The streamed channel is the first one
/// that can hold currents (on [`ReadConfig::topic`] when set); if the file turns out to
/// hold another that [`read_currents`] would pick instead, the read fails with
/// [`LogError::AmbiguousChannel`]. An error returned by `sink` stops the pass and is
/// returned.
pub fn stream_currents<R: Read>(
    input: R,
    config: &ValidReadConfig,
    sink: impl FnMut(SampleBatch<'_>) -> Result<(), LogError>,
) -> Result<StreamOutcome, LogError> {
    stream_from(Plain(input), config, sink)
}

fn stream_from(
    input: impl Input,
    config: &ValidReadConfig,
    mut sink: impl FnMut(SampleBatch<'_>) -> Result<(), LogError>,
) -> Result<StreamOutcome, LogError> {
    let mut samples = 0u64;
    let mut scan = scan::scan(
        input,
        config,
        scan::Mode::Stream,
        Sizing::default(),
        |batch| {
            samples += batch.time_ns.len() as u64;
            sink(batch)
        },
    )?;
    let idx = select(&scan, config)?;
    if scan.streamed != Some(idx) {
        let topics = [scan.streamed, Some(idx)]
            .into_iter()
            .flatten()
            .map(|i| scan.channels[i].topic.clone())
            .collect();
        return Err(LogError::AmbiguousChannel { topics });
    }
    let Taken {
        metadata,
        message_count,
        topic,
        layout,
        done,
    } = take(&mut scan, idx, config)?;
    Ok(StreamOutcome {
        sample_rate_hz: done.rate_hz,
        start_time_ns: done.timing.first_time_ns,
        samples,
        metadata,
        topic,
        layout,
        message_count,
        timing: done.timing,
        warnings: done.warnings,
        has_voltages: done.voltages.is_some(),
    })
}

/// Opens `path` and streams it with [`stream_currents`] (the reader buffers it; the
/// message indexes, which it does not use, are seeked over).
pub fn stream_currents_file(
    path: &Path,
    config: &ValidReadConfig,
    sink: impl FnMut(SampleBatch<'_>) -> Result<(), LogError>,
) -> Result<StreamOutcome, LogError> {
    motordiag_output::check_input_file(path)?;
    let file = File::open(path).map_err(|e| LogError::io("opening the MCAP file", e))?;
    stream_from(Seekable(file), config, sink)
}

/// Opens `path` and reads it with [`read_currents_seekable`] (the reader buffers it).
pub fn read_currents_file(path: &Path, config: &ValidReadConfig) -> Result<ReadOutcome, LogError> {
    motordiag_output::check_input_file(path)?;
    let file = File::open(path).map_err(|e| LogError::io("opening the MCAP file", e))?;
    read_currents_seekable(file, config)
}

/// What a pass found on the chosen channel, checked.
struct Taken {
    metadata: Vec<MetadataRecord>,
    message_count: u64,
    topic: String,
    layout: Layout,
    done: Finished,
}

/// Takes channel `idx` (and the file's metadata) out of the pass and runs its checks.
fn take(scan: &mut Scan, idx: usize, config: &ValidReadConfig) -> Result<Taken, LogError> {
    let metadata = std::mem::take(&mut scan.metadata);
    let ch = &mut scan.channels[idx];
    let topic = ch.topic.clone();
    let acc = ch.acc.take().ok_or_else(|| LogError::NoSamples {
        topic: topic.clone(),
    })?;
    let layout = acc.decoder.layout();
    let done = finish(acc, &topic, config)?;
    Ok(Taken {
        metadata,
        message_count: ch.message_count,
        topic,
        layout,
        done,
    })
}

/// Picks the currents channel.
pub(crate) fn select(scan: &Scan, config: &ValidReadConfig) -> Result<usize, LogError> {
    let with_acc: Vec<usize> = (0..scan.channels.len())
        .filter(|&i| scan.channels[i].acc.is_some())
        .collect();
    if let Some(topic) = &config.0.topic {
        let on_topic: Vec<&ChannelState> =
            scan.channels.iter().filter(|c| c.topic == *topic).collect();
        if on_topic.is_empty() {
            let mut available: Vec<String> =
                scan.channels.iter().map(|c| c.topic.clone()).collect();
            available.dedup();
            return Err(LogError::TopicNotFound {
                topic: topic.clone(),
                available,
            });
        }
        return match with_acc.as_slice() {
            [one] => Ok(*one),
            [] => Err(LogError::WrongSchema {
                topic: topic.clone(),
                reason: on_topic[0]
                    .decoder
                    .clone()
                    .err()
                    .unwrap_or_else(|| "no usable schema".to_owned()),
            }),
            many => Err(LogError::AmbiguousChannel {
                topics: many
                    .iter()
                    .map(|&i| {
                        format!(
                            "{} (channel id {})",
                            scan.channels[i].topic, scan.channels[i].id
                        )
                    })
                    .collect(),
            }),
        };
    }
    match with_acc.as_slice() {
        [one] => Ok(*one),
        [] => Err(LogError::NoCurrentChannel {
            fields: config.0.fields.joined(),
            channels: scan
                .channels
                .iter()
                .map(|c| {
                    format!(
                        "{} ({}): {}",
                        c.topic,
                        c.message_encoding,
                        c.decoder.clone().err().unwrap_or_default()
                    )
                })
                .collect(),
        }),
        many => {
            let default: Vec<usize> = many
                .iter()
                .copied()
                .filter(|&i| scan.channels[i].topic == model::DEFAULT_TOPIC)
                .collect();
            match default.as_slice() {
                [one] => Ok(*one),
                _ => Err(LogError::AmbiguousChannel {
                    topics: many
                        .iter()
                        .map(|&i| scan.channels[i].topic.clone())
                        .collect(),
                }),
            }
        }
    }
}

/// The checked result of one channel.
pub(crate) struct Finished {
    pub(crate) samples: [Vec<f64>; 3],
    pub(crate) times: Vec<u64>,
    pub(crate) rate_hz: f64,
    pub(crate) timing: TimingStats,
    pub(crate) warnings: Vec<Warning>,
    pub(crate) voltages: Option<[Vec<f64>; 3]>,
}

/// Turns an accumulator into samples, or the first error by severity.
pub(crate) fn finish(
    acc: Acc,
    topic: &str,
    config: &ValidReadConfig,
) -> Result<Finished, LogError> {
    let d = acc.data;
    if let Some(err) = d.failure {
        return Err(err);
    }
    if d.count == 0 {
        return Err(LogError::NoSamples {
            topic: topic.to_owned(),
        });
    }
    let timing = d.timing.finish();
    if let Some((phase, index, value)) = d.nonfinite {
        return Err(LogError::NonFinite {
            phase,
            index,
            value,
            count: d.nonfinite_count,
        });
    }
    let first = |e: &crate::TimeEvents| {
        (
            e.first_index.unwrap_or(0),
            e.first_time_ns.unwrap_or(0),
            e.next_time_ns.unwrap_or(0),
        )
    };
    if timing.backwards.count > 0 {
        let (i, prev, t) = first(&timing.backwards);
        return Err(LogError::BackwardsTime {
            index: i + 1,
            previous_ns: prev,
            time_ns: t,
            count: timing.backwards.count,
        });
    }
    if timing.duplicates.count > 0 {
        let (i, _, t) = first(&timing.duplicates);
        return Err(LogError::DuplicateTime {
            index: i + 1,
            time_ns: t,
            count: timing.duplicates.count,
        });
    }
    let mut warnings = Vec::new();
    let period = timing.nominal_period_ns;
    if timing.gaps.count > 0 {
        let (i, prev, t) = first(&timing.gaps);
        if !config.0.allow_gaps {
            return Err(LogError::Gap {
                index: i,
                gap_ns: t - prev,
                expected_ns: period.unwrap_or(f64::NAN),
                count: timing.gaps.count,
            });
        }
        warnings.push(Warning::Gaps {
            count: timing.gaps.count,
            first_index: i,
            largest_gap_ns: timing.largest_gap_ns,
            nominal_period_ns: period.unwrap_or(f64::NAN),
        });
    }
    let span = timing.last_time_ns - timing.first_time_ns;
    let measured = (d.count >= 2 && span > 0 && timing.gaps.count == 0)
        .then(|| (d.count - 1) as f64 * 1e9 / span as f64);
    let declared = match timing.period_source {
        Some(PeriodSource::BlockField) => d.block_rate_hz,
        Some(PeriodSource::ChannelMetadata) => d.declared_rate_hz,
        _ => None,
    };
    let rate_hz = match (declared, measured, period) {
        (Some(r), m, _) => {
            if let Some(m) = m {
                if ((m - r) / r).abs() > 0.01 {
                    warnings.push(Warning::DeclaredRateDisagrees {
                        declared_hz: r,
                        measured_hz: m,
                    });
                }
            }
            r
        }
        (None, Some(m), _) => m,
        (None, None, Some(p)) if d.count >= 2 => 1e9 / p,
        _ => {
            return Err(LogError::RateUnknown {
                topic: topic.to_owned(),
            })
        }
    };
    if let Some((at_index, then_hz)) = timing.segment_rates.first_change {
        let r = &timing.segment_rates;
        warnings.push(Warning::RateChanges {
            first_hz: r.first_hz,
            at_index,
            then_hz,
            range_hz: (r.min_hz, r.max_hz),
        });
    }
    if timing.excess_jitter_count > 0 {
        warnings.push(Warning::Jitter {
            count: timing.excess_jitter_count,
            max_jitter_ns: timing.max_jitter_ns,
            rms_jitter_ns: timing.rms_jitter_ns,
            nominal_period_ns: period.unwrap_or(f64::NAN),
        });
    }
    Ok(Finished {
        samples: d.samples,
        times: d.times,
        rate_hz,
        timing,
        warnings,
        voltages: d.volt.is_some().then_some(d.volts),
    })
}
