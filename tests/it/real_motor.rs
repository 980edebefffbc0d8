//! The real motor of `tests/data/real/` (three healthy recordings of an unloaded 0.56 kW,
//! 60 Hz motor from a DAQ, scale unknown; licence and source in that folder's README) through
//! the path a user has: `import` → `motor` (its nameplate) → `calibrate` → `train --motor` →
//! `diagnose`.

use std::path::Path;

use crate::common::{json, ok};

const LOGS: [&str; 3] = ["healthy_001", "healthy_002", "healthy_003"];

/// Imports the three recordings and writes the nameplate's motor file into `d`.
fn setup(d: &Path) {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real");
    for name in LOGS {
        let csv = data.join(format!("{name}.csv"));
        ok(
            d,
            &[
                "import",
                csv.to_str().expect("a UTF-8 path"),
                "--no-header",
                "--columns",
                "ia,ib,ic",
                "--sample-rate-hz",
                "1000",
                "-o",
                &format!("{name}.mcap"),
            ],
        );
    }
    // Baldor CM3542: 0.75 hp (0.56 kW), 230 V, 3 A, 1725 rpm, 60 Hz, 4 poles.
    ok(d, &crate::common::REAL_MOTOR_NAMEPLATE);
}

/// `calibrate --json` on the logs `subset` (indices into [`LOGS`]), profile `out`.
fn calibrate(d: &Path, subset: &[usize], out: &str) -> serde_json::Value {
    let files: Vec<String> = subset
        .iter()
        .map(|&i| format!("{}.mcap", LOGS[i]))
        .collect();
    let mut args = vec!["calibrate"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--motor", "motor.toml", "-o", out, "--json"]);
    json(d, &args)
}

#[test]
fn every_subset_of_the_real_logs_calibrates_inside_the_physical_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let subsets: [&[usize]; 7] = [&[0], &[1], &[2], &[0, 1], &[0, 2], &[1, 2], &[0, 1, 2]];
    for subset in subsets {
        let fit = calibrate(d, subset, "p.toml");
        let logs = fit["logs"].as_array().unwrap();
        assert_eq!(logs.len(), subset.len());
        // Unloaded at about 1.5-1.7 times the rated current: the level is not amperes of
        // this motor within its rating, so it is an unknown scale and the load is held.
        assert_eq!(fit["load_source"], "held_unloaded", "{subset:?}: {fit}");
        assert!(
            fit["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w.as_str().unwrap().contains("unknown current scale")),
            "{fit}"
        );
        let scale = fit["current_scale"].as_f64().unwrap();
        assert!(
            scale.is_finite() && scale > 1.0 && scale < 3.0,
            "scale {scale}"
        );
        for l in logs {
            assert_eq!(l["load_torque_nm"].as_f64(), Some(0.0));
            // Gains within the fit's bounds (b and c within 1.6 of a), unbalance below 8 %.
            let g: Vec<f64> = l["gains"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            for gk in &g[1..] {
                let r = gk / g[0];
                assert!(r > 1.0 / 1.6 && r < 1.6, "{subset:?}: gains {g:?}");
            }
            let u = l["unbalance"][0].as_f64().unwrap();
            assert!((0.0..0.08).contains(&u), "{subset:?}: unbalance {u}");
            // The twin reproduces each log's phasors to 3 % of the current.
            assert!(l["phasor_residual_rel"].as_f64().unwrap() < 0.03, "{l}");
        }
        let text = std::fs::read_to_string(d.join("p.toml")).unwrap();
        assert!(
            text.contains("[interference]"),
            "the profile records the interference"
        );
    }
}

#[test]
fn each_real_log_left_out_of_calibration_reads_healthy_in_every_window() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    for (left_out, name) in LOGS.iter().enumerate() {
        let subset: Vec<usize> = (0..3).filter(|&i| i != left_out).collect();
        let fit = calibrate(d, &subset, "p.toml");
        // The calibration's own leave-one-out: neither of its logs is flagged.
        for h in fit["held_out"].as_array().unwrap() {
            assert_eq!(h["flagged"], false, "{fit}");
        }
        ok(d, &["train", "--motor", "p.toml", "-o", "m.json", "-q"]);
        let file = format!("{name}.mcap");
        let v = json(d, &["diagnose", "--model", "m.json", &file, "--json"]);
        let v = if v.is_array() { v[0].clone() } else { v };
        assert_eq!(v["verdict"], "healthy", "{name} left out: {v}");
        assert_eq!(v["fault_windows"], 0, "{name} left out: {v}");
        assert!(v["decided"].as_u64().unwrap() >= 10, "{v}");
    }
}

/// The positive-sequence fundamental (peak) of the first second of three phases sampled at
/// 1 kHz, by a DFT at the supply frequency searched over 59.9-60.1 Hz (60 periods: the
/// offsets and the harmonics fall out): an estimate of the log's own, independent of
/// motordiag's feature code.
fn fundamental_peak(phases: [&[f64]; 3]) -> f64 {
    let fs = 1000.0;
    let n = 1000;
    let tau = std::f64::consts::TAU;
    let phasor = |x: &[f64], f: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in x[..n].iter().enumerate() {
            let w = tau * f * i as f64 / fs;
            re += v * w.cos();
            im -= v * w.sin();
        }
        (2.0 * re / n as f64, 2.0 * im / n as f64)
    };
    let positive = |f: f64| {
        // I+ = (Pa + a Pb + a² Pc)/3, a = e^{j2π/3} (phase b lags a by 120°).
        let (mut re, mut im) = (0.0, 0.0);
        for (k, x) in phases.iter().enumerate() {
            let (pr, pi) = phasor(x, f);
            let a = tau / 3.0 * k as f64;
            re += pr * a.cos() - pi * a.sin();
            im += pr * a.sin() + pi * a.cos();
        }
        (re / 3.0).hypot(im / 3.0)
    };
    (0..=200)
        .map(|k| positive(59.9 + 0.001 * k as f64))
        .fold(0.0, f64::max)
}

