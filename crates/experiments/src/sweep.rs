//! [`SweepExperiment`]: methods × sweep points × seeded test scenarios, the
//! data of Figs. 5-8. A run ([`Sweep`]) goes through four stages: plan the
//! slice's work units and agents, train the agents, play the units, collect
//! the records and curves.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use indicatif::ProgressBar;
use rayon::ThreadPool;
use rayon::prelude::*;
use ris_uav_env::{EnvConfig, FleetMetrics, ObjectiveKind, RisUavEnv};
use ris_uav_plan::PlannerConfig;
use ris_uav_scenario::{ScenarioConfig, SweepSpec};
use serde::{Deserialize, Serialize};

use crate::agents::{AgentCache, AgentJob, Trained};
use crate::record::{CURVE_METHODS, EpisodeRecord, MethodName, TrainingCurve, TrainingRow};
use crate::shard::selected;
use crate::spec::{MethodSpec, SweepAgent, SweepMethod, SweepPoint};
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
    /// The built-in methods, in plotting order (a user's own methods join
    /// them through [`with_methods`](Self::with_methods)).
    pub methods: Vec<Method>,
    /// The test scenarios of every (method, point).
    pub test_seeds: SeedRange,
    /// How the DRL agents are trained (one per point and training seed, see
    /// [`TrainingConfig`]).
    pub training: TrainingConfig,
    /// The planner's budget for [`Method::PlannerBcd`].
    #[serde(default)]
    pub planner: PlannerConfig,
    /// The reward every method plays under, and the multi-UAV controller
    /// trains on (the paper's served devices by default; absent from files
    /// then). The paper's DRL agents and the single-UAV controller train on
    /// served devices only, so a sweep of another objective refuses them.
    #[serde(default, skip_serializing_if = "is_served")]
    pub objective: ObjectiveKind,
}

/// Whether `o` is the paper's objective (the default, left out of files).
fn is_served(o: &ObjectiveKind) -> bool {
    *o == ObjectiveKind::Served
}

/// One line of the grid: a method and, for a trained method, one of its
/// training seeds (each trains its own agents).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Arm {
    /// The method.
    pub method: MethodName,
    /// The agents' training seed (`None` for a method without training).
    pub training_seed: Option<u64>,
}

/// One cell of the grid: an arm at a sweep point on one test scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cell {
    /// The method.
    pub method: MethodName,
    /// The agent's training seed (trained methods only).
    pub training_seed: Option<u64>,
    /// Index of the sweep point.
    pub point: usize,
    /// The test scenario's seed.
    pub seed: u64,
}

/// Header of `episodes.csv`.
pub const EPISODES_CSV_HEADER: &str = "method,training_seed,value,seed,slots,devices,served,served_share,bits_received,bits_served,energy_j,distance_m,energy_efficiency_bits_per_kj,total_reward";

/// The columns `episodes.csv` appends to [`EPISODES_CSV_HEADER`] for a
/// sweep with [fleet columns](SweepExperiment::has_fleet_columns): the Age
/// of Information and what the fleet did (`min_separation_m` is empty for
/// one UAV).
pub const FLEET_CSV_COLUMNS: &str =
    "mean_aoi_slots,peak_aoi_slots,uavs,min_separation_m,blocked_moves,separation_violations";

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
    /// The user's methods the sweep played after the experiment's built-in
    /// ones ([`SweepExperiment::with_methods`]), so that the result is read,
    /// summarised and merged without their code. Absent from the file when
    /// empty, so that a built-in sweep's file is what it always was.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extra_methods: Vec<MethodSpec>,
}

/// File names of a sweep's results inside its directory.
pub const EPISODES_JSON: &str = "episodes.json";
/// See [`EPISODES_JSON`].
pub const EPISODES_CSV: &str = "episodes.csv";

/// Most consecutive test seeds of one (arm, point) in a work unit: the unit
/// of parallel play and of the progress a resumed run takes up.
const UNIT: usize = 8;

