//! The learned controllers of RIS-assisted UAV data collection (ours, beyond
//! the paper): [ris-uav-ppo](ris_uav_ppo) trained on the
//! [ris-uav-env](ris_uav_env) world. This is the one crate that sees both
//! the learner and the world; each of them knows nothing of the other.
//!
//! ```no_run
//! use ris_uav_agents::{ControllerConfig, ControllerPolicy, train_controller};
//! use ris_uav_env::{EnvConfig, RisUavEnv, TrajectoryView, run_episode};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! // Imitate the planner, then PPO on the paper's reward (about 5 minutes).
//! let world = ScenarioConfig::preset("paper")?;
//! let config = ControllerConfig::ours();
//! let (ppo, imitation) = train_controller(&world, EnvConfig::default(), &config, |_| Ok(()))?;
//! println!("agreement with the planner {:.2}", imitation.agreement);
//!
//! // The trained agent flies the paper's MDP beside the baselines.
//! let view = TrajectoryView::new(config.trajectory.clone())?;
//! let mut policy = ControllerPolicy::new(ppo.into_agent(), view, true)?;
//! let mut env = RisUavEnv::new(world, EnvConfig::default())?;
//! let metrics = run_episode(&mut env, &mut policy, 1_000_000)?;
//! println!("served {}", metrics.served);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`train_controller`]: the learned single-UAV controller, imitation of
//!   the full-information planner on the trajectory formulation
//!   ([`TrajectoryEnv`](ris_uav_env::TrajectoryEnv)), then PPO.
//! - [`train_fleet_controller`]: one policy shared by a fleet's UAVs, with a
//!   centralised critic (MAPPO) or a local one (IPPO); [`fly_fleet`] flies it
//!   with any number of UAVs. [`fleet_roll_in_demonstrations`] has the
//!   planner take over from a learner mid-episode ([`Actor::RollIn`](ris_uav_ppo::Actor::RollIn)).
//! - [`fly_fleet_lookahead`] improves a fleet's base policy (the controller,
//!   or a rule: [`PolicyMoves`]) at execution by trying each UAV's moves on
//!   copies of the world (the rollout algorithm; centralised, as the planner
//!   is); [`Lookahead`] gives its joint move one state at a time, the expert
//!   that [`fleet_lookahead_demonstrations`] and [`fit_to_expert`] teach the
//!   controller (expert iteration).
//! - [`AgentPolicy`] (the paper's formulation) and [`ControllerPolicy`]
//!   (ours): trained agents as the world's
//!   [`Policy`](ris_uav_env::Policy), so the same evaluation code compares
//!   them with the baselines.
//!
//! Errors are [`PpoError`](ris_uav_ppo::PpoError)s; the world's own
//! ([`EnvError`](ris_uav_env::EnvError)) travel as
//! [`PpoError::Env`](ris_uav_ppo::PpoError::Env), their source. Building
//! needs libtorch, as ris-uav-ppo does.

mod controller;
mod expert_iteration;
mod fleet_controller;
mod lookahead;
mod policy;

pub use controller::{
    ControllerConfig, MAX_TEACHER_EPISODES, controller_envs, imitate_planner,
    planner_demonstrations, train_controller,
};
pub use expert_iteration::{
    ExpertIterationConfig, fit_to_expert, fleet_lookahead_demonstrations, improve_by_lookahead,
};
pub use fleet_controller::{
    Critic, FleetControllerConfig, fleet_envs, fleet_planner_demonstrations,
    fleet_roll_in_demonstrations, fly_fleet, imitate_fleet_planner, train_fleet_controller,
};
pub use lookahead::{FleetMoves, Lookahead, LookaheadConfig, PolicyMoves, fly_fleet_lookahead};
pub use policy::{AgentPolicy, ControllerPolicy};

/// The crate README's example, compiled as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
