//! The pages: the diagnosis report of one log (the verdict of `diagnose` first, then the
//! phase currents, the Park's vector locus, the Park modulus and the auto mutual
//! information, each beside a healthy twin reference), and the evaluation report (Table 1,
//! confusion matrices, detectability heat maps).
//!
//! The page builders are pure functions of their inputs ([`diagnosis_report`] reads the log
//! and runs the twin, [`evaluation_report`] only formats an [`Evaluation`]);
//! [`BuiltReport::write`] writes the page and every figure as its own file, each atomically.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::Path;

use motordiag_diagnose::{diagnose_file, Baseline, DiagnosisModel, FileVerdict, MotorRecord};
use motordiag_experiment::{
    feature_set_name, read_head, Cell, Condition, Context as _, Detectability, EvaluateConfig,
    Evaluation, LoadSpec, MotorSpec, Noise, Row, CONDITION_RECORD, MOTOR_RECORD,
};
use motordiag_features::{ami, extract_window, park, park_modulus};
use motordiag_log::{CurrentLog, MetadataRecord};
use motordiag_twin::{Fault, Load, MotorParams, SimConfig};

use crate::phasors::Measured;
use crate::{
    AmiCurve, Block, Confusion, FaultRegion, HeatMap, LocusData, MetricsRow, ReportError, Section,
    Series, Svg, TimeSeries, Verdict, VerdictLevel,
};

type Result<T, E = ReportError> = std::result::Result<T, E>;

/// Noise seed of the healthy twin reference (fixed, so a report is reproducible).
pub const REFERENCE_SEED: u64 = 1;

/// A page and its figures, ready to write.
#[derive(Debug, Clone)]
pub struct BuiltReport {
    /// The page.
    pub page: crate::Report,
    /// Every figure with its file stem for `--svg DIR`, in page order.
    pub figures: Vec<(String, Svg)>,
    /// Stems of figures this kind of page draws for some logs but not for this one (the
    /// phasor diagram of a log without voltages): `write` removes an old `DIR/<stem>.svg`
    /// that motordiag wrote, so that the folder never holds figures of two logs.
    pub not_drawn: Vec<String>,
}

/// The numbers of a diagnosis report that tests and callers may want without parsing HTML.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnosisFigures {
    /// Axis ratio (≥ 1) of the log's Park's vector locus over the analysed window.
    pub axis_ratio: f64,
    /// The same for the healthy twin reference.
    pub reference_axis_ratio: f64,
    /// Estimated supply frequency of the analysed window (Hz).
    pub supply_hz: f64,
    /// The log's positive-sequence fundamental over the analysed window (peak, its units).
    pub current_peak: f64,
    /// The same for the healthy twin reference.
    pub reference_current_peak: f64,
    /// The sequence components of the analysed window and the healthy twin's expectation,
    /// when the log has phase voltages (then the page has the phasor diagram).
    pub sequences: Option<crate::SequenceComponents>,
}

impl BuiltReport {
    /// Writes the figures into `svg_dir` (when given) and then the page to `html`, each
    /// through a temporary file renamed into place.
    ///
    /// Nothing it writes or removes may be one of `inputs` (the log, the model, the
    /// manifest), nor two of its outputs one file (the page and a figure). In the figure
    /// folder it replaces only figures motordiag wrote, and of the figures this page does
    /// not draw ([`BuiltReport::not_drawn`]) it removes only those (see
    /// [`crate::FIGURE_MARK`]).
    ///
    /// # Errors
    /// A figure name that is not a plain file stem, an output that is an input or another
    /// output, a file in the figure folder that motordiag did not write
    /// ([`ReportError::NotOurFigure`]), or an I/O failure (with the path).
    pub fn write(&self, inputs: &[&Path], html: &Path, svg_dir: Option<&Path>) -> Result<()> {
        // Every file is written whole before any is renamed into place: a failure while
        // writing (a full disk) leaves none of them, and no folder made for them. The renames
        // come last, one by one; a rename that fails (rare: the folder vanished) can leave
        // the figures renamed before it.
        let staged = match svg_dir {
            Some(dir) => {
                let named: Vec<(&str, &Svg)> =
                    self.figures.iter().map(|(n, s)| (n.as_str(), s)).collect();
                let stale: Vec<&str> = self.not_drawn.iter().map(String::as_str).collect();
                Some(crate::files::stage_beside(
                    dir,
                    &named,
                    &stale,
                    inputs,
                    &[html],
                )?)
            }
            None => {
                motordiag_output::check_distinct(inputs, &[html])
                    .map_err(|e| ReportError::Experiment(e.into()))?;
                None
            }
        };
        let io = |what: &str, source| ReportError::Io {
            context: format!("{what} {}", html.display()),
            source,
        };
        let mut file = motordiag_output::AtomicFile::create(html)
            .context_with(|| format!("creating {}", html.display()))?;
        file.file()
            .write_all(crate::render_html(&self.page).as_bytes())
            .map_err(|e| io("writing", e))?;
        if let Some(staged) = staged {
            staged.commit()?;
        }
        file.commit()
            .context_with(|| format!("writing {}", html.display()))?;
        Ok(())
    }
}

/// What the healthy twin reference ran, and where each choice came from.
struct Reference {
    config: SimConfig,
    sources: Vec<(String, String)>,
    /// The motor's own healthy baseline, when the reference is a calibrated motor.
    baseline: Option<Baseline>,
}

/// The motor of the healthy twin reference, in the order [`diagnosis_report`] documents.
enum ReferenceMotor<'a> {
    /// A calibrated motor (`report --motor PROFILE`, or the model's record), and why.
    Calibrated(&'a MotorRecord, String),
    /// From the log's metadata, or the default motor.
    FromLog,
}

