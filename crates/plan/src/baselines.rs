//! The baselines: the paper's two and ours, each a [`Policy`] for any
//! [`WorldView`].
//!
//! - [`RandomWalk`]: the paper's random-walk UAV; schedules by rate.
//! - [`Stationary`]: the paper's stationary UAV at the area's centre; schedules by
//!   rate.
//! - [`GreedyDeadline`]: a strong hand-written heuristic the paper does not have
//!   (earliest deadline first among devices that can still finish, flying toward
//!   the most urgent one: the world's [`DeadlineRule`]).
//!
//! All are deterministic given the seed passed to [`Policy::reset`], and act
//! on any world that shows its state through [`WorldView`] (their rates come
//! from the world's channel model, so they rank devices with the model in
//! use); with several UAVs each flies the fleet through [`per_uav`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::Point3;
use ris_uav_env::{
    DeadlineRule, EnvError, Move, Policy, RateScheduler, UavAction, WorldView, landing, per_uav,
    toward,
};

/// The paper's "Random Walk UAV": each slot one of the 5 moves uniformly at random
/// (a move out of the area keeps the UAV in place, as for every policy); the `C`
/// channels go to the devices with the best rates at the new position
/// ([`RateScheduler`]). BCD (or whatever the environment is configured with) sets
/// the phases.
#[derive(Debug, Clone)]
pub struct RandomWalk {
    rng: ChaCha8Rng,
    scheduler: RateScheduler,
}

impl Default for RandomWalk {
    fn default() -> Self {
        Self::new()
    }
}

impl RandomWalk {
    /// A random walk for any world (seeded by [`Policy::reset`]).
    pub fn new() -> Self {
        RandomWalk {
            rng: ChaCha8Rng::seed_from_u64(0),
            scheduler: RateScheduler::new(),
        }
    }

    /// The policy's name for reports, `random-walk` (also [`Policy::name`]; inherent
    /// so a concrete baseline needs no type annotation).
    pub fn name(&self) -> &'static str {
        "random-walk"
    }

    /// Prepares for a new episode (also [`Policy::reset`]).
    pub fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5241_4E44_4F4D);
    }
}

impl<W: WorldView + ?Sized> Policy<W> for RandomWalk {
    fn name(&self) -> &str {
        RandomWalk::name(self)
    }

    fn reset(&mut self, seed: u64) {
        RandomWalk::reset(self, seed);
    }

    fn act(&mut self, env: &W) -> Result<UavAction, EnvError> {
        let movement = Move::ALL[self.rng.random_range(0..Move::ALL.len())];
        let schedule = self.scheduler.schedule(env, landing(env, movement))?;
        Ok(UavAction::new(movement, schedule))
    }

    /// Each UAV walks at random (in UAV order from the one stream) and takes
    /// the best rates among the devices the UAVs before it left.
    fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        if env.uav_count() == 1 {
            actions.clear();
            actions.push(Policy::<W>::act(self, env)?);
            return Ok(());
        }
        per_uav(env, actions, |_, view| Policy::act(self, view))
    }
}

/// The paper's "Stationary UAV": it stays at the middle of the area (flying there
/// first if it starts elsewhere, then hovering); the `C` channels go to the
/// devices with the best rates ([`RateScheduler`]).
#[derive(Debug, Clone)]
pub struct Stationary {
    scheduler: RateScheduler,
}

impl Default for Stationary {
    fn default() -> Self {
        Self::new()
    }
}

impl Stationary {
    /// A stationary UAV for any world.
    pub fn new() -> Self {
        Stationary {
            scheduler: RateScheduler::new(),
        }
    }

    /// The policy's name for reports, `stationary` (also [`Policy::name`]; inherent
    /// so a concrete baseline needs no type annotation).
    pub fn name(&self) -> &'static str {
        "stationary"
    }

    /// Prepares for a new episode (also [`Policy::reset`]).
    pub fn reset(&mut self, _seed: u64) {}
}

