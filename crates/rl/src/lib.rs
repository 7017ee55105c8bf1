//! A reinforcement-learning environment protocol that knows nothing of any
//! one task: the [`Environment`] trait in the shape of Gymnasium's `Env`
//! (one agent, or several acting on rows of one step), its [`ActionSpace`]s
//! and [`ItemLayout`]s, how a learner's sample becomes an action
//! ([`PolicyAction`]), exact episode snapshots ([`snapshot`]), [`VecEnv`]
//! (many environments stepped together on a thread pool, with same-step
//! autoreset and results independent of the thread count), [`episode_seed`]
//! and [`CartPole`], the classic task that proves a learner generic.
//!
//! ```
//! use ris_uav_rl::{ActionSpace, CartPole, EnvStep, Environment, RlError, Transition, VecEnv};
//!
//! // An environment of one's own: walk right from 0 to 3 in steps of 0 or 1.
//! #[derive(Clone, Default)]
//! struct Walk { at: u32 }
//!
//! impl Environment for Walk {
//!     type Error = RlError;
//!     type Action = usize;
//!     type Info = ();
//!     fn observation_len(&self) -> usize { 1 }
//!     fn action_space(&self) -> ActionSpace { ActionSpace::Discrete { n: 2 } }
//!     fn reset(&mut self, _seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
//!         ris_uav_rl::check_len("observation", obs.len(), 1)?;
//!         self.at = 0;
//!         obs[0] = 0.0;
//!         Ok(())
//!     }
//!     fn step(&mut self, action: &usize, obs: &mut [f32]) -> Result<Transition<()>, RlError> {
//!         if *action > 1 {
//!             return Err(RlError::UnknownChoice { choice: *action, n: 2 });
//!         }
//!         self.at += *action as u32;
//!         obs[0] = self.at as f32;
//!         let terminated = self.at == 3;
//!         Ok(Transition { reward: f64::from(u8::from(terminated)), terminated, truncated: false, info: () })
//!     }
//! }
//!
//! // Three of them stepped together: the episode that ends is reset in the same step.
//! let mut vec = VecEnv::new(vec![Walk::default(); 3], 7, 1)?;
//! let (mut obs, mut out) = (vec![0.0; 3], vec![EnvStep::default(); 3]);
//! vec.reset(&mut obs)?;
//! for _ in 0..3 {
//!     vec.step(&[1, 0, 1], &mut obs, &mut out)?;
//! }
//! assert_eq!(out[0].finished.map(|e| e.episode_return), Some(1.0));
//! assert_eq!(obs, [0.0, 0.0, 0.0]); // the walks that arrived restarted
//!
//! // CartPole-v1 is built in.
//! let (mut pole, mut o) = (CartPole::new(), [0.0f32; 4]);
//! pole.reset(7, &mut o)?;
//! assert_eq!(pole.step(&1, &mut o)?.reward, 1.0);
//! # Ok::<(), RlError>(())
//! ```
//!
//! An environment's errors are its own type ([`Environment::Error`]), which
//! converts from the protocol's [`RlError`]; an environment with no errors
//! of its own uses `RlError`, whose [`RlError::User`] carries any error of
//! the user's code.

mod action;
pub mod cartpole;
mod environment;
mod error;
pub mod snapshot;
mod vec_env;

pub use action::PolicyAction;
#[doc(no_inline)]
pub use cartpole::CartPole;
pub use environment::{ActionSpace, Environment, ItemLayout, Transition, check_len};
pub use error::RlError;
pub use vec_env::{EnvStep, EpisodeInFlight, EpisodeSummary, VecEnv, VecEnvState, episode_seed};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