/// The healthy twin of a calibrated motor at the log's estimated supply frequency, sample
/// rate and analysed duration (`docs/design.md` §10.8): everything else is the motor's
/// calibrated operating point as its record holds it.
fn calibrated_reference(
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
    let sources = vec![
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
    ];
    Reference {
        config,
        sources,
        baseline: Some(m.baseline.clone()),
    }
}

fn record<'a>(log: &'a CurrentLog, name: &str) -> Option<&'a MetadataRecord> {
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
/// supply frequency, sample rate and analysed duration; motor, load and noise from its
/// metadata when present, else the default motor (and the sources say why).
fn reference_condition(log: &CurrentLog, supply_hz: f64, samples: usize) -> Result<Reference> {
    let cond = record(log, CONDITION_RECORD).map(|r| &r.entries);
    let get = |k: &str| cond.and_then(|c| c.get(k)).map(|s| s.trim().to_string());
    let mut sources = Vec::new();
    let motor_name = get("motor");
    let motor = match (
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
    };
    let load = match get("load").map(|l| l.parse::<LoadSpec>()) {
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
    };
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
        motor,
        supply_hz,
        load,
        fault_fraction: 0.0,
        fault_resistance_ohm: healthy.resistance_ohm,
        fault_phase: None,
        fault_onset_s: None,
        noise: Noise::Amperes(noise_a),
        unbalance_pct: 0.0,
        unbalance_angle_deg: 0.0,
        adc_lsb_a,
        voltage_noise_pct: None,
        duration_s: samples as f64 / fs,
        sample_rate_hz: fs,
        seed: REFERENCE_SEED,
    };
    Ok(Reference {
        config: condition.sim_config()?,
        sources,
        baseline: None,
    })
}

/// The curves of one set of three phase currents (the log's window or the twin's run).
struct Curves {
    series: Series,
    locus: LocusData,
    modulus: TimeSeries,
    ami: AmiCurve,
}

fn curves(phases: [&[f64]; 3], fs: f64, max_lag: usize, model: &DiagnosisModel) -> Result<Curves> {
    let n = phases[0].len();
    let t_s: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let p = park(phases[0], phases[1], phases[2]).context("computing the Park's vector")?;
    let modulus =
        park_modulus(phases[0], phases[1], phases[2]).context("computing the Park modulus")?;
    let ami_nats = ami(&modulus, max_lag, &model.features().config.ami)
        .context("computing the auto mutual information of the Park modulus")?;
    Ok(Curves {
        series: Series {
            t_s: t_s.clone(),
            ia_amp: phases[0].to_vec(),
            ib_amp: phases[1].to_vec(),
            ic_amp: phases[2].to_vec(),
        },
        locus: LocusData {
            id_amp: p.d,
            iq_amp: p.q,
        },
        modulus: TimeSeries {
            t_s,
            values: modulus,
        },
        ami: AmiCurve {
            lags: (0..=max_lag).collect(),
            ami_nats,
        },
    })
}

/// The verdict block: `diagnose`'s verdict, with its JSON verbatim.
fn verdict_block(
    v: &FileVerdict,
    model_name: &str,
    baseline: Option<&Baseline>,
) -> Result<Verdict> {
    use motordiag_diagnose::Verdict as V;
    let lv = &v.verdict;
    let (level, headline) = match &lv.verdict {
        V::Fault { class, .. } => (
            VerdictLevel::Fault,
            format!("Stator inter-turn fault (class {class})"),
        ),
        V::Healthy { .. } => (
            VerdictLevel::Healthy,
            "Healthy: no stator inter-turn fault found".to_string(),
        ),
        V::CannotTell { .. } => (VerdictLevel::Unknown, "Cannot tell".to_string()),
    };
    let mut facts = vec![
        ("diagnosis".to_string(), lv.sentence.clone()),
        (
            "class".to_string(),
            lv.verdict.class().unwrap_or("cannot tell").to_string(),
        ),
        (
            "probability".to_string(),
            match &lv.verdict {
                // No class, so no probability of one: a dash, not 0.00.
                V::CannotTell { .. } => "—".to_string(),
                v => format!("{:.2}", v.probability()),
            },
        ),
        (
            "windows".to_string(),
            match &lv.verdict {
                V::CannotTell { .. } => format!(
                    "{} analysed, {} with a verdict; agreement —",
                    lv.windows, lv.decided
                ),
                _ => format!(
                    "{} analysed, {} with a verdict, {:.0} % of those agree",
                    lv.windows,
                    lv.decided,
                    100.0 * lv.agreement
                ),
            },
        ),
    ];
    if let Some(t) = lv.onset_s {
        facts.push(("fault onset".to_string(), format!("{t:.2} s")));
    }
    if let Some(f) = lv.supply_hz {
        facts.push((
            "supply frequency (mean over windows)".to_string(),
            format!("{f:.3} Hz"),
        ));
    }
    if let Some(r) = lv.ripple_2f_rel {
        facts.push((
            "relative 2f ripple of the Park modulus".to_string(),
            if r.se.is_finite() {
                format!(
                    "{:.3} % ± {:.3} % (mean ± standard error over windows)",
                    100.0 * r.mean,
                    100.0 * r.se
                )
            } else {
                format!("{:.3} % (one window: no standard error)", 100.0 * r.mean)
            },
        ));
        facts.extend(baseline_fact(baseline, "relative 2f ripple"));
    }
    facts.push(("model".to_string(), model_name.to_string()));
    Ok(Verdict {
        headline,
        level,
        facts,
        json: Some(serde_json::to_string_pretty(v)?),
    })
}

