//! [`reproduce_future`] and [`merge_future_dirs`]: the paper's future work
//! measured (`ris-uav reproduce future`). Several UAVs with and without the
//! RIS, the Age of Information against `M` in both channel regimes, and
//! what keeping apart costs, with the same shard, merge, resume and
//! thread-count guarantees as the reproduction.
//!
//! Layout of `out/`: one directory per experiment ([`FUTURE_DIRS`]), each a
//! sweep's data and figures, except `fleet-trajectory/`; the figures that
//! set two sweeps side by side, and `findings.md`
//! ([`write_findings`](crate::write_findings)), at the top.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use ris_uav_env::ObjectiveKind;
use ris_uav_plan::PlannerConfig;
use ris_uav_scenario::{ScenarioConfig, SweepParameter, SweepSetting, SweepSpec};
use serde::{Deserialize, Serialize};

use crate::findings::complete;
use crate::fleet_trajectory::{
    FLEET_TRAJECTORY_JSON, FleetTrajectoryExperiment, FleetTrajectoryResult,
};
use crate::reproduce::run_sweep_dir;
use crate::sweep::EPISODES_JSON;
use crate::{
    AgentCache, ExperimentError, FleetTraining, Method, Runner, SeedRange, Shard, SweepExperiment,
    SweepFigure, SweepResult, TEST_SEED_BASE, TrainingConfig, write_findings, write_sweep_figure,
};

/// The experiment directories of a future-work run, in run order.
pub const FUTURE_DIRS: [&str; 6] = [
    "uavs",
    "uavs-no-ris",
    "aoi-elements",
    "aoi-elements-ris-regime",
    "separation",
    "fleet-trajectory",
];

/// The settings of a future-work run: how many test scenarios, how the
/// multi-UAV controller is trained, the planner's budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FutureProfile {
    /// Test scenarios of every (method, point).
    pub test_seeds: SeedRange,
    /// The training seeds and the multi-UAV controller's recipe
    /// ([`TrainingConfig::fleet`]).
    pub training: TrainingConfig,
    /// The planner's budget for its reference level.
    pub planner: PlannerConfig,
    /// Seed of the trajectory figure's scenario.
    pub trajectory_seed: u64,
}

impl FutureProfile {
    /// `--quick`: 20 test scenarios, one training seed, the multi-UAV
    /// controller cut to 60 planner episodes, 20 imitation epochs and 40 000
    /// PPO world steps; the `fast` planner. About 6 minutes on 2 cores.
    pub fn quick() -> FutureProfile {
        let mut fleet = FleetTraining::default();
        let c = &mut fleet.controller.controller;
        c.teacher_episodes = 60;
        c.imitation_epochs = 20;
        c.ppo.total_timesteps = 40_000;
        FutureProfile {
            test_seeds: SeedRange {
                first: TEST_SEED_BASE,
                count: 20,
            },
            training: TrainingConfig {
                seeds: vec![1],
                fleet: Some(fleet),
                ..TrainingConfig::quick()
            },
            planner: PlannerConfig::fast(),
            trajectory_seed: TEST_SEED_BASE,
        }
    }

    /// 100 test scenarios, training seeds 1, 2 and 3, the multi-UAV
    /// controller at its full recipe
    /// ([`FleetControllerConfig::ours`](ris_uav_agents::FleetControllerConfig::ours)),
    /// the `fast` planner (its fleet search costs about 1 s per 3-UAV
    /// episode on one core). About an hour on 2 cores.
    pub fn full() -> FutureProfile {
        let quick = FutureProfile::quick();
        FutureProfile {
            test_seeds: SeedRange {
                first: TEST_SEED_BASE,
                count: 100,
            },
            training: TrainingConfig {
                seeds: vec![1, 2, 3],
                fleet: Some(FleetTraining::default()),
                ..quick.training
            },
            ..quick
        }
    }

