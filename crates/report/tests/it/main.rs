//! Tests of motordiag-report across the figures and the page: XML well-formedness, titles
//! and labels present, same input → same bytes, equal aspect of the locus, the closed-form axis ratio of a
//! faulty motor's locus, escaping.
//!
//! Set `MOTORDIAG_REPORT_SAMPLE=/tmp/report.html` to also write the sample page (for a look
//! in a browser).

#![allow(clippy::unwrap_used)]

use std::f64::consts::TAU;

use motordiag_report::*;

/// The phase-currents figure as a lone excerpt draws it.
fn phase_currents_svg(series: &Series) -> Result<Svg, ReportError> {
    phase_currents_titled_svg(series, "Phase currents (excerpt)", None)
}

const FS_HZ: f64 = 10_000.0;
const F_HZ: f64 = 50.0;

/// Phase currents of a motor with positive-sequence amplitude `ip` and negative-sequence
/// amplitude `in_` \[A\] at 50 Hz, sampled at 10 kHz for `duration_s`, time from the index.
fn sequences(ip: f64, in_: f64, duration_s: f64) -> Series {
    let n = (duration_s * FS_HZ).round() as usize;
    let mut s = Series::default();
    for i in 0..n {
        let t = i as f64 / FS_HZ;
        let w = TAU * F_HZ * t;
        let phase = |k: f64| ip * (w - k * TAU / 3.0).cos() + in_ * (w + k * TAU / 3.0 + 0.4).cos();
        s.t_s.push(t);
        s.ia_amp.push(phase(0.0));
        s.ib_amp.push(phase(1.0));
        s.ic_amp.push(phase(2.0));
    }
    s
}

/// Park's vector, eq. (1), written out here independently of the features crate.
fn park(s: &Series) -> LocusData {
    let (a, b) = ((2.0_f64 / 3.0).sqrt(), 1.0 / 6.0_f64.sqrt());
    let c = 1.0 / 2.0_f64.sqrt();
    LocusData {
        id_amp: (0..s.t_s.len())
            .map(|i| a * s.ia_amp[i] - b * s.ib_amp[i] - b * s.ic_amp[i])
            .collect(),
        iq_amp: (0..s.t_s.len())
            .map(|i| c * s.ib_amp[i] - c * s.ic_amp[i])
            .collect(),
    }
}

fn modulus(s: &Series) -> TimeSeries {
    let p = park(s);
    TimeSeries {
        t_s: s.t_s.clone(),
        values: p
            .id_amp
            .iter()
            .zip(&p.iq_amp)
            .map(|(d, q)| d.hypot(*q))
            .collect(),
    }
}

/// A sinusoid-ish AMI curve with a bump at `location`, like the paper's Figure 7.
fn ami(location: f64, bump: f64) -> AmiCurve {
    let lags: Vec<usize> = (0..=300).collect();
    let ami_nats = lags
        .iter()
        .map(|&l| {
            let x = l as f64;
            0.35 + 1.6 * (-x / 12.0).exp()
                + 0.18 * (TAU * x / location).cos()
                + bump * (-((x - location) / 25.0).powi(2)).exp()
        })
        .collect();
    AmiCurve { lags, ami_nats }
}

fn region() -> FaultRegion {
    let location = FS_HZ / (2.0 * F_HZ);
    FaultRegion {
        location_lags: location,
        window_lags: (location as usize - 50, location as usize + 50),
        supply_hz: Some(F_HZ),
    }
}

fn confusion() -> Confusion {
    Confusion {
        title: "SVM (Gaussian kernel)".into(),
        class_names: vec!["healthy".into(), "fault 5 %".into(), "fault 10 %".into()],
        counts: vec![vec![8, 2, 0], vec![1, 9, 0], vec![0, 0, 10]],
    }
}