fn figure(svg: &Svg, caption: impl Into<String>) -> Block {
    Block::Figure {
        svg: svg.clone(),
        caption: caption.into(),
    }
}

/// Builds the diagnosis report of the log at `path` with `model` (named `model_name` on the
/// page): diagnoses the log streamed ([`diagnose_file`]), reads its first feature window
/// ([`read_head`]), analyses it and simulates the healthy twin reference; memory is a
/// window, whatever the length of the log.
///
/// The reference is, first found: `motor` (a calibrated motor, `report --motor PROFILE`);
/// the motor the model was trained for ([`motordiag_diagnose::ModelMeta::motor`], a model
/// from `train --motor`); the motor of the log's metadata; the paper's 500 W motor. A
/// calibrated motor runs at its calibrated operating point, and the page sets each feature
/// beside its healthy baseline (`docs/design.md` §10.8). The sources table says which.
///
/// # Errors
/// An unreadable or corrupt log, a log too short for one analysis, or a twin failure.
pub fn diagnosis_report(
    model: &DiagnosisModel,
    model_name: &str,
    motor: Option<&MotorRecord>,
    path: &Path,
    excerpt_s: f64,
) -> Result<(BuiltReport, DiagnosisFigures)> {
    let motor = match (motor, &model.meta().motor) {
        (Some(m), _) => ReferenceMotor::Calibrated(m, "given with --motor".into()),
        (None, Some(m)) => ReferenceMotor::Calibrated(
            m,
            format!("recorded in the model {model_name} by train --motor"),
        ),
        (None, None) => ReferenceMotor::FromLog,
    };
    // Two streamed passes: the verdict over the whole log, then its first window for the
    // figures; memory is a window, whatever the length of the log.
    let verdict = diagnose_file(path, model)?;
    let head = read_head(path, |fs| Ok(model.features().extractor(fs)?.window_len()))?;
    let read = &head.read;
    let log = &read.log;
    let fs = log.sample_rate_hz;
    let config = &model.features().config;
    let n = log.len();
    let phases = [&log.ia[..n], &log.ib[..n], &log.ic[..n]];
    let features = extract_window(phases, fs, config).context_with(|| {
        format!(
            "analysing the first {n} samples ({:.3} s) of {} for the figures; the log must \
             hold at least one period of the slowest supply frequency searched",
            n as f64 / fs,
            path.display()
        )
    })?;
    let supply_hz = features.supply.frequency_hz;
    let location = features.ami.location_lags;
    let win_lo = features
        .ami
        .lags
        .iter()
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let win_hi = features.ami.lags.iter().fold(0.0f64, |a, &b| a.max(b));
    let window_lags = (win_lo.floor() as usize, win_hi.ceil() as usize);
    let max_lag = ((2.0 * location).ceil() as usize)
        .max(window_lags.1 + 10)
        .min(n.saturating_sub(1));

    let mut reference = match &motor {
        ReferenceMotor::Calibrated(m, why) => calibrated_reference(m, why, supply_hz, fs, n),
        ReferenceMotor::FromLog => reference_condition(log, supply_hz, n)?,
    };
    // With voltages: the sequence fits of the analysed window, and the twin on the log's
    // measured unbalance (its I₋ is what a healthy motor draws there), voltages recorded.
    // Voltages that give no usable sequence components (a dead or swapped channel, a unit
    // slip) leave the reference on the log's metadata and the page without the phasor
    // diagram, said so in the log's facts: the currents' figures do not depend on them.
    let mut voltage_note = None;
    let measured = match &read.voltages {
        Some([va, vb, vc]) => match Measured::fit(
            phases,
            [&va[..n], &vb[..n], &vc[..n]],
            fs,
            supply_hz,
            "log's",
        )
        .and_then(|m| m.check_unbalance().map(|()| m))
        {
            Ok(m) => Some(m),
            Err(e) => {
                voltage_note = Some(format!(
                    "not used: {e}; the healthy twin runs on the recorded condition, and the \
                     page has no phasor diagram"
                ));
                None
            }
        },
        None => None,
    };
    if let Some(m) = &measured {
        let (pct, deg) = m.unbalance();
        let c = &mut reference.config;
        c.supply.negative_sequence_fraction = pct / 100.0;
        c.supply.negative_sequence_angle_rad = deg.to_radians();
        c.record_voltages = true;
        c.sensor.voltage_noise_std_v = 0.0;
        if let Some(src) = reference.sources.iter_mut().find(|(k, _)| k == "supply") {
            src.1 = format!(
                "{supply_hz:.3} Hz (estimated from the log), V/f, unbalance |V−|/|V+| = \
                 {pct:.3} % at {deg:.1}° (measured on the log's voltages)"
            );
        }
    }
    let sim = motordiag_twin::simulate(&reference.config)
        .context("simulating the healthy twin reference")?;
    let twin_phases = [sim.ia.as_slice(), sim.ib.as_slice(), sim.ic.as_slice()];
    let sequences = match &measured {
        Some(m) => {
            // Y₋ = I₋/V₋ from the same twin without sensor noise and quantisation: exact
            // however small the measured unbalance.
            let mut clean = reference.config.clone();
            clean.sensor.noise_std_a = 0.0;
            clean.sensor.adc_lsb_a = 0.0;
            let sim = motordiag_twin::simulate(&clean)
                .context("simulating the healthy twin on the measured unbalance")?;
            let amps = [sim.ia.as_slice(), &sim.ib, &sim.ic];
            let volts = [sim.va.as_slice(), &sim.vb, &sim.vc];
            let twin = Measured::fit(amps, volts, fs, supply_hz, "healthy twin's")?;
            Some(m.components(&twin))
        }
        None => None,
    };
    let phasor_fig = sequences.as_ref().map(crate::phasor_svg).transpose()?;
    let twin_features =
        extract_window(twin_phases, fs, config).context("analysing the healthy twin reference")?;

    let log_curves = curves(phases, fs, max_lag, model)?;
    let twin_curves = curves(twin_phases, fs, max_lag, model)?;

    // One current scale for both excerpts, so that amplitudes compare at a glance.
    let log_excerpt = log_curves.series.excerpt(0.0, excerpt_s);
    let twin_excerpt = twin_curves.series.excerpt(0.0, excerpt_s);
    let (lo, hi) = [&log_excerpt, &twin_excerpt]
        .iter()
        .flat_map(|s| s.ia_amp.iter().chain(&s.ib_amp).chain(&s.ic_amp))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let limits = (lo <= hi).then_some((lo, hi));
    let currents_log =
        crate::phase_currents_titled_svg(&log_excerpt, "Phase currents: log", limits)?;
    let currents_twin =
        crate::phase_currents_titled_svg(&twin_excerpt, "Phase currents: healthy twin", limits)?;
    let locus = crate::locus_svg(&log_curves.locus, Some(&twin_curves.locus))?;
    // The modulus over the excerpt too: a whole second holds 100 ripple periods at 50 Hz,
    // which draw as a solid band; a tenth of it shows each period.
    let modulus_excerpt = |m: &TimeSeries| {
        let keep = m.t_s.iter().take_while(|&&t| t < excerpt_s).count().max(2);
        TimeSeries {
            t_s: m.t_s[..keep.min(m.t_s.len())].to_vec(),
            values: m.values[..keep.min(m.values.len())].to_vec(),
        }
    };
    let modulus = crate::modulus_svg(
        &modulus_excerpt(&log_curves.modulus),
        Some(&modulus_excerpt(&twin_curves.modulus)),
    )?;
    let region = FaultRegion {
        location_lags: location,
        window_lags,
        supply_hz: Some(supply_hz),
    };
    let ami_fig = crate::ami_svg(&log_curves.ami, Some(&twin_curves.ami), &region)?;

    let numbers = DiagnosisFigures {
        axis_ratio: locus.axis_ratio,
        reference_axis_ratio: locus.reference_axis_ratio.unwrap_or(f64::NAN),
        supply_hz,
        current_peak: features.phasors.positive.magnitude,
        reference_current_peak: twin_features.phasors.positive.magnitude,
        sequences,
    };
    let baseline = reference.baseline.as_ref();
    let calibrated = baseline.is_some();
    let window_s = n as f64 / fs;
    let file = path.display().to_string();
    let mut log_facts = vec![
        ("file".to_string(), file.clone()),
        ("sample rate".to_string(), format!("{fs} Hz")),
        (
            "duration".to_string(),
            format!(
                "{:.3} s ({} samples)",
                head.total_duration_s(),
                head.total_samples
            ),
        ),
        (
            "topic, layout".to_string(),
            format!("{}, {:?}", read.topic, read.layout),
        ),
        (
            "analysed window (figures)".to_string(),
            format!("the first {n} samples: 0 to {window_s:.3} s"),
        ),
    ];
    for w in &read.warnings {
        log_facts.push(("reader warning".to_string(), format!("{w:?}")));
    }
    if let Some(note) = voltage_note {
        log_facts.push(("phase voltages va, vb, vc".to_string(), note));
    }
    if let Some(cond) = record(log, CONDITION_RECORD) {
        let recorded: Vec<String> = cond
            .entries
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        log_facts.push((
            "recorded condition (metadata)".to_string(),
            recorded.join(", "),
        ));
    }
    let mut twin_facts = reference.sources.clone();
    twin_facts.push((
        "fault".to_string(),
        "none (μ = 0): the healthy motor at the log's operating point".to_string(),
    ));

    let mut sections = vec![
        Section {
            heading: "The log".into(),
            blocks: vec![Block::Facts(log_facts)],
        },
        Section {
            heading: "Phase currents".into(),
            blocks: vec![
                figure(
                    &currents_log,
                    format!(
                        "The log's three phase currents, first {:.0} ms of the analysed window.",
                        1e3 * excerpt_s.min(window_s)
                    ),
                ),
                figure(
                    &currents_twin,
                    if calibrated {
                        "This motor's calibrated healthy twin at the log's supply frequency, \
                         on the same current scale."
                    } else {
                        "The healthy twin at the same supply frequency and load, on the same \
                         current scale."
                    },
                ),
                Block::Facts(vec![(
                    "fundamental I+ (peak): log, twin".to_string(),
                    format!(
                        "{:.4}, {:.4} ({})",
                        numbers.current_peak,
                        numbers.reference_current_peak,
                        if calibrated {
                            "the log's units: the twin's sensors carry the calibrated scale"
                        } else {
                            "A"
                        }
                    ),
                )]),
            ],
        },
        Section {
            heading: "Park's vector locus".into(),
            blocks: vec![
                figure(
                    &locus.svg,
                    format!(
                        "I_q over I_d over the analysed {window_s:.2} s, equal scales: a healthy \
                         motor draws a circle, an inter-turn fault an ellipse (a negative \
                         sequence adds to the positive one). Orange: the healthy twin."
                    ),
                ),
                Block::Facts(vec![
                    (
                        "axis ratio of the log's locus".to_string(),
                        format!("{:.4}", locus.axis_ratio),
                    ),
                    (
                        "axis ratio of the healthy twin's locus".to_string(),
                        format!("{:.4}", numbers.reference_axis_ratio),
                    ),
                ]),
            ],
        },
        Section {
            heading: "Park modulus".into(),
            blocks: vec![
                figure(
                    &modulus,
                    format!(
                        "|I| = sqrt(I_d² + I_q²) over the first {:.0} ms, eq. (3): flat when \
                         healthy, rippling at twice the supply frequency with a fault. Orange: \
                         the healthy twin. The numbers below are over the whole analysed window.",
                        1e3 * excerpt_s.min(window_s)
                    ),
                ),
                Block::Facts(
                    vec![
                        (
                            "mean modulus: log, twin".to_string(),
                            format!(
                                "{:.4} A, {:.4} A",
                                features.modulus.mean, twin_features.modulus.mean
                            ),
                        ),
                        (
                            "relative 2f ripple: log, twin".to_string(),
                            format!(
                                "{:.4} %, {:.4} %",
                                100.0 * features.ripple_2f_rel(),
                                100.0 * twin_features.ripple_2f_rel()
                            ),
                        ),
                    ]
                    .into_iter()
                    .chain(baseline_fact(baseline, "relative 2f ripple"))
                    .collect(),
                ),
            ],
        },
        Section {
            heading: "Auto mutual information".into(),
            blocks: vec![
                figure(
                    &ami_fig,
                    format!(
                        "AMI of the Park modulus over lags 0 to {max_lag}, eq. (4), with the \
                         fault region of eq. (10): location = Fs/(2 f̂) = {location:.1} lags and \
                         the feature window (lags {} to {}) shaded. Orange: the healthy twin.",
                        window_lags.0, window_lags.1
                    ),
                ),
                Block::Facts(vec![
                    (
                        "location Fs/(2 f̂)".to_string(),
                        format!("{location:.2} lags"),
                    ),
                    (
                        "mean AMI in the feature window: log, twin".to_string(),
                        format!(
                            "{:.4} nats, {:.4} nats",
                            mean(&features.ami.values),
                            mean(&twin_features.ami.values)
                        ),
                    ),
                ]),
            ],
        },
        features_section(&features, &twin_features, baseline),
        Section {
            heading: "Healthy twin reference".into(),
            blocks: vec![
                Block::Paragraph(if calibrated {
                    "The orange curves are a simulation of this motor's calibrated healthy twin \
                     (its circuit, load, sensors, supply unbalance and harmonics from its \
                     profile) at the log's supply frequency: what it draws without a fault, \
                     less the interference its recordings hold beyond the twin."
                        .into()
                } else {
                    "The orange curves are a simulation of a healthy motor (the digital twin) \
                     at the log's operating point: what this motor would draw without a fault."
                        .into()
                }),
                Block::Facts(twin_facts),
            ],
        },
    ];
    if let (Some(svg), Some(c)) = (&phasor_fig, &numbers.sequences) {
        sections.insert(3, sequence_section(svg, c, window_s));
    }
    let page = crate::Report {
        title: format!("motordiag report: {file}"),
        subtitle: Some(format!(
            "{:.3} s at {fs} Hz; figures from the first {window_s:.3} s window; supply \
             f̂ = {supply_hz:.3} Hz",
            head.total_duration_s()
        )),
        verdict: Some(verdict_block(&verdict, model_name, baseline)?),
        sections,
    };
    let figures = vec![
        ("currents".to_string(), currents_log),
        ("currents-twin".to_string(), currents_twin),
        ("locus".to_string(), locus.svg),
        ("modulus".to_string(), modulus),
        ("ami".to_string(), ami_fig),
    ];
    let mut figures = figures;
    let not_drawn = match phasor_fig {
        Some(_) => Vec::new(),
        None => vec!["phasors".to_string()],
    };
    figures.extend(phasor_fig.map(|svg| ("phasors".to_string(), svg)));
    Ok((
        BuiltReport {
            page,
            figures,
            not_drawn,
        },
        numbers,
    ))
}

