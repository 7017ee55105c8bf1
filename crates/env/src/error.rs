//! The error type of this crate.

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
    /// A caller-owned buffer has the wrong length.
    #[error("buffer `{name}` has length {got}, expected {expected}")]
    BufferLength {
        /// Which buffer.
        name: &'static str,
        /// Length required.
        expected: usize,
        /// Length passed.
        got: usize,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("the episode is over (or was never started): call reset first")]
    EpisodeOver,
    /// A joint step with another number of actions than the world has
    /// agents (UAVs).
    #[error("{got} actions for a world of {expected} agents: one action per UAV")]
    ActionCount {
        /// Actions given.
        got: usize,
        /// Agents of the world.
        expected: usize,
    },
    /// A discrete choice outside `0..n`.
    #[error("action choice {choice} is out of range 0..{n}")]
    UnknownChoice {
        /// The choice given.
        choice: usize,
        /// Number of choices.
        n: usize,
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
    /// The environment cannot put back an episode state
    /// ([`Environment::restore_state`](crate::Environment::restore_state)'s
    /// default).
    #[error("this environment cannot restore an episode state (it does not snapshot)")]
    SnapshotUnsupported,
    /// An episode state that cannot be restored here: unreadable, written by
    /// another kind of environment, or inconsistent with this one's world.
    #[error("episode state cannot be restored: {reason}")]
    BadSnapshot {
        /// What is wrong with it.
        reason: String,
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
    /// An error of a user's own code behind a seam or a policy, kept as the
    /// source ([`EnvError::user`] wraps one).
    #[error("{0}")]
    User(#[source] Box<dyn std::error::Error + Send + Sync + 'static>),
    /// The thread stepping some of a `VecEnv`'s environments panicked (an
    /// environment's `step` or `reset` did); the vector cannot go on.
    #[error("the thread stepping environments {first}.. of the vector panicked")]
    WorkerPanicked {
        /// The first environment of that thread's share.
        first: usize,
    },
}

impl EnvError {
    /// Wraps an error of a user's own code (a channel model, objective,
    /// solver or policy of their crate) so it travels as this crate's error
    /// with its source kept.
    ///
    /// ```
    /// use ris_uav_env::EnvError;
    /// let e = EnvError::user(std::io::Error::other("table missing"));
    /// assert_eq!(e.to_string(), "table missing");
    /// assert!(std::error::Error::source(&e).is_some());
    /// ```
    pub fn user(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        EnvError::User(Box::new(error))
    }
}
