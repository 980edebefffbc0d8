//! The whole paper in one go on built-in defaults: dataset, Table 1, training, diagnosis
//! (what `motordiag demo` runs). The demo tells what it does as [`DemoStep`]s, data that
//! its caller prints.

use std::path::Path;

use motordiag_classify::ClassifierKind;
use motordiag_diagnose::{diagnose_file, DiagnosisModel, FileVerdict, DEFAULT_SUPPLY_RANGE_HZ};
use motordiag_features::FeatureSet;

use crate::{
    evaluate, generate, train, write_run, Condition, DatasetConfig, EvaluateConfig, Evaluation,
    MotorSpec, Noise, Progress, Result, Split, Summary, TrainConfig,
};

/// The four stages of the demo, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DemoStage {
    /// 1. The dataset from the twin: the paper's grid at 0.5 % noise, balanced supply.
    Dataset,
    /// 2. Table 1 of this run: SVM, kNN, LDA and a tree on the AMI and physics features,
    ///    grouped cross-validation and leave-one-supply-frequency-out.
    Evaluation,
    /// 3. An SVM trained on the physics features.
    Training,
    /// 4. Two new logs at 45 Hz (not in the training grid) diagnosed: healthy, and
    ///    μ = 5 % through 0.5 Ω.
    Diagnosis,
}

/// What the demo has done, told as it goes ([`run_demo`]).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum DemoStep<'a> {
    /// The demo starts, working in this folder.
    Start {
        /// The folder of its logs and model.
        dir: &'a Path,
    },
    /// A stage begins.
    Begin(DemoStage),
    /// The dataset is in place.
    Dataset {
        /// The run's grid (its folder, duration and sample rates).
        config: &'a DatasetConfig,
        /// The logs written and kept.
        summary: &'a Summary,
    },
    /// The evaluation is done.
    Evaluation(&'a Evaluation),
    /// The model is written.
    Model {
        /// Its file.
        path: &'a Path,
    },
    /// The two new logs are diagnosed.
    Verdicts(&'a [FileVerdict]),
}

/// Runs the demo in `dir` with `seeds` noise seeds per condition, telling `tell` each step
/// as it happens; `progress` reports the dataset, evaluation and training loops.
///
/// # Errors
/// A step that fails, or `tell`'s own error (as [`ExperimentError::Io`](crate::ExperimentError::Io)).
pub fn run_demo(
    dir: &Path,
    seeds: u64,
    progress: &dyn Progress,
    tell: &mut dyn FnMut(DemoStep<'_>) -> std::io::Result<()>,
) -> Result<()> {
    tell(DemoStep::Start { dir })?;

    tell(DemoStep::Begin(DemoStage::Dataset))?;
    // The paper's grid (the dataset command's defaults).
    let ds = DatasetConfig {
        output: dir.join("dataset"),
        seeds,
        ..DatasetConfig::default()
    };
    let (manifest, summary) = generate(&ds, progress)?;
    tell(DemoStep::Dataset {
        config: &ds,
        summary: &summary,
    })?;

    tell(DemoStep::Begin(DemoStage::Evaluation))?;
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
    tell(DemoStep::Evaluation(&evaluate(&ev, progress)?))?;

    tell(DemoStep::Begin(DemoStage::Training))?;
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
    tell(DemoStep::Model { path: &model_path })?;

    tell(DemoStep::Begin(DemoStage::Diagnosis))?;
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
    tell(DemoStep::Verdicts(&verdicts))?;
    Ok(())
}
