//! One module per subcommand, each with `run(args) -> anyhow::Result<()>`.

pub mod export;
pub mod import;
pub mod inspect;
pub mod simulate;

use crate::cli::{Cli, Command};

/// Dispatches a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Import(args) => import::run(args),
        Command::Export(args) => export::run(args),
    }
}
