//! `ris-uav train` and `ris-uav evaluate`: the learned controller (ours: the
//! trajectory formulation, started from the planner; for a fleet, one policy
//! shared by the UAVs) or PPO on the paper's formulation.

use std::path::{Path, PathBuf};

use ris_uav::agents::{
    AgentPolicy, ControllerConfig, ControllerPolicy, Critic, FleetControllerConfig,
    LookaheadConfig, controller_envs, fleet_envs, fly_fleet, fly_fleet_lookahead,
    imitate_fleet_planner, imitate_planner,
};
use ris_uav::env::{
    AgentReward, EnvConfig, FleetEnv, Policy, RisUavEnv, Shaping, TrajectoryEnv, TrajectoryView,
    run_episode,
};
use ris_uav::ppo::{Agent, ImitationStats, Ppo, PpoConfig, Resumed, TrainLog};
use ris_uav::rl::Environment;
use ris_uav::rl::PolicyAction;
use ris_uav::scenario::ScenarioConfig;
use ris_uav_experiments::io::{read_json, write_json_atomic};
use serde::{Deserialize, Serialize};

use ris_uav_cli::args::{ConfigSource, Error, Format, Seeds, WorldArgs, parse_seeds, read_file};
use ris_uav_cli::output::print_rows_and_summary;
use ris_uav_cli::simulate::{FleetColumns, PhasesName, Row};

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
    /// The multi-UAV controller's settings (`ours` with a fleet only; its
    /// `controller` is then the same as the field above).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fleet: Option<FleetControllerConfig>,
    /// Every resume of the run, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    resumes: Vec<ResumeRecord>,
}

/// One resume of a run, as `run.json` records it.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ResumeRecord {
    /// The checkpoint's iteration the run went on from.
    from_iteration: u64,
    /// `exact`: the episodes in flight were restored, so the run goes on as
    /// the uninterrupted one; `episodes-restarted`: reproducible, not
    /// identical.
    episodes: ResumedEpisodes,
}

/// How a resume continued the episodes in flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ResumedEpisodes {
    Exact,
    EpisodesRestarted,
}

const RUN_FILE: &str = "run.json";

/// Arguments of `train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    #[command(flatten)]
    source: ConfigSource,
    /// The world's channel, objective and fleet (`--uavs 3` trains one policy
    /// shared by 3 UAVs).
    #[command(flatten)]
    world: WorldArgs,
    /// A fleet's value network: `centralised` (MAPPO: each UAV's observation
    /// and the world's state; trains the MLP recipe, as the recipe's item
    /// scorer cannot read the world's state) or `local` (IPPO: each UAV's
    /// observation) [default: local].
    #[arg(long, value_enum)]
    critic: Option<CriticName>,
    /// What each UAV of a fleet is rewarded with in training: `team` (the
    /// world's reward, the same for every UAV), `own` (the objective's
    /// credit for the devices its UAV completed) or `completions` (the
    /// credit for the devices the fleet completed, the same for every UAV);
    /// the last two for `served` and `aoi` [default: the recipe's, team].
    #[arg(long, value_enum)]
    agent_reward: Option<AgentRewardName>,
    /// The formulation: `ours` (the learned controller: trajectory by the
    /// network, schedule by rule, started by imitating the planner) or `paper`
    /// (the joint action and the paper's MLP, PPO from scratch).
    /// [default: ours]
    #[arg(long, value_enum)]
    formulation: Option<Formulation>,
    /// PPO hyperparameters as TOML or JSON (all fields of `PpoConfig`; default:
    /// `ControllerConfig::ours().ppo` for `ours`, the library's defaults for
    /// `paper`).
    #[arg(long, value_name = "FILE")]
    ppo_config: Option<PathBuf>,
    /// The learned controller's settings as TOML or JSON (all fields of
    /// `ControllerConfig`: teacher episodes, imitation, PPO; default:
    /// `ControllerConfig::ours()`). Only with `--formulation ours`.
    #[arg(long, value_name = "FILE", conflicts_with = "ppo_config")]
    controller_config: Option<PathBuf>,
    /// PPO environment steps (overrides the PPO config's `total_timesteps`;
    /// for `ours`, the steps after imitation). With `--resume`, a new total
    /// lengthens or shortens the run.
    #[arg(long)]
    steps: Option<u64>,
    /// Run seed (overrides the PPO config's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// How the RIS phases are set each slot during training [default: bcd].
    #[arg(long, value_enum)]
    phases: Option<PhasesName>,
    /// Reward shaping weight for partial uploads (0 = the paper's reward)
    /// [default: 0].
    #[arg(long)]
    shaping: Option<f64>,
    /// Output directory: checkpoint, `run.json`, `train.csv`.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Continue the run checkpointed in `--out` exactly where its checkpoint
    /// left it (the same curve, weights and evaluations as a run never
    /// interrupted). Accepts the command the run was started with: every
    /// setting given must equal the run's (a setting left out keeps the
    /// run's), only `--steps` may change. With no run in `--out` yet (killed
    /// before its first checkpoint), the run starts.
    #[arg(long)]
    resume: bool,
    /// Save a checkpoint every this many iterations (and at the end), >= 1.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_every: u64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// What a fleet's value network reads (`--critic`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum CriticName {
    /// MAPPO: each UAV's observation and the world's state.
    Centralised,
    /// IPPO: each UAV's observation.
    Local,
}

