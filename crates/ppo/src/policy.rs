//! A trained [`Agent`] as an environment [`Policy`], so the same evaluation code
//! compares it with the baselines.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EnvError, Environment, Policy, RisUavEnv, UavAction};

use crate::Agent;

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
