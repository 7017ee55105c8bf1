//! [`Planner`]: a full-information, receding-horizon planner for [`RisUavEnv`].
//!
//! The planner knows the whole scenario in advance (every device's position,
//! window and data size) and uses the environment's own step as its model: it
//! searches on a copy of the environment, rewound with
//! [`RisUavEnv::snapshot`] / [`RisUavEnv::restore`] for every simulated slot,
//! so what it predicts is exactly what happens (the copy also carries the
//! random streams, so sampled LoS states replay identically).
//!
//! **Search: a beam over UAV moves.** From the current state, every state of the
//! beam is expanded by the 5 moves (a move out of the area is skipped: it
//! equals hovering), each with the schedule below, and stepped on the model.
//! Of the children, only the best per UAV position survives (positions lie on
//! the lattice the moves span), and of those the best
//! [`PlannerConfig::beam_width`]. A child's score is
//!
//! `served so far + 0.5 · Σ (share of data collected from devices that can
//! still finish) + value to go`,
//!
//! where the value to go is the relaxed value of the rest of the episode from
//! the child's position: the dynamic programme of [`upper_bound`]'s
//! Lagrangian relaxation, run backwards with the multipliers that
//! [`PlannerConfig::dual_iterations`] subgradient steps found. It tells the
//! beam which positions lead toward devices that are about to wake. The
//! search runs to the end of the episode and the plan is the best final
//! state's path.
//!
//! **Schedule** of a simulated slot: [`GreedyDeadline`]'s rule on the
//! relaxation's best-case rates at the landing cell (earliest deadline first
//! among the devices that can send and still finish at that rate, spare
//! channels by rate).
//!
//! **Receding horizon.** The planner plays its plan's next action while the
//! environment is in the state the plan predicted; it plans anew when the
//! state differs (another policy acted, or the environment is not the one it
//! planned on), and every [`PlannerConfig::replan_every_slots`] slots, when it
//! keeps the new plan only if it serves more than what is left of the old
//! one.
//!
//! Deterministic: the same scenario gives the same trajectory (the search
//! draws no random numbers; ties go to the lower lattice cell).
//!
//! **A fleet** ([`Policy::act_all`] on a world of several UAVs) is planned
//! by best responses. The plan is every UAV's moves to the end of the
//! episode, the schedules of each simulated slot by the rule above, UAV by
//! UAV among the devices the UAVs before it left (at the landing cell of
//! the UAV's own lattice of the relaxation). It starts from GreedyDeadline's
//! moves; then, for two rounds, each UAV in turn runs the beam search above
//! over its own moves with the others' moves fixed (every simulated slot is
//! the whole fleet's step, the separation rule included; the value to go is
//! its own lattice's) and its new moves replace the old ones when the fleet
//! serves more. The plan is played while the world is in the predicted
//! state and made anew when it is not.
//!
//! [`GreedyDeadline`]: crate::GreedyDeadline
//! [`upper_bound`]: crate::upper_bound

use serde::{Deserialize, Serialize};

use ris_uav_env::{
    EnvError, EnvSnapshot, Move, Policy, RisUavEnv, UavAction, WorldView, deadline_first, one_uav,
};
use ris_uav_rl::Environment;

use crate::bound::Relaxation;

/// Weight of the data share collected from unfinished devices in a state's score.
const PROGRESS_WEIGHT: f64 = 0.5;

/// The planner's search budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// States kept per slot of the beam search (at least 1).
    pub beam_width: u32,
    /// Plan anew every this many slots even when the plan still holds
    /// (`0`: only when the state differs from the plan's prediction).
    pub replan_every_slots: u32,
    /// Subgradient steps on the relaxation's multipliers before planning
    /// (`0` leaves the value to go at zero: a myopic beam).
    pub dual_iterations: u32,
}

impl PlannerConfig {
    /// A quick planner: about 0.1 s per paper-preset episode on one core.
    pub fn fast() -> Self {
        PlannerConfig {
            beam_width: 10,
            replan_every_slots: 0,
            dual_iterations: 5,
        }
    }

