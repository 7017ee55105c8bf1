//! `ris-uav train` and `ris-uav evaluate`: the learned controller (ours: the
//! trajectory formulation, started from the planner) or PPO on the paper's
//! formulation.

use std::path::{Path, PathBuf};

use ris_uav::env::{
    EnvConfig, Environment, Policy, RisUavEnv, Shaping, TrajectoryEnv, TrajectoryView, run_episode,
};
use ris_uav::ppo::{
    Agent, AgentPolicy, ControllerConfig, ControllerPolicy, PolicyAction, Ppo, PpoConfig, TrainLog,
    controller_envs, imitate_planner,
};
use ris_uav::scenario::ScenarioConfig;
use ris_uav_experiments::io::{read_json, write_json_atomic};
use serde::{Deserialize, Serialize};

use ris_uav_cli::args::{ConfigSource, Error, Format, Seeds, WorldArgs, parse_seeds, read_file};
use ris_uav_cli::output::print_rows_and_summary;
use ris_uav_cli::simulate::{PhasesName, Row};

/// Which MDP formulation an agent learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Formulation {
    /// Ours: the network flies the UAV (5 moves), the earliest-deadline rule
    /// schedules; trained by imitating the planner, then PPO.
    Ours,
    /// The paper's: a joint move + schedule action and the paper's MLP, PPO
    /// from scratch (run files written before the formulations existed).
    #[default]
    Paper,
}

/// What a training directory records besides the PPO checkpoint: the world,
/// the environment settings and the formulation the agent was trained in.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunFile {
    scenario: ScenarioConfig,
    env: EnvConfig,
    #[serde(default)]
    formulation: Formulation,
    /// The trajectory formulation's observation (`ours` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    controller: Option<ControllerConfig>,
}

const RUN_FILE: &str = "run.json";

/// Arguments of `train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    #[command(flatten)]
    source: ConfigSource,
    /// The formulation: `ours` (the learned controller: trajectory by the
    /// network, schedule by rule, started by imitating the planner) or `paper`
    /// (the joint action and the paper's MLP, PPO from scratch).
    #[arg(long, value_enum, default_value = "ours", conflicts_with = "resume")]
    formulation: Formulation,
    /// PPO hyperparameters as TOML or JSON (all fields of `PpoConfig`; default:
    /// `ControllerConfig::ours().ppo` for `ours`, the library's defaults for
    /// `paper`).
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    ppo_config: Option<PathBuf>,
    /// The learned controller's settings as TOML or JSON (all fields of
    /// `ControllerConfig`: teacher episodes, imitation, PPO; default:
    /// `ControllerConfig::ours()`). Only with `--formulation ours`.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["resume", "ppo_config"])]
    controller_config: Option<PathBuf>,
    /// PPO environment steps (overrides the PPO config's `total_timesteps`;
    /// for `ours`, the steps after imitation).
    #[arg(long)]
    steps: Option<u64>,
    /// Run seed (overrides the PPO config's `seed`).
    #[arg(long, conflicts_with = "resume")]
    seed: Option<u64>,
    /// How the RIS phases are set each slot during training.
    #[arg(long, value_enum, default_value = "bcd", conflicts_with = "resume")]
    phases: PhasesName,
    /// Reward shaping weight for partial uploads (0 = the paper's reward).
    #[arg(long, default_value_t = 0.0, conflicts_with = "resume")]
    shaping: f64,
    /// Output directory: checkpoint, `run.json`, `train.csv`.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Continue the run checkpointed in `--out` with its stored settings (only
    /// `--steps` may change them).
    #[arg(long)]
    resume: bool,
    /// Save a checkpoint every this many iterations (and at the end), >= 1.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_every: u64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn trajectory_envs(run: &RunFile, config: &ControllerConfig) -> Result<Vec<TrajectoryEnv>, Error> {
    Ok(controller_envs(&run.scenario, run.env, config)?)
}

fn envs(run: &RunFile, n: usize) -> Result<Vec<RisUavEnv>, Error> {
    (0..n)
        .map(|_| RisUavEnv::new(run.scenario.clone(), run.env).map_err(Error::from))
        .collect()
}

fn ppo_config(path: &Path) -> Result<PpoConfig, Error> {
    let config: PpoConfig = config_file(path)?;
    config.validate()?;
    Ok(config)
}

fn controller_config(path: &Path) -> Result<ControllerConfig, Error> {
    let config: ControllerConfig = config_file(path)?;
    config.validate()?;
    Ok(config)
}

