//! What a sweep records, in the types several modules share: a method's
//! name ([`MethodName`]), one episode's result ([`EpisodeRecord`]) and one
//! agent's training curve ([`TrainingCurve`]).

use std::borrow::Cow;
use std::fmt;

use ris_uav_env::{EpisodeMetrics, FleetMetrics};
use ris_uav_ppo::IterationStats;
use serde::{Deserialize, Serialize};

use crate::Method;

/// The name of a method in records, files and on the command line: a
/// built-in [`Method`]'s [`name`](Method::name) or the name a user's
/// [`MethodSpec`](crate::MethodSpec) gives. Compares equal to the built-in
/// method of the same name.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct MethodName(Cow<'static, str>);

impl MethodName {
    /// The name `name` (checked where a sweep takes it, see
    /// [`MethodSpec`](crate::MethodSpec)).
    pub fn new(name: impl Into<Cow<'static, str>>) -> MethodName {
        MethodName(name.into())
    }

    /// The name as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The built-in method of this name, if it is one.
    pub fn builtin(&self) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == self.as_str())
    }
}

impl From<Method> for MethodName {
    fn from(method: Method) -> MethodName {
        MethodName(Cow::Borrowed(method.name()))
    }
}

impl From<&'static str> for MethodName {
    fn from(name: &'static str) -> MethodName {
        MethodName(Cow::Borrowed(name))
    }
}

impl From<String> for MethodName {
    fn from(name: String) -> MethodName {
        MethodName(Cow::Owned(name))
    }
}

impl PartialEq<Method> for MethodName {
    fn eq(&self, other: &Method) -> bool {
        self.as_str() == other.name()
    }
}

impl PartialEq<MethodName> for Method {
    fn eq(&self, other: &MethodName) -> bool {
        other == self
    }
}

impl PartialEq<str> for MethodName {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for MethodName {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl fmt::Display for MethodName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One episode's result with what produced it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeRecord {
    /// The method.
    pub method: MethodName,
    /// The agent's training seed (trained methods only).
    #[serde(default)]
    pub training_seed: Option<u64>,
    /// The swept parameter's value at this point.
    pub value: f64,
    /// The test scenario's seed.
    pub seed: u64,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
    /// What the fleet did (separation, blocked moves), recorded by a sweep
    /// with [fleet columns](crate::SweepExperiment::has_fleet_columns);
    /// absent from files otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fleet: Option<FleetMetrics>,
}

/// One PPO iteration of one training run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingRow {
    /// Iteration, 1-based.
    pub iteration: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Mean training return of the episodes that ended in this iteration (the
    /// cumulative reward per episode: served devices plus any shaping).
    pub mean_return: Option<f64>,
    /// Mean return of the run's last 20 episodes.
    pub rolling_return: Option<f64>,
}

impl From<&IterationStats> for TrainingRow {
    fn from(s: &IterationStats) -> Self {
        TrainingRow {
            iteration: s.iteration,
            env_steps: s.env_steps,
            mean_return: s.mean_return,
            rolling_return: s.rolling_return,
        }
    }
}

/// The training curve of one agent of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingCurve {
    /// The method the agent plays.
    pub method: Method,
    /// Its training seed.
    pub training_seed: Option<u64>,
    /// The swept parameter's value at its point.
    pub value: f64,
    /// One row per PPO iteration (for the learned controller: the iterations
    /// after the imitation).
    pub rows: Vec<TrainingRow>,
}

/// The methods whose training curves a sweep keeps (Fig. 3's lines).
pub const CURVE_METHODS: [Method; 2] = [Method::DrlBcd, Method::DrlBcdOurs];

#[cfg(test)]
mod tests {
    use super::*;

    /// A built-in method's name is the method's and serialises as its
    /// `name()`, so records read the same as before names were open.
    #[test]
    fn names_compare_with_the_builtin_methods() {
        for m in Method::ALL {
            let name = MethodName::from(m);
            assert_eq!(name, m);
            assert_eq!(m, name);
            assert_eq!(name.builtin(), Some(m));
            assert_eq!(
                serde_json::to_string(&name).unwrap(),
                serde_json::to_string(&m).unwrap()
            );
        }
        let mine = MethodName::from("hover-first".to_string());
        assert_eq!(mine.builtin(), None);
        assert_ne!(mine, Method::DrlBcd);
        let back: MethodName = serde_json::from_str("\"hover-first\"").unwrap();
        assert_eq!(back, mine);
    }
}
