//! [`ExperimentError`]: everything that can go wrong in a reproduction run.

use std::path::PathBuf;

/// The error of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// The environment rejected a config or an action.
    #[error(transparent)]
    Env(#[from] ris_uav_env::EnvError),
    /// A scenario config or sweep is invalid.
    #[error(transparent)]
    Scenario(#[from] ris_uav_scenario::ScenarioError),
    /// PPO training or the agent failed.
    #[error(transparent)]
    Ppo(#[from] ris_uav_ppo::PpoError),
    /// A field of an experiment config has a bad value.
    #[error("`{field}` = {value}: {expected}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// Its value, printed.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("cannot {action} `{}`: {source}", path.display())]
    Io {
        /// What was attempted ("read", "write", "create").
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A results file does not hold what it should.
    #[error("`{}`: {reason}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Shards that cannot be merged into one run.
    #[error("cannot merge: {reason}")]
    Merge {
        /// Why.
        reason: String,
    },
    /// A run cannot resume from the progress found.
    #[error("cannot resume from `{}`: {reason}", path.display())]
    Resume {
        /// The progress directory.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Drawing a plot failed.
    #[error("plot `{}`: {reason}", path.display())]
    Plot {
        /// The plot file.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
    /// The thread pool or libtorch failed.
    #[error("runtime: {0}")]
    Runtime(String),
}
