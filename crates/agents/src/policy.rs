//! Trained [`Agent`]s as environment [`Policy`]s, so the same evaluation code
//! compares them with the baselines: [`AgentPolicy`] (the paper's formulation)
//! and [`ControllerPolicy`] (ours, the trajectory formulation).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EnvError, Move, Policy, RisUavEnv, TrajectoryView, UavAction};
use ris_uav_rl::Environment;

use ris_uav_ppo::{Agent, PpoError};

/// An [`Agent`] acting on [`RisUavEnv`]: it reads the observation and the action
/// mask and either takes the most probable action (`greedy`) or samples one from
/// a ChaCha8 stream reseeded by [`Policy::reset`].
#[derive(Debug)]
pub struct AgentPolicy {
    agent: Agent<UavAction>,
    greedy: bool,
    rng: ChaCha8Rng,
    obs: Vec<f32>,
    mask: Vec<bool>,
}

impl AgentPolicy {
    /// Wraps `agent`; `greedy` picks the mode instead of sampling.
    pub fn new(agent: Agent<UavAction>, greedy: bool) -> Self {
        AgentPolicy {
            agent,
            greedy,
            rng: ChaCha8Rng::seed_from_u64(0),
            obs: Vec::new(),
            mask: Vec::new(),
        }
    }

    /// The wrapped agent.
    pub fn agent(&self) -> &Agent<UavAction> {
        &self.agent
    }
}

impl Policy for AgentPolicy {
    fn name(&self) -> &str {
        if self.greedy {
            "ppo-greedy"
        } else {
            "ppo-sampled"
        }
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5050_4F5F_4143_5421);
    }

    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        self.obs.resize(env.observation_len(), 0.0);
        self.mask.resize(env.scenario().devices.len(), false);
        env.observe(&mut self.obs)?;
        env.action_mask(&mut self.mask)?;
        self.agent
            .act(&self.obs, &self.mask, self.greedy, &mut self.rng)
            .map_err(|e| EnvError::PolicyFailed {
                policy: self.name().to_string(),
                reason: e.to_string(),
            })
    }
}

/// A learned controller of the trajectory formulation (an [`Agent`] trained on
/// a [`TrajectoryEnv`](ris_uav_env::TrajectoryEnv)) playing the paper's MDP:
/// each slot it reads the formulation's view of the [`RisUavEnv`] state,
/// chooses the move (most probable, or sampled from a ChaCha8 stream reseeded
/// by [`Policy::reset`]) and plays it with the rule's schedule.
#[derive(Debug)]
pub struct ControllerPolicy {
    agent: Agent<usize>,
    view: TrajectoryView,
    greedy: bool,
    rng: ChaCha8Rng,
    obs: Vec<f32>,
    mask: [bool; Move::ALL.len()],
}

impl ControllerPolicy {
    /// Wraps `agent`, which must have been trained on the observation of
    /// `view`; `greedy` picks the most probable move instead of sampling.
    pub fn new(agent: Agent<usize>, view: TrajectoryView, greedy: bool) -> Result<Self, PpoError> {
        if agent.shape().observation_len != view.observation_len() {
            return Err(PpoError::LengthMismatch {
                field: "controller observation",
                got: view.observation_len(),
                expected: agent.shape().observation_len,
            });
        }
        Ok(ControllerPolicy {
            obs: vec![0.0; view.observation_len()],
            agent,
            view,
            greedy,
            rng: ChaCha8Rng::seed_from_u64(0),
            mask: [true; Move::ALL.len()],
        })
    }

    /// The wrapped agent.
    pub fn agent(&self) -> &Agent<usize> {
        &self.agent
    }
}

impl Policy for ControllerPolicy {
    fn name(&self) -> &str {
        if self.greedy {
            "drl-ours"
        } else {
            "drl-ours-sampled"
        }
    }

    fn reset(&mut self, seed: u64) {
        self.view.reset();
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4354_524C_5F4F_5552);
    }

    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        self.view.observe(env, &mut self.obs)?;
        self.view.action_mask(env, &mut self.mask)?;
        let choice = self
            .agent
            .act(&self.obs, &self.mask, self.greedy, &mut self.rng)
            .map_err(|e| EnvError::PolicyFailed {
                policy: "drl-ours".to_string(),
                reason: e.to_string(),
            })?;
        self.view.action_for(env, choice)
    }
}
