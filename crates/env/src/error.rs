//! The error type of this crate.

use ris_uav_rl::RlError;
use thiserror::Error;

/// Everything that can go wrong building or stepping an environment.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EnvError {
    /// A configuration value is out of range.
    #[error("`{field}` = {value}: expected {expected}")]
    InvalidConfig {
        /// The offending field.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// A scheduled device index outside `0..devices`.
    #[error("scheduled device {index} does not exist (the scenario has {devices} devices)")]
    UnknownDevice {
        /// The index given.
        index: usize,
        /// Number of devices.
        devices: usize,
    },
    /// A device scheduled twice in one slot.
    #[error("device {index} is scheduled twice in one slot")]
    DuplicateDevice {
        /// The repeated index.
        index: usize,
    },
    /// The environment protocol refused a call (a buffer of the wrong length,
    /// a step past the episode's end, an action count, a choice or an episode
    /// state the world cannot use) or a user's own code behind a seam or a
    /// policy failed ([`RlError::User`], which [`EnvError::user`] makes).
    #[error(transparent)]
    Rl(#[from] RlError),
    /// The scenario config is invalid or could not be generated.
    #[error(transparent)]
    Scenario(#[from] ris_uav_scenario::ScenarioError),
    /// The channel model refused its inputs.
    #[error(transparent)]
    Channel(#[from] ris_uav_channel::ChannelError),
    /// The phase optimiser refused its inputs or config.
    #[error(transparent)]
    Phase(#[from] ris_uav_phase::PhaseError),
    /// The propulsion model refused its inputs.
    #[error(transparent)]
    Energy(#[from] ris_uav_energy::EnergyError),
    /// A policy could not produce an action (e.g. a learned agent whose shape
    /// does not match the environment).
    #[error("policy `{policy}` failed: {reason}")]
    PolicyFailed {
        /// The policy's name.
        policy: String,
        /// What went wrong.
        reason: String,
    },
    /// More devices scheduled than there are channels.
    #[error("{scheduled} devices scheduled but only C = {channels} channels exist")]
    TooManyScheduled {
        /// Number of devices scheduled.
        scheduled: usize,
        /// Channels `C`.
        channels: usize,
    },
    /// A snapshot restored into an environment playing another scenario.
    #[error("snapshot of {snapshot} cannot be restored into an environment playing {env}")]
    SnapshotMismatch {
        /// The snapshot's scenario.
        snapshot: String,
        /// The environment's scenario.
        env: String,
    },
    /// A seam filled by a user (channel model, objective, phase solver)
    /// answered something the world cannot use; the episode ends there.
    #[error("the {seam} failed in slot {slot}: {problem}")]
    Seam {
        /// Which seam: `channel model`, `objective` or `phase solver`.
        seam: &'static str,
        /// The slot being played (0 outside a slot).
        slot: u32,
        /// What was wrong with its answer.
        problem: String,
    },
}

impl EnvError {
    /// Wraps an error of a user's own code (a channel model, objective,
    /// solver or policy of their crate) so it travels as this crate's error
    /// ([`RlError::User`]) with its source kept.
    ///
    /// ```
    /// use ris_uav_env::EnvError;
    /// let e = EnvError::user(std::io::Error::other("table missing"));
    /// assert_eq!(e.to_string(), "table missing");
    /// assert!(std::error::Error::source(&e).is_some());
    /// ```
    pub fn user(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        EnvError::Rl(RlError::user(error))
    }
}