/// The arms of the methods `specs`, in order, each with its method's index:
/// a trained method once per training seed of `seeds`.
fn arms_of<'s>(
    specs: impl IntoIterator<Item = &'s MethodSpec>,
    seeds: &[u64],
) -> Vec<(usize, Arm)> {
    let mut arms = Vec::new();
    for (k, spec) in specs.into_iter().enumerate() {
        let arm = |training_seed| {
            (
                k,
                Arm {
                    method: spec.name.clone(),
                    training_seed,
                },
            )
        };
        if spec.is_trained() {
            arms.extend(seeds.iter().map(|&s| arm(Some(s))));
        } else {
            arms.push(arm(None));
        }
    }
    arms
}

impl SweepExperiment {
    /// Checks the methods (non-empty, no repeats), the seeds, the training config
    /// and every sweep point; returns the points' configs.
    pub fn validate(&self) -> Result<Vec<(f64, ScenarioConfig)>, ExperimentError> {
        self.validate_with(&[])
    }

    /// [`validate`](Self::validate) for a sweep that also plays the user's
    /// methods `extra`: each spec valid, its name no built-in method's and
    /// given once.
    fn validate_with(
        &self,
        extra: &[MethodSpec],
    ) -> Result<Vec<(f64, ScenarioConfig)>, ExperimentError> {
        if self.methods.is_empty() && extra.is_empty() {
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
        for (k, spec) in extra.iter().enumerate() {
            spec.validate()?;
            // Records and files tell methods apart by name alone.
            if spec.name.builtin().is_some() {
                return Err(ExperimentError::Invalid {
                    field: "method.name",
                    value: spec.name.to_string(),
                    expected: "a name no built-in method has (a built-in method goes in `methods`)",
                });
            }
            if extra[..k].iter().any(|s| s.name == spec.name) {
                return Err(ExperimentError::Invalid {
                    field: "methods",
                    value: spec.name.to_string(),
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
        if self.objective != ObjectiveKind::Served {
            let specs = self.specs().into_iter().chain(extra.iter().cloned());
            if let Some(s) = specs.into_iter().find(|s| {
                matches!(
                    s.agent,
                    Some(crate::AgentKind::Paper | crate::AgentKind::Controller)
                )
            }) {
                return Err(ExperimentError::Invalid {
                    field: "methods",
                    value: s.name.to_string(),
                    expected: "methods without single-UAV agents (they train on served devices) under another objective",
                });
            }
        }
        // The grid is enumerated: keep it to what a run could ever finish.
        let specs = self.specs().into_iter().chain(extra.iter().cloned());
        let arms = specs
            .map(|s| {
                if s.is_trained() {
                    self.training.seeds.len()
                } else {
                    1
                }
            })
            .sum::<usize>();
        let cells = (arms as u64)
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

    /// Whether the sweep's records carry the AoI and the fleet's metrics
    /// and `episodes.csv` their columns ([`FLEET_CSV_COLUMNS`]): a sweep of
    /// a fleet parameter, of another objective, or whose base world has
    /// more than the paper's single UAV. The paper's sweeps have none, so
    /// their files are as they always were.
    pub fn has_fleet_columns(&self) -> bool {
        use ris_uav_scenario::SweepParameter;
        let fleet_parameter = |p: SweepParameter| {
            matches!(p, SweepParameter::FleetUavs | SweepParameter::MinSeparation)
        };
        self.objective != ObjectiveKind::Served
            || fleet_parameter(self.sweep.parameter)
            || self.sweep.set.iter().any(|s| fleet_parameter(s.parameter))
            || self.sweep.base_config().is_ok_and(|c| !c.fleet.is_single())
    }

    /// The specs of the built-in methods, in order.
    fn specs(&self) -> Vec<MethodSpec> {
        self.methods.iter().map(SweepMethod::spec).collect()
    }

    /// The grid's arms in order: the methods, a DRL method once per training
    /// seed.
    pub fn arms(&self) -> Vec<Arm> {
        arms_of(&self.specs(), &self.training.seeds)
            .into_iter()
            .map(|(_, arm)| arm)
            .collect()
    }

    /// Number of cells: arms × points × seeds (bounded by [`MAX_CELLS`] once
    /// validated).
    pub fn grid_len(&self) -> usize {
        self.arms().len() * self.cells_per_arm()
    }

    /// Cell `index` of the grid, ordered arm-major, then point, then seed.
    pub fn cell(&self, index: usize) -> Cell {
        self.cell_in(&self.arms(), index)
    }

    /// Cells of one arm: points × seeds.
    fn cells_per_arm(&self) -> usize {
        self.sweep.values.len() * self.test_seeds.count as usize
    }

    /// Where cell `index` lies: its arm's index, its point's and its seed.
    fn locate(&self, index: usize) -> (usize, usize, u64) {
        let seeds = self.test_seeds.count as usize;
        let points = self.sweep.values.len();
        (
            index / (points * seeds),
            index / seeds % points,
            self.test_seeds.first + (index % seeds) as u64,
        )
    }

    /// [`cell`](Self::cell) among the arms `arms`.
    fn cell_in(&self, arms: &[Arm], index: usize) -> Cell {
        let (arm, point, seed) = self.locate(index);
        Cell {
            method: arms[arm].method.clone(),
            training_seed: arms[arm].training_seed,
            point,
            seed,
        }
    }

    /// The grid index of a record, if it belongs to a grid of the arms `arms`.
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

    /// Where curve `c` sits in the canonical order (arm, then point).
    fn curve_rank(&self, arms: &[Arm], c: &TrainingCurve) -> Option<usize> {
        let arm = arms
            .iter()
            .position(|a| a.method == c.method && a.training_seed == c.training_seed)?;
        let point = self.sweep.values.iter().position(|&v| v == c.value)?;
        Some(arm * self.sweep.values.len() + point)
    }

    /// The sweep of this experiment's built-in methods followed by the
    /// user's methods `extra` (see [`SweepMethod`]): a grid of all of them,
    /// ready to run. The extra methods' arms come after the built-in ones,
    /// so the built-in cells keep their grid indices.
    pub fn with_methods<'a>(&'a self, extra: &[&'a dyn SweepMethod]) -> Sweep<'a> {
        let builtin = self.methods.iter().map(|m| m as &dyn SweepMethod);
        Sweep {
            experiment: self,
            methods: builtin
                .chain(extra.iter().copied())
                .map(|method| Entry {
                    spec: method.spec(),
                    method,
                })
                .collect(),
        }
    }

    /// Computes the cells of `shard` (all cells for `None`): trains the agents
    /// these cells need (in parallel), then plays every episode (in parallel over
    /// scenarios). The result is the same for any `runner.threads`.
    pub fn run(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
    ) -> Result<SweepResult, ExperimentError> {
        self.with_methods(&[]).run(shard, runner)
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
        self.with_methods(&[]).run_with(shard, runner, cache)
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
        self.with_methods(&[])
            .run_resumable(shard, runner, cache, progress)
    }
}

/// A method of a sweep: its spec (asked once) and what plays it.
struct Entry<'a> {
    spec: MethodSpec,
    method: &'a dyn SweepMethod,
}

/// An experiment's built-in methods and a user's own, as one grid
/// ([`SweepExperiment::with_methods`]): arms in method order, then points,
/// then test seeds.
pub struct Sweep<'a> {
    experiment: &'a SweepExperiment,
    /// The built-in methods, then the user's.
    methods: Vec<Entry<'a>>,
}

impl std::fmt::Debug for Sweep<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sweep")
            .field("experiment", self.experiment)
            .field("methods", &self.methods())
            .finish()
    }
}

impl<'a> Sweep<'a> {
    /// The experiment.
    pub fn experiment(&self) -> &'a SweepExperiment {
        self.experiment
    }

    /// The specs of every method, built-in ones first.
    pub fn methods(&self) -> Vec<&MethodSpec> {
        self.methods.iter().map(|e| &e.spec).collect()
    }

    /// The specs of the user's methods.
    fn extra(&self) -> Vec<MethodSpec> {
        self.methods[self.experiment.methods.len()..]
            .iter()
            .map(|e| e.spec.clone())
            .collect()
    }

    /// [`SweepExperiment::validate`] with the user's methods: also checks
    /// their specs ([`MethodSpec::validate`]; no built-in name, each name
    /// once) and counts their arms in the grid's size.
    pub fn validate(&self) -> Result<Vec<(f64, ScenarioConfig)>, ExperimentError> {
        self.experiment.validate_with(&self.extra())
    }

    /// The grid's arms in order: the methods, a trained method once per
    /// training seed.
    pub fn arms(&self) -> Vec<Arm> {
        self.arms_at().into_iter().map(|(_, arm)| arm).collect()
    }

    /// [`arms`](Self::arms), each with its method's index.
    fn arms_at(&self) -> Vec<(usize, Arm)> {
        arms_of(
            self.methods.iter().map(|e| &e.spec),
            &self.experiment.training.seeds,
        )
    }

    /// Number of cells: arms × points × seeds.
    pub fn grid_len(&self) -> usize {
        self.arms_at().len() * self.experiment.cells_per_arm()
    }

    /// Cell `index` of the grid, ordered arm-major, then point, then seed.
    pub fn cell(&self, index: usize) -> Cell {
        self.experiment.cell_in(&self.arms(), index)
    }

    /// [`SweepExperiment::run`] for every method of the sweep.
    pub fn run(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
    ) -> Result<SweepResult, ExperimentError> {
        self.run_with(shard, runner, &AgentCache::default())
    }

    /// [`SweepExperiment::run_with`] for every method of the sweep.
    pub fn run_with(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
        cache: &AgentCache,
    ) -> Result<SweepResult, ExperimentError> {
        self.run_inner(shard, runner, cache, None)
    }

    /// [`SweepExperiment::run_resumable`] for every method of the sweep.
    /// Open `progress` for a run that names the methods too (for example
    /// `(sweep.experiment(), sweep.methods(), shard)`), so that progress of
    /// a sweep with other methods is refused rather than mixed in.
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
        let Plan {
            points,
            units,
            agents,
            curves,
        } = self.plan(shard, cache, progress)?;
        let pool = runner.pool()?;
        let fresh = agents.iter().filter(|a| a.to_train()).count();
        let episodes: usize = units
            .iter()
            .filter(|u| u.done.is_none())
            .map(|u| u.seeds.len())
            .sum();
        let bar = runner.progress((fresh + episodes) as u64, "sweep");
        bar.set_message(format!("{fresh} agents to train, then {episodes} episodes"));
        let stage = Stage {
            pool: &pool,
            bar: &bar,
            progress,
        };
        let agents = self.train(agents, cache, &stage)?;
        let records = self.play(units, &points, &agents, &stage)?;
        bar.finish_and_clear();
        self.collect(shard, records, curves, &agents)
    }

    /// The agents a fresh run of `shard` would train that `cache` lacks,
    /// added to `jobs` (keyed as in the cache) unless already there: what a
    /// run of several sweeps trains up front, in parallel.
    pub(crate) fn pending_agents(
        &self,
        shard: Option<Shard>,
        cache: &AgentCache,
        jobs: &mut Vec<(String, AgentJob)>,
    ) -> Result<(), ExperimentError> {
        for a in self.plan(shard, cache, None)?.agents {
            if a.to_train() && !jobs.iter().any(|(k, _)| *k == a.key) {
                jobs.push((a.key, a.job));
            }
        }
        Ok(())
    }

    /// Stage 1: the slice's work units, the agents they and the kept curves
    /// need, and what an interrupted run already finished.
    fn plan(
        &self,
        shard: Option<Shard>,
        cache: &AgentCache,
        progress: Option<&Progress>,
    ) -> Result<Plan, ExperimentError> {
        let points = self.validate()?;
        let mut units = self.units(shard);
        let (agents, curves) = self.agents(&mut units, &points, cache)?;
        let mut plan = Plan {
            points,
            units,
            agents,
            curves,
        };
        if let Some(p) = progress {
            plan.take_progress(p)?;
        }
        plan.mark_needed();
        Ok(plan)
    }

    /// The work units of `shard`'s cells: at most [`UNIT`] consecutive seeds
    /// of one (arm, point), in grid order.
    fn units(&self, shard: Option<Shard>) -> Vec<Unit> {
        let arms = self.arms_at();
        let mut units: Vec<Unit> = Vec::new();
        for index in selected(shard, arms.len() * self.experiment.cells_per_arm()) {
            let (arm, point, seed) = self.experiment.locate(index);
            let (method, training_seed) = (arms[arm].0, arms[arm].1.training_seed);
            match units.last_mut() {
                Some(u)
                    if (u.method, u.training_seed, u.point) == (method, training_seed, point)
                        && u.seeds.len() < UNIT =>
                {
                    u.seeds.push(seed)
                }
                _ => units.push(Unit {
                    method,
                    training_seed,
                    point,
                    seeds: vec![seed],
                    agent: None,
                    done: None,
                }),
            }
        }
        units
    }

    /// The agents the trained methods' `units` play, keyed by what they are
    /// trained on, in first-use order (each unit learns its agent's index),
    /// and the kept curves in the units' order, which is arm then point.
    fn agents(
        &self,
        units: &mut [Unit],
        points: &[(f64, ScenarioConfig)],
        cache: &AgentCache,
    ) -> Result<(Vec<AgentPlan>, Vec<CurvePlan>), ExperimentError> {
        let training = &self.experiment.training;
        let mut agents: Vec<AgentPlan> = Vec::new();
        let mut curves: Vec<CurvePlan> = Vec::new();
        let mut by_key: BTreeMap<String, usize> = BTreeMap::new();
        let mut by_arm: BTreeMap<(usize, Option<u64>, usize), usize> = BTreeMap::new();
        for u in units {
            let spec = &self.methods[u.method].spec;
            let Some(kind) = spec.agent else { continue };
            let at = (u.method, u.training_seed, u.point);
            if let Some(&j) = by_arm.get(&at) {
                u.agent = Some(j);
                continue;
            }
            let seed = u.training_seed.unwrap_or(training.ppo.seed);
            let job = AgentJob::new(
                kind,
                &points[u.point].1,
                spec.phases,
                self.experiment.objective,
                training,
                seed,
            );
            let key = job.key(training)?;
            // Methods that play the same agent (the DRL phase methods, by
            // default) share it.
            let j = match by_key.get(&key) {
                Some(&j) => j,
                None => {
                    by_key.insert(key.clone(), agents.len());
                    agents.push(AgentPlan {
                        cached: cache.contains(&key),
                        key,
                        job,
                        recorded: None,
                        needed: false,
                    });
                    agents.len() - 1
                }
            };
            by_arm.insert(at, j);
            u.agent = Some(j);
            if let Some(method) = CURVE_METHODS.into_iter().find(|&m| spec.name == m) {
                curves.push(CurvePlan {
                    method,
                    training_seed: u.training_seed,
                    value: points[u.point].0,
                    agent: j,
                });
            }
        }
        Ok((agents, curves))
    }

    /// Stage 2: trains the needed agents the cache lacks (in parallel),
    /// leaves them in the cache and takes a copy of every needed one,
    /// recording the curves no earlier run recorded.
    fn train(
        &self,
        agents: Vec<AgentPlan>,
        cache: &AgentCache,
        stage: &Stage<'_>,
    ) -> Result<Vec<ReadyAgent>, ExperimentError> {
        let training = &self.experiment.training;
        let missing: Vec<&AgentPlan> = agents.iter().filter(|a| a.to_train()).collect();
        let fresh: Vec<Trained> = stage.pool.install(|| {
            missing
                .par_iter()
                .map(|a| {
                    let t = a.job.train(training);
                    stage.bar.inc(1);
                    t
                })
                .collect::<Result<_, _>>()
        })?;
        for (a, t) in missing.into_iter().zip(fresh) {
            cache.insert(a.key.clone(), t);
        }
        agents
            .into_iter()
            .enumerate()
            .map(|(j, a)| {
                if !a.needed {
                    return Ok(ReadyAgent {
                        agent: None,
                        rows: a.recorded,
                    });
                }
                let (agent, rows) = cache.get(&a.key)?;
                if let (Some(p), None) = (stage.progress, &a.recorded) {
                    p.finish_curve(j, &rows)?;
                }
                Ok(ReadyAgent {
                    agent: Some(agent),
                    rows: Some(rows),
                })
            })
            .collect()
    }

    /// Stage 3: plays the unfinished units (in parallel, each with its own
    /// agent copy), recording each as it finishes; returns every unit's
    /// records in unit order, the finished ones as recorded.
    fn play(
        &self,
        units: Vec<Unit>,
        points: &[(f64, ScenarioConfig)],
        agents: &[ReadyAgent],
        stage: &Stage<'_>,
    ) -> Result<Vec<EpisodeRecord>, ExperimentError> {
        let mut records: Vec<Option<Vec<EpisodeRecord>>> = Vec::with_capacity(units.len());
        let mut todo: Vec<(usize, Unit, Option<SweepAgent>)> = Vec::new();
        for (i, mut u) in units.into_iter().enumerate() {
            if let Some(done) = u.done.take() {
                records.push(Some(done));
                continue;
            }
            // Copied here, in order, so that a failed copy fails before any
            // episode is played.
            let agent = match u.agent {
                Some(j) => Some(
                    agents[j]
                        .agent
                        .as_ref()
                        .ok_or_else(|| {
                            ExperimentError::Runtime("a needed agent was not trained".into())
                        })?
                        .try_clone()?,
                ),
                None => None,
            };
            records.push(None);
            todo.push((i, u, agent));
        }
        let played: Vec<(usize, Vec<EpisodeRecord>)> = stage.pool.install(|| {
            todo.into_par_iter()
                .map(|(i, u, agent)| {
                    let out = self.play_unit(&u, &points[u.point], agent, stage.bar)?;
                    if let Some(p) = stage.progress {
                        p.finish_unit(i, &out)?;
                    }
                    Ok((i, out))
                })
                .collect::<Result<_, ExperimentError>>()
        })?;
        for (i, out) in played {
            records[i] = Some(out);
        }
        Ok(records.into_iter().flatten().flatten().collect())
    }

    /// Plays unit `u` at `(value, config)` on an environment and a player of
    /// its own.
    fn play_unit(
        &self,
        u: &Unit,
        (value, config): &(f64, ScenarioConfig),
        agent: Option<SweepAgent>,
        bar: &ProgressBar,
    ) -> Result<Vec<EpisodeRecord>, ExperimentError> {
        let Entry { spec, method } = &self.methods[u.method];
        let env_config = EnvConfig {
            phases: spec.phases,
            objective: self.experiment.objective,
            ..EnvConfig::default()
        };
        let fleet_columns = self.experiment.has_fleet_columns();
        let mut env = RisUavEnv::new(config.clone(), env_config)?;
        let point = SweepPoint {
            value: *value,
            config,
            training: &self.experiment.training,
            planner: &self.experiment.planner,
        };
        let mut player = method.player(&point, agent)?;
        u.seeds
            .iter()
            .map(|&seed| {
                let metrics = player.play(&mut env, seed)?;
                bar.inc(1);
                Ok(EpisodeRecord {
                    method: spec.name.clone(),
                    training_seed: u.training_seed,
                    value: *value,
                    seed,
                    metrics,
                    fleet: fleet_columns.then(|| env.fleet_metrics()),
                })
            })
            .collect()
    }

    /// Stage 4: the result of the slice: the records in grid order and the
    /// kept training curves in the plan's (canonical) order.
    fn collect(
        &self,
        shard: Option<Shard>,
        records: Vec<EpisodeRecord>,
        curves: Vec<CurvePlan>,
        agents: &[ReadyAgent],
    ) -> Result<SweepResult, ExperimentError> {
        let curves = curves
            .into_iter()
            .map(|c| {
                let rows = agents[c.agent].rows.clone().ok_or_else(|| {
                    ExperimentError::Runtime("a training curve went missing".into())
                })?;
                Ok(TrainingCurve {
                    method: c.method,
                    training_seed: c.training_seed,
                    value: c.value,
                    rows,
                })
            })
            .collect::<Result<_, ExperimentError>>()?;
        Ok(SweepResult {
            experiment: self.experiment.clone(),
            shard,
            records,
            curves,
            extra_methods: self.extra(),
        })
    }
}

/// What the training and playing stages share.
struct Stage<'s> {
    pool: &'s ThreadPool,
    bar: &'s ProgressBar,
    progress: Option<&'s Progress>,
}

