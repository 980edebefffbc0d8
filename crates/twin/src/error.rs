//! The crate's error type.

/// Everything that can go wrong when building or running the twin.
///
/// Configuration is validated once, before any integration starts, so a simulation never runs
/// on bad parameters; every variant says what was wrong and what to try.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum TwinError {
    /// A parameter is out of its physical range (negative resistance, zero inductance, NaN...).
    #[error("parameter `{name}` = {value}: {requirement}; fix the configuration or motor file")]
    InvalidParameter {
        /// Field name, as in the configuration structs (e.g. `stator_resistance_ohm`).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// The output period is not an integer multiple of the internal integration step.
    #[error(
        "output period {output_period_s} s (1 / sample rate) is not an integer multiple of the \
         internal step {internal_step_s} s; choose an internal step that divides it, or leave \
         it unset to pick one automatically"
    )]
    StepNotDivisor {
        /// The requested internal RK4 step (s).
        internal_step_s: f64,
        /// The output sample period (s).
        output_period_s: f64,
    },
    /// The internal step is outside the RK4 stability region of the machine's fastest mode.
    #[error(
        "internal step {internal_step_s} s is larger than RK4 stability allows for this motor \
         ({max_stable_step_s:.3e} s); use a smaller step or a higher sample rate"
    )]
    UnstableStep {
        /// The requested internal RK4 step (s).
        internal_step_s: f64,
        /// The largest stable step found for this motor and supply (s).
        max_stable_step_s: f64,
    },
    /// The load cannot be carried: no stable operating point between synchronous speed and
    /// pull-out.
    #[error(
        "the load ({load_torque_nm:.4} N·m near synchronous speed) exceeds what the motor can \
         carry at {frequency_hz} Hz (pull-out torque {pullout_torque_nm:.4} N·m); reduce the \
         load or raise the supply frequency or voltage"
    )]
    NoOperatingPoint {
        /// Supply frequency of the attempt (Hz).
        frequency_hz: f64,
        /// Load torque plus friction at pull-out speed (N·m).
        load_torque_nm: f64,
        /// The largest motoring torque found on the torque-slip curve (N·m).
        pullout_torque_nm: f64,
    },
    /// The simulation would produce more samples than this crate allows in memory.
    #[error(
        "{samples} samples requested (duration x sample rate); the limit is {limit}: simulate \
         in shorter pieces"
    )]
    TooManySamples {
        /// Requested number of output samples.
        samples: f64,
        /// The limit.
        limit: usize,
    },
    /// The integration left the finite numbers: the motor's parameters are implausible (a
    /// pole-pair count or inductances no motor has) for the step the run takes.
    #[error(
        "the simulation diverged (a state that is not finite at output sample {sample}, \
         t = {time_s} s): check the motor parameters (pole pairs, inductances, resistances)"
    )]
    Diverged {
        /// First output sample whose state is not finite.
        sample: usize,
        /// Its clock time (s).
        time_s: f64,
    },
    /// A nameplate whose data no equivalent circuit reproduces.
    #[error("nameplate: {reason}")]
    InconsistentNameplate {
        /// What contradicts what, with the numbers.
        reason: String,
    },
    /// A motor-parameter text (TOML or JSON) could not be parsed.
    #[error("the text is not {format} motor parameters")]
    Parse {
        /// `"TOML"` or `"JSON"`.
        format: &'static str,
        /// The parser's error (line and column included where the parser gives them).
        #[source]
        source: std::sync::Arc<dyn std::error::Error + Send + Sync>,
    },
}
