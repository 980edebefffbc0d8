//! The healthy twin reference of the diagnosis page: which motor it runs, at which operating
//! point, and where each choice came from (`docs/design.md` §10.8).

use motordiag_diagnose::{Baseline, MotorRecord};
use motordiag_experiment::{Condition, LoadSpec, MotorSpec, Noise, CONDITION_RECORD, MOTOR_RECORD};
use motordiag_log::{CurrentLog, MetadataRecord};
use motordiag_twin::{Fault, Load, MotorParams, SimConfig};

use super::{Result, REFERENCE_SEED};

/// What the healthy twin reference ran, and where each choice came from.
pub(super) struct Reference {
    pub(super) config: SimConfig,
    pub(super) sources: Vec<(String, String)>,
    /// The motor's own healthy baseline, when the reference is a calibrated motor.
    pub(super) baseline: Option<Baseline>,
}

/// The motor of the healthy twin reference, in the order
/// [`diagnosis_report`](super::diagnosis_report) documents.
pub(super) enum ReferenceMotor<'a> {
    /// A calibrated motor (`report --motor PROFILE`, or the model's record), and why.
    Calibrated(&'a MotorRecord, String),
    /// From the log's metadata, or the default motor.
    FromLog,
}

/// The healthy twin of a calibrated motor at the log's estimated supply frequency, sample
/// rate and analysed duration (`docs/design.md` §10.8): everything else is the motor's
/// calibrated operating point as its record holds it.
pub(super) fn calibrated_reference(
    m: &MotorRecord,
    why: &str,
    supply_hz: f64,
    fs: f64,
    samples: usize,
) -> Reference {
    let mut config = m.twin.clone();
    config.supply.frequency_hz = supply_hz;
    config.supply.ramp = None;
    config.fault = Fault::healthy();
    config.sample_rate_hz = fs;
    config.duration_s = samples as f64 / fs;
    config.sensor.seed = REFERENCE_SEED;
    config.record_voltages = false;
    let sources = calibrated_sources(m, why, &config, samples);
    Reference {
        config,
        sources,
        baseline: Some(m.baseline.clone()),
    }
}

/// The sources table of a calibrated motor's reference `config`: the profile and why it was
/// drawn, its circuit, load, sensors, noise, supply, and the sampling of the analysed window.
fn calibrated_sources(
    m: &MotorRecord,
    why: &str,
    config: &SimConfig,
    samples: usize,
) -> Vec<(String, String)> {
    let (supply_hz, fs) = (config.supply.frequency_hz, config.sample_rate_hz);
    let p = &config.motor;
    let name = m.profile.as_deref().unwrap_or("(unnamed profile)");
    let load = match config.load {
        Load::Constant { torque_nm } => format!("const:{torque_nm:.4} N·m"),
        Load::Fan {
            coefficient_nm_s_per_rad,
        } => format!("fan:{coefficient_nm_s_per_rad}"),
    };
    let s = &config.sensor;
    let harmonics = if config.supply.harmonics.is_empty() {
        "none".to_string()
    } else {
        config
            .supply
            .harmonics
            .iter()
            .map(|h| format!("order {} {:.3} %", h.order, 100.0 * h.fraction))
            .collect::<Vec<_>>()
            .join(", ")
    };
    vec![
        ("motor profile".into(), format!("{name} ({why})")),
        (
            "motor".into(),
            format!(
                "the profile's calibrated circuit: Rs {:.4} Ω, Rr {:.4} Ω, Lls {:.2} mH, \
                 Llr {:.2} mH, Lm {:.1} mH, {} pole pairs, {:.1} V peak at {} Hz",
                p.stator_resistance_ohm,
                p.rotor_resistance_ohm,
                1e3 * p.stator_leakage_h,
                1e3 * p.rotor_leakage_h,
                1e3 * p.magnetizing_h,
                p.pole_pairs,
                p.rated_voltage_peak_v,
                p.rated_frequency_hz
            ),
        ),
        (
            "load".into(),
            format!("{load} (the profile's mean fitted load)"),
        ),
        (
            "current sensors".into(),
            format!(
                "gains {:.4}, {:.4}, {:.4} (the current scale included: the twin's currents \
                 are in the log's units), offsets {:.4}, {:.4}, {:.4} (the profile's)",
                s.gain[0], s.gain[1], s.gain[2], s.offset_a[0], s.offset_a[1], s.offset_a[2]
            ),
        ),
        (
            "sensor noise".into(),
            format!(
                "{:.4} rms (the profile's; its recorded interference is not replayed)",
                s.noise_std_a
            ),
        ),
        (
            "supply".into(),
            format!(
                "{supply_hz:.3} Hz (estimated from the log), V/f, equivalent unbalance \
                 |V−|/|V+| = {:.3} % at {:.1}° (the profile's common unbalance: winding \
                 asymmetry and supply unbalance as one term), harmonics: {harmonics}",
                100.0 * config.supply.negative_sequence_fraction,
                config.supply.negative_sequence_angle_rad.to_degrees()
            ),
        ),
        (
            "sampling".into(),
            format!(
                "{fs} Hz, {samples} samples ({:.3} s, the analysed window)",
                samples as f64 / fs
            ),
        ),
        ("noise seed".into(), REFERENCE_SEED.to_string()),
    ]
}

/// The Metadata record `name` of a log.
pub(super) fn record<'a>(log: &'a CurrentLog, name: &str) -> Option<&'a MetadataRecord> {
    log.metadata.iter().find(|r| r.name == name)
}

