//! The diagnosis page of one log: the verdict, then the phase currents, the Park's vector
//! locus, the Park modulus, the auto mutual information and the physics features of its
//! first window, each beside the healthy twin reference (`reference`), and with voltages the
//! sequence components.

use std::path::Path;

use motordiag_diagnose::{diagnose_file, Baseline, DiagnosisModel, FileVerdict, MotorRecord};
use motordiag_experiment::{read_head, LogHead, CONDITION_RECORD};
use motordiag_features::{ami, extract_window, park, park_modulus, WindowFeatures};

use crate::phasors::Measured;
use crate::{
    AmiCurve, Block, FaultRegion, LocusData, LocusFigure, ReportError, Section, Series, Svg,
    TimeSeries, Verdict, VerdictLevel,
};

use super::reference::{
    calibrated_reference, record, reference_condition, Reference, ReferenceMotor,
};
use super::{figure, BuiltReport, DiagnosisFigures, Result};

/// The curves of one set of three phase currents (the log's window or the twin's run).
struct Curves {
    series: Series,
    locus: LocusData,
    modulus: TimeSeries,
    ami: AmiCurve,
}

/// The time series, Park's vector locus, Park modulus and AMI of `phases` for the figures.
fn curves(phases: [&[f64]; 3], fs: f64, max_lag: usize, model: &DiagnosisModel) -> Result<Curves> {
    let n = phases[0].len();
    let t_s: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let p = park(phases[0], phases[1], phases[2]).map_err(ReportError::Park)?;
    let modulus =
        park_modulus(phases[0], phases[1], phases[2]).map_err(ReportError::ParkModulus)?;
    let ami_nats =
        ami(&modulus, max_lag, &model.features().config.ami).map_err(ReportError::Ami)?;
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
    let motor = reference_motor(model, model_name, motor);
    // Two streamed passes: the verdict over the whole log, then its first window for the
    // figures; memory is a window, whatever the length of the log.
    let verdict = diagnose_file(path, model)?;
    let head = read_head(path, |fs| Ok(model.features().extractor(fs)?.window_len()))?;
    let a = analyse_window(&head, model, path)?;
    let (fs, n, supply_hz) = (a.fs, a.samples, a.features.supply.frequency_hz);
    let log = &head.read.log;
    let phases = [&log.ia[..n], &log.ib[..n], &log.ic[..n]];

    let mut reference = match &motor {
        ReferenceMotor::Calibrated(m, why) => calibrated_reference(m, why, supply_hz, fs, n),
        ReferenceMotor::FromLog => reference_condition(log, supply_hz, n)?,
    };
    // With voltages: the sequence fits of the analysed window, and the twin on the log's
    // measured unbalance (its I₋ is what a healthy motor draws there), voltages recorded.
    let (measured, voltage_note) = measured_voltages(&head, phases, fs, supply_hz);
    if let Some(m) = &measured {
        drive_on_unbalance(&mut reference, m, supply_hz);
    }
    let sim =
        motordiag_twin::simulate(&reference.config).map_err(ReportError::SimulateReference)?;
    let twin_phases = [sim.ia.as_slice(), sim.ib.as_slice(), sim.ic.as_slice()];
    let sequences = match &measured {
        Some(m) => Some(twin_sequences(&reference, m, fs, supply_hz)?),
        None => None,
    };
    let phasor_fig = sequences.as_ref().map(crate::phasor_svg).transpose()?;
    let twin_features = extract_window(twin_phases, fs, &model.features().config)
        .map_err(ReportError::AnalyseReference)?;

    let log_curves = curves(phases, fs, a.max_lag, model)?;
    let twin_curves = curves(twin_phases, fs, a.max_lag, model)?;
    let figs = draw_figures(&log_curves, &twin_curves, &a, excerpt_s)?;

    let numbers = DiagnosisFigures {
        axis_ratio: figs.locus.axis_ratio,
        reference_axis_ratio: figs.locus.reference_axis_ratio.unwrap_or(f64::NAN),
        supply_hz,
        current_peak: a.features.phasors.positive.magnitude,
        reference_current_peak: twin_features.phasors.positive.magnitude,
        sequences,
    };
    let baseline = reference.baseline.as_ref();
    let window_s = n as f64 / fs;
    let file = path.display().to_string();
    let page_facts = PageFacts {
        analysed: &a,
        twin_features: &twin_features,
        numbers: &numbers,
        baseline,
        excerpt_s,
    };
    let mut sections = vec![
        log_section(&head, &file, n, window_s, voltage_note),
        currents_section(&figs, &page_facts),
        locus_section(&figs, &page_facts),
        modulus_section(&figs, &page_facts),
        ami_section(&figs, &page_facts),
        features_section(&a.features, &twin_features, baseline),
        twin_section(&reference),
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
    let (figures, not_drawn) = figure_files(figs, phasor_fig);
    Ok((
        BuiltReport {
            page,
            figures,
            not_drawn,
        },
        numbers,
    ))
}

/// The page's figures with their file stems, in page order, and the stems it does not draw
/// (the phasor diagram of a log without usable voltages).
fn figure_files(figs: Figures, phasors: Option<Svg>) -> (Vec<(String, Svg)>, Vec<String>) {
    let mut figures = vec![
        ("currents".to_string(), figs.currents_log),
        ("currents-twin".to_string(), figs.currents_twin),
        ("locus".to_string(), figs.locus.svg),
        ("modulus".to_string(), figs.modulus),
        ("ami".to_string(), figs.ami),
    ];
    let not_drawn = match phasors {
        Some(_) => Vec::new(),
        None => vec!["phasors".to_string()],
    };
    figures.extend(phasors.map(|svg| ("phasors".to_string(), svg)));
    (figures, not_drawn)
}

/// The motor of the healthy twin reference: `motor` when given, else the model's record,
/// else the log's (see [`diagnosis_report`]).
fn reference_motor<'a>(
    model: &'a DiagnosisModel,
    model_name: &str,
    motor: Option<&'a MotorRecord>,
) -> ReferenceMotor<'a> {
    match (motor, &model.meta().motor) {
        (Some(m), _) => ReferenceMotor::Calibrated(m, "given with --motor".into()),
        (None, Some(m)) => ReferenceMotor::Calibrated(
            m,
            format!("recorded in the model {model_name} by train --motor"),
        ),
        (None, None) => ReferenceMotor::FromLog,
    }
}

