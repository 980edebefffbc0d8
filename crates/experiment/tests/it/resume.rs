//! Resuming a dataset: a log under its planned name is kept only when it is whole and of the
//! requested condition; a folder a failed run created is not left behind.

use motordiag_experiment::{check_kept_log, generate, plan, DatasetConfig, NoProgress, Summary};

fn small(out: &std::path::Path) -> DatasetConfig {
    DatasetConfig {
        output: out.to_path_buf(),
        supply_hz: vec![40.0],
        fault_fractions: vec![0.0, 0.05],
        fault_resistances_ohm: vec![1.0],
        seeds: 2,
        duration_s: 0.3,
        ..DatasetConfig::default()
    }
}

fn logs(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    v.sort();
    v
}

#[test]
fn dataset_resume_redoes_truncated_and_garbage_logs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small(&dir.path().join("d"));
    let (_, first) = generate(&cfg, &NoProgress).unwrap();
    assert_eq!(
        first,
        Summary {
            written: 4,
            kept: 0,
            redone: 0
        }
    );
    let files = logs(&cfg.output);
    let whole = std::fs::read(&files[0]).unwrap();
    std::fs::write(&files[0], &whole[..1000]).unwrap();
    std::fs::write(&files[1], vec![0x5a; whole.len()]).unwrap();
    let (_, second) = generate(&cfg, &NoProgress).unwrap();
    assert_eq!(
        second,
        Summary {
            written: 2,
            kept: 2,
            redone: 2
        }
    );
    // The redone log is the same run again, byte for byte.
    assert_eq!(std::fs::read(&files[0]).unwrap(), whole);
    for (r, f) in plan(&cfg).unwrap().iter().zip(&files) {
        assert_eq!(cfg.output.join(&r.file), *f);
        check_kept_log(&r.condition, f).unwrap();
    }
}

#[test]
fn dataset_resume_redoes_logs_of_another_duration_rate_or_motor() {
    let dir = tempfile::tempdir().unwrap();
    let base = small(&dir.path().join("d"));
    generate(&base, &NoProgress).unwrap();
    for changed in [
        DatasetConfig {
            duration_s: 0.4,
            ..base.clone()
        },
        DatasetConfig {
            motor: "abb-2k2".into(),
            ..base.clone()
        },
    ] {
        let (_, s) = generate(&changed, &NoProgress).unwrap();
        assert_eq!(
            s,
            Summary {
                written: 4,
                kept: 0,
                redone: 4
            },
            "{changed:?}"
        );
        // Every log now holds what the manifest says it holds.
        for r in plan(&changed).unwrap() {
            check_kept_log(&r.condition, &changed.output.join(&r.file)).unwrap();
        }
        let err = check_kept_log(
            &plan(&base).unwrap()[0].condition,
            &changed.output.join(&plan(&base).unwrap()[0].file),
        )
        .unwrap_err();
        assert!(
            crate::chain(&err).contains("not the requested one")
                || crate::chain(&err).contains("samples"),
            "{err}"
        );
    }
    // Another rate names its logs after the rate (_fs8000): they are written beside the
    // 10 kHz ones, and a 10 kHz log never passes for one at 8 kHz.
    let rate = DatasetConfig {
        sample_rate_hz: vec![8000.0],
        ..base.clone()
    };
    let (_, s) = generate(&rate, &NoProgress).unwrap();
    assert_eq!(
        s,
        Summary {
            written: 4,
            kept: 0,
            redone: 0
        }
    );
    for (r, b) in plan(&rate).unwrap().iter().zip(plan(&base).unwrap()) {
        assert_eq!(r.file, b.file.replace(".mcap", "_fs8000.mcap"));
        check_kept_log(&r.condition, &rate.output.join(&r.file)).unwrap();
        let err = check_kept_log(&r.condition, &rate.output.join(&b.file)).unwrap_err();
        assert!(
            crate::chain(&err).contains("not the requested one"),
            "{err}"
        );
    }
}

