//! [`TrajectoryEnv`]: the RIS-UAV MDP with the trajectory learned and the
//! schedule left to a rule (our formulation for learning, beside the paper's
//! joint move + schedule action of [`RisUavEnv`]).
//!
//! The learner chooses only the UAV's move, one of the paper's 5; the `C`
//! channels of the slot go to [`DeadlineRule::schedule_at`]'s choice at the
//! landing position (earliest deadline first among the senders that can still
//! finish, spare channels by rate), and BCD (or the configured phase method)
//! sets the RIS phases, as in the paper. The slot itself, the reward and the
//! metrics are [`RisUavEnv`]'s, unchanged.
//!
//! **Observation** (length `3 + 12 K`, every entry in `[-3, 4]`): the global
//! `[x_U/X, y_U/Y, n/N]`, then `K` device blocks
//! ([`TrajectoryConfig::observed_devices`]) for the unfinished devices whose
//! deadline is still ahead, earliest deadline first (ties: the nearer one),
//! each seen *from the UAV*, with times in units of the window length `L`:
//!
//! | feature | value |
//! |---|---|
//! | 0 present | 1 (0 for an empty block: fewer than `K` such devices) |
//! | 1, 2 offset | `(x_i − x_U)/X`, `(y_i − y_U)/Y` |
//! | 3 travel | `⌈D̂_i / V⌉ / L`, slots to fly above it, at most 3 |
//! | 4 opens in | `(T_i − n)/L` in `[-1, 3]` (≤ 0: awake in the next slot) |
//! | 5 closes in | `(F_i − n)/L`, at most 4 |
//! | 6 remaining | `(Z_i − U_i)/Z_i` |
//! | 7 need | `⌈(Z_i − U_i)/r_i⌉ / L`, slots of upload at its best-case rate above it, at most 3 |
//! | 8 slack | `(F_i − max(n + travel, T_i) − need) / L` in `[-2, 4]` |
//! | 9 can finish | 1 if the [`DeadlineRule`] judges it can still finish, else 0 |
//! | 10, 11 offset in moves | `(x_i − x_U)/V`, `(y_i − y_U)/V`, each in `[-3, 3]` (fine steering near the device) |
//!
//! The device blocks are a feature view of the full state that the paper's
//! observation ([`RisUavEnv`]'s) also holds, relative to the UAV and ranked, so that a small MLP sees "the most urgent devices and where
//! they are" in fixed places.
//!
//! **Action mask** ([`ActionSpace::Discrete`] with 5 choices): the moves that
//! stay inside the area; hovering is always allowed.

use ris_uav_channel::horizontal_distance;
use serde::{Deserialize, Serialize};

use crate::{
    DeadlineRule, EnvConfig, EnvError, Move, Policy, RisUavEnv, SlotInfo, UavAction, WorldView,
};
use ris_uav_rl::{ActionSpace, Environment, ItemLayout, RlError, Transition, check_len};

/// Features per observed device.
pub const DEVICE_FEATURES: usize = 12;

/// Largest accepted [`TrajectoryConfig::observed_devices`]: 4096 devices.
/// The observation holds [`DEVICE_FEATURES`] floats for each observed
/// device, so the cap keeps one observation under 200 KiB and a rollout of
/// them within memory; the default observes 12.
pub const MAX_OBSERVED_DEVICES: usize = 4096;

/// Settings of [`TrajectoryEnv`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrajectoryConfig {
    /// Device blocks `K` in the observation (at least 1).
    pub observed_devices: usize,
}

impl Default for TrajectoryConfig {
    /// 12 devices: on the paper preset, those whose windows end in the next
    /// 20-25 slots.
    fn default() -> Self {
        TrajectoryConfig {
            observed_devices: 12,
        }
    }
}

impl TrajectoryConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), EnvError> {
        if !(1..=MAX_OBSERVED_DEVICES).contains(&self.observed_devices) {
            return Err(EnvError::InvalidConfig {
                field: "observed_devices",
                value: self.observed_devices.to_string(),
                expected: "1 to MAX_OBSERVED_DEVICES = 4096",
            });
        }
        Ok(())
    }
}

/// The trajectory formulation's view of a [`RisUavEnv`] state: its observation,
/// its mask and the full action a move stands for (module docs). Held by
/// [`TrajectoryEnv`], and by any policy that plays a [`RisUavEnv`] through
/// this formulation (a learned controller acting in the paper's MDP).
#[derive(Debug, Clone)]
pub struct TrajectoryView {
    config: TrajectoryConfig,
    rule: DeadlineRule,
    /// Scratch: `(deadline, distance, device)` of the observed candidates.
    ranked: Vec<(u32, f64, usize)>,
}

