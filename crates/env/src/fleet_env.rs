//! [`FleetEnv`]: a fleet of UAVs as a multi-agent environment, each UAV an
//! agent that chooses its move (the trajectory formulation, one agent per
//! UAV), for a policy shared by the agents and for PettingZoo's parallel API.
//!
//! **Agents** `0..U` act together each slot; the reward is the world's, shared
//! by all (they cooperate), and with [`AgentReward::Own`] each agent is also
//! credited with its own completions ([`Environment::agent_rewards`]; with
//! [`AgentReward::Completions`], with the whole fleet's). Agent `u`'s move is
//! one of the 5; its `C` channels go to
//! [`DeadlineRule::schedule_at`](crate::DeadlineRule::schedule_at)'s
//! choice at its landing position among the devices the agents before it left
//! (so no device is scheduled twice), and the world plays the slot
//! ([`RisUavEnv`]'s `step_joint`, with its separation rule).
//!
//! **Observation of agent `u`**, one row per agent ([`Environment::agent_rows`]
//! is `U`), of a length that does not depend on `U`, so a policy trained with
//! one fleet size flies another:
//!
//! - the trajectory formulation's view from UAV `u` ([`TrajectoryView`],
//!   `3 + 12 K` entries in `[-3, 4]`);
//! - its `J` nearest other UAVs ([`FleetEnvConfig::neighbours`]), nearest
//!   first (ties: the lower index), 3 entries each: `1` (present), then the
//!   offset `(x_v − x_u)/X, (y_v − y_u)/Y`; zeros where the fleet has fewer
//!   than `J` others;
//! - for each of the view's `K` devices, in block order, how much nearer it
//!   is to this UAV than to the nearest other one, in moves:
//!   `(min_v D̂_iv − D̂_iu) / V` in `[-3, 3]` (3 with no other UAV; 0 for an
//!   empty block), which tells the devices this UAV is placed to take from
//!   those another one is;
//! - with [`FleetEnvConfig::global_state`], the state of the whole world for
//!   a centralised critic: [`RisUavEnv`]'s observation (eq. 14) without the
//!   UAV positions (which the view and the neighbours already give), `6 I + 1`
//!   entries. A policy must not read them ([`Environment::policy_inputs`]
//!   says where they start), so that it acts on its UAV's observation alone.
//!
//! **Masks**: agent `u` may hover, and make a move that stays inside the area
//! and keeps the minimum separation from every other UAV's current position.
//!
//! **State** ([`FleetEnv::state`]): the world's observation, with every UAV's
//! position.

use ris_uav_channel::horizontal_distance;
use serde::{Deserialize, Serialize};

use crate::{
    EnvError, Move, RisUavEnv, SeparationMode, SlotInfo, TrajectoryConfig, TrajectoryView,
    UavAction, UavView, WorldView,
};
use ris_uav_rl::{ActionSpace, Environment, ItemLayout, RlError, Transition, check_len};

/// Entries per neighbour in an agent's observation: present, `x` and `y`
/// offset.
pub const NEIGHBOUR_FEATURES: usize = 3;

/// Largest [`FleetEnvConfig::neighbours`]: the others of the largest fleet,
/// [`ris_uav_scenario::MAX_UAVS`]` − 1`.
pub const MAX_NEIGHBOURS: usize = ris_uav_scenario::MAX_UAVS as usize - 1;

/// What each agent's row of a [`FleetEnv`] step is rewarded with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AgentReward {
    /// The team's reward, the world's, for every agent (the default).
    #[default]
    Team,
    /// Each agent's own completions: the objective's
    /// [`completion_credit`](crate::Objective::completion_credit) of every
    /// device whose upload the agent's UAV completed in the slot. The agents'
    /// episode sums add up to the team's return up to a term no action changes
    /// (exactly for `served`; `aoi` adds minus the scenario's mean
    /// `F_i − T_i + P_i`), and each agent's signal no longer carries the other
    /// UAVs' completions. Needs an objective that credits completions
    /// (`served`, `aoi`), no progress shaping and the separation shield.
    Own,
    /// The whole fleet's completions, the same for every agent: the sum of
    /// [`Own`](Self::Own)'s rewards. It is the team's reward moved to the
    /// completions (equal for `served`; for `aoi` the episode sum differs
    /// from the team's by the same scenario term as `Own`'s, without the
    /// waiting count of each slot). The same conditions as `Own`.
    Completions,
}

