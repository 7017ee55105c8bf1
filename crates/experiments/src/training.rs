//! [`TrainingConfig`] and [`train_agent`]: one PPO agent per world.
//!
//! **One network per sweep point.** The paper's observation (eq. 14) has
//! `6 I + 3` entries, so one MLP cannot span Fig. 6's `I = 10..50` without
//! padding absent devices with fake ones, which changes the MDP the network
//! sees; and a point's best policy depends on `M`, `I` and `Z` anyway. So every
//! sweep point gets its own agent, trained on freshly generated scenarios of
//! that point's config, as the paper's per-figure results imply.

use ris_uav_env::{EnvConfig, PhaseMethod, RisUavEnv, Shaping, UavAction};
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
}

impl TrainingConfig {
    /// A short budget for `reproduce --quick`: [`PpoConfig::ris_uav`] (the item
    /// scorer and the setup that beats the paper's baselines in docs/ppo.md) with
    /// 400 000 env steps (500 iterations of 8 x 100 steps) per agent, progress
    /// shaping 0.5, one agent per point shared by the DRL phase methods. Set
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
        }
    }

    /// The full budget: [`PpoConfig::ris_uav`] with its 1.5 M env steps
    /// (1 875 iterations of 8 x 100 steps; the paper's Fig. 3 converges after
    /// about 500 iterations of its own size), progress shaping 0.5, one agent per
    /// point and DRL phase method.
    pub fn full() -> Self {
        TrainingConfig {
            ppo: PpoConfig::ris_uav(),
            shaping: 0.5,
            per_phase_method: true,
        }
    }

    /// Checks the PPO config and the shaping weight.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.ppo.validate()?;
        if !(self.shaping.is_finite() && self.shaping >= 0.0) {
            return Err(ExperimentError::Invalid {
                field: "training.shaping",
                value: self.shaping.to_string(),
                expected: "a finite number >= 0",
            });
        }
        Ok(())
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
pub struct TrainedAgent {
    /// The agent after the last iteration.
    pub agent: Agent<UavAction>,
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