impl CriticName {
    fn critic(self) -> Critic {
        match self {
            CriticName::Centralised => Critic::Centralised,
            CriticName::Local => Critic::Local,
        }
    }
}

/// What each UAV of a fleet is rewarded with in training (`--agent-reward`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum AgentRewardName {
    /// The world's reward, the same for every UAV.
    Team,
    /// The objective's credit for the devices the UAV completed.
    Own,
    /// The objective's credit for the devices the fleet completed, the same
    /// for every UAV.
    Completions,
}

impl AgentRewardName {
    fn reward(self) -> AgentReward {
        match self {
            AgentRewardName::Team => AgentReward::Team,
            AgentRewardName::Own => AgentReward::Own,
            AgentRewardName::Completions => AgentReward::Completions,
        }
    }
}

/// The world of a fresh run: the scenario with the world flags applied and
/// the training environment's settings.
fn world_of(args: &TrainArgs) -> Result<(ScenarioConfig, EnvConfig), Error> {
    let mut env = EnvConfig {
        phases: args.phases.unwrap_or(PhasesName::Bcd).method(),
        shaping: Shaping {
            progress_weight: args.shaping.unwrap_or(0.0),
        },
        ..Default::default()
    };
    let mut scenario = args.source.load()?;
    args.world.apply(&mut scenario, &mut env)?;
    env.validate()?;
    Ok((scenario, env))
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
    if run_path.exists() {
        if !args.resume {
            return Err(format!(
                "`{}` holds a run already: add --resume to continue it, or use another --out",
                args.out.display()
            )
            .into());
        }
        return resume_run(args, &run_path);
    }
    let formulation = args.formulation.unwrap_or(Formulation::Ours);
    if args.controller_config.is_some() && formulation == Formulation::Paper {
        return Err("--controller-config is for --formulation ours".into());
    }
    let (scenario, env) = world_of(args)?;
    let uavs = scenario.fleet.uavs;
    if uavs != 1 && formulation == Formulation::Paper {
        return Err(format!(
            "`fleet.uavs` = {uavs}: the paper's formulation flies one UAV (`--formulation ours` trains a fleet)"
        )
        .into());
    }
    if args.critic.is_some() && uavs == 1 {
        return Err("--critic is for a fleet (`--uavs 2` or more)".into());
    }
    if args.agent_reward.is_some() && uavs == 1 {
        return Err("--agent-reward is for a fleet (`--uavs 2` or more)".into());
    }
    // A centralised critic reads the world's state, which the recipe's item
    // scorer cannot: MAPPO trains the MLP recipe.
    let recipe = match args.critic {
        Some(CriticName::Centralised) => FleetControllerConfig::mappo(),
        _ => FleetControllerConfig::ours(),
    };
    let base = match &args.controller_config {
        Some(path) => controller_config(path)?,
        None if uavs > 1 => recipe.controller.clone(),
        None => ControllerConfig::ours(),
    };
    let mut config = match (&args.ppo_config, formulation) {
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
    let controller = (formulation == Formulation::Ours).then(|| ControllerConfig {
        ppo: config.clone(),
        ..base
    });
    let fleet = controller
        .clone()
        .filter(|_| uavs > 1)
        .map(|controller| FleetControllerConfig {
            controller,
            critic: args.critic.map_or(recipe.critic, CriticName::critic),
            reward: args
                .agent_reward
                .map_or(recipe.reward, AgentRewardName::reward),
            ..recipe
        });
    let run = RunFile {
        scenario,
        env,
        formulation,
        controller,
        fleet,
        resumes: Vec::new(),
    };
    let csv = args.out.join("train.csv");
    // Everything is checked before anything is written, so a refused run
    // leaves no directory behind that looks like a run; and `run.json`, which
    // makes the directory a run, is written only once a checkpoint exists, so
    // a run killed before its first checkpoint is started again, not stuck
    // between "holds a run already" and nothing to resume.
    let create_dir = || -> Result<(), Error> {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| format!("cannot create `{}`: {e}", args.out.display()))?;
        if args.resume {
            eprintln!(
                "nothing to resume in `{}` (no checkpoint yet): starting the run",
                args.out.display()
            );
        }
        Ok(())
    };
    // The imitated agent is the run's first checkpoint: a resume continues
    // after the imitation, never repeats or skips it.
    let imitated = |seconds: f64, teacher: &str, episodes: u64, stats: ImitationStats| {
        eprintln!(
            "imitated the {teacher} on {episodes} scenarios in {seconds:.1} s: agreement {:.3}, loss {:.3}",
            stats.agreement, stats.imitation_loss
        );
    };
    match (&run.fleet, &run.controller) {
        (Some(fleet), _) => {
            fleet.validate()?;
            let mut ppo = Ppo::new(config, fleet_envs(&run.scenario, run.env, fleet)?)?;
            create_dir()?;
            let stats = imitate_fleet_planner(&mut ppo, &run.scenario, run.env, fleet)?;
            let episodes = fleet.controller.teacher_episodes;
            imitated(ppo.wall_seconds(), "fleet planner", episodes, stats);
            continue_after_imitation(ppo, args, &run_path, &run, &csv)
        }
        (None, Some(controller)) => {
            controller.validate()?;
            let mut ppo = Ppo::new(config, trajectory_envs(&run, controller)?)?;
            create_dir()?;
            let stats = imitate_planner(&mut ppo, &run.scenario, run.env, controller)?;
            let episodes = controller.teacher_episodes;
            imitated(ppo.wall_seconds(), "planner", episodes, stats);
            continue_after_imitation(ppo, args, &run_path, &run, &csv)
        }
        (None, None) => {
            let ppo = Ppo::new(config.clone(), envs(&run, config.num_envs)?)?;
            create_dir()?;
            let log = TrainLog::new(Some(&csv), args.quiet, ppo.config().total_timesteps)?;
            run_ppo(ppo, args, log, &csv, Some((&run_path, &run)))
        }
    }
}

