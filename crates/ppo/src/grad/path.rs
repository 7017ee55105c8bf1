//! What the gradient paths share and the algorithm calls: the loss's
//! coefficients and terms, and the [`GradientPath`] trait (in a module of its
//! own, below both the paths and [`super`], which picks one).

use ris_uav_rl::PolicyAction;

use crate::{Adam, Agent, PpoError, Rollout};

/// The loss's coefficients for one update.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LossCoefs {
    /// Clip range of the ratio (and of the value change, if `clip_vloss`).
    pub clip: f64,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Whether the value loss is clipped.
    pub clip_vloss: bool,
    /// Weight of the imitation (cross-entropy) term on the teacher's choices.
    pub imitation_coef: f64,
}

/// The loss's terms on a minibatch, or their means over an update.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct LossStats {
    /// Clipped surrogate `mean max(-A r, -A clip(r))`.
    pub policy_loss: f64,
    /// `0.5 mean (V - R)^2`, clipped if configured.
    pub value_loss: f64,
    /// Mean entropy of the action distribution.
    pub entropy: f64,
    /// Approximate KL `mean (r - 1) - ln r`.
    pub approx_kl: f64,
    /// Share of ratios outside the clip range.
    pub clip_fraction: f64,
    /// `mean -log p(teacher's choice)` (0 where there is no teacher).
    pub imitation_loss: f64,
}

impl LossStats {
    /// The statistics in a fixed order, the one of [`from_array`](Self::from_array).
    pub(super) fn to_array(self) -> [f64; 6] {
        [
            self.policy_loss,
            self.value_loss,
            self.entropy,
            self.approx_kl,
            self.clip_fraction,
            self.imitation_loss,
        ]
    }

    /// The statistics from the order of [`to_array`](Self::to_array).
    pub(super) fn from_array(a: [f64; 6]) -> Self {
        let [
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clip_fraction,
            imitation_loss,
        ] = a;
        LossStats {
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clip_fraction,
            imitation_loss,
        }
    }

    /// Adds `other` term by term.
    pub fn add(&mut self, other: &LossStats) {
        let mut sum = self.to_array();
        for (s, x) in sum.iter_mut().zip(other.to_array()) {
            *s += x;
        }
        *self = Self::from_array(sum);
    }

    /// Every term divided by `count` (at least 1): the mean of `count` added
    /// minibatches.
    pub fn mean_of(self, count: u32) -> Self {
        Self::from_array(self.to_array().map(|s| s / f64::from(count.max(1))))
    }
}

/// One way of computing the loss's gradient (see the module docs).
pub(crate) trait GradientPath<A: PolicyAction>: Send {
    /// Policy logits (`[B, logits_len]`) and values (`[B]`) of the observations
    /// `obs` (`[B, obs_len]`, flat) into `logits` and `values`, through the
    /// function this path differentiates, so a rollout acts with the policy the
    /// update improves.
    fn infer(
        &mut self,
        agent: &Agent<A>,
        obs: &[f32],
        logits: &mut [f32],
        values: &mut [f32],
    ) -> Result<(), PpoError>;

    /// Lays `rollout` out for the minibatches of `minibatch` transitions of one
    /// update, advantages normalised per minibatch if `norm_adv`; forgets the
    /// previous rollout's layout.
    fn prepare(
        &mut self,
        agent: &Agent<A>,
        rollout: &Rollout,
        minibatch: usize,
        norm_adv: bool,
    ) -> Result<(), PpoError>;

    /// The loss `coefs` on the transitions `rows` of the prepared `rollout`:
    /// writes its gradient into `adam`'s gradient buffer (replacing what was
    /// there) and returns its terms.
    fn minibatch(
        &mut self,
        agent: &Agent<A>,
        adam: &mut Adam,
        rollout: &Rollout,
        rows: &[i64],
        coefs: &LossCoefs,
    ) -> Result<LossStats, PpoError>;
}
