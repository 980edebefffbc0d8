//! One module per subcommand, each with `run(args) -> anyhow::Result<()>`.

pub mod calibrate;
pub mod dataset;
pub mod demo;
pub mod diagnose;
pub mod evaluate;
pub mod export;
pub mod features;
pub mod import;
pub mod inspect;
pub mod motor;
pub mod publish;
pub mod report;
pub mod simulate;
pub mod train;
pub mod watch;

use crate::cli::{Cli, Command};

/// What a command that succeeded found, for its exit code (`main`): every command but
/// `diagnose` ends in [`Outcome::Success`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Done; for `diagnose`: every file reads healthy (exit 0).
    Success,
    /// `diagnose`: some file reads a fault (exit 3).
    Fault,
    /// `diagnose`: no file reads a fault and some file cannot tell (exit 4).
    CannotTell,
}

impl Outcome {
    /// The exit code (README "Exit codes"; 1 is a failure, 2 bad usage).
    pub fn code(self) -> u8 {
        match self {
            Outcome::Success => 0,
            Outcome::Fault => 3,
            Outcome::CannotTell => 4,
        }
    }
}

/// Dispatches a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<Outcome> {
    match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Import(args) => import::run(args),
        Command::Export(args) => export::run(args),
        Command::Features(args) => features::run(args),
        Command::Dataset(args) => dataset::run(args),
        Command::Train(args) => train::run(args),
        Command::Evaluate(args) => evaluate::run(args),
        Command::Diagnose(args) => return diagnose::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Report(args) => report::run(args),
        Command::Motor(args) => motor::run(args),
        Command::Calibrate(args) => calibrate::run(args),
        Command::Watch(args) => watch::run(args),
        Command::Publish(args) => publish::run(args),
    }?;
    Ok(Outcome::Success)
}