/// Saves the imitated agent as the run's first checkpoint, with `run.json`,
/// and runs PPO from it.
fn continue_after_imitation<E>(
    ppo: Ppo<E>,
    args: &TrainArgs,
    run_path: &Path,
    run: &RunFile,
    csv: &Path,
) -> Result<(), Error>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    ppo.save(&args.out)?;
    write_run(run_path, run)?;
    let log = TrainLog::new(Some(csv), args.quiet, ppo.config().total_timesteps)?;
    run_ppo(ppo, args, log, csv, None)
}

/// Continues the run in `--out` after checking the command's settings
/// against it.
fn resume_run(args: &TrainArgs, run_path: &Path) -> Result<(), Error> {
    let mut run: RunFile = read_json(run_path)?;
    let checkpoint = ris_uav::ppo::Checkpoint::read(&args.out)?;
    let mut config = checkpoint.meta.config.clone();
    drop(checkpoint);
    let differences = differences_from_run(args, &run, &config)?;
    if !differences.is_empty() {
        return Err(format!(
            "`{}` holds a run started with other settings; resume it with the settings it was started with (or leave them out):\n  {}",
            args.out.display(),
            differences.join("\n  ")
        )
        .into());
    }
    if let Some(steps) = args.steps {
        config.total_timesteps = steps;
    }
    match (run.formulation, run.controller.clone(), run.fleet.clone()) {
        (Formulation::Ours, _, Some(fleet)) => {
            let envs = fleet_envs(&run.scenario, run.env, &fleet)?;
            resume(
                Ppo::resume_with_config(&args.out, envs, config)?,
                args,
                &mut run,
                run_path,
            )
        }
        (Formulation::Ours, Some(controller), None) => {
            let envs = trajectory_envs(&run, &controller)?;
            resume(
                Ppo::resume_with_config(&args.out, envs, config)?,
                args,
                &mut run,
                run_path,
            )
        }
        (Formulation::Ours, None, None) => Err(format!(
            "`{}` names the formulation `ours` but holds no controller settings",
            run_path.display()
        )
        .into()),
        (Formulation::Paper, ..) => {
            let envs = envs(&run, config.num_envs)?;
            resume(
                Ppo::resume_with_config(&args.out, envs, config)?,
                args,
                &mut run,
                run_path,
            )
        }
    }
}

