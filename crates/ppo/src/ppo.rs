//! [`Ppo`]: the training loop (the paper's Algorithm 1, in the form of CleanRL's
//! `ppo.py`): rollouts from a [`VecEnv`], GAE, and clipped-surrogate updates over
//! shuffled minibatches.

use std::collections::VecDeque;
use std::time::Instant;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EnvStep, Environment, EpisodeSummary, VecEnv};
use tch::{Kind, Tensor};

use crate::analytic::{self, Batch, LossCoefs};
use crate::network::MlpGrads;
use crate::rollout::{Rollout, RolloutTensors};
use crate::{
    ActionHead, Adam, Agent, AgentShape, Gae, Gradients, PolicyAction, PolicyArch, PpoConfig,
    PpoError, Sample,
};

/// Episodes in the rolling mean of [`Ppo::rolling_return`] (SB3's and the 20).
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
    envs: VecEnv<KeepsFinal<E>>,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) progress: Progress,
    started: Instant,
    wall_offset: f64,
    goal: Option<f64>,
    reached: Option<GoalReached>,
    phase_seconds: [f64; 2],
    obs: Vec<f32>,
    masks: Vec<bool>,
    actions: Vec<E::Action>,
    out: Vec<EnvStep<E::Info>>,
    sample: Sample,
    truncated: Vec<usize>,
    final_obs: Vec<f32>,
    logits: Vec<f32>,
    values: Vec<f32>,
    rollout: Rollout,
    analytic: Option<AnalyticState>,
}

/// What the hand-differentiated update keeps between minibatches (see
/// [`analytic`]).
struct AnalyticState {
    /// The networks' gradient slots in the optimiser's flat buffer.
    grads: MlpGrads,
    /// Buffers reused between rollout steps and minibatches.
    scratch: analytic::Scratch,
}

/// Policy logits and values of the observations `obs` (`[B, obs_len]`, flat)
/// into `logits` and `values`: through the analytic pass when the run
/// differentiates it (so the rollout acts with the function the update
/// differentiates), else through [`Agent::infer`].
fn evaluate<A: PolicyAction>(
    agent: &Agent<A>,
    analytic: Option<&mut AnalyticState>,
    obs: &[f32],
    logits: &mut [f32],
    values: &mut [f32],
) -> Result<(), PpoError> {
    let rows = values.len() as i64;
    let x = Tensor::from_slice(obs).view([rows, -1]);
    match analytic {
        Some(state) => analytic::infer_into(
            agent.analytic_net(),
            agent.head(),
            &x,
            logits,
            values,
            &mut state.scratch,
        ),
        None => {
            let (l, v) = agent.infer(&x);
            l.f_copy_data(logits, logits.len())?;
            v.f_copy_data(values, values.len())?;
            Ok(())
        }
    }
}

/// The rollout-sampling RNG of a run: its own ChaCha stream of the run's seed.
pub(crate) fn sampling_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(0x5050_4f00);
    rng
}