/// The section of the phasor diagram and its numbers.
fn sequence_section(svg: &Svg, c: &crate::SequenceComponents, window_s: f64) -> Section {
    let deg = |p: motordiag_twin::Complex64| p.arg().to_degrees();
    let (pct, angle) = c.unbalance();
    let i_pos = c.i_pos.norm();
    Section {
        heading: "Sequence components".into(),
        blocks: vec![
            figure(
                svg,
                format!(
                    "Positive and negative sequence phasors of the voltages and currents over \
                     the analysed {window_s:.2} s (least-squares fit at f̂), angles relative \
                     to V+; voltages and currents each on their own scale (the circle). \
                     Orange: the healthy twin on the log's measured supply unbalance; its \
                     negative-sequence admittance Y− gives the expected I− = Y−·V−, and the \
                     residual ΔI− = I− − Y−·V− (red) is what the supply does not explain."
                ),
            ),
            Block::Facts(vec![
                ("V+ (peak)".to_string(), format!("{:.3} V", c.v_pos.norm())),
                (
                    "unbalance |V−|/|V+|".to_string(),
                    format!("{pct:.3} % at {angle:.1}°"),
                ),
                (
                    "I+ (peak): log, twin".to_string(),
                    format!(
                        "{i_pos:.4} A at {:.1}°, {:.4} A at {:.1}°",
                        deg(c.i_pos),
                        c.twin_i_pos.norm(),
                        deg(c.twin_i_pos)
                    ),
                ),
                (
                    "I− (peak): log, expected Y−·V−".to_string(),
                    format!(
                        "{:.4} A at {:.1}°, {:.4} A at {:.1}°",
                        c.i_neg.norm(),
                        deg(c.i_neg),
                        c.i_neg_expected.norm(),
                        deg(c.i_neg_expected)
                    ),
                ),
                (
                    "twin's Y− = I−/V−".to_string(),
                    format!("{:.5} S at {:.1}°", c.twin_y_neg.norm(), deg(c.twin_y_neg)),
                ),
                (
                    "residual |ΔI−|/|I+|".to_string(),
                    format!(
                        "{:.3} % ± {:.3} % at {:.1}° (|ΔI−| = {:.4} A ± {:.4} A)",
                        100.0 * c.i_neg_residual.norm() / i_pos,
                        100.0 * c.i_neg_residual_se / i_pos,
                        deg(c.i_neg_residual),
                        c.i_neg_residual.norm(),
                        c.i_neg_residual_se
                    ),
                ),
            ]),
        ],
    }
}

