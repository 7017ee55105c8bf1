//! [`VecEnv`]: many environments stepped together, with automatic reset.

use rayon::prelude::*;

use crate::environment::check_len;
use crate::{EnvError, Environment};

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
}

impl<I> Default for EnvStep<I> {
    fn default() -> Self {
        EnvStep {
            reward: 0.0,
            terminated: false,
            truncated: false,
            finished: None,
            info: None,
        }
    }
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
    /// Starts episode `episode` of environment `i` in a vector seeded `seed`:
    /// zeroed counters, the environment reset into `obs`.
    fn start_episode(
        &mut self,
        seed: u64,
        i: usize,
        episode: u64,
        obs: &mut [f32],
    ) -> Result<(), EnvError> {
        self.episode = episode;
        self.episode_return = 0.0;
        self.length = 0;
        self.env.reset(episode_seed(seed, i, episode), obs)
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

/// `n` environments stepped in lockstep, as Gymnasium's vector environments with
/// same-step autoreset: when an episode ends, its summary is reported and the
/// environment is reset at once (with the next seed of its own stream, see
/// [`episode_seed`]), so the observation written for it is the new episode's
/// first; the ended episode's last observation is kept, Gymnasium's
/// `final_observation`, for [`VecEnv::final_observation`] (a learner
/// bootstraps the value of a truncated episode from it). Observations are one
/// row-major `[n, observation_len]` buffer.
///
/// With `threads > 1` environments step on a private rayon pool; each
/// environment's stream depends only on its index and the seed, so results are
/// identical for any thread count.
pub struct VecEnv<E: Environment> {
    slots: Vec<Slot<E>>,
    obs_len: usize,
    seed: u64,
    pool: Option<rayon::ThreadPool>,
}

impl<E: Environment + Send> VecEnv<E> {
    /// Wraps `envs` (at least one, all with the same observation length and
    /// action space), seeded `seed`, stepping on `threads` threads (>= 1).
    pub fn new(envs: Vec<E>, seed: u64, threads: usize) -> Result<Self, EnvError> {
        let first = envs.first().ok_or(EnvError::InvalidConfig {
            field: "envs",
            value: "0 environments".into(),
            expected: "at least one environment",
        })?;
        let (obs_len, space) = (first.observation_len(), first.action_space());
        if envs
            .iter()
            .any(|e| e.observation_len() != obs_len || e.action_space() != space)
        {
            return Err(EnvError::InvalidConfig {
                field: "envs",
                value: "environments of different shapes".into(),
                expected: "one observation length and action space",
            });
        }
        if obs_len == 0 {
            return Err(EnvError::InvalidConfig {
                field: "envs",
                value: "observation length 0".into(),
                expected: "observations of at least one entry",
            });
        }
        if threads == 0 {
            return Err(EnvError::InvalidConfig {
                field: "threads",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| EnvError::InvalidConfig {
                        field: "threads",
                        value: format!("{threads} ({e})"),
                        expected: "a thread count the system can start",
                    })?,
            )
        } else {
            None
        };
        let slots = envs
            .into_iter()
            .map(|env| Slot {
                env,
                episode: 0,
                episode_return: 0.0,
                length: 0,
                final_obs: vec![0.0; obs_len],
                ended: false,
            })
            .collect();
        Ok(VecEnv {
            slots,
            obs_len,
            seed,
            pool,
        })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Always `false`: a `VecEnv` holds at least one environment.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Observation length of each environment.
    pub fn observation_len(&self) -> usize {
        self.obs_len
    }

    /// The shared action space.
    pub fn action_space(&self) -> crate::ActionSpace {
        self.slots[0].env.action_space()
    }

    /// Environment `i`, e.g. to read its state after a step.
    pub fn env(&self, i: usize) -> Option<&E> {
        self.slots.get(i).map(|s| &s.env)
    }

    /// The last observation of environment `i`'s episode that ended in the
    /// latest [`step`](Self::step) (terminated or truncated), into `out`
    /// (`observation_len` entries): the observation the step wrote for it is
    /// already the next episode's first. An error if `i` is out of range, if
    /// `out` has the wrong length, or if no episode of environment `i` ended in
    /// the latest step.
    pub fn final_observation(&self, i: usize, out: &mut [f32]) -> Result<(), EnvError> {
        check_len("final observation", out.len(), self.obs_len)?;
        let slot = self.slots.get(i).ok_or(EnvError::InvalidConfig {
            field: "env",
            value: i.to_string(),
            expected: "the index of one of the environments",
        })?;
        if !slot.ended {
            return Err(EnvError::InvalidConfig {
                field: "env",
                value: i.to_string(),
                expected: "an environment whose episode ended in the latest step",
            });
        }
        out.copy_from_slice(&slot.final_obs);
        Ok(())
    }

    /// Resets every environment to the first episode of its stream and writes the
    /// observations into `observations` (`[n, observation_len]`).
    pub fn reset(&mut self, observations: &mut [f32]) -> Result<(), EnvError> {
        check_len(
            "observations",
            observations.len(),
            self.len() * self.obs_len,
        )?;
        let (seed, obs_len) = (self.seed, self.obs_len);
        let work = |(i, (slot, obs)): (usize, (&mut Slot<E>, &mut [f32]))| {
            slot.ended = false;
            slot.start_episode(seed, i, 0, obs)
        };
        let slots = &mut self.slots;
        match &self.pool {
            Some(pool) => pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(observations.par_chunks_mut(obs_len))
                    .enumerate()
                    .try_for_each(work)
            }),
            None => slots
                .iter_mut()
                .zip(observations.chunks_mut(obs_len))
                .enumerate()
                .try_for_each(work),
        }
    }

    /// Writes every environment's action mask into `masks`, row-major
    /// `[n, mask_len]`, where `mask_len` is `n` choices for
    /// [`ActionSpace::Discrete`](crate::ActionSpace::Discrete) and `items` for
    /// [`ActionSpace::ChoiceAndSubset`](crate::ActionSpace::ChoiceAndSubset).
    pub fn action_masks(&self, masks: &mut [bool]) -> Result<(), EnvError> {
        let width = match self.action_space() {
            crate::ActionSpace::Discrete { n } => n,
            crate::ActionSpace::ChoiceAndSubset { items, .. } => items,
        };
        check_len("masks", masks.len(), self.len() * width)?;
        if width == 0 {
            return Ok(());
        }
        for (slot, mask) in self.slots.iter().zip(masks.chunks_mut(width)) {
            slot.env.action_mask(mask)?;
        }
        Ok(())
    }

    /// Steps environment `i` with `actions[i]` and writes its result to
    /// `out[i]`, resetting those whose episode ended; see the type docs.
    pub fn step(
        &mut self,
        actions: &[E::Action],
        observations: &mut [f32],
        out: &mut [EnvStep<E::Info>],
    ) -> Result<(), EnvError> {
        let n = self.len();
        check_len("actions", actions.len(), n)?;
        check_len("observations", observations.len(), n * self.obs_len)?;
        check_len("out", out.len(), n)?;
        let (seed, obs_len) = (self.seed, self.obs_len);
        type Work<'a, E, A, I> = (
            usize,
            (
                ((&'a mut Slot<E>, &'a mut [f32]), &'a A),
                &'a mut EnvStep<I>,
            ),
        );
        let work = |(i, (((slot, obs), action), result)): Work<'_, E, E::Action, E::Info>| {
            let t = slot.env.step(action, obs)?;
            slot.episode_return += t.reward;
            slot.length += 1;
            result.finished = None;
            slot.ended = t.done();
            if t.done() {
                result.finished = Some(EpisodeSummary {
                    episode_return: slot.episode_return,
                    length: slot.length,
                    terminated: t.terminated,
                });
                slot.final_obs.copy_from_slice(obs);
                slot.start_episode(seed, i, slot.episode + 1, obs)?;
            }
            result.reward = t.reward;
            result.terminated = t.terminated;
            result.truncated = t.truncated;
            result.info = Some(t.info);
            Ok::<(), EnvError>(())
        };
        let slots = &mut self.slots;
        match &self.pool {
            Some(pool) => pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(observations.par_chunks_mut(obs_len))
                    .zip(actions.par_iter())
                    .zip(out.par_iter_mut())
                    .enumerate()
                    .try_for_each(work)
            }),
            None => slots
                .iter_mut()
                .zip(observations.chunks_mut(obs_len))
                .zip(actions.iter())
                .zip(out.iter_mut())
                .enumerate()
                .try_for_each(work),
        }
    }
}
