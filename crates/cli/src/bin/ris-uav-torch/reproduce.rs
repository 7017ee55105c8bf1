//! `ris-uav reproduce` and `ris-uav merge`: the paper's Figs. 3-8.

use std::path::PathBuf;
use std::time::Instant;

use ris_uav_experiments::{
    Figure, Profile, REGIMES, Runner, SeedRange, Shard, merge_dirs, reproduce, write_claims,
};

use ris_uav_cli::args::Error;

/// Which figures `reproduce` makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FigureName {
    /// Convergence of the DRL agent (training curves).
    Fig3,
    /// UAV trajectories without RIS and with M = 50.
    Fig4,
    /// Served devices vs RIS elements M.
    Fig5,
    /// Served share vs number of devices I.
    Fig6,
    /// Served share vs data size Z.
    Fig7,
    /// Energy efficiency (bits/kJ) vs M.
    Fig8,
    /// All of the above.
    All,
}

/// Which regimes `reproduce` covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RegimeName {
    /// The paper's literal parameters (the `paper` preset).
    Paper,
    /// The regime where the RIS decides the outcome (the `ris-regime` preset).
    RisRegime,
    /// Both, each into its own directory.
    All,
}

impl RegimeName {
    /// The scenario presets it names.
    fn presets(self) -> &'static [&'static str] {
        match self {
            RegimeName::Paper => &REGIMES[..1],
            RegimeName::RisRegime => &REGIMES[1..],
            RegimeName::All => &REGIMES,
        }
    }
}

/// Arguments of `reproduce`.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Figures to make (default: all).
    #[arg(value_enum, default_values_t = [FigureName::All])]
    figures: Vec<FigureName>,
    /// The regimes: the paper's parameters, the RIS regime, or both (each
    /// into `--out`/<preset>/).
    #[arg(long, value_enum, default_value = "all")]
    preset: RegimeName,
    /// Few test scenarios and short training (minutes on 2 cores) instead of the
    /// paper's 500 scenarios and full training.
    #[arg(long)]
    quick: bool,
    /// Compute only slice k of n (0-based) of every experiment's grid, for
    /// `ris-uav merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Override the number of test scenarios per method and point.
    #[arg(long, value_name = "N")]
    seeds: Option<u64>,
    /// Override the environment steps of each paper-formulation agent's
    /// training (the learned controller's PPO budget is its own).
    #[arg(long, value_name = "N")]
    steps: Option<u64>,
    /// Override the PPO steps of the learned controller ("DRL + BCD (ours)")
    /// after its imitation.
    #[arg(long, value_name = "N")]
    controller_steps: Option<u64>,
    /// Override the planner episodes the learned controller imitates.
    #[arg(long, value_name = "N")]
    teacher_episodes: Option<u64>,
    /// Override the training seeds of every DRL method and point (how many:
    /// seeds 1..=N).
    #[arg(long, value_name = "N")]
    training_seeds: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Continue a run that died: experiments already written for the same
    /// flags are kept, an interrupted one continues from its
    /// `<experiment>/progress/`; the files end up as an uninterrupted run's.
    #[arg(long)]
    resume: bool,
    /// Output directory (one subdirectory per preset, in it one per experiment).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Arguments of `merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Output directories of the shards of one `reproduce --shard` run (each
    /// with one subdirectory per preset).
    #[arg(required = true, value_name = "DIR")]
    inputs: Vec<PathBuf>,
    /// Where the merged data and the figures go.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn runner(threads: Option<usize>, quiet: bool) -> Runner {
    let default = Runner::default();
    Runner {
        threads: threads.unwrap_or(default.threads),
        quiet,
    }
}

/// Runs the experiments and writes data and figures.
pub fn run(args: &ReproduceArgs) -> Result<(), Error> {
    let mut profile = if args.quick {
        Profile::quick()
    } else {
        Profile::full()
    };
    if let Some(count) = args.seeds {
        profile.test_seeds = SeedRange {
            count,
            ..profile.test_seeds
        };
    }
    if let Some(steps) = args.steps {
        profile.training.ppo.total_timesteps = steps;
    }
    if let Some(steps) = args.controller_steps {
        profile.training.controller.ppo.total_timesteps = steps;
    }
    if let Some(n) = args.teacher_episodes {
        profile.training.controller.teacher_episodes = n;
    }
    if let Some(n) = args.training_seeds {
        profile.training.seeds = (1..=n).collect();
    }
    let mut figures: Vec<Figure> = Vec::new();
    for f in &args.figures {
        let add: &[Figure] = match f {
            FigureName::Fig3 => &[Figure::Fig3],
            FigureName::Fig4 => &[Figure::Fig4],
            FigureName::Fig5 => &[Figure::Fig5],
            FigureName::Fig6 => &[Figure::Fig6],
            FigureName::Fig7 => &[Figure::Fig7],
            FigureName::Fig8 => &[Figure::Fig8],
            FigureName::All => &Figure::ALL,
        };
        for &g in add {
            if !figures.contains(&g) {
                figures.push(g);
            }
        }
    }
    let started = Instant::now();
    let presets = args.preset.presets();
    for &preset in presets {
        profile.preset = preset.to_string();
        let written = reproduce(
            &figures,
            &profile,
            args.shard,
            &runner(args.threads, args.quiet),
            &args.out.join(preset),
            args.resume,
        )?;
        for path in &written {
            println!("{}", path.display());
        }
    }
    if args.shard.is_none()
        && let Some(path) = write_claims(&args.out)?
    {
        println!("{}", path.display());
    }
    eprintln!(
        "reproduced {} for {} in {:.1} s into `{}`",
        figures
            .iter()
            .map(|f| f.name())
            .collect::<Vec<_>>()
            .join(", "),
        presets.join(" and "),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Merges shard directories, preset by preset, and draws the figures.
pub fn merge(args: &MergeArgs) -> Result<(), Error> {
    let present: Vec<&str> = REGIMES
        .into_iter()
        .filter(|p| args.inputs.iter().any(|d| d.join(p).is_dir()))
        .collect();
    if present.is_empty() {
        return Err(format!(
            "no preset directory ({}) in the inputs: are they `reproduce --shard` outputs?",
            REGIMES.join(", ")
        )
        .into());
    }
    for preset in present {
        let inputs: Vec<PathBuf> = args.inputs.iter().map(|d| d.join(preset)).collect();
        for path in merge_dirs(&inputs, &args.out.join(preset))? {
            println!("{}", path.display());
        }
    }
    if let Some(path) = write_claims(&args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}