/// The physics features as the page names them: name, meaning, and whether it is a
/// fraction (shown in %).
const PHYSICS_ROWS: [(&str, &str, bool); 8] = [
    (
        "ripple_pp_rel",
        "peak-to-peak ripple of the Park modulus / its mean",
        true,
    ),
    (
        "ripple_rms_rel",
        "RMS ripple of the Park modulus / its mean",
        true,
    ),
    (
        "twice_f_rel",
        "relative 2f ripple (2f amplitude / mean modulus)",
        true,
    ),
    ("twice_f_z", "2f amplitude / its standard error", false),
    ("neg_seq_ratio", "|I−|/|I+|", true),
    ("neg_seq_re", "Re(I−/I+)", true),
    ("neg_seq_im", "Im(I−/I+)", true),
    ("rms_imbalance", "RMS imbalance of the phases", true),
];

fn feature_value(v: f64, percent: bool) -> String {
    if percent {
        format!("{:.3} %", 100.0 * v)
    } else {
        format!("{v:.3}")
    }
}

/// The fact "this motor healthy: <what>", the baseline's mean ± spread of feature
/// `twice_f_rel`, when the reference is a calibrated motor.
fn baseline_fact(baseline: Option<&Baseline>, what: &str) -> Option<(String, String)> {
    let b = baseline?;
    let f = b.feature("twice_f_rel")?;
    Some((
        format!("this motor healthy: {what}"),
        format!(
            "{:.3} % ± {:.3} % (mean ± spread over its {} healthy windows)",
            100.0 * f.mean,
            100.0 * f.std,
            b.windows
        ),
    ))
}

