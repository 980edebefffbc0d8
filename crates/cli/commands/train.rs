//! `motordiag train`: features of every log of a manifest, one classifier, a model file.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_experiment::TrainConfig;

use crate::pipeline::{self, Bar, ClassifierArg, FeatureArg};

/// Arguments of `train`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag train data/manifest.csv -o model.json
  motordiag train data/manifest.csv -o model.json --features physics --classifier knn

  motordiag train --motor my-motor.toml -o model.json

The manifest needs columns path,label and optionally group (windows of one group never
straddle the inner cross-validation folds of the SVM's (C, gamma) search).
With --motor (a profile from `motordiag calibrate`) no manifest is needed: the model is
trained on that motor's own twin (each healthy log's supply, load, unbalance and sensors,
the drift between recordings, and the motor's recorded interference added in its phase to
the fundamental) with faults of 5-40 % of the turns on every phase, those that rise above
the healthy drift (classes healthy and <phase>:mu<percent>); it sees each 1 s window (0.25 s
apart) relative to the motor's healthy baseline and carries the motor's own residual gate,
fault threshold and log rule; --features and --classifier do not apply (physics features,
SVM), and --window-s must stay 1 (the baseline's windows)."
)]
pub struct Args {
    /// The dataset's manifest.csv (path,label[,group,...]).
    #[arg(required_unless_present = "motor", conflicts_with = "motor")]
    pub manifest: Option<PathBuf>,
    /// Train for this motor: a profile from `motordiag calibrate` (TOML).
    #[arg(long)]
    pub motor: Option<PathBuf>,
    /// Output model file (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Feature set (ami is the paper's).
    #[arg(long, default_value = "ami")]
    pub features: FeatureArg,
    /// Classifier.
    #[arg(long, default_value = "svm", ignore_case = true)]
    pub classifier: ClassifierArg,
    /// Window length and hop (s).
    #[arg(long, default_value_t = 1.0)]
    pub window_s: f64,
    /// Supply frequencies searched, LO:HI in Hz (covers 50/60 Hz mains and V/f drives).
    #[arg(long, default_value = "5:120", value_parser = pipeline::parse_supply_range)]
    pub supply_range_hz: (f64, f64),
    /// Seed of the inner cross-validation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Machine-readable output: the classifier, its classes and features and the file, as
    /// JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `train`.
pub fn run(args: Args) -> Result<()> {
    let inputs: Vec<&std::path::Path> = args
        .motor
        .iter()
        .chain(args.manifest.iter())
        .map(|p| p.as_path())
        .collect();
    crate::files::check_distinct(&inputs, &[args.output.as_path()])?;
    let file = match (&args.motor, args.manifest.clone()) {
        (Some(profile), _) => {
            let profile_data = pipeline::read_profile(profile)?;
            let t = motordiag_calibrate::MotorTraining {
                window_s: args.window_s,
                supply_range_hz: args.supply_range_hz,
                profile_name: Some(profile.display().to_string()),
                ..motordiag_calibrate::MotorTraining::default()
            };
            motordiag_calibrate::train_for_motor(&profile_data, &t)
                .with_context(|| format!("training for the motor {}", profile.display()))?
        }
        (None, Some(manifest)) => train_manifest(manifest, &args)?,
        (None, None) => anyhow::bail!("give a manifest or --motor"),
    };
    write_model(&file, &args.output, args.json)
}

fn train_manifest(manifest: PathBuf, args: &Args) -> Result<motordiag_diagnose::DiagnosisModel> {
    let config = TrainConfig {
        manifest,
        features: args.features.0,
        classifier: args.classifier.0,
        window_s: args.window_s,
        supply_range_hz: args.supply_range_hz,
        seed: args.seed,
    };
    Ok(motordiag_experiment::train(&config, &Bar::new(args.quiet))?)
}

fn write_model(
    file: &motordiag_diagnose::DiagnosisModel,
    output: &std::path::Path,
    json: bool,
) -> Result<()> {
    crate::files::write_atomic(output, file.to_json()?.as_bytes())?;
    let c = file.classifier();
    if json {
        let report = serde_json::json!({
            "classifier": c.kind().to_string(),
            "classes": c.class_names(),
            "n_features": c.n_features(),
            "features": file.feature_names(),
            "output": output.display().to_string(),
        });
        crate::out::outln!("{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(());
    }
    crate::out::outln!(
        "trained {} on {} classes ({}), {} features; model {}",
        c.kind(),
        c.class_names().len(),
        c.class_names().join(", "),
        c.n_features(),
        output.display()
    )?;
    Ok(())
}
