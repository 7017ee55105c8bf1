//! [`PpoConfig`]: every PPO hyperparameter, with the reference, paper and rl-zoo presets.

use serde::{Deserialize, Serialize};

use crate::PpoError;

/// Which policy network a run trains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PolicyArch {
    /// The paper's network (Sec. V): an MLP over the flat observation with one
    /// output per move and per device.
    #[default]
    Mlp,
    /// Our design beyond the paper: one small network shared by all items, on each
    /// item's features plus the global ones, with attention-pooled move logits
    /// ([`ItemScorer`](crate::ItemScorer)). Needs an environment that reports its
    /// [`item_layout`](ris_uav_rl::Environment::item_layout); on a discrete
    /// action space (the trajectory formulation's and the fleet's moves) it
    /// outputs the move logits alone, pooled over the items.
    ItemScorer,
}

/// How an update computes the gradient of the PPO loss.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Gradients {
    /// The hand-derived backward pass ([docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md), "Performance"): the same
    /// loss and gradient as autograd (tested), in a fraction of the time for
    /// networks this small. What `ris-uav train` and `reproduce` use.
    #[default]
    Analytic,
    /// libtorch's autograd on the loss written with tensor operations: the
    /// reference. Float rounding differs from `Analytic`'s, so a seeded run follows
    /// another trajectory.
    Autograd,
}

/// Largest accepted [`PpoConfig::num_envs`]: 4096 environments. Each is a
/// whole simulator (its scenario, channels and observation buffers), so the
/// cap keeps a vector of them within a machine's memory on the largest
/// scenarios; the presets use 4 and 8.
pub const MAX_NUM_ENVS: usize = 4096;

/// Largest accepted [`PpoConfig::n_steps`]: 2^20 steps per environment per
/// rollout (ten thousand paper episodes); with [`MAX_NUM_ENVS`] it keeps the
/// batch within [`MAX_BATCH_SIZE`].
pub const MAX_N_STEPS: usize = 1 << 20;

/// Largest accepted batch `num_envs * n_steps`: 2^32 transitions, the index
/// range of the rollout buffers. Checked (with overflow) before the rollout
/// is allocated.
pub const MAX_BATCH_SIZE: usize = 1 << 32;

/// Largest accepted [`PpoConfig::update_epochs`]: 10 000 passes over a batch
/// per iteration (the presets use 4 and 20). Bounds the time of one update.
pub const MAX_UPDATE_EPOCHS: usize = 10_000;

/// Largest accepted [`PpoConfig::hidden`] and [`PpoConfig::item_hidden`]:
/// 16 384 units. One hidden-to-hidden weight matrix is then 1 GiB of `f32`
/// (the paper uses 64), the most a research network here would need.
pub const MAX_HIDDEN: i64 = 16_384;

/// Largest accepted [`PpoConfig::hidden_layers`]: 64 layers (the paper
/// uses 2). Bounds the parameters and the depth of the backward pass.
pub const MAX_HIDDEN_LAYERS: usize = 64;

/// Largest accepted [`PpoConfig::env_threads`] and [`PpoConfig::torch_threads`]:
/// 1024 threads, well past any machine's cores; more is surely a typo and
/// each thread costs a stack.
pub const MAX_THREADS: usize = 1024;

