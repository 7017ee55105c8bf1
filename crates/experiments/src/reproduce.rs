//! [`reproduce`] and [`merge_dirs`]: whole figures into an output directory.
//!
//! Layout of `out/`: one directory per experiment, holding its data
//! (JSON with the config, CSV) and the figures drawn from it:
//! `trajectory/` (Fig. 4), `elements/` (Figs. 5 and 8: one M sweep serves
//! both, and Fig. 3: the training curves of its agents at the base point),
//! `devices/` (Fig. 6), `data-size/` (Fig. 7).
//! A reproduction of several regimes ([`REGIMES`]) puts each in
//! `out/<preset>/`.

use std::path::{Path, PathBuf};

use ris_uav_plan::PlannerConfig;
use ris_uav_scenario::{ScenarioConfig, SweepSpec};
use serde::{Deserialize, Serialize};

use crate::convergence::write_convergence_figure;
use crate::sweep::EPISODES_JSON;
use crate::trajectory::TRAJECTORY_JSON;
use crate::{
    AgentCache, ExperimentError, Method, Progress, Runner, SeedRange, Shard, SweepExperiment,
    SweepFigure, SweepResult, TEST_SEED_BASE, TrainingConfig, TrajectoryExperiment,
    TrajectoryResult, write_sweep_figure,
};

/// A figure of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Figure {
    /// Convergence of the DRL agents (the M sweep's agents at the base point).
    Fig3,
    /// Trajectories without and with RIS.
    Fig4,
    /// Served devices versus `M`.
    Fig5,
    /// Served share versus `I`.
    Fig6,
    /// Served share versus the data size.
    Fig7,
    /// Energy efficiency versus `M`.
    Fig8,
}

impl Figure {
    /// All six, in order.
    pub const ALL: [Figure; 6] = [
        Figure::Fig3,
        Figure::Fig4,
        Figure::Fig5,
        Figure::Fig6,
        Figure::Fig7,
        Figure::Fig8,
    ];

    /// `fig3` .. `fig8`.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Fig3 => "fig3",
            Figure::Fig4 => "fig4",
            Figure::Fig5 => "fig5",
            Figure::Fig6 => "fig6",
            Figure::Fig7 => "fig7",
            Figure::Fig8 => "fig8",
        }
    }

    /// The experiment directory the figure's data and plot live in.
    pub fn dir(self) -> &'static str {
        match self {
            Figure::Fig4 => "trajectory",
            Figure::Fig3 | Figure::Fig5 | Figure::Fig8 => "elements",
            Figure::Fig6 => "devices",
            Figure::Fig7 => "data-size",
        }
    }
}

/// The scenario presets a reproduction covers: the paper's literal parameters,
/// and the regime where the RIS decides the outcome ([docs/reproduction.md](https://github.com/ris-uav/ris-uav/blob/main/docs/reproduction.md)).
pub const REGIMES: [&str; 2] = ["paper", "ris-regime"];

/// The settings of a reproduction: the regime, how many test scenarios, how
/// much training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// The scenario preset every experiment starts from (one of [`REGIMES`],
    /// or any scenario preset): the sweeps' base, Fig. 3's world, and Fig. 4's
    /// channel.
    #[serde(default = "paper_preset")]
    pub preset: String,
    /// Test scenarios of every (method, point) of Figs. 5-8.
    pub test_seeds: SeedRange,
    /// Training of every agent, with the training seeds of every DRL
    /// (method, point).
    pub training: TrainingConfig,
    /// Methods of Figs. 5-8.
    pub methods: Vec<Method>,
    /// Seed of Fig. 4's scenario.
    pub trajectory_seed: u64,
    /// The planner's budget for the reference line of Figs. 5-8.
    #[serde(default)]
    pub planner: PlannerConfig,
}

impl Profile {
    /// `--quick`: the paper preset, 20 test scenarios, [`TrainingConfig::quick`]
    /// (one training seed), the methods of [`Method::reproduction`], the
    /// `fast` planner.
    pub fn quick() -> Profile {
        Profile {
            preset: paper_preset(),
            test_seeds: SeedRange {
                first: TEST_SEED_BASE,
                count: 20,
            },
            training: TrainingConfig::quick(),
            methods: Method::reproduction(),
            trajectory_seed: TEST_SEED_BASE,
            planner: PlannerConfig::fast(),
        }
    }

    /// The paper's 500 test scenarios, [`TrainingConfig::full`] (three
    /// training seeds), the `fast` planner (the `strong` one costs about 1 s
    /// per episode, 4 hours of a 2-core machine for the two regimes' sweeps).
    pub fn full() -> Profile {
        Profile {
            test_seeds: SeedRange {
                first: TEST_SEED_BASE,
                count: 500,
            },
            training: TrainingConfig::full(),
            ..Profile::quick()
        }
    }