/// The physics features of the analysed window beside the healthy twin's and, for a
/// calibrated motor, beside its healthy baseline: mean ± spread over its healthy windows,
/// the spread between its healthy logs, and how far the log sits from the mean in spreads.
fn features_section(
    log: &motordiag_features::WindowFeatures,
    twin: &motordiag_features::WindowFeatures,
    baseline: Option<&Baseline>,
) -> Section {
    let (x, t) = (log.physics(), twin.physics());
    let mut header = vec![
        "feature".to_string(),
        "log (analysed window)".to_string(),
        "healthy twin".to_string(),
    ];
    if baseline.is_some() {
        header.extend([
            "this motor healthy: mean ± spread".to_string(),
            "spread between its logs".to_string(),
            "log − mean [spreads]".to_string(),
        ]);
    }
    let rows = PHYSICS_ROWS
        .iter()
        .enumerate()
        .map(|(k, &(name, meaning, percent))| {
            let mut row = vec![
                format!("{meaning} ({name})"),
                feature_value(x[k], percent),
                feature_value(t[k], percent),
            ];
            if let Some(b) = baseline {
                match b.feature(name) {
                    Some(f) => row.extend([
                        format!(
                            "{} ± {}",
                            feature_value(f.mean, percent),
                            feature_value(f.std, percent)
                        ),
                        feature_value(f.std_between_logs, percent),
                        if f.std > 0.0 {
                            format!("{:+.2}", (x[k] - f.mean) / f.std)
                        } else {
                            "—".to_string()
                        },
                    ]),
                    None => row.extend(["not measured".to_string(), "—".into(), "—".into()]),
                }
            }
            row
        })
        .collect();
    let mut blocks = Vec::new();
    match baseline {
        Some(b) => blocks.push(Block::Paragraph(format!(
            "The physics features the diagnosis reads, on the analysed window, beside this \
             motor's healthy baseline: the mean and spread (standard deviation) over its {} \
             healthy windows in calibration, and the spread of its healthy logs' means. A \
             healthy real motor differs from its twin (its recordings hold interference the \
             twin does not make); a value within a few spreads of its own mean is normal for \
             this motor.",
            b.windows
        ))),
        None => blocks.push(Block::Paragraph(
            "The physics features the diagnosis reads, on the analysed window, beside the \
             healthy twin's. No calibrated motor was given, so there is no healthy baseline of \
             this motor to compare with: give --motor PROFILE (from motordiag calibrate), or \
             diagnose with a model from train --motor."
                .into(),
        )),
    }
    blocks.push(Block::Table {
        caption: "Physics features of the analysed window".into(),
        header,
        rows,
    });
    Section {
        heading: "Features".into(),
        blocks,
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// A figure file stem from free text: `[A-Za-z0-9_-]` kept, `.` as `p`, anything else `-`.
fn stem(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            c if c.is_ascii_alphanumeric() || c == '_' || c == '-' => c,
            '.' => 'p',
            _ => '-',
        })
        .collect()
}