fn heat_map() -> HeatMap {
    HeatMap {
        title: "Detectability: detection rate".into(),
        x_labels: ["0.5", "1", "2", "5", "10"].map(String::from).to_vec(),
        y_labels: ["0.2", "1", "10", "100"].map(String::from).to_vec(),
        values: vec![
            vec![0.62, 0.91, 1.0, 1.0, 1.0],
            vec![0.35, 0.7, 0.97, 1.0, 1.0],
            vec![0.05, 0.08, 0.2, 0.6, 0.93],
            vec![0.0, 0.02, 0.03, f64::NAN, 0.21],
        ],
        x_title: "shorted fraction μ [%]".into(),
        y_title: "fault resistance r_f [Ω]".into(),
        value_title: "detection rate".into(),
        value_range: Some((0.0, 1.0)),
        decimals: 2,
    }
}

/// Every figure of the sample page, with its file name, title and axis titles.
struct Figures {
    currents: Svg,
    locus: LocusFigure,
    modulus: Svg,
    ami: Svg,
    confusion: Svg,
    heat_map: Svg,
}

fn figures() -> Figures {
    let healthy = sequences(10.0, 0.0, 0.2);
    let faulty = sequences(10.0, 0.6, 0.2);
    let mut noisy = modulus(&faulty);
    // A deterministic "noise" so the line is not perfectly smooth.
    for (i, v) in noisy.values.iter_mut().enumerate() {
        *v += 0.02 * ((i as f64 * 1.7).sin() + (i as f64 * 0.37).cos());
    }
    Figures {
        currents: phase_currents_svg(&faulty.excerpt(0.0, 0.06)).unwrap(),
        locus: locus_svg(&park(&faulty), Some(&park(&healthy))).unwrap(),
        modulus: modulus_svg(&noisy, Some(&modulus(&healthy))).unwrap(),
        ami: ami_svg(&ami(100.0, 0.5), Some(&ami(100.0, 0.0)), &region()).unwrap(),
        confusion: confusion_svg(&confusion()).unwrap(),
        heat_map: heat_map_svg(&heat_map()).unwrap(),
    }
}

impl Figures {
    /// (name, svg, title, axis titles)
    fn all(&self) -> Vec<(&'static str, &Svg, &'static str, Vec<&'static str>)> {
        vec![
            (
                "currents",
                &self.currents,
                "Phase currents (excerpt)",
                vec!["time [ms]", "phase current [A]", "i_a", "i_b", "i_c"],
            ),
            (
                "locus",
                &self.locus.svg,
                "Park's vector locus",
                vec!["I_d [A]", "I_q [A]"],
            ),
            (
                "modulus",
                &self.modulus,
                "Park modulus over time",
                vec![
                    "time [s]",
                    "Park modulus |I| [A]",
                    "log",
                    "healthy twin reference",
                ],
            ),
            (
                "ami",
                &self.ami,
                "Auto mutual information of the Park modulus",
                vec![
                    "lag τ [samples]",
                    "auto mutual information [nats]",
                    "log",
                    "healthy twin reference",
                ],
            ),
            (
                "confusion",
                &self.confusion,
                "Confusion matrix: SVM (Gaussian kernel)",
                vec![
                    "predicted class",
                    "true class",
                    "healthy",
                    "fault 5 %",
                    "fault 10 %",
                ],
            ),
            (
                "detectability",
                &self.heat_map,
                "Detectability: detection rate",
                vec![
                    "shorted fraction μ [%]",
                    "fault resistance r_f [Ω]",
                    "detection rate",
                    "0.5",
                    "100",
                ],
            ),
        ]
    }
}

/// All non-empty text nodes of an XML document, trimmed.
fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_owned())
        .filter(|t| !t.is_empty())
        .collect()
}

/// Parses XML; the page's `<!DOCTYPE html>` (which keeps browsers in standards mode) is
/// the only DTD allowed, it declares no entities.
fn parse(xml: &str) -> roxmltree::Document<'_> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(xml, options)
        .unwrap_or_else(|e| panic!("not well-formed XML: {e}"))
}

#[test]
fn every_figure_is_svg_xml_with_its_title_and_axis_titles() {
    let f = figures();
    for (name, svg, title, labels) in f.all() {
        let doc = parse(svg.as_str());
        assert_eq!(doc.root_element().tag_name().name(), "svg", "{name}");
        assert_eq!(
            doc.root_element().tag_name().namespace(),
            Some("http://www.w3.org/2000/svg"),
            "{name}"
        );
        let t = texts(&doc);
        assert!(
            t.iter().any(|x| x == title),
            "{name}: no title {title:?} in {t:?}"
        );
        for label in labels {
            assert!(
                t.iter().any(|x| x == label),
                "{name}: no {label:?} in {t:?}"
            );
        }
    }
}

