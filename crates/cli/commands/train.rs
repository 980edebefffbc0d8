//! `motordiag train`: features of every log of a manifest, one classifier, a model file.

use std::path::PathBuf;

use anyhow::Result;
use motordiag_experiment::TrainConfig;

use crate::pipeline::{self, Bar, ClassifierArg, FeatureArg};

/// Arguments of `train`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "\
Examples:
  motordiag train data/manifest.csv -o model.json
  motordiag train data/manifest.csv -o model.json --features physics --classifier knn

The manifest needs columns path,label and optionally group (windows of one group never
straddle the inner cross-validation folds of the SVM's (C, gamma) search).")]
pub struct Args {
    /// The dataset's manifest.csv (path,label[,group,...]).
    pub manifest: PathBuf,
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
}

/// Runs `train`.
pub fn run(args: Args) -> Result<()> {
    let config = TrainConfig {
        manifest: args.manifest,
        features: args.features.0,
        classifier: args.classifier.0,
        window_s: args.window_s,
        supply_range_hz: args.supply_range_hz,
        seed: args.seed,
    };
    let file = motordiag_experiment::train(&config, &Bar::new(args.quiet))?;
    crate::files::write_atomic(&args.output, file.to_json()?.as_bytes())?;
    let c = file.classifier();
    println!(
        "trained {} on {} classes ({}), {} features; model {}",
        c.kind(),
        c.class_names().len(),
        c.class_names().join(", "),
        c.n_features(),
        args.output.display()
    );
    Ok(())
}