impl AgentReward {
    /// Every variant.
    pub const ALL: [AgentReward; 3] = [
        AgentReward::Team,
        AgentReward::Own,
        AgentReward::Completions,
    ];

    /// The variant called `name` ([`name`](Self::name)).
    pub fn from_name(name: &str) -> Result<Self, EnvError> {
        Self::ALL
            .into_iter()
            .find(|r| r.name() == name)
            .ok_or_else(|| EnvError::InvalidConfig {
                field: "agent_reward",
                value: name.to_string(),
                expected: "team, own or completions",
            })
    }

    /// The name used on the command line (`team`, `own`, `completions`).
    pub fn name(self) -> &'static str {
        match self {
            AgentReward::Team => "team",
            AgentReward::Own => "own",
            AgentReward::Completions => "completions",
        }
    }

    /// Whether this is [`AgentReward::Team`] (serde skips the default).
    pub fn is_team(&self) -> bool {
        *self == AgentReward::Team
    }
}

/// Settings of [`FleetEnv`]'s observation and agent rewards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FleetEnvConfig {
    /// Each agent's trajectory view of the devices.
    pub trajectory: TrajectoryConfig,
    /// Nearest other UAVs `J` in each agent's observation (0 to
    /// [`MAX_NEIGHBOURS`]).
    pub neighbours: usize,
    /// Whether each row ends with the world's state for a centralised critic
    /// (module docs).
    pub global_state: bool,
    /// What each agent's row is rewarded with.
    #[serde(skip_serializing_if = "AgentReward::is_team")]
    pub reward: AgentReward,
}

impl Default for FleetEnvConfig {
    /// 12 devices, 3 neighbours (a fleet of 4 sees every other UAV), no
    /// global state, the team's reward.
    fn default() -> Self {
        FleetEnvConfig {
            trajectory: TrajectoryConfig::default(),
            neighbours: 3,
            global_state: false,
            reward: AgentReward::Team,
        }
    }
}

impl FleetEnvConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), EnvError> {
        self.trajectory.validate()?;
        if self.neighbours > MAX_NEIGHBOURS {
            return Err(EnvError::InvalidConfig {
                field: "neighbours",
                value: self.neighbours.to_string(),
                expected: "0 to MAX_NEIGHBOURS = 15",
            });
        }
        Ok(())
    }
}

/// A fleet of UAVs as agents that choose their moves (module docs).
#[derive(Debug, Clone)]
pub struct FleetEnv {
    env: RisUavEnv,
    view: TrajectoryView,
    config: FleetEnvConfig,
    /// Scratch: the world's observation, the joint action, the devices
    /// taken by earlier agents, none taken (for observing), and the others
    /// ranked by distance.
    state: Vec<f32>,
    actions: Vec<UavAction>,
    taken: Vec<bool>,
    free: Vec<bool>,
    nearest: Vec<(f64, usize)>,
    /// Each agent's own reward of the latest step ([`AgentReward::Own`],
    /// [`AgentReward::Completions`]).
    own: Vec<f64>,
}

impl FleetEnv {
    /// The agents of `env`'s fleet (any `U`, one included), each seeing its
    /// UAV as `config` says.
    pub fn new(env: RisUavEnv, config: FleetEnvConfig) -> Result<Self, EnvError> {
        config.validate()?;
        if config.reward != AgentReward::Team {
            own_rewards_apply(&env, config.reward)?;
        }
        let view = TrajectoryView::new(config.trajectory)?;
        let devices = env.scenario().devices.len();
        let u = env.uav_count();
        Ok(FleetEnv {
            state: vec![0.0; env.observation_len()],
            actions: (0..u)
                .map(|_| UavAction::new(Move::Hover, Vec::new()))
                .collect(),
            taken: vec![false; devices],
            free: vec![false; devices],
            nearest: Vec::with_capacity(u),
            own: vec![0.0; u],
            view,
            config,
            env,
        })
    }