/// Stage 1's result: what a run of one slice does.
struct Plan {
    /// Every sweep point's value and world.
    points: Vec<(f64, ScenarioConfig)>,
    /// The slice's work units, in grid order.
    units: Vec<Unit>,
    /// The agents the units play or the curves need, in first-use order
    /// (the index is the agent's in the progress directory).
    agents: Vec<AgentPlan>,
    /// The training curves the result keeps, in arm then point order.
    curves: Vec<CurvePlan>,
}

/// Consecutive seeds (at most [`UNIT`]) of one (arm, point).
struct Unit {
    /// The method's index in the sweep.
    method: usize,
    training_seed: Option<u64>,
    point: usize,
    seeds: Vec<u64>,
    /// The index of the agent it plays in [`Plan::agents`].
    agent: Option<usize>,
    /// Its records, when an interrupted run finished it.
    done: Option<Vec<EpisodeRecord>>,
}

/// An agent of the plan.
struct AgentPlan {
    /// The cache key ([`AgentJob::key`]).
    key: String,
    job: AgentJob,
    /// Its training curve as an interrupted run recorded it.
    recorded: Option<Vec<TrainingRow>>,
    /// Whether an unfinished unit plays it or a kept curve lacks it.
    needed: bool,
    /// Whether an earlier sweep of this process trained it.
    cached: bool,
}

