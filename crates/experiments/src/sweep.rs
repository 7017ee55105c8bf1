//! [`SweepExperiment`]: methods × sweep points × seeded test scenarios, the
//! data of Figs. 5-8.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use rayon::prelude::*;
use ris_uav_env::{
    EnvConfig, Environment, EpisodeMetrics, GreedyDeadline, PhaseMethod, Planner, PlannerConfig,
    Policy, RandomWalk, RisUavEnv, Stationary, TrajectoryConfig, TrajectoryView, UavAction,
    run_episode, upper_bound,
};
use ris_uav_ppo::{Agent, AgentPolicy, ControllerPolicy};
use ris_uav_scenario::{ScenarioConfig, SweepSpec};
use serde::{Deserialize, Serialize};

use crate::convergence::{TrainingCurve, TrainingRow};
use crate::shard::selected;
use crate::training::{train_agent, train_controller_agent};
use crate::{ExperimentError, Method, Progress, Runner, Shard, TrainingConfig, io};

/// Largest grid (methods × points × seeds) an experiment may ask for.
pub const MAX_CELLS: u64 = 100_000_000;

/// The test scenarios: seeds `first .. first + count`. Held out from training
/// (the training environments draw their seeds from SplitMix64 streams of the
/// agent's seed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRange {
    /// First seed.
    pub first: u64,
    /// Number of scenarios (the paper: 500).
    pub count: u64,
}

/// First test seed of the presets (the PPO example's held-out range).
pub const TEST_SEED_BASE: u64 = 1_000_000;

/// One sweep figure's experiment: every method at every point on the same test
/// scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepExperiment {
    /// The sweep (parameter, values, base preset).
    pub sweep: SweepSpec,
    /// The methods, in plotting order.
    pub methods: Vec<Method>,
    /// The test scenarios of every (method, point).
    pub test_seeds: SeedRange,
    /// How the DRL agents are trained (one per point and training seed, see
    /// [`TrainingConfig`]).
    pub training: TrainingConfig,
    /// The planner's budget for [`Method::PlannerBcd`].
    #[serde(default)]
    pub planner: PlannerConfig,
}

/// One line of the grid: a method and, for a DRL method, one of its training
/// seeds (each trains its own agents).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arm {
    /// The method.
    pub method: Method,
    /// The agents' training seed (`None` for a method without training).
    pub training_seed: Option<u64>,
}

/// One cell of the grid: an arm at a sweep point on one test scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// The method.
    pub method: Method,
    /// The agent's training seed (DRL methods only).
    pub training_seed: Option<u64>,
    /// Index of the sweep point.
    pub point: usize,
    /// The test scenario's seed.
    pub seed: u64,
}

/// One episode's result with what produced it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeRecord {
    /// The method.
    pub method: Method,
    /// The agent's training seed (DRL methods only).
    #[serde(default)]
    pub training_seed: Option<u64>,
    /// The swept parameter's value at this point.
    pub value: f64,
    /// The test scenario's seed.
    pub seed: u64,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
}

/// Header of `episodes.csv`.
pub const EPISODES_CSV_HEADER: &str = "method,training_seed,value,seed,slots,devices,served,served_share,bits_received,bits_served,energy_j,distance_m,energy_efficiency_bits_per_kj,total_reward";

/// The records of a run (all of the grid, or one shard) and the experiment that
/// produced them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepResult {
    /// The experiment.
    pub experiment: SweepExperiment,
    /// The shard computed (`None`: the whole grid, or a merge of all shards).
    pub shard: Option<Shard>,
    /// One record per computed cell, in grid order.
    pub records: Vec<EpisodeRecord>,
    /// The training curves of the DRL + BCD agents (the paper's formulation
    /// and ours) this run trained, in arm then point order: Fig. 3's data.
    #[serde(default)]
    pub curves: Vec<TrainingCurve>,
}

/// The methods whose training curves a sweep keeps (Fig. 3's lines).
pub const CURVE_METHODS: [Method; 2] = [Method::DrlBcd, Method::DrlBcdOurs];

/// File names of a sweep's results inside its directory.
pub const EPISODES_JSON: &str = "episodes.json";
/// See [`EPISODES_JSON`].
pub const EPISODES_CSV: &str = "episodes.csv";

