//! The diagnosis probability means what it says: on held-out twin windows the predicted
//! probability of the verdict class and the observed share of correct verdicts agree, and
//! clear cases read above 0.9.

use crate::common::{json, ok};

#[test]
fn held_out_probabilities_are_calibrated_and_clear_cases_read_high() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Healthy and three severities over fault resistances where some are clear and some are
    // buried in the noise (μ = 0.5 % through 5 Ω), so every probability range is visited.
    let grid = [
        "--supply-hz",
        "30,45",
        "--fault-fractions",
        "0,0.005,0.05",
        "--fault-resistances-ohm",
        "0.2,2,5",
        "--noise-pct",
        "0.5",
        "--duration-s",
        "4",
        "-q",
    ];
    let mut train = vec!["dataset", "-o", "train", "--seeds", "4"];
    train.extend(grid);
    ok(d, &train);
    let mut test = vec![
        "dataset",
        "-o",
        "test",
        "--seeds",
        "3",
        "--seed-offset",
        "100",
    ];
    test.extend(grid);
    ok(d, &test);
    ok(
        d,
        &[
            "train",
            "train/manifest.csv",
            "--features",
            "physics",
            "-o",
            "m.json",
            "-q",
        ],
    );
    let manifest = std::fs::read_to_string(d.join("test/manifest.csv")).unwrap();
    let mut files = Vec::new();
    let mut labels = Vec::new();
    for line in manifest.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        files.push(format!("test/{}", cols[0]));
        labels.push(cols[1].to_string());
    }
    let mut args = vec!["diagnose", "--model", "m.json", "--json"];
    args.extend(files.iter().map(String::as_str));
    let v = json(d, &args);
    // (probability of the verdict class, whether the class is right, clear case)
    let mut points = Vec::new();
    for (file, label) in v.as_array().unwrap().iter().zip(&labels) {
        let clear = label == "mu5" && file["path"].as_str().unwrap().contains("rf0.2_");
        for w in file["per_window"].as_array().unwrap() {
            let Some(class) = w["class"].as_str() else {
                continue;
            };
            let p = w["probability"].as_f64().unwrap();
            points.push((p, class == label, clear));
        }
    }
    assert!(points.len() >= 200, "{} windows", points.len());
    // Reliability: per bin of width 0.1 with at least 20 windows, the mean probability and
    // the share of correct verdicts agree within 0.1.
    let mut populated = 0;
    for bin in 0..10 {
        let (lo, hi) = (bin as f64 / 10.0, (bin + 1) as f64 / 10.0);
        let inside: Vec<&(f64, bool, bool)> = points
            .iter()
            .filter(|(p, _, _)| *p >= lo && (*p < hi || (bin == 9 && *p <= 1.0)))
            .collect();
        if inside.len() < 20 {
            continue;
        }
        populated += 1;
        let n = inside.len() as f64;
        let predicted = inside.iter().map(|(p, _, _)| p).sum::<f64>() / n;
        let observed = inside.iter().filter(|(_, right, _)| *right).count() as f64 / n;
        assert!(
            (predicted - observed).abs() <= 0.1,
            "bin {lo:.1}-{hi:.1}: predicted {predicted:.3}, observed {observed:.3} over {n} windows"
        );
    }
    assert!(
        populated >= 2,
        "the test visits more than one probability range"
    );
    // Clear cases (μ = 5 % through 0.2 Ω) read above 0.9.
    let clear: Vec<f64> = points
        .iter()
        .filter(|(_, _, c)| *c)
        .map(|(p, _, _)| *p)
        .collect();
    assert!(!clear.is_empty());
    assert!(clear.iter().all(|&p| p > 0.9), "{clear:?}");
}