#[test]
fn same_input_gives_the_same_bytes() {
    let (a, b) = (figures(), figures());
    for ((name, x, ..), (_, y, ..)) in a.all().into_iter().zip(b.all()) {
        assert_eq!(x, y, "{name}");
    }
    assert_eq!(
        render_html(&sample_report(&a)),
        render_html(&sample_report(&b))
    );
}

#[test]
fn locus_axis_ratio_is_the_closed_form_and_grows_with_the_negative_sequence() {
    // Positive sequence Ip and negative In give an ellipse with semi-axes Ip + In, Ip - In
    // (whatever the phase of In), so the ratio is (Ip + In)/(Ip - In). 0.2 s = 10 periods.
    let ip = 10.0;
    let mut last = 0.0;
    for in_ in [0.0, 0.2, 0.6, 1.5, 3.0] {
        let fig = locus_svg(&park(&sequences(ip, in_, 0.2)), None).unwrap();
        let expected = (ip + in_) / (ip - in_);
        assert!(
            (fig.axis_ratio - expected).abs() < 1e-6 * expected,
            "In {in_}: {} vs {expected}",
            fig.axis_ratio
        );
        assert!(fig.axis_ratio > last || in_ == 0.0);
        last = fig.axis_ratio;
        assert!(fig.reference_axis_ratio.is_none());
        let t = texts(&parse(fig.svg.as_str()));
        let label = format!("log: axis ratio {expected:.3}");
        assert!(t.contains(&label), "{label:?} not in {t:?}");
    }
    let f = figures();
    assert!((f.locus.axis_ratio - 10.6 / 9.4).abs() < 1e-6);
    assert!((f.locus.reference_axis_ratio.unwrap() - 1.0).abs() < 1e-9);
}

/// Points of the polylines drawn in `colour` (as plotters writes it, e.g. `#1F77B4`) with at
/// least `min_points` points, in pixels.
fn polylines(svg: &str, colour: &str, min_points: usize) -> Vec<Vec<(f64, f64)>> {
    let doc = parse(svg);
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
        .map(|n| {
            n.attribute("points")
                .unwrap_or_default()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect::<Vec<(f64, f64)>>()
        })
        .filter(|p| p.len() >= min_points)
        .collect()
}

#[test]
fn locus_is_drawn_with_equal_aspect_so_a_circle_looks_round() {
    let circle = park(&sequences(10.0, 0.0, 0.02));
    for reference in [None, Some(park(&sequences(7.0, 2.0, 0.02)))] {
        let fig = locus_svg(&circle, reference.as_ref()).unwrap();
        let lines = polylines(fig.svg.as_str(), "#1F77B4", 50);
        assert_eq!(lines.len(), 1);
        let (xs, ys): (Vec<f64>, Vec<f64>) = lines[0].iter().copied().unzip();
        let span = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let (w, h) = (span(&xs), span(&ys));
        assert!(w > 200.0, "circle too small: {w} px");
        assert!((w - h).abs() <= 3.0, "circle drawn {w} x {h} px");
    }
}

#[test]
fn ami_marks_the_location_inside_the_shaded_window() {
    let f = figures();
    let svg = f.ami.as_str();
    let t = texts(&parse(svg));
    assert!(t.contains(&"location = Fs/(2 f\u{302}) = 100.0 lags (f\u{302} = 50.00 Hz)".into()));
    assert!(
        t.contains(&"feature window: lags 50 to 150".into()),
        "{t:?}"
    );
    let doc = parse(svg);
    let rect = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("rect")
                && n.attribute("fill") == Some("#AA143C")
                && n.attribute("width").and_then(|w| w.parse::<f64>().ok()) > Some(30.0)
        })
        .expect("the shaded window");
    let x0: f64 = rect.attribute("x").unwrap().parse().unwrap();
    let width: f64 = rect.attribute("width").unwrap().parse().unwrap();
    let line = polylines(svg, "#AA143C", 2)
        .into_iter()
        .find(|p| p.len() == 2 && p[0].0 == p[1].0)
        .expect("the vertical location line");
    let x = line[0].0;
    // The window is location ± 50, so the line sits in its middle.
    assert!(
        (x - (x0 + 0.5 * width)).abs() <= 1.5,
        "{x} vs {x0}+{width}/2"
    );
}