/// Each setting the command gives that differs from the run's, as
/// `flag: the run has X, this command Y`; settings left out are the run's.
fn differences_from_run(
    args: &TrainArgs,
    run: &RunFile,
    config: &PpoConfig,
) -> Result<Vec<String>, Error> {
    let mut out = Vec::new();
    let mut differ = |flag: &str, run: String, here: String| {
        if run != here {
            out.push(format!("{flag}: the run has {run}, this command {here}"));
        }
    };
    if let Some(f) = args.formulation {
        differ("--formulation", json(&run.formulation), json(&f));
    }
    if let Some(p) = args.phases {
        let run_phases = PhasesName::from_method(run.env.phases)
            .map_or_else(|| format!("{:?}", run.env.phases), |n| json(&n));
        differ("--phases", run_phases, json(&p));
    }
    if let Some(w) = args.shaping {
        differ(
            "--shaping",
            run.env.shaping.progress_weight.to_string(),
            w.to_string(),
        );
    }
    if let Some(seed) = args.seed {
        differ("--seed", config.seed.to_string(), seed.to_string());
    }
    if let Some(c) = args.critic {
        let stored = run
            .fleet
            .as_ref()
            .map_or("no fleet".into(), |f| f.critic.name().into());
        differ("--critic", stored, c.critic().name().into());
    }
    if let Some(r) = args.agent_reward {
        let stored = run
            .fleet
            .as_ref()
            .map_or("no fleet".into(), |f| f.reward.name().into());
        differ("--agent-reward", stored, r.reward().name().into());
    }
    let mut fields = Vec::new();
    let source = match (&args.source.config, &args.source.preset) {
        (Some(path), _) => Some(format!("--config `{}`", path.display())),
        (None, Some(name)) => Some(format!("--preset {name}")),
        (None, None) => None,
    };
    // The world flags are compared as they act: on the scenario and the
    // environment settings (the run's own, when no source is given).
    let world_given = args.world != WorldArgs::default();
    let source = source.or_else(|| world_given.then(|| "the world flags".to_string()));
    if let Some(flag) = source {
        let mut scenario = if args.source.config.is_some() || args.source.preset.is_some() {
            args.source.load()?
        } else {
            run.scenario.clone()
        };
        // A world flag left out keeps the run's value of what it sets.
        let w = &args.world;
        if w.uavs.is_none() {
            scenario.fleet.uavs = run.scenario.fleet.uavs;
            scenario.fleet.starts = run.scenario.fleet.starts.clone();
        }
        if w.min_separation.is_none() {
            scenario.fleet.min_separation_m = run.scenario.fleet.min_separation_m;
        }
        if w.rician_k_db.is_none() {
            scenario.channel.rician_k_db = run.scenario.channel.rician_k_db;
        }
        let mut env = run.env;
        args.world.apply(&mut scenario, &mut env)?;
        let here = serde_json::to_value(scenario).map_err(|e| e.to_string())?;
        let stored = serde_json::to_value(&run.scenario).map_err(|e| e.to_string())?;
        value_differences(&flag, "", &stored, &here, &mut fields);
        let here = serde_json::to_value(env).map_err(|e| e.to_string())?;
        let stored = serde_json::to_value(run.env).map_err(|e| e.to_string())?;
        value_differences(&flag, "", &stored, &here, &mut fields);
    }
    // A config file is compared field by field, with the command's --seed
    // applied as a fresh run would; the total steps are --steps' to change.
    let with_flags = |mut ppo: PpoConfig| {
        ppo.seed = args.seed.unwrap_or(config.seed);
        ppo.total_timesteps = config.total_timesteps;
        ppo
    };
    if let Some(path) = &args.ppo_config {
        let flag = format!("--ppo-config `{}`", path.display());
        let here =
            serde_json::to_value(with_flags(ppo_config(path)?)).map_err(|e| e.to_string())?;
        let stored = serde_json::to_value(config).map_err(|e| e.to_string())?;
        value_differences(&flag, "", &stored, &here, &mut fields);
    }
    if let Some(path) = &args.controller_config {
        let flag = format!("--controller-config `{}`", path.display());
        let mut here = controller_config(path)?;
        here.ppo = with_flags(here.ppo);
        let here = serde_json::to_value(here).map_err(|e| e.to_string())?;
        let mut stored = run.controller.clone();
        if let Some(c) = &mut stored {
            c.ppo.total_timesteps = config.total_timesteps;
        }
        let stored = serde_json::to_value(stored).map_err(|e| e.to_string())?;
        value_differences(&flag, "", &stored, &here, &mut fields);
    }
    out.extend(fields);
    Ok(out)
}

