//! Command-line types (clap). Each subcommand's arguments live beside its variant; the code
//! that runs it lives in `commands/<name>.rs`.

use clap::{Parser, Subcommand};

/// Stator inter-turn fault diagnosis of three-phase induction motors from their phase
/// currents, with a digital twin of the motor as the healthy and faulty reference.
#[derive(Debug, Parser)]
#[command(name = "motordiag", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the motor twin and write its phase currents.
    Simulate(crate::commands::simulate::Args),
    /// Describe an MCAP file: channels, schemas, metadata, the current log and its problems.
    Inspect(crate::commands::inspect::Args),
    /// Convert a CSV of phase currents into an MCAP current log.
    Import(crate::commands::import::Args),
    /// Convert an MCAP current log into CSV.
    Export(crate::commands::export::Args),
    /// Per window: supply frequency, per-phase fits, Park modulus, physics features, AMI window.
    Features(crate::commands::features::Args),
    /// Simulate a grid of labelled twin runs: MCAP logs plus manifest.csv.
    Dataset(crate::commands::dataset::Args),
    /// Train a classifier on the logs of a manifest and write a model file.
    Train(crate::commands::train::Args),
    /// Compare classifiers and feature sets on grouped splits: Table 1, confusion matrices,
    /// detectability map.
    Evaluate(crate::commands::evaluate::CommandArgs),
    /// Diagnose MCAP current logs: healthy, or fault with severity, per window and per file.
    Diagnose(crate::commands::diagnose::Args),
    /// The whole paper in one command: dataset, evaluation (Table 1), training, diagnosis.
    Demo(crate::commands::demo::Args),
    /// Draw a diagnosis report of one log as a self-contained HTML page: the verdict, the
    /// phase currents, Park's vector locus, Park modulus and AMI beside a healthy twin.
    Report(crate::commands::report::Args),
    /// A motor's equivalent-circuit parameters from its nameplate (a TOML for --motor).
    Motor(crate::commands::motor::Args),
    /// A twin of this motor from its healthy logs: sensors, scale or load, unbalance, its
    /// interference, healthy baseline and false-alarm margin (a profile for `train --motor`).
    Calibrate(crate::commands::calibrate::Args),
    /// Monitor many motors live over MQTT: a Diagnoser per motor, verdicts published as
    /// they form, a status topic with a last will.
    Watch(crate::commands::watch::Args),
    /// Replay a current log on an MQTT broker as a gateway would (frames for `watch`).
    Publish(crate::commands::publish::Args),
}