#[test]
fn confusion_cells_show_counts_and_row_percentages() {
    let t = texts(&parse(confusion_svg(&confusion()).unwrap().as_str()));
    // Row 1: 8 of 10 and 2 of 10; row 2: 1 and 9 of 10; row 3: 10 of 10.
    for want in [
        "8", "2", "1", "9", "10", "80.0 %", "20.0 %", "10.0 %", "90.0 %", "100.0 %",
    ] {
        assert!(t.contains(&want.to_owned()), "{want:?} not in {t:?}");
    }
    assert!(
        t.iter().any(|x| x.starts_with("27 of 30 correct (90.0 %)")),
        "{t:?}"
    );
    let ragged = Confusion {
        counts: vec![vec![1, 2, 3], vec![1, 2], vec![1, 2, 3]],
        ..confusion()
    };
    let e = confusion_svg(&ragged).unwrap_err();
    assert!(matches!(
        e,
        ReportError::RaggedRow {
            row: 1,
            expected: 3,
            found: 2,
            ..
        }
    ));
    let e = confusion_svg(&Confusion::default()).unwrap_err();
    assert!(matches!(e, ReportError::TooFewPoints { .. }));
}

#[test]
fn heat_map_writes_every_value_and_marks_missing_cells() {
    let t = texts(&parse(heat_map_svg(&heat_map()).unwrap().as_str()));
    for want in [
        "0.62", "0.91", "0.97", "0.05", "0.21", "n/a", "1.00", "0.00",
    ] {
        assert!(t.contains(&want.to_owned()), "{want:?} not in {t:?}");
    }
    let mut bad = heat_map();
    bad.values[2].pop();
    assert!(matches!(
        heat_map_svg(&bad).unwrap_err(),
        ReportError::RaggedRow {
            row: 2,
            expected: 5,
            found: 4,
            ..
        }
    ));
    let mut bad = heat_map();
    bad.values[0][0] = f64::INFINITY;
    assert!(matches!(
        heat_map_svg(&bad).unwrap_err(),
        ReportError::NonFinite { index: 0, .. }
    ));
    let mut bad = heat_map();
    bad.value_range = Some((1.0, 1.0));
    assert!(heat_map_svg(&bad).is_err());
}

#[test]
fn figures_reject_bad_data_with_the_figure_named() {
    let mut s = sequences(1.0, 0.0, 0.01);
    s.ib_amp.pop();
    let e = phase_currents_svg(&s).unwrap_err();
    assert!(e.to_string().starts_with("phase currents figure"), "{e}");
    let e = modulus_svg(
        &TimeSeries {
            t_s: vec![0.0, 1.0],
            values: vec![1.0, f64::NAN],
        },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ReportError::NonFinite {
                what: "Park modulus figure",
                index: 1
            }
        ),
        "{e}"
    );
    let e = modulus_svg(
        &TimeSeries {
            t_s: vec![0.0, 2.0, 1.0],
            values: vec![1.0, 1.0, 1.0],
        },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, ReportError::NotIncreasing { index: 2, .. }),
        "{e}"
    );
    let backwards = AmiCurve {
        lags: vec![0, 2, 1],
        ami_nats: vec![1.0, 0.5, 0.4],
    };
    let e = ami_svg(&ami(100.0, 0.0), Some(&backwards), &region()).unwrap_err();
    assert!(
        matches!(
            e,
            ReportError::NotIncreasing {
                what: "auto mutual information figure (reference)",
                index: 2
            }
        ),
        "{e}"
    );
    let good = park(&sequences(1.0, 0.0, 0.01));
    let flat = LocusData {
        id_amp: vec![1.0, 2.0, 3.0],
        iq_amp: vec![0.0, 0.0, 0.0],
    };
    let e = locus_svg(&good, Some(&flat)).unwrap_err();
    assert!(
        matches!(
            e,
            ReportError::DegenerateLocus {
                what: "Park's vector locus figure (reference)"
            }
        ),
        "{e}"
    );
}

