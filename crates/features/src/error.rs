//! The error type of the crate.

/// Everything that can go wrong when computing features.
///
/// Every variant names the offending quantity and says what to try instead; callers (the CLI)
/// add the file or window context.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FeatureError {
    /// The three phase slices (or a series and its expected length) differ in length.
    #[error(
        "phase lengths differ: ia has {ia} samples, ib {ib}, ic {ic}; pass three equally long slices"
    )]
    LengthMismatch {
        /// Samples in phase a.
        ia: usize,
        /// Samples in phase b.
        ib: usize,
        /// Samples in phase c.
        ic: usize,
    },
    /// A sample is NaN or infinite.
    #[error(
        "{signal} sample {index} is not finite ({value}); drop or repair the bad samples first"
    )]
    NonFinite {
        /// Which signal (`"ia"`, `"ib"`, `"ic"`, `"series"`).
        signal: &'static str,
        /// Index of the first bad sample.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// The signal carries no variation, so there is nothing to estimate.
    #[error("{signal} is constant (every sample equals {value}); check the sensor and the channel mapping")]
    ConstantSignal {
        /// Which signal.
        signal: &'static str,
        /// The constant value.
        value: f64,
    },
    /// The sample rate is not a positive finite number.
    #[error("sample rate {} Hz is not a positive finite number", shown(.sample_rate_hz))]
    BadSampleRate {
        /// The rejected sample rate.
        sample_rate_hz: f64,
    },
    /// The window holds too few samples to resolve the lowest searched frequency.
    #[error(
        "window of {samples} samples at {} Hz spans {periods:.2} periods of the lowest searched \
         frequency {} Hz; at least {min_periods} are needed: use a longer window or raise the lower frequency bound",
        shown(.sample_rate_hz), shown(.min_hz)
    )]
    WindowTooShort {
        /// Samples in the window.
        samples: usize,
        /// Sample rate, Hz.
        sample_rate_hz: f64,
        /// Lowest searched frequency, Hz.
        min_hz: f64,
        /// Periods of `min_hz` the window spans.
        periods: f64,
        /// Periods required.
        min_periods: f64,
    },
    /// The frequency search range is empty, not finite, or reaches DC or Nyquist.
    #[error(
        "frequency range {}..{} Hz is invalid at {} Hz sampling: need \
         0 < min < max <= {limit_hz:.3} Hz (Nyquist less two frequency bins)",
        shown(.min_hz), shown(.max_hz), shown(.sample_rate_hz)
    )]
    BadFrequencyRange {
        /// Lower bound, Hz.
        min_hz: f64,
        /// Upper bound, Hz.
        max_hz: f64,
        /// Sample rate, Hz.
        sample_rate_hz: f64,
        /// Highest admissible upper bound, Hz.
        limit_hz: f64,
    },
    /// A configuration value is out of its domain.
    #[error("invalid configuration: {field} = {value}: {reason}")]
    BadConfig {
        /// Dotted name of the field, e.g. `ami.bins`.
        field: &'static str,
        /// The rejected value, rendered.
        value: String,
        /// What is allowed.
        reason: &'static str,
    },
    /// The phase voltages do not have the currents' number of samples.
    #[error(
        "the phase voltages have {va}, {vb} and {vc} samples but the currents {currents}; record va, vb, vc on the currents' clock"
    )]
    VoltageLengthMismatch {
        /// Samples of each current.
        currents: usize,
        /// Samples of va.
        va: usize,
        /// Samples of vb.
        vb: usize,
        /// Samples of vc.
        vc: usize,
    },
    /// The phase voltages (or currents) have no positive-sequence fundamental at f̂ above
    /// their fit's noise: a dead, disconnected or mis-wired channel.
    #[error("the phase {signal} have no positive-sequence fundamental at {frequency_hz:.3} Hz above their noise; check the channels and their order")]
    NoPositiveSequence {
        /// `"voltages"` or `"currents"`.
        signal: &'static str,
        /// The supply frequency of the window, Hz.
        frequency_hz: f64,
    },
    /// A voltage feature came out infinite or NaN: the window's voltages or currents are
    /// out of the range the sequence fit and `Y₋·V₋` can carry.
    #[error("the voltage feature `{feature}` of the window is not finite ({value}); check the units and the range of the phase voltages")]
    VoltageFeatureNotFinite {
        /// The feature's name (in [`crate::VOLTAGE_FEATURES`]).
        feature: &'static str,
        /// Its value.
        value: f64,
    },
    /// The feature set uses the phase voltages and none were given.
    #[error("the voltage features need the phase voltages va, vb, vc beside the currents, and none were given")]
    MissingVoltages,
    /// The series is too short for the requested lags or window.
    #[error("series of {samples} samples is too short: {needed} are needed ({what})")]
    TooShort {
        /// Samples available.
        samples: usize,
        /// Samples needed.
        needed: usize,
        /// What needed them.
        what: &'static str,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, FeatureError>;

/// Checks that every sample of `x` is finite.
pub(crate) fn check_finite(signal: &'static str, x: &[f64]) -> Result<()> {
    // A branch-free pass per block vectorises; the position is searched only on failure.
    let finite = x
        .chunks(512)
        .all(|block| block.iter().fold(true, |ok, v| ok & v.is_finite()));
    if finite {
        return Ok(());
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(FeatureError::NonFinite {
            signal,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Checks that the three phases are equally long and finite (the first non-finite sample of
/// phase a, then b, then c, is the error); returns their length.
///
/// # Errors
/// [`FeatureError::LengthMismatch`] or [`FeatureError::NonFinite`].
pub fn check_phases(phases: [&[f64]; 3]) -> Result<usize> {
    let [a, b, c] = phases;
    if a.len() != b.len() || a.len() != c.len() {
        return Err(FeatureError::LengthMismatch {
            ia: a.len(),
            ib: b.len(),
            ic: c.len(),
        });
    }
    check_finite("ia", a)?;
    check_finite("ib", b)?;
    check_finite("ic", c)?;
    Ok(a.len())
}

/// Checks a sample rate.
pub(crate) fn check_sample_rate(sample_rate_hz: f64) -> Result<()> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(FeatureError::BadSampleRate { sample_rate_hz })
    }
}

/// A number for a message, short whatever its size: as Rust writes it when it is 0 or its
/// magnitude lies in [1e-4, 1e9) (`0.5`, `60`, `1000000`), else in scientific notation
/// (`1e-300`, `1e12`, `-4e9`): never hundreds of digits.
pub fn readable(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Formats a float compactly, as labels, file names and metadata spell it: at most 6
/// decimals, trailing zeros removed (`0.5`, `5`, never `-0`).
///
/// ```
/// assert_eq!(motordiag_features::trim_float(0.5), "0.5");
/// assert_eq!(motordiag_features::trim_float(5.0), "5");
/// assert_eq!(motordiag_features::trim_float(-0.0000001), "0");
/// ```
pub fn trim_float(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// [`readable`] of a field, in the messages above.
fn shown(x: &f64) -> String {
    readable(*x)
}