/// All hyperparameters of a PPO run, named as in CleanRL's `ppo.py`.
///
/// Three presets: [`Default`] (CleanRL's standard values, with the paper's learning
/// rate 0.002), [`PpoConfig::paper`] (the paper's literal numbers, Sec. V) and
/// [`PpoConfig::cartpole_zoo`] (rl-baselines3-zoo's tuned CartPole-v1 values).
/// [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) tabulates all three.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PpoConfig {
    /// Seeds libtorch (network init), the environments and the sampling RNG.
    pub seed: u64,
    /// Parallel environments in the `VecEnv`.
    pub num_envs: usize,
    /// Steps per environment per rollout; a rollout holds `num_envs * n_steps`
    /// transitions (the "batch"), times the environments'
    /// [`agent_rows`](ris_uav_rl::Environment::agent_rows) for several agents
    /// (checked against [`MAX_BATCH_SIZE`] when the run is built).
    pub n_steps: usize,
    /// Environment steps of the whole run (sets the number of iterations and the
    /// annealing schedules).
    pub total_timesteps: u64,
    /// Adam learning rate (the paper: 0.002).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 over the run.
    pub anneal_lr: bool,
    /// Discount factor gamma.
    pub gamma: f64,
    /// GAE lambda.
    pub gae_lambda: f64,
    /// Transitions per minibatch (SB3's `batch_size`); must divide the batch.
    pub minibatch_size: usize,
    /// Passes over the batch per iteration (SB3's `n_epochs`).
    pub update_epochs: usize,
    /// On a time-limit truncation, add `gamma * V(final observation)` to the last
    /// reward (SB3's timeout handling; CleanRL treats truncation as terminal).
    pub bootstrap_truncated: bool,
    /// Normalise advantages per minibatch (mean 0, std 1).
    pub norm_adv: bool,
    /// PPO clip range epsilon of the surrogate objective (the paper: 0.02).
    pub clip_coef: f64,
    /// Anneal the clip range linearly to 0 over the run, as rl-zoo's `lin_0.2`.
    pub anneal_clip: bool,
    /// Clip the value loss around the rollout's values with the same range.
    pub clip_vloss: bool,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Weight of the value loss, which is `0.5 * mean((V - R)^2)` (CleanRL's;
    /// SB3's `vf_coef` multiplies the un-halved MSE, so SB3's 0.5 is 1.0 here).
    pub vf_coef: f64,
    /// Global L2 norm the gradient is clipped to (`None`: no clipping).
    pub max_grad_norm: Option<f64>,
    /// Stop an iteration's epochs early once the approximate KL exceeds this.
    pub target_kl: Option<f64>,
    /// Adam epsilon (1e-5 in CleanRL and SB3).
    pub adam_eps: f64,
    /// Adam beta1.
    pub adam_beta1: f64,
    /// Adam beta2.
    pub adam_beta2: f64,
    /// Hidden units per layer of both networks (the paper: 64).
    pub hidden: i64,
    /// Hidden layers of both networks; 2 gives the paper's 3 linear layers.
    pub hidden_layers: usize,
    /// The policy network: the paper's MLP with its separate value MLP (default),
    /// or the item scorer, which computes the value too.
    #[serde(default)]
    pub policy_arch: PolicyArch,
    /// Width of the item scorer's shared encoder (unused by the MLP).
    #[serde(default = "default_item_hidden")]
    pub item_hidden: i64,
    /// How updates compute the loss's gradient (default: analytic).
    #[serde(default)]
    pub gradients: Gradients,
    /// libtorch intra-op threads (`tch::set_num_threads`); fixed for determinism.
    pub torch_threads: i32,
    /// Threads stepping the environments (results do not depend on it).
    pub env_threads: usize,
}

impl Default for PpoConfig {
    /// CleanRL `ppo.py` defaults (= SB3's where they overlap), with the paper's
    /// learning rate 0.002 instead of CleanRL's 2.5e-4.
    fn default() -> Self {
        PpoConfig {
            seed: 1,
            num_envs: 4,
            n_steps: 128,
            total_timesteps: 500_000,
            learning_rate: 0.002,
            anneal_lr: true,
            gamma: 0.99,
            gae_lambda: 0.95,
            minibatch_size: 128,
            update_epochs: 4,
            bootstrap_truncated: true,
            norm_adv: true,
            clip_coef: 0.2,
            anneal_clip: false,
            clip_vloss: true,
            ent_coef: 0.01,
            vf_coef: 0.5,
            max_grad_norm: Some(0.5),
            target_kl: None,
            adam_eps: 1e-5,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            hidden: 64,
            hidden_layers: 2,
            policy_arch: PolicyArch::Mlp,
            item_hidden: default_item_hidden(),
            gradients: Gradients::Analytic,
            torch_threads: 1,
            env_threads: 1,
        }
    }
}

/// 16: measured on the 2-core box, the encoder's cost grows with `I` times this
/// width in every update, and 32 halved the training throughput.
fn default_item_hidden() -> i64 {
    16
}

impl PpoConfig {
    /// The paper's literal numbers (Sec. V): learning rate 0.002, gamma 0.08,
    /// clip 0.02 (probably typos for 0.98 and 0.2, see PAPER-NOTES), the rest as
    /// [`Default`].
    pub fn paper() -> Self {
        PpoConfig {
            gamma: 0.08,
            clip_coef: 0.02,
            learning_rate: 0.002,
            ..Self::default()
        }
    }

    /// rl-baselines3-zoo's CartPole-v1 hyperparameters for PPO: 8 envs, n_steps 32,
    /// batch 256, 20 epochs, lr `lin_1e-3`, gamma 0.98, lambda 0.8, clip `lin_0.2`,
    /// ent 0.0, 1e5 timesteps; SB3's defaults otherwise (no value clipping,
    /// `vf_coef` 0.5 on the un-halved MSE = 1.0 here, grad norm 0.5).
    pub fn cartpole_zoo() -> Self {
        PpoConfig {
            num_envs: 8,
            n_steps: 32,
            total_timesteps: 100_000,
            learning_rate: 1e-3,
            anneal_lr: true,
            gamma: 0.98,
            gae_lambda: 0.8,
            minibatch_size: 256,
            update_epochs: 20,
            clip_coef: 0.2,
            anneal_clip: true,
            clip_vloss: false,
            ent_coef: 0.0,
            vf_coef: 1.0,
            ..Self::default()
        }
    }