#[test]
fn failed_dataset_removes_the_empty_folder_it_created() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new").join("d");
    // The noise level is refused only when the first run is simulated, after the folder
    // was made.
    let cfg = DatasetConfig {
        noise_pct: vec![1e300],
        ..small(&out)
    };
    assert!(generate(&cfg, &NoProgress).is_err());
    assert!(!dir.path().join("new").exists());
    // A folder that was already there stays.
    std::fs::create_dir(dir.path().join("mine")).unwrap();
    let cfg = DatasetConfig {
        noise_pct: vec![1e300],
        ..small(&dir.path().join("mine"))
    };
    assert!(generate(&cfg, &NoProgress).is_err());
    assert!(dir.path().join("mine").is_dir());
}

#[test]
fn dataset_refuses_a_seed_offset_that_would_wrap_and_an_empty_load() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = DatasetConfig {
        seed_offset: u64::MAX,
        ..small(&dir.path().join("d"))
    };
    let err = plan(&cfg).unwrap_err().to_string();
    assert!(err.contains("--seed-offset 18446744073709551615"), "{err}");
    // The last seed fits exactly: offset + 4 runs - 1 = u64::MAX.
    let cfg = DatasetConfig {
        seed_offset: u64::MAX - 3,
        ..small(&dir.path().join("d"))
    };
    let last = plan(&cfg).unwrap().last().unwrap().condition.seed;
    assert_eq!(last, u64::MAX);
    let cfg = DatasetConfig {
        loads: vec![String::new()],
        ..small(&dir.path().join("d"))
    };
    let err = plan(&cfg).unwrap_err().to_string();
    assert!(err.contains("--loads \"\""), "{err}");
    assert!(!dir.path().join("d").exists());
}

#[test]
fn a_dataset_over_several_sample_rates_plans_each_rate_as_a_grid_axis() {
    let dir = tempfile::tempdir().unwrap();
    let one = small(&dir.path().join("d"));
    let both = DatasetConfig {
        sample_rate_hz: vec![10_000.0, 1000.0],
        ..one.clone()
    };
    let (a, b) = (plan(&one).unwrap(), plan(&both).unwrap());
    assert_eq!(b.len(), 2 * a.len());
    // The first rate's runs are those of the one-rate grid: same conditions, seeds and names.
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.condition, y.condition);
        assert_eq!(x.file, y.file);
    }
    // The second rate's runs have their own seeds, their rate in the name and the manifest.
    let seeds: std::collections::BTreeSet<u64> = b.iter().map(|r| r.condition.seed).collect();
    assert_eq!(seeds.len(), b.len());
    for (x, y) in a.iter().zip(&b[a.len()..]) {
        assert_eq!(y.condition.sample_rate_hz, 1000.0);
        assert_eq!(y.columns["sample_rate_hz"], "1000");
        assert_eq!(x.columns["sample_rate_hz"], "10000");
        assert!(y.file.ends_with("_fs1000.mcap"), "{}", y.file);
        let stem = |f: &str| f.rsplit_once("_s").unwrap().0.to_string();
        assert_eq!(stem(&x.file), stem(&y.file));
    }
    let (manifest, summary) = generate(&both, &NoProgress).unwrap();
    assert_eq!(summary.written, b.len());
    let text = std::fs::read_to_string(manifest).unwrap();
    assert!(
        text.lines().next().unwrap().contains(",sample_rate_hz,"),
        "{text}"
    );
    for r in &b {
        check_kept_log(&r.condition, &both.output.join(&r.file)).unwrap();
    }
    for bad in [vec![], vec![10.0]] {
        let err = plan(&DatasetConfig {
            sample_rate_hz: bad,
            ..one.clone()
        })
        .unwrap_err();
        assert!(err.to_string().contains("--sample-rate-hz"), "{err}");
    }
}
