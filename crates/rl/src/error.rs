//! The error type of the environment protocol.

use thiserror::Error;

/// What can go wrong in the protocol itself, whatever the environment: a
/// buffer of the wrong length, a step past the episode's end, an action the
/// space does not have, an episode state that cannot be put back, a vector of
/// environments set up wrong. An environment's own errors carry these
/// ([`Environment::Error`](crate::Environment::Error) converts from this
/// type) beside their own; [`RlError::User`] carries an error of a user's own
/// environment that has no error type of its own.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RlError {
    /// A setting of a [`VecEnv`](crate::VecEnv) or a built-in environment is
    /// out of range.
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
    /// A joint step with another number of actions than the environment has
    /// agents.
    #[error("{got} actions for a world of {expected} agents: one action per agent")]
    ActionCount {
        /// Actions given.
        got: usize,
        /// Agents of the environment.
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
    /// An action type that cannot act in the environment's action space
    /// ([`PolicyAction::initial`](crate::PolicyAction::initial)).
    #[error("action type `{action}` cannot act in the action space {space}")]
    UnsupportedActionSpace {
        /// The Rust action type.
        action: &'static str,
        /// The environment's space, in words.
        space: String,
    },
    /// The environment cannot put back an episode state
    /// ([`Environment::restore_state`](crate::Environment::restore_state)'s
    /// default).
    #[error("this environment cannot restore an episode state (it does not snapshot)")]
    SnapshotUnsupported,
    /// An episode state that cannot be restored here: unreadable, written by
    /// another kind of environment, or inconsistent with this one.
    #[error("episode state cannot be restored: {reason}")]
    BadSnapshot {
        /// What is wrong with it.
        reason: String,
    },
    /// The thread stepping some of a `VecEnv`'s environments panicked (an
    /// environment's `step` or `reset` did); the vector cannot go on.
    #[error("the thread stepping environments {first}.. of the vector panicked")]
    WorkerPanicked {
        /// The first environment of that thread's share.
        first: usize,
    },
    /// An error of a user's own code (an environment, or a seam or policy
    /// plugged into one), kept as the source ([`RlError::user`] wraps one).
    #[error("{0}")]
    User(#[source] Box<dyn std::error::Error + Send + Sync + 'static>),
}

impl RlError {
    /// Wraps an error of a user's own code so it travels as this crate's
    /// error with its source kept.
    ///
    /// ```
    /// use ris_uav_rl::RlError;
    /// let e = RlError::user(std::io::Error::other("table missing"));
    /// assert_eq!(e.to_string(), "table missing");
    /// assert!(std::error::Error::source(&e).is_some());
    /// ```
    pub fn user(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        RlError::User(Box::new(error))
    }
}