    /// A thorough planner: about 0.7 s per paper-preset episode on one core
    /// (1.2 s under `ris-regime`).
    pub fn strong() -> Self {
        PlannerConfig {
            beam_width: 150,
            replan_every_slots: 0,
            dual_iterations: 10,
        }
    }

    /// The preset of `name` (`"fast"` or `"strong"`).
    pub fn preset(name: &str) -> Result<Self, EnvError> {
        match name {
            "fast" => Ok(Self::fast()),
            "strong" => Ok(Self::strong()),
            _ => Err(EnvError::InvalidConfig {
                field: "planner budget",
                value: name.to_string(),
                expected: "\"fast\" or \"strong\"",
            }),
        }
    }

    /// Largest accepted `beam_width`: 100 000 states a slot. The beam keeps
    /// that many environment snapshots (each `O(I)`) and expands each into
    /// every move and schedule, so the cap bounds memory at a few GiB on the
    /// largest scenarios; the `strong` preset uses 150.
    pub const MAX_BEAM_WIDTH: u32 = 100_000;

    /// Largest accepted `dual_iterations`: 100 000 subgradient steps. Each
    /// step costs `O(N · cells · I)`; the presets use 5 and 10, and the
    /// multipliers settle within a few dozen, so more is surely a typo.
    pub const MAX_DUAL_ITERATIONS: u32 = 100_000;

