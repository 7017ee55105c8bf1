//! A lookahead at execution for a fleet: the rollout algorithm (Bertsekas,
//! "Rollout, Policy Iteration, and Distributed Reinforcement Learning",
//! 2020), one UAV at a time, over a base policy of the fleet's moves (a
//! trained controller, [`Agent`], or a rule such as
//! [`GreedyDeadline`](ris_uav_plan::GreedyDeadline), [`PolicyMoves`]).
//!
//! Each slot the base proposes every UAV's move; then, UAV by UAV, each move
//! the UAV's mask allows is tried on a copy of the world, with the moves
//! already settled for the UAVs before it and the base's for those after,
//! and the base flies every UAV of the copy for the rest of the
//! [`LookaheadConfig::horizon_slots`]; the move whose copy gathered the most
//! reward (the world's objective: devices served, or minus the age with the
//! AoI objective) is kept, the base's own on a tie. With a horizon that
//! reaches the episode's end, the episode's return is at least the base's
//! (the rollout algorithm's cost improvement: the base's move is always a
//! candidate, and a deterministic world and base make each copy's reward the
//! base's true return from there).
//!
//! The base acts on each UAV's own observation; the lookahead copies the
//! whole world, so it is centralised, full-information execution, as the
//! planner is. A slot costs up to `5 U` trials of `H` slots each per pass
//! (`U` UAVs, `H` the horizon): about 2.6 s an episode of the `multi-uav`
//! preset with `H = 50` on one core (docs/marl.md).
//!
//! ```no_run
//! use ris_uav_env::{EnvConfig, FleetEnv, RisUavEnv};
//! use ris_uav_rl::{ActionSpace, Environment};
//! use ris_uav_ppo::Agent;
//! use ris_uav_agents::{FleetControllerConfig, LookaheadConfig, fly_fleet_lookahead};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! let config = FleetControllerConfig::ours();
//! let world = RisUavEnv::new(ScenarioConfig::preset("multi-uav")?, EnvConfig::default())?;
//! let mut env = FleetEnv::new(world, config.view())?;
//! let run = std::path::Path::new("runs/ippo-1");
//! let mut agent = Agent::load(run, env.observation_len(), ActionSpace::Discrete { n: 5 })?;
//! let lookahead = LookaheadConfig {
//!     horizon_slots: 50,
//!     ..LookaheadConfig::default()
//! };
//! let metrics = fly_fleet_lookahead(&mut agent, &mut env, 1_000_000, &lookahead)?;
//! println!("{} served, mean AoI {:.2}", metrics.served, metrics.mean_aoi_slots);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EpisodeMetrics, FleetEnv, Move, Policy, RisUavEnv, UavAction};
use ris_uav_rl::Environment;
use serde::{Deserialize, Serialize};
use tch::Tensor;

use crate::fleet_controller::check_fleet_rows;
use ris_uav_ppo::{Agent, PpoError, Sample};

/// Moves per UAV.
const MOVES: usize = Move::ALL.len();

/// Settings of [`fly_fleet_lookahead`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LookaheadConfig {
    /// Slots each trial move is followed for, its own included (at least 1);
    /// a trial stops earlier where the episode ends.
    pub horizon_slots: u32,
    /// Passes over the UAVs each slot (at least 1): a second pass tries each
    /// UAV's moves again with every other UAV's settled move, not the base's.
    pub sweeps: u32,
}

impl Default for LookaheadConfig {
    /// 100 slots (to the end of every episode of the presets' horizon), one
    /// pass.
    fn default() -> Self {
        LookaheadConfig {
            horizon_slots: 100,
            sweeps: 1,
        }
    }
}

impl LookaheadConfig {
    /// Checks the horizon and the passes are at least 1.
    pub fn validate(&self) -> Result<(), PpoError> {
        for (field, value) in [
            ("horizon_slots", self.horizon_slots),
            ("sweeps", self.sweeps),
        ] {
            if value == 0 {
                return Err(PpoError::InvalidCount {
                    field,
                    value: 0,
                    expected: "at least 1".into(),
                });
            }
        }
        Ok(())
    }
}

