//! Learning from a teacher: [`Demonstrations`] (states with the teacher's
//! choice), collected by [`collect_demonstrations`] from the teacher's own
//! episodes or, DAgger-style (Ross, Gordon, Bagnell 2011), from the learner's
//! episodes labelled by the teacher; and [`Ppo::imitate`](crate::Ppo::imitate),
//! which fits the agent to them with the imitation term of the one PPO loss
//! (`-log p(teacher's choice)`, plus the value loss on the demonstrations'
//! discounted returns so the critic starts warm).
//!
//! For environments with a [`Discrete`](ris_uav_rl::ActionSpace::Discrete)
//! action space (one choice per step): CartPole, or the RIS-UAV
//! `TrajectoryEnv` (ris-uav-env), whose teacher can be the
//! planner.

use rand::seq::SliceRandom;
use rand::{Rng, RngCore};
use ris_uav_rl::{ActionSpace, Environment, PolicyAction, RlError};
use tch::Tensor;

use crate::grad::LossCoefs;
use crate::ppo::{Schedule, epochs_of_minibatches};
use crate::{ActionHead, Agent, Ppo, PpoError, Rollout};

/// States with a teacher's choice and a value target, for imitation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Demonstrations {
    pub(crate) obs_len: usize,
    pub(crate) choices: usize,
    /// `[B, obs_len]`.
    pub(crate) obs: Vec<f32>,
    /// `[B, choices]`, `true` = forbidden by the mask.
    pub(crate) forbidden: Vec<bool>,
    pub(crate) teacher: Vec<usize>,
    pub(crate) returns: Vec<f32>,
}

impl Demonstrations {
    /// An empty set for observations of `obs_len` and `choices` options.
    pub fn new(obs_len: usize, choices: usize) -> Self {
        Demonstrations {
            obs_len,
            choices,
            ..Default::default()
        }
    }

    /// States held.
    pub fn len(&self) -> usize {
        self.teacher.len()
    }

    /// Whether no state is held.
    pub fn is_empty(&self) -> bool {
        self.teacher.is_empty()
    }

    /// The teacher's choices, in order.
    pub fn choices(&self) -> &[usize] {
        &self.teacher
    }

    /// Each state's value target (the discounted return that followed it),
    /// in order.
    pub fn returns(&self) -> &[f32] {
        &self.returns
    }

    /// Adds one state: its observation, action mask (`true` = allowed), the
    /// teacher's choice (which the mask must allow) and a value target.
    pub fn push(
        &mut self,
        obs: &[f32],
        mask: &[bool],
        teacher: usize,
        value_target: f32,
    ) -> Result<(), PpoError> {
        if obs.len() != self.obs_len {
            return Err(PpoError::LengthMismatch {
                field: "observation",
                got: obs.len(),
                expected: self.obs_len,
            });
        }
        if mask.len() != self.choices {
            return Err(PpoError::LengthMismatch {
                field: "mask",
                got: mask.len(),
                expected: self.choices,
            });
        }
        if !mask.get(teacher).copied().unwrap_or(false) {
            return Err(PpoError::BadSample {
                part: "teacher's choice (not allowed by the mask)",
                index: teacher,
                n: self.choices,
            });
        }
        self.obs.extend_from_slice(obs);
        self.forbidden.extend(mask.iter().map(|m| !m));
        self.teacher.push(teacher);
        self.returns.push(value_target);
        Ok(())
    }

    /// Appends every state of `other` (same shapes).
    pub fn extend(&mut self, other: &Demonstrations) -> Result<(), PpoError> {
        if (other.obs_len, other.choices) != (self.obs_len, self.choices) {
            return Err(PpoError::LengthMismatch {
                field: "demonstrations' observation length",
                got: other.obs_len,
                expected: self.obs_len,
            });
        }
        self.obs.extend_from_slice(&other.obs);
        self.forbidden.extend_from_slice(&other.forbidden);
        self.teacher.extend_from_slice(&other.teacher);
        self.returns.extend_from_slice(&other.returns);
        Ok(())
    }
}

