//! `motordiag train`: features of every log of a manifest, one classifier, a model file.

use std::path::PathBuf;

use anyhow::{Context, Result};
use motordiag_classify::ClassifierConfig;

use crate::manifest::Manifest;
use motordiag_diagnose::{DiagnosisModel, FeatureSpec};

use crate::pipeline;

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
    /// Feature set: ami (the paper's), ami+ripple, physics, all.
    #[arg(long, default_value = "ami")]
    pub features: String,
    /// Classifier: svm, knn, lda, tree.
    #[arg(long, default_value = "svm")]
    pub classifier: String,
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

/// The feature specification for a set name and window length.
pub fn feature_spec(set: &str, window_s: f64) -> Result<FeatureSpec> {
    let set = pipeline::parse_feature_set(set)?;
    anyhow::ensure!(
        window_s.is_finite() && window_s > 0.0 && window_s <= motordiag_diagnose::MAX_WINDOW_S,
        "--window-s must be a positive number of seconds, at most {}, not {window_s}",
        motordiag_diagnose::MAX_WINDOW_S
    );
    Ok(FeatureSpec::new(set, window_s))
}

/// The classifier configuration for a name, seeded.
pub fn classifier_config(name: &str, seed: u64) -> Result<ClassifierConfig> {
    let mut cfg = ClassifierConfig::from_name(name)?;
    if let ClassifierConfig::Svm(svm) = &mut cfg {
        svm.seed = seed;
    }
    Ok(cfg)
}

/// Trains a model from a manifest.
pub fn train(args: &Args) -> Result<DiagnosisModel> {
    let manifest = Manifest::read(&args.manifest)?;
    let spec = feature_spec(&args.features, args.window_s)?.with_supply_range(args.supply_range_hz);
    let (logs, rates) = pipeline::manifest_windows_rates(&manifest, &spec.config, args.quiet)?;
    let (data, _) = pipeline::build_dataset(&manifest, &logs, spec.set)?;
    let model = classifier_config(&args.classifier, args.seed)?
        .fit(&data)
        .context("training the classifier")?;
    let meta = pipeline::model_meta(spec, &logs, &rates, data.class_names());
    DiagnosisModel::new(model, meta).context("checking the trained model")
}

/// Runs `train`.
pub fn run(args: Args) -> Result<()> {
    let file = train(&args)?;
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