/// A base policy of a fleet's moves for [`fly_fleet_lookahead`]. For the
/// cost improvement of the module docs its moves must follow from the
/// worlds' states alone (no random draws, no memory of earlier calls).
pub trait FleetMoves {
    /// Prepares for the episode of `seed` (before its first slot).
    fn reset(&mut self, seed: u64) {
        let _ = seed;
    }

    /// The joint move of each world of `worlds` into `moves` (cleared first;
    /// `worlds.len() × U` indices into [`Move::ALL`], world by world), given
    /// each one's rows `rows` (`worlds.len() × U × observation_len`) and
    /// masks `masks` (`worlds.len() × U × 5`), as the worlds wrote them.
    fn fleet_moves(
        &mut self,
        worlds: &[FleetEnv],
        rows: &[f32],
        masks: &[bool],
        moves: &mut Vec<usize>,
    ) -> Result<(), PpoError>;
}

/// A trained controller's greedy moves (the most probable allowed move of
/// each row, as [`fly_fleet`](crate::fly_fleet) plays them), every world's
/// rows in one batch.
impl FleetMoves for Agent<usize> {
    fn fleet_moves(
        &mut self,
        worlds: &[FleetEnv],
        rows: &[f32],
        masks: &[bool],
        moves: &mut Vec<usize>,
    ) -> Result<(), PpoError> {
        moves.clear();
        let Some(first) = worlds.first() else {
            return Ok(());
        };
        check_fleet_rows(self, first)?;
        let len = first.observation_len();
        let n: usize = worlds.iter().map(|w| w.agent_rows()).sum();
        for (field, got, expected) in [
            ("lookahead rows", rows.len(), n * len),
            ("lookahead masks", masks.len(), n * MOVES),
        ] {
            if got != expected {
                return Err(PpoError::LengthMismatch {
                    field,
                    got,
                    expected,
                });
            }
        }
        let x = Tensor::from_slice(rows).view([n as i64, len as i64]);
        let (logits, _) = self.infer(&x);
        let logits = Vec::<f32>::try_from(logits.view([-1]))?;
        let width = logits.len() / n;
        // Greedy acting draws nothing from it.
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut sample = Sample::default();
        let head = self.head();
        for r in 0..n {
            let (row, mask) = (
                &logits[r * width..(r + 1) * width],
                &masks[r * MOVES..(r + 1) * MOVES],
            );
            head.sample(row, mask, true, &mut rng, &mut sample)?;
            moves.push(sample.choice);
        }
        Ok(())
    }
}

/// A rule of the env crate (a [`Policy`] that flies a fleet, e.g.
/// [`GreedyDeadline`](ris_uav_plan::GreedyDeadline)) as a base: its move for
/// each UAV (the world's rule then schedules, as for any base). A rule that
/// draws random numbers ([`RandomWalk`](ris_uav_plan::RandomWalk)) draws them
/// in the trials too, so a trial does not replay its own episode and the
/// cost improvement of the module docs does not hold for it.
#[derive(Debug, Clone)]
pub struct PolicyMoves<P> {
    /// The rule.
    pub policy: P,
    actions: Vec<UavAction>,
}

impl<P> PolicyMoves<P> {
    /// `policy` as a base of moves.
    pub fn new(policy: P) -> Self {
        PolicyMoves {
            policy,
            actions: Vec::new(),
        }
    }
}

impl<P: Policy<RisUavEnv>> FleetMoves for PolicyMoves<P> {
    fn reset(&mut self, seed: u64) {
        self.policy.reset(seed);
    }

