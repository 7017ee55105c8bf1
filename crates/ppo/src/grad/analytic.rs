//! The PPO loss differentiated by hand: one graph-free forward pass of the
//! agent's network that keeps what its backward pass needs
//! ([`Network::forward_traced`]), the loss terms and their gradient with
//! respect to the network's logits and values, and the network's
//! backpropagation written straight into the optimiser's gradient buffer
//! ([`Network::backward`]). [`Gradients::Analytic`](crate::Gradients), the
//! default; [`super::autograd`] is the reference.
//!
//! It computes the loss autograd computes (tested against it, for both
//! networks, both heads, masks, value clipping and the entropy bonus) with a
//! fraction of the libtorch calls and no graph: on networks this small an
//! update's time is otherwise mostly per-call overhead. The network's passes are
//! libtorch matrix products; the loss on its outputs is a plain loop over the
//! samples (cheaper than the dozens of libtorch calls it replaces), through the
//! scalar distribution math of [`crate::distribution`], which sampling uses too.
//!
//! The gradients, per sample `i` of a minibatch of `N`, with `r_i` the
//! probability ratio, `A_i` the (normalised) advantage:
//! - clipped surrogate `-mean min(A r, A clip(r))`: `d/d logp_i = -A_i r_i / N`
//!   where the unclipped term is the smaller one, 0 where the clipped one is (its
//!   ratio is then outside the clip range, where `clip` is flat);
//! - a categorical `p = softmax(l)` over the allowed logits:
//!   `d logp / d l_j = [j = a] - p_j`; its entropy `H`: `dH / d l_j = -p_j (ln p_j + H)`;
//! - the Plackett-Luce schedule: the sum of those over its draws, each a
//!   categorical over the items still allowed;
//! - entropy bonus `-c mean H`, value loss `vf 0.5 mean (v - R)^2`:
//!   `d/d v_i = vf (v_i - R_i) / N`; clipped (`max` with the loss of
//!   `V + clip(v - V)`), the same where the unclipped term is the larger one, else 0;
//! - imitation `c_im mean(-log p(t_i))` of a teacher's choice `t_i` (samples
//!   without a teacher contribute 0): `d/d l_j = c_im (p_j - [j = t_i]) / N`
//!   on the choice's logits.
//!
//! From the logits and values on, each network differentiates itself (the item
//! scorer's pooling included, see its [`Network`] implementation).

use ris_uav_rl::PolicyAction;
use tch::Tensor;

use super::path::{GradientPath, LossCoefs, LossStats};
use crate::distribution::ActionScore;
use crate::net::{Network, Outputs, ParamGrads};
use crate::{ActionHead, Adam, Agent, PpoError, Rollout};

/// The analytic path: the network's gradient views into the optimiser's
/// buffer, the rollout's layout and the buffers reused between minibatches.
#[derive(Debug)]
pub(crate) struct Analytic {
    grads: ParamGrads,
    scratch: Scratch,
    /// `[B, obs_len]` observations of the prepared rollout.
    obs: Option<Tensor>,
    /// Whether advantages are normalised per minibatch.
    norm_adv: bool,
    /// The prepared rollout laid out whole, when one minibatch covers it.
    whole: Option<Batch>,
}

impl Analytic {
    /// The path for `agent`, whose variables `adam` optimises (from then on
    /// Adam reads the gradients this path writes, see
    /// [`Adam::gradient_slots`]).
    pub fn new<A: PolicyAction>(agent: &Agent<A>, adam: &mut Adam) -> Result<Self, PpoError> {
        Ok(Analytic {
            grads: ParamGrads::bind(agent.network(), adam)?,
            scratch: Scratch::default(),
            obs: None,
            norm_adv: false,
            whole: None,
        })
    }
}

impl<A: PolicyAction> GradientPath<A> for Analytic {
    fn infer(
        &mut self,
        agent: &Agent<A>,
        obs: &[f32],
        logits: &mut [f32],
        values: &mut [f32],
    ) -> Result<(), PpoError> {
        let x = Tensor::from_slice(obs).view([values.len() as i64, -1]);
        infer_into(
            agent.network(),
            agent.head(),
            &x,
            logits,
            values,
            &mut self.scratch,
        )
    }

