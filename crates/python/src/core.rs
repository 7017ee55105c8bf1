//! The environment behind the Python classes: the paper's MDP or the
//! trajectory formulation, one [`Environment`] for the single and the vector
//! environment alike.

use ris_uav_env::{
    EnvConfig, EnvError, EpisodeMetrics, Move, RisUavEnv, SlotInfo, TrajectoryConfig,
    TrajectoryEnv, UavAction,
};
use ris_uav_rl::{ActionSpace, Environment, Transition};
use ris_uav_scenario::ScenarioConfig;

use crate::error::{Failure, invalid};

/// How Python spells an action (and so which formulation plays it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Encoding {
    /// The paper's action as `MultiDiscrete([5, I + 1, .., I + 1])`: the move,
    /// then one device per channel, `I` for none.
    MultiDiscrete,
    /// The paper's action as `Dict(move=Discrete(5), schedule=MultiDiscrete([I + 1] * C))`.
    Dict,
    /// The trajectory formulation: `Discrete(5)`, the move only.
    Trajectory,
}

impl Encoding {
    /// The encoding of `name` (`multi_discrete`, `dict` or `trajectory`).
    pub(crate) fn parse(name: &str) -> Result<Self, Failure> {
        match name {
            "multi_discrete" => Ok(Encoding::MultiDiscrete),
            "dict" => Ok(Encoding::Dict),
            "trajectory" => Ok(Encoding::Trajectory),
            _ => Err(Failure::Invalid(format!(
                "`action_space` = {name:?}: expected \"multi_discrete\", \"dict\" or \"trajectory\""
            ))),
        }
    }

    /// The name Python uses.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Encoding::MultiDiscrete => "multi_discrete",
            Encoding::Dict => "dict",
            Encoding::Trajectory => "trajectory",
        }
    }

    /// How Python names entry `k` of a flat action (`[move, device, ..]`).
    fn field(self, k: usize) -> String {
        match (self, k) {
            (Encoding::Dict, 0) => "action[\"move\"]".to_string(),
            (Encoding::Dict, k) => format!("action[\"schedule\"][{}]", k - 1),
            (Encoding::Trajectory, _) => "action".to_string(),
            (_, k) => format!("action[{k}]"),
        }
    }
}

/// Everything that defines an environment, so that copies can be built.
#[derive(Debug, Clone)]
pub(crate) struct EnvSpec {
    /// The world.
    pub scenario: ScenarioConfig,
    /// The MDP's settings.
    pub env: EnvConfig,
    /// The action encoding (and formulation).
    pub encoding: Encoding,
    /// Device blocks of the trajectory formulation's observation.
    pub observed_devices: usize,
}

/// The paper's MDP or the trajectory formulation over it.
#[derive(Debug, Clone)]
pub(crate) enum CoreEnv {
    /// [`RisUavEnv`], the joint move + schedule action.
    Paper(Box<RisUavEnv>),
    /// [`TrajectoryEnv`], the move only.
    Trajectory(Box<TrajectoryEnv>),
}

/// An action of a [`CoreEnv`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CoreAction {
    /// A move and a schedule (the paper's MDP).
    Paper(UavAction),
    /// A move index (the trajectory formulation).
    Move(usize),
}

/// What a step reports: the slot, and at the episode's end its metrics and
/// its last action mask (a vector environment has reset the environment by
/// the time Python sees the step).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StepInfo {
    /// The slot's summary.
    pub slot: SlotInfo,
    /// The episode's metrics, on the step that ended it.
    pub metrics: Option<EpisodeMetrics>,
    /// The action mask after the step that ended the episode.
    pub final_mask: Option<Vec<bool>>,
}

impl EnvSpec {
    /// A spec from the constructors' arguments, every part checked (the
    /// observed devices too, whatever the formulation).
    pub(crate) fn new(
        scenario: ScenarioConfig,
        env: EnvConfig,
        action_space: &str,
        observed_devices: usize,
    ) -> Result<Self, Failure> {
        TrajectoryConfig { observed_devices }
            .validate()
            .map_err(invalid)?;
        Ok(EnvSpec {
            scenario,
            env,
            encoding: Encoding::parse(action_space)?,
            observed_devices,
        })
    }
}

impl CoreEnv {
    /// Builds the environment of `spec`.
    pub(crate) fn new(spec: &EnvSpec) -> Result<Self, Failure> {
        let uavs = spec.scenario.fleet.uavs;
        if uavs != 1 {
            return Err(Failure::Invalid(format!(
                "`fleet.uavs` = {uavs}: RisUavEnv flies one UAV; a fleet is ris_uav.parallel_env"
            )));
        }
        let env = RisUavEnv::new(spec.scenario.clone(), spec.env).map_err(invalid)?;
        Ok(match spec.encoding {
            Encoding::Trajectory => CoreEnv::Trajectory(Box::new(
                TrajectoryEnv::new(
                    env,
                    TrajectoryConfig {
                        observed_devices: spec.observed_devices,
                    },
                )
                .map_err(invalid)?,
            )),
            _ => CoreEnv::Paper(Box::new(env)),
        })
    }

    /// The paper's MDP inside (the state, the scenario, the metrics).
    pub(crate) fn inner(&self) -> &RisUavEnv {
        match self {
            CoreEnv::Paper(env) => env.as_ref(),
            CoreEnv::Trajectory(env) => env.inner(),
        }
    }

