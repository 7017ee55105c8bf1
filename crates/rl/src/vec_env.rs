//! [`VecEnv`]: many environments stepped together, with automatic reset.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::{Environment, RlError, check_len};

/// Return and length of an episode that ended during a [`VecEnv::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeSummary {
    /// Sum of the episode's rewards.
    pub episode_return: f64,
    /// Number of steps.
    pub length: u32,
    /// Whether it ended by termination (else by truncation).
    pub terminated: bool,
}

/// What one [`VecEnv::step`] produced for one environment.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvStep<I> {
    /// Reward.
    pub reward: f64,
    /// Terminated flag.
    pub terminated: bool,
    /// Truncated flag.
    pub truncated: bool,
    /// The episode that ended in this step (the environment was then reset).
    pub finished: Option<EpisodeSummary>,
    /// The step's info; `None` only before the first step.
    pub info: Option<I>,
    /// Each agent row's own reward ([`Environment::agent_rewards`]); empty
    /// when the rows share [`reward`](Self::reward).
    pub agent_rewards: Vec<f64>,
}

impl<I> Default for EnvStep<I> {
    fn default() -> Self {
        EnvStep {
            reward: 0.0,
            terminated: false,
            truncated: false,
            finished: None,
            info: None,
            agent_rewards: Vec::new(),
        }
    }
}

