//! [`TrainingConfig`] and [`train_agent`]: one PPO agent per world.
//!
//! **One network per sweep point.** The paper's observation (eq. 14) has
//! `6 I + 3` entries, so one MLP cannot span Fig. 6's `I = 10..50` without
//! padding absent devices with fake ones, which changes the MDP the network
//! sees; and a point's best policy depends on `M`, `I` and `Z` anyway. So every
//! sweep point gets its own agent, trained on freshly generated scenarios of
//! that point's config, as the paper's per-figure results imply.
//!
//! **Several training seeds.** A trained agent is one draw from its training
//! run's randomness; every DRL (method, point) is trained once per seed of
//! [`TrainingConfig::seeds`], so that the figures can show the spread between
//! runs beside the spread between test scenarios.

use ris_uav_agents::{
    ControllerConfig, FleetControllerConfig, train_controller, train_fleet_controller,
};
use ris_uav_env::{EnvConfig, ObjectiveKind, PhaseMethod, RisUavEnv, Shaping, UavAction};
use ris_uav_ppo::{Agent, IterationStats, Ppo, PpoConfig};
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;

/// How the DRL agents are trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingConfig {
    /// PPO hyperparameters; `seed` is replaced by each agent's seed.
    pub ppo: PpoConfig,
    /// Reward shaping weight for partial uploads during training
    /// ([`Shaping::progress_weight`]; evaluation always uses the paper's reward).
    pub shaping: f64,
    /// Train a separate agent for each DRL phase method (random phases, no RIS,
    /// exact single-user) instead of evaluating the BCD-trained agent of the
    /// point with the other phase methods.
    pub per_phase_method: bool,
    /// The training seeds: each DRL (method, point) is trained once per seed
    /// (the `ppo.seed` and `controller.ppo.seed` are replaced by it).
    pub seeds: Vec<u64>,
    /// How the learned controller of "DRL + BCD (ours)" is trained
    /// ([`train_controller`]: imitation of the planner, then PPO on the paper's
    /// reward; the profiles set its `teacher_threads` to 1, since agents
    /// already train in parallel).
    pub controller: ControllerConfig,
    /// How the multi-UAV controller of "MARL + BCD (ours)" is trained
    /// (`None`: [`FleetTraining::default`]). Absent from files when `None`,
    /// so that a sweep without it writes what it always wrote.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fleet: Option<FleetTraining>,
}

/// How the multi-UAV controller of a sweep is trained: one policy shared by
/// the UAVs ([`train_fleet_controller`]), trained with a fixed number of
/// UAVs whatever the point's `U`, since its input does not depend on `U`:
/// a sweep over `U` trains one agent per training seed and flies it at every
/// point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetTraining {
    /// The recipe (its `controller.ppo.seed` is replaced by each agent's
    /// training seed).
    pub controller: FleetControllerConfig,
    /// The UAVs of the training world (1 to `MAX_UAVS`).
    pub uavs: u32,
}

impl Default for FleetTraining {
    /// [`FleetControllerConfig::ours`] (its teacher on one thread, since
    /// agents train in parallel) with 3 UAVs.
    fn default() -> Self {
        let mut controller = FleetControllerConfig::ours();
        controller.controller.teacher_threads = 1;
        FleetTraining {
            controller,
            uavs: 3,
        }
    }
}

/// Most training seeds per (method, point).
pub const MAX_TRAINING_SEEDS: usize = 1_000;

impl TrainingConfig {
    /// A short budget for `reproduce --quick`: [`PpoConfig::ris_uav`] (the item
    /// scorer and the setup that beats the paper's baselines in [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md)) with
    /// 400 000 env steps (500 iterations of 8 x 100 steps) per agent, progress
    /// shaping 0.5, one agent per point shared by the DRL phase methods, one
    /// training seed; the controller imitates 150 planner episodes and then
    /// trains 80 000 PPO steps ([`TrainingConfig::quick_controller`]). Set
    /// `ppo.policy_arch` to [`PolicyArch::Mlp`](ris_uav_ppo::PolicyArch::Mlp) for the paper's network.
    ///
    /// Both budgets train with the library's default gradient path
    /// ([`Gradients::Analytic`](ris_uav_ppo::Gradients::Analytic)), as `ris-uav train` does.
    pub fn quick() -> Self {
        TrainingConfig {
            ppo: PpoConfig {
                total_timesteps: 400_000,
                ..PpoConfig::ris_uav()
            },
            shaping: 0.5,
            per_phase_method: false,
            seeds: vec![1],
            controller: Self::quick_controller(),
            fleet: None,
        }
    }