    /// The action that the flat Python action `values` stands for:
    /// Entries of one flat action: `1 + C` (the move and a device per
    /// channel) for the paper's action, 1 (the move) for the trajectory
    /// formulation.
    pub(crate) fn action_len(&self) -> usize {
        match self {
            CoreEnv::Paper(env) => 1 + env.scenario().config.radio.channels as usize,
            CoreEnv::Trajectory(_) => 1,
        }
    }

    /// `[move, device per channel..]` for the paper's action (a device index
    /// of `I` or a repeat of an earlier entry leaves the channel unused), or
    /// `[move]` for the trajectory formulation. Out-of-range entries are
    /// errors naming the entry.
    pub(crate) fn decode(&self, encoding: Encoding, values: &[i64]) -> Result<CoreAction, Failure> {
        let env = self.inner();
        let devices = env.scenario().devices.len();
        let channels = env.scenario().config.radio.channels as usize;
        let expected = self.action_len();
        if values.len() != expected {
            let what = match encoding {
                Encoding::Dict => format!(
                    "`action[\"schedule\"]` has {} entries, expected C = {channels}",
                    values.len().saturating_sub(1)
                ),
                _ => format!(
                    "`action` has {} entries, expected {expected} (the move{})",
                    values.len(),
                    if expected > 1 {
                        ", then one device per channel"
                    } else {
                        ""
                    }
                ),
            };
            return Err(Failure::Invalid(what));
        }
        let movement = usize::try_from(values[0])
            .ok()
            .and_then(|m| Move::from_index(m).ok())
            .ok_or_else(|| {
                Failure::Invalid(format!(
                    "`{}` = {}: expected a move in 0..=4 (left, right, forward, backward, hover)",
                    encoding.field(0),
                    values[0]
                ))
            })?;
        let CoreEnv::Paper(_) = self else {
            return Ok(CoreAction::Move(movement.index()));
        };
        let mut schedule = Vec::with_capacity(channels);
        for (k, &v) in values.iter().enumerate().skip(1) {
            let device = usize::try_from(v)
                .ok()
                .filter(|&d| d <= devices)
                .ok_or_else(|| {
                    Failure::Invalid(format!(
                        "`{}` = {v}: expected a device in 0..={devices} ({devices} = no device)",
                        encoding.field(k)
                    ))
                })?;
            if device < devices && !schedule.contains(&device) {
                schedule.push(device);
            }
        }
        Ok(CoreAction::Paper(UavAction::new(movement, schedule)))
    }

    /// Width of the action mask: devices (paper) or moves (trajectory).
    pub(crate) fn mask_len(&self) -> usize {
        match self.action_space() {
            ActionSpace::Discrete { n } => n,
            ActionSpace::ChoiceAndSubset { items, .. } => items,
        }
    }
}

/// The environment-level error for an action of the other formulation.
fn wrong_action() -> EnvError {
    EnvError::InvalidConfig {
        field: "action",
        value: "an action of the other formulation".into(),
        expected: "the action of this environment's formulation",
    }
}

impl Environment for CoreEnv {
    type Error = EnvError;
    type Action = CoreAction;
    type Info = StepInfo;

    fn observation_len(&self) -> usize {
        match self {
            CoreEnv::Paper(env) => env.observation_len(),
            CoreEnv::Trajectory(env) => env.observation_len(),
        }
    }

    fn action_space(&self) -> ActionSpace {
        match self {
            CoreEnv::Paper(env) => env.action_space(),
            CoreEnv::Trajectory(env) => env.action_space(),
        }
    }

    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), EnvError> {
        match self {
            CoreEnv::Paper(env) => env.reset(seed, observation),
            CoreEnv::Trajectory(env) => env.reset(seed, observation),
        }
    }

    fn step(
        &mut self,
        action: &CoreAction,
        observation: &mut [f32],
    ) -> Result<Transition<StepInfo>, EnvError> {
        let t = match (&mut *self, action) {
            (CoreEnv::Paper(env), CoreAction::Paper(a)) => env.step(a, observation)?,
            (CoreEnv::Trajectory(env), CoreAction::Move(m)) => env.step(m, observation)?,
            _ => return Err(wrong_action()),
        };
        let (metrics, final_mask) = if t.done() {
            let mut mask = vec![false; self.mask_len()];
            self.action_mask(&mut mask)?;
            (Some(self.inner().metrics()), Some(mask))
        } else {
            (None, None)
        };
        Ok(Transition {
            reward: t.reward,
            terminated: t.terminated,
            truncated: t.truncated,
            info: StepInfo {
                slot: t.info,
                metrics,
                final_mask,
            },
        })
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), EnvError> {
        match self {
            CoreEnv::Paper(env) => env.action_mask(mask),
            CoreEnv::Trajectory(env) => env.action_mask(mask),
        }
    }

    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, EnvError> {
        match self {
            CoreEnv::Paper(env) => env.snapshot_state(),
            CoreEnv::Trajectory(env) => env.snapshot_state(),
        }
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), EnvError> {
        match self {
            CoreEnv::Paper(env) => env.restore_state(state),
            CoreEnv::Trajectory(env) => env.restore_state(state),
        }
    }
}