impl TrajectoryView {
    /// A view with `config` (checked).
    pub fn new(config: TrajectoryConfig) -> Result<Self, EnvError> {
        config.validate()?;
        Ok(TrajectoryView {
            config,
            rule: DeadlineRule::new(),
            ranked: Vec::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &TrajectoryConfig {
        &self.config
    }

    /// Length of the observation: `3 + 12 K`.
    pub fn observation_len(&self) -> usize {
        3 + DEVICE_FEATURES * self.config.observed_devices
    }

    /// The observation as items, for an item-scoring network
    /// ([`Environment::item_layout`]): the `K` device blocks of
    /// [`DEVICE_FEATURES`] features each (empty blocks included), and the
    /// global `[x_U/X, y_U/Y, n/N]`.
    pub fn item_layout(&self) -> ItemLayout {
        ItemLayout {
            items: self.config.observed_devices,
            feature_offsets: (3..3 + DEVICE_FEATURES).collect(),
            item_stride: DEVICE_FEATURES,
            feature_strides: Vec::new(),
            global: vec![0, 1, 2],
        }
    }

    /// The devices of the latest [`observe`](Self::observe)'s blocks, in
    /// block order (fewer than `K` when fewer were left).
    pub fn observed_devices(&self) -> impl Iterator<Item = usize> + '_ {
        self.ranked
            .iter()
            .take(self.config.observed_devices)
            .map(|r| r.2)
    }

    /// Forgets the per-episode rates (call at each reset).
    pub fn reset(&mut self) {
        self.rule.forget_rates();
    }

    /// The moves that stay inside the area (hovering always does).
    pub fn action_mask<W: WorldView + ?Sized>(
        &self,
        env: &W,
        mask: &mut [bool],
    ) -> Result<(), EnvError> {
        check_len("mask", mask.len(), Move::ALL.len())?;
        for (m, movement) in mask.iter_mut().zip(Move::ALL) {
            *m = movement == Move::Hover || env.target_of(movement).is_some();
        }
        Ok(())
    }

    /// The full action that move `choice` (an index into [`Move::ALL`]) stands
    /// for in `env`'s state: the move and the rule's schedule.
    pub fn action_for<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        choice: usize,
    ) -> Result<UavAction, EnvError> {
        let movement = Move::from_index(choice)?;
        self.rule.refresh_rates(env)?;
        let at = env.target_of(movement).unwrap_or(env.position());
        let schedule = self.rule.schedule_at(env, at)?;
        Ok(UavAction::new(movement, schedule))
    }

    /// Writes the observation of `env`'s state (module docs) into `obs`.
    pub fn observe<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        obs: &mut [f32],
    ) -> Result<(), EnvError> {
        check_len("observation", obs.len(), self.observation_len())?;
        self.rule.refresh_rates(env)?;
        let sc = &env.scenario().config;
        let (x_max, y_max) = (sc.area.size_x_m, sc.area.size_y_m);
        let n = env.slot();
        let w = f64::from(sc.devices.window_slots.max(1));
        let v = env.move_distance_m();
        let here = env.position();
        let moves = |delta: f64| {
            if v > 0.0 {
                (delta / v).clamp(-3.0, 3.0)
            } else {
                0.0
            }
        };
        obs[0] = (here.x / x_max) as f32;
        obs[1] = (here.y / y_max) as f32;
        obs[2] = (f64::from(n) / f64::from(sc.time.horizon_slots)) as f32;
        self.ranked.clear();
        for (i, d) in env.scenario().devices.iter().enumerate() {
            if env.completed_at()[i].is_none() && d.deadline > n {
                self.ranked
                    .push((d.deadline, horizontal_distance(here, d.position), i));
            }
        }
        self.ranked
            .sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        let blocks = &mut obs[3..];
        blocks.fill(0.0);
        for (block, &(_, dist, i)) in blocks.chunks_exact_mut(DEVICE_FEATURES).zip(&self.ranked) {
            let d = &env.scenario().devices[i];
            let remaining = (d.data_bits - env.fetched()[i]).max(0.0);
            let travel = if v > 0.0 { (dist / v).ceil() } else { 0.0 };
            let rate = self.rule.overhead_rate(i);
            let need = if rate > 0.0 {
                (remaining / rate).ceil()
            } else {
                f64::INFINITY
            };
            let start = (f64::from(n) + travel).max(f64::from(d.window_start));
            let slack = f64::from(d.deadline) - start - need;
            let features = [
                1.0,
                (d.position.x - here.x) / x_max,
                (d.position.y - here.y) / y_max,
                (travel / w).min(3.0),
                ((f64::from(d.window_start) - f64::from(n)) / w).clamp(-1.0, 3.0),
                ((f64::from(d.deadline) - f64::from(n)) / w).min(4.0),
                remaining / d.data_bits,
                (need / w).min(3.0),
                (slack / w).clamp(-2.0, 4.0),
                f64::from(u8::from(self.rule.can_still_finish(env, i))),
                moves(d.position.x - here.x),
                moves(d.position.y - here.y),
            ];
            for (o, f) in block.iter_mut().zip(features) {
                *o = f as f32;
            }
        }
        Ok(())
    }
}