/// The analysis of the log's first window: its features and the AMI lags the figures draw.
struct Analysed {
    /// The log's sample rate (Hz).
    fs: f64,
    /// Samples of the window.
    samples: usize,
    /// Its features.
    features: WindowFeatures,
    /// Location `Fs/(2 f̂)` of the fault region (lags).
    location: f64,
    /// The feature window of the AMI (lags, rounded outwards).
    window_lags: (usize, usize),
    /// The last lag drawn.
    max_lag: usize,
}

/// Analyses the first window of the log (`head`) for the figures: its features, the fault
/// region's location and window, and the lags to draw (twice the location, at least 10
/// past the window, within the window's length).
fn analyse_window(head: &LogHead, model: &DiagnosisModel, path: &Path) -> Result<Analysed> {
    let log = &head.read.log;
    let fs = log.sample_rate_hz;
    let n = log.len();
    let phases = [&log.ia[..n], &log.ib[..n], &log.ic[..n]];
    let features = extract_window(phases, fs, &model.features().config).map_err(|source| {
        ReportError::AnalyseLog {
            path: path.to_path_buf(),
            samples: n,
            duration_s: n as f64 / fs,
            source,
        }
    })?;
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
    Ok(Analysed {
        fs,
        samples: n,
        features,
        location,
        window_lags,
        max_lag,
    })
}