/// `value` as compact JSON (a name without quotes).
fn json<T: Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(e) => e.to_string(),
    }
}

/// Each leaf where `here` differs from `stored`, as
/// `flag: field: the run has X, this command Y`.
fn value_differences(
    flag: &str,
    path: &str,
    stored: &serde_json::Value,
    here: &serde_json::Value,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    match (stored, here) {
        (Value::Object(a), Value::Object(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            for key in keys {
                let field = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                let none = Value::Null;
                let (x, y) = (a.get(key).unwrap_or(&none), b.get(key).unwrap_or(&none));
                value_differences(flag, &field, x, y, out);
            }
        }
        (a, b) if a != b => out.push(format!(
            "{flag}: `{path}`: the run has {a}, this command {b}"
        )),
        _ => {}
    }
}

/// Writes `run.json` (atomically: a temporary file renamed over it).
fn write_run(path: &Path, run: &RunFile) -> Result<(), Error> {
    Ok(write_json_atomic(path, run)?)
}

/// Continues `ppo`, resumed from the checkpoint in `--out`: the curve goes on
/// in `train.csv` from the checkpoint's iteration, and `run.json` records the
/// resume and whether it is exact.
fn resume<E>(ppo: Ppo<E>, args: &TrainArgs, run: &mut RunFile, run_path: &Path) -> Result<(), Error>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    let from = ppo.iteration();
    let episodes = match ppo.resumed() {
        Some(Resumed::EpisodesRestarted) => {
            eprintln!(
                "resuming at iteration {from}: the environments cannot snapshot, so the episodes in flight restart (reproducible, not identical to an uninterrupted run)"
            );
            ResumedEpisodes::EpisodesRestarted
        }
        _ => {
            eprintln!(
                "resuming at iteration {from}: episodes in flight restored, the run goes on exactly as an uninterrupted one"
            );
            ResumedEpisodes::Exact
        }
    };
    let csv = args.out.join("train.csv");
    let log = TrainLog::resume(&csv, from, args.quiet, ppo.config().total_timesteps)?;
    run.resumes.push(ResumeRecord {
        from_iteration: from,
        episodes,
    });
    write_run(run_path, run)?;
    run_ppo(ppo, args, log, &csv, None)
}