    /// [`ControllerConfig::ours`] cut to a quick run's budget: 150 teacher
    /// episodes, 20 imitation epochs, 80 000 PPO steps.
    pub fn quick_controller() -> ControllerConfig {
        let mut c = ControllerConfig::ours();
        c.teacher_episodes = 150;
        c.imitation_epochs = 20;
        c.ppo.total_timesteps = 80_000;
        c.teacher_threads = 1;
        c
    }

    /// [`ControllerConfig::ours`] at the full profile's budget: 400 teacher
    /// episodes, 40 imitation epochs, 300 000 PPO steps (`ours()` itself, 2 000
    /// episodes and 2.5 M steps, takes about 5 minutes per agent).
    pub fn full_controller() -> ControllerConfig {
        let mut c = ControllerConfig::ours();
        c.teacher_episodes = 400;
        c.ppo.total_timesteps = 300_000;
        c.teacher_threads = 1;
        c
    }

    /// The full profile's budget, sized so that both regimes' reproduction
    /// (three training seeds, 500 test scenarios) fits about 90 minutes of a
    /// 2-core machine: [`PpoConfig::ris_uav`] with 500 000 env steps (625
    /// iterations of 8 x 100 steps; the paper's Fig. 3 converges after about
    /// 500 iterations of its own size; `PpoConfig::ris_uav`'s own 1.5 M steps
    /// serve more, [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md), at three times the cost), progress shaping 0.5,
    /// one agent per point and seed shared by the DRL phase methods, three
    /// training seeds; the controller at [`TrainingConfig::full_controller`].
    pub fn full() -> Self {
        TrainingConfig {
            ppo: PpoConfig {
                total_timesteps: 500_000,
                ..PpoConfig::ris_uav()
            },
            seeds: vec![1, 2, 3],
            controller: Self::full_controller(),
            ..Self::quick()
        }
    }

    /// Checks the PPO and controller configs, the shaping weight and the seeds
    /// (at least one, each once, at most [`MAX_TRAINING_SEEDS`]).
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.ppo.validate()?;
        self.controller.validate()?;
        if let Some(f) = &self.fleet {
            f.controller.validate()?;
            if !(1..=ris_uav_scenario::MAX_UAVS).contains(&f.uavs) {
                return Err(ExperimentError::Invalid {
                    field: "training.fleet.uavs",
                    value: f.uavs.to_string(),
                    expected: "1 to MAX_UAVS UAVs",
                });
            }
        }
        if self.seeds.is_empty() || self.seeds.len() > MAX_TRAINING_SEEDS {
            return Err(ExperimentError::Invalid {
                field: "training.seeds",
                value: format!("{} seeds", self.seeds.len()),
                expected: "1 to 1000 training seeds",
            });
        }
        for (k, s) in self.seeds.iter().enumerate() {
            if self.seeds[..k].contains(s) {
                return Err(ExperimentError::Invalid {
                    field: "training.seeds",
                    value: s.to_string(),
                    expected: "each training seed once",
                });
            }
        }
        if !(self.shaping.is_finite() && self.shaping >= 0.0) {
            return Err(ExperimentError::Invalid {
                field: "training.shaping",
                value: self.shaping.to_string(),
                expected: "a finite number >= 0",
            });
        }
        Ok(())
    }

    /// How the multi-UAV controller is trained: [`fleet`](Self::fleet), or
    /// [`FleetTraining::default`] when it is `None`.
    pub fn fleet_training(&self) -> FleetTraining {
        self.fleet.clone().unwrap_or_default()
    }

    /// The world and phase method the agent of a DRL method is trained in:
    /// with [`per_phase_method`](Self::per_phase_method) "no RIS" trains on the
    /// point's world with `M = 0` and BCD (the same MDP), the others on their own
    /// phase method; otherwise every DRL method uses the point's BCD agent.
    pub fn agent_world(
        &self,
        point: &ScenarioConfig,
        phases: PhaseMethod,
    ) -> (ScenarioConfig, PhaseMethod) {
        match (self.per_phase_method, phases) {
            (true, PhaseMethod::NoRis) => {
                let mut world = point.clone();
                world.ris.elements = 0;
                (world, PhaseMethod::Bcd)
            }
            (true, p) => (point.clone(), p),
            (false, _) => (point.clone(), PhaseMethod::Bcd),
        }
    }
}

