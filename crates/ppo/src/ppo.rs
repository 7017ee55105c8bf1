//! [`Ppo`]: the training loop (the paper's Algorithm 1, in the form of CleanRL's
//! `ppo.py`): rollouts from a [`VecEnv`], GAE, and clipped-surrogate updates over
//! shuffled minibatches. [`Ppo::train_iteration`] is one iteration, top to
//! bottom; how the loss's gradient is computed is behind one seam
//! ([`crate::grad`]).

use std::collections::VecDeque;
use std::time::Instant;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use ris_uav_rl::{EnvStep, Environment, EpisodeSummary, PolicyAction, VecEnv};

use crate::grad::{GradientPath, LossCoefs, LossStats, gradient_path};
use crate::rollout::Rollout;
use crate::{ActionHead, Adam, Agent, AgentShape, Gae, PolicyArch, PpoConfig, PpoError, Sample};

/// Episodes in the rolling mean of [`Ppo::rolling_return`] (SB3's 20).
pub const ROLLING_EPISODES: usize = 20;

/// What one [`Ppo::train_iteration`] did, one row of the training curve.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationStats {
    /// Iterations completed, this one included (1-based).
    pub iteration: u64,
    /// Environment steps taken so far.
    pub env_steps: u64,
    /// Episodes that ended during this iteration's rollout.
    pub episodes: usize,
    /// Mean return of those episodes (`None` if none ended).
    pub mean_return: Option<f64>,
    /// Mean length of those episodes.
    pub mean_length: Option<f64>,
    /// Mean return of the last [`ROLLING_EPISODES`] episodes of the run.
    pub rolling_return: Option<f64>,
    /// Mean clipped-surrogate loss over the minibatches.
    pub policy_loss: f64,
    /// Mean value loss (`0.5 * MSE`, clipped if configured).
    pub value_loss: f64,
    /// Mean policy entropy (estimator for the schedule part, see [`ActionHead`]).
    pub entropy: f64,
    /// Mean approximate KL `E[(r - 1) - ln r]` between rollout and updated policy.
    pub approx_kl: f64,
    /// Explained variance of the rollout's returns by its values,
    /// `1 - Var(R - V) / Var(R)` (1: a perfect critic; 0 or below: no better
    /// than a constant). `NaN` when the returns do not vary.
    pub explained_variance: f64,
    /// Mean imitation loss `-log p(teacher's choice)` over the minibatches (0
    /// without a teacher).
    pub imitation_loss: f64,
    /// Fraction of samples whose ratio left the clip range.
    pub clip_fraction: f64,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Epochs run (fewer than configured after a target-KL stop).
    pub epochs: usize,
    /// Wall-clock seconds of the run so far (across resumes).
    pub wall_seconds: f64,
}

/// When the rolling mean return first reached the goal set by [`Ppo::set_return_goal`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalReached {
    /// Environment steps at the step the goal was reached.
    pub env_steps: u64,
    /// Wall seconds of the run at that moment.
    pub wall_seconds: f64,
    /// The rolling mean.
    pub rolling_return: f64,
}

/// How a resumed run continued the episodes that were in flight at its
/// checkpoint ([`Ppo::resumed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resumed {
    /// Restored: the run goes on exactly as the uninterrupted run would.
    Exactly,
    /// Restarted from a vector seeded from the run seed and the iteration,
    /// because some environment cannot snapshot (or the checkpoint predates
    /// snapshots): reproducible, not identical to an uninterrupted run.
    EpisodesRestarted,
}

/// Counters that a checkpoint stores and a resume restores.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Progress {
    pub iteration: u64,
    pub env_steps: u64,
    pub episodes: u64,
    pub wall_seconds: f64,
    pub recent: VecDeque<(f64, u32)>,
}

