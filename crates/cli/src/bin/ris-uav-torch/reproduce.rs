//! `ris-uav reproduce` and `ris-uav merge`: the paper's Figs. 3-8, and its
//! future work (`reproduce future`).

use std::path::PathBuf;
use std::time::Instant;

use ris_uav_experiments::{
    Figure, FutureProfile, Profile, REGIMES, Runner, SeedRange, Shard, is_future_dir, merge_dirs,
    merge_future_dirs, reproduce, reproduce_future, write_claims,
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
    /// The paper's future work instead: served devices and AoI against the
    /// number of UAVs with and without the RIS, AoI against M in both
    /// regimes, the cost of keeping apart, a 3-UAV trajectory, findings.md
    /// (given alone).
    Future,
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
    /// into `--out`/<preset>/; default: both). `future` covers both itself.
    #[arg(long, value_enum)]
    preset: Option<RegimeName>,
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
    if args.figures.contains(&FigureName::Future) {
        return run_future(args);
    }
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
            // Handled by `run_future` before.
            FigureName::Future => &[],
        };
        for &g in add {
            if !figures.contains(&g) {
                figures.push(g);
            }
        }
    }
    let started = Instant::now();
    let presets = args.preset.unwrap_or(RegimeName::All).presets();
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

/// `reproduce future`: the future-work experiments into `--out`.
fn run_future(args: &ReproduceArgs) -> Result<(), Error> {
    if args.figures.len() > 1 {
        return Err("`future` goes alone: it is its own set of experiments".into());
    }
    if args.preset.is_some() {
        return Err("--preset: `future` runs both channel regimes itself".into());
    }
    if args.steps.is_some() {
        return Err("--steps: `future` trains no paper-formulation agent (use --controller-steps for the multi-UAV controller)".into());
    }
    let mut profile = if args.quick {
        FutureProfile::quick()
    } else {
        FutureProfile::full()
    };
    if let Some(count) = args.seeds {
        profile.test_seeds = SeedRange {
            count,
            ..profile.test_seeds
        };
    }
    if let Some(n) = args.training_seeds {
        profile.training.seeds = (1..=n).collect();
    }
    let fleet = profile.training.fleet.get_or_insert_with(Default::default);
    if let Some(steps) = args.controller_steps {
        fleet.controller.controller.ppo.total_timesteps = steps;
    }
    if let Some(n) = args.teacher_episodes {
        fleet.controller.controller.teacher_episodes = n;
    }
    let started = Instant::now();
    let written = reproduce_future(
        &profile,
        args.shard,
        &runner(args.threads, args.quiet),
        &args.out,
        args.resume,
    )?;
    for path in &written {
        println!("{}", path.display());
    }
    eprintln!(
        "reproduced the future-work experiments in {:.1} s into `{}`",
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// Merges shard directories, preset by preset (or those of a future-work
/// run), and draws the figures.
pub fn merge(args: &MergeArgs) -> Result<(), Error> {
    if args.inputs.iter().any(|d| is_future_dir(d)) {
        for path in merge_future_dirs(&args.inputs, &args.out)? {
            println!("{}", path.display());
        }
        return Ok(());
    }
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