/// Columns `cols` (indices) of the CSV at `path` (`header`: skip the first line).
fn csv_columns(path: &Path, header: bool, cols: [usize; 3]) -> [Vec<f64>; 3] {
    let text = std::fs::read_to_string(path).expect("the CSV");
    let mut out: [Vec<f64>; 3] = Default::default();
    for line in text.lines().skip(usize::from(header)) {
        let v: Vec<&str> = line.split(',').collect();
        for (o, &c) in out.iter_mut().zip(&cols) {
            o.push(v[c].trim().parse().expect("a number"));
        }
    }
    out
}

fn real_fundamental(name: &str) -> f64 {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real");
    let [a, b, c] = csv_columns(&data.join(format!("{name}.csv")), false, [0, 1, 2]);
    fundamental_peak([&a, &b, &c])
}

/// The number before the first comma of a fact "log, twin" (`0.1234, 0.5678 (...)`), and
/// the one after it.
fn log_and_twin(fact: &str) -> (f64, f64) {
    let (log, rest) = fact.split_once(", ").expect("log, twin");
    let twin = rest.split_whitespace().next().expect("the twin's");
    (
        log.parse().expect("a number"),
        twin.parse().expect("a number"),
    )
}

/// The cells of the row of the features table whose first cell ends with `(name)`.
fn feature_row(doc: &roxmltree::Document<'_>, name: &str) -> Vec<String> {
    let tr = doc
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .find(|tr| {
            tr.children()
                .find(|c| c.has_tag_name("td"))
                .is_some_and(|td| text_of(td).ends_with(&format!("({name})")))
        })
        .unwrap_or_else(|| panic!("no row {name} in the features table"));
    tr.children()
        .filter(|c| c.has_tag_name("td"))
        .map(text_of)
        .collect()
}

use crate::report::{fact, parse, text_of};

