//! `ris-uav`: the command-line face of the ris-uav crates.
//!
//! Every subcommand has `--help` with units. Exit codes: 0 on success, 2 on a
//! usage error (bad flags), 1 on any other failure; errors are one readable line.

mod args;
mod channel;
mod link_budget;
mod optimise;
mod output;
mod presets;
mod reproduce;
mod simulate;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Simulate, optimise and learn RIS-assisted UAV data collection.
#[derive(Debug, Parser)]
#[command(name = "ris-uav", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the scenario and sweep presets.
    Presets(presets::ListArgs),
    /// Print a preset as TOML (a starting point for your own config).
    Preset(presets::PresetArgs),
    /// SNR and bits per slot versus horizontal UAV-device distance: direct link,
    /// RIS link with ideally aligned phases, both, and random phases.
    LinkBudget(link_budget::Args),
    /// Direct gains and cascaded RIS coefficients of some devices at one UAV
    /// position (JSON), for use in other tools.
    Channel(channel::Args),
    /// Solve a discrete RIS phase problem read from JSON.
    Optimise(optimise::Args),
    /// Play episodes of a baseline policy and print their metrics.
    Simulate(simulate::Args),
    /// Train a PPO agent (progress bar, CSV curve, checkpoints).
    Train(train::TrainArgs),
    /// Play a trained agent; same output as `simulate`.
    Evaluate(train::EvaluateArgs),
    /// Reproduce the paper's Figs. 3-8 (data as CSV/JSON, plots as SVG and PNG).
    Reproduce(reproduce::ReproduceArgs),
    /// Merge the output directories of sharded `reproduce --shard` runs.
    Merge(reproduce::MergeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Training and evaluation run libtorch, whose per-minibatch buffers glibc
    // keeps on the heap only with the tuning, which it reads at start-up.
    if matches!(
        cli.command,
        Command::Train(_) | Command::Evaluate(_) | Command::Reproduce(_)
    ) {
        ris_uav::ppo::reexec_with_malloc_tuning();
    }
    let result = match cli.command {
        Command::Presets(a) => presets::list(&a),
        Command::Preset(a) => presets::show(&a),
        Command::LinkBudget(a) => link_budget::run(&a),
        Command::Channel(a) => channel::run(&a),
        Command::Optimise(a) => optimise::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Train(a) => train::train(&a),
        Command::Evaluate(a) => train::evaluate(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Merge(a) => reproduce::merge(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