fn number_order(a: &str, b: &str) -> std::cmp::Ordering {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.total_cmp(&y),
        _ => a.cmp(b),
    }
}

/// The detectability heat maps of one map, one per (noise, unbalance) level: rows μ (with
/// the class label, healthy at the bottom), columns r_f (healthy windows in a column of
/// their own), value the share of windows flagged \[%\].
fn heat_maps(d: &Detectability) -> Vec<((String, String), HeatMap)> {
    let mut levels: BTreeMap<(String, String), Vec<&Cell>> = BTreeMap::new();
    for c in &d.cells {
        levels
            .entry((c.noise_pct.clone(), c.unbalance_pct.clone()))
            .or_default()
            .push(c);
    }
    let healthy = |c: &Cell| c.fault_resistance_ohm.is_empty() || c.label == "healthy";
    levels
        .into_iter()
        .map(|((noise, unb), cells)| {
            let mut rf: Vec<String> = cells
                .iter()
                .filter(|c| !healthy(c))
                .map(|c| c.fault_resistance_ohm.clone())
                .collect();
            rf.sort_by(|a, b| number_order(a, b));
            rf.dedup();
            let has_healthy = cells.iter().any(|c| healthy(c));
            let mut rows: Vec<(String, String)> = cells
                .iter()
                .filter(|c| !healthy(c))
                .map(|c| (c.fault_fraction.clone(), c.label.clone()))
                .collect();
            rows.sort_by(|a, b| number_order(&a.0, &b.0).then(a.1.cmp(&b.1)));
            rows.dedup();
            let mut x_labels: Vec<String> = Vec::new();
            if has_healthy {
                x_labels.push("none".into());
            }
            x_labels.extend(rf.iter().cloned());
            let mut y_labels = Vec::new();
            let mut values = Vec::new();
            if has_healthy {
                y_labels.push("0 (healthy)".to_string());
                let mut row = vec![f64::NAN; x_labels.len()];
                let h: Vec<&&Cell> = cells.iter().filter(|c| healthy(c)).collect();
                let windows: usize = h.iter().map(|c| c.windows).sum();
                let flagged: f64 = h.iter().map(|c| c.flagged * c.windows as f64).sum();
                row[0] = 100.0 * flagged / windows.max(1) as f64;
                values.push(row);
            }
            for (mu, label) in &rows {
                y_labels.push(format!("{mu} ({label})"));
                let row = x_labels
                    .iter()
                    .map(|x| {
                        cells
                            .iter()
                            .find(|c| {
                                !healthy(c)
                                    && &c.fault_fraction == mu
                                    && &c.label == label
                                    && &c.fault_resistance_ohm == x
                            })
                            .map_or(f64::NAN, |c| 100.0 * c.flagged)
                    })
                    .collect();
                values.push(row);
            }
            let map = HeatMap {
                title: format!("Flagged windows: noise {noise} %, unbalance {unb} %"),
                x_labels,
                y_labels,
                values,
                x_title: "fault resistance r_f [Ω]".into(),
                y_title: "shorted fraction μ (class)".into(),
                value_title: "flagged windows [%]".into(),
                value_range: Some((0.0, 100.0)),
                decimals: 0,
            };
            ((noise, unb), map)
        })
        .collect()
}