/// The sequence fits of the log's voltages over the analysed window, when it has usable
/// ones. Voltages that give no usable sequence components (a dead or swapped channel, a unit
/// slip) leave the reference on the log's metadata and the page without the phasor
/// diagram, said so in the returned note for the log's facts: the currents' figures do not
/// depend on them.
fn measured_voltages(
    head: &LogHead,
    phases: [&[f64]; 3],
    fs: f64,
    supply_hz: f64,
) -> (Option<Measured>, Option<String>) {
    let n = phases[0].len();
    let Some([va, vb, vc]) = &head.read.voltages else {
        return (None, None);
    };
    match Measured::fit(
        phases,
        [&va[..n], &vb[..n], &vc[..n]],
        fs,
        supply_hz,
        "log's",
    )
    .and_then(|m| m.check_unbalance().map(|()| m))
    {
        Ok(m) => (Some(m), None),
        Err(e) => (
            None,
            Some(format!(
                "not used: {e}; the healthy twin runs on the recorded condition, and the \
                 page has no phasor diagram"
            )),
        ),
    }
}

/// Drives the reference with the log's measured supply unbalance, voltages recorded without
/// sensor noise, and says so in its supply source.
fn drive_on_unbalance(reference: &mut Reference, m: &Measured, supply_hz: f64) {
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

/// The sequence components of the log (`m`) beside the healthy twin's on the same
/// unbalance: Y₋ = I₋/V₋ from the same twin without sensor noise and quantisation, exact
/// however small the measured unbalance.
fn twin_sequences(
    reference: &Reference,
    m: &Measured,
    fs: f64,
    supply_hz: f64,
) -> Result<crate::SequenceComponents> {
    let mut clean = reference.config.clone();
    clean.sensor.noise_std_a = 0.0;
    clean.sensor.adc_lsb_a = 0.0;
    let sim = motordiag_twin::simulate(&clean).map_err(ReportError::SimulateUnbalance)?;
    let amps = [sim.ia.as_slice(), &sim.ib, &sim.ic];
    let volts = [sim.va.as_slice(), &sim.vb, &sim.vc];
    let twin = Measured::fit(amps, volts, fs, supply_hz, "healthy twin's")?;
    Ok(m.components(&twin))
}

/// The figures of the currents of the diagnosis page (the phasor diagram aside).
struct Figures {
    currents_log: Svg,
    currents_twin: Svg,
    locus: LocusFigure,
    modulus: Svg,
    ami: Svg,
}

/// Draws the log's curves beside the twin's: the phase currents of an excerpt of
/// `excerpt_s` on one current scale, the loci, the moduli over the excerpt, the AMI with the
/// fault region of the analysis `a`.
fn draw_figures(log: &Curves, twin: &Curves, a: &Analysed, excerpt_s: f64) -> Result<Figures> {
    // One current scale for both excerpts, so that amplitudes compare at a glance.
    let log_excerpt = log.series.excerpt(0.0, excerpt_s);
    let twin_excerpt = twin.series.excerpt(0.0, excerpt_s);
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
    let locus = crate::locus_svg(&log.locus, Some(&twin.locus))?;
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
        &modulus_excerpt(&log.modulus),
        Some(&modulus_excerpt(&twin.modulus)),
    )?;
    let region = FaultRegion {
        location_lags: a.location,
        window_lags: a.window_lags,
        supply_hz: Some(a.features.supply.frequency_hz),
    };
    let ami = crate::ami_svg(&log.ami, Some(&twin.ami), &region)?;
    Ok(Figures {
        currents_log,
        currents_twin,
        locus,
        modulus,
        ami,
    })
}

/// The section of the log's facts: file, rate, duration, topic and layout, the analysed
/// window, the reader's warnings, the note on its voltages, its recorded condition.
fn log_section(
    head: &LogHead,
    file: &str,
    n: usize,
    window_s: f64,
    voltage_note: Option<String>,
) -> Section {
    let read = &head.read;
    let fs = read.log.sample_rate_hz;
    let mut log_facts = vec![
        ("file".to_string(), file.to_string()),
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
    if let Some(cond) = record(&read.log, CONDITION_RECORD) {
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
    Section {
        heading: "The log".into(),
        blocks: vec![Block::Facts(log_facts)],
    }
}

/// What the sections of the curves say beside their figures.
struct PageFacts<'a> {
    analysed: &'a Analysed,
    twin_features: &'a WindowFeatures,
    numbers: &'a DiagnosisFigures,
    /// The calibrated motor's healthy baseline, when the reference is one.
    baseline: Option<&'a Baseline>,
    excerpt_s: f64,
}

impl PageFacts<'_> {
    /// The analysed window's duration (s).
    fn window_s(&self) -> f64 {
        self.analysed.samples as f64 / self.analysed.fs
    }
}