/// Who acts while demonstrations are collected.
#[derive(Clone, Copy)]
pub enum Actor<'a> {
    /// The teacher acts (behaviour cloning's data).
    Teacher,
    /// The learner acts greedily, the teacher only labels (DAgger); with
    /// probability `teacher_share` per step (per row, for several agents) the
    /// teacher acts instead.
    Learner {
        /// The learner.
        agent: &'a Agent<usize>,
        /// Probability that the teacher acts in a step.
        teacher_share: f64,
    },
    /// The learner rolls in, the teacher takes over (learning to search;
    /// Chang et al. 2015): in each episode the learner acts greedily for a
    /// number of steps drawn uniformly from `0..=max_steps`, unrecorded and
    /// without asking the teacher, then the teacher acts to the end and its
    /// steps are recorded. The teacher demonstrates from the states the
    /// learner leads to, at the cost of one teacher episode (a planner plans
    /// once at the hand-over), where DAgger asks it in every state.
    RollIn {
        /// The learner.
        agent: &'a Agent<usize>,
        /// Most steps the learner acts before the hand-over.
        max_steps: usize,
    },
}

/// Plays one episode per seed of `seeds` on `env`, asking `teacher` for its
/// choice in every state, and records each state with that choice and, as the
/// value target, the discounted return (`gamma`) that followed it. `actor`
/// says who acts; `rng` draws the mixing of [`Actor::Learner`]. For one row
/// per step: an environment of several
/// [`agent_rows`](Environment::agent_rows) is refused
/// ([`collect_joint_demonstrations`] takes it).
pub fn collect_demonstrations<E, T>(
    env: &mut E,
    seeds: impl IntoIterator<Item = u64>,
    actor: Actor<'_>,
    mut teacher: T,
    gamma: f64,
    rng: &mut dyn RngCore,
) -> Result<Demonstrations, PpoError>
where
    E: Environment<Action = usize>,
    T: FnMut(&E) -> Result<usize, E::Error>,
{
    if env.agent_rows() != 1 {
        return Err(PpoError::LengthMismatch {
            field: "agent rows (collect_joint_demonstrations takes several)",
            got: env.agent_rows(),
            expected: 1,
        });
    }
    collect_joint_demonstrations(
        env,
        seeds,
        actor,
        |e: &E, labels: &mut [usize]| {
            labels[0] = teacher(e)?;
            Ok(())
        },
        gamma,
        rng,
    )
}

