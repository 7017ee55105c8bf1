//! The gym-like [`Environment`] trait, modelled on Gymnasium's `Env` API.

use serde::{Deserialize, Serialize};

use crate::RlError;

/// The structure of an environment's actions, so a learner can build a matching
/// policy head without knowing the environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ActionSpace {
    /// One choice out of `n` (Gymnasium's `Discrete(n)`).
    Discrete {
        /// Number of choices.
        n: usize,
    },
    /// One choice out of `choices`, plus a set of at most `max_chosen` distinct
    /// items out of `items` (the RIS-UAV action: a move and a schedule of at most
    /// `C` of `I` devices). Items the action mask rules out must not be chosen.
    ChoiceAndSubset {
        /// Number of choices of the first part (5 moves).
        choices: usize,
        /// Number of items the subset draws from (devices `I`).
        items: usize,
        /// Largest subset (channels `C`).
        max_chosen: usize,
    },
}

/// Where each subset item's features sit in the flat observation, for learners
/// that score items with one shared network (permutation-equivariant heads)
/// instead of one output per item.
///
/// Feature `f` of item `i` is `observation[feature_offsets[f] + i * stride_f]`
/// ([`entry`](Self::entry)), where `stride_f` is `feature_strides[f]`, or
/// `item_stride` for every feature when `feature_strides` is empty; `global`
/// lists the entries that describe no single item (for the RIS-UAV MDP: the
/// UAV position and the slot).
///
/// ```
/// use ris_uav_rl::ItemLayout;
///
/// // Two items of two features side by side (`a0 b0 a1 b1`), then a third
/// // feature stored feature-major (`c0 c1`), then one global entry.
/// let layout = ItemLayout {
///     items: 2,
///     feature_offsets: vec![0, 1, 4],
///     item_stride: 2,
///     feature_strides: vec![2, 2, 1],
///     global: vec![6],
/// };
/// assert_eq!(layout.entry(1, 0), 2);
/// assert_eq!(layout.entry(1, 2), 5);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ItemLayout {
    /// Number of items (devices).
    pub items: usize,
    /// Offset of each per-item feature's first item.
    pub feature_offsets: Vec<usize>,
    /// Distance between consecutive items' entries of one feature (of every
    /// feature, unless `feature_strides` says otherwise).
    pub item_stride: usize,
    /// Each feature's own distance between consecutive items' entries, one per
    /// entry of `feature_offsets`, for observations whose features are not all
    /// laid out alike; empty: `item_stride` for every feature.
    pub feature_strides: Vec<usize>,
    /// Indices of the global entries.
    pub global: Vec<usize>,
}

impl ItemLayout {
    /// The observation index of feature `feature` of item `item`.
    pub fn entry(&self, item: usize, feature: usize) -> usize {
        let stride = self.feature_strides.get(feature).copied();
        // Saturating: a huge offset or stride gives an entry past any
        // observation, which the checks refuse, rather than an overflow.
        let step = item.saturating_mul(stride.unwrap_or(self.item_stride));
        self.feature_offsets[feature].saturating_add(step)
    }
}

/// What one [`Environment::step`] returns besides the next observation.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<I> {
    /// Reward of this step.
    pub reward: f64,
    /// The episode reached a terminal state of the MDP (no bootstrapping past it).
    pub terminated: bool,
    /// The episode was cut short by a time limit outside the MDP (bootstrapping
    /// past it is correct).
    pub truncated: bool,
    /// Environment-specific details of the step.
    pub info: I,
}

impl<I> Transition<I> {
    /// Whether the episode is over either way.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A reinforcement-learning environment, in the shape of Gymnasium's `Env`.
///
/// Observations are flat `f32` vectors of [`observation_len`](Self::observation_len)
/// written into caller-owned buffers, so stepping allocates nothing. After an
/// episode ends (`terminated || truncated`), call [`reset`](Self::reset) before
/// stepping again; stepping a finished episode is an error
/// ([`RlError::EpisodeOver`]).
pub trait Environment {
    /// The environment's error: its own failures beside the protocol's
    /// ([`RlError`], which converts into it). An environment with no errors
    /// of its own uses `RlError` itself.
    type Error: std::error::Error + From<RlError> + Send + Sync + 'static;
    /// One action.
    type Action: Clone + Send + Sync;
    /// Per-step details ([`Transition::info`]).
    type Info: Clone + Send;

    /// Length of every observation vector (of each row, for an environment
    /// of several [`agent_rows`](Self::agent_rows)).
    fn observation_len(&self) -> usize;

    /// The structure of the actions.
    fn action_space(&self) -> ActionSpace;

    /// Starts a new episode drawn with `seed` and writes its first observation.
    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), Self::Error>;

    /// Applies `action`, writes the next observation and returns the transition.
    fn step(
        &mut self,
        action: &Self::Action,
        observation: &mut [f32],
    ) -> Result<Transition<Self::Info>, Self::Error>;

    /// How many agents act in each step (1, the default; a world of `U`
    /// UAVs has `U`).
    fn agents(&self) -> usize {
        1
    }

