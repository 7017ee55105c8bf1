//! The PPO loss of an [`Agent`](crate::Agent) with MLP networks and a categorical
//! head, differentiated by hand: one forward pass that keeps the hidden
//! activations, the loss terms with their gradient with respect to the networks'
//! outputs, and backpropagation written straight into the optimiser's gradient
//! buffer ([`Mlp::backward_into`]).
//!
//! It computes the numbers autograd computes for the same loss (tested against
//! it) with a fifth of the libtorch calls and no graph: on networks this small an
//! update's time is otherwise mostly per-call overhead. The network's passes are
//! libtorch matrix products; the loss on its few hundred outputs is a plain loop
//! (cheaper than the two dozen libtorch calls it replaces). Other heads and
//! networks use autograd.
//!
//! The gradients, per sample `i` of a minibatch of `N`, with `r_i` the
//! probability ratio, `A_i` the (normalised) advantage and `p` the policy's
//! probabilities:
//! - clipped surrogate `-mean min(A r, A clip(r))`: `d/d logp_i = -A_i r_i / N`
//!   where the unclipped term is the smaller one, 0 where the clipped one is (its
//!   ratio is then outside the clip range, where `clip` is flat);
//! - `d logp_i / d logit_j = [j = a_i] - p_j`;
//! - entropy bonus `-c mean H`: `d/d logit_j = c p_j (ln p_j + H_i) / N`;
//! - value loss `vf 0.5 mean (v - R)^2`: `d/d v_i = vf (v_i - R_i) / N`; clipped
//!   (`max` with the loss of `V + clip(v - V)`), the same where the unclipped term
//!   is the larger one, else 0.

use tch::Tensor;

use crate::network::MlpGrads;
use crate::{Mlp, PpoError, Rollout};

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
}

/// A minibatch laid out for [`step`]: what stays fixed while the networks
/// change, so a minibatch covering the whole batch is prepared once per update.
#[derive(Debug)]
pub(crate) struct CategoricalBatch {
    obs: Tensor,
    choice: Vec<usize>,
    /// `[N, n]`, `true` = forbidden (`None`: nothing was).
    forbidden: Option<Vec<bool>>,
    logp: Vec<f32>,
    values: Vec<f32>,
    returns: Vec<f32>,
    /// Advantages (normalised if asked) divided by `N`: the mean folded in.
    adv_over_n: Vec<f64>,
    n: usize,
}

impl CategoricalBatch {
    /// The transitions `rows` of `rollout` (all of them, in order, for `None`)
    /// with their observations `obs` `[N, obs_len]`, for a policy of `n`
    /// logits; advantages normalised (mean 0, sample std 1) if `norm_adv`.
    pub fn new(
        rollout: &Rollout,
        rows: Option<&[i64]>,
        obs: Tensor,
        norm_adv: bool,
        n: usize,
    ) -> Result<Self, PpoError> {
        let all: Vec<usize>;
        let rows: Vec<usize> = match rows {
            Some(r) => r.iter().map(|&i| i as usize).collect(),
            None => {
                all = (0..rollout.len()).collect();
                all
            }
        };
        let pick = |v: &[f32]| rows.iter().map(|&i| v[i]).collect::<Vec<f32>>();
        let mut choice = Vec::with_capacity(rows.len());
        for &i in &rows {
            let c = rollout.choice[i];
            if !(0..n as i64).contains(&c) {
                return Err(PpoError::LengthMismatch {
                    field: "rollout choice",
                    got: c.max(0) as usize,
                    expected: n,
                });
            }
            choice.push(c as usize);
        }
        let forbidden = rollout.any_forbidden.then(|| {
            rows.iter()
                .flat_map(|&i| rollout.choice_forbidden[i * n..(i + 1) * n].iter().copied())
                .collect()
        });
        let len = rows.len() as f64;
        let adv = pick(&rollout.advantages);
        let (shift, scale) = if norm_adv {
            // As `(adv - mean) / (std + 1e-8)` with the sample std (CleanRL, SB3).
            let mean = adv.iter().map(|&a| f64::from(a)).sum::<f64>() / len;
            let var = adv
                .iter()
                .map(|&a| (f64::from(a) - mean).powi(2))
                .sum::<f64>()
                / (len - 1.0).max(1.0);
            (mean, 1.0 / (var.sqrt() + 1e-8))
        } else {
            (0.0, 1.0)
        };
        Ok(CategoricalBatch {
            obs,
            choice,
            forbidden,
            logp: pick(&rollout.logp),
            values: pick(&rollout.values),
            returns: pick(&rollout.returns),
            adv_over_n: adv
                .iter()
                .map(|&a| (f64::from(a) - shift) * scale / len)
                .collect(),
            n,
        })
    }