    fn prepare(
        &mut self,
        agent: &Agent<A>,
        rollout: &Rollout,
        minibatch: usize,
        norm_adv: bool,
    ) -> Result<(), PpoError> {
        let obs = observations(rollout);
        // With one minibatch per epoch, every epoch sees the same layout.
        self.whole = if minibatch == rollout.len() {
            let obs = obs.shallow_clone();
            Some(Batch::new(rollout, None, obs, norm_adv, agent.head())?)
        } else {
            None
        };
        self.obs = Some(obs);
        self.norm_adv = norm_adv;
        Ok(())
    }

    fn minibatch(
        &mut self,
        agent: &Agent<A>,
        _adam: &mut Adam,
        rollout: &Rollout,
        rows: &[i64],
        coefs: &LossCoefs,
    ) -> Result<LossStats, PpoError> {
        let net = agent.network();
        if let Some(whole) = self.whole.as_ref().filter(|_| rows.len() == rollout.len()) {
            return step(net, whole, coefs, &mut self.scratch, &self.grads);
        }
        let all = self.obs.get_or_insert_with(|| observations(rollout));
        let obs = all.index_select(0, &Tensor::from_slice(rows));
        let batch = Batch::new(rollout, Some(rows), obs, self.norm_adv, agent.head())?;
        step(net, &batch, coefs, &mut self.scratch, &self.grads)
    }
}

/// The rollout's observations as one `[B, obs_len]` tensor.
fn observations(rollout: &Rollout) -> Tensor {
    Tensor::from_slice(&rollout.obs).view([rollout.len() as i64, -1])
}

/// A minibatch laid out for [`step`]: what stays fixed while the networks
/// change, so a minibatch covering the whole batch is prepared once per update.
#[derive(Debug)]
pub(crate) struct Batch {
    obs: Tensor,
    /// Options of the choice (`n` of a categorical head).
    choices: usize,
    /// Items of the schedule (0 for a categorical head).
    items: usize,
    choice: Vec<usize>,
    /// `[N, n]`, `true` = forbidden (categorical head; `None`: nothing was).
    choice_forbidden: Option<Vec<bool>>,
    /// The items drawn, in draw order, sample after sample (subset head).
    draws: Vec<usize>,
    /// Sample `i`'s draws are `draws[draw_start[i]..draw_start[i + 1]]`.
    draw_start: Vec<usize>,
    /// `[N, I]` items the first draw forbids (later draws also forbid the
    /// items drawn before them).
    first_forbidden: Vec<bool>,
    logp: Vec<f32>,
    values: Vec<f32>,
    returns: Vec<f32>,
    /// The teacher's choice per sample, if there is one.
    teacher: Vec<Option<usize>>,
    /// Advantages (normalised if asked) divided by `N`: the mean folded in.
    adv_over_n: Vec<f64>,
}

