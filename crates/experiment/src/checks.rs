//! What a log must be for its analysis to mean something, beyond what the reader checks: one
//! sample rate throughout, the one it declares, and currents and voltages small enough to
//! square and sum.

use std::path::Path;

use motordiag_log::{ReadOutcome, Warning};

use crate::error::{invalid, Context, Result};

/// Largest current magnitude analysed (A). Far above any motor's current in any unit a
/// logger uses (a 1 MA motor logged in µA), and far below where the squares and sums of the
/// features overflow.
pub const MAX_CURRENT_A: f64 = 1e12;

/// Refuses a log whose declared rate the timestamps contradict or whose rate changes: every
/// frequency computed from it at one rate (the supply frequency, the harmonics) would be
/// wrong over part of it or all of it, so it is not diagnosed at all.
pub(crate) fn steady_rate(path: &Path, warnings: &[Warning]) -> Result<()> {
    for w in warnings {
        if let Warning::RateChanges {
            first_hz,
            at_index,
            then_hz,
            ..
        } = w
        {
            invalid!(
                "{}: not analysed: the sample rate changes within the file (the timestamps give {first_hz:.3} Hz at first, {then_hz:.3} Hz from sample {at_index} on); split the log where its rate changes",
                path.display()
            );
        }
    }
    for w in warnings {
        if let Warning::DeclaredRateDisagrees {
            declared_hz,
            measured_hz,
        } = w
        {
            invalid!(
                "{}: not analysed: it declares a sample rate of {declared_hz} Hz but its timestamps give {measured_hz:.3} Hz; fix the declared rate (`import --sample-rate-hz`)",
                path.display()
            );
        }
    }
    Ok(())
}

/// Largest phase-voltage magnitude analysed (V): as [`MAX_CURRENT_A`], far above any
/// supply in any unit, far below where `Y₋·V₋` and the sums of the fit overflow.
pub const MAX_VOLTAGE_V: f64 = 1e12;

/// Refuses currents (and voltages, when given) too large to analyse (see [`MAX_CURRENT_A`],
/// [`MAX_VOLTAGE_V`]); `first_index` is the index of the first sample of `phases` in the log.
pub(crate) fn magnitudes(
    first_index: u64,
    phases: [&[f64]; 3],
    voltages: Option<[&[f64]; 3]>,
) -> Result<()> {
    let currents = ["ia", "ib", "ic"].into_iter().zip(phases);
    let volts = ["va", "vb", "vc"]
        .into_iter()
        .zip(voltages.into_iter().flatten());
    for (name, signal) in currents.chain(volts) {
        let (limit, unit) = if name.starts_with('i') {
            (MAX_CURRENT_A, "A")
        } else {
            (MAX_VOLTAGE_V, "V")
        };
        // A branch-free pass per block (it vectorises; this runs on every sample of every
        // log), the position only in the block that has one.
        let found = signal
            .chunks(256)
            .enumerate()
            .find(|(_, b)| b.iter().fold(false, |any, x| any | (x.abs() > limit)))
            .and_then(|(k, b)| b.iter().position(|x| x.abs() > limit).map(|i| 256 * k + i));
        if let Some(i) = found {
            invalid!(
                "{name} sample {} is {:e} {unit}: too large to analyse (at most {limit:e} {unit}); check the units of the log",
                first_index + i as u64,
                signal[i]
            );
        }
    }
    Ok(())
}

/// Refuses a log whose sample rate is outside
/// [`ANALYSIS_RATE_HZ`](motordiag_log::ANALYSIS_RATE_HZ) before any window is sized by it.
pub(crate) fn analysis_rate(path: &Path, sample_rate_hz: f64) -> Result<()> {
    motordiag_log::check_analysis_rate(&path.display().to_string(), sample_rate_hz)?;
    Ok(())
}

/// The refusals of a log read whole: its rate must stay steady and lie in the analysed range
/// ([`steady_rate`], [`analysis_rate`]), its currents and voltages must be small enough to
/// analyse ([`magnitudes`]). `path` names the log.
pub(crate) fn whole_log(path: &Path, read: &ReadOutcome) -> Result<()> {
    steady_rate(path, &read.warnings)?;
    analysis_rate(path, read.log.sample_rate_hz)?;
    let log = &read.log;
    magnitudes(
        0,
        [&log.ia, &log.ib, &log.ic],
        read.voltages.as_ref().map(|[a, b, c]| [a.as_slice(), b, c]),
    )
    .context_with(|| format!("analysing {}", path.display()))
}