    /// The sweep of the experiment directory `name` (one of [`FUTURE_DIRS`]
    /// but `fleet-trajectory`):
    /// - `uavs`, `uavs-no-ris`: `U = 1..4` on `multi-uav` with `M = 100` and
    ///   with `M = 0`, the fleet methods ([`Method::fleet`]);
    /// - `aoi-elements`, `aoi-elements-ris-regime`: `M = 0..100` with 2 UAVs
    ///   under the AoI objective, `multi-uav` with the `paper` physics and
    ///   with the `ris-regime` physics (100 devices, `d_min = 20` m, as
    ///   `multi-uav`): random walk, GreedyDeadline and the planner;
    /// - `separation`: `d_min = 0..80` m with 3 UAVs: random walk,
    ///   GreedyDeadline, the planner and the bound.
    ///
    /// The multi-UAV controller is trained once per training seed and RIS
    /// setting (with 3 UAVs) and flies every `U`; the AoI and separation
    /// sweeps leave it out, since they would train one per point.
    pub fn sweep(&self, name: &str) -> Result<SweepExperiment, ExperimentError> {
        let setting = |parameter, value| SweepSetting { parameter, value };
        let uavs = |elements: f64, description: &str| SweepSpec {
            description: description.into(),
            base: "multi-uav".into(),
            parameter: SweepParameter::FleetUavs,
            values: vec![1.0, 2.0, 3.0, 4.0],
            set: vec![setting(SweepParameter::RisElements, elements)],
        };
        let elements = [0.0, 25.0, 50.0, 75.0, 100.0].to_vec();
        let (sweep, methods, objective) = match name {
            "uavs" => (
                uavs(100.0, "served devices and AoI vs U with the RIS (M = 100)"),
                Method::fleet(),
                ObjectiveKind::Served,
            ),
            "uavs-no-ris" => (
                uavs(0.0, "served devices and AoI vs U without the RIS (M = 0)"),
                Method::fleet(),
                ObjectiveKind::Served,
            ),
            "aoi-elements" => (
                SweepSpec {
                    description: "mean AoI vs M, 2 UAVs, AoI objective, paper physics".into(),
                    base: "multi-uav".into(),
                    parameter: SweepParameter::RisElements,
                    values: elements,
                    set: vec![setting(SweepParameter::FleetUavs, 2.0)],
                },
                aoi_methods(),
                ObjectiveKind::Aoi,
            ),
            "aoi-elements-ris-regime" => (
                SweepSpec {
                    description: "mean AoI vs M, 2 UAVs, AoI objective, ris-regime physics".into(),
                    base: "ris-regime".into(),
                    parameter: SweepParameter::RisElements,
                    values: elements,
                    set: vec![
                        setting(SweepParameter::DeviceCount, 100.0),
                        setting(SweepParameter::FleetUavs, 2.0),
                        setting(SweepParameter::MinSeparation, 20.0),
                    ],
                },
                aoi_methods(),
                ObjectiveKind::Aoi,
            ),
            "separation" => (
                SweepSpec {
                    description: "served devices and blocked moves vs d_min, 3 UAVs".into(),
                    base: "multi-uav".into(),
                    parameter: SweepParameter::MinSeparation,
                    values: vec![0.0, 20.0, 40.0, 60.0, 80.0],
                    set: Vec::new(),
                },
                vec![
                    Method::RandomWalkBcd,
                    Method::GreedyDeadlineBcd,
                    Method::PlannerBcd,
                    Method::UpperBound,
                ],
                ObjectiveKind::Served,
            ),
            _ => {
                return Err(ExperimentError::Invalid {
                    field: "experiment",
                    value: name.into(),
                    expected: "uavs, uavs-no-ris, aoi-elements, aoi-elements-ris-regime or separation",
                });
            }
        };
        Ok(SweepExperiment {
            sweep,
            methods,
            test_seeds: self.test_seeds,
            training: self.training.clone(),
            planner: self.planner,
            objective,
        })
    }

    /// The trajectory figure's experiment: the multi-UAV controller of the
    /// first training seed flying 3 UAVs on one `multi-uav` scenario.
    pub fn trajectory(&self) -> Result<FleetTrajectoryExperiment, ExperimentError> {
        Ok(FleetTrajectoryExperiment {
            scenario: ScenarioConfig::preset("multi-uav")?,
            scenario_seed: self.trajectory_seed,
            training: self.training.clone(),
        })
    }
}

/// The methods of the AoI sweeps.
fn aoi_methods() -> Vec<Method> {
    vec![
        Method::RandomWalkBcd,
        Method::GreedyDeadlineBcd,
        Method::PlannerBcd,
    ]
}

/// The figures drawn in a future-work sweep directory.
fn figures_of(name: &str) -> &'static [SweepFigure] {
    match name {
        "uavs" | "uavs-no-ris" => &[SweepFigure::ServedVsUavs, SweepFigure::AoiVsUavs],
        "aoi-elements" | "aoi-elements-ris-regime" => &[SweepFigure::AoiVsElements],
        _ => &[
            SweepFigure::ServedVsSeparation,
            SweepFigure::BlockedVsSeparation,
        ],
    }
}

