//! `motordiag simulate`: run the twin (being written in issue 2).

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `simulate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("simulate is not available yet")
}
