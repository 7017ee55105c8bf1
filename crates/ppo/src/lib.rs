//! Proximal Policy Optimization for ris-uav on [`tch`] (libtorch): the paper's
//! Algorithm 1, written the way CleanRL's `ppo.py` writes it, generic over the
//! env crate's [`Environment`](ris_uav_env::Environment) trait.
//!
//! ```
//! use ris_uav_env::CartPole;
//! use ris_uav_ppo::{Ppo, PpoConfig};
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
//! # Ok::<(), ris_uav_ppo::PpoError>(())
//! ```
//!
//! - [`PpoConfig`]: every hyperparameter; `Default` (CleanRL's values with the
//!   paper's learning rate), [`PpoConfig::paper`], [`PpoConfig::cartpole_zoo`].
//! - [`Ppo`]: rollouts from a `VecEnv`, GAE ([`gae`]), clipped surrogate, value
//!   loss (optionally clipped), entropy bonus, global grad-norm clipping, shuffled
//!   minibatch epochs, lr/clip annealing, target-KL stop; [`Ppo::save`] and
//!   [`Ppo::resume`] (atomic checkpoints, see [`Checkpoint`]); [`Ppo::imitate`]
//!   fits the agent to a teacher's [`Demonstrations`] with the same update. The
//!   loss's gradient is derived by hand ([`Gradients::Analytic`], the default,
//!   tested against autograd, 1.6-2x faster) or taken from libtorch's autograd
//!   ([`Gradients::Autograd`], the reference), behind one seam.
//! - [`ActionHead`]: masked categorical, and the RIS-UAV head: categorical over
//!   moves plus a Plackett-Luce schedule of devices (exact log-probabilities).
//! - [`PolicyAction`]: maps samples onto `usize` or [`ris_uav_env::UavAction`].
//! - [`Agent`]: the paper's networks (3 linear layers, 64 `tanh` units), usable
//!   as a policy through [`Agent::act`].
//! - [`ItemScorer`] ([`PolicyArch::ItemScorer`], our design beyond the paper): a
//!   permutation-equivariant policy and value over the environment's
//!   [`ItemLayout`](ris_uav_env::ItemLayout), for the paper's joint action and
//!   for moves alone (the multi-UAV controller's network).
//! - [`train_controller`] (the learned single-UAV controller, ours) and
//!   [`train_fleet_controller`] (one policy shared by a fleet's UAVs, with a
//!   centralised critic, MAPPO, or a local one, IPPO; [`fly_fleet`] flies it
//!   with any number of UAVs): imitation of the planner, then PPO. An
//!   environment of several [`agent_rows`](ris_uav_env::Environment::agent_rows)
//!   gives each agent its own rollout column and the team's reward.
//!   [`fleet_roll_in_demonstrations`] has the planner take over from a
//!   learner mid-episode ([`Actor::RollIn`]) for further rounds of imitation.
//!   [`fly_fleet_lookahead`] improves a fleet's base policy (the controller,
//!   or a rule: [`PolicyMoves`]) at execution by trying each UAV's moves on
//!   copies of the world (the rollout algorithm; centralised, as the
//!   planner is); [`Lookahead`] gives its joint move one state at a time,
//!   the expert that [`fleet_lookahead_demonstrations`] and
//!   [`fit_to_expert`] teach the controller (expert iteration).
//! - [`TrainLog`]: CSV training curve and progress bar.
//! - [`reexec_with_malloc_tuning`]: restarts a training program with glibc's
//!   malloc tuned for libtorch ([`MALLOC_TUNING`]).
//!
//! [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) describes the algorithm, the
//! hyperparameters and the formats. Building needs libtorch 2.13 (what tch 0.26
//! links): set `LIBTORCH` to it, or run
//! [scripts/libtorch.sh](https://github.com/ris-uav/ris-uav/blob/main/scripts/libtorch.sh) once at the root of a checkout
//! (see the [README](https://github.com/ris-uav/ris-uav#readme)).

mod action;
mod adam;
mod agent;
mod checkpoint;
mod config;
mod controller;
mod distribution;
mod error;
mod expert_iteration;
mod fleet_controller;
mod gae;
mod grad;
mod head;
mod imitation;
mod item_scorer;
mod log;
mod lookahead;
mod malloc;
mod net;
mod network;
mod policy;
mod ppo;
mod rollout;

pub use action::PolicyAction;
pub use adam::Adam;
pub use agent::{Agent, AgentShape};
pub use checkpoint::{
    Checkpoint, CheckpointMeta, EpisodeCounters, EpisodesRecord, RngRecord, SIDECAR,
};
pub use config::{
    Gradients, MAX_BATCH_SIZE, MAX_HIDDEN, MAX_HIDDEN_LAYERS, MAX_N_STEPS, MAX_NUM_ENVS,
    MAX_THREADS, MAX_UPDATE_EPOCHS, PolicyArch, PpoConfig,
};
pub use controller::{
    ControllerConfig, MAX_TEACHER_EPISODES, controller_envs, imitate_planner,
    planner_demonstrations, train_controller,
};
pub use error::PpoError;
pub use expert_iteration::{
    ExpertIterationConfig, fit_to_expert, fleet_lookahead_demonstrations, improve_by_lookahead,
};
pub use fleet_controller::{
    Critic, FleetControllerConfig, fleet_envs, fleet_planner_demonstrations,
    fleet_roll_in_demonstrations, fly_fleet, imitate_fleet_planner, train_fleet_controller,
};
pub use gae::{Gae, gae};
pub use head::{ActionBatch, ActionHead, MASKED_LOGIT, Sample};
pub use imitation::{
    Actor, Demonstrations, ImitationStats, collect_demonstrations, collect_joint_demonstrations,
};
pub use item_scorer::{ItemScorer, LayoutRecord};
pub use log::{CSV_HEADER, TrainLog, csv_row};
pub use lookahead::{FleetMoves, Lookahead, LookaheadConfig, PolicyMoves, fly_fleet_lookahead};
pub use malloc::{MALLOC_TUNING, reexec_with_malloc_tuning};
pub use network::{Mlp, MlpConfig};
pub use policy::{AgentPolicy, ControllerPolicy};
pub use ppo::{GoalReached, IterationStats, Ppo, ROLLING_EPISODES, Resumed};
pub use rollout::{Rollout, RolloutTensors};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