impl Batch {
    /// The transitions `rows` of `rollout` (all of them, in order, for `None`)
    /// with their observations `obs` `[N, obs_len]`, for `head`; advantages
    /// normalised (mean 0, sample std 1) if `norm_adv`.
    pub fn new(
        rollout: &Rollout,
        rows: Option<&[i64]>,
        obs: Tensor,
        norm_adv: bool,
        head: ActionHead,
    ) -> Result<Self, PpoError> {
        let rows: Vec<usize> = match rows {
            Some(r) => r.iter().map(|&i| i as usize).collect(),
            None => (0..rollout.len()).collect(),
        };
        let pick = |v: &[f32]| rows.iter().map(|&i| v[i]).collect::<Vec<f32>>();
        let (choices, items, k) = match head {
            ActionHead::Categorical { n } => (n, 0, 0),
            ActionHead::ChoiceAndSubset { choices, items, .. } => {
                (choices, items, head.max_drawn())
            }
        };
        let in_range = |part: &'static str, value: i64, n: usize| match usize::try_from(value) {
            Ok(index) if index < n => Ok(index),
            _ => Err(PpoError::BadSample {
                part,
                index: usize::try_from(value).unwrap_or(usize::MAX),
                n,
            }),
        };
        let mut choice = Vec::with_capacity(rows.len());
        let (mut draws, mut draw_start, mut first_forbidden) = (Vec::new(), vec![0], Vec::new());
        for &i in &rows {
            choice.push(in_range("choice", rollout.choice[i], choices)?);
            for j in i * k..(i + 1) * k {
                if rollout.drawn[j] > 0.0 {
                    draws.push(in_range("subset item", rollout.subset[j], items)?);
                }
            }
            draw_start.push(draws.len());
            if k > 0 {
                let at = i * k * items;
                first_forbidden.extend_from_slice(&rollout.subset_forbidden[at..at + items]);
            } else {
                // No draws: the schedule is empty whatever it would allow.
                first_forbidden.extend(std::iter::repeat_n(false, items));
            }
        }
        let choice_forbidden = (items == 0 && rollout.any_forbidden).then(|| {
            rows.iter()
                .flat_map(|&i| {
                    rollout.choice_forbidden[i * choices..(i + 1) * choices]
                        .iter()
                        .copied()
                })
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
        Ok(Batch {
            obs,
            choices,
            items,
            choice,
            choice_forbidden,
            draws,
            draw_start,
            first_forbidden,
            logp: pick(&rollout.logp),
            values: pick(&rollout.values),
            returns: pick(&rollout.returns),
            teacher: rows
                .iter()
                .map(|&i| {
                    usize::try_from(rollout.teacher[i])
                        .ok()
                        .filter(|&t| t < choices)
                })
                .collect(),
            adv_over_n: adv
                .iter()
                .map(|&a| (f64::from(a) - shift) * scale / len)
                .collect(),
        })
    }

    /// Transitions in the minibatch.
    fn len(&self) -> usize {
        self.choice.len()
    }
}

/// Buffers [`step`] and [`infer_into`] reuse between calls.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    out: Outputs,
    /// The loss's gradient with respect to the logits, laid out as `out.logits`.
    d_logits: Vec<f64>,
    /// The loss's gradient with respect to the values.
    d_values: Vec<f64>,
    score: ActionScore,
}

/// Checks the network gave `width` logits and one value per observation of a
/// batch of `len`.
fn check_outputs(out: &Outputs, width: usize, len: usize) -> Result<(), PpoError> {
    if out.logits.len() != width * len || out.values.len() != len {
        return Err(PpoError::LengthMismatch {
            field: "network outputs",
            got: out.logits.len(),
            expected: width * len,
        });
    }
    Ok(())
}

/// One minibatch of the loss and its gradient: writes the gradient of
/// `policy loss + vf_coef value loss - ent_coef entropy + imitation_coef
/// imitation loss` into `grads` and returns the minibatch's terms.
fn step(
    net: &dyn Network,
    batch: &Batch,
    c: &LossCoefs,
    scratch: &mut Scratch,
    grads: &ParamGrads,
) -> Result<LossStats, PpoError> {
    let trace = net.forward_traced(&batch.obs, &mut scratch.out)?;
    let (width, len) = (batch.choices + batch.items, batch.len());
    check_outputs(&scratch.out, width, len)?;
    let mut terms = Terms {
        b: batch,
        c,
        sums: [0.0; 6],
    };
    let s = &mut *scratch;
    s.d_logits.resize(width * len, 0.0);
    s.d_values.resize(len, 0.0);
    let samples = s.out.logits.chunks_exact(width).zip(&s.out.values);
    let grads_out = s.d_logits.chunks_exact_mut(width).zip(&mut s.d_values);
    for (i, ((logits, &v), (d_logits, dv))) in samples.zip(grads_out).enumerate() {
        *dv = terms.sample(i, logits, v, &mut s.score, d_logits);
    }
    net.backward(trace, &mut s.out, &s.d_logits, &s.d_values, grads);
    let n = len as f64;
    let s = terms.sums;
    Ok(LossStats {
        policy_loss: -s[0],
        value_loss: 0.5 * s[1] / n,
        entropy: -s[2] / n,
        approx_kl: s[3] / n,
        clip_fraction: s[4] / n,
        imitation_loss: s[5] / n,
    })
}