impl SweepExperiment {
    /// Checks the methods (non-empty, no repeats), the seeds, the training config
    /// and every sweep point; returns the points' configs.
    pub fn validate(&self) -> Result<Vec<(f64, ScenarioConfig)>, ExperimentError> {
        if self.methods.is_empty() {
            return Err(ExperimentError::Invalid {
                field: "methods",
                value: "[]".into(),
                expected: "at least one method",
            });
        }
        for (k, m) in self.methods.iter().enumerate() {
            if self.methods[..k].contains(m) {
                return Err(ExperimentError::Invalid {
                    field: "methods",
                    value: m.name().into(),
                    expected: "each method once",
                });
            }
        }
        if self.test_seeds.count == 0
            || self
                .test_seeds
                .first
                .checked_add(self.test_seeds.count)
                .is_none()
        {
            return Err(ExperimentError::Invalid {
                field: "test_seeds.count",
                value: self.test_seeds.count.to_string(),
                expected: "at least 1, and first + count must fit in u64",
            });
        }
        self.training.validate()?;
        // The grid is enumerated: keep it to what a run could ever finish.
        let cells = (self.arms().len() as u64)
            .checked_mul(self.sweep.values.len() as u64)
            .and_then(|c| c.checked_mul(self.test_seeds.count));
        if cells.is_none_or(|c| c > MAX_CELLS) {
            return Err(ExperimentError::Invalid {
                field: "test_seeds.count",
                value: self.test_seeds.count.to_string(),
                expected: "arms x points x seeds at most 100,000,000 cells",
            });
        }
        Ok(self.sweep.points()?)
    }

    /// The grid's arms in order: the methods, a DRL method once per training
    /// seed.
    pub fn arms(&self) -> Vec<Arm> {
        let mut arms = Vec::new();
        for &method in &self.methods {
            if method.is_drl() {
                arms.extend(self.training.seeds.iter().map(|&s| Arm {
                    method,
                    training_seed: Some(s),
                }));
            } else {
                arms.push(Arm {
                    method,
                    training_seed: None,
                });
            }
        }
        arms
    }

    /// Number of cells: arms × points × seeds (bounded by [`MAX_CELLS`] once
    /// validated).
    pub fn grid_len(&self) -> usize {
        self.arms().len() * self.sweep.values.len() * self.test_seeds.count as usize
    }

    /// Cell `index` of the grid, ordered arm-major, then point, then seed.
    pub fn cell(&self, index: usize) -> Cell {
        self.cell_in(&self.arms(), index)
    }

    /// [`cell`](Self::cell) with the arms computed once.
    fn cell_in(&self, arms: &[Arm], index: usize) -> Cell {
        let seeds = self.test_seeds.count as usize;
        let points = self.sweep.values.len();
        let arm = arms[index / (points * seeds)];
        Cell {
            method: arm.method,
            training_seed: arm.training_seed,
            point: index / seeds % points,
            seed: self.test_seeds.first + (index % seeds) as u64,
        }
    }

    /// The grid index of a record, if it belongs to this experiment.
    fn index_of(&self, arms: &[Arm], r: &EpisodeRecord) -> Option<usize> {
        let m = arms
            .iter()
            .position(|a| a.method == r.method && a.training_seed == r.training_seed)?;
        let p = self.sweep.values.iter().position(|&v| v == r.value)?;
        let s = r.seed.checked_sub(self.test_seeds.first)?;
        (s < self.test_seeds.count).then_some(())?;
        let seeds = self.test_seeds.count as usize;
        Some((m * self.sweep.values.len() + p) * seeds + s as usize)
    }

    /// Computes the cells of `shard` (all cells for `None`): trains the agents
    /// these cells need (in parallel), then plays every episode (in parallel over
    /// scenarios). The result is the same for any `runner.threads`.
    pub fn run(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
    ) -> Result<SweepResult, ExperimentError> {
        self.run_with(shard, runner, &AgentCache::default())
    }

    /// [`run`](Self::run), taking the agents `cache` already holds (the base
    /// point appears in every sweep of a reproduction) and leaving the ones it
    /// trains there. Training is deterministic, so the result is the same as
    /// without a cache.
    pub fn run_with(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
        cache: &AgentCache,
    ) -> Result<SweepResult, ExperimentError> {
        self.run_inner(shard, runner, cache, None)
    }

    /// [`run_with`](Self::run_with), recording finished work units and
    /// training curves in `progress` as it goes and taking from it what an
    /// interrupted run of the same experiment and shard finished (see
    /// [`Progress`]): only the unfinished units are played, and only the
    /// agents they need are trained. The result equals an uninterrupted
    /// run's, bit for bit.
    pub fn run_resumable(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
        cache: &AgentCache,
        progress: &Progress,
    ) -> Result<SweepResult, ExperimentError> {
        self.run_inner(shard, runner, cache, Some(progress))
    }