/// The seed of episode `episode` of environment `env` in a vector seeded `seed`:
/// SplitMix64 of the three, so streams never overlap by accident and do not
/// depend on the order environments finish in.
pub fn episode_seed(seed: u64, env: usize, episode: u64) -> u64 {
    let mut z = seed
        ^ (env as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ episode.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The state of a [`VecEnv`]: its seed and, for each environment, the running
/// episode ([`VecEnv::snapshot`]), to be put back with [`VecEnv::restore`]
/// into a vector of environments built the same way.
#[derive(Debug, Clone, PartialEq)]
pub struct VecEnvState {
    /// The seed of the episode streams ([`VecEnv::seed`]).
    pub seed: u64,
    /// The environments, in order.
    pub envs: Vec<EpisodeInFlight>,
}

/// One environment's running episode in a [`VecEnvState`].
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeInFlight {
    /// Which episode of the environment's stream it is (0 for the first).
    pub episode: u64,
    /// Its return so far.
    pub episode_return: f64,
    /// Its steps so far.
    pub length: u32,
    /// The environment's state ([`Environment::snapshot_state`]).
    pub state: Vec<u8>,
}

/// Per-environment bookkeeping of the running episode.
struct Slot<E> {
    env: E,
    episode: u64,
    episode_return: f64,
    length: u32,
    /// The last observation of the episode that ended in the latest step.
    final_obs: Vec<f32>,
    /// Whether an episode ended in the latest step.
    ended: bool,
}

impl<E: Environment> Slot<E> {
    fn new(env: E, obs_len: usize) -> Self {
        Slot {
            env,
            episode: 0,
            episode_return: 0.0,
            length: 0,
            final_obs: vec![0.0; obs_len],
            ended: false,
        }
    }

    /// Starts episode `episode` of environment `i` in a vector seeded `seed`:
    /// zeroed counters, the environment reset into `obs`.
    fn start_episode(
        &mut self,
        seed: u64,
        i: usize,
        episode: u64,
        obs: &mut [f32],
    ) -> Result<(), E::Error> {
        self.episode = episode;
        self.episode_return = 0.0;
        self.length = 0;
        self.env.reset(episode_seed(seed, i, episode), obs)
    }

    /// Steps environment `i` with `actions` (one per row) into `obs` and
    /// `result`, starting its next episode if this one ended.
    fn step(
        &mut self,
        seed: u64,
        i: usize,
        actions: &[E::Action],
        obs: &mut [f32],
        result: &mut EnvStep<E::Info>,
    ) -> Result<(), E::Error> {
        let t = match actions {
            [action] => self.env.step(action, obs)?,
            _ => self.env.step_joint(actions, obs)?,
        };
        self.episode_return += t.reward;
        self.length += 1;
        // Read before an ended episode's reset below.
        result.agent_rewards.resize(actions.len(), 0.0);
        if !self.env.agent_rewards(&mut result.agent_rewards)? {
            result.agent_rewards.clear();
        }
        result.finished = None;
        self.ended = t.done();
        if t.done() {
            result.finished = Some(EpisodeSummary {
                episode_return: self.episode_return,
                length: self.length,
                terminated: t.terminated,
            });
            self.final_obs.copy_from_slice(obs);
            self.start_episode(seed, i, self.episode + 1, obs)?;
        }
        result.reward = t.reward;
        result.terminated = t.terminated;
        result.truncated = t.truncated;
        result.info = Some(t.info);
        Ok(())
    }
}

/// What a share of the environments is asked to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Job {
    Reset,
    Step,
    /// The action masks, `width` entries each.
    Masks {
        width: usize,
    },
}

/// A contiguous share of the environments, `first..first + slots.len()`, with
/// the buffers a job reads and writes (`rows` of each per environment).
struct Share<E: Environment> {
    first: usize,
    rows: usize,
    slots: Vec<Slot<E>>,
    job: Job,
    /// The vector's seed, handed over with every job.
    seed: u64,
    actions: Vec<E::Action>,
    obs: Vec<f32>,
    out: Vec<EnvStep<E::Info>>,
    masks: Vec<bool>,
    result: Result<(), E::Error>,
}

impl<E: Environment> Share<E> {
    /// Runs the posted job on every environment of the share, into the share's
    /// own buffers (a worker's); `obs_len` is one environment's rows.
    fn run(&mut self, obs_len: usize) {
        let actions = std::mem::take(&mut self.actions);
        let (mut obs, mut out) = (std::mem::take(&mut self.obs), std::mem::take(&mut self.out));
        self.result = self.run_into(obs_len, &actions, &mut obs, &mut out);
        (self.actions, self.obs, self.out) = (actions, obs, out);
    }

    /// Runs the posted job on every environment of the share with `actions`,
    /// writing observations into `obs` and step results into `out`.
    fn run_into(
        &mut self,
        obs_len: usize,
        actions: &[E::Action],
        obs: &mut [f32],
        out: &mut [EnvStep<E::Info>],
    ) -> Result<(), E::Error> {
        let (first, seed, rows) = (self.first, self.seed, self.rows);
        let obs = obs.chunks_mut(obs_len);
        match self.job {
            Job::Reset => {
                self.slots
                    .iter_mut()
                    .zip(obs)
                    .enumerate()
                    .try_for_each(|(j, (slot, obs))| {
                        slot.ended = false;
                        slot.start_episode(seed, first + j, 0, obs)
                    })
            }
            Job::Step => self
                .slots
                .iter_mut()
                .zip(obs)
                .zip(actions.chunks(rows))
                .zip(out)
                .enumerate()
                .try_for_each(|(j, (((slot, obs), action), result))| {
                    slot.step(seed, first + j, action, obs, result)
                }),
            Job::Masks { width } => {
                // `width` covers every row of an environment.
                self.masks.resize(self.slots.len() * width, false);
                self.slots
                    .iter()
                    .zip(self.masks.chunks_mut(width))
                    .try_for_each(|(slot, mask)| slot.env.action_mask(mask))
            }
        }
    }
}

/// A share stepped by a thread of its own, which waits for jobs spinning
/// briefly, then asleep.
struct Worker<E: Environment> {
    sync: Arc<Hand<E>>,
    thread: Option<JoinHandle<()>>,
}

/// The hand-over between the caller's thread and a worker.
struct Hand<E: Environment> {
    share: Mutex<Share<E>>,
    /// Jobs posted so far.
    posted: AtomicU64,
    /// Jobs finished so far.
    finished: AtomicU64,
    /// Set by the worker before it sleeps.
    asleep: AtomicBool,
    stop: AtomicBool,
    /// Set when the worker's thread ends, normally or by a panic.
    gone: AtomicBool,
    wake: Condvar,
}

/// Marks the worker gone when its thread ends, unwinding included.
struct Gone<'a>(&'a AtomicBool);

