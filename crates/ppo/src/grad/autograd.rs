//! The PPO loss written with libtorch tensor operations and differentiated by
//! autograd ([`Gradients::Autograd`](crate::Gradients)): the reference that the
//! hand-differentiated loss of [`super::analytic`] is tested against.

use tch::{Kind, Tensor};

use super::path::{GradientPath, LossCoefs, LossStats};
use ris_uav_rl::PolicyAction;

use crate::{Adam, Agent, PpoError, Rollout, RolloutTensors};

/// The autograd path's view of the rollout being learned from.
#[derive(Debug, Default)]
pub(crate) struct Autograd {
    /// The whole rollout as tensors.
    all: Option<RolloutTensors>,
    /// Whether advantages are normalised per minibatch.
    norm_adv: bool,
    /// The normalised advantages of the whole rollout, when one minibatch
    /// covers it (every epoch then sees the same ones).
    whole_adv: Option<Tensor>,
}

impl<A: PolicyAction> GradientPath<A> for Autograd {
    fn infer(
        &mut self,
        agent: &Agent<A>,
        obs: &[f32],
        logits: &mut [f32],
        values: &mut [f32],
    ) -> Result<(), PpoError> {
        let x = Tensor::from_slice(obs).view([values.len() as i64, -1]);
        let (l, v) = agent.infer(&x);
        l.f_copy_data(logits, logits.len())?;
        v.f_copy_data(values, values.len())?;
        Ok(())
    }

    fn prepare(
        &mut self,
        agent: &Agent<A>,
        rollout: &Rollout,
        minibatch: usize,
        norm_adv: bool,
    ) -> Result<(), PpoError> {
        let all = rollout.tensors(&agent.head());
        self.whole_adv =
            (norm_adv && minibatch == rollout.len()).then(|| normalised(&all.advantages));
        self.all = Some(all);
        self.norm_adv = norm_adv;
        Ok(())
    }

    fn minibatch(
        &mut self,
        agent: &Agent<A>,
        adam: &mut Adam,
        rollout: &Rollout,
        rows: &[i64],
        coefs: &LossCoefs,
    ) -> Result<LossStats, PpoError> {
        let all = self
            .all
            .get_or_insert_with(|| rollout.tensors(&agent.head()));
        // One minibatch covering the batch needs no gather: the losses are
        // means, invariant to the order.
        let selected;
        let m = if rows.len() == rollout.len() {
            &*all
        } else {
            selected = all.select(&Tensor::from_slice(rows));
            &selected
        };
        let adv = match &self.whole_adv {
            Some(adv) => adv.shallow_clone(),
            None if self.norm_adv => normalised(&m.advantages),
            None => m.advantages.shallow_clone(),
        };
        let (loss, stats) = loss(agent, m, &adv, coefs);
        adam.zero_grad();
        loss.backward();
        let stats = Vec::<f64>::try_from(stats.to_kind(Kind::Double))?;
        Ok(LossStats::from_array(std::array::from_fn(|k| {
            stats.get(k).copied().unwrap_or(f64::NAN)
        })))
    }
}

/// The PPO loss of minibatch `m` with advantages `adv` through autograd, and its
/// terms [policy loss, value loss, entropy, approx KL, clip fraction, imitation
/// loss] (detached, in [`LossStats`]'s order).
pub(crate) fn loss<A: PolicyAction>(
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