    fn run_inner(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
        cache: &AgentCache,
        progress: Option<&Progress>,
    ) -> Result<SweepResult, ExperimentError> {
        let points = self.validate()?;
        let arms = self.arms();
        let cells: Vec<Cell> = selected(shard, self.grid_len())
            .map(|i| self.cell_in(&arms, i))
            .collect();

        // The agents this slice needs, keyed by what they are trained on, in
        // first-use order.
        let mut keys: BTreeMap<String, usize> = BTreeMap::new();
        let mut jobs: Vec<(String, AgentJob)> = Vec::new();
        let mut agent_of: BTreeMap<(Method, Option<u64>, usize), usize> = BTreeMap::new();
        for c in cells.iter().filter(|c| c.method.is_drl()) {
            let at = (c.method, c.training_seed, c.point);
            if agent_of.contains_key(&at) {
                continue;
            }
            let seed = c.training_seed.unwrap_or(self.training.ppo.seed);
            let job = if c.method == Method::DrlBcdOurs {
                AgentJob::Controller {
                    world: points[c.point].1.clone(),
                    seed,
                }
            } else {
                let (world, phases) = self
                    .training
                    .agent_world(&points[c.point].1, c.method.phases());
                AgentJob::Paper {
                    world,
                    phases,
                    seed,
                }
            };
            let key = serde_json::to_string(&(&job, &self.training))
                .map_err(|e| ExperimentError::Runtime(e.to_string()))?;
            let next = jobs.len();
            let index = *keys.entry(key.clone()).or_insert_with(|| {
                jobs.push((key, job));
                next
            });
            agent_of.insert(at, index);
        }

        // Work units of at most UNIT consecutive seeds of one (arm, point),
        // and what an interrupted run already finished.
        const UNIT: usize = 8;
        let mut units: Vec<WorkUnit> = Vec::new();
        for c in &cells {
            match units.last_mut() {
                Some(u)
                    if u.method == c.method
                        && u.training_seed == c.training_seed
                        && u.point == c.point
                        && u.seeds.len() < UNIT =>
                {
                    u.seeds.push(c.seed)
                }
                _ => units.push(WorkUnit {
                    method: c.method,
                    training_seed: c.training_seed,
                    point: c.point,
                    seeds: vec![c.seed],
                    agent: None,
                }),
            }
        }
        let agent_index = |u: &WorkUnit| agent_of.get(&(u.method, u.training_seed, u.point));
        let mut finished: Vec<Option<Vec<EpisodeRecord>>> = match progress {
            Some(p) => (0..units.len())
                .map(|i| p.unit(i))
                .collect::<Result<_, _>>()?,
            None => vec![None; units.len()],
        };
        let recorded: Vec<Option<Vec<TrainingRow>>> = match progress {
            Some(p) => (0..jobs.len())
                .map(|j| p.curve(j))
                .collect::<Result<_, _>>()?,
            None => vec![None; jobs.len()],
        };
        // An agent is needed by an unfinished unit, or for a curve of Fig. 3
        // that no earlier run recorded.
        let mut needed = vec![false; jobs.len()];
        for (u, done) in units.iter().zip(&finished) {
            if let (None, Some(&j)) = (done, agent_index(u)) {
                needed[j] = true;
            }
        }
        for (&(method, _, _), &j) in &agent_of {
            if CURVE_METHODS.contains(&method) && recorded[j].is_none() {
                needed[j] = true;
            }
        }

        let pool = runner.pool()?;
        let missing: Vec<&(String, AgentJob)> = jobs
            .iter()
            .zip(&needed)
            .filter(|((k, _), need)| **need && !cache.contains(k))
            .map(|(job, _)| job)
            .collect();
        let episodes: usize = units
            .iter()
            .zip(&finished)
            .filter(|(_, done)| done.is_none())
            .map(|(u, _)| u.seeds.len())
            .sum();
        let bar = runner.progress((missing.len() + episodes) as u64, "sweep");
        bar.set_message(format!(
            "{} agents to train, then {episodes} episodes",
            missing.len(),
        ));
        let fresh: Vec<(Trained, Vec<TrainingRow>)> = pool.install(|| {
            missing
                .par_iter()
                .map(|(_, job)| {
                    let t = job.train(&self.training);
                    bar.inc(1);
                    t
                })
                .collect::<Result<_, _>>()
        })?;
        for ((key, _), agent) in missing.into_iter().zip(fresh) {
            cache.insert(key.clone(), agent);
        }
        let mut trained: Vec<Option<(Trained, Vec<TrainingRow>)>> = Vec::new();
        for (j, ((key, _), &need)) in jobs.iter().zip(&needed).enumerate() {
            let agent = if need { Some(cache.get(key)?) } else { None };
            if let (Some(p), Some((_, rows)), None) = (progress, &agent, &recorded[j]) {
                p.finish_curve(j, rows)?;
            }
            trained.push(agent);
        }

        // Play the unfinished units, each with its own agent copy.
        for (u, done) in units.iter_mut().zip(&finished) {
            if let (None, Some(&j)) = (done, agent_index(u)) {
                let (agent, _) = trained[j].as_ref().ok_or_else(|| {
                    ExperimentError::Runtime("a needed agent was not trained".into())
                })?;
                u.agent = Some(agent.try_clone()?);
            }
        }
        let trajectory = self.training.controller.trajectory;
        let todo: Vec<(usize, WorkUnit)> = units
            .into_iter()
            .enumerate()
            .filter(|(i, _)| finished[*i].is_none())
            .collect();
        let played: Vec<(usize, Vec<EpisodeRecord>)> = pool.install(|| {
            todo.into_par_iter()
                .map(|(i, u)| {
                    let (value, config) = &points[u.point];
                    let out = play(
                        u.method,
                        config,
                        &u.seeds,
                        u.agent,
                        (self.planner, trajectory),
                        &bar,
                    )?;
                    let records: Vec<EpisodeRecord> = out
                        .into_iter()
                        .zip(u.seeds)
                        .map(|(metrics, seed)| EpisodeRecord {
                            method: u.method,
                            training_seed: u.training_seed,
                            value: *value,
                            seed,
                            metrics,
                        })
                        .collect();
                    if let Some(p) = progress {
                        p.finish_unit(i, &records)?;
                    }
                    Ok((i, records))
                })
                .collect::<Result<_, ExperimentError>>()
        })?;
        bar.finish_and_clear();
        for (i, records) in played {
            finished[i] = Some(records);
        }
        // The curves of Fig. 3's methods, in arm then point order (the map's
        // order is the arms' only through this sort).
        let mut curves: Vec<(usize, TrainingCurve)> = Vec::new();
        for (&(method, training_seed, point), &j) in &agent_of {
            if !CURVE_METHODS.contains(&method) {
                continue;
            }
            let rows = match (&trained[j], &recorded[j]) {
                (Some((_, rows)), _) | (None, Some(rows)) => rows.clone(),
                (None, None) => {
                    return Err(ExperimentError::Runtime(
                        "a training curve went missing".into(),
                    ));
                }
            };
            let curve = TrainingCurve {
                method,
                training_seed,
                value: points[point].0,
                rows,
            };
            curves.push((self.curve_rank(&arms, &curve).unwrap_or(usize::MAX), curve));
        }
        curves.sort_by_key(|c| c.0);
        Ok(SweepResult {
            experiment: self.clone(),
            shard,
            records: finished.into_iter().flatten().flatten().collect(),
            curves: curves.into_iter().map(|c| c.1).collect(),
        })
    }