impl Drop for Gone<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::SeqCst);
    }
}

/// Spin iterations a worker waits for the next job before it sleeps: long
/// enough to bridge the caller's work between two steps (a policy's forward
/// pass), short enough not to hold a core through a training update. Waking
/// a sleeping thread costs tens of microseconds on a virtual machine, more
/// than a step of several environments.
const SPINS: u32 = 200_000;

impl<E: Environment + Send + 'static> Worker<E> {
    fn start(share: Share<E>, obs_len: usize) -> Result<Self, E::Error> {
        let sync = Arc::new(Hand {
            share: Mutex::new(share),
            posted: AtomicU64::new(0),
            finished: AtomicU64::new(0),
            asleep: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            gone: AtomicBool::new(false),
            wake: Condvar::new(),
        });
        let hand = Arc::clone(&sync);
        let thread = std::thread::Builder::new()
            .name("ris-uav-vec-env".into())
            .spawn(move || hand.serve(obs_len))
            .map_err(|e| RlError::InvalidConfig {
                field: "threads",
                value: format!("a worker thread ({e})"),
                expected: "a thread count the system can start",
            })?;
        Ok(Worker {
            sync,
            thread: Some(thread),
        })
    }
}

impl<E: Environment> Hand<E> {
    fn lock(&self) -> MutexGuard<'_, Share<E>> {
        // A worker that panicked leaves the share as it was; the error it
        // recorded (or the next job's) tells the caller.
        self.share
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The worker's loop: run each posted job, until stopped.
    fn serve(&self, obs_len: usize) {
        let _gone = Gone(&self.gone);
        let mut done = 0;
        loop {
            let mut spins = 0;
            while self.posted.load(Ordering::SeqCst) == done {
                if self.stop.load(Ordering::SeqCst) {
                    return;
                }
                if spins < SPINS {
                    spins += 1;
                    std::hint::spin_loop();
                } else {
                    let share = self.lock();
                    self.asleep.store(true, Ordering::SeqCst);
                    if self.posted.load(Ordering::SeqCst) == done
                        && !self.stop.load(Ordering::SeqCst)
                    {
                        let _ = self.wake.wait_timeout(share, Duration::from_millis(50));
                    }
                    self.asleep.store(false, Ordering::SeqCst);
                }
            }
            done = self.posted.load(Ordering::SeqCst);
            self.lock().run(obs_len);
            self.finished.store(done, Ordering::SeqCst);
        }
    }

    /// Posts the job now in the share.
    fn post(&self) {
        self.posted.fetch_add(1, Ordering::SeqCst);
        if self.asleep.load(Ordering::SeqCst) {
            // Taking the lock waits until the worker is inside `wait`.
            let _share = self.lock();
            self.wake.notify_one();
        }
    }

