//! The error type of this crate.

use ris_uav_rl::RlError;
use thiserror::Error;

/// Everything that can go wrong in `ris-uav-ppo`, each naming the bad field and value.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PpoError {
    /// A network dimension was zero or negative.
    #[error("network field `{field}` must be at least 1, got {value}")]
    BadDimension {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: i64,
    },
    /// A scalar parameter was outside its allowed range.
    #[error("`{field}` must lie in {range}, got {value}")]
    OutOfRange {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// An integer parameter was invalid (zero, or not dividing another).
    #[error("`{field}` = {value}: {expected}")]
    InvalidCount {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: u64,
        /// What it must be.
        expected: String,
    },
    /// Slices that must have matching lengths do not.
    #[error("`{field}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// The offending slice.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The length required.
        expected: usize,
    },
    /// Networks stacked into one [`Mlp`](crate::Mlp) differ in a dimension they must share.
    #[error("stacked networks disagree on `{field}`: {got} against the first member's {expected}")]
    MemberMismatch {
        /// The dimension (`hidden` or `hidden_layers`).
        field: &'static str,
        /// The later member's value.
        got: i64,
        /// The first member's value.
        expected: i64,
    },
    /// The action mask allows no choice at all where one is required.
    #[error("the action mask of `{part}` allows nothing")]
    EmptyMask {
        /// Which part of the action (`choice`).
        part: &'static str,
    },
    /// A sampled index does not fit the action type (e.g. move 7 of 5).
    #[error("sampled `{part}` index {index} is out of range 0..{n}")]
    BadSample {
        /// Which part of the action.
        part: &'static str,
        /// The index.
        index: usize,
        /// The number of options.
        n: usize,
    },
    /// Two settings that cannot go together.
    #[error("`{first}` cannot go with `{second}`: {reason}")]
    Incompatible {
        /// The first setting, as `field = value`.
        first: &'static str,
        /// The second setting, as `field = value`.
        second: &'static str,
        /// Why not.
        reason: &'static str,
    },
    /// The item scorer cannot be built on this environment's item layout (or the
    /// environment reports none).
    #[error("policy_arch `item_scorer` cannot use the environment's item layout: {reason}")]
    BadItemLayout {
        /// What is wrong with the layout.
        reason: String,
    },
    /// The environment protocol refused a call (an action type that cannot
    /// act in the environment's space, a buffer of the wrong length, ...).
    #[error("environment error: {0}")]
    Rl(#[from] RlError),
    /// The environment failed with an error of its own
    /// ([`Environment::Error`](ris_uav_rl::Environment::Error), kept as the
    /// source: downcast it to the environment's type to match on it).
    #[error("environment error: {0}")]
    Env(#[source] Box<dyn std::error::Error + Send + Sync + 'static>),
    /// A worker thread of the crate (a teacher's demonstrations) panicked.
    #[error("the thread playing {what} panicked")]
    ThreadPanicked {
        /// What the thread was doing.
        what: &'static str,
    },
    /// libtorch failed.
    #[error("libtorch error: {0}")]
    Torch(String),
    /// A checkpoint could not be written or read.
    #[error("checkpoint `{path}`: {reason}")]
    Checkpoint {
        /// The file concerned.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// A checkpoint does not fit the run that tries to use it.
    #[error(
        "checkpoint mismatch in `{what}`: checkpoint has {checkpoint}, current run has {current}"
    )]
    CheckpointMismatch {
        /// What differs (e.g. `observation_len`, `action_space`, a tensor name).
        what: String,
        /// The checkpoint's value.
        checkpoint: String,
        /// The current run's value.
        current: String,
    },
    /// The training log could not be written.
    #[error("log `{path}`: {reason}")]
    Log {
        /// The file concerned.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

impl From<tch::TchError> for PpoError {
    fn from(e: tch::TchError) -> Self {
        PpoError::Torch(e.to_string())
    }
}

impl PpoError {
    /// Wraps an environment's own error ([`PpoError::Env`]), as the learner
    /// does with every error its environments return.
    pub fn env(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        PpoError::Env(Box::new(error))
    }
}