    /// Where curve `c` sits in the canonical order (arm, then point).
    fn curve_rank(&self, arms: &[Arm], c: &TrainingCurve) -> Option<usize> {
        let arm = arms
            .iter()
            .position(|a| a.method == c.method && a.training_seed == c.training_seed)?;
        let point = self.sweep.values.iter().position(|&v| v == c.value)?;
        Some(arm * self.sweep.values.len() + point)
    }
}

/// What one agent is trained on.
#[derive(Debug, Clone, Serialize)]
enum AgentJob {
    /// The paper's formulation ([`train_agent`]).
    Paper {
        world: ScenarioConfig,
        phases: PhaseMethod,
        seed: u64,
    },
    /// The learned controller ([`train_controller_agent`]).
    Controller { world: ScenarioConfig, seed: u64 },
}

impl AgentJob {
    fn train(
        &self,
        training: &TrainingConfig,
    ) -> Result<(Trained, Vec<TrainingRow>), ExperimentError> {
        let (agent, log) = match self {
            AgentJob::Paper {
                world,
                phases,
                seed,
            } => {
                let t = train_agent(world, *phases, training, *seed)?;
                (Trained::Paper(t.agent), t.log)
            }
            AgentJob::Controller { world, seed } => {
                let t = train_controller_agent(world, training, *seed)?;
                (Trained::Controller(t.agent), t.log)
            }
        };
        Ok((agent, log.iter().map(TrainingRow::from).collect()))
    }
}