    /// How many rows of observation, mask and action one step has: one per
    /// agent that observes and acts for itself (a policy shared by the
    /// agents acts on each row), or 1 (the default) for an environment with
    /// one observation. With `r > 1` rows, [`reset`](Self::reset) and
    /// [`step_joint`](Self::step_joint) write `r` observations of
    /// [`observation_len`](Self::observation_len) one after another,
    /// [`action_mask`](Self::action_mask) writes `r` masks, and `step_joint`
    /// takes `r` actions (`r` is then [`agents`](Self::agents)).
    fn agent_rows(&self) -> usize {
        1
    }

    /// How many leading entries of an observation row a policy may read,
    /// when the rest is information for a centralised critic only (the
    /// global state a multi-agent learner trains its value on, MAPPO's);
    /// `None` (the default): the whole row.
    fn policy_inputs(&self) -> Option<usize> {
        None
    }

    /// Each agent row's own reward for the latest step, written into
    /// `rewards` (one per [`agent_rows`](Self::agent_rows)), for a learner
    /// that credits each agent with what it did rather than with the team's
    /// reward; returns `false` (the default, writing nothing) when the rows
    /// share the step's [`Transition::reward`].
    fn agent_rewards(&self, rewards: &mut [f64]) -> Result<bool, Self::Error> {
        let _ = rewards;
        Ok(false)
    }

    /// One step of all [`agents`](Self::agents) together, `actions[a]` for
    /// agent `a`: the joint step of a multi-agent world. The default, for
    /// one agent, is [`step`](Self::step) with the one action; another
    /// number of actions is [`RlError::ActionCount`].
    fn step_joint(
        &mut self,
        actions: &[Self::Action],
        observation: &mut [f32],
    ) -> Result<Transition<Self::Info>, Self::Error> {
        match actions {
            [action] => self.step(action, observation),
            _ => Err(RlError::ActionCount {
                got: actions.len(),
                expected: 1,
            }
            .into()),
        }
    }

    /// Writes which subset items can usefully be chosen now (`true` = allowed)
    /// into `mask`, of length `items` for [`ActionSpace::ChoiceAndSubset`]; for
    /// [`ActionSpace::Discrete`] `mask` has length `n` and marks allowed choices
    /// (times the [`agent_rows`](Self::agent_rows), row by row). The default
    /// allows everything.
    fn action_mask(&self, mask: &mut [bool]) -> Result<(), Self::Error> {
        mask.fill(true);
        Ok(())
    }

    /// How the observation splits into per-item and global features, if it does
    /// (see [`ItemLayout`]). The default says nothing.
    fn item_layout(&self) -> Option<ItemLayout> {
        None
    }

    /// The running episode's complete state as bytes, in a format of the
    /// environment's choosing, or `Ok(None)` if this environment cannot
    /// snapshot (the default).
    ///
    /// What it must hold: everything that the next [`step`](Self::step)s
    /// depend on and that a fresh environment built the same way does not
    /// already have (the episode's counters and random streams; the world, or
    /// what regenerates it), so that [`restore_state`](Self::restore_state) on
    /// such an environment continues the episode exactly: the same
    /// observations, rewards and infos, bit for bit. A learner's checkpoint
    /// holds these states, which is how a resumed training run equals one
    /// never interrupted; without them a resume restarts the episodes in
    /// flight (reproducible, not identical).
    ///
    /// ```
    /// use ris_uav_rl::{CartPole, Environment};
    ///
    /// let (mut env, mut obs) = (CartPole::new(), [0.0f32; 4]);
    /// env.reset(7, &mut obs)?;
    /// env.step(&1, &mut obs)?;
    /// let state = env.snapshot_state()?.expect("CartPole snapshots");
    /// let mut copy = CartPole::new();
    /// copy.restore_state(&state)?;
    /// let (mut a, mut b) = ([0.0f32; 4], [0.0f32; 4]);
    /// assert_eq!(env.step(&0, &mut a)?, copy.step(&0, &mut b)?);
    /// assert_eq!(a, b);
    /// # Ok::<(), ris_uav_rl::RlError>(())
    /// ```
    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, Self::Error> {
        Ok(None)
    }

    /// Puts back the episode state `state` written by
    /// [`snapshot_state`](Self::snapshot_state) of this environment or of one
    /// built the same way, and writes nothing else: the next
    /// [`step`](Self::step) continues the episode exactly. A state this
    /// environment cannot use (unreadable, of another kind of environment or
    /// another world) is an error and changes nothing. The default refuses
    /// with [`RlError::SnapshotUnsupported`].
    fn restore_state(&mut self, state: &[u8]) -> Result<(), Self::Error> {
        let _ = state;
        Err(RlError::SnapshotUnsupported.into())
    }
}

/// Checks that a caller's buffer has the length the environment needs
/// ([`RlError::BufferLength`] naming it otherwise).
///
/// ```
/// use ris_uav_rl::{RlError, check_len};
/// assert!(check_len("observation", 4, 4).is_ok());
/// assert!(matches!(
///     check_len("observation", 3, 4),
///     Err(RlError::BufferLength { name: "observation", expected: 4, got: 3 })
/// ));
/// ```
#[inline]
pub fn check_len(name: &'static str, got: usize, expected: usize) -> Result<(), RlError> {
    if got == expected {
        Ok(())
    } else {
        Err(RlError::BufferLength {
            name,
            expected,
            got,
        })
    }
}