/// Motor parameters rebuilt from a `motor` Metadata record (values are JSON texts).
fn motor_from_record(rec: &MetadataRecord) -> Option<MotorParams> {
    let object: serde_json::Map<String, serde_json::Value> = rec
        .entries
        .iter()
        .map(|(k, v)| serde_json::from_str(v).map(|v| (k.clone(), v)))
        .collect::<std::result::Result<_, _>>()
        .ok()?;
    serde_json::from_value(serde_json::Value::Object(object)).ok()
}

/// The healthy twin run to draw beside a log without a calibrated motor: the log's estimated
/// supply frequency, sample rate and analysed duration; motor ([`log_motor`]), load
/// ([`log_load`]) and sensor ([`log_sensor`]) from its metadata when present, else the
/// default motor (and the sources say why).
pub(super) fn reference_condition(
    log: &CurrentLog,
    supply_hz: f64,
    samples: usize,
) -> Result<Reference> {
    let cond = record(log, CONDITION_RECORD).map(|r| &r.entries);
    let get = |k: &str| cond.and_then(|c| c.get(k)).map(|s| s.trim().to_string());
    let mut sources = Vec::new();
    let motor = log_motor(log, get("motor"), &mut sources)?;
    let load = log_load(get("load"), &mut sources);
    let (noise_a, adc_lsb_a) = log_sensor(&get, &mut sources);
    let fs = log.sample_rate_hz;
    sources.push((
        "supply".into(),
        format!("{supply_hz:.3} Hz (estimated from the log), V/f, balanced"),
    ));
    sources.push((
        "sampling".into(),
        format!(
            "{fs} Hz, {samples} samples ({:.3} s, the analysed window)",
            samples as f64 / fs
        ),
    ));
    sources.push(("noise seed".into(), REFERENCE_SEED.to_string()));
    let healthy = Fault::healthy();
    let condition = Condition {
        supply_hz,
        load,
        fault_resistance_ohm: healthy.resistance_ohm,
        noise: Noise::Amperes(noise_a),
        adc_lsb_a,
        duration_s: samples as f64 / fs,
        sample_rate_hz: fs,
        seed: REFERENCE_SEED,
        ..Condition::new(motor)
    };
    Ok(Reference {
        config: condition.sim_config()?,
        sources,
        baseline: None,
    })
}

/// The reference's motor: the log's `motor` record, else the preset its `condition` record
/// names (`motor_name`), else the paper's 500 W motor; its source added to `sources`.
fn log_motor(
    log: &CurrentLog,
    motor_name: Option<String>,
    sources: &mut Vec<(String, String)>,
) -> Result<MotorSpec> {
    Ok(
        match (
            record(log, MOTOR_RECORD).and_then(motor_from_record),
            &motor_name,
        ) {
            (Some(params), name) => {
                let name = name.clone().unwrap_or_else(|| "from the log".into());
                sources.push((
                    "motor".into(),
                    format!("{name}: parameters from the log's motor metadata"),
                ));
                MotorSpec {
                    name,
                    params,
                    installation: None,
                }
            }
            (None, Some(name)) if MotorSpec::PRESETS.contains(&name.as_str()) => {
                sources.push(("motor".into(), format!("{name} (log metadata)")));
                MotorSpec::resolve(name)?
            }
            _ => {
                sources.push((
                    "motor".into(),
                    "paper-500w (default: the log's metadata names no motor and the model \
                     records none; give --motor PROFILE, or a model from train --motor, to \
                     draw your own motor)"
                        .into(),
                ));
                MotorSpec::resolve("paper-500w")?
            }
        },
    )
}

/// The reference's load: the log's `load` (`given`), else the motor's fan; its source
/// added to `sources`.
fn log_load(given: Option<String>, sources: &mut Vec<(String, String)>) -> LoadSpec {
    match given.map(|l| l.parse::<LoadSpec>()) {
        Some(Ok(load)) => {
            sources.push(("load".into(), format!("{load} (log metadata)")));
            load
        }
        Some(Err(e)) => {
            sources.push((
                "load".into(),
                format!("fan (default: the log's load could not be read: {e})"),
            ));
            LoadSpec::DefaultFan
        }
        None => {
            sources.push((
                "load".into(),
                "fan (default: the motor's fan load; the log's metadata names no load)".into(),
            ));
            LoadSpec::DefaultFan
        }
    }
}

/// The reference's sensor noise (A rms) and ADC step (A) from the log's `condition` entries
/// (`get`), 0 when absent; their sources added to `sources`.
fn log_sensor(
    get: &dyn Fn(&str) -> Option<String>,
    sources: &mut Vec<(String, String)>,
) -> (f64, f64) {
    let noise_a = match get("noise_std_a").map(|n| n.parse::<f64>()) {
        Some(Ok(a)) if a.is_finite() && a >= 0.0 => {
            sources.push((
                "sensor noise".into(),
                format!("{a:.4} A rms (log metadata)"),
            ));
            a
        }
        _ => {
            sources.push((
                "sensor noise".into(),
                "none (the log's metadata gives no noise_std_a)".into(),
            ));
            0.0
        }
    };
    // The ADC step is part of the sensor: quantise the twin like the log when it says how.
    let adc_lsb_a = match get("adc_lsb_a").map(|n| n.parse::<f64>()) {
        Some(Ok(a)) if a.is_finite() && a > 0.0 => {
            sources.push(("ADC step".into(), format!("{a} A (log metadata)")));
            a
        }
        _ => 0.0,
    };
    (noise_a, adc_lsb_a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motor_parameters_round_trip_through_metadata() {
        let params = MotorParams::abb_2k2();
        let rec = MetadataRecord {
            name: MOTOR_RECORD.into(),
            entries: serde_json::to_value(&params)
                .unwrap()
                .as_object()
                .unwrap()
                .iter()
                .map(|(k, v)| (k.clone(), v.to_string()))
                .collect(),
        };
        assert_eq!(motor_from_record(&rec), Some(params));
    }
}