    fn fleet_moves(
        &mut self,
        worlds: &[FleetEnv],
        _rows: &[f32],
        _masks: &[bool],
        moves: &mut Vec<usize>,
    ) -> Result<(), PpoError> {
        moves.clear();
        for world in worlds {
            self.policy
                .act_all(world.inner(), &mut self.actions)
                .map_err(PpoError::env)?;
            moves.extend(self.actions.iter().map(|a| a.movement.index()));
        }
        Ok(())
    }
}

/// Flies the episode of `seed` in `env` with `base` improved by the
/// lookahead (module docs); returns its metrics.
pub fn fly_fleet_lookahead(
    base: &mut dyn FleetMoves,
    env: &mut FleetEnv,
    seed: u64,
    config: &LookaheadConfig,
) -> Result<EpisodeMetrics, PpoError> {
    let mut lookahead = Lookahead::new(*config)?;
    let (u, len) = (env.agent_rows(), env.observation_len());
    let mut rows = vec![0.0; u * len];
    let mut chosen = Vec::with_capacity(u);
    base.reset(seed);
    env.reset(seed, &mut rows).map_err(PpoError::env)?;
    while env.inner().is_running() {
        lookahead.improve(base, env, &rows, &mut chosen)?;
        env.step_joint(&chosen, &mut rows).map_err(PpoError::env)?;
    }
    Ok(env.inner().metrics())
}

/// The lookahead of [`fly_fleet_lookahead`] one state at a time: the joint
/// move it flies from a world's current state, for a teacher whose moves a
/// policy learns (expert iteration,
/// [`fleet_lookahead_demonstrations`](crate::fleet_lookahead_demonstrations)).
/// It keeps the scratch of its trials between calls.
#[derive(Debug)]
pub struct Lookahead {
    config: LookaheadConfig,
    min_gain: f64,
    trials: Trials,
    rows: Vec<f32>,
    mask: Vec<bool>,
}