    /// Checks every field: `1 <= beam_width <= MAX_BEAM_WIDTH` and
    /// `dual_iterations <= MAX_DUAL_ITERATIONS` (`replan_every_slots` takes
    /// any value).
    ///
    /// # Errors
    /// [`EnvError::InvalidConfig`] naming the field and its value.
    pub fn validate(&self) -> Result<(), EnvError> {
        if self.beam_width == 0 {
            return Err(EnvError::InvalidConfig {
                field: "beam_width",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        if self.beam_width > Self::MAX_BEAM_WIDTH {
            return Err(EnvError::InvalidConfig {
                field: "beam_width",
                value: self.beam_width.to_string(),
                expected: "at most PlannerConfig::MAX_BEAM_WIDTH = 100000",
            });
        }
        if self.dual_iterations > Self::MAX_DUAL_ITERATIONS {
            return Err(EnvError::InvalidConfig {
                field: "dual_iterations",
                value: self.dual_iterations.to_string(),
                expected: "at most PlannerConfig::MAX_DUAL_ITERATIONS = 100000",
            });
        }
        Ok(())
    }
}

impl Default for PlannerConfig {
    /// [`PlannerConfig::strong`].
    fn default() -> Self {
        Self::strong()
    }
}

/// One state of the beam.
#[derive(Debug, Clone)]
struct Node {
    snapshot: EnvSnapshot,
    score: f64,
    /// Index of the parent in the previous layer.
    parent: usize,
    action: UavAction,
    cell: usize,
}

/// What the planner knows about the scenario it plans on.
#[derive(Debug, Clone)]
struct World {
    /// A copy of the environment to simulate on.
    model: RisUavEnv,
    relaxation: Relaxation,
    /// `to_go[n * cells + c]`: relaxed value of slots `n + 1..=N` from cell `c`.
    to_go: Vec<f64>,
    /// Each device's best-case bits per slot anywhere on the lattice.
    best_bits: Vec<f64>,
}

/// The full-information planner (module docs): beam search over moves on a copy
/// of the environment, guided by the upper bound's relaxation.
///
/// ```
/// use ris_uav_env::{EnvConfig, RisUavEnv, run_episode};
/// use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig};
/// use ris_uav_scenario::ScenarioConfig;
///
/// let mut config = ScenarioConfig::preset("paper")?;
/// config.devices.count = 12; // a small world keeps the doctest quick
/// config.ris.elements = 16;
/// let mut env = RisUavEnv::new(config, EnvConfig::default())?;
/// let mut planner = Planner::new(PlannerConfig::fast())?;
/// let mut greedy = GreedyDeadline::new();
/// let planned = run_episode(&mut env, &mut planner, 3)?;
/// let heuristic = run_episode(&mut env, &mut greedy, 3)?;
/// println!("planner {} vs greedy {} served", planned.served, heuristic.served);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    world: Option<World>,
    observation: Vec<f32>,
    /// The plan still to play, next action last, with the state each action
    /// is expected to start from.
    plan: Vec<(UavAction, EnvSnapshot)>,
    /// Devices the current plan serves by the end of the episode.
    planned_served: u32,
    /// Slot at which the current plan was made.
    planned_at: u32,
    /// Scratch of the schedule rule.
    ranked: Vec<(f64, usize)>,
    urgent: Vec<(u32, usize)>,
    /// The plan of a fleet.
    fleet: Option<FleetPlan>,
}

/// A fleet's plan: every UAV's moves from slot `start + 1` on, and the state
/// each slot is expected to start from.
#[derive(Debug, Clone)]
struct FleetPlan {
    /// The model of the world, and each UAV's relaxation as if it flew
    /// alone (its lattice, rates and value to go).
    model: RisUavEnv,
    relaxations: Vec<Relaxation>,
    /// `to_go[u][n * cells_u + c]`: UAV `u`'s relaxed value to go.
    to_go: Vec<Vec<f64>>,
    /// Each device's best-case bits per slot anywhere on any UAV's lattice.
    best_bits: Vec<f64>,
    /// `moves[t][u]`: UAV `u`'s move in the plan's slot `t`.
    moves: Vec<Vec<Move>>,
    /// The state before each planned slot.
    expected: Vec<EnvSnapshot>,
    /// The next slot of the plan to play.
    next: usize,
}

impl Planner {
    /// A planner with `config`'s budget.
    pub fn new(config: PlannerConfig) -> Result<Self, EnvError> {
        config.validate()?;
        Ok(Planner {
            config,
            world: None,
            observation: Vec::new(),
            plan: Vec::new(),
            planned_served: 0,
            planned_at: 0,
            ranked: Vec::new(),
            urgent: Vec::new(),
            fleet: None,
        })
    }

    /// The search budget.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Devices the current plan serves by the end of the episode (0 before
    /// the first plan).
    pub fn planned_served(&self) -> u32 {
        self.planned_served
    }

    /// Builds the model and the relaxation when the scenario or settings change.
    fn prepare(&mut self, env: &RisUavEnv) -> Result<(), EnvError> {
        let current = self
            .world
            .as_ref()
            .is_some_and(|w| w.model.same_world_as(env));
        if current {
            return Ok(());
        }
        let mut model = env.clone();
        model.stop_recording();
        let mut relaxation = Relaxation::new(env)?;
        relaxation.solve(self.config.dual_iterations as usize);
        let to_go = relaxation.value_to_go();
        let cells = relaxation.cells();
        let best_bits = (0..env.scenario().devices.len())
            .map(|i| {
                (0..cells)
                    .map(|c| relaxation.bits(i, c))
                    .fold(0.0, f64::max)
            })
            .collect();
        self.observation = vec![0.0; model.observation_len()];
        self.world = Some(World {
            model,
            relaxation,
            to_go,
            best_bits,
        });
        self.plan.clear();
        Ok(())
    }

    /// Beam search from `start` to the end of the episode: the plan (next
    /// action last, each with the state it starts from) and the devices it
    /// serves.
    fn search(
        &mut self,
        start: EnvSnapshot,
    ) -> Result<(Vec<(UavAction, EnvSnapshot)>, u32), EnvError> {
        let width = self.config.beam_width as usize;
        let world = self.world.as_mut().ok_or_else(|| EnvError::PolicyFailed {
            policy: "planner".into(),
            reason: "searched before its model was built".into(),
        })?;
        let cells = world.relaxation.cells();
        let mut layers: Vec<Vec<Node>> = Vec::new();
        let mut beam = vec![Node {
            cell: world.relaxation.cell_of(world.model.position()),
            snapshot: start,
            score: 0.0,
            parent: 0,
            action: UavAction::new(Move::Hover, Vec::new()),
        }];
        let mut children: Vec<Node> = Vec::new();
        loop {
            children.clear();
            for (b, node) in beam.iter().enumerate() {
                for m in Move::ALL {
                    let model = &mut world.model;
                    model.restore(&node.snapshot)?;
                    if !model.is_running() {
                        break;
                    }
                    let Some(at) = model.target_of(m) else {
                        continue;
                    };
                    let cell = world.relaxation.cell_of(at);
                    let schedule = schedule_at(
                        model,
                        &world.relaxation,
                        cell,
                        &[],
                        &mut self.ranked,
                        &mut self.urgent,
                    );
                    let action = UavAction::new(m, schedule);
                    model.step(&action, &mut self.observation)?;
                    let n = model.slot();
                    let (_, progress) = progress(model, &world.best_bits);
                    children.push(Node {
                        score: progress + world.to_go[n as usize * cells + cell],
                        snapshot: model.snapshot(),
                        parent: b,
                        action,
                        cell,
                    });
                }
            }
            if children.is_empty() {
                break;
            }
            // The best state per cell, then the best `width` of those.
            prune(&mut children, width, |c| (c.cell, c.score));
            let next = std::mem::take(&mut children);
            layers.push(std::mem::replace(&mut beam, next));
        }
        // `beam` is the last layer, best first; walk back to the start.
        let served = {
            world.model.restore(&beam[0].snapshot)?;
            world.model.completed_at().iter().flatten().count() as u32
        };
        let mut plan = Vec::with_capacity(layers.len());
        let mut node = &beam[0];
        for layer in layers.iter().rev() {
            let parent = &layer[node.parent];
            plan.push((node.action.clone(), parent.snapshot.clone()));
            node = parent;
        }
        Ok((plan, served))
    }
}

/// [`GreedyDeadline`](crate::GreedyDeadline)'s schedule rule for the UAV
/// landing in `cell`, on the relaxation's best-case rates, among the devices
/// not marked in `taken` (shorter than the device count: the rest unmarked;
/// `ranked` and `urgent` are scratch).
fn schedule_at(
    env: &RisUavEnv,
    relaxation: &Relaxation,
    cell: usize,
    taken: &[bool],
    ranked: &mut Vec<(f64, usize)>,
    urgent: &mut Vec<(u32, usize)>,
) -> Vec<usize> {
    let next = env.slot() + 1;
    let devices = &env.scenario().devices;
    ranked.clear();
    ranked.extend(
        (0..devices.len())
            .filter(|&i| !taken.get(i).copied().unwrap_or(false) && env.can_send(i, next))
            .map(|i| (relaxation.bits(i, cell), i)),
    );
    ranked.sort_by(|a, b| {
        b.0.total_cmp(&a.0)
            .then(devices[a.1].deadline.cmp(&devices[b.1].deadline))
            .then(a.1.cmp(&b.1))
    });
    deadline_first(env, ranked, urgent)
}

impl Policy for Planner {
    fn name(&self) -> &str {
        "planner"
    }

    fn reset(&mut self, _seed: u64) {
        self.plan.clear();
        self.planned_served = 0;
        if let Some(f) = &mut self.fleet {
            f.moves.clear();
            f.expected.clear();
            f.next = 0;
        }
    }

    /// A fleet's joint action from the fleet plan (module docs, "A fleet");
    /// one UAV plays [`act`](Policy::act).
    fn act_all(&mut self, env: &RisUavEnv, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        actions.clear();
        if env.uav_count() == 1 {
            actions.push(self.act(env)?);
            return Ok(());
        }
        self.prepare_fleet(env)?;
        let now = env.snapshot();
        let fleet = self.fleet.as_mut().ok_or_else(not_prepared)?;
        let on_plan = fleet
            .expected
            .get(fleet.next)
            .is_some_and(|s| s.same_state(&now));
        if !on_plan {
            fleet.model.restore(&now)?;
            let moves = plan_fleet(fleet, &self.config, &mut self.ranked, &mut self.urgent)?;
            fleet.model.restore(&now)?;
            let (_, expected) = simulate(fleet, &moves, &mut self.ranked, &mut self.urgent)?;
            fleet.moves = moves;
            fleet.expected = expected;
            fleet.next = 0;
        }
        let Some(moves) = fleet.moves.get(fleet.next) else {
            // The episode is over: nothing left to plan (stepping will refuse).
            actions.extend((0..env.uav_count()).map(|_| UavAction::new(Move::Hover, Vec::new())));
            return Ok(());
        };
        fleet.model.restore(&now)?;
        let joint = joint_action(
            &fleet.model,
            &fleet.relaxations,
            moves,
            &mut self.ranked,
            &mut self.urgent,
        );
        fleet.next += 1;
        actions.extend(joint);
        Ok(())
    }

    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        one_uav(env, "the planner's act (a fleet plays act_all)")?;
        self.prepare(env)?;
        let now = env.snapshot();
        let on_plan = self.plan.last().is_some_and(|(_, s)| s.same_state(&now));
        let due = self.config.replan_every_slots > 0
            && env.slot() >= self.planned_at + self.config.replan_every_slots;
        if !on_plan || due {
            let (plan, served) = self.search(now)?;
            if !on_plan || served > self.planned_served {
                self.plan = plan;
                self.planned_served = served;
            }
            self.planned_at = env.slot();
        }
        match self.plan.pop() {
            Some((action, _)) => Ok(action),
            // The episode is over: nothing left to plan (stepping will refuse).
            None => Ok(UavAction::new(Move::Hover, Vec::new())),
        }
    }
}

/// A simulated state's value before the value to go: the devices served
/// so far and `served + PROGRESS_WEIGHT · Σ (share of data collected from the
/// devices that can still finish at their best rate `best_bits`)`.
fn progress(model: &RisUavEnv, best_bits: &[f64]) -> (u32, f64) {
    let n = model.slot();
    let mut partial = 0.0;
    for (i, d) in model.scenario().devices.iter().enumerate() {
        let remaining = d.data_bits - model.fetched()[i];
        if model.completed_at()[i].is_none()
            && d.deadline > n
            && best_bits[i] * f64::from(d.deadline - n) >= remaining
        {
            partial += model.fetched()[i] / d.data_bits;
        }
    }
    let served = model.completed_at().iter().flatten().count();
    (served as u32, served as f64 + PROGRESS_WEIGHT * partial)
}

/// Keeps of a beam layer's `children` the best per cell, then the best
/// `width` of those (ties: the lower cell); `key` gives a child's cell and
/// score.
fn prune<N>(children: &mut Vec<N>, width: usize, key: impl Fn(&N) -> (usize, f64)) {
    children.sort_by(|a, b| {
        let ((ca, sa), (cb, sb)) = (key(a), key(b));
        ca.cmp(&cb).then(sb.total_cmp(&sa))
    });
    children.dedup_by(|a, b| key(a).0 == key(b).0);
    children.sort_by(|a, b| {
        let ((ca, sa), (cb, sb)) = (key(a), key(b));
        sb.total_cmp(&sa).then(ca.cmp(&cb))
    });
    children.truncate(width);
}

/// The error of a plan asked for before its model was built.
fn not_prepared() -> EnvError {
    EnvError::PolicyFailed {
        policy: "planner".into(),
        reason: "planned before its model was built".into(),
    }
}

/// Rounds of best responses of a fleet plan: each UAV in turn replans its
/// moves against the others' current plans.
const FLEET_ROUNDS: usize = 2;

impl Planner {
    /// Builds the fleet's model and relaxation when the scenario or settings
    /// change.
    fn prepare_fleet(&mut self, env: &RisUavEnv) -> Result<(), EnvError> {
        let current = self
            .fleet
            .as_ref()
            .is_some_and(|f| f.model.same_world_as(env));
        if current {
            return Ok(());
        }
        let mut model = env.clone();
        model.stop_recording();
        let mut relaxations = Vec::with_capacity(env.uav_count());
        for start in env.scenario().uav_starts() {
            let mut relaxation = Relaxation::from_starts(env, vec![start])?;
            relaxation.solve(self.config.dual_iterations as usize);
            relaxations.push(relaxation);
        }
        let to_go = relaxations.iter().map(Relaxation::value_to_go).collect();
        let best_bits = (0..env.scenario().devices.len())
            .map(|i| {
                relaxations
                    .iter()
                    .flat_map(|r| (0..r.cells()).map(move |c| r.bits(i, c)))
                    .fold(0.0, f64::max)
            })
            .collect();
        self.observation = vec![0.0; model.observation_len()];
        self.fleet = Some(FleetPlan {
            model,
            relaxations,
            to_go,
            best_bits,
            moves: Vec::new(),
            expected: Vec::new(),
            next: 0,
        });
        Ok(())
    }
}

/// Every UAV's action for `moves` in the model's state: the moves, each UAV's
/// schedule by the rule at its landing cell among the devices the UAVs before
/// it left.
fn joint_action(
    model: &RisUavEnv,
    relaxations: &[Relaxation],
    moves: &[Move],
    ranked: &mut Vec<(f64, usize)>,
    urgent: &mut Vec<(u32, usize)>,
) -> Vec<UavAction> {
    let mut taken = vec![false; model.scenario().devices.len()];
    let mut joint = Vec::with_capacity(moves.len());
    for (u, &m) in moves.iter().enumerate() {
        let at = model.target_of_uav(u, m).unwrap_or(model.positions()[u]);
        let relaxation = &relaxations[u];
        let cell = relaxation.cell_of(at);
        let schedule = schedule_at(model, relaxation, cell, &taken, ranked, urgent);
        for &i in &schedule {
            taken[i] = true;
        }
        joint.push(UavAction::new(m, schedule));
    }
    joint
}

/// Plays `moves` (slot by slot, every UAV's) on the fleet's model from its
/// current state, to the end of the episode or of the moves; the devices
/// served and the state before each slot.
fn simulate(
    fleet: &mut FleetPlan,
    moves: &[Vec<Move>],
    ranked: &mut Vec<(f64, usize)>,
    urgent: &mut Vec<(u32, usize)>,
) -> Result<(u32, Vec<EnvSnapshot>), EnvError> {
    let mut obs = vec![0.0; fleet.model.observation_len()];
    let mut expected = Vec::with_capacity(moves.len());
    for slot in moves {
        if !fleet.model.is_running() {
            break;
        }
        expected.push(fleet.model.snapshot());
        let joint = joint_action(&fleet.model, &fleet.relaxations, slot, ranked, urgent);
        fleet.model.step_joint(&joint, &mut obs)?;
    }
    let served = fleet.model.completed_at().iter().flatten().count() as u32;
    Ok((served, expected))
}

/// A fleet's plan from the model's current state: GreedyDeadline's moves,
/// then [`FLEET_ROUNDS`] rounds in which each UAV in turn takes its best
/// response (a beam search over its own moves, the others' moves fixed) if
/// it serves more.
fn plan_fleet(
    fleet: &mut FleetPlan,
    config: &PlannerConfig,
    ranked: &mut Vec<(f64, usize)>,
    urgent: &mut Vec<(u32, usize)>,
) -> Result<Vec<Vec<Move>>, EnvError> {
    let start = fleet.model.snapshot();
    // The heuristic's moves as the first plan.
    let mut greedy = crate::GreedyDeadline::new();
    let mut moves = Vec::new();
    let mut actions = Vec::new();
    let mut obs = vec![0.0; fleet.model.observation_len()];
    while fleet.model.is_running() {
        Policy::act_all(&mut greedy, &fleet.model, &mut actions)?;
        moves.push(actions.iter().map(|a| a.movement).collect::<Vec<_>>());
        let joint = joint_action(
            &fleet.model,
            &fleet.relaxations,
            moves.last().map_or(&[][..], |m| m),
            ranked,
            urgent,
        );
        fleet.model.step_joint(&joint, &mut obs)?;
    }
    fleet.model.restore(&start)?;
    let (mut served, _) = simulate(fleet, &moves, ranked, urgent)?;
    for _ in 0..FLEET_ROUNDS {
        for u in 0..fleet.model.uav_count() {
            fleet.model.restore(&start)?;
            let (candidate, got) = best_response(fleet, config, &moves, u, ranked, urgent)?;
            if got > served {
                moves = candidate;
                served = got;
            }
        }
    }
    Ok(moves)
}

/// One state of a best response's beam: the state after the slot, its
/// score, its parent in the previous layer, the UAV's move and its cell.
#[derive(Debug, Clone)]
struct FleetNode {
    snapshot: EnvSnapshot,
    score: f64,
    parent: usize,
    movement: Move,
    cell: usize,
    /// Devices served by the end of the slot.
    served: u32,
    /// Whether the node follows the current plan (kept in every layer, so
    /// a best response never serves less than the plan).
    incumbent: bool,
}

/// UAV `u`'s best response to the others' `moves`: the single-UAV planner's
/// beam search over its moves, every simulated slot the whole fleet's, from
/// the model's current state. Returns the plan with `u`'s moves replaced and
/// the devices it serves.
fn best_response(
    fleet: &mut FleetPlan,
    config: &PlannerConfig,
    moves: &[Vec<Move>],
    u: usize,
    ranked: &mut Vec<(f64, usize)>,
    urgent: &mut Vec<(u32, usize)>,
) -> Result<(Vec<Vec<Move>>, u32), EnvError> {
    let width = config.beam_width as usize;
    let cells = fleet.relaxations[u].cells();
    let start = fleet.model.snapshot();
    let mut obs = vec![0.0; fleet.model.observation_len()];
    let mut layers: Vec<Vec<FleetNode>> = Vec::new();
    let mut beam = vec![FleetNode {
        cell: fleet.relaxations[u].cell_of(fleet.model.positions()[u]),
        snapshot: start,
        score: 0.0,
        parent: 0,
        movement: Move::Hover,
        served: 0,
        incumbent: true,
    }];
    let mut children: Vec<FleetNode> = Vec::new();
    let mut slot_moves: Vec<Move> = Vec::new();
    for planned in moves {
        children.clear();
        for (b, node) in beam.iter().enumerate() {
            for m in Move::ALL {
                let model = &mut fleet.model;
                model.restore(&node.snapshot)?;
                if !model.is_running() {
                    break;
                }
                if model.target_of_uav(u, m).is_none() {
                    continue;
                }
                // A planned move out of the area is hovering.
                let follows = node.incumbent
                    && (m == planned[u]
                        || (m == Move::Hover && model.target_of_uav(u, planned[u]).is_none()));
                slot_moves.clear();
                slot_moves.extend_from_slice(planned);
                slot_moves[u] = m;
                let joint = joint_action(model, &fleet.relaxations, &slot_moves, ranked, urgent);
                model.step_joint(&joint, &mut obs)?;
                // The UAV may have been held back by the shield.
                let landed = model.positions()[u];
                let cell = fleet.relaxations[u].cell_of(landed);
                let n = model.slot();
                // Progress at one UAV's best rate, as in the single-UAV
                // search (at the fleet's summed rate it sends the beam after
                // devices it cannot serve: half the devices under
                // `ris-regime`).
                let (served, progress) = progress(model, &fleet.best_bits);
                children.push(FleetNode {
                    score: progress + fleet.to_go[u][n as usize * cells + cell],
                    snapshot: model.snapshot(),
                    parent: b,
                    movement: m,
                    cell,
                    served,
                    incumbent: follows,
                });
            }
        }
        if children.is_empty() {
            break;
        }
        let incumbent = children.iter().find(|c| c.incumbent).cloned();
        prune(&mut children, width, |c| (c.cell, c.score));
        if let Some(inc) = incumbent {
            match children.iter_mut().find(|c| c.cell == inc.cell) {
                Some(c) if !c.incumbent && c.score <= inc.score => *c = inc,
                Some(_) => {}
                None => children.push(inc),
            }
        }
        let next = std::mem::take(&mut children);
        layers.push(std::mem::replace(&mut beam, next));
    }
    // The final state that serves most (ties: the better score).
    let best = beam
        .iter()
        .enumerate()
        .max_by(|(_, a), (_, b)| a.served.cmp(&b.served).then(a.score.total_cmp(&b.score)))
        .map_or(0, |(k, _)| k);
    let served = beam[best].served;
    // Walk back from the best final state: UAV u's moves, last slot first.
    let mut own = Vec::with_capacity(layers.len());
    let mut node = &beam[best];
    for layer in layers.iter().rev() {
        own.push(node.movement);
        node = &layer[node.parent];
    }
    own.reverse();
    let mut plan = moves.to_vec();
    for (slot, m) in plan.iter_mut().zip(own) {
        slot[u] = m;
    }
    Ok((plan, served))
}
