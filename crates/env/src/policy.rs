//! Policies for [`RisUavEnv`] behind one [`Policy`] trait, and the baselines.
//!
//! - [`RandomWalk`]: the paper's random-walk UAV; schedules by rate.
//! - [`Stationary`]: the paper's stationary UAV at the area's centre; schedules by
//!   rate.
//! - [`GreedyDeadline`]: a strong hand-written heuristic the paper does not have
//!   (earliest deadline first among devices that can still finish, flying toward
//!   the most urgent one).
//!
//! All are deterministic given the seed passed to [`Policy::reset`], and act
//! on any world that shows its state through [`WorldView`] (their rates come
//! from the world's channel model, so they rank devices with the model in
//! use).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Point3, horizontal_distance};

use crate::world::{landing, toward};
use crate::{
    EnvError, EpisodeMetrics, Move, RateCase, RateScratch, RisUavEnv, UavAction, UavView, WorldView,
};
use ris_uav_rl::Environment;

/// A decision rule for the RIS-UAV MDP over worlds of type `W` (by default
/// the paper's [`RisUavEnv`]). It sees the world's full state (heuristics need
/// positions and windows); a learned agent reads the observation and action
/// mask from the same world. The baselines implement it for every
/// [`WorldView`], so they also play a user's wrapper or world.
pub trait Policy<W: ?Sized = RisUavEnv> {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Prepares for a new episode; `seed` drives any randomness of the policy.
    fn reset(&mut self, seed: u64);

    /// The action for the next slot of `env`.
    fn act(&mut self, env: &W) -> Result<UavAction, EnvError>;

    /// The actions of every UAV of `env` for the next slot, in UAV order,
    /// into `actions` (cleared first). The default is one action, from
    /// [`act`](Self::act): a policy that flies one UAV. The baselines fly any
    /// fleet.
    fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        actions.clear();
        actions.push(self.act(env)?);
        Ok(())
    }
}

/// The actions of each UAV of `env` by `one`, a single-UAV rule applied to
/// each UAV's [`UavView`] in UAV order; the devices a UAV schedules are taken
/// for the UAVs after it.
fn per_uav<W: WorldView + ?Sized>(
    env: &W,
    actions: &mut Vec<UavAction>,
    mut one: impl FnMut(usize, &UavView<'_, W>) -> Result<UavAction, EnvError>,
) -> Result<(), EnvError> {
    actions.clear();
    let mut taken = vec![false; env.scenario().devices.len()];
    for u in 0..env.uav_count() {
        let action = one(u, &UavView::new(env, u, &taken)?)?;
        for &i in &action.schedule {
            if let Some(t) = taken.get_mut(i) {
                *t = true;
            }
        }
        actions.push(action);
    }
    Ok(())
}

/// Plays one whole episode of `policy` on `env`, reset with `seed` (the policy is
/// reset with the same seed), and returns its metrics. `env` is any world
/// that shows its state ([`WorldView`]) and steps with [`UavAction`]s; each
/// slot the policy acts for every UAV ([`Policy::act_all`]) and the world
/// steps them together ([`Environment::step_joint`]).
pub fn run_episode<W>(
    env: &mut W,
    policy: &mut dyn Policy<W>,
    seed: u64,
) -> Result<EpisodeMetrics, EnvError>
where
    W: WorldView + Environment<Action = UavAction, Error = EnvError>,
{
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(seed, &mut obs)?;
    policy.reset(seed);
    let mut actions = Vec::with_capacity(env.uav_count());
    while env.is_running() {
        policy.act_all(env, &mut actions)?;
        env.step_joint(&actions, &mut obs)?;
    }
    Ok(env.metrics())
}

/// Ranks devices by the rate they could get from a UAV position: the world's
/// [`RateCase::Planning`] rate, for the paper's channel the single-device rate
/// with ideally aligned continuous phases,
/// `log2(1 + P (|h_d| + Σ|a_m|)² / σ²)`, an upper bound of what BCD gives them.
#[derive(Debug, Clone)]
pub struct RateScheduler {
    scratch: RateScratch,
    /// Rates of the last fill, bits per slot.
    gains: Vec<f64>,
    /// Scratch: the devices that can send in the next slot.
    senders: Vec<usize>,
    /// `(rate, device)` of the candidates of the last call, best first.
    ranked: Vec<(f64, usize)>,
}

impl Default for RateScheduler {
    fn default() -> Self {
        Self::new()
    }
}

impl RateScheduler {
    /// A scheduler for any world (its scratch grows to the world's `M`).
    pub fn new() -> Self {
        RateScheduler {
            scratch: RateScratch::default(),
            gains: Vec::new(),
            senders: Vec::new(),
            ranked: Vec::new(),
        }
    }

    /// The best-case rate of device `i` with the UAV at `at`, in bits per slot
    /// (`B τ log2(1 + Γ)`): the world's channel model's
    /// [`RateCase::Planning`] rate (for the paper's model, the expected direct
    /// gain of eq. 3, whatever LoS model the world samples, so ranking never
    /// draws randomness, plus, unless the world ignores the RIS, the cascaded
    /// amplitude with ideally aligned phases).
    pub fn rate<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        at: Point3,
        i: usize,
    ) -> Result<f64, EnvError> {
        self.rates_into(env, at, &[i])?;
        Ok(self.gains[0])
    }

    /// The best-case rates of `devices` from `at` into
    /// `self.gains[..devices.len()]`.
    fn rates_into<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        at: Point3,
        devices: &[usize],
    ) -> Result<(), EnvError> {
        self.gains.resize(devices.len(), 0.0);
        env.best_case_bits(
            at,
            devices,
            RateCase::Planning,
            &mut self.scratch,
            &mut self.gains,
        )
    }

    /// Every device that could send in the next slot with its rate, best first,
    /// as the last [`schedule`](Self::schedule) ranked them.
    pub fn ranked(&self) -> &[(f64, usize)] {
        &self.ranked
    }

    /// The (up to) `C` devices that can send in the next slot with the highest
    /// rates from `at`, best first; ties go to the earlier deadline, then the lower
    /// index.
    pub fn schedule<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        at: Point3,
    ) -> Result<Vec<usize>, EnvError> {
        let next = env.slot() + 1;
        let mut senders = std::mem::take(&mut self.senders);
        senders.clear();
        senders.extend((0..env.scenario().devices.len()).filter(|&i| env.can_send(i, next)));
        let filled = self.rates_into(env, at, &senders);
        self.senders = senders;
        filled?;
        self.ranked.clear();
        self.ranked
            .extend(self.gains.iter().copied().zip(self.senders.iter().copied()));
        let devices = &env.scenario().devices;
        self.ranked.sort_by(|a, b| {
            b.0.total_cmp(&a.0)
                .then(devices[a.1].deadline.cmp(&devices[b.1].deadline))
                .then(a.1.cmp(&b.1))
        });
        let c = env.scenario().config.radio.channels as usize;
        Ok(self.ranked.iter().take(c).map(|&(_, i)| i).collect())
    }
}