    /// The setup that learns the RIS-UAV task best in our runs ([docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md)): the
    /// item scorer ([`PolicyArch::ItemScorer`]), 8 envs x 100 steps (one episode
    /// each), minibatches of 400, 4 epochs, short-horizon credit (gamma = lambda
    /// = 0.9), no entropy bonus, gradient norm clipped at 5, 1.5 M steps; the rest
    /// as [`Default`]. Pair it with progress shaping 0.5 in the environment.
    pub fn ris_uav() -> Self {
        PpoConfig {
            num_envs: 8,
            n_steps: 100,
            minibatch_size: 400,
            update_epochs: 4,
            total_timesteps: 1_500_000,
            gamma: 0.9,
            gae_lambda: 0.9,
            ent_coef: 0.0,
            max_grad_norm: Some(5.0),
            policy_arch: PolicyArch::ItemScorer,
            ..Self::default()
        }
    }

    /// Transitions per rollout: `num_envs * n_steps`.
    pub fn batch_size(&self) -> usize {
        self.num_envs * self.n_steps
    }

    /// Iterations of the whole run: `total_timesteps / batch_size`, rounded up.
    pub fn num_iterations(&self) -> u64 {
        self.total_timesteps
            .div_ceil(self.batch_size().max(1) as u64)
    }

    /// Checks every field, naming the first bad one and its value.
    pub fn validate(&self) -> Result<(), PpoError> {
        let positive_count = |field: &'static str, value: u64| {
            if value == 0 {
                Err(PpoError::InvalidCount {
                    field,
                    value,
                    expected: "must be at least 1".into(),
                })
            } else {
                Ok(())
            }
        };
        positive_count("num_envs", self.num_envs as u64)?;
        positive_count("n_steps", self.n_steps as u64)?;
        positive_count("total_timesteps", self.total_timesteps)?;
        positive_count("minibatch_size", self.minibatch_size as u64)?;
        positive_count("update_epochs", self.update_epochs as u64)?;
        positive_count("hidden_layers", self.hidden_layers as u64)?;
        positive_count("env_threads", self.env_threads as u64)?;
        if self.torch_threads < 1 {
            return Err(PpoError::OutOfRange {
                field: "torch_threads",
                value: f64::from(self.torch_threads),
                range: "[1, 2^31)",
            });
        }
        // A rollout of num_envs * n_steps transitions must fit in memory's index range.
        if self
            .num_envs
            .checked_mul(self.n_steps)
            .is_none_or(|b| b > MAX_BATCH_SIZE)
        {
            return Err(PpoError::InvalidCount {
                field: "n_steps",
                value: self.n_steps as u64,
                expected: format!(
                    "num_envs * n_steps at most MAX_BATCH_SIZE = 2^32 (num_envs = {})",
                    self.num_envs
                ),
            });
        }
        for (field, value) in [("hidden", self.hidden), ("item_hidden", self.item_hidden)] {
            if value < 1 {
                return Err(PpoError::BadDimension { field, value });
            }
            at_most(field, value as u64, MAX_HIDDEN as u64, "MAX_HIDDEN")?;
        }
        let count_at_most =
            |field, value: usize, max: usize, name| at_most(field, value as u64, max as u64, name);
        count_at_most("num_envs", self.num_envs, MAX_NUM_ENVS, "MAX_NUM_ENVS")?;
        count_at_most("n_steps", self.n_steps, MAX_N_STEPS, "MAX_N_STEPS")?;
        count_at_most(
            "update_epochs",
            self.update_epochs,
            MAX_UPDATE_EPOCHS,
            "MAX_UPDATE_EPOCHS",
        )?;
        count_at_most(
            "hidden_layers",
            self.hidden_layers,
            MAX_HIDDEN_LAYERS,
            "MAX_HIDDEN_LAYERS",
        )?;
        count_at_most("env_threads", self.env_threads, MAX_THREADS, "MAX_THREADS")?;
        count_at_most(
            "torch_threads",
            self.torch_threads as usize,
            MAX_THREADS,
            "MAX_THREADS",
        )?;
        if !self.batch_size().is_multiple_of(self.minibatch_size) {
            return Err(PpoError::InvalidCount {
                field: "minibatch_size",
                value: self.minibatch_size as u64,
                expected: format!("must divide num_envs * n_steps = {}", self.batch_size()),
            });
        }
        let range = |field: &'static str, value: f64, ok: bool, range: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(PpoError::OutOfRange {
                    field,
                    value,
                    range,
                })
            }
        };
        let lr = self.learning_rate;
        range("learning_rate", lr, lr > 0.0, "(0, inf)")?;
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        range("gamma", self.gamma, unit(self.gamma), "[0, 1]")?;
        range(
            "gae_lambda",
            self.gae_lambda,
            unit(self.gae_lambda),
            "[0, 1]",
        )?;
        range(
            "clip_coef",
            self.clip_coef,
            self.clip_coef > 0.0,
            "(0, inf)",
        )?;
        range("ent_coef", self.ent_coef, self.ent_coef >= 0.0, "[0, inf)")?;
        range("vf_coef", self.vf_coef, self.vf_coef >= 0.0, "[0, inf)")?;
        if let Some(g) = self.max_grad_norm {
            range("max_grad_norm", g, g > 0.0, "(0, inf)")?;
        }
        if let Some(k) = self.target_kl {
            range("target_kl", k, k > 0.0, "(0, inf)")?;
        }
        range("adam_eps", self.adam_eps, self.adam_eps > 0.0, "(0, inf)")?;
        let beta = |v: f64| (0.0..1.0).contains(&v);
        range(
            "adam_beta1",
            self.adam_beta1,
            beta(self.adam_beta1),
            "[0, 1)",
        )?;
        range(
            "adam_beta2",
            self.adam_beta2,
            beta(self.adam_beta2),
            "[0, 1)",
        )?;
        Ok(())
    }
}