impl<W: WorldView + ?Sized> Policy<W> for Stationary {
    fn name(&self) -> &str {
        Stationary::name(self)
    }

    fn reset(&mut self, seed: u64) {
        Stationary::reset(self, seed);
    }

    fn act(&mut self, env: &W) -> Result<UavAction, EnvError> {
        let area = &env.scenario().config.area;
        let centre = Point3::new(area.size_x_m / 2.0, area.size_y_m / 2.0, env.position().z);
        self.hold(env, centre)
    }

    /// Each UAV holds its own start (the fleet's spread) and takes the best
    /// rates among the devices the UAVs before it left.
    fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        if env.uav_count() == 1 {
            actions.clear();
            actions.push(Policy::<W>::act(self, env)?);
            return Ok(());
        }
        let starts = env.scenario().uav_starts();
        per_uav(env, actions, |u, view| {
            let at = starts.get(u).copied().unwrap_or(view.position());
            self.hold(view, at)
        })
    }
}

impl Stationary {
    /// Flies toward `at` and hovers there, scheduling by rate.
    fn hold<W: WorldView + ?Sized>(&mut self, env: &W, at: Point3) -> Result<UavAction, EnvError> {
        let movement = toward(env, at);
        let schedule = self.scheduler.schedule(env, landing(env, movement))?;
        Ok(UavAction::new(movement, schedule))
    }
}

/// Earliest deadline first, with travel: the world's [`DeadlineRule`] as a
/// policy. Each slot it flies toward the most urgent device that can still
/// finish and schedules earliest deadline first among the senders (the
/// rule's steps 1-3); a fleet splits the urgent devices between its UAVs.
#[derive(Debug, Clone, Default)]
pub struct GreedyDeadline {
    rule: DeadlineRule,
}

impl GreedyDeadline {
    /// The heuristic for any world.
    pub fn new() -> Self {
        GreedyDeadline {
            rule: DeadlineRule::new(),
        }
    }

    /// The schedule of the rule's step 3 for the UAV landing at `at`
    /// ([`DeadlineRule::schedule_at`]).
    pub fn schedule_at<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        at: Point3,
    ) -> Result<Vec<usize>, EnvError> {
        self.rule.schedule_at(env, at)
    }
}

impl GreedyDeadline {
    /// The policy's name for reports, `greedy-deadline` (also [`Policy::name`]; inherent
    /// so a concrete baseline needs no type annotation).
    pub fn name(&self) -> &'static str {
        "greedy-deadline"
    }

    /// Prepares for a new episode (also [`Policy::reset`]).
    pub fn reset(&mut self, _seed: u64) {
        self.rule.forget_rates();
    }
}

impl<W: WorldView + ?Sized> Policy<W> for GreedyDeadline {
    fn name(&self) -> &str {
        GreedyDeadline::name(self)
    }

    fn reset(&mut self, seed: u64) {
        GreedyDeadline::reset(self, seed);
    }

    fn act(&mut self, env: &W) -> Result<UavAction, EnvError> {
        self.rule.refresh_rates(env)?;
        let goal = self.rule.most_urgent(env);
        self.rule.act_toward(env, goal)
    }

    /// The urgent devices split between the UAVs: in UAV order, each heads
    /// for the most urgent device (as from where it is) that no UAV before
    /// it claimed, and schedules earliest deadline first among the devices
    /// the UAVs before it left.
    fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        if env.uav_count() == 1 {
            actions.clear();
            actions.push(Policy::<W>::act(self, env)?);
            return Ok(());
        }
        self.rule.refresh_rates(env)?;
        let mut claimed = vec![false; env.scenario().devices.len()];
        per_uav(env, actions, |_, view| {
            let goal = self.rule.most_urgent_but(view, &claimed);
            if let Some(g) = goal {
                claimed[g] = true;
            }
            self.rule.act_toward(view, goal)
        })
    }
}