    /// Transitions in the minibatch.
    fn len(&self) -> usize {
        self.choice.len()
    }
}

/// Buffers [`step`] reuses between minibatches.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    out: Vec<f32>,
    d_out: Vec<f32>,
}

/// One minibatch of the loss and its gradient: writes the gradient of
/// `policy loss + vf_coef value loss - ent_coef entropy` into `grads` and
/// returns the minibatch's [policy loss, value loss, entropy, approximate KL,
/// clip fraction].
pub(crate) fn step(
    net: &Mlp,
    batch: &CategoricalBatch,
    c: &LossCoefs,
    scratch: &mut Scratch,
    grads: &MlpGrads,
) -> Result<[f64; 5], PpoError> {
    let (out_t, trace) = net.forward_traced(&batch.obs);
    let shape = out_t.size();
    let numel = shape.iter().product::<i64>() as usize;
    scratch.out.resize(numel, 0.0);
    out_t.f_copy_data(&mut scratch.out, numel)?;
    if scratch.d_out.len() != numel {
        // Entries outside the policy's logits and the value stay zero.
        scratch.d_out = vec![0.0; numel];
    }
    let stats = loss_gradient(&scratch.out, batch, c, &mut scratch.d_out);
    let d_out_t = Tensor::from_slice(&scratch.d_out).view(shape.as_slice());
    net.backward_into(&trace, &d_out_t, grads);
    Ok(stats)
}