    /// The world.
    pub fn inner(&self) -> &RisUavEnv {
        &self.env
    }

    /// The settings.
    pub fn config(&self) -> &FleetEnvConfig {
        &self.config
    }

    /// Choices of each agent: the 5 moves.
    pub fn choices(&self) -> usize {
        Move::ALL.len()
    }

    /// Entries of a row an agent acts on: `3 + 12 K + 3 J + K` (module docs).
    pub fn local_len(&self) -> usize {
        self.view.observation_len()
            + NEIGHBOUR_FEATURES * self.config.neighbours
            + self.config.trajectory.observed_devices
    }

    /// Length of the global state: the world's observation, `6 I + 1 + 2 U`.
    pub fn state_len(&self) -> usize {
        self.env.observation_len()
    }

    /// Writes the global state (the world's observation) into `state`.
    pub fn state(&self, state: &mut [f32]) -> Result<(), EnvError> {
        self.env.observe(state)
    }

    /// Writes every agent's row of the current state (module docs) into
    /// `observations` (`U × observation_len`, agent by agent).
    pub fn observe(&mut self, observations: &mut [f32]) -> Result<(), EnvError> {
        self.env.observe(&mut self.state)?;
        self.write_rows(observations)
    }

    /// [`observe`](Self::observe) with the world's observation already in
    /// the scratch `state` (as `reset` and `step_joint` leave it).
    fn write_rows(&mut self, observations: &mut [f32]) -> Result<(), EnvError> {
        let (u, len) = (self.env.uav_count(), self.observation_len());
        check_len("observations", observations.len(), u * len)?;
        let (view_len, local) = (self.view.observation_len(), self.local_len());
        let area = &self.env.scenario().config.area;
        let (x_max, y_max) = (area.size_x_m, area.size_y_m);
        for (a, row) in observations.chunks_exact_mut(len).enumerate() {
            let uav = UavView::new(&self.env, a, &self.free)?;
            self.view.observe(&uav, &mut row[..view_len])?;
            let positions = self.env.positions();
            let here = positions[a];
            self.nearest.clear();
            self.nearest.extend(
                positions
                    .iter()
                    .enumerate()
                    .filter(|&(b, _)| b != a)
                    .map(|(b, p)| ((p.x - here.x).hypot(p.y - here.y), b)),
            );
            self.nearest
                .sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            let neighbours = view_len + NEIGHBOUR_FEATURES * self.config.neighbours;
            let blocks = &mut row[view_len..neighbours];
            blocks.fill(0.0);
            for (block, &(_, b)) in blocks
                .chunks_exact_mut(NEIGHBOUR_FEATURES)
                .zip(&self.nearest)
            {
                let p = positions[b];
                block[0] = 1.0;
                block[1] = ((p.x - here.x) / x_max) as f32;
                block[2] = ((p.y - here.y) / y_max) as f32;
            }
            let nearer = &mut row[neighbours..local];
            nearer.fill(0.0);
            let v = self.env.move_distance_m();
            let devices = &self.env.scenario().devices;
            for (o, i) in nearer.iter_mut().zip(self.view.observed_devices()) {
                let at = devices[i].position;
                let mine = horizontal_distance(here, at);
                let others = positions
                    .iter()
                    .enumerate()
                    .filter(|&(b, _)| b != a)
                    .map(|(_, &p)| horizontal_distance(p, at))
                    .fold(f64::INFINITY, f64::min);
                *o = if v > 0.0 {
                    ((others - mine) / v).clamp(-3.0, 3.0) as f32
                } else {
                    0.0
                };
            }
            if self.config.global_state {
                row[local..].copy_from_slice(&self.state[2 * u..]);
            }
        }
        Ok(())
    }

