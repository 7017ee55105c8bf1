//! The PPO agents of a sweep: what one is trained on ([`AgentJob`]) and the
//! [`AgentCache`] that shares them between the sweeps of one process.

use std::collections::BTreeMap;
use std::sync::{Mutex, MutexGuard, PoisonError};

use ris_uav_env::{ObjectiveKind, PhaseMethod};
use ris_uav_scenario::ScenarioConfig;
use serde::Serialize;

use crate::record::TrainingRow;
use crate::spec::{AgentKind, SweepAgent};
use crate::training::{
    fleet_training_world, train_agent, train_controller_agent, train_fleet_agent,
};
use crate::{ExperimentError, TrainingConfig};

/// A trained agent and its training curve.
pub(crate) type Trained = (SweepAgent, Vec<TrainingRow>);

/// What one agent is trained on.
#[derive(Debug, Clone, Serialize)]
pub(crate) enum AgentJob {
    /// The paper's formulation ([`train_agent`]).
    Paper {
        world: ScenarioConfig,
        phases: PhaseMethod,
        seed: u64,
    },
    /// The learned controller ([`train_controller_agent`]).
    Controller { world: ScenarioConfig, seed: u64 },
    /// The multi-UAV controller ([`train_fleet_agent`]).
    Fleet {
        world: ScenarioConfig,
        objective: ObjectiveKind,
        seed: u64,
    },
}

impl AgentJob {
    /// The agent of `kind` for a method playing with `phases` at the point
    /// `point` of a sweep of `objective`, trained with `seed`.
    pub(crate) fn new(
        kind: AgentKind,
        point: &ScenarioConfig,
        phases: PhaseMethod,
        objective: ObjectiveKind,
        training: &TrainingConfig,
        seed: u64,
    ) -> AgentJob {
        match kind {
            AgentKind::Fleet => AgentJob::Fleet {
                world: fleet_training_world(point, &training.fleet_training()),
                objective,
                seed,
            },
            AgentKind::Controller => AgentJob::Controller {
                world: point.clone(),
                seed,
            },
            AgentKind::Paper => {
                let (world, phases) = training.agent_world(point, phases);
                AgentJob::Paper {
                    world,
                    phases,
                    seed,
                }
            }
        }
    }

    /// The cache key: the job and the training config, so that two jobs
    /// that would train the same agent share it.
    pub(crate) fn key(&self, training: &TrainingConfig) -> Result<String, ExperimentError> {
        serde_json::to_string(&(self, training))
            .map_err(|e| ExperimentError::Runtime(e.to_string()))
    }

    /// Trains the agent (deterministic).
    pub(crate) fn train(&self, training: &TrainingConfig) -> Result<Trained, ExperimentError> {
        let (agent, log) = match self {
            AgentJob::Paper {
                world,
                phases,
                seed,
            } => {
                let t = train_agent(world, *phases, training, *seed)?;
                (SweepAgent::Paper(t.agent), t.log)
            }
            AgentJob::Controller { world, seed } => {
                let t = train_controller_agent(world, training, *seed)?;
                (SweepAgent::Controller(t.agent), t.log)
            }
            AgentJob::Fleet {
                world,
                objective,
                seed,
            } => {
                let t = train_fleet_agent(world, *objective, training, *seed)?;
                (SweepAgent::Fleet(t.agent), t.log)
            }
        };
        Ok((agent, log.iter().map(TrainingRow::from).collect()))
    }
}

/// Agents trained by earlier sweeps of one process, keyed by what they were
/// trained on (world, phase method, formulation, seed and the training
/// config), with their training curves.
#[derive(Debug, Default)]
pub struct AgentCache {
    agents: Mutex<BTreeMap<String, Trained>>,
}

impl AgentCache {
    fn lock(&self) -> MutexGuard<'_, BTreeMap<String, Trained>> {
        // A panic elsewhere cannot leave a half-written entry: insertions are
        // single map operations.
        self.agents.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub(crate) fn contains(&self, key: &str) -> bool {
        self.lock().contains_key(key)
    }

    pub(crate) fn insert(&self, key: String, agent: Trained) {
        self.lock().insert(key, agent);
    }

    /// A copy of the agent of `key` (present: inserted before).
    pub(crate) fn get(&self, key: &str) -> Result<Trained, ExperimentError> {
        let map = self.lock();
        let (agent, log) = map.get(key).ok_or_else(|| {
            ExperimentError::Runtime("an agent went missing from the cache".into())
        })?;
        Ok((agent.try_clone()?, log.clone()))
    }
}