/// Issue 23 item 1: `report --motor PROFILE` draws the calibrated motor's twin at the log's
/// current level (the default paper motor does not), names the profile in its sources, and
/// sets each feature beside the profile's healthy baseline.
#[test]
fn report_with_the_profile_draws_the_real_motors_own_twin_beside_its_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    calibrate(d, &[0], "p.toml");
    let own = real_fundamental(LOGS[0]);
    ok(
        d,
        &[
            "report",
            "healthy_001.mcap",
            "-o",
            "own.html",
            "--motor",
            "p.toml",
        ],
    );
    ok(d, &["report", "healthy_001.mcap", "-o", "paper.html"]);
    let own_html = std::fs::read_to_string(d.join("own.html")).unwrap();
    let paper_html = std::fs::read_to_string(d.join("paper.html")).unwrap();
    let (own_doc, paper_doc) = (parse(&own_html), parse(&paper_html));
    let label = "fundamental I+ (peak): log, twin";
    let (log, twin) = log_and_twin(&fact(&own_doc, label));
    // The page's log value is the log's fundamental (to 1 %), the twin's within 5 % of it.
    assert!((log / own - 1.0).abs() < 0.01, "log {log}, DFT {own}");
    assert!((twin / own - 1.0).abs() < 0.05, "twin {twin}, log {own}");
    let (_, paper_twin) = log_and_twin(&fact(&paper_doc, label));
    assert!(
        (paper_twin / own - 1.0).abs() > 0.3,
        "the paper's motor draws {paper_twin} beside the log's {own}"
    );
    // The sources name the profile, and the paper motor's say why it was drawn.
    assert!(
        fact(&own_doc, "motor profile").starts_with("p.toml (given with --motor)"),
        "{}",
        fact(&own_doc, "motor profile")
    );
    assert!(fact(&paper_doc, "motor").contains("give --motor PROFILE"));
    // The baseline column holds the profile's own numbers.
    let profile: toml::Value = toml::from_str(&std::fs::read_to_string(d.join("p.toml")).unwrap())
        .expect("the profile is TOML");
    let stats = profile["baseline"]["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"].as_str() == Some("twice_f_rel"))
        .expect("twice_f_rel in the baseline")
        .clone();
    let (mean, std) = (
        stats["mean"].as_float().unwrap(),
        stats["std"].as_float().unwrap(),
    );
    let row = feature_row(&own_doc, "twice_f_rel");
    assert_eq!(
        row[3],
        format!("{:.3} % ± {:.3} %", 100.0 * mean, 100.0 * std),
        "{row:?}"
    );
    // The log it was calibrated on sits within a few spreads of its own mean.
    let z: f64 = row[5].parse().expect("spreads");
    assert!(z.abs() < 3.0, "{row:?}");
    assert!(
        fact(&own_doc, "this motor healthy: relative 2f ripple").starts_with(&row[3]),
        "{own_html}"
    );
    // Without a profile: no baseline columns, and the page says how to get them.
    assert_eq!(feature_row(&paper_doc, "twice_f_rel").len(), 3);
    assert!(paper_html.contains("no healthy baseline of this motor"));
}