impl Plan {
    /// Takes the units and training curves an interrupted run recorded in
    /// `progress` (indexed by unit and by agent).
    fn take_progress(&mut self, progress: &Progress) -> Result<(), ExperimentError> {
        for (i, u) in self.units.iter_mut().enumerate() {
            u.done = progress.unit(i)?;
        }
        for (j, a) in self.agents.iter_mut().enumerate() {
            a.recorded = progress.curve(j)?;
        }
        Ok(())
    }

    /// Marks the agents the run needs: those an unfinished unit plays, and
    /// those of the kept curves that no earlier run recorded.
    fn mark_needed(&mut self) {
        for u in self.units.iter().filter(|u| u.done.is_none()) {
            if let Some(j) = u.agent {
                self.agents[j].needed = true;
            }
        }
        for c in &self.curves {
            let agent = &mut self.agents[c.agent];
            agent.needed |= agent.recorded.is_none();
        }
    }
}

impl AgentPlan {
    /// Whether this run trains it.
    fn to_train(&self) -> bool {
        self.needed && !self.cached
    }
}

/// A training curve the result keeps (Fig. 3's methods).
struct CurvePlan {
    method: Method,
    training_seed: Option<u64>,
    value: f64,
    /// The index of its agent in [`Plan::agents`].
    agent: usize,
}

