//! Each refusal of the crate is its own variant, with the values that tell it apart, its
//! library cause as the `source()`, and a message that says what to try.

use std::path::PathBuf;

use motordiag_experiment::{
    plan, Condition, DatasetConfig, ExperimentError, LoadSpec, Manifest, ManifestError, MotorSpec,
    Noise,
};

use crate::chain;

fn cond() -> Condition {
    Condition {
        noise: Noise::PercentOfPeak(0.5),
        duration_s: 0.1,
        ..Condition::new(MotorSpec::resolve("paper-500w").unwrap())
    }
}

#[test]
fn loads_name_what_is_wrong_with_them() {
    let err = |s: &str| s.parse::<LoadSpec>().expect_err(s);
    assert!(matches!(err("fan2"), ExperimentError::LoadSyntax { given } if given == "fan2"));
    let e = err("fan:x");
    assert!(
        matches!(&e, ExperimentError::LoadNumber { given, value, .. } if given == "fan:x" && value == "x"),
        "{e:?}"
    );
    // The parser's reason is the source, once.
    assert_eq!(
        chain(&e),
        "load \"fan:x\": \"x\" is not a number: invalid float literal"
    );
    assert_eq!(
        err("const:-1").to_string(),
        "load \"const:-1\": the value must be finite and >= 0"
    );
    assert!(matches!(err("spring:3"), ExperimentError::LoadKind { kind, .. } if kind == "spring"));
}

#[test]
fn motors_name_the_file_and_keep_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let e = MotorSpec::resolve(dir.path().to_str().unwrap()).unwrap_err();
    assert!(matches!(e, ExperimentError::NotMotorFile { .. }), "{e:?}");
    let missing = dir.path().join("none.toml");
    let e = MotorSpec::resolve(missing.to_str().unwrap()).unwrap_err();
    let ExperimentError::ReadMotor { path, source } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(path, missing.to_str().unwrap());
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    assert!(chain(&e).starts_with(
        "reading motor parameters (give a preset: paper-500w, abb-2k2 or a .toml/.json file) from "
    ));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "rated_frequency_hz = \"fifty\"\n").unwrap();
    let e = MotorSpec::resolve(bad.to_str().unwrap()).unwrap_err();
    assert!(matches!(e, ExperimentError::ParseMotor { .. }), "{e:?}");
    assert!(std::error::Error::source(&e).is_some());
}

#[test]
fn noise_levels_out_of_range_are_refused_by_kind() {
    let mut c = cond();
    c.noise = Noise::PercentOfPeak(150.0);
    assert!(matches!(c.noise_std_a(), Err(ExperimentError::NoisePct { pct }) if pct == 150.0));
    c.noise = Noise::Amperes(f64::NAN);
    let e = c.noise_std_a().unwrap_err();
    assert_eq!(
        e.to_string(),
        "noise NaN A: give a finite, non-negative standard deviation (--noise-std-a)"
    );
    c.noise = Noise::Amperes(0.01);
    c.voltage_noise_pct = Some(-1.0);
    assert!(matches!(
        c.voltage_noise_std_v(),
        Err(ExperimentError::VoltageNoisePct { .. })
    ));
    c.voltage_noise_pct = Some(0.5);
    let e = c.check_layout(motordiag_log::Layout::Json).unwrap_err();
    assert!(matches!(
        e,
        ExperimentError::VoltagesNeedCdr {
            layout: motordiag_log::Layout::Json
        }
    ));
    assert!(c.check_layout(motordiag_log::Layout::Cdr).is_ok());
}

#[test]
fn a_grid_says_which_axis_is_wrong() {
    let base = DatasetConfig {
        output: PathBuf::from("unused"),
        ..DatasetConfig::default()
    };
    let e = |cfg: DatasetConfig| plan(&cfg).unwrap_err();
    assert!(matches!(
        e(DatasetConfig {
            seeds: 0,
            ..base.clone()
        }),
        ExperimentError::Seeds { seeds: 0 }
    ));
    assert_eq!(
        e(DatasetConfig {
            supply_hz: vec![50.0, 2000.0],
            ..base.clone()
        })
        .to_string(),
        "--supply-hz 2000: supply frequencies must be above 0 and at most 1000 Hz"
    );
    assert!(matches!(
        e(DatasetConfig {
            fault_fractions: vec![],
            ..base.clone()
        }),
        ExperimentError::EmptyGrid
    ));
    assert!(matches!(
        e(DatasetConfig {
            sample_rate_hz: vec![],
            ..base.clone()
        }),
        ExperimentError::NoSampleRate
    ));
    assert!(matches!(
        e(DatasetConfig {
            loads: vec![],
            ..base.clone()
        }),
        ExperimentError::NoLoads
    ));
    assert!(matches!(
        e(DatasetConfig {
            loads: vec!["fan".into(), " ".into()],
            ..base.clone()
        }),
        ExperimentError::EmptyLoad { given } if given == " "
    ));
    assert!(matches!(
        e(DatasetConfig {
            loads: vec!["const:x".into()],
            ..base
        }),
        ExperimentError::LoadNumber { .. }
    ));
}

#[test]
fn manifests_say_where_they_fail() {
    let e = |text: &str| Manifest::parse(text, PathBuf::new()).unwrap_err();
    assert!(matches!(
        e("file,label\na,b\n"),
        ManifestError::MissingColumn { column: "path" }
    ));
    assert!(matches!(
        e("path,lbl\na,b\n"),
        ManifestError::MissingColumn { column: "label" }
    ));
    assert_eq!(
        e("path,label\na.mcap,healthy\n,mu5\n").to_string(),
        "row 3: empty path or label"
    );
    let bad = e("path,label\na.mcap,healthy\nb.mcap,mu5,extra\n");
    assert!(matches!(bad, ManifestError::Row { row: 3, .. }), "{bad:?}");
    assert!(std::error::Error::source(&bad).is_some());
    assert!(matches!(e("path,label\n"), ManifestError::NoLogs));
    // A file's errors name it, with what is wrong in it as the source.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("manifest.csv");
    std::fs::write(&path, "path,label\n").unwrap();
    let err = Manifest::read(&path).unwrap_err();
    assert_eq!(
        chain(&err),
        format!(
            "parsing the manifest {}: the manifest lists no logs",
            path.display()
        )
    );
}

#[test]
fn a_kept_log_of_another_condition_says_what_differs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let c = cond();
    motordiag_experiment::write_run(&c, &path, motordiag_log::Layout::Block).unwrap();
    assert!(motordiag_experiment::check_kept_log(&c, &path).is_ok());
    let other = Condition { seed: 1, ..c };
    let e = motordiag_experiment::check_kept_log(&other, &path).unwrap_err();
    assert!(
        matches!(
            e,
            ExperimentError::KeptRecord {
                record: "condition"
            }
        ),
        "{e:?}"
    );
}