/// Issue 23 item 2: `simulate --motor PROFILE` runs the motor at its calibrated operating
/// point (its level, its rate, its supply), which its own model reads healthy; and a report
/// with that model, without --motor, draws the motor the model records.
#[test]
fn simulate_with_the_profile_makes_a_log_its_own_model_reads_healthy() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    calibrate(d, &[0], "p.toml");
    ok(d, &["train", "--motor", "p.toml", "-o", "m.json", "-q"]);
    ok(
        d,
        &[
            "simulate",
            "--motor",
            "p.toml",
            "--duration-s",
            "5",
            "-o",
            "sim.mcap",
            "--csv",
            "sim.csv",
        ],
    );
    let v = json(d, &["diagnose", "--model", "m.json", "sim.mcap", "--json"]);
    let v = if v.is_array() { v[0].clone() } else { v };
    assert_eq!(v["verdict"], "healthy", "{v}");
    assert!(v["decided"].as_u64().unwrap() >= 10, "{v}");
    // The interference is replayed in its recorded relation to the fundamental even where
    // the run is as long as the recording: the 2f ripple of the Park modulus stays the
    // recording's (a start off the recorded phase gave 10 % against 3.5 %).
    let median_ripple = |v: &serde_json::Value| {
        let mut r: Vec<f64> = v["per_window"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|w| w["ripple_2f_rel"].as_f64())
            .collect();
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    let recorded = json(
        d,
        &[
            "diagnose",
            "--model",
            "m.json",
            "healthy_001.mcap",
            "--json",
        ],
    );
    let recorded = if recorded.is_array() {
        recorded[0].clone()
    } else {
        recorded
    };
    let (sim_ripple, real_ripple) = (median_ripple(&v), median_ripple(&recorded));
    assert!(
        sim_ripple < 1.5 * real_ripple && sim_ripple > real_ripple / 1.5,
        "2f ripple: simulated {sim_ripple}, recorded {real_ripple}"
    );
    // The profile's rate and supply, its logs' level.
    let info = json(d, &["inspect", "sim.mcap", "--json"]);
    assert_eq!(info["currents"]["sample_rate_hz"], 1000.0, "{info}");
    let [a, b, c] = csv_columns(&d.join("sim.csv"), true, [1, 2, 3]);
    let sim = fundamental_peak([&a, &b, &c]);
    let real = real_fundamental(LOGS[0]);
    assert!(
        (sim / real - 1.0).abs() < 0.05,
        "simulated {sim}, recorded {real}"
    );
    // A run too short to measure the twin's phase on is the twin alone, and says so; a run
    // the twin refuses is the flag's error, as without a profile.
    let short = crate::common::motordiag(
        d,
        &[
            "simulate",
            "--motor",
            "p.toml",
            "--duration-s",
            "0.003",
            "-o",
            "short.mcap",
        ],
    );
    assert!(short.status.success(), "{short:?}");
    let stderr = String::from_utf8_lossy(&short.stderr);
    assert!(
        stderr.starts_with("warning: p.toml: a run of 0.003 s is too short to align"),
        "{stderr}"
    );
    let zero = crate::common::motordiag(
        d,
        &[
            "simulate",
            "--motor",
            "p.toml",
            "--duration-s",
            "0",
            "-o",
            "zero.mcap",
        ],
    );
    assert_eq!(zero.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&zero.stderr);
    assert!(
        stderr.starts_with("error: simulating zero.mcap: ") && stderr.lines().count() == 1,
        "{stderr}"
    );
    assert!(!d.join("zero.mcap").exists());
    // Explicit flags win over the profile's.
    ok(
        d,
        &[
            "simulate",
            "--motor",
            "p.toml",
            "--supply-hz",
            "50",
            "--sample-rate-hz",
            "2000",
            "--no-interference",
            "--csv",
            "at50.csv",
        ],
    );
    let text = std::fs::read_to_string(d.join("at50.csv")).unwrap();
    assert_eq!(text.lines().count(), 2001, "1 s at 2 kHz and a header");
    let [ia, _, _] = csv_columns(&d.join("at50.csv"), true, [1, 2, 3]);
    let mean = ia.iter().sum::<f64>() / ia.len() as f64;
    let rising = ia
        .windows(2)
        .filter(|w| w[0] < mean && w[1] >= mean)
        .count();
    assert!((49..=51).contains(&rising), "{rising} periods in 1 s");
    // The model records its motor: its report draws it without --motor.
    ok(
        d,
        &[
            "report",
            "healthy_001.mcap",
            "-o",
            "r.html",
            "--model",
            "m.json",
        ],
    );
    let html = std::fs::read_to_string(d.join("r.html")).unwrap();
    let doc = parse(&html);
    assert!(
        fact(&doc, "motor profile").starts_with("p.toml (recorded in the model m.json"),
        "{}",
        fact(&doc, "motor profile")
    );
    assert_eq!(feature_row(&doc, "neg_seq_ratio").len(), 6);
}
