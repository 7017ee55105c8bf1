//! The world's scheduling rules, shared by the trajectory view, the
//! baselines and the planner: [`RateScheduler`] (devices ranked by their
//! best-case rate from a position) and [`DeadlineRule`] (earliest deadline
//! first among the devices that can still finish, flying toward the most
//! urgent one: the rule of the GreedyDeadline baseline, ours).

use ris_uav_channel::{Point3, horizontal_distance};

use crate::world::{landing, toward};
use crate::{EnvError, Move, RateCase, RateScratch, UavAction, WorldView};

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

/// The earliest-deadline schedule ([`DeadlineRule`]'s step 3) on given rates. `ranked` holds
/// `(bits per slot, device)` for the devices that can send in the next slot,
/// best rate first (ties: earlier deadline, lower index), as
/// [`RateScheduler::ranked`] leaves them: earliest deadline first (ties: lower
/// index) among those that can still finish at their rate by their deadline,
/// then the channels left over by rate. `urgent` is scratch.
pub fn deadline_first<W: WorldView + ?Sized>(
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

/// Earliest deadline first, with travel: the decision rule of the
/// GreedyDeadline baseline (ours; the policy is `ris_uav_plan::GreedyDeadline`),
/// here so that the trajectory view schedules by it and the planner starts
/// from it. Each slot:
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
pub struct DeadlineRule {
    scheduler: RateScheduler,
    /// Best-case rate of each device with the UAV above it, computed on the
    /// first slot of each episode (empty after reset).
    overhead_rate: Vec<f64>,
    /// Scratch: `(deadline, device)` of the senders that can still finish.
    urgent: Vec<(u32, usize)>,
}

impl Default for DeadlineRule {
    fn default() -> Self {
        Self::new()
    }
}

impl DeadlineRule {
    /// The rule for any world.
    pub fn new() -> Self {
        DeadlineRule {
            scheduler: RateScheduler::new(),
            overhead_rate: Vec::new(),
            urgent: Vec::new(),
        }
    }

    /// Forgets the per-episode rates (call it when a new episode starts).
    pub fn forget_rates(&mut self) {
        self.overhead_rate.clear();
    }

    /// Computes each device's best-case rate with the UAV above it, once per
    /// episode.
    pub fn refresh_rates<W: WorldView + ?Sized>(&mut self, env: &W) -> Result<(), EnvError> {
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
    pub fn overhead_rate(&self, i: usize) -> f64 {
        self.overhead_rate.get(i).copied().unwrap_or(0.0)
    }

    /// Whether unfinished device `i` could still finish if the UAV flew straight
    /// above it now: travel `⌈distance / V⌉` slots, then `⌈remaining / r_i⌉`
    /// slots at its best-case rate there, all by its deadline (step 1 above).
    /// Needs [`refresh_rates`](Self::refresh_rates) for this episode first
    /// (before it, and for an index past the devices, `false`).
    pub fn can_still_finish<W: WorldView + ?Sized>(&self, env: &W, i: usize) -> bool {
        let n = env.slot();
        // A device the world does not have cannot finish.
        let Some(d) = env.scenario().devices.get(i) else {
            return false;
        };
        if env.completed_at()[i].is_some() || d.deadline <= n {
            return false;
        }
        let rate = self.overhead_rate(i);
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
    pub fn most_urgent<W: WorldView + ?Sized>(&self, env: &W) -> Option<usize> {
        self.most_urgent_but(env, &[])
    }

    /// [`most_urgent`](Self::most_urgent) among the devices not marked in
    /// `claimed` (shorter than the device count: the rest unmarked).
    pub fn most_urgent_but<W: WorldView + ?Sized>(
        &self,
        env: &W,
        claimed: &[bool],
    ) -> Option<usize> {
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
    /// policies (lookaheads, planners, the trajectory view) move differently
    /// but schedule the same way.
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
    /// there, or when `goal` is `None`) with the schedule of step 3; a goal
    /// past the devices is [`EnvError::UnknownDevice`].
    pub fn act_toward<W: WorldView + ?Sized>(
        &mut self,
        env: &W,
        goal: Option<usize>,
    ) -> Result<UavAction, EnvError> {
        let devices = &env.scenario().devices;
        let movement = match goal {
            Some(i) => {
                let device = devices.get(i).ok_or(EnvError::UnknownDevice {
                    index: i,
                    devices: devices.len(),
                })?;
                toward(env, device.position)
            }
            None => Move::Hover,
        };
        let schedule = self.schedule_at(env, landing(env, movement))?;
        Ok(UavAction::new(movement, schedule))
    }
}