/// Agents trained by earlier sweeps of one process, keyed by what they were
/// trained on (world, phase method, formulation, seed and the training
/// config), with their training curves.
#[derive(Debug, Default)]
pub struct AgentCache {
    agents: std::sync::Mutex<BTreeMap<String, (Trained, Vec<TrainingRow>)>>,
}

impl AgentCache {
    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, (Trained, Vec<TrainingRow>)>> {
        // A panic elsewhere cannot leave a half-written entry: insertions are
        // single map operations.
        self.agents
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn contains(&self, key: &str) -> bool {
        self.lock().contains_key(key)
    }

    fn insert(&self, key: String, agent: (Trained, Vec<TrainingRow>)) {
        self.lock().insert(key, agent);
    }

    /// A copy of the agent of `key` (present: inserted before).
    fn get(&self, key: &str) -> Result<(Trained, Vec<TrainingRow>), ExperimentError> {
        let map = self.lock();
        let (agent, log) = map.get(key).ok_or_else(|| {
            ExperimentError::Runtime("an agent went missing from the cache".into())
        })?;
        Ok((agent.try_clone()?, log.clone()))
    }
}

/// A trained agent of either formulation.
#[derive(Debug)]
enum Trained {
    /// Acts in the paper's MDP.
    Paper(Agent<UavAction>),
    /// Acts in the trajectory formulation (the learned controller).
    Controller(Agent<usize>),
}

impl Trained {
    fn try_clone(&self) -> Result<Trained, ExperimentError> {
        Ok(match self {
            Trained::Paper(a) => Trained::Paper(a.try_clone()?),
            Trained::Controller(a) => Trained::Controller(a.try_clone()?),
        })
    }
}

/// Consecutive seeds of one (arm, point), with the agent copy they play.
struct WorkUnit {
    method: Method,
    training_seed: Option<u64>,
    point: usize,
    seeds: Vec<u64>,
    agent: Option<Trained>,
}

/// Plays `method` on the test scenarios `seeds` of the world `config`.
fn play(
    method: Method,
    config: &ScenarioConfig,
    seeds: &[u64],
    agent: Option<Trained>,
    (planner, trajectory): (PlannerConfig, TrajectoryConfig),
    bar: &indicatif::ProgressBar,
) -> Result<Vec<EpisodeMetrics>, ExperimentError> {
    let env_config = EnvConfig {
        phases: method.phases(),
        ..EnvConfig::default()
    };
    let mut env = RisUavEnv::new(config.clone(), env_config)?;
    let m = config.ris.elements as usize;
    if method == Method::UpperBound {
        // Only the served devices have a bound; the other metrics stay 0.
        let mut obs = vec![0.0; env.observation_len()];
        return seeds
            .iter()
            .map(|&s| {
                env.reset(s, &mut obs)?;
                let served = upper_bound(&env)?.served;
                bar.inc(1);
                let devices = env.scenario().devices.len() as u32;
                Ok(EpisodeMetrics {
                    slots: env.scenario().config.time.horizon_slots,
                    devices,
                    served,
                    served_share: f64::from(served) / f64::from(devices.max(1)),
                    bits_received: 0.0,
                    bits_served: 0.0,
                    energy_j: 0.0,
                    distance_m: 0.0,
                    energy_efficiency_bits_per_kj: 0.0,
                    mean_aoi_slots: 0.0,
                    peak_aoi_slots: 0,
                    total_reward: f64::from(served),
                })
            })
            .collect();
    }
    let mut policy: Box<dyn Policy> = match (method, agent) {
        (Method::RandomWalkBcd, _) => Box::new(RandomWalk::new(m)?),
        (Method::StationaryBcd, _) => Box::new(Stationary::new(m)?),
        (Method::GreedyDeadlineBcd, _) => Box::new(GreedyDeadline::new(m)?),
        (Method::PlannerBcd, _) => Box::new(Planner::new(planner)?),
        (_, Some(Trained::Paper(agent))) => Box::new(AgentPolicy::new(agent, true)),
        (_, Some(Trained::Controller(agent))) => Box::new(ControllerPolicy::new(
            agent,
            TrajectoryView::new(trajectory, m)?,
            true,
        )?),
        (_, None) => {
            return Err(ExperimentError::Runtime(format!(
                "no agent for {}",
                method.name()
            )));
        }
    };
    seeds
        .iter()
        .map(|&s| {
            let metrics = run_episode(&mut env, policy.as_mut(), s)?;
            bar.inc(1);
            Ok(metrics)
        })
        .collect()
}

impl SweepResult {
    /// The records as CSV ([`EPISODES_CSV_HEADER`]), one line per episode.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(EPISODES_CSV_HEADER);
        out.push('\n');
        for r in &self.records {
            let m = &r.metrics;
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.method.name(),
                r.training_seed.map(|s| s.to_string()).unwrap_or_default(),
                r.value,
                r.seed,
                m.slots,
                m.devices,
                m.served,
                m.served_share,
                m.bits_received,
                m.bits_served,
                m.energy_j,
                m.distance_m,
                m.energy_efficiency_bits_per_kj,
                m.total_reward
            );
        }
        out
    }

    /// Writes `episodes.json` (experiment, shard and records) and
    /// `episodes.csv` into `dir` (created if missing).
    pub fn write(&self, dir: &Path) -> Result<(), ExperimentError> {
        io::create_dir(dir)?;
        io::write_json(&dir.join(EPISODES_JSON), self)?;
        io::write_text(&dir.join(EPISODES_CSV), &self.to_csv())
    }

    /// Reads the `episodes.json` of `dir`.
    pub fn read(dir: &Path) -> Result<SweepResult, ExperimentError> {
        io::read_json(&dir.join(EPISODES_JSON))
    }

    /// Combines shards of one experiment into the result of the unsharded run:
    /// the experiments must be equal and the records must cover every cell of the
    /// grid exactly once.
    pub fn merge(parts: Vec<SweepResult>) -> Result<SweepResult, ExperimentError> {
        let mut parts = parts.into_iter();
        let first = parts.next().ok_or_else(|| ExperimentError::Merge {
            reason: "no results given".into(),
        })?;
        let experiment = first.experiment.clone();
        // Read back from files: check it before sizing anything by it.
        experiment.validate()?;
        let arms = experiment.arms();
        let len = experiment.grid_len();
        let mut slots: Vec<Option<EpisodeRecord>> = vec![None; len];
        let mut curves: BTreeMap<usize, TrainingCurve> = BTreeMap::new();
        for part in std::iter::once(first).chain(parts) {
            if part.experiment != experiment {
                return Err(ExperimentError::Merge {
                    reason: "the shards come from different experiment configs".into(),
                });
            }
            for c in part.curves {
                let rank =
                    experiment
                        .curve_rank(&arms, &c)
                        .ok_or_else(|| ExperimentError::Merge {
                            reason: format!(
                                "a training curve ({}, {}) is outside the grid",
                                c.method.name(),
                                c.value
                            ),
                        })?;
                // Two shards that needed one agent trained the same one.
                if curves.get(&rank).is_some_and(|old| *old != c) {
                    return Err(ExperimentError::Merge {
                        reason: format!(
                            "two shards hold different training curves for ({}, {})",
                            c.method.name(),
                            c.value
                        ),
                    });
                }
                curves.insert(rank, c);
            }
            for r in part.records {
                let i = experiment
                    .index_of(&arms, &r)
                    .ok_or_else(|| ExperimentError::Merge {
                        reason: format!(
                            "record ({}, {}, seed {}) is outside the grid",
                            r.method.name(),
                            r.value,
                            r.seed
                        ),
                    })?;
                if slots[i].replace(r).is_some() {
                    return Err(ExperimentError::Merge {
                        reason: format!(
                            "cell ({}, {}, seed {}) appears twice",
                            r.method.name(),
                            r.value,
                            r.seed
                        ),
                    });
                }
            }
        }
        let missing = slots.iter().filter(|s| s.is_none()).count();
        if missing > 0 {
            return Err(ExperimentError::Merge {
                reason: format!("{missing} of {len} cells are missing (is a shard absent?)"),
            });
        }
        let expected = arms
            .iter()
            .filter(|a| CURVE_METHODS.contains(&a.method))
            .count()
            * experiment.sweep.values.len();
        if curves.len() != expected {
            return Err(ExperimentError::Merge {
                reason: format!("{} of {expected} training curves are present", curves.len()),
            });
        }
        Ok(SweepResult {
            experiment,
            shard: None,
            records: slots.into_iter().flatten().collect(),
            curves: curves.into_values().collect(),
        })
    }
}