#[test]
fn min_max_decimation_keeps_extremes_order_and_the_budget() {
    let n = 100_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let mut y: Vec<f64> = t.iter().map(|t| (TAU * 50.0 * t).sin()).collect();
    y[31_337] = 7.0; // a one-sample spike that striding would miss
    y[77_777] = -5.0;
    let (dt, dy) = decimate_min_max(&t, &y, 3000);
    assert!(dt.len() <= 3000 && dt.len() > 2000, "{}", dt.len());
    assert_eq!(dt.len(), dy.len());
    assert!(dt.windows(2).all(|w| w[0] < w[1]));
    assert!(dy.contains(&7.0) && dy.contains(&-5.0));
    // Every kept point is a real sample.
    for (ti, yi) in dt.iter().zip(&dy) {
        let i = (ti / 1e-4).round() as usize;
        assert_eq!(y[i], *yi);
    }
    let (st, sy) = decimate_min_max(&t[..10], &y[..10], 3000);
    assert_eq!((st.as_slice(), sy.as_slice()), (&t[..10], &y[..10]));
}

fn sample_report(f: &Figures) -> Report {
    Report {
        title: "motordiag report: sample <faulty> & \"synthetic\" log".into(),
        subtitle: Some("synthetic data, 10 kHz, 50 Hz supply, 0.2 s".into()),
        verdict: Some(Verdict {
            headline: "Inter-turn fault suspected in phase a".into(),
            level: VerdictLevel::Fault,
            facts: vec![
                ("class".into(), "fault 5 %".into()),
                ("supply frequency f\u{302}".into(), "50.00 Hz".into()),
                (
                    "locus axis ratio (PCA)".into(),
                    format!(
                        "{:.3} (healthy twin {:.3})",
                        f.locus.axis_ratio,
                        f.locus.reference_axis_ratio.unwrap_or(f64::NAN)
                    ),
                ),
            ],
            json: Some(r#"{"class":"fault 5 %","score":0.93,"note":"<&>"}"#.into()),
        }),
        sections: vec![
            Section {
                heading: "Phase currents".into(),
                blocks: vec![Block::Figure {
                    svg: f.currents.clone(),
                    caption: "The first 60 ms of the log.".into(),
                }],
            },
            Section {
                heading: "Park's vector".into(),
                blocks: vec![
                    Block::Figure {
                        svg: f.locus.svg.clone(),
                        caption: "Locus: a circle when healthy, an ellipse when faulty.".into(),
                    },
                    Block::Figure {
                        svg: f.modulus.clone(),
                        caption: "Park modulus: the fault adds a ripple at 2f.".into(),
                    },
                ],
            },
            Section {
                heading: "Auto mutual information".into(),
                blocks: vec![Block::Figure {
                    svg: f.ami.clone(),
                    caption: "AMI over lag; the features are the values in the window.".into(),
                }],
            },
            Section {
                heading: "Evaluation".into(),
                blocks: vec![
                    Block::Metrics {
                        caption: "Table 1: test-set performance".into(),
                        rows: vec![
                            MetricsRow {
                                classifier: "SVM <rbf> & co".into(),
                                accuracy: 0.9,
                                precision: 0.9134,
                                recall: 0.9,
                                f1: 0.899,
                                balanced_accuracy: 0.9,
                            },
                            MetricsRow {
                                classifier: "kNN (cosine)".into(),
                                accuracy: 0.8,
                                precision: f64::NAN,
                                recall: 0.8,
                                f1: 0.79,
                                balanced_accuracy: 0.8,
                            },
                        ],
                    },
                    Block::FigureGrid(vec![
                        (f.confusion.clone(), "SVM".into()),
                        (f.confusion.clone(), "SVM again".into()),
                    ]),
                    Block::Figure {
                        svg: f.heat_map.clone(),
                        caption: "Detection rate over μ × r_f.".into(),
                    },
                    Block::Paragraph("Faults through r_f ≥ 10 Ω barely show: physics.".into()),
                    Block::Facts(vec![("seed".into(), "42".into())]),
                ],
            },
        ],
    }
}

#[test]
fn page_is_self_contained_xml_with_the_verdict_first_and_every_figure() {
    let f = figures();
    let html = render_html(&sample_report(&f));
    if let Ok(path) = std::env::var("MOTORDIAG_REPORT_SAMPLE") {
        std::fs::write(&path, &html).unwrap();
        let dir = std::path::Path::new(&path).with_extension("svg.d");
        let named: Vec<(&str, &Svg)> = f.all().iter().map(|(n, s, ..)| (*n, *s)).collect();
        write_svg_files(&dir, &named).unwrap();
        // And a healthy log beside it, for the look of a green report.
        let healthy = sequences(10.0, 0.03, 0.2);
        let reference = sequences(10.0, 0.0, 0.2);
        let g = Figures {
            currents: phase_currents_svg(&healthy.excerpt(0.0, 0.06)).unwrap(),
            locus: locus_svg(&park(&healthy), Some(&park(&reference))).unwrap(),
            modulus: modulus_svg(&modulus(&healthy), Some(&modulus(&reference))).unwrap(),
            ami: ami_svg(&ami(100.0, 0.02), Some(&ami(100.0, 0.0)), &region()).unwrap(),
            confusion: f.confusion.clone(),
            heat_map: f.heat_map.clone(),
        };
        let mut report = sample_report(&g);
        report.title = "motordiag report: sample healthy log".into();
        if let Some(v) = report.verdict.as_mut() {
            v.headline = "No stator fault found".into();
            v.level = VerdictLevel::Healthy;
            v.facts[0].1 = "healthy".into();
        }
        std::fs::write(format!("{path}.healthy.html"), render_html(&report)).unwrap();
    }
    let doc = parse(&html);
    assert_eq!(doc.root_element().tag_name().name(), "html");
    let body = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("body"))
        .unwrap();
    let sections: Vec<_> = body
        .children()
        .filter(|n| n.has_tag_name("section"))
        .collect();
    assert_eq!(sections[0].attribute("id"), Some("verdict"));
    assert_eq!(sections.len(), 5);
    let t = texts(&doc);
    for (name, _, title, labels) in f.all() {
        assert!(
            t.iter().any(|x| x == title),
            "{name}: {title:?} not in the page"
        );
        for label in labels {
            assert!(
                t.iter().any(|x| x == label),
                "{name}: {label:?} not in the page"
            );
        }
    }
    let svgs = doc.descendants().filter(|n| n.has_tag_name("svg")).count();
    assert_eq!(svgs, 7);
    // No script, no styles or images from elsewhere: the only URLs are XML namespaces.
    assert!(!html.contains("<script"));
    let urls = html.matches("http").count();
    let namespaces = html.matches("xmlns=\"http://www.w3.org/").count();
    assert_eq!(urls, namespaces);
    // The machine-readable verdict is there verbatim.
    let json = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("verdict-json"))
        .and_then(|n| n.text())
        .unwrap();
    assert_eq!(json, r#"{"class":"fault 5 %","score":0.93,"note":"<&>"}"#);
}