/// A TOML or JSON config file, by its extension.
fn config_file<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, Error> {
    let text = read_file(path)?;
    let config: T = match path.extension().and_then(|e| e.to_str()) {
        Some("json") => {
            serde_json::from_str(&text).map_err(|e| format!("`{}`: {e}", path.display()))?
        }
        Some("toml") => toml::from_str(&text).map_err(|e| format!("`{}`: {e}", path.display()))?,
        _ => {
            return Err(format!("`{}`: expected a .toml or .json config", path.display()).into());
        }
    };
    Ok(config)
}

/// Trains (or resumes) and checkpoints into `--out`.
pub fn train(args: &TrainArgs) -> Result<(), Error> {
    let run_path = args.out.join(RUN_FILE);
    if args.resume {
        let run: RunFile = read_json(&run_path)?;
        let meta: serde_json::Value = read_json(&args.out.join(ris_uav::ppo::SIDECAR))?;
        let mut config: PpoConfig = serde_json::from_value(meta["config"].clone())
            .map_err(|e| format!("checkpoint in `{}`: {e}", args.out.display()))?;
        if let Some(steps) = args.steps {
            config.total_timesteps = steps;
        }
        return match (run.formulation, &run.controller) {
            (Formulation::Ours, Some(controller)) => {
                resume(trajectory_envs(&run, controller)?, config, args)
            }
            (Formulation::Ours, None) => Err(format!(
                "`{}` names the formulation `ours` but holds no controller settings",
                run_path.display()
            )
            .into()),
            (Formulation::Paper, _) => resume(envs(&run, config.num_envs)?, config, args),
        };
    }
    if args.controller_config.is_some() && args.formulation == Formulation::Paper {
        return Err("--controller-config is for --formulation ours".into());
    }
    let base = match &args.controller_config {
        Some(path) => controller_config(path)?,
        None => ControllerConfig::ours(),
    };
    let mut config = match (&args.ppo_config, args.formulation) {
        (Some(path), _) => ppo_config(path)?,
        (None, Formulation::Ours) => base.ppo.clone(),
        (None, Formulation::Paper) => PpoConfig::default(),
    };
    if let Some(steps) = args.steps {
        config.total_timesteps = steps;
    }
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let env = EnvConfig {
        phases: args.phases.method(),
        shaping: Shaping {
            progress_weight: args.shaping,
        },
        ..Default::default()
    };
    env.validate()?;
    let controller = (args.formulation == Formulation::Ours).then(|| ControllerConfig {
        ppo: config.clone(),
        ..base
    });
    let run = RunFile {
        scenario: args.source.load()?,
        env,
        formulation: args.formulation,
        controller,
    };
    if run_path.exists() {
        return Err(format!(
            "`{}` holds a run already: use --resume or another --out",
            args.out.display()
        )
        .into());
    }
    let csv = args.out.join("train.csv");
    // Everything is checked before anything is written, so a refused run
    // leaves no directory behind that looks like a run; and `run.json`, which
    // makes the directory a run, is written only once a checkpoint exists, so
    // a run killed before its first checkpoint is started again, not stuck
    // between "holds a run already" and nothing to resume.
    let create_dir = || -> Result<(), Error> {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| format!("cannot create `{}`: {e}", args.out.display()).into())
    };
    match &run.controller {
        Some(controller) => {
            controller.validate()?;
            let mut ppo = Ppo::new(config, trajectory_envs(&run, controller)?)?;
            create_dir()?;
            let stats = imitate_planner(&mut ppo, &run.scenario, run.env, controller)?;
            eprintln!(
                "imitated the planner on {} scenarios in {:.1} s: agreement {:.3}, loss {:.3}",
                controller.teacher_episodes,
                ppo.wall_seconds(),
                stats.agreement,
                stats.imitation_loss
            );
            // The imitated agent is the run's first checkpoint: a resume
            // continues after the imitation, never repeats or skips it.
            ppo.save(&args.out)?;
            write_run(&run_path, &run)?;
            run_ppo(ppo, args, &csv, None)
        }
        None => {
            let ppo = Ppo::new(config.clone(), envs(&run, config.num_envs)?)?;
            create_dir()?;
            run_ppo(ppo, args, &csv, Some((&run_path, &run)))
        }
    }
}

/// Writes `run.json` (atomically: a temporary file renamed over it).
fn write_run(path: &Path, run: &RunFile) -> Result<(), Error> {
    Ok(write_json_atomic(path, run)?)
}

/// Continues the run checkpointed in `--out` on `envs`, its curve in a new CSV.
fn resume<E>(envs: Vec<E>, config: PpoConfig, args: &TrainArgs) -> Result<(), Error>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    let ppo = Ppo::resume_with_config(&args.out, envs, config)?;
    let csv = args.out.join(format!("train-from-{}.csv", ppo.iteration()));
    run_ppo(ppo, args, &csv, None)
}

