//! Expert iteration for a fleet (Anthony et al., "Thinking Fast and Slow
//! with Deep Learning and Tree Search", 2017): the lookahead over the trained
//! controller ([`Lookahead`], centralised: it copies the world) is the
//! expert, and the controller, which acts on each UAV's own observation, is
//! fitted to the expert's moves, so that what the lookahead finds is flown
//! without the world's model at execution.
//!
//! The data is DAgger's (Ross et al., 2011): on training scenarios of the
//! run seed, in every state the lookahead labels every UAV's move, and the
//! controller's own greedy move is flown (the lookahead's with probability
//! [`ExpertIterationConfig::teacher_share`] per UAV), so the labels are
//! given where the controller's own mistakes lead.
//!
//! Measured on the `multi-uav` preset (docs/marl.md, "Expert iteration"),
//! the fitted controller flies no better than before: the lookahead's
//! changes to the controller's moves rest on what one UAV's row does not
//! show. The functions stay for other worlds, views and experts.
//!
//! ```no_run
//! use std::path::Path;
//! use ris_uav_env::{EnvConfig, ObjectiveKind};
//! use ris_uav_ppo::Ppo;
//! use ris_uav_agents::{ExpertIterationConfig, FleetControllerConfig, fleet_envs, improve_by_lookahead};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! let world = ScenarioConfig::preset("multi-uav")?;
//! let fleet = FleetControllerConfig::ours();
//! // The lookahead looks for the lowest age.
//! let env = EnvConfig { objective: ObjectiveKind::Aoi, ..EnvConfig::default() };
//! let mut ppo = Ppo::resume(Path::new("runs/ippo-1"), fleet_envs(&world, env, &fleet)?)?;
//! let stats = improve_by_lookahead(&mut ppo, &world, env, &fleet, &ExpertIterationConfig::default())?;
//! println!("agreement with the expert {:.3}", stats.agreement);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EnvConfig, FleetEnv, RisUavEnv};
use ris_uav_rl::{Environment, episode_seed};
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::controller::{demonstrations_on_threads, max_threads};
use ris_uav_ppo::{
    Actor, Agent, Demonstrations, ImitationStats, Ppo, PpoError, collect_joint_demonstrations,
};

use crate::{FleetControllerConfig, Lookahead, LookaheadConfig};

/// Stream of the expert iteration's scenarios, apart from the teacher's and
/// the roll-in's.
const EXPERT_STREAM: usize = usize::MAX - 4;

/// Settings of the expert iteration ([`fleet_lookahead_demonstrations`],
/// [`fit_to_expert`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExpertIterationConfig {
    /// Training scenarios labelled by the lookahead (at least 1).
    pub episodes: u64,
    /// The expert: the lookahead over the controller.
    pub lookahead: LookaheadConfig,
    /// Reward, in the world's units, by which another move must beat the
    /// controller's own before the label changes ([`Lookahead::with_min_gain`];
    /// at least 0). The lookahead's trials tell many moves apart by a
    /// trifle that one UAV's observation cannot show; a margin keeps the
    /// labels that matter.
    pub min_gain: f64,
    /// Probability, per UAV and slot, that the lookahead's move is flown
    /// instead of the controller's (in `[0, 1]`; 1 flies the expert).
    pub teacher_share: f64,
    /// Passes over the labelled states (at least 1).
    pub epochs: usize,
    /// Adam's learning rate of the fit (positive, finite).
    pub learning_rate: f64,
}

impl Default for ExpertIterationConfig {
    /// 160 scenarios, a lookahead of 20 slots, a margin of 0.05 (with the
    /// AoI objective: 5 slots of one device's age among 100), the
    /// controller flying, 10 epochs at 1e-4.
    fn default() -> Self {
        ExpertIterationConfig {
            episodes: 160,
            lookahead: LookaheadConfig {
                horizon_slots: 20,
                sweeps: 1,
            },
            min_gain: 0.05,
            teacher_share: 0.0,
            epochs: 10,
            learning_rate: 1e-4,
        }
    }
}

impl ExpertIterationConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), PpoError> {
        self.lookahead.validate()?;
        for (field, value) in [
            ("expert_iteration.episodes", self.episodes),
            ("expert_iteration.epochs", self.epochs as u64),
        ] {
            if value == 0 {
                return Err(PpoError::InvalidCount {
                    field,
                    value,
                    expected: "at least 1".into(),
                });
            }
        }
        if !(self.min_gain.is_finite() && self.min_gain >= 0.0) {
            return Err(PpoError::OutOfRange {
                field: "expert_iteration.min_gain",
                value: self.min_gain,
                range: "[0, inf)",
            });
        }
        if !(0.0..=1.0).contains(&self.teacher_share) {
            return Err(PpoError::OutOfRange {
                field: "expert_iteration.teacher_share",
                value: self.teacher_share,
                range: "[0, 1]",
            });
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(PpoError::OutOfRange {
                field: "expert_iteration.learning_rate",
                value: self.learning_rate,
                range: "(0, inf)",
            });
        }
        Ok(())
    }
}