/// Logits `[B, logits_len]` and values `[B]` of observations `[B, obs_len]`
/// into `logits` and `values`, through the same graph-free pass [`step`]
/// differentiates: what a run with [`Gradients::Analytic`](crate::Gradients)
/// acts with, so its rollout and its update evaluate one function.
pub(crate) fn infer_into(
    net: &dyn Network,
    head: ActionHead,
    obs: &Tensor,
    logits: &mut [f32],
    values: &mut [f32],
    scratch: &mut Scratch,
) -> Result<(), PpoError> {
    let (width, len) = (head.logits_len(), values.len());
    if logits.len() != len * width {
        return Err(PpoError::LengthMismatch {
            field: "logits",
            got: logits.len(),
            expected: len * width,
        });
    }
    // Inference needs no trace: dropped at once.
    net.forward_traced(obs, &mut scratch.out)?;
    check_outputs(&scratch.out, width, len)?;
    for (l, &x) in logits.iter_mut().zip(&scratch.out.logits) {
        *l = x as f32;
    }
    for (v, &x) in values.iter_mut().zip(&scratch.out.values) {
        *v = x as f32;
    }
    Ok(())
}

/// The PPO loss terms of one sample at a time, summing the statistics.
struct Terms<'a> {
    b: &'a Batch,
    c: &'a LossCoefs,
    /// Sums of [min(A r, A clip r) / N, value term, -entropy, (r - 1) - ln r,
    /// clipped or not, -log p(teacher's choice)].
    sums: [f64; 6],
}