/// The section of the phase currents: the log's and the twin's excerpts, their fundamentals.
fn currents_section(figs: &Figures, f: &PageFacts<'_>) -> Section {
    let calibrated = f.baseline.is_some();
    Section {
        heading: "Phase currents".into(),
        blocks: vec![
            figure(
                &figs.currents_log,
                format!(
                    "The log's three phase currents, first {:.0} ms of the analysed window.",
                    1e3 * f.excerpt_s.min(f.window_s())
                ),
            ),
            figure(
                &figs.currents_twin,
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
                    f.numbers.current_peak,
                    f.numbers.reference_current_peak,
                    if calibrated {
                        "the log's units: the twin's sensors carry the calibrated scale"
                    } else {
                        "A"
                    }
                ),
            )]),
        ],
    }
}

/// The section of the Park's vector locus and the axis ratios.
fn locus_section(figs: &Figures, f: &PageFacts<'_>) -> Section {
    let window_s = f.window_s();
    Section {
        heading: "Park's vector locus".into(),
        blocks: vec![
            figure(
                &figs.locus.svg,
                format!(
                    "I_q over I_d over the analysed {window_s:.2} s, equal scales: a healthy \
                     motor draws a circle, an inter-turn fault an ellipse (a negative \
                     sequence adds to the positive one). Orange: the healthy twin."
                ),
            ),
            Block::Facts(vec![
                (
                    "axis ratio of the log's locus".to_string(),
                    format!("{:.4}", figs.locus.axis_ratio),
                ),
                (
                    "axis ratio of the healthy twin's locus".to_string(),
                    format!("{:.4}", f.numbers.reference_axis_ratio),
                ),
            ]),
        ],
    }
}

/// The section of the Park modulus: its excerpt, mean and relative 2f ripple.
fn modulus_section(figs: &Figures, f: &PageFacts<'_>) -> Section {
    let (features, twin_features) = (&f.analysed.features, f.twin_features);
    Section {
        heading: "Park modulus".into(),
        blocks: vec![
            figure(
                &figs.modulus,
                format!(
                    "|I| = sqrt(I_d² + I_q²) over the first {:.0} ms, eq. (3): flat when \
                     healthy, rippling at twice the supply frequency with a fault. Orange: \
                     the healthy twin. The numbers below are over the whole analysed window.",
                    1e3 * f.excerpt_s.min(f.window_s())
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
                .chain(baseline_fact(f.baseline, "relative 2f ripple"))
                .collect(),
            ),
        ],
    }
}

/// The section of the auto mutual information and its fault region.
fn ami_section(figs: &Figures, f: &PageFacts<'_>) -> Section {
    let a = f.analysed;
    let (max_lag, location, window_lags) = (a.max_lag, a.location, a.window_lags);
    Section {
        heading: "Auto mutual information".into(),
        blocks: vec![
            figure(
                &figs.ami,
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
                        mean(&a.features.ami.values),
                        mean(&f.twin_features.ami.values)
                    ),
                ),
            ]),
        ],
    }
}

/// The section of the healthy twin reference: what it is and where each choice came from.
fn twin_section(reference: &Reference) -> Section {
    let mut twin_facts = reference.sources.clone();
    twin_facts.push((
        "fault".to_string(),
        "none (μ = 0): the healthy motor at the log's operating point".to_string(),
    ));
    Section {
        heading: "Healthy twin reference".into(),
        blocks: vec![
            Block::Paragraph(if reference.baseline.is_some() {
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
    }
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

/// A feature's value as the table shows it, in % when it is a fraction.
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

/// The mean of `x` (0 when empty).
fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_feature_table_names_the_physics_features_in_vector_order() {
        let names: Vec<String> = PHYSICS_ROWS.iter().map(|r| r.0.to_string()).collect();
        assert_eq!(
            names,
            motordiag_features::FeatureSet::Physics.names(0),
            "WindowFeatures::physics() order"
        );
    }
}
