//! End-to-end tests of `motordiag report` and `motordiag evaluate --report`, run as the real
//! binary on twin logs made by `motordiag dataset` in temporary folders (issue 6).

use std::path::{Path, PathBuf};

use crate::common::{motordiag, ok};

/// Parses XML (the page starts with `<!DOCTYPE html>`, so a DTD is allowed).
pub(crate) fn parse(xml: &str) -> roxmltree::Document<'_> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    roxmltree::Document::parse_with_options(xml, options).expect("well-formed XML")
}

/// All text inside a node, concatenated.
pub(crate) fn text_of(node: roxmltree::Node<'_, '_>) -> String {
    node.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .collect()
}

/// The texts of an SVG's `<text>` elements.
fn svg_texts(node: roxmltree::Node<'_, '_>) -> Vec<String> {
    node.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| text_of(n).trim().to_string())
        .collect()
}

/// The value (`<dd>`) of the fact labelled `label` (`<dt>`).
pub(crate) fn fact(doc: &roxmltree::Document<'_>, label: &str) -> String {
    let dt = doc
        .descendants()
        .find(|n| n.has_tag_name("dt") && text_of(*n) == label)
        .unwrap_or_else(|| panic!("no fact {label:?} in the page"));
    let dd = dt
        .next_siblings()
        .find(|n| n.has_tag_name("dd"))
        .expect("a <dd> after the <dt>");
    text_of(dd)
}

/// One healthy log and two faulty ones (μ = 0.05 and 0.1 through 0.2 Ω), 1 s at 50 Hz.
fn logs(dir: &Path) -> [PathBuf; 3] {
    ok(
        dir,
        &[
            "dataset",
            "-o",
            "d",
            "--supply-hz",
            "50",
            "--fault-fractions",
            "0,0.05,0.1",
            "--fault-resistances-ohm",
            "0.2",
            "--seeds",
            "1",
            "--duration-s",
            "1",
            "-q",
        ],
    );
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir.join("d"))
        .expect("the dataset folder")
        .map(|e| e.expect("a folder entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .map(|p| p.strip_prefix(dir).expect("inside the dir").to_path_buf())
        .collect();
    found.sort();
    let pick = |prefix: &str| {
        found
            .iter()
            .find(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(prefix))
            })
            .unwrap_or_else(|| panic!("no {prefix} log in {found:?}"))
            .clone()
    };
    [pick("healthy_"), pick("mu5_"), pick("mu10_")]
}

/// The figures of a diagnosis report: file stem, title, axis titles, legend entries.
const DIAGNOSIS_FIGURES: [(&str, &str, [&str; 2], &[&str]); 5] = [
    (
        "currents",
        "Phase currents: log",
        ["time [ms]", "phase current [A]"],
        &["i_a", "i_b", "i_c"],
    ),
    (
        "currents-twin",
        "Phase currents: healthy twin",
        ["time [ms]", "phase current [A]"],
        &["i_a", "i_b", "i_c"],
    ),
    (
        "locus",
        "Park's vector locus",
        ["I_d [A]", "I_q [A]"],
        &["healthy twin reference: axis ratio"],
    ),
    (
        "modulus",
        "Park modulus over time",
        ["time [s]", "Park modulus |I| [A]"],
        &["healthy twin reference", "log"],
    ),
    (
        "ami",
        "Auto mutual information of the Park modulus",
        ["lag τ [samples]", "auto mutual information [nats]"],
        &[
            "healthy twin reference",
            "location = Fs/(2 f",
            "feature window",
        ],
    ),
];

fn assert_figure(texts: &[String], title: &str, axes: &[&str], legend: &[&str], whose: &str) {
    for want in std::iter::once(&title).chain(axes) {
        assert!(
            texts.iter().any(|t| t == want),
            "{whose}: no text {want:?} in {texts:?}"
        );
    }
    for want in legend {
        assert!(
            texts.iter().any(|t| t.starts_with(want)),
            "{whose}: no legend entry {want:?} in {texts:?}"
        );
    }
}

