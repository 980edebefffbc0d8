//! `motordiag evaluate`: Table 1 of this run (every classifier, every metric), confusion
//! matrices, on grouped cross-validation and on the splits that matter in practice, plus the
//! detectability map.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use motordiag_experiment::EvaluateConfig;

use crate::pipeline::{self, Bar, ClassifierArg, FeatureArg, SplitArg};

/// Arguments of `evaluate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Examples:
  motordiag evaluate data/manifest.csv
  motordiag evaluate data/manifest.csv --features ami,physics --splits cv,supply,rf --json
  motordiag evaluate train/manifest.csv --test test/manifest.csv

Splits (windows of one log never straddle train and test in any of them):
  cv      grouped, class-stratified K-fold over logs (--cv K)
  supply  leave one supply frequency out (manifest column supply_hz)
  rf      leave one fault resistance out (column fault_resistance_ohm; healthy logs are
          dealt to the folds in turn)
  noise   leave one noise level out (column noise_pct)
  test    train on MANIFEST, test on --test (chosen automatically with --test)
Splits whose column is missing or has a single value are skipped with a note."
)]
pub struct Args {
    /// The dataset's manifest.csv.
    pub manifest: PathBuf,
    /// A second manifest to test on (train on the first).
    #[arg(long)]
    pub test: Option<PathBuf>,
    /// Folds of the grouped cross-validation.
    #[arg(long, default_value_t = 5)]
    pub cv: usize,
    /// Splits to run.
    #[arg(long, value_delimiter = ',', default_value = "cv,supply,rf,noise")]
    pub splits: Vec<SplitArg>,
    /// Classifiers to compare.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "svm,knn,lda,tree",
        ignore_case = true
    )]
    pub classifiers: Vec<ClassifierArg>,
    /// Feature sets to compare.
    #[arg(long, value_delimiter = ',', default_value = "ami")]
    pub features: Vec<FeatureArg>,
    /// Window length and hop (s).
    #[arg(long, default_value_t = 1.0)]
    pub window_s: f64,
    /// Supply frequencies searched, LO:HI in Hz.
    #[arg(long, default_value = "5:120", value_parser = pipeline::parse_supply_range)]
    pub supply_range_hz: (f64, f64),
    /// False-alarm rate for the detection rate and the detectability map.
    #[arg(long, default_value_t = 0.01)]
    pub false_alarm: f64,
    /// Seed of the fold assignment and the inner cross-validation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The command line of `evaluate`: the evaluation's [`Args`] plus the report outputs (kept
/// apart so that code which runs an evaluation, like `demo`, need not name them).
#[derive(Debug, Clone, clap::Args)]
pub struct CommandArgs {
    /// What to evaluate.
    #[command(flatten)]
    pub eval: Args,
    /// Also write an HTML report: Table 1, confusion matrices, detectability heat maps.
    #[arg(long, value_name = "REPORT.html")]
    pub report: Option<PathBuf>,
    /// With --report: also write each figure as its own SVG file into this folder.
    #[arg(long, value_name = "DIR", requires = "report")]
    pub svg: Option<PathBuf>,
}

impl Args {
    /// The library's configuration of this evaluation.
    pub fn config(&self) -> EvaluateConfig {
        EvaluateConfig {
            manifest: self.manifest.clone(),
            test: self.test.clone(),
            cv: self.cv,
            splits: self.splits.iter().map(|s| s.0).collect(),
            classifiers: self.classifiers.iter().map(|c| c.0).collect(),
            features: self.features.iter().map(|f| f.0).collect(),
            window_s: self.window_s,
            supply_range_hz: self.supply_range_hz,
            false_alarm: self.false_alarm,
            seed: self.seed,
        }
    }
}

/// Runs `evaluate`.
pub fn run(cmd: CommandArgs) -> Result<()> {
    let args = cmd.eval;
    let config = args.config();
    let inputs: Vec<&std::path::Path> = std::iter::once(config.manifest.as_path())
        .chain(config.test.as_deref())
        .collect();
    if let Some(html) = &cmd.report {
        // Early, before the long evaluation; the figures are checked when written.
        crate::files::check_distinct(&inputs, &[html.as_path()])?;
    }
    let ev = motordiag_experiment::evaluate(&config, &Bar::new(args.quiet))?;
    if let Some(html) = &cmd.report {
        let built = motordiag_report::evaluation_report(&ev, &config)?;
        built
            .write(&inputs, html, cmd.svg.as_deref())
            .with_context(|| format!("writing the evaluation report {}", html.display()))?;
    }
    if args.json {
        crate::out::outln!("{}", serde_json::to_string_pretty(&ev)?)?;
    } else {
        crate::out::out!("{}", crate::text::render_evaluation(&ev))?;
    }
    Ok(())
}
