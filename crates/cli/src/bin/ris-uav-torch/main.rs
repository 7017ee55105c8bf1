//! `ris-uav-torch`: the libtorch half of the `ris-uav` command-line tool, which
//! `ris-uav` hands `train`, `evaluate`, `reproduce` and `merge` to. It takes the
//! same arguments and can be run directly.
//!
//! Exit codes: 0 on success, 2 on a usage error (bad flags), 1 on any other
//! failure; errors are one readable line.

mod reproduce;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Train, evaluate and reproduce (the libtorch subcommands of `ris-uav`).
#[derive(Debug, Parser)]
#[command(
    name = "ris-uav",
    bin_name = "ris-uav",
    version,
    about,
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train a PPO agent (progress bar, CSV curve, checkpoints).
    Train(train::TrainArgs),
    /// Play a trained agent; same output as `simulate`.
    Evaluate(train::EvaluateArgs),
    /// Reproduce the paper's Figs. 3-8, or its future work (`reproduce future`); data as CSV/JSON, plots as SVG and PNG.
    Reproduce(reproduce::ReproduceArgs),
    /// Merge the output directories of sharded `reproduce --shard` runs.
    Merge(reproduce::MergeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Training and evaluation run libtorch, whose per-minibatch buffers glibc
    // keeps on the heap only with the tuning, which it reads at start-up.
    if !matches!(cli.command, Command::Merge(_)) {
        ris_uav::ppo::reexec_with_malloc_tuning();
    }
    let result = match cli.command {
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