#[test]
fn page_escapes_text_and_formats_table_1() {
    let f = figures();
    let html = render_html(&sample_report(&f));
    assert!(html.contains("sample &lt;faulty&gt; &amp; &quot;synthetic&quot; log"));
    assert!(html.contains("SVM &lt;rbf&gt; &amp; co"));
    assert!(!html.contains("<faulty>") && !html.contains("<rbf>"));
    let doc = parse(&html);
    let title = doc
        .descendants()
        .find(|n| n.has_tag_name("h1"))
        .and_then(|n| n.text())
        .unwrap();
    assert_eq!(
        title,
        "motordiag report: sample <faulty> & \"synthetic\" log"
    );
    let table = doc.descendants().find(|n| n.has_tag_name("table")).unwrap();
    let cells: Vec<Vec<String>> = table
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .map(|tr| {
            tr.children()
                .filter(|c| c.is_element())
                .map(|c| {
                    c.descendants()
                        .filter(|d| d.is_text())
                        .filter_map(|d| d.text())
                        .collect::<String>()
                })
                .collect()
        })
        .collect();
    assert_eq!(
        cells[0],
        [
            "classifier",
            "accuracy [%]",
            "precision [%]",
            "recall [%]",
            "F1 [%]",
            "balanced accuracy [%]"
        ]
    );
    assert_eq!(
        cells[1],
        ["SVM <rbf> & co", "90.0", "91.3", "90.0", "89.9", "90.0"]
    );
    assert_eq!(
        cells[2],
        ["kNN (cosine)", "80.0", "n/a", "80.0", "79.0", "80.0"]
    );
    // The better classifier's values are bold.
    let bold: Vec<&str> = table
        .descendants()
        .filter(|n| n.has_tag_name("strong"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(bold, ["90.0", "91.3", "90.0", "89.9", "90.0"]);
}

#[test]
fn escape_replaces_the_markup_characters() {
    assert_eq!(
        escape(r#"a<b & c>"d"'e'"#),
        "a&lt;b &amp; c&gt;&quot;d&quot;&#39;e&#39;"
    );
    assert_eq!(escape("μ × r_f, Ω"), "μ × r_f, Ω");
    // Round trip through an XML parser gives the text back.
    let raw = r#"<&>"' tricky"#;
    let xml = format!("<p a=\"{}\">{}</p>", escape(raw), escape(raw));
    let doc = parse(&xml);
    assert_eq!(doc.root_element().text(), Some(raw));
    assert_eq!(doc.root_element().attribute("a"), Some(raw));
}

#[test]
fn svg_text_is_escaped_by_the_renderer() {
    let map = HeatMap {
        title: "a <b> & \"c\"".into(),
        ..heat_map()
    };
    let svg = heat_map_svg(&map).unwrap();
    let t = texts(&parse(svg.as_str()));
    assert!(t.contains(&"a <b> & \"c\"".to_owned()));
}

#[test]
fn single_class_and_single_cell_grids_draw() {
    let one = Confusion {
        title: String::new(),
        class_names: vec!["healthy".into()],
        counts: vec![vec![5]],
    };
    let t = texts(&parse(confusion_svg(&one).unwrap().as_str()));
    assert!(t.contains(&"Confusion matrix".to_owned()) && t.contains(&"100.0 %".to_owned()));
    let map = HeatMap {
        x_labels: vec!["1".into()],
        y_labels: vec!["0.2".into()],
        values: vec![vec![0.5]],
        value_range: None,
        ..heat_map()
    };
    let t = texts(&parse(heat_map_svg(&map).unwrap().as_str()));
    assert!(t.contains(&"0.50".to_owned()), "{t:?}");
}

#[test]
fn grid_cells_tile_the_plotting_area_without_a_spare_column() {
    // Cells are the rects of equal size; with 5 columns they must be 5 abutting columns, and
    // the x axis (drawn under the cells' row) must end where the last column ends.
    let svg = heat_map_svg(&heat_map()).unwrap();
    let doc = parse(svg.as_str());
    let num = |n: &roxmltree::Node<'_, '_>, a: &str| -> f64 {
        n.attribute(a)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let cells: Vec<(f64, f64, f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect"))
        .map(|n| {
            (
                num(&n, "x"),
                num(&n, "y"),
                num(&n, "width"),
                num(&n, "height"),
            )
        })
        .filter(|&(_, _, w, h)| w > 40.0 && h > 30.0 && w < 200.0)
        .collect();
    assert_eq!(cells.len(), 20, "{cells:?}");
    let left = cells.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let right = cells
        .iter()
        .map(|c| c.0 + c.2)
        .fold(f64::NEG_INFINITY, f64::max);
    let width = cells[0].2;
    assert!(
        ((right - left) - 5.0 * width).abs() <= 5.0,
        "{left}..{right}, cell {width}"
    );
    let bottom = cells
        .iter()
        .map(|c| c.1 + c.3)
        .fold(f64::NEG_INFINITY, f64::max);
    // The x axis: the black horizontal polyline along the cells' bottom edge.
    let axis_right = polylines(svg.as_str(), "#000000", 2)
        .into_iter()
        .filter(|p| p.iter().all(|q| (q.1 - bottom).abs() <= 2.0))
        .filter(|p| p.iter().any(|q| q.0 <= left + 2.0))
        .flat_map(|p| p.into_iter().map(|q| q.0))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(axis_right > right - 10.0, "no x axis found: {axis_right}");
    assert!(
        axis_right <= right + 2.0,
        "axis runs on to {axis_right}, cells end at {right}"
    );
}

#[test]
fn a_tiny_modulus_ripple_is_drawn_small_not_blown_up_to_the_full_height() {
    // ±0.1 % of a 12 A modulus: the axis keeps a span of at least 5 % of the mean (0.6 A),
    // so the line covers at most 0.024/0.6 = 4 % of the plotting height (plus padding).
    let t_s: Vec<f64> = (0..2000).map(|i| i as f64 / FS_HZ).collect();
    let small = TimeSeries {
        values: t_s
            .iter()
            .map(|t| 12.0 + 0.012 * (TAU * 100.0 * t).sin())
            .collect(),
        t_s: t_s.clone(),
    };
    let big = TimeSeries {
        values: t_s
            .iter()
            .map(|t| 12.0 + 1.2 * (TAU * 100.0 * t).sin())
            .collect(),
        t_s,
    };
    let extent = |s: &TimeSeries| {
        let svg = modulus_svg(s, None).unwrap();
        let line = polylines(svg.as_str(), "#1F77B4", 100).remove(0);
        let ys: Vec<f64> = line.iter().map(|p| p.1).collect();
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - ys.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (e_small, e_big) = (extent(&small), extent(&big));
    assert!(e_big > 200.0, "{e_big}");
    assert!(e_small < 0.06 * e_big + 2.0, "{e_small} vs {e_big}");
}

#[test]
fn tick_labels_have_the_decimals_of_the_step() {
    // The modulus of the healthy sample spans about 0.9 A: ticks every 0.1 A, so one decimal.
    let t_s: Vec<f64> = (0..200).map(|i| i as f64 / FS_HZ).collect();
    let flat = TimeSeries {
        values: t_s
            .iter()
            .map(|t| 12.0 + 0.01 * (TAU * 100.0 * t).sin())
            .collect(),
        t_s,
    };
    let t = texts(&parse(modulus_svg(&flat, None).unwrap().as_str()));
    assert!(t.contains(&"12.0".to_owned()), "{t:?}");
    assert!(!t.iter().any(|x| x.starts_with("12.00")), "{t:?}");
    // Time over 20 ms: ticks every 2 ms = 0.002 s, three decimals.
    assert!(
        t.contains(&"0.002".to_owned()) || t.contains(&"0.004".to_owned()),
        "{t:?}"
    );
}

mod phasors;

#[test]
fn a_text_table_has_its_header_escaped_cells_and_a_short_row_padded() {
    let report = Report {
        title: "t".into(),
        sections: vec![Section {
            heading: "Features".into(),
            blocks: vec![Block::Table {
                caption: "Physics <features>".into(),
                header: vec!["feature".into(), "log".into(), "this motor healthy".into()],
                rows: vec![
                    vec!["a & b".into(), "1.000 %".into(), "0.900 % ± 0.100 %".into()],
                    vec!["short".into()],
                ],
            }],
        }],
        ..Default::default()
    };
    let html = render_html(&report);
    let doc = parse(&html);
    let table = doc
        .descendants()
        .find(|n| n.has_tag_name("table"))
        .expect("a table");
    let th: Vec<String> = table
        .descendants()
        .filter(|n| n.has_tag_name("th"))
        .map(|n| n.text().unwrap_or_default().to_string())
        .collect();
    assert_eq!(th, ["feature", "log", "this motor healthy"]);
    let rows: Vec<Vec<String>> = table
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .skip(1)
        .map(|tr| {
            tr.children()
                .filter(|n| n.has_tag_name("td"))
                .map(|n| n.text().unwrap_or_default().to_string())
                .collect()
        })
        .collect();
    assert_eq!(
        rows,
        [
            vec!["a & b", "1.000 %", "0.900 % ± 0.100 %"],
            vec!["short", "", ""]
        ]
    );
    assert!(html.contains("Physics &lt;features&gt;"), "{html}");
}