    /// Plays the agents' moves (`moves[u]`, indices into [`Move::ALL`]) as
    /// one slot of the world.
    fn play(
        &mut self,
        moves: &[usize],
        observations: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        let u = self.env.uav_count();
        if moves.len() != u {
            return Err(EnvError::Rl(RlError::ActionCount {
                got: moves.len(),
                expected: u,
            }));
        }
        check_len(
            "observations",
            observations.len(),
            u * self.observation_len(),
        )?;
        if !self.env.is_running() {
            return Err(EnvError::Rl(RlError::EpisodeOver));
        }
        self.taken.fill(false);
        for (a, &choice) in moves.iter().enumerate() {
            let uav = UavView::new(&self.env, a, &self.taken)?;
            let action = self.view.action_for(&uav, choice)?;
            for &i in &action.schedule {
                self.taken[i] = true;
            }
            self.actions[a] = action;
        }
        let t = self.env.step_joint(&self.actions, &mut self.state)?;
        if self.config.reward != AgentReward::Team {
            self.credit_completions()?;
        }
        self.write_rows(observations)?;
        Ok(t)
    }

    /// Each agent's own reward of the slot just played: the credits of the
    /// devices whose upload its UAV completed, or with
    /// [`AgentReward::Completions`] those of the whole fleet. A credit that
    /// is missing or not finite (a user's objective) is [`EnvError::Seam`].
    fn credit_completions(&mut self) -> Result<(), EnvError> {
        let (n, done) = (self.env.slot(), self.env.completed_at());
        let (objective, devices) = (self.env.objective(), &self.env.scenario().devices);
        for (own, action) in self.own.iter_mut().zip(&self.actions) {
            *own = 0.0;
            for &i in action.schedule.iter().filter(|&&i| done[i] == Some(n)) {
                match objective.completion_credit(devices, i, n) {
                    Some(credit) if credit.is_finite() => *own += credit,
                    credit => {
                        return Err(EnvError::Seam {
                            seam: "objective",
                            slot: n,
                            problem: format!(
                                "completion_credit of device {i} is {credit:?}, not a finite number"
                            ),
                        });
                    }
                }
            }
        }
        if self.config.reward == AgentReward::Completions {
            let fleet = self.own.iter().sum();
            self.own.fill(fleet);
        }
        Ok(())
    }
}

/// Checks that `env`'s reward splits into completions (the conditions of
/// [`AgentReward::Own`] and [`AgentReward::Completions`], `reward`).
fn own_rewards_apply(env: &RisUavEnv, reward: AgentReward) -> Result<(), EnvError> {
    let refuse = |expected: &'static str| {
        Err(EnvError::InvalidConfig {
            field: "reward",
            value: reward.name().into(),
            expected,
        })
    };
    let devices = &env.scenario().devices;
    let credits = devices.is_empty()
        || env
            .objective()
            .completion_credit(devices, 0, devices[0].deadline)
            .is_some();
    if !credits {
        return refuse("an objective that credits completions (served or aoi)");
    }
    let config = env.config();
    if config.shaping.progress_weight != 0.0 {
        return refuse("no progress shaping (shaping.progress_weight = 0)");
    }
    if config.separation != SeparationMode::Shield {
        return refuse("the separation shield (separation = shield)");
    }
    Ok(())
}

impl Environment for FleetEnv {
    type Error = EnvError;
    type Action = usize;
    type Info = SlotInfo;

    /// One agent's row: `3 + 12 K + 3 J + K`, and `6 I + 1` more with the
    /// global state.
    fn observation_len(&self) -> usize {
        let global = if self.config.global_state {
            self.env.observation_len() - 2 * self.env.uav_count()
        } else {
            0
        };
        self.local_len() + global
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete { n: Move::ALL.len() }
    }

