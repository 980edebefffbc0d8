//! What samples must be for their analysis to mean something, whatever they come from (a
//! file, a DAQ, a socket): a sample rate in the analysed range, and currents and voltages
//! small enough to square and sum. A [`crate::Diagnoser`] applies both, so an embedder gets
//! the refusals the command line gives; what only a file can show (a rate that changes, a
//! declared rate its timestamps contradict) is checked by [`crate::file`]
//! (`docs/design.md` §8.1).

use crate::DiagnoseError;

/// Sample rates motordiag imports and analyses, Hz: 100 Hz (a few samples per period of the
/// slowest supply a drive runs at) to 1 MHz (a one-second analysis window then holds a
/// million samples per phase). Outside it the windows either cannot resolve a supply
/// frequency or grow without bound.
pub const ANALYSIS_RATE_HZ: std::ops::RangeInclusive<f64> = 100.0..=1_000_000.0;

/// Largest current magnitude analysed (A). Far above any motor's current in any unit a
/// logger uses (a 1 MA motor logged in µA), and far below where the squares and sums of the
/// features overflow.
pub const MAX_CURRENT_A: f64 = 1e12;

/// Largest phase-voltage magnitude analysed (V): as [`MAX_CURRENT_A`], far above any
/// supply in any unit, far below where `Y₋·V₋` and the sums of the fit overflow.
pub const MAX_VOLTAGE_V: f64 = 1e12;

/// Refuses a sample rate outside [`ANALYSIS_RATE_HZ`]; `what` names where it came from (a
/// flag such as `--sample-rate-hz`, a file) in the message.
///
/// ```
/// use motordiag_diagnose::check_analysis_rate;
/// assert!(check_analysis_rate("--sample-rate-hz", 10_000.0).is_ok());
/// let e = check_analysis_rate("--sample-rate-hz", 50.0).unwrap_err();
/// assert!(e.to_string().starts_with("--sample-rate-hz: sample rate 50 Hz"));
/// ```
pub fn check_analysis_rate(what: &str, sample_rate_hz: f64) -> Result<(), DiagnoseError> {
    if ANALYSIS_RATE_HZ.contains(&sample_rate_hz) {
        return Ok(());
    }
    Err(DiagnoseError::RateOutOfRange {
        what: Some(what.to_owned()),
        sample_rate_hz,
    })
}

/// Refuses currents (and voltages, when given) too large to analyse (see [`MAX_CURRENT_A`],
/// [`MAX_VOLTAGE_V`]) with [`DiagnoseError::TooLarge`]; `first_index` is the index of the
/// first sample of `currents` in the stream, so that the error names the sample.
pub fn check_magnitudes(
    first_index: u64,
    currents: [&[f64]; 3],
    voltages: Option<[&[f64]; 3]>,
) -> Result<(), DiagnoseError> {
    let currents = ["ia", "ib", "ic"]
        .into_iter()
        .zip(currents)
        .map(|(n, s)| (n, s, MAX_CURRENT_A, "A"));
    let volts = ["va", "vb", "vc"]
        .into_iter()
        .zip(voltages.into_iter().flatten())
        .map(|(n, s)| (n, s, MAX_VOLTAGE_V, "V"));
    for (signal, samples, limit, unit) in currents.chain(volts) {
        // A branch-free pass per block (it vectorises; this runs on every sample of every
        // log), the position only in the block that has one.
        let found = samples
            .chunks(256)
            .enumerate()
            .find(|(_, b)| b.iter().fold(false, |any, x| any | (x.abs() > limit)))
            .and_then(|(k, b)| b.iter().position(|x| x.abs() > limit).map(|i| 256 * k + i));
        if let Some(i) = found {
            return Err(DiagnoseError::TooLarge {
                signal,
                sample: first_index + i as u64,
                value: samples[i],
                limit,
                unit,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn the_first_sample_too_large_is_named_with_its_index_in_the_stream() {
        let ok = [1.0; 600];
        let mut big = [1.0; 600];
        big[300] = -2e12;
        big[500] = 3e12;
        assert!(check_magnitudes(0, [&ok, &ok, &ok], Some([&ok, &ok, &ok])).is_ok());
        // A NaN is not "too large" (the feature extraction names it as not finite).
        let nan = [f64::NAN; 3];
        assert!(check_magnitudes(0, [&nan, &nan, &nan], None).is_ok());
        match check_magnitudes(1000, [&ok, &big, &ok], None).unwrap_err() {
            DiagnoseError::TooLarge {
                signal,
                sample,
                value,
                unit,
                ..
            } => {
                assert_eq!((signal, sample, value, unit), ("ib", 1300, -2e12, "A"));
            }
            other => panic!("{other:?}"),
        }
        let e = check_magnitudes(0, [&ok, &ok, &ok], Some([&ok, &ok, &big])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "vc sample 300 is -2e12 V: too large to analyse (at most 1e12 V); check the units of the log"
        );
        // At the limit itself: analysed.
        let edge = [MAX_CURRENT_A, -MAX_CURRENT_A];
        assert!(check_magnitudes(0, [&edge, &edge, &edge], None).is_ok());
    }

    #[test]
    fn the_analysed_rates_are_100_hz_to_1_mhz_and_the_message_names_the_source() {
        for fs in [100.0, 1e6, 10_000.0] {
            assert!(check_analysis_rate("x", fs).is_ok(), "{fs}");
        }
        for fs in [99.999, 1e6 + 1.0, 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = check_analysis_rate("log.mcap", fs).unwrap_err().to_string();
            assert!(e.starts_with("log.mcap: sample rate "), "{e}");
            assert!(e.contains("100 Hz to 1 MHz"), "{e}");
        }
    }
}
