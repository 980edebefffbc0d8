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
    ok(
        d,
        &[
            "motor",
            "--power-kw",
            "0.56",
            "--voltage-v",
            "230",
            "--current-a",
            "3",
            "--speed-rpm",
            "1725",
            "--supply-hz",
            "60",
            "--poles",
            "4",
            "-o",
            "motor.toml",
        ],
    );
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
