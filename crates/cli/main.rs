//! `motordiag`: diagnose stator inter-turn faults of induction motors from phase currents.
//!
//! The binary parses the command line, calls the library crates (`motordiag-experiment`,
//! `motordiag-report`, `motordiag-diagnose`, `motordiag-log`, `motordiag-twin`) and prints;
//! it is the single place that maps an outcome to an exit code: 0 success (also when the
//! reader of standard output went away, as `motordiag features x | head -1`), 1 failure, 2
//! bad usage (clap's own); `diagnose` exits 0 when every file reads healthy, 3 when some file
//! reads a fault, 4 when none does and some cannot tell (as `grep` tells match from no match). An interrupt (SIGINT, SIGTERM) removes the temporary files of
//! outputs not yet complete and exits 130 or 143.

mod cli;
mod commands;
mod files;
mod out;
mod pipeline;
mod text;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    if let Err(err) = motordiag_output::install_cleanup_on_signal() {
        eprintln!("error: {err:#}");
        return ExitCode::FAILURE;
    }
    match commands::run(args) {
        Ok(outcome) => ExitCode::from(outcome.code()),
        // The reader of standard output went away (`| head`): stop quietly, as `rg` does.
        Err(err) if err.chain().any(closed_pipe) => ExitCode::SUCCESS,
        Err(err) => {
            // Not eprintln!: standard error may be the closed pipe too (`2>&1 | head`).
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// Whether an error in a chain is a closed pipe (standard output, or an output `-`).
fn closed_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    let broken = |io: &std::io::Error| io.kind() == std::io::ErrorKind::BrokenPipe;
    if let Some(io) = e.downcast_ref::<std::io::Error>() {
        return broken(io);
    }
    // A transparent I/O error (`simulate --csv -`'s rows) hides the io::Error from the
    // chain: it is the variant's own field, not its source; and a context's cause is a
    // boxed error, which is its own type.
    use motordiag_experiment::ExperimentError;
    let experiment = e
        .downcast_ref::<ExperimentError>()
        .or_else(|| e.downcast_ref::<Box<ExperimentError>>().map(|b| &**b));
    matches!(experiment, Some(ExperimentError::Io(io)) if broken(io))
}