/// Draws the figures of one experiment directory from its data.
fn render(dir: &Path, name: &str) -> Result<Vec<PathBuf>, ExperimentError> {
    if name == "fleet-trajectory" {
        return FleetTrajectoryResult::read(dir)?.write(dir);
    }
    let result = SweepResult::read(dir)?;
    let mut out = Vec::new();
    for &f in figures_of(name) {
        out.extend(write_sweep_figure(&result, f, dir)?);
    }
    Ok(out)
}

/// The figures that set two sweeps side by side (with and without the RIS;
/// the two channel regimes), when both are in `out`.
fn render_pairs(out: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
    let pairs = [
        (
            "uavs",
            "uavs-no-ris",
            SweepFigure::ServedVsUavs,
            "with the RIS (M = 100)",
            "without the RIS (M = 0)",
            "served-vs-uavs-ris-and-no-ris",
        ),
        (
            "uavs",
            "uavs-no-ris",
            SweepFigure::AoiVsUavs,
            "with the RIS (M = 100)",
            "without the RIS (M = 0)",
            "aoi-vs-uavs-ris-and-no-ris",
        ),
        (
            "aoi-elements",
            "aoi-elements-ris-regime",
            SweepFigure::AoiVsElements,
            "paper physics",
            "ris-regime physics",
            "aoi-vs-elements-both-regimes",
        ),
    ];
    let mut written = Vec::new();
    for (a, b, figure, label_a, label_b, stem) in pairs {
        let (Some(ra), Some(rb)) = (complete(&out.join(a))?, complete(&out.join(b))?) else {
            continue;
        };
        written.extend(crate::figures::write_pair_figure(
            [(&ra, label_a), (&rb, label_b)],
            figure,
            &out.join(stem),
        )?);
    }
    Ok(written)
}

/// Runs the future-work experiments with `profile` into `out` and, unless
/// sharded, draws the figures and writes `findings.md`. A shard computes
/// its slice of every sweep; the trajectory figure belongs to shard 0.
/// `resume` continues a run that died, as [`reproduce`](crate::reproduce)
/// does. Returns the files written.
///
/// The multi-UAV controllers of every sweep are trained first, in parallel
/// (unless resuming: then each sweep trains what its unfinished work needs).
/// Training is deterministic, so this changes nothing but the wall time.
pub fn reproduce_future(
    profile: &FutureProfile,
    shard: Option<Shard>,
    runner: &Runner,
    out: &Path,
    resume: bool,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let sweeps: Vec<(&str, SweepExperiment)> = FUTURE_DIRS[..5]
        .iter()
        .map(|&name| Ok((name, profile.sweep(name)?)))
        .collect::<Result<_, ExperimentError>>()?;
    let trajectory = profile.trajectory()?;
    let cache = AgentCache::default();
    if !resume {
        let mut jobs = Vec::new();
        for (_, experiment) in &sweeps {
            experiment
                .with_methods(&[])
                .pending_agents(shard, &cache, &mut jobs)?;
        }
        let pool = runner.pool()?;
        let bar = runner.progress(jobs.len() as u64, "agents");
        let trained = pool.install(|| {
            jobs.par_iter()
                .map(|(_, job)| {
                    let t = job.train(&profile.training);
                    bar.inc(1);
                    t
                })
                .collect::<Result<Vec<_>, _>>()
        })?;
        bar.finish_and_clear();
        for ((key, _), t) in jobs.into_iter().zip(trained) {
            cache.insert(key, t);
        }
    }
    let mut written = Vec::new();
    for (name, experiment) in &sweeps {
        let dir = out.join(name);
        written.push(run_sweep_dir(
            experiment, &dir, shard, runner, &cache, resume,
        )?);
        if shard.is_none() {
            written.extend(render(&dir, name)?);
        }
    }
    if shard.is_none_or(|s| s.index == 0) {
        let dir = out.join(FUTURE_DIRS[5]);
        let done =
            resume && FleetTrajectoryResult::read(&dir).is_ok_and(|r| r.experiment == trajectory);
        if !done {
            let result = trajectory.run(runner, &cache)?;
            crate::io::create_dir(&dir)?;
            crate::io::write_json(&dir.join(FLEET_TRAJECTORY_JSON), &result)?;
        }
        written.push(dir.join(FLEET_TRAJECTORY_JSON));
        if shard.is_none() {
            written.extend(render(&dir, FUTURE_DIRS[5])?);
        }
    }
    if shard.is_none() {
        written.extend(render_pairs(out)?);
        written.extend(write_findings(out)?);
    }
    Ok(written)
}