impl<E> Ppo<E>
where
    E: Environment + Send,
    E::Action: PolicyAction,
{
    /// A fresh run: builds the networks from `config.seed` (and seeds libtorch's
    /// global generator with it, though nothing here draws from it), and
    /// resets `config.num_envs` environments from `envs` (exactly that many).
    pub fn new(config: PpoConfig, envs: Vec<E>) -> Result<Self, PpoError> {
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
        if envs.len() != config.num_envs {
            return Err(PpoError::LengthMismatch {
                field: "envs",
                got: envs.len(),
                expected: config.num_envs,
            });
        }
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
        let wrapped = envs
            .into_iter()
            .map(|env| KeepsFinal {
                final_obs: vec![0.0; shape.observation_len],
                env,
            })
            .collect();
        let mut envs = VecEnv::new(wrapped, env_seed, config.env_threads)?;
        let n = envs.len();
        let mut obs = vec![0.0; n * shape.observation_len];
        envs.reset(&mut obs)?;
        let action = E::Action::initial(&shape.action_space)?;
        let mut adam = Adam::new(
            agent.var_store(),
            config.adam_beta1,
            config.adam_beta2,
            config.adam_eps,
        );
        let rollout = Rollout::new(config.n_steps, n, shape.observation_len, &head);
        let analytic = match config.gradients {
            Gradients::Analytic => Some(AnalyticState {
                grads: agent.mlp_grads(adam.gradient_slots())?,
                scratch: analytic::Scratch::default(),
            }),
            Gradients::Autograd => None,
        };
        Ok(Ppo {
            analytic,
            wall_offset: progress.wall_seconds,
            adam,
            envs,
            rng,
            progress,
            started: Instant::now(),
            goal: None,
            reached: None,
            phase_seconds: [0.0; 2],
            masks: vec![true; n * head.mask_len()],
            actions: vec![action; n],
            out: vec![EnvStep::default(); n],
            sample: Sample::default(),
            truncated: Vec::with_capacity(n),
            final_obs: Vec::with_capacity(n * shape.observation_len),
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

    /// One iteration: a rollout of `n_steps` in every environment, then
    /// `update_epochs` passes of minibatch updates.
    pub fn train_iteration(&mut self) -> Result<IterationStats, PpoError> {
        let frac = self.remaining();
        let lr = self.config.learning_rate * if self.config.anneal_lr { frac } else { 1.0 };
        let clip = self.config.clip_coef * if self.config.anneal_clip { frac } else { 1.0 };
        let t0 = Instant::now();
        let (episodes, ret_sum, len_sum) = self.collect()?;
        let t1 = Instant::now();
        let explained_variance = explained_variance(&self.rollout.values, &self.rollout.returns);
        let stats = self.update(lr, clip)?;
        self.phase_seconds[0] += (t1 - t0).as_secs_f64();
        self.phase_seconds[1] += t1.elapsed().as_secs_f64();
        self.progress.iteration += 1;
        self.progress.wall_seconds = self.wall_seconds();
        let mean = |s: f64| (episodes > 0).then(|| s / episodes as f64);
        Ok(IterationStats {
            iteration: self.progress.iteration,
            env_steps: self.progress.env_steps,
            episodes,
            mean_return: mean(ret_sum),
            mean_length: mean(len_sum),
            rolling_return: self.rolling_return(),
            policy_loss: stats[0],
            value_loss: stats[1],
            entropy: stats[2],
            approx_kl: stats[3],
            explained_variance,
            imitation_loss: stats[5],
            clip_fraction: stats[4],
            learning_rate: lr,
            epochs: stats[6] as usize,
            wall_seconds: self.progress.wall_seconds,
        })
    }

    /// Fits the agent to a teacher's `demos` (behaviour cloning, or one DAgger
    /// round on aggregated data): `epochs` shuffled passes of `minibatch`
    /// states through the same gradient step as the PPO update, with the loss
    /// `-log p(teacher's choice) + vf_coef 0.5 (V - return)^2` (no surrogate,
    /// no entropy bonus), global grad-norm clipping and Adam at `learning_rate`
    /// (the run's Adam state carries on into PPO). The states are taken in a multiple of `minibatch` (the
    /// remainder, at random, sits out each call). Only for categorical heads
    /// (a `Discrete` action space).
    pub fn imitate(
        &mut self,
        demos: &crate::Demonstrations,
        epochs: usize,
        minibatch: usize,
        learning_rate: f64,
    ) -> Result<crate::ImitationStats, PpoError> {
        let head = self.agent.head();
        let ActionHead::Categorical { n } = head else {
            return Err(PpoError::UnsupportedActionSpace {
                action: "imitation (a categorical head)",
                space: format!("{:?}", self.agent.shape().action_space),
            });
        };
        let obs_len = self.agent.shape().observation_len;
        if demos.obs_len != obs_len || demos.choices != n {
            return Err(PpoError::LengthMismatch {
                field: "demonstrations' observation length",
                got: demos.obs_len,
                expected: obs_len,
            });
        }
        if minibatch == 0 || epochs == 0 {
            return Err(PpoError::InvalidCount {
                field: "imitation minibatch and epochs",
                value: minibatch.min(epochs) as u64,
                expected: "at least 1".into(),
            });
        }
        let mut rows: Vec<usize> = (0..demos.len()).collect();
        rows.shuffle(&mut self.rng);
        rows.truncate(demos.len() - demos.len() % minibatch);
        if rows.is_empty() {
            return Err(PpoError::InvalidCount {
                field: "demonstrations",
                value: demos.len() as u64,
                expected: "at least one minibatch".into(),
            });
        }
        let mut data = Rollout::new(rows.len(), 1, obs_len, &head);
        for (r, &i) in rows.iter().enumerate() {
            data.obs[r * obs_len..(r + 1) * obs_len]
                .copy_from_slice(&demos.obs[i * obs_len..(i + 1) * obs_len]);
            data.choice_forbidden[r * n..(r + 1) * n]
                .copy_from_slice(&demos.forbidden[i * n..(i + 1) * n]);
            data.choice[r] = demos.teacher[i] as i64;
            data.teacher[r] = demos.teacher[i] as i64;
            data.returns[r] = demos.returns[i];
        }
        data.any_forbidden = data.choice_forbidden.iter().any(|&f| f);
        let c = &self.config;
        let coefs = LossCoefs {
            clip: c.clip_coef,
            vf_coef: c.vf_coef,
            ent_coef: 0.0,
            clip_vloss: false,
            imitation_coef: 1.0,
        };
        let schedule = Schedule {
            epochs,
            minibatch,
            norm_adv: false,
            target_kl: None,
            lr: learning_rate,
        };
        let seam = Seam {
            agent: &self.agent,
            adam: &mut self.adam,
            analytic: self.analytic.as_mut(),
            max_grad_norm: c.max_grad_norm,
        };
        let stats = epochs_of_minibatches(seam, &data, &mut self.rng, schedule, &coefs)?;
        Ok(crate::ImitationStats {
            imitation_loss: stats[5],
            value_loss: stats[1],
            agreement: self.agent.agreement(demos)?,
        })
    }

    /// Runs the rollout; returns (episodes finished, sum of their returns, lengths).
    fn collect(&mut self) -> Result<(usize, f64, f64), PpoError> {
        let head = self.agent.head();
        let (n, obs_len) = (self.envs.len(), self.agent.shape().observation_len);
        let (width, k, items) = (head.logits_len(), head.max_drawn(), head.mask_len());
        let categorical_n = match head {
            ActionHead::Categorical { n } => n,
            ActionHead::ChoiceAndSubset { .. } => 0,
        };
        self.rollout.any_forbidden = false;
        let (mut episodes, mut ret_sum, mut len_sum) = (0usize, 0.0, 0.0);
        for t in 0..self.config.n_steps {
            self.envs.action_masks(&mut self.masks)?;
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
                .step(&self.actions, &mut self.obs, &mut self.out)?;
            self.progress.env_steps += n as u64;
            let buf = &mut self.rollout;
            for (i, step) in self.out.iter().enumerate() {
                buf.rewards[row0 + i] = step.reward as f32;
                buf.dones[row0 + i] = step.terminated || step.truncated;
                if let Some(EpisodeSummary {
                    episode_return,
                    length,
                    ..
                }) = step.finished
                {
                    episodes += 1;
                    ret_sum += episode_return;
                    len_sum += length as f64;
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
        self.evaluate_current()?;
        let params = Gae {
            gamma: self.config.gamma,
            lambda: self.config.gae_lambda,
        };
        self.rollout.compute_advantages(params, &self.values)?;
        Ok((episodes, ret_sum, len_sum))
    }

    /// Logits and values of the environments' current observations, into
    /// `self.logits` and `self.values`.
    fn evaluate_current(&mut self) -> Result<(), PpoError> {
        let state = self.analytic.as_mut();
        evaluate(
            &self.agent,
            state,
            &self.obs,
            &mut self.logits,
            &mut self.values,
        )
    }

    /// Adds `gamma * V(final observation)` to the reward of every episode cut by a
    /// time limit in the step starting at row `row0` (SB3's treatment of timeouts),
    /// so truncation is not mistaken for a terminal state of the MDP.
    fn bootstrap_truncated(&mut self, row0: usize) -> Result<(), PpoError> {
        self.truncated.clear();
        self.final_obs.clear();
        for (i, step) in self.out.iter().enumerate() {
            if step.truncated && !step.terminated {
                let env = self.envs.env(i).ok_or(PpoError::LengthMismatch {
                    field: "envs",
                    got: i,
                    expected: self.envs.len(),
                })?;
                self.truncated.push(i);
                self.final_obs.extend_from_slice(&env.final_obs);
            }
        }
        if self.truncated.is_empty() {
            return Ok(());
        }
        let m = self.truncated.len();
        let width = self.agent.head().logits_len();
        let mut v = vec![0.0f32; m];
        evaluate(
            &self.agent,
            self.analytic.as_mut(),
            &self.final_obs,
            &mut self.logits[..m * width],
            &mut v,
        )?;
        let gamma = self.config.gamma as f32;
        for (&i, v) in self.truncated.iter().zip(v) {
            self.rollout.rewards[row0 + i] += gamma * v;
        }
        Ok(())
    }

    /// The PPO update; returns the mean [policy loss, value loss, entropy, approx
    /// KL, clip fraction, imitation loss] and the epochs run.
    fn update(&mut self, lr: f64, clip: f64) -> Result<[f64; 7], PpoError> {
        let c = &self.config;
        let coefs = LossCoefs {
            clip,
            vf_coef: c.vf_coef,
            ent_coef: c.ent_coef,
            clip_vloss: c.clip_vloss,
            imitation_coef: 0.0,
        };
        let (epochs, mb, norm_adv, target_kl) =
            (c.update_epochs, c.minibatch_size, c.norm_adv, c.target_kl);
        let seam = Seam {
            agent: &self.agent,
            adam: &mut self.adam,
            analytic: self.analytic.as_mut(),
            max_grad_norm: c.max_grad_norm,
        };
        epochs_of_minibatches(
            seam,
            &self.rollout,
            &mut self.rng,
            Schedule {
                epochs,
                minibatch: mb,
                norm_adv,
                target_kl,
                lr,
            },
            &coefs,
        )
    }
}

/// The pieces of a run that one gradient step touches.
struct Seam<'a, A: PolicyAction> {
    agent: &'a Agent<A>,
    adam: &'a mut Adam,
    analytic: Option<&'a mut AnalyticState>,
    max_grad_norm: Option<f64>,
}

/// How the epochs of an update go.
#[derive(Debug, Clone, Copy)]
struct Schedule {
    epochs: usize,
    minibatch: usize,
    norm_adv: bool,
    target_kl: Option<f64>,
    lr: f64,
}

/// `schedule.epochs` shuffled passes of minibatch steps over `rollout` with the
/// loss `coefs` (clipped surrogate, value loss, entropy bonus and imitation
/// term), each: the loss's gradient by the run's path, global grad-norm clip,
/// Adam step; stops early after an epoch whose last minibatch's approximate KL
/// exceeds the target. Returns the mean [policy loss, value loss, entropy,
/// approx KL, clip fraction, imitation loss] and the epochs run.
fn epochs_of_minibatches<A: PolicyAction>(
    mut seam: Seam<'_, A>,
    rollout: &Rollout,
    rng: &mut ChaCha8Rng,
    schedule: Schedule,
    coefs: &LossCoefs,
) -> Result<[f64; 7], PpoError> {
    let head = seam.agent.head();
    let all = rollout.tensors(&head);
    let batch = rollout.len();
    let mb = schedule.minibatch;
    let norm_adv = schedule.norm_adv;
    let mut perm: Vec<i64> = (0..batch as i64).collect();
    let mut sums = [0.0; 6];
    let mut minibatches = 0;
    let mut epochs = 0;
    let net = seam.agent.analytic_net();
    // With one minibatch per epoch, every epoch sees the same (normalised)
    // advantages, and the analytic loss the same layout of the batch.
    let whole_batch_adv =
        (seam.analytic.is_none() && norm_adv && mb == batch).then(|| normalised(&all.advantages));
    let whole_batch = match &seam.analytic {
        Some(_) if mb == batch => Some(Batch::new(
            rollout,
            None,
            all.obs.shallow_clone(),
            norm_adv,
            head,
        )?),
        _ => None,
    };
    for _ in 0..schedule.epochs {
        epochs += 1;
        perm.shuffle(rng);
        let perm_t = Tensor::from_slice(&perm);
        let mut last_kl = None;
        for start in (0..batch).step_by(mb) {
            let rows = &perm[start..start + mb];
            let stats = match (&mut seam.analytic, &whole_batch) {
                (Some(state), Some(whole)) => {
                    analytic::step(net, whole, coefs, &mut state.scratch, &state.grads)?
                }
                (Some(state), None) => {
                    let index = perm_t.narrow(0, start as i64, mb as i64);
                    let obs = all.obs.index_select(0, &index);
                    let prepared = Batch::new(rollout, Some(rows), obs, norm_adv, head)?;
                    analytic::step(net, &prepared, coefs, &mut state.scratch, &state.grads)?
                }
                (None, _) => {
                    // One minibatch covering the batch needs no gather: the
                    // losses are means, invariant to the order.
                    let selected;
                    let m: &RolloutTensors = if mb == batch {
                        &all
                    } else {
                        selected = all.select(&perm_t.narrow(0, start as i64, mb as i64));
                        &selected
                    };
                    let adv = match &whole_batch_adv {
                        Some(adv) => adv.shallow_clone(),
                        None if norm_adv => normalised(&m.advantages),
                        None => m.advantages.shallow_clone(),
                    };
                    let (loss, stats) = autograd_loss(seam.agent, m, &adv, coefs);
                    seam.adam.zero_grad();
                    loss.backward();
                    let stats = Vec::<f64>::try_from(stats.to_kind(Kind::Double))?;
                    std::array::from_fn(|k| stats.get(k).copied().unwrap_or(f64::NAN))
                }
            };
            if let Some(max) = seam.max_grad_norm {
                seam.adam.clip_grad_norm(max);
            }
            seam.adam.step(schedule.lr);
            last_kl = Some(stats[3]);
            for (sum, x) in sums.iter_mut().zip(stats) {
                *sum += x;
            }
            minibatches += 1;
        }
        if let (Some(target), Some(kl)) = (schedule.target_kl, last_kl)
            && kl > target
        {
            break;
        }
    }
    let mut out = [0.0; 7];
    for (o, sum) in out.iter_mut().zip(sums) {
        *o = sum / f64::from(minibatches.max(1));
    }
    out[6] = epochs as f64;
    Ok(out)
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

/// The PPO loss of minibatch `m` with advantages `adv` through autograd, and its
/// [policy loss, value loss, entropy, approx KL, clip fraction, imitation loss]
/// (detached).
pub(crate) fn autograd_loss<A: PolicyAction>(
    agent: &Agent<A>,
    m: &RolloutTensors,
    adv: &Tensor,
    c: &LossCoefs,
) -> (Tensor, Tensor) {
    let clip = c.clip;
    let (logits, new_values) = agent.logits_and_values(&m.obs);
    let (new_logp, entropy) = agent.head().evaluate(&logits, &m.actions);
    let log_ratio = &new_logp - &m.logp;
    let ratio = log_ratio.exp();
    let (approx_kl, clip_frac) = tch::no_grad(|| {
        let kl = ((&ratio - 1.0) - &log_ratio).mean(Kind::Float);
        let cf = (&ratio - 1.0)
            .abs()
            .gt(clip)
            .to_kind(Kind::Float)
            .mean(Kind::Float);
        (kl, cf)
    });
    let pg1 = -adv * &ratio;
    let pg2 = -adv * ratio.clamp(1.0 - clip, 1.0 + clip);
    let pg_loss = pg1.maximum(&pg2).mean(Kind::Float);
    let v_loss = if c.clip_vloss {
        let unclipped = (&new_values - &m.returns).square();
        let v_clipped = &m.values + (&new_values - &m.values).clamp(-clip, clip);
        let clipped = (v_clipped - &m.returns).square();
        unclipped.maximum(&clipped).mean(Kind::Float) * 0.5
    } else {
        (&new_values - &m.returns).square().mean(Kind::Float) * 0.5
    };
    let ent = entropy.mean(Kind::Float);
    let mut loss = &pg_loss + &v_loss * c.vf_coef;
    if c.ent_coef != 0.0 {
        loss -= &ent * c.ent_coef;
    }
    // Imitation: -log p(teacher's choice), averaged over all samples (0 where none).
    let lsm = agent
        .head()
        .choice_log_probs(&logits, m.actions.choice_forbidden.as_ref());
    let has = m.teacher.ge(0).to_kind(Kind::Float);
    let lp_t = lsm
        .gather(1, &m.teacher.clamp_min(0).unsqueeze(1), false)
        .squeeze_dim(1);
    let imitation = -(lp_t * has).mean(Kind::Float);
    if c.imitation_coef != 0.0 {
        loss += &imitation * c.imitation_coef;
    }
    let stats = Tensor::stack(
        &[
            pg_loss.detach(),
            v_loss.detach(),
            ent.detach(),
            approx_kl,
            clip_frac,
            imitation.detach(),
        ],
        0,
    );
    (loss, stats)
}

/// Advantages normalised to mean 0 and (sample) standard deviation 1, per minibatch
/// as in CleanRL and SB3.
pub(crate) fn normalised(adv: &Tensor) -> Tensor {
    (adv - adv.mean(Kind::Float)) / (adv.std(true) + 1e-8)
}

/// The `VecEnv` seed of a run restarted at `iteration` (a fresh run: the run seed).
pub(crate) fn config_seed_env(config: &PpoConfig, iteration: u64) -> u64 {
    if iteration == 0 {
        config.seed
    } else {
        ris_uav_env::episode_seed(config.seed, usize::MAX, iteration)
    }
}

/// An environment that keeps the last observation of an episode cut by a time
/// limit, which the `VecEnv`'s same-step autoreset would otherwise overwrite.
pub(crate) struct KeepsFinal<E> {
    env: E,
    final_obs: Vec<f32>,
}

impl<E: Environment> Environment for KeepsFinal<E> {
    type Action = E::Action;
    type Info = E::Info;

    fn observation_len(&self) -> usize {
        self.env.observation_len()
    }

    fn action_space(&self) -> ris_uav_env::ActionSpace {
        self.env.action_space()
    }

    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), ris_uav_env::EnvError> {
        self.env.reset(seed, observation)
    }

    fn step(
        &mut self,
        action: &E::Action,
        observation: &mut [f32],
    ) -> Result<ris_uav_env::Transition<E::Info>, ris_uav_env::EnvError> {
        let t = self.env.step(action, observation)?;
        if t.truncated && self.final_obs.len() == observation.len() {
            self.final_obs.copy_from_slice(observation);
        }
        Ok(t)
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), ris_uav_env::EnvError> {
        self.env.action_mask(mask)
    }
}