/// The RIS-UAV MDP with the move learned and the schedule by rule (module docs).
#[derive(Debug, Clone)]
pub struct TrajectoryEnv {
    env: RisUavEnv,
    view: TrajectoryView,
    inner_obs: Vec<f32>,
}

impl TrajectoryEnv {
    /// Wraps `env` (its scenario source and settings are kept).
    pub fn new(env: RisUavEnv, config: TrajectoryConfig) -> Result<Self, EnvError> {
        crate::one_uav(&env, "the trajectory formulation")?;
        let view = TrajectoryView::new(config)?;
        Ok(TrajectoryEnv {
            inner_obs: vec![0.0; env.observation_len()],
            view,
            env,
        })
    }

    /// A trajectory environment over a fresh [`RisUavEnv`] drawing a new
    /// scenario from `scenario` at every reset.
    pub fn generate(
        scenario: ris_uav_scenario::ScenarioConfig,
        env_config: EnvConfig,
        config: TrajectoryConfig,
    ) -> Result<Self, EnvError> {
        Self::new(RisUavEnv::new(scenario, env_config)?, config)
    }

    /// The wrapped environment (state, scenario, metrics, trace).
    pub fn inner(&self) -> &RisUavEnv {
        &self.env
    }

    /// The settings.
    pub fn config(&self) -> &TrajectoryConfig {
        self.view.config()
    }

    /// The full action that move `choice` stands for now
    /// ([`TrajectoryView::action_for`]).
    pub fn action_for(&mut self, choice: usize) -> Result<UavAction, EnvError> {
        self.view.action_for(&self.env, choice)
    }

    /// The move a teacher policy playing the wrapped environment would make
    /// now, as this environment's action (the schedule is the rule's, whatever
    /// the teacher would schedule).
    pub fn teacher_choice(&self, teacher: &mut dyn Policy) -> Result<usize, EnvError> {
        Ok(teacher.act(&self.env)?.movement.index())
    }
}

impl Environment for TrajectoryEnv {
    type Error = EnvError;
    type Action = usize;
    type Info = SlotInfo;

    fn observation_len(&self) -> usize {
        self.view.observation_len()
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete { n: Move::ALL.len() }
    }

    /// [`TrajectoryView::item_layout`].
    fn item_layout(&self) -> Option<ItemLayout> {
        Some(self.view.item_layout())
    }

    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        self.env.reset(seed, &mut self.inner_obs)?;
        self.view.reset();
        self.view.observe(&self.env, observation)
    }

    fn step(
        &mut self,
        action: &usize,
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        if !self.env.is_running() {
            return Err(EnvError::Rl(RlError::EpisodeOver));
        }
        let full = self.view.action_for(&self.env, *action)?;
        let t = self.env.step(&full, &mut self.inner_obs)?;
        self.view.observe(&self.env, observation)?;
        Ok(t)
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), EnvError> {
        self.view.action_mask(&self.env, mask)
    }

    /// The wrapped environment's state: the view holds only what it derives
    /// from the world again.
    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, EnvError> {
        self.env.snapshot_state()
    }

    /// Restores the wrapped environment, and the view recomputes its
    /// per-episode rates for the restored world.
    fn restore_state(&mut self, state: &[u8]) -> Result<(), EnvError> {
        self.env.restore_state(state)?;
        self.view.reset();
        Ok(())
    }
}