/// Builds the `evaluate --report` page from an [`Evaluation`] and the arguments that made
/// it: the conditions in text, Table 1 and the confusion matrices per feature set and split,
/// and the detectability heat maps.
///
/// # Errors
/// A figure that cannot be drawn (inconsistent matrices).
pub fn evaluation_report(ev: &Evaluation, args: &EvaluateConfig) -> Result<BuiltReport> {
    let mut figures: Vec<(String, Svg)> = Vec::new();
    let mut sections = Vec::new();

    let per_class: Vec<String> = ev
        .classes
        .iter()
        .zip(&ev.windows_per_class)
        .map(|(c, n)| format!("{c}: {n}"))
        .collect();
    let mut conditions = vec![
        (
            "data".to_string(),
            format!(
                "{} logs, {} windows of {} s (no overlap), from {}",
                ev.logs,
                ev.windows,
                args.window_s,
                args.manifest.display()
            ),
        ),
        ("classes (windows)".to_string(), per_class.join(", ")),
    ];
    let described = [
        ("supply_hz", "supply frequency [Hz]"),
        ("load", "load"),
        ("fault_fraction", "shorted fraction μ"),
        ("fault_resistance_ohm", "fault resistance r_f [Ω]"),
        ("noise_pct", "sensor noise [% of the healthy peak current]"),
        ("unbalance_pct", "supply voltage unbalance [%]"),
    ];
    for (column, values) in &ev.conditions {
        let name = described
            .iter()
            .find(|(c, _)| c == column)
            .map_or(column.as_str(), |(_, d)| d);
        let values: Vec<&str> = values
            .iter()
            .map(|v| if v.is_empty() { "-" } else { v.as_str() })
            .collect();
        conditions.push((name.to_string(), values.join(", ")));
    }
    conditions.extend([
        (
            "splits".to_string(),
            format!(
                "{} (cv: grouped {}-fold over logs; windows of one log never straddle train \
                 and test)",
                names(args.splits.iter().map(|s| s.name())),
                args.cv
            ),
        ),
        (
            "classifiers".to_string(),
            names(args.classifiers.iter().map(|c| c.name())),
        ),
        (
            "feature sets".to_string(),
            names(args.features.iter().map(|&f| feature_set_name(f))),
        ),
        (
            "false-alarm rate".to_string(),
            format!(
                "{:.1} % (detection rates and the detectability map)",
                100.0 * args.false_alarm
            ),
        ),
        ("seed".to_string(), args.seed.to_string()),
    ]);
    let mut blocks = vec![
        Block::Paragraph(
            "An accuracy means nothing without its conditions: these are the data, noise \
             levels and splits every number below was measured on."
                .into(),
        ),
        Block::Facts(conditions),
    ];
    for note in &ev.notes {
        blocks.push(Block::Paragraph(format!("Note: {note}")));
    }
    sections.push(Section {
        heading: "Conditions".into(),
        blocks,
    });

    // Table 1 and the confusion matrices, per feature set and split, in run order.
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &ev.rows {
        let key = (r.features.clone(), r.split.clone());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (features, split) in &groups {
        let rows: Vec<&Row> = ev
            .rows
            .iter()
            .filter(|r| &r.features == features && &r.split == split)
            .collect();
        let metrics = rows
            .iter()
            .map(|r| {
                let m = &r.report.metrics;
                MetricsRow {
                    classifier: r.report.classifier.to_string(),
                    accuracy: m.accuracy,
                    precision: m.precision,
                    recall: m.recall,
                    f1: m.f1,
                    balanced_accuracy: m.balanced_accuracy,
                }
            })
            .collect();
        let detection: Vec<(String, String)> = rows
            .iter()
            .filter_map(|r| {
                r.report.detection.as_ref().map(|d| {
                    (
                        format!("{}: detection rate", r.report.classifier),
                        format!(
                            "{:.1} % of faulty windows at {:.1} % false alarms",
                            100.0 * d.detection_rate,
                            100.0 * args.false_alarm
                        ),
                    )
                })
            })
            .collect();
        let mut grid = Vec::new();
        for r in &rows {
            let name = r.report.classifier.to_string();
            let svg = crate::confusion_svg(&Confusion {
                title: format!("{name}, {features}, {split}"),
                class_names: r.report.confusion.class_names.clone(),
                counts: r.report.confusion.counts.clone(),
            })?;
            figures.push((
                stem(&format!(
                    "confusion-{features}-{split}-{}",
                    r.report.classifier.name()
                )),
                svg.clone(),
            ));
            grid.push((
                svg,
                format!(
                    "{name} on {features} features, split {split}: {} test windows pooled over \
                     {} folds.",
                    r.report.n_test, r.report.n_folds
                ),
            ));
        }
        let mut blocks = vec![Block::Metrics {
            caption: format!(
                "Table 1: {features} features, split {split} (macro averages over classes, \
                 test windows pooled over folds)"
            ),
            rows: metrics,
        }];
        if !detection.is_empty() {
            blocks.push(Block::Facts(detection));
        }
        blocks.push(Block::FigureGrid(grid));
        sections.push(Section {
            heading: format!("Table 1 and confusion matrices: {features} features, split {split}"),
            blocks,
        });
    }

    for d in &ev.detectability {
        let mut blocks = vec![Block::Paragraph(format!(
            "Share of windows flagged as faulty by {} on {} features (split {}), with the \
             threshold set for {:.1} % false alarms on the healthy, balanced-supply windows of \
             each noise level. The 'none' column is the healthy windows (the false-alarm rate \
             actually reached); grey cells were not in the data.",
            d.classifier,
            d.features,
            d.split,
            100.0 * d.false_alarm
        ))];
        let mut grid = Vec::new();
        for ((noise, unb), map) in heat_maps(d) {
            let svg = crate::heat_map_svg(&map)?;
            figures.push((
                stem(&format!(
                    "detectability-{}-{}-noise{noise}-unbalance{unb}",
                    d.features, d.split
                )),
                svg.clone(),
            ));
            grid.push((
                svg,
                format!(
                    "{}, {} features, split {}: sensor noise {noise} % of the healthy peak, \
                     supply unbalance {unb} %.",
                    d.classifier, d.features, d.split
                ),
            ));
        }
        blocks.push(Block::FigureGrid(grid));
        sections.push(Section {
            heading: format!(
                "Detectability map: {}, {} features, split {}",
                d.classifier, d.features, d.split
            ),
            blocks,
        });
    }

    let page = crate::Report {
        title: format!("motordiag evaluation: {}", args.manifest.display()),
        subtitle: Some(format!(
            "{} logs, {} windows; classes {}",
            ev.logs,
            ev.windows,
            ev.classes.join(", ")
        )),
        verdict: None,
        sections,
    };
    Ok(BuiltReport {
        page,
        figures,
        not_drawn: Vec::new(),
    })
}

fn names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names.collect::<Vec<_>>().join(", ")
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_are_plain_file_names() {
        assert_eq!(
            stem("confusion-ami+ripple-cv-svm"),
            "confusion-ami-ripple-cv-svm"
        );
        assert_eq!(stem("noise0.5 u/1"), "noise0p5-u-1");
    }

    #[test]
    fn the_feature_table_names_the_physics_features_in_vector_order() {
        let names: Vec<String> = PHYSICS_ROWS.iter().map(|r| r.0.to_string()).collect();
        assert_eq!(
            names,
            motordiag_features::FeatureSet::Physics.names(0),
            "WindowFeatures::physics() order"
        );
    }

    #[test]
    fn numbers_sort_as_numbers() {
        let mut v = vec!["10", "0.2", "5", "1"];
        v.sort_by(|a, b| number_order(a, b));
        assert_eq!(v, ["0.2", "1", "5", "10"]);
    }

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