/// The loss on the transposed outputs `out` (`[S, outputs, N]`, flat): writes
/// its gradient into `d_out` (same layout) and returns the statistics.
fn loss_gradient(out: &[f32], b: &CategoricalBatch, c: &LossCoefs, d_out: &mut [f32]) -> [f64; 5] {
    let (len, n) = (b.len(), b.n);
    let outputs = out.len() / (2 * len);
    let value_row = outputs * len;
    let (lo, hi) = (1.0 - c.clip, 1.0 + c.clip);
    let ent_scale = c.ent_coef / len as f64;
    let vf_scale = c.vf_coef / len as f64;
    let mut sums = [0.0f64; 6];
    let mut logp = vec![0.0f64; n];
    for i in 0..len {
        let allowed = |j: usize| b.forbidden.as_ref().is_none_or(|f| !f[i * n + j]);
        // Log-softmax over the allowed logits (forbidden ones have p = 0).
        let mut max = f64::NEG_INFINITY;
        for j in (0..n).filter(|&j| allowed(j)) {
            max = max.max(f64::from(out[j * len + i]));
        }
        let mut total = 0.0;
        for j in (0..n).filter(|&j| allowed(j)) {
            total += (f64::from(out[j * len + i]) - max).exp();
        }
        let lse = max + total.ln();
        let mut neg_entropy = 0.0;
        for (j, lp) in logp.iter_mut().enumerate() {
            *lp = if allowed(j) {
                f64::from(out[j * len + i]) - lse
            } else {
                f64::NEG_INFINITY
            };
            if allowed(j) {
                neg_entropy += lp.exp() * *lp;
            }
        }
        let log_ratio = logp[b.choice[i]] - f64::from(b.logp[i]);
        let ratio = log_ratio.exp();
        let clipped_ratio = ratio.clamp(lo, hi);
        let unclipped = b.adv_over_n[i] * ratio;
        let clipped = b.adv_over_n[i] * clipped_ratio;
        // -d loss / d logp: through the unclipped term where it is the smaller.
        let w = if unclipped <= clipped { unclipped } else { 0.0 };
        for (j, &lp) in logp.iter().enumerate() {
            let p = if allowed(j) { lp.exp() } else { 0.0 };
            let onehot = if j == b.choice[i] { 1.0 } else { 0.0 };
            let mut g = w * (p - onehot);
            if c.ent_coef != 0.0 && p > 0.0 {
                g += ent_scale * p * (lp - neg_entropy);
            }
            d_out[j * len + i] = g as f32;
        }
        let v = f64::from(out[value_row + i]);
        let d = v - f64::from(b.returns[i]);
        let (v_term, dv) = if c.clip_vloss {
            let old = f64::from(b.values[i]);
            let v_clipped = old + (v - old).clamp(-c.clip, c.clip);
            let dc = v_clipped - f64::from(b.returns[i]);
            // Through the unclipped term where it is the larger.
            if d * d >= dc * dc {
                (d * d, d)
            } else {
                (dc * dc, 0.0)
            }
        } else {
            (d * d, d)
        };
        d_out[value_row + i] = (vf_scale * dv) as f32;
        sums[0] += unclipped.min(clipped);
        sums[1] += v_term;
        sums[2] += neg_entropy;
        sums[3] += (ratio - 1.0) - log_ratio;
        sums[4] += f64::from(u8::from(clipped_ratio != ratio));
    }
    let len = len as f64;
    [
        -sums[0],
        0.5 * sums[1] / len,
        -sums[2] / len,
        sums[3] / len,
        sums[4] / len,
    ]
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use ris_uav_env::ActionSpace;
    use tch::Kind;

    use super::*;
    use crate::ppo::{autograd_loss, normalised};
    use crate::{Adam, Agent, AgentShape, PolicyArch};

    const N_ACTIONS: usize = 3;
    const OBS: usize = 5;

    fn agent(seed: u64) -> Agent<usize> {
        let shape = AgentShape {
            observation_len: OBS,
            action_space: ActionSpace::Discrete { n: N_ACTIONS },
            hidden: 16,
            hidden_layers: 2,
            arch: PolicyArch::Mlp,
            item_hidden: 16,
            item_layout: None,
        };
        let agent = Agent::new(shape, seed).unwrap();
        // Non-zero biases and a policy far from uniform, so every term matters.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        tch::no_grad(|| {
            for (name, mut t) in agent.var_store().variables() {
                let noise: Vec<f32> = (0..t.numel())
                    .map(|_| rng.random_range(-0.5..0.5))
                    .collect();
                let noise = Tensor::from_slice(&noise).view(t.size().as_slice());
                if name.ends_with("bias") {
                    t.copy_(&noise);
                } else {
                    let _ = t.g_add_(&noise);
                }
            }
        });
        agent
    }

    /// A rollout of 32 transitions with some actions forbidden, rollout
    /// log-probabilities and values away from the current ones (so ratios and
    /// value changes fall on both sides of the clip range), mixed-sign advantages.
    fn rollout(agent: &Agent<usize>, masked: bool) -> Rollout {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let head = agent.head();
        let mut r = Rollout::new(4, 8, OBS, &head);
        for x in &mut r.obs {
            *x = rng.random_range(-2.0..2.0);
        }
        let obs = Tensor::from_slice(&r.obs).view([32, OBS as i64]);
        let (logits, values) = agent.infer(&obs);
        let logits = Vec::<f32>::try_from(logits.view([-1])).unwrap();
        let values = Vec::<f32>::try_from(values).unwrap();
        for i in 0..32 {
            let choice = rng.random_range(0..N_ACTIONS);
            let forbidden = &mut r.choice_forbidden[i * N_ACTIONS..(i + 1) * N_ACTIONS];
            if masked {
                for (j, f) in forbidden.iter_mut().enumerate() {
                    *f = j != choice && rng.random_bool(0.4);
                }
            }
            let row = &logits[i * N_ACTIONS..(i + 1) * N_ACTIONS];
            let lse = row
                .iter()
                .zip(forbidden.iter())
                .filter(|(_, f)| !**f)
                .map(|(l, _)| f64::from(*l).exp())
                .sum::<f64>()
                .ln();
            r.choice[i] = choice as i64;
            r.logp[i] = (f64::from(row[choice]) - lse + rng.random_range(-0.4..0.4)) as f32;
            r.values[i] = values[i] + rng.random_range(-0.5..0.5);
            r.returns[i] = rng.random_range(-2.0..2.0);
            r.advantages[i] = rng.random_range(-1.5..1.5);
        }
        r.any_forbidden = masked;
        r
    }

    fn grads_of(agent: &Agent<usize>) -> HashMap<String, Tensor> {
        agent
            .var_store()
            .variables()
            .into_iter()
            .map(|(name, t)| (name, t.grad()))
            .collect()
    }

    /// The analytic loss's statistics and gradients equal autograd's for the same
    /// loss, over value clipping, entropy bonus, advantage normalisation, masks
    /// and minibatches drawn out of order.
    #[test]
    fn analytic_gradients_equal_autograd() {
        let reference = agent(3);
        let mut fast = agent(3);
        fast.var_store_mut().copy(reference.var_store()).unwrap();
        let mut adam = Adam::new(fast.var_store(), 0.9, 0.999, 1e-8);
        let grads = fast.mlp_grads(adam.gradient_slots()).unwrap();
        let slots: HashMap<String, Tensor> = adam.gradient_slots().into_iter().collect();
        let (net, n) = fast.analytic().unwrap();
        let mut scratch = Scratch::default();
        let mut cases = 0;
        for masked in [false, true] {
            let r = rollout(&reference, masked);
            let all = r.tensors(&reference.head());
            for (clip_vloss, ent_coef, norm_adv, rows) in [
                (false, 0.0, false, None),
                (true, 0.0, true, None),
                (false, 0.05, true, Some(vec![5i64, 0, 31, 7, 12, 3, 30, 21])),
                (true, 0.01, false, Some(vec![9i64, 2, 17, 25, 1, 28, 14, 6])),
            ] {
                let coefs = LossCoefs {
                    clip: 0.2,
                    vf_coef: 0.7,
                    ent_coef,
                    clip_vloss,
                };
                let m = match &rows {
                    Some(rows) => all.select(&Tensor::from_slice(rows)),
                    None => all.select(&Tensor::arange(32, (Kind::Int64, tch::Device::Cpu))),
                };
                let adv = if norm_adv {
                    normalised(&m.advantages)
                } else {
                    m.advantages.shallow_clone()
                };
                for (_, t) in reference.var_store().variables() {
                    t.grad().defined().then(|| t.grad().zero_());
                }
                let (loss, expected) = autograd_loss(&reference, &m, &adv, &coefs);
                loss.backward();
                let expected = Vec::<f64>::try_from(expected.to_kind(Kind::Double)).unwrap();
                let batch = CategoricalBatch::new(
                    &r,
                    rows.as_deref(),
                    m.obs.shallow_clone(),
                    norm_adv,
                    n as usize,
                )
                .unwrap();
                let stats = step(net, &batch, &coefs, &mut scratch, &grads).unwrap();
                let case = format!(
                    "masked {masked}, clip_vloss {clip_vloss}, ent {ent_coef}, norm {norm_adv}, rows {rows:?}"
                );
                for (k, (got, want)) in stats.iter().zip(&expected).enumerate() {
                    assert!(
                        (got - want).abs() < 1e-5,
                        "{case}: statistic {k}: {got} vs {want}"
                    );
                }
                // Some ratios are clipped (else the clipped branch goes untested).
                assert!(
                    stats[4] > 0.1 && stats[4] < 0.9,
                    "{case}: clip fraction {}",
                    stats[4]
                );
                for (name, want) in grads_of(&reference) {
                    let got = &slots[&name];
                    let scale = want.abs().max().double_value(&[]).max(1e-3);
                    let diff = (got - &want).abs().max().double_value(&[]);
                    assert!(
                        diff < 1e-5 * scale.max(1.0),
                        "{case}: `{name}` differs by {diff} (scale {scale})"
                    );
                    assert!(scale > 1e-3, "{case}: `{name}` has no gradient");
                }
                cases += 1;
            }
        }
        assert_eq!(cases, 8);
    }

    /// A choice outside the policy's range is an error, not a panic.
    #[test]
    fn out_of_range_choices_are_refused() {
        let a = agent(1);
        let mut r = rollout(&a, false);
        r.choice[4] = 7;
        let obs = Tensor::zeros([32, OBS as i64], (Kind::Float, tch::Device::Cpu));
        let err = CategoricalBatch::new(&r, None, obs, true, N_ACTIONS).unwrap_err();
        assert!(err.to_string().contains("rollout choice"), "{err}");
    }
}
