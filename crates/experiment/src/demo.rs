//! The whole paper in one go on built-in defaults: dataset, Table 1, training, diagnosis
//! (what `motordiag demo` runs).

use std::io::Write;

use motordiag_classify::ClassifierKind;
use motordiag_diagnose::{diagnose_file, DiagnosisModel, DEFAULT_SUPPLY_RANGE_HZ};
use motordiag_features::FeatureSet;

use crate::{
    evaluate, generate, render_evaluation, render_verdicts, train, write_run, Condition,
    DatasetConfig, EvaluateConfig, MotorSpec, Noise, Progress, Result, Split, TrainConfig,
};

/// Runs the demo in `dir` with `seeds` noise seeds per condition, writing its account to
/// `out`; `progress` reports the dataset, evaluation and training steps.
pub fn run_demo(
    dir: &std::path::Path,
    seeds: u64,
    progress: &dyn Progress,
    out: &mut dyn Write,
) -> Result<()> {
    let data = dir.join("dataset");
    writeln!(out, "motordiag demo: working in {}\n", dir.display())?;

    writeln!(
        out,
        "1. Dataset from the twin (0.5 % noise, balanced supply) ..."
    )?;
    // The paper's grid (the dataset command's defaults).
    let ds = DatasetConfig {
        output: data.clone(),
        seeds,
        ..DatasetConfig::default()
    };
    let (manifest, summary) = generate(&ds, progress)?;
    writeln!(
        out,
        "   {} logs of {} s at {} Hz in {}\n",
        summary.written + summary.kept,
        ds.duration_s,
        ds.sample_rate_hz
            .iter()
            .map(|&fs| motordiag_features::trim_float(fs))
            .collect::<Vec<_>>()
            .join(", "),
        data.display()
    )?;

    writeln!(out, "2. Evaluation (Table 1 of this run) ...")?;
    let ev = EvaluateConfig {
        manifest: manifest.clone(),
        test: None,
        cv: 5,
        splits: vec![Split::Cv, Split::Supply],
        classifiers: vec![
            ClassifierKind::Svm,
            ClassifierKind::Knn,
            ClassifierKind::Lda,
            ClassifierKind::Tree,
        ],
        features: vec![FeatureSet::Ami, FeatureSet::Physics],
        window_s: 1.0,
        supply_range_hz: DEFAULT_SUPPLY_RANGE_HZ,
        false_alarm: 0.01,
        seed: 0,
    };
    let text = render_evaluation(&evaluate(&ev, progress)?);
    // The tables and the detectability maps; the confusion matrices stay in `evaluate`.
    for block in text.split("\n\n") {
        if !block.starts_with("Confusion") {
            writeln!(out, "{block}\n")?;
        }
    }

    writeln!(out, "3. Training an SVM on the physics features ...")?;
    let model_path = dir.join("model.json");
    let tr = TrainConfig {
        manifest,
        features: FeatureSet::Physics,
        classifier: ClassifierKind::Svm,
        window_s: 1.0,
        supply_range_hz: DEFAULT_SUPPLY_RANGE_HZ,
        seed: 0,
    };
    let file = train(&tr, progress)?;
    motordiag_output::write_atomic(&model_path, file.to_json()?.as_bytes())?;
    writeln!(out, "   model {}\n", model_path.display())?;

    writeln!(
        out,
        "4. Diagnosis of two new logs at 45 Hz (not in the training grid) ..."
    )?;
    let motor = MotorSpec::resolve("paper-500w")?;
    let mut files = Vec::new();
    for (name, mu, rf) in [("healthy", 0.0, 0.2), ("faulty-mu5-rf0.5", 0.05, 0.5)] {
        let c = Condition {
            supply_hz: 45.0,
            fault_fraction: mu,
            fault_resistance_ohm: rf,
            noise: Noise::PercentOfPeak(0.5),
            duration_s: 3.0,
            seed: 987_654,
            ..Condition::new(motor.clone())
        };
        let path = dir.join(format!("{name}.mcap"));
        write_run(&c, &path, motordiag_log::Layout::Cdr)?;
        files.push(path);
    }
    let model = DiagnosisModel::from_path(&model_path)?;
    let verdicts: Vec<_> = files
        .iter()
        .map(|f| diagnose_file(f, &model))
        .collect::<Result<_, _>>()?;
    write!(out, "{}", render_verdicts(&verdicts))?;
    Ok(())
}