/// The PPO iterations of a run, with checkpoints and the CSV curve; `run`, if
/// given, is written beside the first checkpoint.
fn run_ppo<E>(
    mut ppo: Ppo<E>,
    args: &TrainArgs,
    csv: &Path,
    mut run: Option<(&Path, &RunFile)>,
) -> Result<(), Error>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    let mut log = TrainLog::new(Some(csv), args.quiet, ppo.config().total_timesteps)?;
    let every = args.checkpoint_every;
    let mut save = |ppo: &Ppo<E>| -> Result<(), Error> {
        ppo.save(&args.out)?;
        if let Some((path, run)) = run.take() {
            write_run(path, run)?;
        }
        Ok(())
    };
    while !ppo.is_done() {
        let stats = ppo.train_iteration()?;
        log.record(&stats)?;
        if ppo.iteration().is_multiple_of(every) {
            save(&ppo)?;
        }
    }
    log.finish();
    save(&ppo)?;
    eprintln!(
        "trained {} env steps in {:.1} s; checkpoint in `{}`, curve in `{}`",
        ppo.env_steps(),
        ppo.wall_seconds(),
        args.out.display(),
        csv.display()
    );
    Ok(())
}

/// Arguments of `evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// A training directory written by `ris-uav train`.
    #[arg(long, value_name = "DIR")]
    checkpoint: PathBuf,
    /// Evaluate in another world than the one trained in (must have the same
    /// number of devices and channels).
    #[command(flatten)]
    source: ConfigSource,
    /// Phase method during evaluation (default: the one trained with).
    #[arg(long, value_enum)]
    phases: Option<PhasesName>,
    #[command(flatten)]
    world: WorldArgs,
    /// Scenario seeds: N, A..B (B excluded) or A,B,C.
    #[arg(long, value_parser = parse_seeds, default_value = "0..10")]
    seeds: Seeds,
    /// Sample actions instead of taking the most probable one.
    #[arg(long)]
    sample: bool,
    /// Output format. A table ends with the summary over the seeds.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// With `--format csv` or `json`: add the summary over the seeds (mean, sd,
    /// 95 % confidence interval of every metric).
    #[arg(long)]
    summary: bool,
}

/// Plays the trained agent; same rows as `simulate`.
pub fn evaluate(args: &EvaluateArgs) -> Result<(), Error> {
    let run: RunFile = read_json(&args.checkpoint.join(RUN_FILE))?;
    let mut scenario = if args.source.config.is_some() || args.source.preset.is_some() {
        args.source.load()?
    } else {
        run.scenario
    };
    let phases = args.phases.map_or(run.env.phases, PhasesName::method);
    // The trained world's channel, objective and AoI penalty unless a flag
    // says otherwise; no shaping in evaluation.
    let mut env_config = EnvConfig {
        phases,
        channel: run.env.channel,
        objective: run.env.objective,
        aoi_penalty: run.env.aoi_penalty,
        ..Default::default()
    };
    args.world.apply(&mut scenario, &mut env_config)?;
    let mut env = RisUavEnv::new(scenario, env_config)?;
    let mut policy: Box<dyn Policy> = match (run.formulation, run.controller) {
        (Formulation::Ours, Some(controller)) => {
            let view = TrajectoryView::new(controller.trajectory)?;
            let space = ris_uav::env::ActionSpace::Discrete { n: 5 };
            let agent = Agent::load(&args.checkpoint, view.observation_len(), space)?;
            Box::new(ControllerPolicy::new(agent, view, !args.sample)?)
        }
        (Formulation::Ours, None) => {
            return Err(
                "the run names the formulation `ours` but holds no controller settings".into(),
            );
        }
        (Formulation::Paper, _) => {
            let agent = Agent::load(&args.checkpoint, env.observation_len(), env.action_space())?;
            Box::new(AgentPolicy::new(agent, !args.sample))
        }
    };
    let name = PhasesName::from_method(phases)
        .ok_or_else(|| format!("the run's phase method {phases:?} has no name here"))?;
    let mut rows = Vec::with_capacity(args.seeds.0.len());
    for &seed in &args.seeds.0 {
        let metrics = run_episode(&mut env, policy.as_mut(), seed)?;
        rows.push(Row {
            seed,
            policy: policy.name().to_string(),
            phases: name,
            metrics,
            reference: None,
            trace: None,
        });
    }
    print_rows_and_summary(&rows, args.format, args.summary)
}
