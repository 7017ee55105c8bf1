//! Planning for RIS-assisted UAV data collection, above the world of
//! [`ris_uav_env`]: the paper's baselines and ours, a full-information
//! planner, and an upper bound on what any policy serves. Each reads the
//! world through its [`WorldView`](ris_uav_env::WorldView) and decides
//! through its [`Policy`](ris_uav_env::Policy) seam, so a learner may take
//! them as teachers and an experiment compares them with anything else.
//!
//! ```
//! use ris_uav_env::{EnvConfig, RisUavEnv, run_episode};
//! use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, upper_bound};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! let mut env = RisUavEnv::new(ScenarioConfig::preset("fig4")?, EnvConfig::default())?;
//! let walk = run_episode(&mut env, &mut RandomWalk::new(), 7)?;
//! let greedy = run_episode(&mut env, &mut GreedyDeadline::new(), 7)?;
//! let planned = run_episode(&mut env, &mut Planner::new(PlannerConfig::fast())?, 7)?;
//! // No policy serves more than the bound of the scenario it played.
//! let bound = upper_bound(&env)?;
//! for served in [walk.served, greedy.served, planned.served] {
//!     assert!(served <= bound.served);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`RandomWalk`], [`Stationary`] (the paper's baselines) and
//!   [`GreedyDeadline`] (ours: the world's
//!   [`DeadlineRule`](ris_uav_env::DeadlineRule) as a policy), for one UAV or
//!   a fleet.
//! - [`Planner`]: a receding-horizon beam search on copies of the world,
//!   guided by the relaxation of the bound, for one UAV or, by best
//!   responses, a fleet ([`PlannerConfig`]'s budgets).
//! - [`upper_bound`]: a bound on the devices any policy can serve in the
//!   world's scenario ([`UpperBound`]), from a relaxation solved by dynamic
//!   programming over the lattice of reachable positions.

mod baselines;
mod bound;
pub mod planner;

pub use baselines::{GreedyDeadline, RandomWalk, Stationary};
pub use bound::{UpperBound, upper_bound};
#[doc(no_inline)]
pub use planner::{Planner, PlannerConfig};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
