//! `motordiag demo`: the whole paper in one command on built-in defaults.

use std::path::PathBuf;

use crate::pipeline::Bar;
use anyhow::Result;

/// Arguments of `demo`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "\
Runs, on the paper's 500 W twin at 0.5 % sensor noise (of the healthy peak current):
  1. dataset   healthy and mu = 0.5 %, 5 %, 10 % at r_f = 0.2, 1, 5 ohm, 20/30/40/50 Hz
  2. evaluate  SVM, cosine kNN, LDA, tree on the paper's AMI features and on the physics
               features; grouped CV over logs and leave-one-supply-frequency-out
  3. train     an SVM on the physics features
  4. diagnose  two new logs (other seeds, 45 Hz: a frequency not in the training grid):
               healthy, and mu = 5 % through 0.5 ohm
Everything goes to --dir (default: a fresh folder under the system's temp folder)."
)]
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
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    motordiag_experiment::run_demo(&dir, args.seeds, &Bar::new(args.quiet), &mut out)?;
    Ok(())
}