/// A trained agent and its training curve (one row per PPO iteration).
#[derive(Debug)]
pub struct TrainedAgent<A = UavAction> {
    /// The agent after the last iteration.
    pub agent: Agent<A>,
    /// What each iteration did.
    pub log: Vec<IterationStats>,
}

/// Trains one agent with PPO on scenarios drawn from `scenario`, phases set by
/// `phases`, seeded `seed`. Deterministic: the same arguments give the same
/// weights (libtorch runs single-threaded per agent).
pub fn train_agent(
    scenario: &ScenarioConfig,
    phases: PhaseMethod,
    training: &TrainingConfig,
    seed: u64,
) -> Result<TrainedAgent, ExperimentError> {
    training.validate()?;
    let config = PpoConfig {
        seed,
        ..training.ppo.clone()
    };
    let env = EnvConfig {
        phases,
        shaping: Shaping {
            progress_weight: training.shaping,
        },
        ..EnvConfig::default()
    };
    let envs = (0..config.num_envs)
        .map(|_| RisUavEnv::new(scenario.clone(), env))
        .collect::<Result<Vec<_>, _>>()?;
    let mut ppo = Ppo::new(config, envs)?;
    let mut log = Vec::new();
    while !ppo.is_done() {
        log.push(ppo.train_iteration()?);
    }
    Ok(TrainedAgent {
        agent: ppo.into_agent(),
        log,
    })
}

/// Trains the learned controller of "DRL + BCD (ours)" on scenarios drawn from
/// `scenario` with BCD phases and the paper's reward, seeded `seed`
/// ([`train_controller`] with `training.controller`). The log holds the PPO
/// iterations after the imitation. Deterministic like [`train_agent`].
pub fn train_controller_agent(
    scenario: &ScenarioConfig,
    training: &TrainingConfig,
    seed: u64,
) -> Result<TrainedAgent<usize>, ExperimentError> {
    training.validate()?;
    let mut config = training.controller.clone();
    config.ppo.seed = seed;
    let mut log = Vec::new();
    let (ppo, _) = train_controller(scenario, EnvConfig::default(), &config, |s| {
        log.push(s.clone());
        Ok(())
    })?;
    Ok(TrainedAgent {
        agent: ppo.into_agent(),
        log,
    })
}

/// The world the multi-UAV controller of a point is trained in: the point's
/// with [`FleetTraining::uavs`] UAVs at the default spread.
pub fn fleet_training_world(point: &ScenarioConfig, fleet: &FleetTraining) -> ScenarioConfig {
    let mut world = point.clone();
    world.fleet.uavs = fleet.uavs;
    world.fleet.starts.clear();
    world
}

/// Trains the multi-UAV controller of "MARL + BCD (ours)" on scenarios drawn
/// from `world` (see [`fleet_training_world`]) with BCD phases and the
/// `objective`, seeded `seed` ([`train_fleet_controller`] with
/// `training.fleet`). The log holds the PPO iterations after the imitation.
/// Deterministic like [`train_agent`].
pub fn train_fleet_agent(
    world: &ScenarioConfig,
    objective: ObjectiveKind,
    training: &TrainingConfig,
    seed: u64,
) -> Result<TrainedAgent<usize>, ExperimentError> {
    training.validate()?;
    let mut config = training.fleet_training().controller;
    config.controller.ppo.seed = seed;
    let env = EnvConfig {
        objective,
        ..EnvConfig::default()
    };
    let mut log = Vec::new();
    let (ppo, _) = train_fleet_controller(world, env, &config, |s| {
        log.push(s.clone());
        Ok(())
    })?;
    Ok(TrainedAgent {
        agent: ppo.into_agent(),
        log,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both profiles validate; no seeds, a repeated seed or too many seeds are
    /// errors naming the field.
    #[test]
    fn training_seeds_are_checked() {
        TrainingConfig::quick().validate().unwrap();
        TrainingConfig::full().validate().unwrap();
        for seeds in [
            vec![],
            vec![1, 2, 1],
            (0..=MAX_TRAINING_SEEDS as u64).collect(),
        ] {
            let config = TrainingConfig {
                seeds,
                ..TrainingConfig::quick()
            };
            let err = config.validate().unwrap_err();
            assert!(err.to_string().contains("training.seeds"), "{err}");
        }
        let mut config = TrainingConfig::quick();
        config.controller.teacher_episodes = 0;
        assert!(config.validate().is_err());
    }
}