/// [`collect_demonstrations`] for an environment of several
/// [`agent_rows`](Environment::agent_rows): in each state `teacher` writes
/// every row's (agent's) choice, each row is recorded as a state of its own,
/// and every row gets the discounted return of its rewards as its value
/// target (its own, [`Environment::agent_rewards`], where the environment
/// gives each row one; else the team's). With
/// [`Actor::Learner`], each row's action is the teacher's with probability
/// `teacher_share`, else the learner's greedy choice on that row; with
/// [`Actor::RollIn`], the learner acts on every row until the hand-over.
pub fn collect_joint_demonstrations<E, T>(
    env: &mut E,
    seeds: impl IntoIterator<Item = u64>,
    actor: Actor<'_>,
    mut teacher: T,
    gamma: f64,
    rng: &mut dyn RngCore,
) -> Result<Demonstrations, PpoError>
where
    E: Environment<Action = usize>,
    T: FnMut(&E, &mut [usize]) -> Result<(), E::Error>,
{
    let ActionSpace::Discrete { n } = env.action_space() else {
        return Err(RlError::UnsupportedActionSpace {
            action: "usize (imitation)",
            space: format!("{:?}", env.action_space()),
        }
        .into());
    };
    let (obs_len, rows) = (env.observation_len(), env.agent_rows());
    let mut demos = Demonstrations::new(obs_len, n);
    let mut obs = vec![0.0; rows * obs_len];
    let mut mask = vec![true; rows * n];
    let (mut labels, mut actions) = (vec![0; rows], vec![0; rows]);
    for seed in seeds {
        env.reset(seed, &mut obs).map_err(PpoError::env)?;
        if let Actor::RollIn { agent, max_steps } = actor {
            let handover = rng.random_range(0..=max_steps);
            if roll_in(env, agent, handover, &mut obs, &mut mask, &mut actions, rng)? {
                // The learner finished the episode: nothing to demonstrate.
                continue;
            }
        }
        let (mut rewards, mut own) = (Vec::new(), vec![0.0; rows]);
        let mut episode = Demonstrations::new(obs_len, n);
        loop {
            env.action_mask(&mut mask).map_err(PpoError::env)?;
            teacher(env, &mut labels).map_err(PpoError::env)?;
            for r in 0..rows {
                let (row, allowed) = (
                    &obs[r * obs_len..(r + 1) * obs_len],
                    &mask[r * n..(r + 1) * n],
                );
                actions[r] = match actor {
                    Actor::Teacher | Actor::RollIn { .. } => labels[r],
                    Actor::Learner {
                        agent,
                        teacher_share,
                    } => {
                        if rng.random::<f64>() < teacher_share {
                            labels[r]
                        } else {
                            agent.act(row, allowed, true, rng)?
                        }
                    }
                };
                episode.push(row, allowed, labels[r], 0.0)?;
            }
            if step_rows(env, &actions, &mut obs, &mut rewards, &mut own)? {
                break;
            }
        }
        let mut ret = vec![0.0; rows];
        for (targets, r) in episode
            .returns
            .chunks_exact_mut(rows)
            .zip(rewards.chunks_exact(rows))
            .rev()
        {
            for ((target, ret), r) in targets.iter_mut().zip(&mut ret).zip(r) {
                *ret = r + gamma * *ret;
                *target = *ret as f32;
            }
        }
        demos.extend(&episode)?;
    }
    Ok(demos)
}

/// Steps `env` with one action per row, records each row's reward (its own
/// when the environment gives one, else the team's; `own` is scratch of one
/// per row), and says whether the episode ended.
fn step_rows<E: Environment<Action = usize>>(
    env: &mut E,
    actions: &[usize],
    obs: &mut [f32],
    rewards: &mut Vec<f64>,
    own: &mut [f64],
) -> Result<bool, PpoError> {
    let t = match actions {
        [action] => env.step(action, obs).map_err(PpoError::env)?,
        joint => env.step_joint(joint, obs).map_err(PpoError::env)?,
    };
    if env.agent_rewards(own).map_err(PpoError::env)? {
        rewards.extend_from_slice(own);
    } else {
        rewards.extend(std::iter::repeat_n(t.reward, own.len()));
    }
    Ok(t.done())
}

/// The learner's part of an [`Actor::RollIn`] episode: `steps` greedy steps
/// on every row; says whether the episode ended in them.
fn roll_in<E: Environment<Action = usize>>(
    env: &mut E,
    agent: &Agent<usize>,
    steps: usize,
    obs: &mut [f32],
    mask: &mut [bool],
    actions: &mut [usize],
    rng: &mut dyn RngCore,
) -> Result<bool, PpoError> {
    let (obs_len, n) = (env.observation_len(), mask.len() / actions.len());
    let (mut rewards, mut own) = (Vec::new(), vec![0.0; actions.len()]);
    for _ in 0..steps {
        env.action_mask(mask).map_err(PpoError::env)?;
        for (r, a) in actions.iter_mut().enumerate() {
            *a = agent.act(
                &obs[r * obs_len..(r + 1) * obs_len],
                &mask[r * n..(r + 1) * n],
                true,
                rng,
            )?;
        }
        if step_rows(env, actions, obs, &mut rewards, &mut own)? {
            return Ok(true);
        }
    }
    Ok(false)
}

