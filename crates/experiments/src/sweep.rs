//! [`SweepExperiment`]: methods × sweep points × seeded test scenarios, the
//! data of Figs. 5-8.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use rayon::prelude::*;
use ris_uav_env::{
    EnvConfig, Environment, EpisodeMetrics, GreedyDeadline, PhaseMethod, Planner, PlannerConfig,
    Policy, RandomWalk, RisUavEnv, Stationary, UavAction, run_episode, upper_bound,
};
use ris_uav_ppo::{Agent, AgentPolicy};
use ris_uav_scenario::{ScenarioConfig, SweepSpec};
use serde::{Deserialize, Serialize};

use crate::shard::selected;
use crate::training::train_agent;
use crate::{ExperimentError, Method, Runner, Shard, TrainingConfig, io};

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
    /// How the DRL agents are trained (one per point, see [`TrainingConfig`]).
    pub training: TrainingConfig,
    /// The planner's budget for [`Method::PlannerBcd`].
    #[serde(default)]
    pub planner: PlannerConfig,
}

/// One cell of the grid: a method at a sweep point on one test scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell {
    /// The method.
    pub method: Method,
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
    /// The swept parameter's value at this point.
    pub value: f64,
    /// The test scenario's seed.
    pub seed: u64,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
}

/// Header of `episodes.csv`.
pub const EPISODES_CSV_HEADER: &str = "method,value,seed,slots,devices,served,served_share,bits_received,bits_served,energy_j,distance_m,energy_efficiency_bits_per_kj,total_reward";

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
}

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
        // The grid is enumerated: keep it to what a run could ever finish.
        let cells = (self.methods.len() as u64)
            .checked_mul(self.sweep.values.len() as u64)
            .and_then(|c| c.checked_mul(self.test_seeds.count));
        if cells.is_none_or(|c| c > MAX_CELLS) {
            return Err(ExperimentError::Invalid {
                field: "test_seeds.count",
                value: self.test_seeds.count.to_string(),
                expected: "methods x points x seeds at most 100,000,000 cells",
            });
        }
        self.training.validate()?;
        Ok(self.sweep.points()?)
    }

    /// Number of cells: methods × points × seeds (bounded by [`MAX_CELLS`] once
    /// validated).
    pub fn grid_len(&self) -> usize {
        self.methods.len() * self.sweep.values.len() * self.test_seeds.count as usize
    }

    /// Cell `index` of the grid, ordered method-major, then point, then seed.
    pub fn cell(&self, index: usize) -> Cell {
        let seeds = self.test_seeds.count as usize;
        let points = self.sweep.values.len();
        Cell {
            method: self.methods[index / (points * seeds)],
            point: index / seeds % points,
            seed: self.test_seeds.first + (index % seeds) as u64,
        }
    }

    /// The grid index of a record, if it belongs to this experiment.
    fn index_of(&self, r: &EpisodeRecord) -> Option<usize> {
        let m = self.methods.iter().position(|&m| m == r.method)?;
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
        let points = self.validate()?;
        let cells: Vec<Cell> = selected(shard, self.grid_len())
            .map(|i| self.cell(i))
            .collect();

        // The agents this slice needs, keyed by their world, in first-use order.
        let mut keys: BTreeMap<String, usize> = BTreeMap::new();
        let mut jobs: Vec<(ScenarioConfig, PhaseMethod)> = Vec::new();
        let mut agent_of: BTreeMap<(Method, usize), usize> = BTreeMap::new();
        for c in cells.iter().filter(|c| c.method.is_drl()) {
            if agent_of.contains_key(&(c.method, c.point)) {
                continue;
            }
            let world = self
                .training
                .agent_world(&points[c.point].1, c.method.phases());
            let key = serde_json::to_string(&world)
                .map_err(|e| ExperimentError::Runtime(e.to_string()))?;
            let next = jobs.len();
            let job = *keys.entry(key).or_insert_with(|| {
                jobs.push(world);
                next
            });
            agent_of.insert((c.method, c.point), job);
        }

        let pool = runner.pool()?;
        let bar = runner.progress((jobs.len() + cells.len()) as u64, "sweep");
        bar.set_message(format!(
            "{} agents to train, then {} episodes",
            jobs.len(),
            cells.len()
        ));
        let seed = self.training.ppo.seed;
        let agents: Vec<Agent<UavAction>> = pool.install(|| {
            jobs.par_iter()
                .map(|(world, phases)| {
                    let a = train_agent(world, *phases, &self.training, seed).map(|t| t.agent);
                    bar.inc(1);
                    a
                })
                .collect::<Result<_, _>>()
        })?;

        // Work units of at most UNIT consecutive seeds of one (method, point),
        // each with its own agent copy.
        const UNIT: usize = 8;
        let mut units: Vec<WorkUnit> = Vec::new();
        for c in &cells {
            match units.last_mut() {
                Some((m, p, seeds, _)) if *m == c.method && *p == c.point && seeds.len() < UNIT => {
                    seeds.push(c.seed)
                }
                _ => {
                    let agent = match agent_of.get(&(c.method, c.point)) {
                        Some(&j) => Some(agents[j].try_clone()?),
                        None => None,
                    };
                    units.push((c.method, c.point, vec![c.seed], agent));
                }
            }
        }
        let records: Vec<Vec<EpisodeRecord>> = pool.install(|| {
            units
                .into_par_iter()
                .map(|(method, point, seeds, agent)| {
                    let (value, config) = &points[point];
                    let out = play(method, config, &seeds, agent, self.planner, &bar)?;
                    Ok(out
                        .into_iter()
                        .zip(seeds)
                        .map(|(metrics, seed)| EpisodeRecord {
                            method,
                            value: *value,
                            seed,
                            metrics,
                        })
                        .collect())
                })
                .collect::<Result<_, ExperimentError>>()
        })?;
        bar.finish_and_clear();
        Ok(SweepResult {
            experiment: self.clone(),
            shard,
            records: records.into_iter().flatten().collect(),
        })
    }
}

/// Consecutive seeds of one (method, point), with the agent copy they play.
type WorkUnit = (Method, usize, Vec<u64>, Option<Agent<UavAction>>);

/// Plays `method` on the test scenarios `seeds` of the world `config`.
fn play(
    method: Method,
    config: &ScenarioConfig,
    seeds: &[u64],
    agent: Option<Agent<UavAction>>,
    planner: PlannerConfig,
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
        (_, Some(agent)) => Box::new(AgentPolicy::new(agent, true)),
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
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.method.name(),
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
        let len = experiment.grid_len();
        let mut slots: Vec<Option<EpisodeRecord>> = vec![None; len];
        for part in std::iter::once(first).chain(parts) {
            if part.experiment != experiment {
                return Err(ExperimentError::Merge {
                    reason: "the shards come from different experiment configs".into(),
                });
            }
            for r in part.records {
                let i = experiment
                    .index_of(&r)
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
        Ok(SweepResult {
            experiment,
            shard: None,
            records: slots.into_iter().flatten().collect(),
        })
    }
}