/// GreedyDeadline's schedule rule (its step 3) on given rates. `ranked` holds
/// `(bits per slot, device)` for the devices that can send in the next slot,
/// best rate first (ties: earlier deadline, lower index), as
/// [`RateScheduler::ranked`] leaves them: earliest deadline first (ties: lower
/// index) among those that can still finish at their rate by their deadline,
/// then the channels left over by rate. `urgent` is scratch.
pub(crate) fn deadline_first<W: WorldView + ?Sized>(
    env: &W,
    ranked: &[(f64, usize)],
    urgent: &mut Vec<(u32, usize)>,
) -> Vec<usize> {
    let n = env.slot();
    let devices = &env.scenario().devices;
    urgent.clear();
    for &(rate, i) in ranked {
        let d = &devices[i];
        let remaining = (d.data_bits - env.fetched()[i]).max(0.0);
        let slots_left = d.deadline - n;
        if rate * f64::from(slots_left) >= remaining {
            urgent.push((d.deadline, i));
        }
    }
    urgent.sort_unstable();
    let c = env.scenario().config.radio.channels as usize;
    let mut schedule: Vec<usize> = urgent.iter().take(c).map(|&(_, i)| i).collect();
    for &(_, i) in ranked {
        if schedule.len() == c {
            break;
        }
        if !schedule.contains(&i) {
            schedule.push(i);
        }
    }
    schedule
}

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

/// Earliest deadline first, with travel. Each slot:
///
/// 1. **Feasible devices**: unfinished devices whose deadline has not passed and
///    that could still finish: flying straight to hover above the device takes
///    `t = ⌈distance / V⌉` slots, after which it needs `⌈remaining / r_i⌉` slots at
///    its best-case rate `r_i` above itself ([`RateScheduler::rate`]); it is
///    feasible if it can start by its window and `max(n + t, T_i) + slots <= F_i`.
/// 2. **Move** toward the feasible device with the earliest deadline (ties: the
///    nearer one), i.e. the most urgent one that can still be saved.
/// 3. **Schedule** the `C` devices that can send in the next slot, earliest
///    deadline first among those that can still finish at their current rate
///    from the new position; channels left over go to the others by rate.
///
/// Sending to a device never hurts another's completion here except through the
/// shared phase configuration, so filling every channel is the default.
#[derive(Debug, Clone)]
pub struct GreedyDeadline {
    scheduler: RateScheduler,
    /// Best-case rate of each device with the UAV above it, computed on the
    /// first slot of each episode (empty after reset).
    overhead_rate: Vec<f64>,
    /// Scratch: `(deadline, device)` of the senders that can still finish.
    urgent: Vec<(u32, usize)>,
}

impl Default for GreedyDeadline {
    fn default() -> Self {
        Self::new()
    }
}

impl GreedyDeadline {
    /// The heuristic for any world.
    pub fn new() -> Self {
        GreedyDeadline {
            scheduler: RateScheduler::new(),
            overhead_rate: Vec::new(),
            urgent: Vec::new(),
        }
    }

