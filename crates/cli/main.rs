//! `motordiag`: diagnose stator inter-turn faults of induction motors from phase currents.
//!
//! The binary parses the command line, calls the library crates (`motordiag-experiment`,
//! `motordiag-report`, `motordiag-diagnose`, `motordiag-log`, `motordiag-twin`) and prints;
//! it is the single place that maps an outcome to an
//! exit code: 0 success, 1 failure, 2 bad usage (clap's own).

mod cli;
mod commands;
mod files;
mod pipeline;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
