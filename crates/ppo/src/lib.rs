//! Proximal Policy Optimization on [`tch`] (libtorch) for any environment of
//! the [`ris_uav_rl`] protocol: the RIS-UAV paper's Algorithm 1, written the
//! way CleanRL's `ppo.py` writes it. It knows nothing of RIS or UAVs; the
//! world's learned controllers are built on it in `ris-uav-agents`.
//!
//! ```
//! use ris_uav_ppo::{Ppo, PpoConfig};
//! use ris_uav_rl::{ActionSpace, CartPole, Environment, RlError, Transition};
//!
//! // rl-zoo's CartPole hyperparameters, 8 environments, 4 iterations.
//! let config = PpoConfig { total_timesteps: 1024, ..PpoConfig::cartpole_zoo() };
//! let envs = (0..config.num_envs).map(|_| CartPole::new()).collect();
//! let mut ppo = Ppo::new(config, envs)?;
//! while !ppo.is_done() {
//!     let stats = ppo.train_iteration()?;
//!     assert!(stats.approx_kl.is_finite() && stats.entropy > 0.0);
//! }
//! assert_eq!(ppo.env_steps(), 1024);
//!
//! // The trained agent acts on one observation and its action mask.
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! # use rand::SeedableRng;
//! let push: usize = ppo.agent().act(&[0.0, 0.0, 0.05, 0.0], &[true, true], true, &mut rng)?;
//! assert!(push < 2);
//!
//! // An environment of one's own: say the hidden bit of the observation.
//! #[derive(Clone)]
//! struct Echo { bit: usize, steps: u32 }
//! impl Environment for Echo {
//!     type Error = RlError;
//!     type Action = usize;
//!     type Info = ();
//!     fn observation_len(&self) -> usize { 1 }
//!     fn action_space(&self) -> ActionSpace { ActionSpace::Discrete { n: 2 } }
//!     fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
//!         (self.bit, self.steps) = ((seed % 2) as usize, 0);
//!         obs[0] = self.bit as f32;
//!         Ok(())
//!     }
//!     fn step(&mut self, action: &usize, obs: &mut [f32]) -> Result<Transition<()>, RlError> {
//!         let reward = f64::from(u8::from(*action == self.bit));
//!         self.steps += 1;
//!         self.bit = 1 - self.bit;
//!         obs[0] = self.bit as f32;
//!         Ok(Transition { reward, terminated: false, truncated: self.steps == 8, info: () })
//!     }
//! }
//! let config = PpoConfig { total_timesteps: 4096, ..PpoConfig::cartpole_zoo() };
//! let envs = vec![Echo { bit: 0, steps: 0 }; config.num_envs];
//! let mut ppo = Ppo::new(config, envs)?;
//! while !ppo.is_done() {
//!     ppo.train_iteration()?;
//! }
//! assert_eq!(ppo.agent().act(&[1.0], &[true, true], true, &mut rng)?, 1);
//! # Ok::<(), ris_uav_ppo::PpoError>(())
//! ```
//!
//! - [`PpoConfig`]: every hyperparameter; `Default` (CleanRL's values with the
//!   paper's learning rate), [`PpoConfig::paper`], [`PpoConfig::cartpole_zoo`].
//! - [`Ppo`]: rollouts from a [`VecEnv`](ris_uav_rl::VecEnv), GAE ([`gae`]), clipped surrogate, value
//!   loss (optionally clipped), entropy bonus, global grad-norm clipping, shuffled
//!   minibatch epochs, lr/clip annealing, target-KL stop; [`Ppo::save`] and
//!   [`Ppo::resume`] (atomic checkpoints, see [`Checkpoint`]); [`Ppo::imitate`]
//!   fits the agent to a teacher's [`Demonstrations`] with the same update. The
//!   loss's gradient is derived by hand ([`Gradients::Analytic`], the default,
//!   tested against autograd, 1.6-2x faster) or taken from libtorch's autograd
//!   ([`Gradients::Autograd`], the reference), behind one seam.
//! - [`ActionHead`]: masked categorical, and a categorical over choices plus a
//!   Plackett-Luce subset of items (exact log-probabilities); the environment's
//!   action type maps a sample onto itself through
//!   [`PolicyAction`](ris_uav_rl::PolicyAction).
//! - [`Agent`]: the paper's networks (3 linear layers, 64 `tanh` units), usable
//!   as a policy through [`Agent::act`].
//! - [`ItemScorer`] ([`PolicyArch::ItemScorer`]): a permutation-equivariant
//!   policy and value over the environment's
//!   [`ItemLayout`](ris_uav_rl::ItemLayout), for a choice-and-subset action
//!   and for choices alone.
//! - An environment of several
//!   [`agent_rows`](ris_uav_rl::Environment::agent_rows) gives each agent its
//!   own rollout column and the team's reward (or each row's own,
//!   [`agent_rewards`](ris_uav_rl::Environment::agent_rewards)), with the
//!   value on each row or on a global state (a centralised critic,
//!   [`policy_inputs`](ris_uav_rl::Environment::policy_inputs)).
//!   [`collect_demonstrations`] and [`collect_joint_demonstrations`] record a
//!   teacher's choices, from its episodes or the learner's (DAgger,
//!   [`Actor`]).
//! - [`TrainLog`]: CSV training curve and progress bar.
//! - [`reexec_with_malloc_tuning`]: restarts a training program with glibc's
//!   malloc tuned for libtorch ([`MALLOC_TUNING`]).
//!
//! [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) describes the algorithm, the
//! hyperparameters and the formats. Building needs libtorch 2.13 (what tch 0.26
//! links): set `LIBTORCH` to it, or run
//! [scripts/libtorch.sh](https://github.com/ris-uav/ris-uav/blob/main/scripts/libtorch.sh) once at the root of a checkout
//! (see the [README](https://github.com/ris-uav/ris-uav#readme)).

mod adam;
mod agent;
mod checkpoint;
mod config;
mod distribution;
mod error;
mod gae;
mod grad;
mod head;
mod imitation;
mod item_scorer;
mod log;
mod malloc;
mod net;
mod network;
mod ppo;
mod rollout;

pub use adam::Adam;
pub use agent::{Agent, AgentShape};
pub use checkpoint::{
    Checkpoint, CheckpointMeta, EpisodeCounters, EpisodesRecord, RngRecord, SIDECAR,
};
pub use config::{
    Gradients, MAX_BATCH_SIZE, MAX_HIDDEN, MAX_HIDDEN_LAYERS, MAX_N_STEPS, MAX_NUM_ENVS,
    MAX_THREADS, MAX_UPDATE_EPOCHS, PolicyArch, PpoConfig, at_most,
};
pub use error::PpoError;
pub use gae::{Gae, gae};
pub use head::{ActionBatch, ActionHead, MASKED_LOGIT, Sample};
pub use imitation::{
    Actor, Demonstrations, ImitationStats, collect_demonstrations, collect_joint_demonstrations,
};
pub use item_scorer::{ItemScorer, LayoutRecord};
pub use log::{CSV_HEADER, TrainLog, csv_row};
pub use malloc::{MALLOC_TUNING, reexec_with_malloc_tuning};
pub use network::{Mlp, MlpConfig};
pub use ppo::{GoalReached, IterationStats, Ppo, ROLLING_EPISODES, Resumed};
pub use rollout::{Rollout, RolloutTensors};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
