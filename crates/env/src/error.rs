//! The error type of this crate.

use thiserror::Error;

/// Everything that can go wrong building or stepping an environment.
#[derive(Debug, Error)]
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
    /// The thread stepping some of a `VecEnv`'s environments panicked (an
    /// environment's `step` or `reset` did); the vector cannot go on.
    #[error("the thread stepping environments {first}.. of the vector panicked")]
    WorkerPanicked {
        /// The first environment of that thread's share.
        first: usize,
    },
}