    /// Starts the episode of `seed` and writes every agent's row into
    /// `observation` (`U × observation_len`, agent by agent).
    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), EnvError> {
        check_len(
            "observations",
            observation.len(),
            self.agents() * self.observation_len(),
        )?;
        self.env.reset(seed, &mut self.state)?;
        self.view.reset();
        self.own.fill(0.0);
        self.write_rows(observation)
    }

    /// The one agent's move; a fleet of several is
    /// [`RlError::ActionCount`](ris_uav_rl::RlError::ActionCount) (use [`step_joint`](Self::step_joint)).
    fn step(
        &mut self,
        action: &usize,
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        self.play(std::slice::from_ref(action), observation)
    }

    fn agents(&self) -> usize {
        self.env.uav_count()
    }

    /// `U`: each agent observes, is masked and acts on its own row.
    fn agent_rows(&self) -> usize {
        self.env.uav_count()
    }

    /// With [`AgentReward::Own`] or [`AgentReward::Completions`], each
    /// agent's credits of the latest step; the team's reward otherwise
    /// (`false`).
    fn agent_rewards(&self, rewards: &mut [f64]) -> Result<bool, EnvError> {
        if self.config.reward == AgentReward::Team {
            return Ok(false);
        }
        check_len("agent rewards", rewards.len(), self.own.len())?;
        rewards.copy_from_slice(&self.own);
        Ok(true)
    }

    /// Every agent's move (`actions[u]`, an index into [`Move::ALL`]) with
    /// the rule's schedule, played as one slot; every agent's next row goes
    /// into `observation`. The reward is the team's (each agent's own:
    /// [`agent_rewards`](Environment::agent_rewards)).
    fn step_joint(
        &mut self,
        actions: &[usize],
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        self.play(actions, observation)
    }

    /// Every agent's move mask (`U × 5`, agent by agent, in [`Move::ALL`]
    /// order; module docs).
    fn action_mask(&self, mask: &mut [bool]) -> Result<(), EnvError> {
        let moves = Move::ALL.len();
        check_len("masks", mask.len(), self.agents() * moves)?;
        let d_min = self.env.scenario().config.fleet.min_separation_m;
        let positions = self.env.positions();
        for (a, mask) in mask.chunks_exact_mut(moves).enumerate() {
            for (m, movement) in mask.iter_mut().zip(Move::ALL) {
                *m = movement == Move::Hover
                    || self.env.target_of_uav(a, movement).is_some_and(|t| {
                        positions
                            .iter()
                            .enumerate()
                            .all(|(b, p)| b == a || (p.x - t.x).hypot(p.y - t.y) >= d_min)
                    });
            }
        }
        Ok(())
    }

    /// With the global state, the agent's own entries `3 + 12 K + 3 J + K`: the
    /// rest of the row is the critic's.
    fn policy_inputs(&self) -> Option<usize> {
        self.config.global_state.then(|| self.local_len())
    }

    /// The view's device blocks as items ([`TrajectoryView::item_layout`]),
    /// each with one more feature: how much nearer the device is to this UAV
    /// than to any other; global: the UAV's position, the slot and the
    /// neighbours. The critic's global state is no part of it.
    fn item_layout(&self) -> Option<ItemLayout> {
        let mut layout = self.view.item_layout();
        let neighbours = self.view.observation_len();
        let nearer = neighbours + NEIGHBOUR_FEATURES * self.config.neighbours;
        layout.feature_strides = vec![layout.item_stride; layout.feature_offsets.len()];
        layout.feature_offsets.push(nearer);
        layout.feature_strides.push(1);
        layout.global.extend(neighbours..nearer);
        Some(layout)
    }

    /// The world's state: the view holds only what it derives from it.
    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, EnvError> {
        self.env.snapshot_state()
    }

    /// Restores the world; the view recomputes its per-episode rates.
    fn restore_state(&mut self, state: &[u8]) -> Result<(), EnvError> {
        self.env.restore_state(state)?;
        self.view.reset();
        self.own.fill(0.0);
        Ok(())
    }
}
