//! PPO building blocks for ris-uav on [`tch`] (libtorch).
//!
//! This crate holds the learning side of the paper's Algorithm 1: the policy and
//! value networks the paper describes (3 linear layers, 64 hidden units, `tanh`
//! between them) with the orthogonal initialisation of the reference PPO
//! implementations, and generalised advantage estimation (GAE).
//!
//! ```
//! use ris_uav_ppo::{Mlp, MlpConfig};
//! use tch::{nn, Device, Kind, Tensor};
//!
//! tch::manual_seed(0);
//! let vs = nn::VarStore::new(Device::Cpu);
//! // A policy head for 4 observations and 2 discrete actions, as in the paper.
//! let policy = Mlp::new(&vs.root(), &MlpConfig::policy(4, 2)).unwrap();
//! let obs = Tensor::zeros([8, 4], (Kind::Float, Device::Cpu));
//! let logits = policy.forward(&obs);
//! assert_eq!(logits.size(), vec![8, 2]);
//! ```
//!
//! Building needs libtorch: run `scripts/libtorch.sh` once at the repository root
//! (see the README).

mod error;
mod gae;
mod network;

pub use error::PpoError;
pub use gae::{Gae, gae};
pub use network::{Mlp, MlpConfig};