    /// Waits until the worker has finished every posted job; an error if its
    /// thread is gone (it panicked).
    fn wait(&self) -> Result<(), E::Error> {
        let posted = self.posted.load(Ordering::SeqCst);
        let mut spins = 0u32;
        while self.finished.load(Ordering::SeqCst) != posted {
            if self.gone.load(Ordering::SeqCst) {
                return Err(RlError::WorkerPanicked {
                    first: self.lock().first,
                }
                .into());
            }
            spins = spins.saturating_add(1);
            if spins < SPINS {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        Ok(())
    }
}

impl<E: Environment> Drop for Worker<E> {
    fn drop(&mut self) {
        self.sync.stop.store(true, Ordering::SeqCst);
        {
            let _share = self.sync.lock();
            self.sync.wake.notify_one();
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// `n` environments stepped in lockstep, as Gymnasium's vector environments with
/// same-step autoreset: when an episode ends, its summary is reported and the
/// environment is reset at once (with the next seed of its own stream, see
/// [`episode_seed`]), so the observation written for it is the new episode's
/// first; the ended episode's last observation is kept, Gymnasium's
/// `final_observation`, for [`VecEnv::final_observation`] (a learner
/// bootstraps the value of a truncated episode from it). Observations are one
/// row-major `[n, observation_len]` buffer; for environments with several
/// [`agent_rows`](Environment::agent_rows) `r`, `[n, r, observation_len]`,
/// with `r` masks and `r` actions per environment (one reward each).
///
/// With `threads > 1` the environments are split into `threads` contiguous
/// shares: the caller's thread steps the first, and each other share lives on
/// a worker thread of its own for the vector's lifetime (it waits for the next
/// step spinning for a moment, then asleep). Each environment's stream depends
/// only on its index and the seed, so results are identical for any thread
/// count.
pub struct VecEnv<E: Environment> {
    /// The first share, stepped on the caller's thread.
    own: Share<E>,
    /// The other shares, on their own threads.
    workers: Vec<Worker<E>>,
    len: usize,
    obs_len: usize,
    /// Rows per environment ([`Environment::agent_rows`]).
    rows: usize,
    seed: u64,
}

impl<E: Environment + Send + 'static> VecEnv<E> {
    /// Wraps `envs` (at least one, all with the same observation length,
    /// action space, rows and policy inputs), seeded `seed`, stepping on `threads` threads
    /// (>= 1; at most one per environment is used).
    pub fn new(envs: Vec<E>, seed: u64, threads: usize) -> Result<Self, E::Error> {
        let first = envs.first().ok_or(RlError::InvalidConfig {
            field: "envs",
            value: "0 environments".into(),
            expected: "at least one environment",
        })?;
        let (obs_len, space, rows) = (
            first.observation_len(),
            first.action_space(),
            first.agent_rows(),
        );
        let policy_inputs = first.policy_inputs();
        if envs.iter().any(|e| {
            e.observation_len() != obs_len
                || e.action_space() != space
                || e.agent_rows() != rows
                || e.policy_inputs() != policy_inputs
        }) {
            return Err(RlError::InvalidConfig {
                field: "envs",
                value: "environments of different shapes".into(),
                expected: "one observation length, action space, number of rows and policy inputs",
            }
            .into());
        }
        if rows == 0 {
            return Err(RlError::InvalidConfig {
                field: "envs",
                value: "0 agent rows".into(),
                expected: "at least one row per environment",
            }
            .into());
        }
        if obs_len == 0 {
            return Err(RlError::InvalidConfig {
                field: "envs",
                value: "observation length 0".into(),
                expected: "observations of at least one entry",
            }
            .into());
        }
        if threads == 0 {
            return Err(RlError::InvalidConfig {
                field: "threads",
                value: "0".into(),
                expected: "at least 1",
            }
            .into());
        }
        let len = envs.len();
        let block = obs_len * rows;
        let per_share = len.div_ceil(threads.min(len));
        let mut shares = Vec::new();
        let mut envs = envs.into_iter();
        let mut first = 0;
        while first < len {
            let slots: Vec<Slot<E>> = envs
                .by_ref()
                .take(per_share)
                .map(|env| Slot::new(env, block))
                .collect();
            let n = slots.len();
            shares.push(Share {
                first,
                rows,
                slots,
                job: Job::Reset,
                seed,
                actions: Vec::with_capacity(n * rows),
                obs: vec![0.0; n * block],
                out: vec![EnvStep::default(); n],
                masks: Vec::new(),
                result: Ok(()),
            });
            first += n;
        }
        let mut shares = shares.into_iter();
        let own = shares.next().ok_or(RlError::InvalidConfig {
            field: "envs",
            value: "0 environments".into(),
            expected: "at least one environment",
        })?;
        let workers = shares
            .map(|share| Worker::start(share, block))
            .collect::<Result<_, _>>()?;
        Ok(VecEnv {
            own,
            workers,
            len,
            obs_len,
            rows,
            seed,
        })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a `VecEnv` holds at least one environment.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Observation length of each environment's row.
    pub fn observation_len(&self) -> usize {
        self.obs_len
    }

    /// Rows per environment ([`Environment::agent_rows`], the same for all).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The shared action space.
    pub fn action_space(&self) -> crate::ActionSpace {
        self.own.slots[0].env.action_space()
    }

    /// `f` of environment `i` (e.g. to read its state after a step); `None` if
    /// `i` is out of range.
    pub fn with_env<R>(&self, i: usize, f: impl FnOnce(&E) -> R) -> Option<R> {
        self.with_slot(i, |slot| f(&slot.env))
    }

    /// `f` of environment `i`'s slot, mutable, wherever its share lives.
    fn with_slot_mut<R>(&mut self, i: usize, f: impl FnOnce(&mut Slot<E>) -> R) -> Option<R> {
        if i < self.own.slots.len() {
            return Some(f(&mut self.own.slots[i]));
        }
        for worker in &self.workers {
            let mut share = worker.sync.lock();
            let first = share.first;
            if let Some(slot) = i.checked_sub(first).and_then(|j| share.slots.get_mut(j)) {
                return Some(f(slot));
            }
        }
        None
    }

    /// The running episode of every environment and the seed, or `Ok(None)`
    /// if some environment cannot snapshot
    /// ([`Environment::snapshot_state`]). Taken between steps, it is all a
    /// vector of environments built the same way needs to go on exactly
    /// ([`restore`](Self::restore)), together with the observations of the
    /// latest step, which the caller holds.
    pub fn snapshot(&self) -> Result<Option<VecEnvState>, E::Error> {
        let mut envs = Vec::with_capacity(self.len);
        for i in 0..self.len {
            let episode = self
                .with_slot(i, |slot| {
                    Ok::<_, E::Error>(slot.env.snapshot_state()?.map(|state| EpisodeInFlight {
                        episode: slot.episode,
                        episode_return: slot.episode_return,
                        length: slot.length,
                        state,
                    }))
                })
                .unwrap_or(Ok(None))?;
            match episode {
                Some(e) => envs.push(e),
                None => return Ok(None),
            }
        }
        Ok(Some(VecEnvState {
            seed: self.seed,
            envs,
        }))
    }

    /// Puts back a [`snapshot`](Self::snapshot): the seed, and every
    /// environment's episode ([`Environment::restore_state`]) and counters,
    /// so the next [`step`](Self::step) continues as the snapshotted vector's
    /// would have. A state of another number of environments is an error
    /// that changes nothing; an environment refusing its state is an error
    /// naming it (the environments before it are restored already).
    ///
    /// ```
    /// use ris_uav_rl::{CartPole, EnvStep, VecEnv};
    ///
    /// let envs = || (0..3).map(|_| CartPole::new()).collect::<Vec<_>>();
    /// let mut a = VecEnv::new(envs(), 7, 1)?;
    /// let (mut obs, mut out) = (vec![0.0; 12], vec![EnvStep::default(); 3]);
    /// a.reset(&mut obs)?;
    /// a.step(&[1, 0, 1], &mut obs, &mut out)?;
    /// let state = a.snapshot()?.expect("CartPole snapshots");
    /// let mut b = VecEnv::new(envs(), 0, 2)?;
    /// b.restore(&state)?;
    /// let (mut obs_b, mut out_b) = (obs.clone(), out.clone());
    /// a.step(&[0, 0, 1], &mut obs, &mut out)?;
    /// b.step(&[0, 0, 1], &mut obs_b, &mut out_b)?;
    /// assert_eq!((obs, out), (obs_b, out_b));
    /// # Ok::<(), ris_uav_rl::RlError>(())
    /// ```
    pub fn restore(&mut self, state: &VecEnvState) -> Result<(), E::Error> {
        if state.envs.len() != self.len {
            return Err(RlError::BadSnapshot {
                reason: format!(
                    "a state of {} environments, restored into a vector of {}",
                    state.envs.len(),
                    self.len
                ),
            }
            .into());
        }
        for (i, episode) in state.envs.iter().enumerate() {
            self.with_slot_mut(i, |slot| {
                slot.env.restore_state(&episode.state)?;
                slot.episode = episode.episode;
                slot.episode_return = episode.episode_return;
                slot.length = episode.length;
                slot.ended = false;
                Ok::<_, E::Error>(())
            })
            .unwrap_or(Ok(()))
            .map_err(|e| RlError::BadSnapshot {
                reason: format!("environment {i}: {e}"),
            })?;
        }
        self.seed = state.seed;
        Ok(())
    }

    /// `f` of environment `i`'s slot, wherever its share lives.
    fn with_slot<R>(&self, i: usize, f: impl FnOnce(&Slot<E>) -> R) -> Option<R> {
        if i < self.own.slots.len() {
            return Some(f(&self.own.slots[i]));
        }
        for worker in &self.workers {
            let share = worker.sync.lock();
            if let Some(slot) = i.checked_sub(share.first).and_then(|j| share.slots.get(j)) {
                return Some(f(slot));
            }
        }
        None
    }

    /// The last observation of environment `i`'s episode that ended in the
    /// latest [`step`](Self::step) (terminated or truncated), into `out`
    /// (`rows × observation_len` entries): the observation the step wrote for it is
    /// already the next episode's first. An error if `i` is out of range, if
    /// `out` has the wrong length, or if no episode of environment `i` ended in
    /// the latest step.
    pub fn final_observation(&self, i: usize, out: &mut [f32]) -> Result<(), E::Error> {
        check_len("final observation", out.len(), self.rows * self.obs_len)?;
        let ended = self
            .with_slot(i, |slot| {
                if slot.ended {
                    out.copy_from_slice(&slot.final_obs);
                }
                slot.ended
            })
            .ok_or(RlError::InvalidConfig {
                field: "env",
                value: i.to_string(),
                expected: "the index of one of the environments",
            })?;
        if !ended {
            return Err(RlError::InvalidConfig {
                field: "env",
                value: i.to_string(),
                expected: "an environment whose episode ended in the latest step",
            }
            .into());
        }
        Ok(())
    }

    /// Resets every environment to the first episode of its stream and writes the
    /// observations into `observations` (`[n, rows, observation_len]`).
    pub fn reset(&mut self, observations: &mut [f32]) -> Result<(), E::Error> {
        check_len(
            "observations",
            observations.len(),
            self.len() * self.rows * self.obs_len,
        )?;
        self.run(Job::Reset, &[], observations, &mut [])
    }

    /// The seed the environments' episode streams come from (see
    /// [`episode_seed`]).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Starts over with another seed: every environment is reset to the first
    /// episode of its stream under `seed`, exactly as in a vector built with
    /// `seed` (same observations and the same episodes from then on), without
    /// rebuilding the environments or the worker threads. Observations are
    /// written into `observations` (`[n, rows, observation_len]`).
    ///
    /// ```
    /// use ris_uav_rl::{CartPole, Environment, VecEnv};
    ///
    /// let envs = || (0..4).map(|_| CartPole::new()).collect::<Vec<_>>();
    /// let (mut fresh, mut reused) = (VecEnv::new(envs(), 7, 2)?, VecEnv::new(envs(), 0, 2)?);
    /// let (mut a, mut b) = (vec![0.0; 16], vec![0.0; 16]);
    /// fresh.reset(&mut a)?;
    /// reused.reseed(7, &mut b)?;
    /// assert_eq!((a, reused.seed()), (b, 7));
    /// # Ok::<(), ris_uav_rl::RlError>(())
    /// ```
    pub fn reseed(&mut self, seed: u64, observations: &mut [f32]) -> Result<(), E::Error> {
        check_len(
            "observations",
            observations.len(),
            self.len() * self.rows * self.obs_len,
        )?;
        self.seed = seed;
        self.reset(observations)
    }

    /// Writes every environment's action mask into `masks`, row-major
    /// `[n, rows, mask_len]`, where `mask_len` is `n` choices for
    /// [`ActionSpace::Discrete`](crate::ActionSpace::Discrete) and `items` for
    /// [`ActionSpace::ChoiceAndSubset`](crate::ActionSpace::ChoiceAndSubset).
    pub fn action_masks(&self, masks: &mut [bool]) -> Result<(), E::Error> {
        let width = self.rows
            * match self.action_space() {
                crate::ActionSpace::Discrete { n } => n,
                crate::ActionSpace::ChoiceAndSubset { items, .. } => items,
            };
        check_len("masks", masks.len(), self.len() * width)?;
        if width == 0 {
            return Ok(());
        }
        for worker in &self.workers {
            worker.sync.lock().job = Job::Masks { width };
            worker.sync.post();
        }
        let mut result = self
            .own
            .slots
            .iter()
            .zip(masks.chunks_mut(width))
            .try_for_each(|(slot, mask)| slot.env.action_mask(mask));
        for worker in &self.workers {
            if let Err(e) = worker.sync.wait() {
                result = result.and(Err(e));
                continue;
            }
            let mut share = worker.sync.lock();
            let at = share.first * width;
            masks[at..at + share.masks.len()].copy_from_slice(&share.masks);
            let r = std::mem::replace(&mut share.result, Ok(()));
            if result.is_ok() {
                result = r;
            }
        }
        result
    }

    /// Steps environment `i` with `actions[i]` (with several rows, its `rows`
    /// actions `actions[i * rows..(i + 1) * rows]`) and writes its result to
    /// `out[i]`, resetting those whose episode ended; see the type docs.
    pub fn step(
        &mut self,
        actions: &[E::Action],
        observations: &mut [f32],
        out: &mut [EnvStep<E::Info>],
    ) -> Result<(), E::Error> {
        let n = self.len();
        check_len("actions", actions.len(), n * self.rows)?;
        check_len(
            "observations",
            observations.len(),
            n * self.rows * self.obs_len,
        )?;
        check_len("out", out.len(), n)?;
        self.run(Job::Step, actions, observations, out)
    }

    /// Runs `job` on every share: the workers' posted first, the caller's own
    /// share meanwhile, then the workers' results copied out.
    fn run(
        &mut self,
        job: Job,
        actions: &[E::Action],
        observations: &mut [f32],
        out: &mut [EnvStep<E::Info>],
    ) -> Result<(), E::Error> {
        let (seed, obs_len, rows) = (self.seed, self.obs_len * self.rows, self.rows);
        for worker in &self.workers {
            {
                let mut share = worker.sync.lock();
                share.job = job;
                share.seed = seed;
                if job == Job::Step {
                    let range = share.first * rows..(share.first + share.slots.len()) * rows;
                    share.actions.clear();
                    share.actions.extend_from_slice(&actions[range]);
                }
            }
            worker.sync.post();
        }
        let own = self.own.slots.len();
        self.own.job = job;
        self.own.seed = seed;
        let own_out = if job == Job::Step {
            &mut out[..own]
        } else {
            &mut []
        };
        let own_actions = if job == Job::Step {
            &actions[..own * rows]
        } else {
            &[]
        };
        let mut result = self.own.run_into(
            obs_len,
            own_actions,
            &mut observations[..own * obs_len],
            own_out,
        );
        for worker in &self.workers {
            if let Err(e) = worker.sync.wait() {
                result = result.and(Err(e));
                continue;
            }
            let mut share = worker.sync.lock();
            let (first, count) = (share.first, share.slots.len());
            observations[first * obs_len..(first + count) * obs_len].copy_from_slice(&share.obs);
            if job == Job::Step {
                out[first..first + count].clone_from_slice(&share.out);
            }
            let r = std::mem::replace(&mut share.result, Ok(()));
            if result.is_ok() {
                result = r;
            }
        }
        result
    }
}