impl Terms<'_> {
    /// Sample `i` with head logits `logits` and value `v`: writes d loss / d logit
    /// into `d_logits` and returns d loss / d v.
    fn sample(
        &mut self,
        i: usize,
        logits: &[f64],
        v: f64,
        score: &mut ActionScore,
        d_logits: &mut [f64],
    ) -> f64 {
        let (b, c) = (self.b, self.c);
        let n = b.len() as f64;
        let choices = b.choices;
        let (choice_logits, scores) = logits.split_at(choices);
        let forbidden = b
            .choice_forbidden
            .as_ref()
            .map(|f| &f[i * choices..(i + 1) * choices]);
        let mut logp = score.score_choice(
            choice_logits,
            |j| forbidden.is_some_and(|f| f[j]),
            b.choice[i],
        );
        let draws = &b.draws[b.draw_start[i]..b.draw_start[i + 1]];
        if b.items > 0 {
            let first = &b.first_forbidden[i * b.items..(i + 1) * b.items];
            logp = score.score_schedule(scores, |j| first[j], draws, logp);
        }
        let log_ratio = logp - f64::from(b.logp[i]);
        let ratio = log_ratio.exp();
        let clipped_ratio = ratio.clamp(1.0 - c.clip, 1.0 + c.clip);
        let unclipped = b.adv_over_n[i] * ratio;
        let clipped = b.adv_over_n[i] * clipped_ratio;
        // -d loss / d logp: through the unclipped term where it is the smaller.
        let w = if unclipped <= clipped { unclipped } else { 0.0 };
        // d loss / d l = -w d logp / d l - (ent_coef / N) dH / d l.
        let w_entropy = -c.ent_coef / n;
        let (d_choice, d_items) = d_logits.split_at_mut(choices);
        score.choice_gradient(-w, w_entropy, d_choice);
        // Cross-entropy of the teacher's choice (skipped if the mask forbids it);
        // reported whenever there is a teacher, differentiated when weighted.
        if let Some(t) = b.teacher[i].filter(|&t| score.choice_prob(t) > 0.0) {
            self.sums[5] -= score.choice_log_prob(t);
            if c.imitation_coef != 0.0 {
                score.add_cross_entropy_gradient(t, c.imitation_coef / n, d_choice);
            }
        }
        score.schedule_gradient(scores, -w, w_entropy, d_items);
        let d = v - f64::from(b.returns[i]);
        let (v_term, dv) = if c.clip_vloss {
            let old = f64::from(b.values[i]);
            let dc = old + (v - old).clamp(-c.clip, c.clip) - f64::from(b.returns[i]);
            // Through the unclipped term where it is the larger.
            if d * d >= dc * dc {
                (d * d, d)
            } else {
                (dc * dc, 0.0)
            }
        } else {
            (d * d, d)
        };
        self.sums[0] += unclipped.min(clipped);
        self.sums[1] += v_term;
        self.sums[2] -= score.entropy();
        self.sums[3] += (ratio - 1.0) - log_ratio;
        self.sums[4] += f64::from(u8::from(clipped_ratio != ratio));
        c.vf_coef / n * dv
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use ris_uav_rl::ActionSpace;
    use tch::Kind;

    use super::*;
    use crate::grad::autograd::{loss as autograd_loss, normalised};
    use crate::{AgentShape, LayoutRecord, PolicyArch, Sample};

    const ITEMS: usize = 6;

    /// A choice and a subset, as sampled: the action of the subset shapes.
    #[derive(Debug, Clone)]
    struct Subset {
        choice: usize,
        items: Vec<usize>,
    }

    impl PolicyAction for Subset {
        fn initial(space: &ActionSpace) -> Result<Self, ris_uav_rl::RlError> {
            match space {
                ActionSpace::ChoiceAndSubset { .. } => Ok(Subset {
                    choice: 0,
                    items: Vec::new(),
                }),
                other => Err(ris_uav_rl::RlError::UnsupportedActionSpace {
                    action: "Subset",
                    space: format!("{other:?}"),
                }),
            }
        }

        fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), ris_uav_rl::RlError> {
            self.choice = choice;
            self.items.clear();
            self.items.extend_from_slice(subset);
            Ok(())
        }
    }

    /// The MLP on a 3-way categorical, the MLP on a choice-and-subset action
    /// (5 moves, 6 items, up to 3 drawn; observation: 2 features per item, 2
    /// globals), the item scorer on the same, the categorical MLP with its
    /// policy on the first 3 of 5 entries (a centralised critic's layout), and
    /// the item scorer on a 5-way categorical (features of mixed strides).
    fn shapes() -> Vec<AgentShape> {
        let subset = ActionSpace::ChoiceAndSubset {
            choices: 5,
            items: ITEMS,
            max_chosen: 3,
        };
        let obs = 2 * ITEMS + 2;
        let base = AgentShape {
            observation_len: 5,
            action_space: ActionSpace::Discrete { n: 3 },
            hidden: 16,
            hidden_layers: 2,
            arch: PolicyArch::Mlp,
            item_hidden: 8,
            item_layout: None,
            policy_inputs: None,
        };
        vec![
            base.clone(),
            AgentShape {
                observation_len: obs,
                action_space: subset,
                ..base.clone()
            },
            AgentShape {
                observation_len: obs,
                action_space: subset,
                arch: PolicyArch::ItemScorer,
                item_layout: Some(LayoutRecord {
                    items: ITEMS,
                    feature_offsets: vec![1, 1 + ITEMS],
                    item_stride: 1,
                    feature_strides: Vec::new(),
                    global: vec![0, 1 + 2 * ITEMS],
                }),
                ..base.clone()
            },
            // A policy on the first 3 entries beside a value on all 5.
            AgentShape {
                policy_inputs: Some(3),
                ..base.clone()
            },
            // The item scorer choosing one of 5 moves from its items, two
            // features interleaved item by item and a third stored apart:
            // [g0, a0 b0 .. a5 b5, c0 .. c5, g1].
            AgentShape {
                observation_len: 3 * ITEMS + 2,
                action_space: ActionSpace::Discrete { n: 5 },
                arch: PolicyArch::ItemScorer,
                item_layout: Some(LayoutRecord {
                    items: ITEMS,
                    feature_offsets: vec![1, 2, 1 + 2 * ITEMS],
                    item_stride: 2,
                    feature_strides: vec![2, 2, 1],
                    global: vec![0, 1 + 3 * ITEMS],
                }),
                ..base
            },
        ]
    }

    fn agent<A: ris_uav_rl::PolicyAction>(shape: &AgentShape, seed: u64) -> Agent<A> {
        let agent = Agent::new(shape.clone(), seed).unwrap();
        // Non-zero biases and outputs far from the near-uniform init, so every
        // term of the loss matters.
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
                    let _ = t.g_add_(&(noise * 2.0));
                }
            }
        });
        agent
    }

    /// A rollout of 32 transitions sampled from the agent's own head under random
    /// masks, with rollout log-probabilities and values moved away from the
    /// current ones (so ratios and value changes fall on both sides of the clip
    /// range) and mixed-sign advantages.
    fn rollout<A: ris_uav_rl::PolicyAction>(agent: &Agent<A>, masked: bool) -> Rollout {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let head = agent.head();
        let obs_len = agent.shape().observation_len;
        let mut r = Rollout::new(4, 8, obs_len, &head);
        for x in &mut r.obs {
            *x = rng.random_range(-2.0..2.0);
        }
        let obs = Tensor::from_slice(&r.obs).view([32, obs_len as i64]);
        let (logits, values) = agent.infer(&obs);
        let logits = Vec::<f32>::try_from(logits.view([-1])).unwrap();
        let values = Vec::<f32>::try_from(values).unwrap();
        let (width, items, k) = (head.logits_len(), head.mask_len(), head.max_drawn());
        let mut sample = Sample::default();
        for i in 0..32 {
            let mask: Vec<bool> = (0..items)
                .map(|_| !masked || rng.random_bool(0.7))
                .collect();
            let mut mask = mask;
            mask[rng.random_range(0..items)] = true;
            let row = &logits[i * width..(i + 1) * width];
            let lp = head
                .sample(row, &mask, false, &mut rng, &mut sample)
                .unwrap();
            r.choice[i] = sample.choice as i64;
            if k == 0 {
                for (f, &m) in r.choice_forbidden[i * items..(i + 1) * items]
                    .iter_mut()
                    .zip(&mask)
                {
                    *f = !m;
                }
            }
            head.write_subset_row(
                &mask,
                &sample,
                &mut r.subset[i * k..(i + 1) * k],
                &mut r.drawn[i * k..(i + 1) * k],
                &mut r.subset_forbidden[i * k * items..(i + 1) * k * items],
            );
            r.logp[i] = (lp + rng.random_range(-0.4..0.4)) as f32;
            r.values[i] = values[i] + rng.random_range(-0.5..0.5);
            r.returns[i] = rng.random_range(-2.0..2.0);
            r.advantages[i] = rng.random_range(-1.5..1.5);
            // A teacher's choice (allowed by the mask) on most samples.
            let choices = match head {
                ActionHead::Categorical { n } => n,
                ActionHead::ChoiceAndSubset { choices, .. } => choices,
            };
            r.teacher[i] = if rng.random_bool(0.8) {
                let allowed: Vec<usize> = (0..choices).filter(|&j| k > 0 || mask[j]).collect();
                allowed[rng.random_range(0..allowed.len())] as i64
            } else {
                -1
            };
        }
        r.any_forbidden = masked;
        r
    }

    fn grads_of<A: ris_uav_rl::PolicyAction>(agent: &Agent<A>) -> HashMap<String, Tensor> {
        agent
            .var_store()
            .variables()
            .into_iter()
            .map(|(name, t)| (name, t.grad()))
            .collect()
    }

    /// The analytic loss's statistics and gradients equal autograd's for the same
    /// loss, for every network and head, over value clipping, entropy bonus,
    /// advantage normalisation, masks and minibatches drawn out of order.
    fn analytic_equals_autograd<A: ris_uav_rl::PolicyAction>(shape: &AgentShape) {
        let reference = agent::<A>(shape, 3);
        let mut fast = agent::<A>(shape, 3);
        fast.var_store_mut().copy(reference.var_store()).unwrap();
        let mut adam = Adam::new(fast.var_store(), 0.9, 0.999, 1e-8);
        let grads = Analytic::new(&fast, &mut adam).unwrap().grads;
        let slots: HashMap<String, Tensor> = adam.gradients_by_name().into_iter().collect();
        let mut scratch = Scratch::default();
        for masked in [false, true] {
            let r = rollout(&reference, masked);
            let all = r.tensors(&reference.head());
            for (clip_vloss, ent_coef, norm_adv, imitation_coef, rows) in [
                (false, 0.0, false, 0.0, None),
                (true, 0.0, true, 0.8, None),
                (
                    false,
                    0.05,
                    true,
                    0.3,
                    Some(vec![5i64, 0, 31, 7, 12, 3, 30, 21]),
                ),
                (
                    true,
                    0.01,
                    false,
                    0.0,
                    Some(vec![9i64, 2, 17, 25, 1, 28, 14, 6]),
                ),
            ] {
                let coefs = LossCoefs {
                    clip: 0.2,
                    vf_coef: 0.7,
                    ent_coef,
                    clip_vloss,
                    imitation_coef,
                };
                let index = match &rows {
                    Some(rows) => Tensor::from_slice(rows),
                    None => Tensor::arange(32, (Kind::Int64, tch::Device::Cpu)),
                };
                let m = all.select(&index);
                let adv = if norm_adv {
                    normalised(&m.advantages)
                } else {
                    m.advantages.shallow_clone()
                };
                for (_, t) in reference.var_store().variables() {
                    if t.grad().defined() {
                        let _ = t.grad().zero_();
                    }
                }
                let (loss, expected) = autograd_loss(&reference, &m, &adv, &coefs);
                loss.backward();
                let expected = Vec::<f64>::try_from(expected.to_kind(Kind::Double)).unwrap();
                let obs = m.obs.shallow_clone();
                let batch = Batch::new(&r, rows.as_deref(), obs, norm_adv, fast.head()).unwrap();
                let stats = step(fast.network(), &batch, &coefs, &mut scratch, &grads).unwrap();
                let case = format!(
                    "{:?} {:?}: masked {masked}, clip_vloss {clip_vloss}, ent {ent_coef}, norm {norm_adv}, imitation {imitation_coef}, rows {rows:?}",
                    shape.arch, shape.action_space
                );
                let stats = stats.to_array();
                for (k, (got, want)) in stats.iter().zip(&expected).enumerate() {
                    let tol = 1e-5 * want.abs().max(1.0);
                    assert!(
                        (got - want).abs() < tol,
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
                    let scale = want.abs().max().double_value(&[]);
                    let diff = (got - &want).abs().max().double_value(&[]);
                    assert!(scale > 1e-4, "{case}: `{name}` has no gradient");
                    assert!(
                        diff < 1e-5 * scale.max(1.0),
                        "{case}: `{name}` differs by {diff} (scale {scale})"
                    );
                }
            }
        }
    }

    #[test]
    fn analytic_gradients_equal_autograd() {
        let shapes = shapes();
        analytic_equals_autograd::<usize>(&shapes[0]);
        analytic_equals_autograd::<Subset>(&shapes[1]);
        analytic_equals_autograd::<Subset>(&shapes[2]);
        analytic_equals_autograd::<usize>(&shapes[3]);
        analytic_equals_autograd::<usize>(&shapes[4]);
    }

    fn infer_matches<A: ris_uav_rl::PolicyAction>(shape: &AgentShape) {
        let a = agent::<A>(shape, 5);
        let (head, obs_len) = (a.head(), shape.observation_len);
        let x: Vec<f32> = (0..7 * obs_len)
            .map(|j| ((j * 37 % 23) as f32) / 5.0 - 2.0)
            .collect();
        let x = Tensor::from_slice(&x).view([7, obs_len as i64]);
        let (want_l, want_v) = a.infer(&x);
        let want_l = Vec::<f32>::try_from(want_l.view([-1])).unwrap();
        let want_v = Vec::<f32>::try_from(want_v).unwrap();
        let mut logits = vec![0.0; 7 * head.logits_len()];
        let mut values = vec![0.0; 7];
        let mut scratch = Scratch::default();
        infer_into(
            a.network(),
            head,
            &x,
            &mut logits,
            &mut values,
            &mut scratch,
        )
        .unwrap();
        let pairs = logits.iter().zip(&want_l).chain(values.iter().zip(&want_v));
        for (got, want) in pairs {
            let tol = 1e-5 * want.abs().max(1.0);
            assert!(
                (got - want).abs() < tol,
                "{:?}: {got} vs {want}",
                shape.arch
            );
        }
        // Buffers of the wrong size are an error.
        let err = infer_into(
            a.network(),
            head,
            &x,
            &mut logits[1..],
            &mut values,
            &mut scratch,
        );
        assert!(err.is_err());
    }

    /// The rollout's graph-free evaluation equals the agent's reference one, for
    /// every network and head.
    #[test]
    fn infer_into_equals_infer() {
        let shapes = shapes();
        infer_matches::<usize>(&shapes[0]);
        infer_matches::<Subset>(&shapes[1]);
        infer_matches::<Subset>(&shapes[2]);
        infer_matches::<usize>(&shapes[3]);
        infer_matches::<usize>(&shapes[4]);
    }

    /// A draw that allows only items far below the best score of an earlier
    /// draw (their shared exponentials underflow, even in `f64`) still gets
    /// exact probabilities and gradients.
    #[test]
    fn draws_far_below_the_first_are_exact() {
        let head = ActionHead::ChoiceAndSubset {
            choices: 2,
            items: 3,
            max_chosen: 2,
        };
        let mut r = Rollout::new(1, 1, 1, &head);
        r.choice[0] = 0;
        r.subset.copy_from_slice(&[0, 1]);
        r.drawn.copy_from_slice(&[1.0, 1.0]);
        // Draw 0 allows every item, draw 1 all but the one drawn first.
        r.subset_forbidden
            .copy_from_slice(&[false, false, false, true, false, false]);
        let (q1, q2) = (
            1.0 / (1.0 + (-1.0f64).exp()),
            (-1.0f64).exp() / (1.0 + (-1.0f64).exp()),
        );
        // log p = ln 1/2 (choice) + ~0 (item 0 at 800) + ln q1 (item 1 at 0 vs -1).
        let logp = 0.5f64.ln() + q1.ln();
        r.logp[0] = logp as f32;
        r.advantages[0] = 1.0;
        r.returns[0] = 0.0;
        let obs = Tensor::zeros([1, 1], (Kind::Float, tch::Device::Cpu));
        let batch = Batch::new(&r, None, obs, false, head).unwrap();
        let coefs = LossCoefs {
            clip: 0.2,
            vf_coef: 1.0,
            ent_coef: 0.0,
            clip_vloss: false,
            imitation_coef: 0.0,
        };
        let mut terms = Terms {
            b: &batch,
            c: &coefs,
            sums: [0.0; 6],
        };
        let logits = [0.0, 0.0, 800.0, 0.0, -1.0];
        let mut d = [0.0; 5];
        let dv = terms.sample(0, &logits, 0.5, &mut ActionScore::default(), &mut d);
        let w = (logp - f64::from(r.logp[0])).exp();
        let want = [w * -0.5, w * 0.5, 0.0, w * (q1 - 1.0), w * q2];
        for (j, (got, want)) in d.iter().zip(want).enumerate() {
            assert!((got - want).abs() < 1e-6, "logit {j}: {got} vs {want}");
        }
        assert!((dv - 0.5).abs() < 1e-12, "{dv}");
        // Entropy: ln 2 (choice) + ~0 (draw 0) + that of (q1, q2).
        let entropy = 2.0f64.ln() - q1 * q1.ln() - q2 * q2.ln();
        assert!((-terms.sums[2] - entropy).abs() < 1e-6, "{:?}", terms.sums);
    }

    /// A choice or item outside the head's range is an error, not a panic.
    #[test]
    fn out_of_range_actions_are_refused() {
        let shapes = shapes();
        let a = agent::<usize>(&shapes[0], 1);
        let mut r = rollout(&a, false);
        r.choice[4] = 7;
        let obs = Tensor::zeros([32, 5], (Kind::Float, tch::Device::Cpu));
        let err = Batch::new(&r, None, obs, true, a.head()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sampled `choice` index 7 is out of range 0..3"
        );
        let a = agent::<Subset>(&shapes[2], 1);
        let mut r = rollout(&a, false);
        r.subset[4] = ITEMS as i64;
        r.drawn[4] = 1.0;
        let obs = Tensor::zeros([32, 14], (Kind::Float, tch::Device::Cpu));
        let err = Batch::new(&r, None, obs, true, a.head()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sampled `subset item` index 6 is out of range 0..6"
        );
    }
}