/// A PPO learner on a vector of environments of type `E`.
pub struct Ppo<E: Environment>
where
    E::Action: PolicyAction,
{
    pub(crate) config: PpoConfig,
    pub(crate) agent: Agent<E::Action>,
    pub(crate) adam: Adam,
    /// How the loss's gradient is computed (and the policy evaluated).
    pub(crate) grad: Box<dyn GradientPath<E::Action>>,
    pub(crate) envs: VecEnv<E>,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) progress: Progress,
    /// How this run continued its episodes, if it is a resumed one.
    pub(crate) resumed: Option<Resumed>,
    started: Instant,
    wall_offset: f64,
    goal: Option<f64>,
    reached: Option<GoalReached>,
    phase_seconds: [f64; 2],
    pub(crate) obs: Vec<f32>,
    masks: Vec<bool>,
    actions: Vec<E::Action>,
    out: Vec<EnvStep<E::Info>>,
    sample: Sample,
    truncated: Vec<usize>,
    final_obs: Vec<f32>,
    logits: Vec<f32>,
    values: Vec<f32>,
    rollout: Rollout,
}

/// The rollout-sampling RNG of a run: its own ChaCha stream of the run's seed.
pub(crate) fn sampling_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(0x5050_4f00);
    rng
}

impl<E> Ppo<E>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    /// A fresh run on the environments `envs`: builds the networks from
    /// `config.seed` (and seeds libtorch's global generator with it, though
    /// nothing here draws from it) and resets them. The run's
    /// [`PpoConfig::num_envs`] is `envs.len()` (what
    /// [`config`](Self::config) reports and checkpoints record), checked
    /// against its limits like any config value.
    pub fn new(config: PpoConfig, envs: Vec<E>) -> Result<Self, PpoError> {
        let config = PpoConfig {
            num_envs: envs.len(),
            ..config
        };
        config.validate()?;
        tch::set_num_threads(config.torch_threads);
        tch::manual_seed(config.seed as i64);
        let shape = Self::shape_of(&config, &envs)?;
        let agent = Agent::new(shape, config.seed)?;
        let rng = sampling_rng(config.seed);
        let env_seed = config_seed_env(&config, 0);
        Self::assemble(config, agent, envs, rng, Progress::default(), env_seed)
    }

    pub(crate) fn shape_of(config: &PpoConfig, envs: &[E]) -> Result<AgentShape, PpoError> {
        let first = envs.first().ok_or(PpoError::LengthMismatch {
            field: "envs",
            got: 0,
            expected: config.num_envs,
        })?;
        let item_layout = match config.policy_arch {
            PolicyArch::Mlp => None,
            PolicyArch::ItemScorer => Some(
                first
                    .item_layout()
                    .ok_or_else(|| PpoError::BadItemLayout {
                        reason: "the environment reports no item layout".into(),
                    })?
                    .into(),
            ),
        };
        Ok(AgentShape {
            observation_len: first.observation_len(),
            action_space: first.action_space(),
            hidden: config.hidden,
            hidden_layers: config.hidden_layers,
            arch: config.policy_arch,
            item_hidden: config.item_hidden,
            item_layout,
            policy_inputs: first.policy_inputs(),
        })
    }

    pub(crate) fn assemble(
        config: PpoConfig,
        agent: Agent<E::Action>,
        envs: Vec<E>,
        rng: ChaCha8Rng,
        progress: Progress,
        env_seed: u64,
    ) -> Result<Self, PpoError> {
        tch::set_num_threads(config.torch_threads);
        let shape = agent.shape().clone();
        let head = agent.head();
        let mut envs = VecEnv::new(envs, env_seed, config.env_threads).map_err(PpoError::env)?;
        // One rollout column per agent row: `n` for single-agent environments.
        let (worlds, n) = (envs.len(), envs.len() * envs.rows());
        if n.checked_mul(config.n_steps)
            .is_none_or(|b| b > crate::MAX_BATCH_SIZE)
        {
            return Err(PpoError::InvalidCount {
                field: "n_steps",
                value: config.n_steps as u64,
                expected: format!(
                    "num_envs * agent rows * n_steps at most MAX_BATCH_SIZE = 2^32 ({worlds} environments of {} rows)",
                    envs.rows()
                ),
            });
        }
        let mut obs = vec![0.0; n * shape.observation_len];
        envs.reset(&mut obs).map_err(PpoError::env)?;
        let action = E::Action::initial(&shape.action_space)?;
        let mut adam = Adam::new(
            agent.var_store(),
            config.adam_beta1,
            config.adam_beta2,
            config.adam_eps,
        );
        let rollout = Rollout::new(config.n_steps, n, shape.observation_len, &head);
        let grad = gradient_path(config.gradients, &agent, &mut adam)?;
        Ok(Ppo {
            grad,
            wall_offset: progress.wall_seconds,
            adam,
            envs,
            rng,
            progress,
            resumed: None,
            started: Instant::now(),
            goal: None,
            reached: None,
            phase_seconds: [0.0; 2],
            masks: vec![true; n * head.mask_len()],
            actions: vec![action; n],
            out: vec![EnvStep::default(); worlds],
            sample: Sample::default(),
            truncated: Vec::with_capacity(worlds),
            final_obs: vec![0.0; n * shape.observation_len],
            logits: vec![0.0; n * head.logits_len()],
            values: vec![0.0; n],
            rollout,
            obs,
            agent,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }

    /// The agent being trained.
    pub fn agent(&self) -> &Agent<E::Action> {
        &self.agent
    }

    /// Hands the trained agent over.
    pub fn into_agent(self) -> Agent<E::Action> {
        self.agent
    }

    /// Iterations completed.
    pub fn iteration(&self) -> u64 {
        self.progress.iteration
    }

    /// Environment steps taken.
    pub fn env_steps(&self) -> u64 {
        self.progress.env_steps
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u64 {
        self.progress.episodes
    }

    /// Whether the run has taken `total_timesteps` steps.
    pub fn is_done(&self) -> bool {
        self.progress.env_steps >= self.config.total_timesteps
    }

    /// `None` for a run started with [`new`](Self::new); for a resumed one,
    /// whether its episodes in flight were restored exactly or restarted
    /// ([`Resumed`]).
    pub fn resumed(&self) -> Option<Resumed> {
        self.resumed
    }

    /// Wall seconds of the run (across resumes).
    pub fn wall_seconds(&self) -> f64 {
        self.wall_offset + self.started.elapsed().as_secs_f64()
    }

    /// Wall seconds this process spent in rollouts (environment steps, policy
    /// forward passes, sampling, GAE) and in updates (gradient steps), in that
    /// order, since the run was created or resumed.
    pub fn phase_seconds(&self) -> (f64, f64) {
        (self.phase_seconds[0], self.phase_seconds[1])
    }

    /// Mean return of the last [`ROLLING_EPISODES`] episodes (`None` before any).
    pub fn rolling_return(&self) -> Option<f64> {
        let r = &self.progress.recent;
        (!r.is_empty()).then(|| r.iter().map(|e| e.0).sum::<f64>() / r.len() as f64)
    }

    /// Watch for the first moment a full window of [`ROLLING_EPISODES`] episodes
    /// has a mean return of at least `threshold` (checked after every step).
    pub fn set_return_goal(&mut self, threshold: f64) {
        self.goal = Some(threshold);
    }

    /// When the goal was first reached, if it was.
    pub fn goal_reached(&self) -> Option<GoalReached> {
        self.reached
    }

    /// Fraction of the run left before this iteration, for the linear annealing:
    /// `1 - iteration / num_iterations` (CleanRL's `frac`).
    fn remaining(&self) -> f64 {
        let total = self.config.num_iterations().max(1) as f64;
        (1.0 - self.progress.iteration as f64 / total).max(0.0)
    }

    /// One iteration: a rollout of `n_steps` in every environment, GAE, then
    /// `update_epochs` passes of minibatch updates.
    pub fn train_iteration(&mut self) -> Result<IterationStats, PpoError> {
        // 1. Annealing (CleanRL's `frac`).
        let frac = self.remaining();
        let lr = self.config.learning_rate * if self.config.anneal_lr { frac } else { 1.0 };
        let clip = self.config.clip_coef * if self.config.anneal_clip { frac } else { 1.0 };
        // 2. Rollout.
        let t0 = Instant::now();
        let episodes = self.collect()?;
        // 3. GAE, bootstrapped with the values of the observations after the last step.
        self.evaluate_current()?;
        let params = Gae {
            gamma: self.config.gamma,
            lambda: self.config.gae_lambda,
        };
        self.rollout.compute_advantages(params, &self.values)?;
        let t1 = Instant::now();
        let explained_variance = explained_variance(&self.rollout.values, &self.rollout.returns);
        // 4. Update.
        let update = self.update(lr, clip)?;
        self.phase_seconds[0] += (t1 - t0).as_secs_f64();
        self.phase_seconds[1] += t1.elapsed().as_secs_f64();
        // 5. Statistics.
        self.progress.iteration += 1;
        self.progress.wall_seconds = self.wall_seconds();
        let mean = |s: f64| (episodes.count > 0).then(|| s / episodes.count as f64);
        let loss = update.loss;
        Ok(IterationStats {
            iteration: self.progress.iteration,
            env_steps: self.progress.env_steps,
            episodes: episodes.count,
            mean_return: mean(episodes.return_sum),
            mean_length: mean(episodes.length_sum),
            rolling_return: self.rolling_return(),
            policy_loss: loss.policy_loss,
            value_loss: loss.value_loss,
            entropy: loss.entropy,
            approx_kl: loss.approx_kl,
            explained_variance,
            imitation_loss: loss.imitation_loss,
            clip_fraction: loss.clip_fraction,
            learning_rate: lr,
            epochs: update.epochs,
            wall_seconds: self.progress.wall_seconds,
        })
    }

    /// Runs the rollout: `n_steps` steps of every environment, each agent row
    /// acting with one sample of the policy (the rows of an environment share
    /// its reward unless it gives each its own, [`Environment::agent_rewards`];
    /// each row is its own column of the rollout); returns the episodes that
    /// ended.
    fn collect(&mut self) -> Result<EpisodesEnded, PpoError> {
        let head = self.agent.head();
        let (worlds, rows) = (self.envs.len(), self.envs.rows());
        let (n, obs_len) = (worlds * rows, self.agent.shape().observation_len);
        let (width, k, items) = (head.logits_len(), head.max_drawn(), head.mask_len());
        let categorical_n = match head {
            ActionHead::Categorical { n } => n,
            ActionHead::ChoiceAndSubset { .. } => 0,
        };
        self.rollout.any_forbidden = false;
        let mut ended = EpisodesEnded::default();
        for t in 0..self.config.n_steps {
            self.envs
                .action_masks(&mut self.masks)
                .map_err(PpoError::env)?;
            let row0 = t * n;
            self.rollout.obs[row0 * obs_len..(row0 + n) * obs_len].copy_from_slice(&self.obs);
            self.evaluate_current()?;
            let buf = &mut self.rollout;
            for i in 0..n {
                let row = row0 + i;
                let mask = &self.masks[i * items..(i + 1) * items];
                let logits = &self.logits[i * width..(i + 1) * width];
                let lp = head.sample(logits, mask, false, &mut self.rng, &mut self.sample)?;
                self.actions[i].assign(self.sample.choice, &self.sample.subset)?;
                buf.choice[row] = self.sample.choice as i64;
                buf.logp[row] = lp as f32;
                buf.values[row] = self.values[i];
                if categorical_n > 0 {
                    let f =
                        &mut buf.choice_forbidden[row * categorical_n..(row + 1) * categorical_n];
                    for (f, &m) in f.iter_mut().zip(mask) {
                        *f = !m;
                        buf.any_forbidden |= !m;
                    }
                }
                head.write_subset_row(
                    mask,
                    &self.sample,
                    &mut buf.subset[row * k..(row + 1) * k],
                    &mut buf.drawn[row * k..(row + 1) * k],
                    &mut buf.subset_forbidden[row * k * items..(row + 1) * k * items],
                );
            }
            self.envs
                .step(&self.actions, &mut self.obs, &mut self.out)
                .map_err(PpoError::env)?;
            self.progress.env_steps += worlds as u64;
            let buf = &mut self.rollout;
            for (i, step) in self.out.iter().enumerate() {
                let columns = row0 + i * rows..row0 + (i + 1) * rows;
                if step.agent_rewards.is_empty() {
                    buf.rewards[columns.clone()].fill(step.reward as f32);
                } else {
                    for (r, &own) in buf.rewards[columns.clone()]
                        .iter_mut()
                        .zip(&step.agent_rewards)
                    {
                        *r = own as f32;
                    }
                }
                buf.dones[columns].fill(step.terminated || step.truncated);
                if let Some(EpisodeSummary {
                    episode_return,
                    length,
                    ..
                }) = step.finished
                {
                    ended.count += 1;
                    ended.return_sum += episode_return;
                    ended.length_sum += length as f64;
                    self.progress.episodes += 1;
                    let recent = &mut self.progress.recent;
                    if recent.len() == ROLLING_EPISODES {
                        recent.pop_front();
                    }
                    recent.push_back((episode_return, length));
                }
            }
            if self.config.bootstrap_truncated {
                self.bootstrap_truncated(row0)?;
            }
            if let (Some(goal), None) = (self.goal, self.reached) {
                let recent = &self.progress.recent;
                if recent.len() == ROLLING_EPISODES {
                    let mean = recent.iter().map(|e| e.0).sum::<f64>() / ROLLING_EPISODES as f64;
                    if mean >= goal {
                        self.reached = Some(GoalReached {
                            env_steps: self.progress.env_steps,
                            wall_seconds: self.wall_offset + self.started.elapsed().as_secs_f64(),
                            rolling_return: mean,
                        });
                    }
                }
            }
        }
        Ok(ended)
    }

    /// Logits and values of the environments' current observations, into
    /// `self.logits` and `self.values`.
    fn evaluate_current(&mut self) -> Result<(), PpoError> {
        self.grad
            .infer(&self.agent, &self.obs, &mut self.logits, &mut self.values)
    }

    /// Adds `gamma * V(final observation)` to the reward of every episode cut by a
    /// time limit in the step starting at row `row0` (SB3's treatment of timeouts),
    /// so truncation is not mistaken for a terminal state of the MDP.
    /// Each agent row of such an episode gets its own row's value.
    fn bootstrap_truncated(&mut self, row0: usize) -> Result<(), PpoError> {
        let rows = self.envs.rows();
        let block = rows * self.agent.shape().observation_len;
        self.truncated.clear();
        for (i, step) in self.out.iter().enumerate() {
            if step.truncated && !step.terminated {
                let m = self.truncated.len();
                let last = &mut self.final_obs[m * block..(m + 1) * block];
                self.envs
                    .final_observation(i, last)
                    .map_err(PpoError::env)?;
                self.truncated.push(i);
            }
        }
        if self.truncated.is_empty() {
            return Ok(());
        }
        let m = self.truncated.len() * rows;
        let width = self.agent.head().logits_len();
        let mut v = vec![0.0f32; m];
        self.grad.infer(
            &self.agent,
            &self.final_obs[..self.truncated.len() * block],
            &mut self.logits[..m * width],
            &mut v,
        )?;
        let gamma = self.config.gamma as f32;
        for (&i, v) in self.truncated.iter().zip(v.chunks_exact(rows)) {
            for (r, v) in v.iter().enumerate() {
                self.rollout.rewards[row0 + i * rows + r] += gamma * v;
            }
        }
        Ok(())
    }

    /// The PPO update: the clipped-surrogate loss with the run's coefficients
    /// over `update_epochs` shuffled passes of minibatches.
    fn update(&mut self, lr: f64, clip: f64) -> Result<Update, PpoError> {
        let c = &self.config;
        let coefs = LossCoefs {
            clip,
            vf_coef: c.vf_coef,
            ent_coef: c.ent_coef,
            clip_vloss: c.clip_vloss,
            imitation_coef: 0.0,
        };
        let schedule = Schedule {
            epochs: c.update_epochs,
            minibatch: c.minibatch_size,
            norm_adv: c.norm_adv,
            target_kl: c.target_kl,
            max_grad_norm: c.max_grad_norm,
            lr,
        };
        epochs_of_minibatches(
            self.grad.as_mut(),
            &self.agent,
            &mut self.adam,
            &self.rollout,
            &mut self.rng,
            schedule,
            &coefs,
        )
    }
}

/// The episodes that ended during a rollout.
#[derive(Debug, Default)]
struct EpisodesEnded {
    count: usize,
    return_sum: f64,
    length_sum: f64,
}

/// How the epochs of an update go.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Schedule {
    /// Passes over the data.
    pub epochs: usize,
    /// Transitions per minibatch (must divide the data).
    pub minibatch: usize,
    /// Whether advantages are normalised per minibatch.
    pub norm_adv: bool,
    /// Stop after an epoch whose last minibatch's approximate KL exceeds it.
    pub target_kl: Option<f64>,
    /// Global L2 norm the gradient is clipped to.
    pub max_grad_norm: Option<f64>,
    /// Adam's learning rate.
    pub lr: f64,
}

/// What an update did: the loss's terms averaged over its minibatches, and the
/// epochs run (fewer than scheduled after a target-KL stop).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Update {
    pub loss: LossStats,
    pub epochs: usize,
}

