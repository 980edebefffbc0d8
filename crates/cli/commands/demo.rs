//! `motordiag demo`: the whole paper in one command on built-in defaults.

use std::path::PathBuf;

use anyhow::Result;
use motordiag_classify::ClassifierKind;
use motordiag_diagnose::DEFAULT_SUPPLY_RANGE_HZ;
use motordiag_experiment::{
    diagnose_file, evaluate, generate, render_evaluation, render_verdicts, train, write_run,
    Condition, DatasetConfig, EvaluateConfig, LoadSpec, MotorSpec, Noise, Split, TrainConfig,
};
use motordiag_features::FeatureSet;

use crate::pipeline::{load_model, Bar};

/// Arguments of `demo`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Runs, on the paper's 500 W twin at 0.5 % sensor noise (of the healthy peak current):
  1. dataset   healthy and mu = 0.5 %, 5 %, 10 % at r_f = 0.2, 1, 5 ohm, 20/30/40/50 Hz
  2. evaluate  SVM, cosine kNN, LDA, tree on the paper's AMI features and on the physics
               features; grouped CV over logs and leave-one-supply-frequency-out
  3. train     an SVM on the physics features
  4. diagnose  two new logs (other seeds, 45 Hz: a frequency not in the training grid):
               healthy, and mu = 5 % through 0.5 ohm
Everything goes to --dir (default: a fresh folder under the system's temp folder).")]
pub struct Args {
    /// Working folder for the logs and the model.
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Noise seeds per condition in the dataset.
    #[arg(long, default_value_t = 2)]
    pub seeds: u64,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `demo`.
pub fn run(args: Args) -> Result<()> {
    let dir = match &args.dir {
        Some(d) => d.clone(),
        None => std::env::temp_dir().join(format!("motordiag-demo-{}", std::process::id())),
    };
    let data = dir.join("dataset");
    crate::out::outln!("motordiag demo: working in {}\n", dir.display())?;

    crate::out::outln!("1. Dataset from the twin (0.5 % noise, balanced supply) ...")?;
    // The paper's grid (the dataset command's defaults).
    let ds = DatasetConfig {
        output: data.clone(),
        seeds: args.seeds,
        ..DatasetConfig::default()
    };
    let (manifest, summary) = generate(&ds, &Bar::new(args.quiet))?;
    crate::out::outln!(
        "   {} logs of {} s at {} Hz in {}\n",
        summary.written + summary.kept,
        ds.duration_s,
        ds.sample_rate_hz,
        data.display()
    )?;

    crate::out::outln!("2. Evaluation (Table 1 of this run) ...")?;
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
    let text = render_evaluation(&evaluate(&ev, &Bar::new(args.quiet))?);
    // The tables and the detectability maps; the confusion matrices stay in `evaluate`.
    for block in text.split("\n\n") {
        if !block.starts_with("Confusion") {
            crate::out::outln!("{block}\n")?;
        }
    }

    crate::out::outln!("3. Training an SVM on the physics features ...")?;
    let model_path = dir.join("model.json");
    let tr = TrainConfig {
        manifest,
        features: FeatureSet::Physics,
        classifier: ClassifierKind::Svm,
        window_s: 1.0,
        supply_range_hz: DEFAULT_SUPPLY_RANGE_HZ,
        seed: 0,
    };
    let file = train(&tr, &Bar::new(args.quiet))?;
    crate::files::write_atomic(&model_path, file.to_json()?.as_bytes())?;
    crate::out::outln!("   model {}\n", model_path.display())?;

    crate::out::outln!("4. Diagnosis of two new logs at 45 Hz (not in the training grid) ...")?;
    let motor = MotorSpec::resolve("paper-500w")?;
    let mut files = Vec::new();
    for (name, mu, rf) in [("healthy", 0.0, 0.2), ("faulty-mu5-rf0.5", 0.05, 0.5)] {
        let c = Condition {
            motor: motor.clone(),
            supply_hz: 45.0,
            load: LoadSpec::DefaultFan,
            fault_fraction: mu,
            fault_resistance_ohm: rf,
            fault_phase: None,
            fault_onset_s: None,
            noise: Noise::PercentOfPeak(0.5),
            unbalance_pct: 0.0,
            unbalance_angle_deg: 0.0,
            adc_lsb_a: 0.0,
            duration_s: 3.0,
            sample_rate_hz: 10_000.0,
            seed: 987_654,
        };
        let path = dir.join(format!("{name}.mcap"));
        write_run(&c, &path, motordiag_log::Layout::Cdr)?;
        files.push(path);
    }
    let model = load_model(Some(&model_path))?;
    let verdicts: Vec<_> = files
        .iter()
        .map(|f| diagnose_file(&model, f))
        .collect::<Result<_, _>>()?;
    crate::out::out!("{}", render_verdicts(&verdicts))?;
    Ok(())
}