/// [`PpoError::InvalidCount`] naming `field` and the limit `name = max` when
/// `value` exceeds it: the check of every size limit of [`PpoConfig`], for
/// the configs of learners built around one.
///
/// ```
/// use ris_uav_ppo::{MAX_UPDATE_EPOCHS, at_most};
/// assert!(at_most("epochs", 10, MAX_UPDATE_EPOCHS as u64, "MAX_UPDATE_EPOCHS").is_ok());
/// let e = at_most("epochs", u64::MAX, MAX_UPDATE_EPOCHS as u64, "MAX_UPDATE_EPOCHS").unwrap_err();
/// assert!(e.to_string().starts_with("`epochs` = 18446744073709551615: at most MAX_UPDATE_EPOCHS"));
/// ```
pub fn at_most(field: &'static str, value: u64, max: u64, name: &str) -> Result<(), PpoError> {
    if value > max {
        return Err(PpoError::InvalidCount {
            field,
            value,
            expected: format!("at most {name} = {max}"),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_literal() {
        for c in [
            PpoConfig::default(),
            PpoConfig::paper(),
            PpoConfig::cartpole_zoo(),
        ] {
            c.validate().unwrap();
        }
        let p = PpoConfig::paper();
        assert_eq!((p.gamma, p.clip_coef, p.learning_rate), (0.08, 0.02, 0.002));
        let z = PpoConfig::cartpole_zoo();
        assert_eq!(
            (z.num_envs, z.n_steps, z.minibatch_size, z.update_epochs),
            (8, 32, 256, 20)
        );
        assert_eq!(
            (
                z.learning_rate,
                z.gamma,
                z.gae_lambda,
                z.clip_coef,
                z.ent_coef
            ),
            (1e-3, 0.98, 0.8, 0.2, 0.0)
        );
        assert_eq!(z.batch_size(), 256);
    }

    #[test]
    fn bad_fields_are_named() {
        let c = PpoConfig {
            torch_threads: -2,
            ..PpoConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("-2"));
        let c = PpoConfig {
            num_envs: usize::MAX / 2,
            n_steps: 4,
            ..PpoConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("n_steps"));
        let c = PpoConfig {
            minibatch_size: 100,
            ..PpoConfig::default()
        };
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "`minibatch_size` = 100: must divide num_envs * n_steps = 512"
        );
        let c = PpoConfig {
            gamma: 1.5,
            ..PpoConfig::default()
        };
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "`gamma` must lie in [0, 1], got 1.5"
        );
        let c = PpoConfig {
            target_kl: Some(-1.0),
            ..PpoConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(PpoError::OutOfRange {
                field: "target_kl",
                ..
            })
        ));
    }

    #[test]
    fn serde_round_trip_and_unknown_fields() {
        let c = PpoConfig::cartpole_zoo();
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<PpoConfig>(&json).unwrap(), c);
        let bad = json.replacen("\"seed\"", "\"sed\"", 1);
        assert!(serde_json::from_str::<PpoConfig>(&bad).is_err());
    }
}