    /// Forgets the per-episode rates (a new episode starts).
    pub(crate) fn forget_rates(&mut self) {
        self.overhead_rate.clear();
    }

    /// Computes each device's best-case rate with the UAV above it, once per
    /// episode.
    pub(crate) fn refresh_rates<W: WorldView + ?Sized>(&mut self, env: &W) -> Result<(), EnvError> {
        if self.overhead_rate.len() == env.scenario().devices.len() {
            return Ok(());
        }
        let z = env.position().z;
        self.overhead_rate.clear();
        for (i, d) in env.scenario().devices.iter().enumerate() {
            let above = Point3::new(d.position.x, d.position.y, z);
            let r = self.scheduler.rate(env, above, i)?;
            self.overhead_rate.push(r);
        }
        Ok(())
    }

    /// Device `i`'s best-case bits per slot with the UAV above it (0 before
    /// [`refresh_rates`](Self::refresh_rates)).
    pub(crate) fn overhead_rate(&self, i: usize) -> f64 {
        self.overhead_rate.get(i).copied().unwrap_or(0.0)
    }

    /// Whether unfinished device `i` could still finish if the UAV flew straight
    /// above it now: travel `⌈distance / V⌉` slots, then `⌈remaining / r_i⌉`
    /// slots at its best-case rate there, all by its deadline (step 1 above).
    /// Needs [`refresh_rates`](Self::refresh_rates) for this episode first.
    pub(crate) fn can_still_finish<W: WorldView + ?Sized>(&self, env: &W, i: usize) -> bool {
        let n = env.slot();
        let d = &env.scenario().devices[i];
        if env.completed_at()[i].is_some() || d.deadline <= n {
            return false;
        }
        let rate = self.overhead_rate[i];
        if rate <= 0.0 {
            return false;
        }
        let remaining = (d.data_bits - env.fetched()[i]).max(0.0);
        let dist = horizontal_distance(env.position(), d.position);
        // In f64: a tiny rate makes `need` huge, which must not overflow.
        let travel = (dist / env.move_distance_m()).ceil();
        let need = (remaining / rate).ceil();
        let first = (f64::from(n) + travel).max(f64::from(d.window_start));
        first + need <= f64::from(d.deadline)
    }

    /// The feasible device with the earliest deadline (ties: the nearer one),
    /// steps 1-2 above.
    pub(crate) fn most_urgent<W: WorldView + ?Sized>(&self, env: &W) -> Option<usize> {
        self.most_urgent_but(env, &[])
    }

    /// [`most_urgent`](Self::most_urgent) among the devices not marked in
    /// `claimed` (shorter than the device count: the rest unmarked).
    fn most_urgent_but<W: WorldView + ?Sized>(&self, env: &W, claimed: &[bool]) -> Option<usize> {
        let devices = &env.scenario().devices;
        let mut goal: Option<(u32, f64, usize)> = None;
        for (i, d) in devices.iter().enumerate() {
            if claimed.get(i).copied().unwrap_or(false) || !self.can_still_finish(env, i) {
                continue;
            }
            let dist = horizontal_distance(env.position(), d.position);
            let better = match goal {
                None => true,
                Some((f, gd, _)) => d.deadline < f || (d.deadline == f && dist < gd),
            };
            if better {
                goal = Some((d.deadline, dist, i));
            }
        }
        goal.map(|(_, _, i)| i)
    }

    /// The schedule of step 3 for the UAV landing at `at`: earliest deadline
    /// first among the devices that can send in the next slot and still finish
    /// at their best-case rate from `at`, spare channels by rate. Lets other
    /// policies (lookaheads, planners) move differently but schedule the same way.
    pub fn schedule_at<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        at: Point3,
    ) -> Result<Vec<usize>, EnvError> {
        self.scheduler.schedule(env, at)?;
        Ok(deadline_first(
            env,
            self.scheduler.ranked(),
            &mut self.urgent,
        ))
    }

    /// The action that flies toward device `goal` (hovering above it once
    /// there, or when `goal` is `None`) with the schedule of step 3.
    pub(crate) fn act_toward<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        goal: Option<usize>,
    ) -> Result<UavAction, EnvError> {
        let movement = match goal {
            Some(i) => toward(env, env.scenario().devices[i].position),
            None => Move::Hover,
        };
        let schedule = self.schedule_at(env, landing(env, movement))?;
        Ok(UavAction::new(movement, schedule))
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
        self.forget_rates();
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
        self.refresh_rates(env)?;
        let goal = self.most_urgent(env);
        self.act_toward(env, goal)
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
        self.refresh_rates(env)?;
        let mut claimed = vec![false; env.scenario().devices.len()];
        per_uav(env, actions, |_, view| {
            let goal = self.most_urgent_but(view, &claimed);
            if let Some(g) = goal {
                claimed[g] = true;
            }
            self.act_toward(view, goal)
        })
    }
}