/// Stage 2's result for one agent of the plan.
struct ReadyAgent {
    /// A copy of the agent, when the run needs it.
    agent: Option<SweepAgent>,
    /// Its training curve, when known (trained, cached or recorded).
    rows: Option<Vec<TrainingRow>>,
}

impl SweepResult {
    /// The specs of every method of the result: the experiment's built-in
    /// methods, then the user's ([`extra_methods`](Self::extra_methods)).
    pub fn methods(&self) -> Vec<MethodSpec> {
        let mut specs = self.experiment.specs();
        specs.extend(self.extra_methods.iter().cloned());
        specs
    }

    /// The grid's arms in order, the user's methods' included.
    pub fn arms(&self) -> Vec<Arm> {
        arms_of(&self.methods(), &self.experiment.training.seeds)
            .into_iter()
            .map(|(_, arm)| arm)
            .collect()
    }

    /// The records as CSV ([`EPISODES_CSV_HEADER`], then
    /// [`FLEET_CSV_COLUMNS`] for a sweep with
    /// [fleet columns](SweepExperiment::has_fleet_columns)), one line per
    /// episode.
    pub fn to_csv(&self) -> String {
        let fleet_columns = self.experiment.has_fleet_columns();
        let no_fleet = FleetMetrics::default();
        let mut out = String::from(EPISODES_CSV_HEADER);
        if fleet_columns {
            out.push(',');
            out.push_str(FLEET_CSV_COLUMNS);
        }
        out.push('\n');
        for r in &self.records {
            let m = &r.metrics;
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.method,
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
            if fleet_columns {
                out.pop();
                let f = r.fleet.as_ref().unwrap_or(&no_fleet);
                let _ = writeln!(
                    out,
                    ",{},{},{},{},{},{}",
                    m.mean_aoi_slots,
                    m.peak_aoi_slots,
                    f.uavs,
                    f.min_separation_m
                        .map(|d| d.to_string())
                        .unwrap_or_default(),
                    f.blocked_moves,
                    f.separation_violations
                );
            }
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
    /// the experiments (and the user's methods) must be equal and the records
    /// must cover every cell of the grid exactly once.
    pub fn merge(parts: Vec<SweepResult>) -> Result<SweepResult, ExperimentError> {
        let mut parts = parts.into_iter();
        let first = parts.next().ok_or_else(|| ExperimentError::Merge {
            reason: "no results given".into(),
        })?;
        let experiment = first.experiment.clone();
        let extra_methods = first.extra_methods.clone();
        // Read back from files: check it before sizing anything by it.
        experiment.validate_with(&extra_methods)?;
        let arms = first.arms();
        let len = arms.len() * experiment.cells_per_arm();
        let mut slots: Vec<Option<EpisodeRecord>> = vec![None; len];
        let mut curves: BTreeMap<usize, TrainingCurve> = BTreeMap::new();
        for part in std::iter::once(first).chain(parts) {
            if part.experiment != experiment || part.extra_methods != extra_methods {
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
                            r.method, r.value, r.seed
                        ),
                    })?;
                // The replaced record is of the same cell: it names it.
                if let Some(old) = slots[i].replace(r) {
                    return Err(ExperimentError::Merge {
                        reason: format!(
                            "cell ({}, {}, seed {}) appears twice",
                            old.method, old.value, old.seed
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
            .filter(|a| CURVE_METHODS.iter().any(|&m| a.method == m))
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
            extra_methods,
        })
    }
}
