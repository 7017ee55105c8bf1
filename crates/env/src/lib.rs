//! The world of RIS-assisted UAV data collection: the MDP (Sec. IV-A of the
//! paper) with its seams, baseline policies, the planner and the upper bound,
//! and its trajectory and fleet views, each an
//! [`Environment`](ris_uav_rl::Environment) of the `ris-uav-rl` protocol.
//!
//! ```
//! use ris_uav_env::{EnvConfig, Move, RisUavEnv, UavAction, run_episode};
//! use ris_uav_plan::GreedyDeadline;
//! use ris_uav_rl::Environment;
//! use ris_uav_scenario::ScenarioConfig;
//!
//! // The paper's world (I = 50, M = 100, C = 3), a new scenario per reset seed,
//! // BCD phases every slot.
//! let config = ScenarioConfig::preset("paper")?;
//! let mut env = RisUavEnv::new(config, EnvConfig::default())?;
//!
//! // Gymnasium-style stepping into caller-owned buffers.
//! let mut obs = vec![0.0; env.observation_len()];
//! let mut mask = vec![false; 50];
//! env.reset(7, &mut obs)?;
//! env.action_mask(&mut mask)?; // devices that can send in the next slot
//! let schedule: Vec<usize> = (0..50).filter(|&i| mask[i]).take(3).collect();
//! let t = env.step(&UavAction::new(Move::Left, schedule), &mut obs)?;
//! assert_eq!(t.info.slot, 1);
//! assert!(t.info.bits > 0.0);
//!
//! // Or a whole episode of a baseline policy, with the paper's metrics.
//! let mut greedy = GreedyDeadline::new();
//! let metrics = run_episode(&mut env, &mut greedy, 7)?;
//! assert_eq!(metrics.slots, 100);
//! assert_eq!(metrics.total_reward, f64::from(metrics.served));
//! assert!(metrics.energy_efficiency_bits_per_kj > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`RisUavEnv`]: state (eq. 14), action ([`UavAction`]: one of 5
//!   [`Move`]s and a schedule of at most `C` devices), reward (devices completed
//!   in the slot), [`EpisodeMetrics`] (served devices, bits, propulsion energy,
//!   energy efficiency P2) and an optional per-slot trace.
//!   [docs/env.md](https://github.com/ris-uav/ris-uav/blob/main/docs/env.md) walks one slot through the code.
//! - The world's seams, each with the paper's behaviour as the default and
//!   open to an implementation from your own crate
//!   ([docs/extending.md](https://github.com/ris-uav/ris-uav/blob/main/docs/extending.md)):
//!   [`ChannelModel`] (the paper's [`PaperChannel`], Rician fading
//!   [`RicianChannel`]), [`Objective`] (served devices, Age of Information,
//!   energy efficiency), any phase [`Solver`](ris_uav_phase::Solver) as a
//!   [`PhaseSolver`], and [`WorldView`], the state a policy reads.
//! - [`Policy`], the decision seam over any [`WorldView`], with
//!   [`per_uav`] (a one-UAV rule flies a fleet) and [`run_episode`]; the
//!   world's scheduling rules [`RateScheduler`] and [`DeadlineRule`]. The
//!   baselines, the planner and the upper bound are in `ris-uav-plan`.

mod action;
pub mod channel_model;
mod config;
mod error;
mod fleet_env;
mod metrics;
pub mod objective;
mod phase_solver;
mod policy;
mod ris_uav;
mod rules;
mod trajectory_env;
mod world;

pub use action::{Move, UavAction};
#[doc(no_inline)]
pub use channel_model::{
    ChannelKind, ChannelModel, CloneChannelModel, LinkRequest, PaperChannel, RateCase, RateScratch,
    RicianChannel, SlotDraws,
};
pub use config::{EnvConfig, PhaseMethod, SeparationMode, Shaping};
pub use error::EnvError;
pub use fleet_env::{AgentReward, FleetEnv, FleetEnvConfig, MAX_NEIGHBOURS, NEIGHBOUR_FEATURES};
pub use metrics::{DeviceSlot, EpisodeMetrics, FleetMetrics, FleetSlot, SlotInfo, SlotRecord};
#[doc(no_inline)]
pub use objective::{
    AgeOfInformation, AoiPenalty, CloneObjective, EnergyEfficiency, MAX_AOI_PENALTY_SLOTS,
    Objective, ObjectiveKind, Served, SlotEvents,
};
pub use phase_solver::PhaseSolver;
pub use policy::{Policy, per_uav, run_episode};
pub use ris_uav::{EnvSnapshot, RisUavEnv, ScenarioSource};
pub use rules::{DeadlineRule, RateScheduler, deadline_first};
pub use trajectory_env::{
    DEVICE_FEATURES, MAX_OBSERVED_DEVICES, TrajectoryConfig, TrajectoryEnv, TrajectoryView,
};
pub use world::{UavView, WorldView, landing, one_uav, toward};

// The types the seams' signatures use, so that a channel model or an
// objective of one's own needs no further import.
#[doc(no_inline)]
pub use num_complex::Complex64;
#[doc(no_inline)]
pub use ris_uav_channel::Point3;
#[doc(no_inline)]
pub use ris_uav_scenario::Scenario;

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