/// What [`Ppo::imitate`](crate::Ppo::imitate) reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImitationStats {
    /// Mean `-log p(teacher's choice)` over the call's minibatches (all epochs).
    pub imitation_loss: f64,
    /// Mean value loss (`0.5 (V - target)^2`) over the same minibatches.
    pub value_loss: f64,
    /// Share of the demonstrations where the agent's greedy choice is the
    /// teacher's, after fitting.
    pub agreement: f64,
}

// Here rather than in `agent.rs`, so the agent does not import the module
// that imports it.
impl<A: PolicyAction> Agent<A> {
    /// Share of `demos` where the greedy choice (the most likely allowed
    /// option) is the teacher's.
    pub fn agreement(&self, demos: &Demonstrations) -> Result<f64, PpoError> {
        if demos.is_empty() {
            return Ok(f64::NAN);
        }
        let n = demos.choices;
        let obs = Tensor::from_slice(&demos.obs).view([demos.len() as i64, demos.obs_len as i64]);
        let (logits, _) = self.infer(&obs);
        let logits = Vec::<f32>::try_from(logits.flatten(0, -1))?;
        let width = self.head().logits_len();
        let mut agree = 0usize;
        for (r, &t) in demos.teacher.iter().enumerate() {
            let row = &logits[r * width..r * width + n];
            let forbidden = &demos.forbidden[r * n..(r + 1) * n];
            let best = (0..n)
                .filter(|&j| !forbidden[j])
                .max_by(|&a, &b| row[a].total_cmp(&row[b]).then(b.cmp(&a)));
            agree += usize::from(best == Some(t));
        }
        Ok(agree as f64 / demos.len() as f64)
    }
}

impl<E> Ppo<E>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    /// Fits the agent to a teacher's `demos` (behaviour cloning, or one DAgger
    /// round on aggregated data): `epochs` shuffled passes of `minibatch`
    /// states through the same gradient step as the PPO update, with the loss
    /// `-log p(teacher's choice) + vf_coef 0.5 (V - return)^2` (no surrogate,
    /// no entropy bonus), global grad-norm clipping and Adam at `learning_rate`
    /// (the run's Adam state carries on into PPO). The states are taken in a
    /// multiple of `minibatch` (the remainder, at random, sits out each call).
    /// Only for categorical heads (a `Discrete` action space).
    pub fn imitate(
        &mut self,
        demos: &Demonstrations,
        epochs: usize,
        minibatch: usize,
        learning_rate: f64,
    ) -> Result<ImitationStats, PpoError> {
        let value_coef = self.config.vf_coef;
        self.imitate_with_value_coef(demos, epochs, minibatch, learning_rate, value_coef)
    }

    /// [`imitate`](Self::imitate) with `value_coef` in place of the run's
    /// `vf_coef` (0: the value network is not fitted).
    pub fn imitate_with_value_coef(
        &mut self,
        demos: &Demonstrations,
        epochs: usize,
        minibatch: usize,
        learning_rate: f64,
        value_coef: f64,
    ) -> Result<ImitationStats, PpoError> {
        let head = self.agent.head();
        let ActionHead::Categorical { n } = head else {
            return Err(RlError::UnsupportedActionSpace {
                action: "imitation (a categorical head)",
                space: format!("{:?}", self.agent.shape().action_space),
            }
            .into());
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
            vf_coef: value_coef,
            ent_coef: 0.0,
            clip_vloss: false,
            imitation_coef: 1.0,
        };
        let schedule = Schedule {
            epochs,
            minibatch,
            norm_adv: false,
            target_kl: None,
            max_grad_norm: c.max_grad_norm,
            lr: learning_rate,
        };
        let update = epochs_of_minibatches(
            self.grad.as_mut(),
            &self.agent,
            &mut self.adam,
            &data,
            &mut self.rng,
            schedule,
            &coefs,
        )?;
        Ok(ImitationStats {
            imitation_loss: update.loss.imitation_loss,
            value_loss: update.loss.value_loss,
            agreement: self.agent.agreement(demos)?,
        })
    }
}
