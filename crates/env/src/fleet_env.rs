//! [`FleetEnv`]: a fleet of UAVs as a multi-agent environment, each UAV an
//! agent that chooses its move (the trajectory formulation, one agent per
//! UAV), for multi-agent learners and PettingZoo's parallel API.
//!
//! **Agents** `0..U` act together each slot; the reward is the world's, shared
//! by all (they cooperate). Agent `u`'s move is one of the 5; its `C` channels
//! go to [`GreedyDeadline::schedule_at`](crate::GreedyDeadline::schedule_at)'s
//! choice at its landing position among the devices the agents before it left
//! (so no device is scheduled twice), and the world plays the slot
//! ([`RisUavEnv`]'s `step_joint`, with its separation rule).
//!
//! **Observation of agent `u`** (length `3 + 12 K + 2 (U − 1) + U`, every
//! entry in `[-3, 4]`): the trajectory formulation's view from UAV `u`
//! ([`TrajectoryView`], `3 + 12 K`), then the other UAVs' offsets
//! `(x_v − x_u)/X, (y_v − y_u)/Y` in UAV order, then the one-hot index of `u`.
//!
//! **Masks**: agent `u` may hover, and make a move that stays inside the area
//! and keeps the minimum separation from every other UAV's current position.
//!
//! **State** for a centralised critic: the paper's observation of the whole
//! world (eq. 14 with every UAV's position, [`RisUavEnv`]'s observation).

use crate::environment::check_len;
use crate::{
    EnvError, Environment, Move, RisUavEnv, SlotInfo, TrajectoryConfig, TrajectoryView, Transition,
    UavAction, UavView, WorldView,
};

/// A fleet of UAVs as agents that choose their moves (module docs).
#[derive(Debug, Clone)]
pub struct FleetEnv {
    env: RisUavEnv,
    view: TrajectoryView,
    /// Scratch: the world's observation, the joint action, the devices
    /// taken by earlier agents, and none taken (for observing).
    state: Vec<f32>,
    actions: Vec<UavAction>,
    taken: Vec<bool>,
    free: Vec<bool>,
}

impl FleetEnv {
    /// The agents of `env`'s fleet (any `U`, one included), each seeing its
    /// UAV's trajectory view of `config`.
    pub fn new(env: RisUavEnv, config: TrajectoryConfig) -> Result<Self, EnvError> {
        let view = TrajectoryView::new(config)?;
        let devices = env.scenario().devices.len();
        let u = env.uav_count();
        Ok(FleetEnv {
            state: vec![0.0; env.observation_len()],
            actions: (0..u)
                .map(|_| UavAction::new(Move::Hover, Vec::new()))
                .collect(),
            taken: vec![false; devices],
            free: vec![false; devices],
            view,
            env,
        })
    }

    /// The world.
    pub fn inner(&self) -> &RisUavEnv {
        &self.env
    }

    /// Number of agents, the UAVs `U`.
    pub fn agents(&self) -> usize {
        self.env.uav_count()
    }

    /// Choices of each agent: the 5 moves.
    pub fn choices(&self) -> usize {
        Move::ALL.len()
    }

    /// Length of one agent's observation: `3 + 12 K + 2 (U − 1) + U`.
    pub fn observation_len(&self) -> usize {
        let u = self.agents();
        self.view.observation_len() + 2 * (u - 1) + u
    }

    /// Length of the global state: the world's observation, `6 I + 1 + 2 U`.
    pub fn state_len(&self) -> usize {
        self.env.observation_len()
    }

    /// Starts the episode of `seed` and writes every agent's observation into
    /// `observations` (`U × observation_len`, agent by agent).
    pub fn reset(&mut self, seed: u64, observations: &mut [f32]) -> Result<(), EnvError> {
        check_len(
            "observations",
            observations.len(),
            self.agents() * self.observation_len(),
        )?;
        self.env.reset(seed, &mut self.state)?;
        self.view.reset();
        self.observe(observations)
    }

    /// Writes every agent's observation of the current state (module docs).
    pub fn observe(&mut self, observations: &mut [f32]) -> Result<(), EnvError> {
        let (u, len) = (self.agents(), self.observation_len());
        check_len("observations", observations.len(), u * len)?;
        let view_len = self.view.observation_len();
        let area = &self.env.scenario().config.area;
        let (x_max, y_max) = (area.size_x_m, area.size_y_m);
        for (a, obs) in observations.chunks_exact_mut(len).enumerate() {
            let uav = UavView::new(&self.env, a, &self.free)?;
            self.view.observe(&uav, &mut obs[..view_len])?;
            let here = self.env.positions()[a];
            let mut k = view_len;
            for (b, p) in self.env.positions().iter().enumerate() {
                if b != a {
                    obs[k] = ((p.x - here.x) / x_max) as f32;
                    obs[k + 1] = ((p.y - here.y) / y_max) as f32;
                    k += 2;
                }
            }
            for (b, o) in obs[k..].iter_mut().enumerate() {
                *o = f32::from(u8::from(b == a));
            }
        }
        Ok(())
    }

    /// Writes the global state (the world's observation) into `state`.
    pub fn state(&self, state: &mut [f32]) -> Result<(), EnvError> {
        self.env.observe(state)
    }

    /// Writes every agent's move mask into `masks` (`U × 5`, agent by agent,
    /// in [`Move::ALL`] order; module docs).
    pub fn action_masks(&self, masks: &mut [bool]) -> Result<(), EnvError> {
        let moves = Move::ALL.len();
        check_len("masks", masks.len(), self.agents() * moves)?;
        let d_min = self.env.scenario().config.fleet.min_separation_m;
        let positions = self.env.positions();
        for (a, mask) in masks.chunks_exact_mut(moves).enumerate() {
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

    /// Every agent's move `moves[u]` (an index into [`Move::ALL`]), each with
    /// the rule's schedule, played as one slot of the world; every agent's
    /// next observation goes into `observations`. The reward is shared.
    pub fn step(
        &mut self,
        moves: &[usize],
        observations: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        let u = self.agents();
        if moves.len() != u {
            return Err(EnvError::ActionCount {
                got: moves.len(),
                expected: u,
            });
        }
        check_len(
            "observations",
            observations.len(),
            u * self.observation_len(),
        )?;
        if !self.env.is_running() {
            return Err(EnvError::EpisodeOver);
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
        self.observe(observations)?;
        Ok(t)
    }
}