/// Axis ratio of the points of the log's locus as drawn (the thin blue polyline), by PCA
/// in pixel coordinates: the figure has equal scales, so the ratio survives the mapping.
fn drawn_axis_ratio(svg: &roxmltree::Document<'_>) -> f64 {
    let line = svg
        .descendants()
        .filter(|n| {
            n.has_tag_name("polyline")
                && n.attribute("stroke")
                    .is_some_and(|s| s.eq_ignore_ascii_case("#1f77b4"))
        })
        .max_by_key(|n| n.attribute("points").map_or(0, str::len))
        .expect("the log's locus polyline");
    let pts: Vec<(f64, f64)> = line
        .attribute("points")
        .expect("points")
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').expect("x,y");
            (x.parse().expect("x"), y.parse().expect("y"))
        })
        .collect();
    assert!(pts.len() > 1000, "{} points drawn", pts.len());
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (x, y) in &pts {
        sxx += (x - mx) * (x - mx) / n;
        syy += (y - my) * (y - my) / n;
        sxy += (x - mx) * (y - my) / n;
    }
    let half_trace = 0.5 * (sxx + syy);
    let disc = (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    ((half_trace + disc) / (half_trace - disc)).sqrt()
}

#[test]
fn diagnosis_reports_show_every_figure_the_diagnose_verdict_and_the_locus_shape() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    let mut ratios = Vec::new();
    for (k, log) in logs(d).iter().enumerate() {
        let log_s = log.to_str().expect("a UTF-8 path");
        let html_name = format!("r{k}.html");
        let svg_dir = format!("figs{k}");
        ok(d, &["report", log_s, "-o", &html_name, "--svg", &svg_dir]);
        let html = std::fs::read_to_string(d.join(&html_name)).expect("the report");
        let doc = parse(&html);
        assert!(!html.contains("<script"), "no script in the page");
        assert!(
            !html.contains("src=\"http") && !html.contains("href=\"http"),
            "no network reference in the page"
        );

        // The verdict: first thing after the header, and exactly `diagnose --json`'s.
        let verdict = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("verdict"))
            .expect("a verdict block");
        let first_section = doc
            .descendants()
            .find(|n| n.has_tag_name("section"))
            .expect("sections");
        assert_eq!(first_section, verdict, "the verdict comes first");
        let embedded = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("verdict-json"))
            .map(text_of)
            .expect("the verdict JSON");
        let embedded: serde_json::Value =
            serde_json::from_str(&embedded).expect("the embedded verdict is JSON");
        let diagnosed: serde_json::Value =
            serde_json::from_str(&ok(d, &["diagnose", log_s, "--json"])).expect("diagnose JSON");
        assert_eq!(embedded, diagnosed[0], "{log_s}");
        let expected_class = if k == 0 { "healthy" } else { "fault" };
        let class = verdict.attribute("class").expect("a class");
        assert_eq!(
            class.contains("verdict-fault"),
            diagnosed[0]["verdict"] == "fault",
            "{log_s}: colour {class} vs verdict {} (expected {expected_class})",
            diagnosed[0]["verdict"]
        );

        // Every figure, inline in the page and as its own file, with title, axes, legend.
        let page_svgs: Vec<Vec<String>> = doc
            .descendants()
            .filter(|n| n.has_tag_name("svg"))
            .map(svg_texts)
            .collect();
        assert_eq!(page_svgs.len(), DIAGNOSIS_FIGURES.len());
        let mut files: Vec<String> = std::fs::read_dir(d.join(&svg_dir))
            .expect("the figure folder")
            .map(|e| {
                e.expect("an entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        files.sort();
        let mut expected: Vec<String> = DIAGNOSIS_FIGURES
            .iter()
            .map(|f| format!("{}.svg", f.0))
            .collect();
        expected.sort();
        assert_eq!(files, expected, "one file per figure and nothing else");
        for (stem, title, axes, legend) in DIAGNOSIS_FIGURES {
            let text = std::fs::read_to_string(d.join(&svg_dir).join(format!("{stem}.svg")))
                .expect("a figure file");
            let svg = parse(&text);
            assert_eq!(svg.root_element().tag_name().name(), "svg");
            assert_figure(&svg_texts(svg.root_element()), title, &axes, legend, stem);
            let inline = page_svgs
                .iter()
                .find(|t| t.iter().any(|s| s == title))
                .unwrap_or_else(|| panic!("figure {title:?} missing from the page"));
            assert_figure(inline, title, &axes, legend, &format!("page {stem}"));
            if stem == "locus" {
                let stated: f64 = fact(&doc, "axis ratio of the log's locus")
                    .parse()
                    .expect("a number");
                let drawn = drawn_axis_ratio(&svg);
                assert!(
                    (drawn - stated).abs() < 0.02 * stated,
                    "{log_s}: stated axis ratio {stated} but the drawn locus has {drawn}"
                );
                let twin: f64 = fact(&doc, "axis ratio of the healthy twin's locus")
                    .parse()
                    .expect("a number");
                assert!((twin - 1.0).abs() < 0.01, "healthy twin ratio {twin}");
                ratios.push(stated);
            }
        }
    }
    let [healthy, mu5, mu10] = [ratios[0], ratios[1], ratios[2]];
    assert!((healthy - 1.0).abs() < 0.01, "healthy axis ratio {healthy}");
    assert!(mu5 > healthy + 0.03, "μ = 0.05: {mu5} vs healthy {healthy}");
    assert!(mu10 > mu5 + 0.03, "μ = 0.1: {mu10} vs μ = 0.05: {mu5}");
}

#[test]
fn bad_input_fails_with_exit_1_and_leaves_no_output() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    std::fs::write(
        d.join("corrupt.mcap"),
        b"\x89MCAP0\r\nnot really an MCAP file",
    )
    .expect("write");
    let [healthy, ..] = logs(d);
    let bytes = std::fs::read(d.join(&healthy)).expect("read");
    std::fs::write(d.join("truncated.mcap"), &bytes[..bytes.len() / 2]).expect("write");
    for (input, why) in [
        ("missing.mcap", "reading currents"),
        ("corrupt.mcap", "reading currents"),
        ("truncated.mcap", "reading currents"),
    ] {
        let out = motordiag(d, &["report", input, "-o", "out.html", "--svg", "figs"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{input}: {stderr}");
        assert!(
            stderr.contains(why) && stderr.contains(input),
            "{input}: {stderr}"
        );
        assert!(!d.join("out.html").exists(), "{input}: a report was left");
        assert!(!d.join("figs").exists(), "{input}: figures were left");
    }
    let healthy = healthy.to_str().expect("UTF-8");
    // A bad excerpt and a missing model are errors too, before anything is written.
    let out = motordiag(
        d,
        &["report", healthy, "-o", "out.html", "--excerpt-s", "0"],
    );
    assert_eq!(out.status.code(), Some(1));
    let out = motordiag(
        d,
        &["report", healthy, "-o", "out.html", "--model", "no.json"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no.json"));
    assert!(!d.join("out.html").exists());
    // Usage errors are clap's: exit 2.
    let out = motordiag(d, &["report", healthy]);
    assert_eq!(out.status.code(), Some(2));
    let out = motordiag(d, &["evaluate", "d/manifest.csv", "--svg", "figs"]);
    assert_eq!(out.status.code(), Some(2), "--svg needs --report");
}

#[test]
fn evaluation_report_has_conditions_table_1_confusion_matrices_and_heat_maps() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(
        d,
        &[
            "dataset",
            "-o",
            "e",
            "--supply-hz",
            "50",
            "--fault-fractions",
            "0,0.1",
            "--fault-resistances-ohm",
            "0.2,1",
            "--noise-pct",
            "0.5",
            "--seeds",
            "3",
            "--duration-s",
            "2",
            "-q",
        ],
    );
    let stdout = ok(
        d,
        &[
            "evaluate",
            "e/manifest.csv",
            "--classifiers",
            "knn,lda",
            "--splits",
            "cv",
            "--cv",
            "3",
            "--json",
            "-q",
            "--report",
            "eval.html",
            "--svg",
            "figs",
        ],
    );
    let ev: serde_json::Value = serde_json::from_str(&stdout).expect("evaluate JSON");
    let html = std::fs::read_to_string(d.join("eval.html")).expect("the report");
    let doc = parse(&html);

    // The conditions are stated in text.
    assert_eq!(
        fact(&doc, "sensor noise [% of the healthy peak current]"),
        "0.5"
    );
    assert_eq!(fact(&doc, "fault resistance r_f [Ω]"), "0.2, 1");
    assert!(fact(&doc, "splits").starts_with("cv"));
    assert!(fact(&doc, "classes (windows)").contains("healthy"));

    // Table 1: one row per classifier with the JSON's metrics, as percentages.
    let table = doc
        .descendants()
        .find(|n| n.has_tag_name("table"))
        .expect("Table 1");
    let rows: Vec<Vec<String>> = table
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .skip(1)
        .map(|tr| {
            tr.children()
                .filter(|c| c.has_tag_name("td"))
                .map(text_of)
                .collect()
        })
        .collect();
    let json_rows = ev["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), json_rows.len());
    for (row, j) in rows.iter().zip(json_rows) {
        let acc = j["report"]["metrics"]["accuracy"]
            .as_f64()
            .expect("accuracy");
        let bal = j["report"]["metrics"]["balanced_accuracy"]
            .as_f64()
            .expect("balanced accuracy");
        assert_eq!(row[1], format!("{:.1}", 100.0 * acc), "{row:?}");
        assert_eq!(row[5], format!("{:.1}", 100.0 * bal), "{row:?}");
    }

    // Confusion matrices (one per classifier) and the detectability heat map, as files
    // and inline, with titles and axis labels; the counts drawn are the JSON's.
    let svgs: Vec<roxmltree::Node<'_, '_>> = doc
        .descendants()
        .filter(|n| n.has_tag_name("svg"))
        .collect();
    assert_eq!(svgs.len(), 3, "two confusion matrices and one heat map");
    for (j, name) in json_rows.iter().zip(["knn", "lda"]) {
        let file = format!("figs/confusion-ami-cv-{name}.svg");
        let text = std::fs::read_to_string(d.join(&file)).expect("a confusion file");
        let texts = svg_texts(parse(&text).root_element());
        assert!(
            texts.iter().any(|t| t.starts_with("Confusion matrix:")),
            "{texts:?}"
        );
        for label in ["predicted class", "true class", "healthy", "mu10"] {
            assert!(texts.iter().any(|t| t == label), "{file}: {label:?}");
        }
        let counts = &j["report"]["confusion"]["counts"];
        let diagonal: u64 = (0..2).filter_map(|i| counts[i][i].as_u64()).sum();
        let total: u64 = (0..2)
            .flat_map(|i| (0..2).filter_map(move |k| counts[i][k].as_u64()))
            .sum();
        let footer = format!("{diagonal} of {total} correct");
        assert!(
            texts.iter().any(|t| t.starts_with(&footer)),
            "{file}: {footer}"
        );
    }
    let text = std::fs::read_to_string(d.join("figs/detectability-ami-cv-noise0p5-unbalance0.svg"))
        .expect("the heat map file");
    let texts = svg_texts(parse(&text).root_element());
    for label in [
        "Flagged windows: noise 0.5 %, unbalance 0 %",
        "fault resistance r_f [Ω]",
        "shorted fraction μ (class)",
        "flagged windows [%]",
        "0 (healthy)",
        "0.1 (mu10)",
        "none",
        "0.2",
        "1",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "heat map: {label:?} in {texts:?}"
        );
    }
    // Every cell value drawn is a flagged percentage of the JSON's map.
    let cells = ev["detectability"][0]["cells"].as_array().expect("cells");
    for c in cells {
        let v = format!("{:.0}", 100.0 * c["flagged"].as_f64().expect("flagged"));
        assert!(texts.contains(&v), "cell value {v} not drawn");
    }
    assert_eq!(
        std::fs::read_dir(d.join("figs")).expect("figs").count(),
        3,
        "one file per figure"
    );
}

/// `(log, twin)` from a fact written `"{log} A, {twin} A"`.
fn pair_a(text: &str) -> (f64, f64) {
    let mut it = text.split(',').map(|s| {
        s.trim()
            .trim_end_matches('A')
            .trim()
            .parse::<f64>()
            .expect("a number of amperes")
    });
    (it.next().expect("log"), it.next().expect("twin"))
}

#[test]
fn twin_reference_follows_the_logs_motor_metadata_and_falls_back_without_it() {
    // A healthy ABB 2.2 kW log at 40 Hz: the healthy twin at the same motor, load and
    // supply must draw the same current (the log is the twin, with another noise seed).
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(
        d,
        &[
            "dataset",
            "-o",
            "abb",
            "--motor",
            "abb-2k2",
            "--supply-hz",
            "40",
            "--fault-fractions",
            "0",
            "--seeds",
            "1",
            "--duration-s",
            "2.5",
            "-q",
        ],
    );
    let log = std::fs::read_dir(d.join("abb"))
        .expect("the dataset")
        .map(|e| e.expect("an entry").path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .expect("a log");
    let log = log.to_str().expect("UTF-8");
    ok(d, &["report", log, "-o", "abb.html"]);
    let html = std::fs::read_to_string(d.join("abb.html")).expect("the report");
    let doc = parse(&html);
    assert!(
        fact(&doc, "motor").starts_with("abb-2k2"),
        "{}",
        fact(&doc, "motor")
    );
    assert!(
        fact(&doc, "supply").starts_with("40.0"),
        "{}",
        fact(&doc, "supply")
    );
    // The figures come from the first window; the facts speak of the whole log.
    assert_eq!(fact(&doc, "duration"), "2.500 s (25000 samples)");
    assert!(html.contains("2.500 s at 10000 Hz; figures from the first 1.000 s window"));
    let (log_a, twin_a) = pair_a(&fact(&doc, "mean modulus: log, twin"));
    assert!(
        (log_a - twin_a).abs() < 0.005 * log_a,
        "log {log_a} A vs twin {twin_a} A"
    );

    // The same currents without metadata (through CSV): the default 500 W motor, no noise,
    // and a visibly different current, stated as such.
    ok(d, &["export", log, "-o", "abb.csv"]);
    ok(
        d,
        &[
            "import",
            "abb.csv",
            "--sample-rate-hz",
            "10000",
            "-o",
            "bare.mcap",
        ],
    );
    ok(d, &["report", "bare.mcap", "-o", "bare.html"]);
    let html = std::fs::read_to_string(d.join("bare.html")).expect("the report");
    let doc = parse(&html);
    assert!(
        fact(&doc, "motor").contains("default"),
        "{}",
        fact(&doc, "motor")
    );
    assert!(fact(&doc, "sensor noise").starts_with("none"));
    let (bare_log, bare_twin) = pair_a(&fact(&doc, "mean modulus: log, twin"));
    assert!((bare_log - log_a).abs() < 1e-3 * log_a, "same currents");
    assert!(
        (bare_log - bare_twin).abs() > 0.2 * bare_log,
        "{bare_log} vs {bare_twin}"
    );
}

#[test]
fn report_svg_keeps_a_users_own_file_and_replaces_only_its_own_figures() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(d, &["simulate", "-o", "h.mcap", "--duration-s", "2"]);
    std::fs::create_dir(d.join("figs")).expect("a folder");
    // The page of a log without voltages draws no phasor diagram, and removes an earlier
    // one of ours; this one is the user's.
    std::fs::write(d.join("figs/phasors.svg"), "<svg>my own drawing</svg>").expect("write");
    std::fs::write(d.join("figs/notes.txt"), "mine too").expect("write");
    ok(d, &["report", "h.mcap", "-o", "r.html", "--svg", "figs"]);
    assert_eq!(
        std::fs::read_to_string(d.join("figs/phasors.svg")).expect("still there"),
        "<svg>my own drawing</svg>"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("figs/notes.txt")).expect("still there"),
        "mine too"
    );
    let locus = std::fs::read_to_string(d.join("figs/locus.svg")).expect("a figure");
    assert!(locus.starts_with(motordiag_report::FIGURE_MARK), "marked");
    // A second run replaces the figures it wrote.
    ok(d, &["report", "h.mcap", "-o", "r.html", "--svg", "figs"]);
    assert_eq!(
        std::fs::read_to_string(d.join("figs/locus.svg")).expect("a figure"),
        locus
    );
    let mut names: Vec<String> = std::fs::read_dir(d.join("figs"))
        .expect("the folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "ami.svg",
            "currents-twin.svg",
            "currents.svg",
            "locus.svg",
            "modulus.svg",
            "notes.txt",
            "phasors.svg"
        ]
    );
}

/// `report --motor` refuses what is not a motor profile with one `error:` line naming it,
/// before writing anything.
#[test]
fn report_with_a_bad_motor_profile_says_so_in_one_line() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let d = dir.path();
    ok(d, &["simulate", "-o", "log.mcap", "--duration-s", "2"]);
    std::fs::create_dir(d.join("folder")).unwrap();
    std::fs::write(d.join("garbage.toml"), "this is = = not toml\n").unwrap();
    // Motor parameters are not a profile (no calibration, no baseline).
    std::fs::write(
        d.join("params.toml"),
        "stator_resistance_ohm = 2.3\nrotor_resistance_ohm = 3.1\n",
    )
    .unwrap();
    // A profile whose field a hand edit broke.
    ok(d, &crate::common::REAL_MOTOR_NAMEPLATE);
    for (motor, says) in [
        ("missing.toml", "reading the motor profile missing.toml"),
        ("folder", "not a file"),
        ("garbage.toml", "not a motor profile"),
        ("params.toml", "not a motor profile"),
        ("motor.toml", "not a motor profile"),
    ] {
        let out = motordiag(d, &["report", "log.mcap", "-o", "r.html", "--motor", motor]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{motor}: {err}");
        assert_eq!(err.lines().count(), 1, "{motor}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(says) && err.contains(motor),
            "{motor}: {err}"
        );
        assert!(!d.join("r.html").exists(), "{motor}: a page was written");
    }
}
