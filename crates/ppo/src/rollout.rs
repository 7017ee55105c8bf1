//! [`Rollout`]: the transitions of one PPO iteration, time-major (`[T, N, ...]`),
//! in caller-owned buffers reused every iteration.

use tch::Tensor;

use crate::{ActionBatch, ActionHead, Gae, PpoError, gae};

/// `n_steps` steps of `num_envs` environments.
#[derive(Debug)]
pub struct Rollout {
    /// Steps per environment `T`.
    pub n_steps: usize,
    /// Environments `N`.
    pub num_envs: usize,
    /// Observation length.
    pub obs_len: usize,
    /// `[T, N, obs_len]` observations the actions were taken in.
    pub obs: Vec<f32>,
    /// `[T, N]` choices.
    pub choice: Vec<i64>,
    /// `[T, N]` log-probabilities under the rollout policy.
    pub logp: Vec<f32>,
    /// `[T, N]` critic values.
    pub values: Vec<f32>,
    /// `[T, N]` rewards.
    pub rewards: Vec<f32>,
    /// `[T, N]` episode ended after the step (terminated or truncated).
    pub dones: Vec<bool>,
    /// `[T, N, n]` forbidden choices (categorical head).
    pub choice_forbidden: Vec<bool>,
    /// Whether any choice was forbidden in this rollout.
    pub any_forbidden: bool,
    /// `[T, N, K]` items drawn, padded.
    pub subset: Vec<i64>,
    /// `[T, N, K]` 1 for a real draw.
    pub drawn: Vec<f32>,
    /// `[T, N, K, I]` items forbidden at each draw.
    pub subset_forbidden: Vec<bool>,
    /// `[T, N]` GAE advantages.
    pub advantages: Vec<f32>,
    /// `[T, N]` returns (advantages + values).
    pub returns: Vec<f32>,
    /// `[T, N]` a teacher's choice in the state, `-1` for none (imitation).
    pub teacher: Vec<i64>,
    column: [Vec<f32>; 5],
    column_done: Vec<bool>,
}

impl Rollout {
    /// Buffers for `n_steps` x `num_envs` transitions of the given head.
    pub fn new(n_steps: usize, num_envs: usize, obs_len: usize, head: &ActionHead) -> Self {
        let b = n_steps * num_envs;
        let (k, items) = (head.max_drawn(), head.mask_len());
        let forbidden_len = match head {
            ActionHead::Categorical { n } => b * n,
            ActionHead::ChoiceAndSubset { .. } => 0,
        };
        Rollout {
            n_steps,
            num_envs,
            obs_len,
            obs: vec![0.0; b * obs_len],
            choice: vec![0; b],
            logp: vec![0.0; b],
            values: vec![0.0; b],
            rewards: vec![0.0; b],
            dones: vec![false; b],
            choice_forbidden: vec![false; forbidden_len],
            any_forbidden: false,
            subset: vec![0; b * k],
            drawn: vec![0.0; b * k],
            subset_forbidden: vec![false; b * k * items],
            advantages: vec![0.0; b],
            returns: vec![0.0; b],
            teacher: vec![-1; b],
            column: std::array::from_fn(|_| vec![0.0; n_steps]),
            column_done: vec![false; n_steps],
        }
    }

    /// Transitions held: `T * N`.
    pub fn len(&self) -> usize {
        self.n_steps * self.num_envs
    }

    /// Never true for a valid configuration.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// GAE for every environment's column (`last_values[i]`: value after the last
    /// step of environment `i`).
    pub fn compute_advantages(&mut self, params: Gae, last_values: &[f32]) -> Result<(), PpoError> {
        let (t_len, n) = (self.n_steps, self.num_envs);
        for (env, &last) in last_values.iter().enumerate().take(n) {
            let [r, v, a, ret, _] = &mut self.column;
            for t in 0..t_len {
                r[t] = self.rewards[t * n + env];
                v[t] = self.values[t * n + env];
                self.column_done[t] = self.dones[t * n + env];
            }
            gae(params, r, v, &self.column_done, last, a, ret)?;
            for t in 0..t_len {
                self.advantages[t * n + env] = a[t];
                self.returns[t * n + env] = ret[t];
            }
        }
        Ok(())
    }

    /// The whole rollout as tensors for the update.
    pub fn tensors(&self, head: &ActionHead) -> RolloutTensors {
        let b = self.len() as i64;
        let k = head.max_drawn() as i64;
        let items = head.mask_len() as i64;
        let actions = match head {
            ActionHead::Categorical { n } => ActionBatch {
                choice: Tensor::from_slice(&self.choice),
                choice_forbidden: self
                    .any_forbidden
                    .then(|| Tensor::from_slice(&self.choice_forbidden).view([b, *n as i64])),
                subset: None,
                drawn: None,
                subset_forbidden: None,
            },
            ActionHead::ChoiceAndSubset { .. } => {
                let has = k > 0;
                ActionBatch {
                    choice: Tensor::from_slice(&self.choice),
                    choice_forbidden: None,
                    subset: has.then(|| Tensor::from_slice(&self.subset).view([b, k])),
                    drawn: has.then(|| Tensor::from_slice(&self.drawn).view([b, k])),
                    subset_forbidden: has
                        .then(|| Tensor::from_slice(&self.subset_forbidden).view([b, k, items])),
                }
            }
        };
        RolloutTensors {
            obs: Tensor::from_slice(&self.obs).view([b, self.obs_len as i64]),
            actions,
            logp: Tensor::from_slice(&self.logp),
            values: Tensor::from_slice(&self.values),
            advantages: Tensor::from_slice(&self.advantages),
            returns: Tensor::from_slice(&self.returns),
            teacher: Tensor::from_slice(&self.teacher),
        }
    }
}

/// A rollout (or a minibatch of one) as libtorch tensors.
#[derive(Debug)]
pub struct RolloutTensors {
    /// `[B, obs_len]`.
    pub obs: Tensor,
    /// The stored actions.
    pub actions: ActionBatch,
    /// `[B]` rollout log-probabilities.
    pub logp: Tensor,
    /// `[B]` rollout values.
    pub values: Tensor,
    /// `[B]` advantages.
    pub advantages: Tensor,
    /// `[B]` returns.
    pub returns: Tensor,
    /// `[B]` int64 teacher's choices, `-1` for none.
    pub teacher: Tensor,
}

impl RolloutTensors {
    /// The rows `index` (`[M]` int64) of every tensor.
    pub fn select(&self, index: &Tensor) -> RolloutTensors {
        let pick = |t: &Tensor| t.index_select(0, index);
        let opt = |t: &Option<Tensor>| t.as_ref().map(pick);
        RolloutTensors {
            obs: pick(&self.obs),
            actions: ActionBatch {
                choice: pick(&self.actions.choice),
                choice_forbidden: opt(&self.actions.choice_forbidden),
                subset: opt(&self.actions.subset),
                drawn: opt(&self.actions.drawn),
                subset_forbidden: opt(&self.actions.subset_forbidden),
            },
            logp: pick(&self.logp),
            values: pick(&self.values),
            advantages: pick(&self.advantages),
            returns: pick(&self.returns),
            teacher: pick(&self.teacher),
        }
    }
}