/// The expert's labels on `expert.episodes` training scenarios of the run
/// seed (module docs), from the expert stream's scenario `first` on, on
/// `config.controller.teacher_threads` threads: one demonstration per UAV
/// and slot, the lookahead over `agent` choosing the label, the team's
/// discounted return (of the world's objective, `env_config.objective`) as
/// each row's value target. Each episode is a function of its seed, so the
/// result does not depend on the threads.
pub fn fleet_lookahead_demonstrations(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
    agent: &Agent<usize>,
    expert: &ExpertIterationConfig,
    first: u64,
) -> Result<Demonstrations, PpoError> {
    expert.validate()?;
    let c = &config.controller;
    let seeds: Vec<u64> = (first..first.saturating_add(expert.episodes))
        .map(|k| episode_seed(c.ppo.seed, EXPERT_STREAM, k))
        .collect();
    // libtorch's variables are not shared between threads: per part, a copy
    // that flies and one the lookahead runs.
    let parts = seeds.len().min(max_threads(c.teacher_threads));
    let copies = (0..parts)
        .map(|_| Ok((agent.try_clone()?, agent.try_clone()?)))
        .collect::<Result<Vec<_>, PpoError>>()?;
    let copies = std::sync::Mutex::new(copies);
    demonstrations_on_threads(
        &seeds,
        c.teacher_threads,
        "fleet expert iteration",
        |part| {
            let (learner, mut base) = copies
                .lock()
                .map_err(|_| PpoError::ThreadPanicked {
                    what: "fleet expert iteration",
                })?
                .pop()
                .ok_or(PpoError::ThreadPanicked {
                    what: "fleet expert iteration (no agent copy left)",
                })?;
            let mut env = FleetEnv::new(
                RisUavEnv::new(world.clone(), env_config).map_err(PpoError::env)?,
                config.training_view(),
            )
            .map_err(PpoError::env)?;
            let mut lookahead = Lookahead::new(expert.lookahead)?.with_min_gain(expert.min_gain)?;
            let mut joint = Vec::new();
            let mut demos = Demonstrations::new(env.observation_len(), 5);
            for &episode in part {
                // Draws which UAVs fly the expert's move, from the episode's seed.
                let mut rng = ChaCha8Rng::seed_from_u64(episode);
                let mut failure = None;
                let played = collect_joint_demonstrations(
                    &mut env,
                    [episode],
                    Actor::Learner {
                        agent: &learner,
                        teacher_share: expert.teacher_share,
                    },
                    |e: &FleetEnv, labels: &mut [usize]| {
                        if let Err(err) = lookahead.moves(&mut base, e, &mut joint) {
                            // The closure speaks the env crate's errors: keep the
                            // lookahead's own to return it.
                            let reason = err.to_string();
                            failure = Some(err);
                            return Err(ris_uav_env::EnvError::PolicyFailed {
                                policy: "lookahead".into(),
                                reason,
                            });
                        }
                        labels.copy_from_slice(&joint);
                        Ok(())
                    },
                    c.ppo.gamma,
                    &mut rng,
                );
                if let Some(err) = failure {
                    return Err(err);
                }
                demos.extend(&played?)?;
            }
            Ok(demos)
        },
    )
}

/// The expert iteration phase on a trained run: the expert's labels
/// ([`fleet_lookahead_demonstrations`], from the expert stream's first
/// scenario), then [`fit_to_expert`].
pub fn improve_by_lookahead(
    ppo: &mut Ppo<FleetEnv>,
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
    expert: &ExpertIterationConfig,
) -> Result<ImitationStats, PpoError> {
    let demos = fleet_lookahead_demonstrations(world, env_config, config, ppo.agent(), expert, 0)?;
    fit_to_expert(ppo, &demos, config, expert)
}

/// `expert.epochs` epochs of the imitation's fit ([`Ppo::imitate`], the
/// controller's minibatch) at `expert.learning_rate` on the expert's
/// labels, the policy only: the value targets are the returns of the
/// lookahead's objective, which need not be the one the value learned.
pub fn fit_to_expert(
    ppo: &mut Ppo<FleetEnv>,
    demos: &Demonstrations,
    config: &FleetControllerConfig,
    expert: &ExpertIterationConfig,
) -> Result<ImitationStats, PpoError> {
    expert.validate()?;
    ppo.imitate_with_value_coef(
        demos,
        expert.epochs,
        config.controller.imitation_minibatch,
        expert.learning_rate,
        0.0,
    )
}
