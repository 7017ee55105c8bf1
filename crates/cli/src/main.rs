//! `ris-uav`: the command-line face of the ris-uav crates.
//!
//! Every subcommand has `--help` with units. Exit codes: 0 on success, 2 on a
//! usage error (bad flags), 1 on any other failure; errors are one readable line.
//!
//! This binary does not link libtorch, so the physics, solver and simulation
//! subcommands start at once; `train`, `evaluate`, `reproduce` and `merge` are
//! handed, with their arguments, to `ris-uav-torch` beside it.

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use ris_uav_cli::{channel, link_budget, optimise, presets, simulate};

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
    #[command(disable_help_flag = true)]
    Train(Forwarded),
    /// Play a trained agent; same output as `simulate`.
    #[command(disable_help_flag = true)]
    Evaluate(Forwarded),
    /// Reproduce the paper's Figs. 3-8, or its future work (`reproduce future`); data as CSV/JSON, plots as SVG and PNG.
    #[command(disable_help_flag = true)]
    Reproduce(Forwarded),
    /// Merge the output directories of sharded `reproduce --shard` runs.
    #[command(disable_help_flag = true)]
    Merge(Forwarded),
}

/// The arguments of a subcommand that `ris-uav-torch` parses (and documents:
/// `ris-uav train --help`).
#[derive(Debug, clap::Args)]
struct Forwarded {
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    args: Vec<OsString>,
}

/// The libtorch half, `ris-uav-torch` next to this binary.
fn torch_binary() -> Result<std::path::PathBuf, ris_uav_cli::args::Error> {
    let exe = std::env::current_exe()?;
    let torch = exe.with_file_name(format!("ris-uav-torch{}", std::env::consts::EXE_SUFFIX));
    if torch.is_file() {
        Ok(torch)
    } else {
        Err(format!(
            "this subcommand runs in `ris-uav-torch`, the libtorch half of the CLI, \
             which is not next to `{}`: build both with `cargo build --release -p ris-uav-cli` \
             (or install both with `cargo install --path crates/cli`)",
            exe.display()
        )
        .into())
    }
}

/// Runs `ris-uav-torch` with this process's arguments; returns its exit code.
fn hand_over() -> Result<ExitCode, ris_uav_cli::args::Error> {
    let torch = torch_binary()?;
    let mut command = std::process::Command::new(&torch);
    command.args(std::env::args_os().skip(1));
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // `exec` returns only on failure.
        let e = command.exec();
        Err(format!("cannot start `{}`: {e}", torch.display()).into())
    }
    #[cfg(not(unix))]
    {
        let status = command.status()?;
        Ok(ExitCode::from(status.code().unwrap_or(1) as u8))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Presets(a) => presets::list(&a),
        Command::Preset(a) => presets::show(&a),
        Command::LinkBudget(a) => link_budget::run(&a),
        Command::Channel(a) => channel::run(&a),
        Command::Optimise(a) => optimise::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Train(_) | Command::Evaluate(_) | Command::Reproduce(_) | Command::Merge(_) => {
            match hand_over() {
                Ok(code) => return code,
                Err(e) => Err(e),
            }
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