impl Lookahead {
    /// A lookahead with `config` (validated).
    pub fn new(config: LookaheadConfig) -> Result<Self, PpoError> {
        config.validate()?;
        Ok(Lookahead {
            config,
            min_gain: 0.0,
            trials: Trials::default(),
            rows: Vec::new(),
            mask: Vec::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &LookaheadConfig {
        &self.config
    }

    /// The lookahead keeping the settled move (the base's, in the first
    /// pass) unless another gathers more than `gain` more reward, in the
    /// world's reward units (0 by default: any more). `gain` must be finite
    /// and at least 0.
    pub fn with_min_gain(mut self, gain: f64) -> Result<Self, PpoError> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(PpoError::OutOfRange {
                field: "min_gain",
                value: gain,
                range: "[0, inf)",
            });
        }
        self.min_gain = gain;
        Ok(self)
    }

    /// The joint move (one index into [`Move::ALL`] per UAV, into `moves`)
    /// the lookahead over `base` flies from `env`'s current state. A base
    /// with a memory of its own should have been [`reset`](FleetMoves::reset)
    /// for the episode.
    pub fn moves(
        &mut self,
        base: &mut dyn FleetMoves,
        env: &FleetEnv,
        moves: &mut Vec<usize>,
    ) -> Result<(), PpoError> {
        // The rows are written by the world; a copy spares `env` the scratch.
        let mut here = env.clone();
        let mut rows = std::mem::take(&mut self.rows);
        rows.resize(env.agent_rows() * env.observation_len(), 0.0);
        here.observe(&mut rows).map_err(PpoError::env)?;
        let improved = self.improve(base, env, &rows, moves);
        self.rows = rows;
        improved
    }

    /// [`moves`](Self::moves) given the state's rows `rows`, as the world
    /// last wrote them.
    fn improve(
        &mut self,
        base: &mut dyn FleetMoves,
        env: &FleetEnv,
        rows: &[f32],
        chosen: &mut Vec<usize>,
    ) -> Result<(), PpoError> {
        let u = env.agent_rows();
        self.mask.resize(u * MOVES, false);
        env.action_mask(&mut self.mask).map_err(PpoError::env)?;
        base.fleet_moves(std::slice::from_ref(env), rows, &self.mask, chosen)?;
        check_moves(chosen.len(), u)?;
        let mask = &self.mask;
        for a in (0..self.config.sweeps).flat_map(|_| 0..u) {
            let own = chosen[a];
            // The move settled so far (the base's in the first pass) first,
            // so that a tie keeps it.
            let candidates: Vec<usize> = std::iter::once(own)
                .chain((0..MOVES).filter(|&m| m != own && mask[a * MOVES + m]))
                .collect();
            if candidates.len() == 1 {
                continue;
            }
            let totals =
                self.trials
                    .run(base, env, chosen, a, &candidates, self.config.horizon_slots)?;
            let mut best = 0;
            for (c, &total) in totals.iter().enumerate() {
                if total > totals[best] {
                    best = c;
                }
            }
            if totals[best] > totals[0] + self.min_gain {
                chosen[a] = candidates[best];
            }
        }
        Ok(())
    }
}

/// Scratch of one slot's trials: the copies of the world, their rows and
/// masks (copy by copy), the base's moves for them and their rewards so far.
#[derive(Debug, Default)]
struct Trials {
    copies: Vec<FleetEnv>,
    rows: Vec<f32>,
    masks: Vec<bool>,
    moves: Vec<usize>,
    totals: Vec<f64>,
}

/// Checks a base gave one move per UAV of the worlds it was asked about.
fn check_moves(got: usize, expected: usize) -> Result<(), PpoError> {
    if got != expected {
        return Err(PpoError::LengthMismatch {
            field: "the base's moves",
            got,
            expected,
        });
    }
    Ok(())
}

impl Trials {
    /// The reward each of `candidates` (UAV `a`'s moves, the others' from
    /// `chosen`) gathers over `horizon` slots of copies of `env`, the base
    /// flying after the first; the copies step side by side so that the base
    /// reads all their rows at once, where they lie.
    fn run(
        &mut self,
        base: &mut dyn FleetMoves,
        env: &FleetEnv,
        chosen: &[usize],
        a: usize,
        candidates: &[usize],
        horizon: u32,
    ) -> Result<&[f64], PpoError> {
        let (u, len) = (env.agent_rows(), env.observation_len());
        let n = candidates.len();
        self.copies.clear();
        self.copies
            .extend(std::iter::repeat_with(|| env.clone()).take(n));
        self.rows.resize(n * u * len, 0.0);
        self.masks.resize(n * u * MOVES, false);
        self.totals.clear();
        let mut joint = chosen.to_vec();
        for ((copy, &m), rows) in self
            .copies
            .iter_mut()
            .zip(candidates)
            .zip(self.rows.chunks_exact_mut(u * len))
        {
            joint[a] = m;
            self.totals
                .push(copy.step_joint(&joint, rows).map_err(PpoError::env)?.reward);
        }
        for _ in 1..horizon {
            // The copies are at the same slot and the world's episodes end at
            // its horizon, so they end together.
            if !self.copies[0].inner().is_running() {
                break;
            }
            for (copy, mask) in self
                .copies
                .iter()
                .zip(self.masks.chunks_exact_mut(u * MOVES))
            {
                copy.action_mask(mask).map_err(PpoError::env)?;
            }
            base.fleet_moves(&self.copies, &self.rows, &self.masks, &mut self.moves)?;
            check_moves(self.moves.len(), n * u)?;
            let steps = self
                .copies
                .iter_mut()
                .zip(self.moves.chunks_exact(u))
                .zip(self.rows.chunks_exact_mut(u * len))
                .zip(&mut self.totals);
            for (((copy, joint), out), total) in steps {
                *total += copy.step_joint(joint, out).map_err(PpoError::env)?.reward;
            }
        }
        Ok(&self.totals)
    }
}