/// `schedule.epochs` shuffled passes of minibatch steps over `rollout` with the
/// loss `coefs` (clipped surrogate, value loss, entropy bonus and imitation
/// term), each: the loss's gradient by `grad`, global grad-norm clip, Adam step;
/// stops early after an epoch whose last minibatch's approximate KL exceeds the
/// target.
pub(crate) fn epochs_of_minibatches<A: PolicyAction>(
    grad: &mut dyn GradientPath<A>,
    agent: &Agent<A>,
    adam: &mut Adam,
    rollout: &Rollout,
    rng: &mut ChaCha8Rng,
    schedule: Schedule,
    coefs: &LossCoefs,
) -> Result<Update, PpoError> {
    grad.prepare(agent, rollout, schedule.minibatch, schedule.norm_adv)?;
    let mut perm: Vec<i64> = (0..rollout.len() as i64).collect();
    let (mut sums, mut minibatches, mut epochs) = (LossStats::default(), 0u32, 0);
    for _ in 0..schedule.epochs {
        epochs += 1;
        perm.shuffle(rng);
        let mut last_kl = None;
        for rows in perm.chunks(schedule.minibatch) {
            let stats = grad.minibatch(agent, adam, rollout, rows, coefs)?;
            if let Some(max) = schedule.max_grad_norm {
                adam.clip_grad_norm(max);
            }
            adam.step(schedule.lr);
            last_kl = Some(stats.approx_kl);
            sums.add(&stats);
            minibatches += 1;
        }
        if let (Some(target), Some(kl)) = (schedule.target_kl, last_kl)
            && kl > target
        {
            break;
        }
    }
    Ok(Update {
        loss: sums.mean_of(minibatches),
        epochs,
    })
}

/// `1 - Var(R - V) / Var(R)` over a rollout (`NaN` if the returns are constant).
pub(crate) fn explained_variance(values: &[f32], returns: &[f32]) -> f64 {
    fn variance(x: impl Iterator<Item = f64> + Clone) -> f64 {
        let n = x.clone().count().max(1) as f64;
        let mean = x.clone().sum::<f64>() / n;
        x.map(|v| (v - mean).powi(2)).sum::<f64>() / n
    }
    let r = returns.iter().map(|&r| f64::from(r));
    let d = returns
        .iter()
        .zip(values)
        .map(|(&r, &v)| f64::from(r) - f64::from(v));
    let var_r = variance(r);
    if var_r > 0.0 {
        1.0 - variance(d) / var_r
    } else {
        f64::NAN
    }
}

/// The `VecEnv` seed of a run restarted at `iteration` (a fresh run: the run seed).
pub(crate) fn config_seed_env(config: &PpoConfig, iteration: u64) -> u64 {
    if iteration == 0 {
        config.seed
    } else {
        ris_uav_rl::episode_seed(config.seed, usize::MAX, iteration)
    }
}