/// The PPO iterations of a run, with checkpoints and the CSV curve; `run`, if
/// given, is written beside the first checkpoint.
fn run_ppo<E>(
    mut ppo: Ppo<E>,
    args: &TrainArgs,
    mut log: TrainLog,
    csv: &Path,
    mut run: Option<(&Path, &RunFile)>,
) -> Result<(), Error>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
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
    /// A fleet's agents only: improve their moves at execution with a
    /// lookahead of this many slots on copies of the world (the rollout
    /// algorithm, one UAV at a time; centralised, as the planner is).
    #[arg(long, value_name = "SLOTS")]
    lookahead: Option<u32>,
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
    let name = PhasesName::from_method(phases)
        .ok_or_else(|| format!("the run's phase method {phases:?} has no name here"))?;
    if let Some(fleet) = &run.fleet {
        return evaluate_fleet(args, fleet, scenario, env_config, name);
    }
    if args.lookahead.is_some() {
        return Err(
            "--lookahead: only a fleet's agents (`ris-uav train --uavs N`) look ahead".into(),
        );
    }
    if scenario.fleet.uavs != 1 {
        return Err(format!(
            "`fleet.uavs` = {}: this agent was trained to fly one UAV (train with `--uavs` for a fleet)",
            scenario.fleet.uavs
        )
        .into());
    }
    let mut env = RisUavEnv::new(scenario, env_config)?;
    let mut policy: Box<dyn Policy> = match (run.formulation, run.controller) {
        (Formulation::Ours, Some(controller)) => {
            let view = TrajectoryView::new(controller.trajectory)?;
            let space = ris_uav::rl::ActionSpace::Discrete { n: 5 };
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
    let mut rows = Vec::with_capacity(args.seeds.0.len());
    for &seed in &args.seeds.0 {
        let metrics = run_episode(&mut env, policy.as_mut(), seed)?;
        rows.push(Row {
            seed,
            policy: policy.name().to_string(),
            phases: name,
            metrics,
            reference: None,
            fleet: FleetColumns::of(&env),
            trace: None,
        });
    }
    print_rows_and_summary(&rows, args.format, args.summary)
}

/// Plays a fleet run's shared policy on every UAV of `scenario`'s fleet (any
/// size: the policy's input does not depend on it); same rows as
/// `simulate`'s, with the fleet's columns.
fn evaluate_fleet(
    args: &EvaluateArgs,
    fleet: &FleetControllerConfig,
    scenario: ScenarioConfig,
    env_config: EnvConfig,
    phases: PhasesName,
) -> Result<(), Error> {
    if args.sample {
        return Err("--sample: a fleet's agents act greedily here (the most probable move)".into());
    }
    let mut env = FleetEnv::new(RisUavEnv::new(scenario, env_config)?, fleet.view())?;
    let space = ris_uav::rl::ActionSpace::Discrete { n: 5 };
    let mut agent = Agent::load(&args.checkpoint, env.observation_len(), space)?;
    let lookahead = args.lookahead.map(|horizon_slots| LookaheadConfig {
        horizon_slots,
        ..LookaheadConfig::default()
    });
    if let Some(config) = &lookahead {
        config.validate()?;
    }
    let policy = if lookahead.is_some() {
        "marl-ours-lookahead"
    } else {
        "marl-ours"
    };
    let mut rows = Vec::with_capacity(args.seeds.0.len());
    for &seed in &args.seeds.0 {
        let metrics = match &lookahead {
            Some(config) => fly_fleet_lookahead(&mut agent, &mut env, seed, config)?,
            None => fly_fleet(&agent, &mut env, seed)?,
        };
        rows.push(Row {
            seed,
            policy: policy.to_string(),
            phases,
            metrics,
            reference: None,
            fleet: FleetColumns::of(env.inner()),
            trace: None,
        });
    }
    print_rows_and_summary(&rows, args.format, args.summary)
}