    /// The sweep experiment of Fig. 5 (also Fig. 8's and Fig. 3's), 6 or 7.
    pub fn sweep(&self, figure: Figure) -> Result<SweepExperiment, ExperimentError> {
        let preset = match figure {
            Figure::Fig3 | Figure::Fig5 | Figure::Fig8 => "fig5",
            Figure::Fig6 => "fig6",
            Figure::Fig7 => "fig7",
            Figure::Fig4 => {
                return Err(ExperimentError::Invalid {
                    field: "figure",
                    value: figure.name().into(),
                    expected: "a sweep figure (fig3, fig5 .. fig8)",
                });
            }
        };
        // The base must name a scenario preset; say so now, not at run time.
        ScenarioConfig::preset(&self.preset)?;
        let mut sweep = SweepSpec::preset(preset)?;
        sweep.base.clone_from(&self.preset);
        Ok(SweepExperiment {
            sweep,
            methods: self.methods.clone(),
            test_seeds: self.test_seeds,
            training: self.training.clone(),
            planner: self.planner,
            objective: ris_uav_env::ObjectiveKind::Served,
        })
    }

    /// Fig. 4's experiment: the `fig4` preset (10 devices, 60 bits, M = 50)
    /// with the channel of the profile's preset.
    pub fn trajectory(&self) -> Result<TrajectoryExperiment, ExperimentError> {
        let mut scenario = ScenarioConfig::preset("fig4")?;
        scenario.channel = ScenarioConfig::preset(&self.preset)?.channel;
        Ok(TrajectoryExperiment {
            scenario,
            scenario_seed: self.trajectory_seed,
            training: self.training.clone(),
        })
    }
}

/// `paper`, the default preset of a [`Profile`].
fn paper_preset() -> String {
    REGIMES[0].to_string()
}

/// Draws the figures of one experiment directory from its data.
fn render(dir: &Path, name: &str) -> Result<Vec<PathBuf>, ExperimentError> {
    match name {
        "trajectory" => TrajectoryResult::read(dir)?.write(dir),
        _ => {
            let result = SweepResult::read(dir)?;
            let figures: &[SweepFigure] = match name {
                "elements" => &[SweepFigure::Fig5, SweepFigure::Fig8],
                "devices" => &[SweepFigure::Fig6],
                _ => &[SweepFigure::Fig7],
            };
            let mut out = Vec::new();
            for &f in figures {
                out.extend(write_sweep_figure(&result, f, dir)?);
            }
            if name == "elements" {
                out.extend(write_convergence_figure(&result, dir)?);
            }
            Ok(out)
        }
    }
}