/// Whether `dir` holds a future-work run (or a shard of one).
pub fn is_future_dir(dir: &Path) -> bool {
    FUTURE_DIRS[..5]
        .iter()
        .any(|name| dir.join(name).join(EPISODES_JSON).exists())
}

/// Merges the shard directories `inputs` (each an `out` of a sharded
/// [`reproduce_future`]) into `out`, experiment by experiment, draws the
/// figures and writes `findings.md`. Fails when a shard is missing or
/// repeated, or the shards' configs differ.
pub fn merge_future_dirs(inputs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
    if inputs.is_empty() {
        return Err(ExperimentError::Merge {
            reason: "no input directories".into(),
        });
    }
    let mut written = Vec::new();
    for name in FUTURE_DIRS {
        let target = out.join(name);
        if name == "fleet-trajectory" {
            let parts: Vec<FleetTrajectoryResult> = inputs
                .iter()
                .map(|d| d.join(name))
                .filter(|d| d.join(FLEET_TRAJECTORY_JSON).exists())
                .map(|d| FleetTrajectoryResult::read(&d))
                .collect::<Result<_, _>>()?;
            let Some(first) = parts.first() else { continue };
            if parts.iter().any(|p| p != first) {
                return Err(ExperimentError::Merge {
                    reason: "two different trajectory results".into(),
                });
            }
            crate::io::create_dir(&target)?;
            crate::io::write_json(&target.join(FLEET_TRAJECTORY_JSON), first)?;
            written.push(target.join(FLEET_TRAJECTORY_JSON));
        } else {
            let parts: Vec<SweepResult> = inputs
                .iter()
                .map(|d| d.join(name))
                .filter(|d| d.join(EPISODES_JSON).exists())
                .map(|d| SweepResult::read(&d))
                .collect::<Result<_, _>>()?;
            if parts.is_empty() {
                continue;
            }
            SweepResult::merge(parts)?.write(&target)?;
            written.push(target.join(EPISODES_JSON));
        }
        written.extend(render(&target, name)?);
    }
    if written.is_empty() {
        return Err(ExperimentError::Merge {
            reason: "no future-work data found in the input directories".into(),
        });
    }
    written.extend(render_pairs(out)?);
    written.extend(write_findings(out)?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each sweep is the world it says: the U sweeps differ in `M` only, the
    /// two AoI sweeps in the channel only, every point valid.
    #[test]
    fn the_sweeps_vary_what_they_say() {
        let p = FutureProfile::quick();
        let points = |name: &str| p.sweep(name).unwrap().sweep.points().unwrap();
        for ((u, with), (_, without)) in points("uavs").into_iter().zip(points("uavs-no-ris")) {
            assert_eq!(f64::from(with.fleet.uavs), u);
            assert_eq!((with.ris.elements, without.ris.elements), (100, 0));
            let mut same = without.clone();
            same.ris.elements = 100;
            assert_eq!(same, with);
        }
        for ((m, paper), (_, regime)) in points("aoi-elements")
            .into_iter()
            .zip(points("aoi-elements-ris-regime"))
        {
            assert_eq!(f64::from(paper.ris.elements), m);
            assert_eq!(paper.fleet.uavs, 2);
            assert_ne!(paper.channel, regime.channel);
            let mut same = regime.clone();
            same.channel = paper.channel.clone();
            assert_eq!(same, paper);
        }
        for (d, c) in points("separation") {
            assert_eq!(c.fleet.min_separation_m, d);
            assert_eq!(c.fleet.uavs, 3);
        }
        assert_eq!(
            p.sweep("aoi-elements").unwrap().objective,
            ObjectiveKind::Aoi
        );
        assert!(p.sweep("elements").is_err());
        // Every sweep records the AoI and the fleet's columns.
        for name in &FUTURE_DIRS[..5] {
            assert!(p.sweep(name).unwrap().has_fleet_columns(), "{name}");
        }
        FutureProfile::full().training.validate().unwrap();
    }
}