/// Runs the experiments behind `figures` with `profile` into `out` and, unless
/// sharded, draws the figures. A shard computes its slice of every sweep;
/// Fig. 4 (two episodes) belongs to shard 0. Returns the files written.
///
/// Each sweep records its progress in `<experiment>/progress/` while it runs
/// (see [`Progress`]) and removes it once its results are written. With
/// `resume`, a run that died is continued: an experiment whose results are
/// already written for the same config and shard is kept as it is, and an
/// interrupted one continues from its progress, so the final files equal an
/// uninterrupted run's byte for byte. Without `resume`, every experiment
/// starts afresh.
pub fn reproduce(
    figures: &[Figure],
    profile: &Profile,
    shard: Option<Shard>,
    runner: &Runner,
    out: &Path,
    resume: bool,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let mut dirs: Vec<(&'static str, Figure)> = Vec::new();
    for &f in figures {
        if !dirs.iter().any(|d| d.0 == f.dir()) {
            dirs.push((f.dir(), f));
        }
    }
    let mut written = Vec::new();
    // The base point is in every sweep: its agents are trained once.
    let cache = AgentCache::default();
    for (name, figure) in dirs {
        let dir = out.join(name);
        match figure {
            Figure::Fig4 => {
                if shard.is_some_and(|s| s.index != 0) {
                    continue;
                }
                let result = profile.trajectory()?.run(runner)?;
                crate::io::create_dir(&dir)?;
                crate::io::write_json(&dir.join(TRAJECTORY_JSON), &result)?;
                written.push(dir.join(TRAJECTORY_JSON));
            }
            _ => {
                let experiment = profile.sweep(figure)?;
                written.push(run_sweep_dir(
                    &experiment,
                    &dir,
                    shard,
                    runner,
                    &cache,
                    resume,
                )?);
            }
        }
        if shard.is_none() {
            written.extend(render(&dir, name)?);
        }
    }
    Ok(written)
}

/// Runs `experiment` (the slice `shard`) into `dir` and returns the path of
/// its `episodes.json`. The sweep records its progress in `dir/progress/`
/// and removes it once the results are written; with `resume`, results
/// already written for the same experiment and shard are kept, and an
/// interrupted run continues from its progress.
pub(crate) fn run_sweep_dir(
    experiment: &SweepExperiment,
    dir: &Path,
    shard: Option<Shard>,
    runner: &Runner,
    cache: &AgentCache,
    resume: bool,
) -> Result<PathBuf, ExperimentError> {
    let progress_dir = dir.join(PROGRESS_DIR);
    let done = resume
        && !progress_dir.exists()
        && SweepResult::read(dir).is_ok_and(|r| r.experiment == *experiment && r.shard == shard);
    if !done {
        let progress = Progress::open(&progress_dir, &(experiment, shard), resume)?;
        let result = experiment.run_resumable(shard, runner, cache, &progress)?;
        result.write(dir)?;
        progress.remove()?;
    }
    Ok(dir.join(EPISODES_JSON))
}

/// Name of a sweep's progress directory inside its experiment directory.
pub const PROGRESS_DIR: &str = "progress";

/// Merges the shard directories `inputs` (each an `out` of a sharded
/// [`reproduce`]) into `out`, experiment by experiment, and draws the figures.
/// Fails when a shard is missing or repeated, or the shards' configs differ.
pub fn merge_dirs(inputs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
    if inputs.is_empty() {
        return Err(ExperimentError::Merge {
            reason: "no input directories".into(),
        });
    }
    let mut written = Vec::new();
    for name in ["trajectory", "elements", "devices", "data-size"] {
        let file = match name {
            "trajectory" => TRAJECTORY_JSON,
            _ => EPISODES_JSON,
        };
        let dirs: Vec<PathBuf> = inputs
            .iter()
            .map(|d| d.join(name))
            .filter(|d| d.join(file).exists())
            .collect();
        if dirs.is_empty() {
            continue;
        }
        let target = out.join(name);
        match name {
            "trajectory" => {
                let mut parts = dirs.iter().map(|d| TrajectoryResult::read(d));
                let first = parts.next().ok_or_else(|| ExperimentError::Merge {
                    reason: "no trajectory".into(),
                })??;
                for p in parts {
                    if p? != first {
                        return Err(ExperimentError::Merge {
                            reason: "two different Fig. 4 results".into(),
                        });
                    }
                }
                crate::io::create_dir(&target)?;
                crate::io::write_json(&target.join(TRAJECTORY_JSON), &first)?;
            }
            _ => {
                let parts = dirs
                    .iter()
                    .map(|d| SweepResult::read(d))
                    .collect::<Result<_, _>>()?;
                SweepResult::merge(parts)?.write(&target)?;
            }
        }
        written.push(target.join(file));
        written.extend(render(&target, name)?);
    }
    if written.is_empty() {
        return Err(ExperimentError::Merge {
            reason: "no experiment data found in the input directories".into(),
        });
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper profile's experiments are the presets as they are; the RIS
    /// regime changes only the channel (Fig. 4) or the base (the sweeps).
    #[test]
    fn regimes_change_the_world_and_nothing_else() {
        let paper = Profile::quick();
        assert_eq!(paper.preset, "paper");
        assert_eq!(
            paper.trajectory().unwrap().scenario,
            ScenarioConfig::preset("fig4").unwrap()
        );
        assert_eq!(
            paper.sweep(Figure::Fig5).unwrap().sweep,
            SweepSpec::preset("fig5").unwrap()
        );
        let ris = Profile {
            preset: "ris-regime".into(),
            ..Profile::quick()
        };
        let fig4 = ris.trajectory().unwrap().scenario;
        let regime = ScenarioConfig::preset("ris-regime").unwrap();
        assert_eq!(fig4.channel, regime.channel);
        assert_eq!(
            fig4.devices,
            ScenarioConfig::preset("fig4").unwrap().devices
        );
        let sweep = ris.sweep(Figure::Fig6).unwrap().sweep;
        assert_eq!(sweep.base, "ris-regime");
        assert_eq!(sweep.values, SweepSpec::preset("fig6").unwrap().values);
        // An unknown preset is an error, not a silent default.
        let bad = Profile {
            preset: "nowhere".into(),
            ..Profile::quick()
        };
        assert!(bad.trajectory().is_err() && bad.sweep(Figure::Fig5).is_err());
    }
}
