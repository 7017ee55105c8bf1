//! The policy's action distributions: a masked categorical, and the RIS-UAV head
//! (a categorical over moves plus a Plackett-Luce schedule of devices).
//!
//! Sampling runs in plain Rust on the logits of one observation (it happens once
//! per environment step, where a libtorch call per row would cost more than the
//! arithmetic), and scores the sample with the scalar distribution math that the
//! hand-differentiated loss uses too ([`crate::distribution`]). Scoring a batch
//! of stored actions in libtorch ([`ActionHead::evaluate`]) is the autograd
//! path's reference; the tests check that both agree.
//!
//! # The schedule distribution (Plackett-Luce)
//!
//! With per-item logits `l_i` and the set `M` of allowed items, `k = min(C, |M|)`
//! items are drawn without replacement, item `s_j` at draw `j` with probability
//! `exp(l_{s_j}) / sum_{i in M \ {s_1..s_{j-1}}} exp(l_i)`. The log-probability
//! used by PPO is that of the *ordered* draw, `sum_j [l_{s_j} - logsumexp(...)]`.
//! The environment only sees the set, so the order is extra randomness inside the
//! policy; the PPO ratio of ordered draws is still an unbiased importance weight
//! (the surrogate's expectation over orders equals that over sets), at the price of
//! a little more variance than the ratio of set probabilities, which would need a
//! sum over all `k!` orders. Sampling uses the Gumbel-top-k trick: the `k` largest
//! `l_i + G_i` (`G_i` standard Gumbel), in decreasing order, are a Plackett-Luce
//! draw. The greedy action is the `k` largest logits, the most probable order.
//!
//! Entropy: exact for the categorical parts. For the schedule, the sum over draws
//! of the conditional categorical entropies along the stored sequence,
//! `sum_j H(S_j | s_1..s_{j-1})`; by the chain rule its expectation over sequences
//! drawn from the policy is the exact entropy of the ordered draw.

use rand::RngCore;
use ris_uav_rl::ActionSpace;
use tch::{Kind, Tensor};

use crate::PpoError;
use crate::distribution::ActionScore;

/// The logit given to forbidden options in libtorch: finite (so a fully masked row
/// gives no NaN and no NaN gradient) yet `exp(-1e9)` is exactly `0` in `f32`, so a
/// masked option has probability exactly 0.
pub const MASKED_LOGIT: f64 = -1e9;

/// The structure of the policy's output, derived from an [`ActionSpace`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionHead {
    /// One categorical over `n` options; the action mask (length `n`) forbids some.
    Categorical {
        /// Number of options.
        n: usize,
    },
    /// A categorical over `choices` (never masked), plus `min(max_chosen, #allowed)`
    /// of `items` drawn without replacement from a Plackett-Luce distribution over
    /// the allowed items (the mask, of length `items`).
    ChoiceAndSubset {
        /// Number of choices (the 5 moves).
        choices: usize,
        /// Number of items (devices `I`).
        items: usize,
        /// Most items drawn (channels `C`).
        max_chosen: usize,
    },
}

/// One sampled action: the choice and the items drawn, in draw order.
/// Two samples are equal when their choices and draws are.
#[derive(Debug, Clone, Default)]
pub struct Sample {
    /// Index of the choice.
    pub choice: usize,
    /// Items drawn, in draw order (empty for a categorical head).
    pub subset: Vec<usize>,
    keys: Vec<f64>,
    score: ActionScore,
}

impl PartialEq for Sample {
    fn eq(&self, other: &Self) -> bool {
        self.choice == other.choice && self.subset == other.subset
    }
}

impl Sample {
    /// A sample with the given parts (e.g. to score a hand-made action).
    pub fn new(choice: usize, subset: Vec<usize>) -> Self {
        Sample {
            choice,
            subset,
            ..Sample::default()
        }
    }
}

/// Stored actions of a batch, as libtorch tensors, for [`ActionHead::evaluate`].
#[derive(Debug)]
pub struct ActionBatch {
    /// `[B]` int64: the choices.
    pub choice: Tensor,
    /// `[B, n]` bool, `true` = forbidden (categorical head only; `None` when the
    /// mask allowed everything, which saves a masked fill).
    pub choice_forbidden: Option<Tensor>,
    /// `[B, K]` int64: the items drawn, padded with 0 beyond the count drawn.
    pub subset: Option<Tensor>,
    /// `[B, K]` float: 1 for a real draw, 0 for padding.
    pub drawn: Option<Tensor>,
    /// `[B, K, I]` bool: items forbidden at each draw (masked or drawn before).
    pub subset_forbidden: Option<Tensor>,
}

/// A uniform number strictly inside (0, 1), so `-ln(-ln u)` is finite.
fn open_unit<R: RngCore + ?Sized>(rng: &mut R) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

fn gumbel<R: RngCore + ?Sized>(rng: &mut R) -> f64 {
    -(-open_unit(rng).ln()).ln()
}

fn non_finite() -> PpoError {
    PpoError::OutOfRange {
        field: "logits",
        value: f64::NAN,
        range: "finite numbers",
    }
}

impl ActionHead {
    /// The head for an environment's action space; every size must be at least 1
    /// (`max_chosen` may be 0: then the schedule is always empty).
    pub fn new(space: ActionSpace) -> Result<Self, PpoError> {
        let count = |field, value: usize| {
            if value == 0 {
                Err(PpoError::InvalidCount {
                    field,
                    value: 0,
                    expected: "at least 1".into(),
                })
            } else {
                Ok(())
            }
        };
        match space {
            ActionSpace::Discrete { n } => {
                count("action_space.n", n)?;
                Ok(ActionHead::Categorical { n })
            }
            ActionSpace::ChoiceAndSubset {
                choices,
                items,
                max_chosen,
            } => {
                count("action_space.choices", choices)?;
                count("action_space.items", items)?;
                Ok(ActionHead::ChoiceAndSubset {
                    choices,
                    items,
                    max_chosen,
                })
            }
        }
    }

    /// Number of logits the policy network must output: `n`, or `choices + items`.
    pub fn logits_len(&self) -> usize {
        match *self {
            ActionHead::Categorical { n } => n,
            ActionHead::ChoiceAndSubset { choices, items, .. } => choices + items,
        }
    }

    /// Length of the action mask: `n`, or `items`.
    pub fn mask_len(&self) -> usize {
        match *self {
            ActionHead::Categorical { n } => n,
            ActionHead::ChoiceAndSubset { items, .. } => items,
        }
    }

    /// Largest number of items one action draws (`K = min(max_chosen, items)`).
    pub fn max_drawn(&self) -> usize {
        match *self {
            ActionHead::Categorical { .. } => 0,
            ActionHead::ChoiceAndSubset {
                items, max_chosen, ..
            } => max_chosen.min(items),
        }
    }

    fn check(&self, logits: &[f32], mask: &[bool]) -> Result<(), PpoError> {
        if logits.len() != self.logits_len() {
            return Err(PpoError::LengthMismatch {
                field: "logits",
                got: logits.len(),
                expected: self.logits_len(),
            });
        }
        if mask.len() != self.mask_len() {
            return Err(PpoError::LengthMismatch {
                field: "mask",
                got: mask.len(),
                expected: self.mask_len(),
            });
        }
        Ok(())
    }

    /// Draws an action from the logits of one observation (or, with `greedy`, takes
    /// the most probable one) into `out`, and returns its log-probability.
    ///
    /// Forbidden options (`mask[i] == false`) are never chosen. A categorical head
    /// whose mask forbids everything is [`PpoError::EmptyMask`]; a subset head then
    /// simply draws no items.
    pub fn sample<R: RngCore + ?Sized>(
        &self,
        logits: &[f32],
        mask: &[bool],
        greedy: bool,
        rng: &mut R,
        out: &mut Sample,
    ) -> Result<f64, PpoError> {
        self.check(logits, mask)?;
        out.subset.clear();
        match *self {
            ActionHead::Categorical { .. } => {
                out.choice =
                    pick(logits, |i| mask[i], greedy, rng).ok_or(if mask.iter().any(|&m| m) {
                        non_finite()
                    } else {
                        PpoError::EmptyMask { part: "choice" }
                    })?;
            }
            ActionHead::ChoiceAndSubset { choices, .. } => {
                let (choice_logits, item_logits) = logits.split_at(choices);
                out.choice = pick(choice_logits, |_| true, greedy, rng).ok_or_else(non_finite)?;
                let k = self.max_drawn().min(mask.iter().filter(|&&m| m).count());
                // Gumbel-top-k: perturb once, then take the k largest keys in order.
                out.keys.clear();
                out.keys
                    .extend(item_logits.iter().zip(mask).map(|(&l, &m)| {
                        if !m {
                            f64::NEG_INFINITY
                        } else if greedy {
                            l as f64
                        } else {
                            l as f64 + gumbel(rng)
                        }
                    }));
                for _ in 0..k {
                    let best = argmax(&out.keys, |i| out.keys[i] > f64::NEG_INFINITY)
                        .ok_or_else(non_finite)?;
                    out.subset.push(best);
                    out.keys[best] = f64::NEG_INFINITY;
                }
            }
        }
        self.score(logits, mask, out.choice, &out.subset, &mut out.score)
    }

    /// Log-probability of `action` under the logits of one observation, in `f64`:
    /// the scalar distribution math the hand-differentiated loss uses too, which
    /// the tensor form [`evaluate`](Self::evaluate) must match. Forbidden or
    /// repeated items, or the wrong number of items, give `-inf`.
    pub fn log_prob(
        &self,
        logits: &[f32],
        mask: &[bool],
        action: &Sample,
    ) -> Result<f64, PpoError> {
        let mut score = ActionScore::default();
        self.score(logits, mask, action.choice, &action.subset, &mut score)
    }

    /// [`log_prob`](Self::log_prob) of the choice `choice` and the draws
    /// `subset`, scored into `score`.
    fn score(
        &self,
        logits: &[f32],
        mask: &[bool],
        choice: usize,
        subset: &[usize],
        score: &mut ActionScore,
    ) -> Result<f64, PpoError> {
        self.check(logits, mask)?;
        match *self {
            ActionHead::Categorical { n } => {
                if choice >= n {
                    return Err(PpoError::BadSample {
                        part: "choice",
                        index: choice,
                        n,
                    });
                }
                Ok(score.score_choice(logits, |j| !mask[j], choice))
            }
            ActionHead::ChoiceAndSubset { choices, items, .. } => {
                if choice >= choices {
                    return Err(PpoError::BadSample {
                        part: "choice",
                        index: choice,
                        n: choices,
                    });
                }
                if let Some(&bad) = subset.iter().find(|&&i| i >= items) {
                    return Err(PpoError::BadSample {
                        part: "subset",
                        index: bad,
                        n: items,
                    });
                }
                let (choice_logits, item_logits) = logits.split_at(choices);
                let lp = score.score_choice(choice_logits, |_| false, choice);
                let k = self.max_drawn().min(mask.iter().filter(|&&m| m).count());
                let valid = subset.len() == k
                    && subset
                        .iter()
                        .enumerate()
                        .all(|(j, &s)| mask[s] && !subset[..j].contains(&s));
                if !valid {
                    return Ok(f64::NEG_INFINITY);
                }
                Ok(score.score_schedule(item_logits, |i| !mask[i], subset, lp))
            }
        }
    }

    /// Writes the stored form of one action for [`ActionBatch`]: the padded subset
    /// (`K` entries), the draw indicator (`K`), and the items forbidden at each
    /// draw (`K * I`, row-major). Does nothing for a categorical head.
    pub fn write_subset_row(
        &self,
        mask: &[bool],
        action: &Sample,
        subset: &mut [i64],
        drawn: &mut [f32],
        forbidden: &mut [bool],
    ) {
        let (k, items) = (self.max_drawn(), self.mask_len());
        if k == 0 {
            return;
        }
        for j in 0..k {
            let row = &mut forbidden[j * items..(j + 1) * items];
            for (f, &m) in row.iter_mut().zip(mask) {
                *f = !m;
            }
            for &s in action.subset.iter().take(j) {
                row[s] = true;
            }
            match action.subset.get(j) {
                Some(&s) => {
                    subset[j] = s as i64;
                    drawn[j] = 1.0;
                }
                None => {
                    subset[j] = 0;
                    drawn[j] = 0.0;
                }
            }
        }
    }

    /// Log-probabilities `[B]` and entropies `[B]` of stored actions under
    /// `logits` (`[B, logits_len]`), differentiable with respect to the logits.
    ///
    /// The entropy of the schedule part is the estimator described in the module
    /// docs (conditional entropies along the stored draw).
    pub fn evaluate(&self, logits: &Tensor, actions: &ActionBatch) -> (Tensor, Tensor) {
        match *self {
            ActionHead::Categorical { .. } => {
                categorical(logits, &actions.choice, actions.choice_forbidden.as_ref())
            }
            ActionHead::ChoiceAndSubset { choices, items, .. } => {
                let (c, i) = (choices as i64, items as i64);
                let (lp, ent) = categorical(&logits.narrow(1, 0, c), &actions.choice, None);
                match (&actions.subset, &actions.drawn, &actions.subset_forbidden) {
                    (Some(subset), Some(drawn), Some(forbidden)) => {
                        let k = subset.size()[1];
                        let item_logits = logits
                            .narrow(1, c, i)
                            .unsqueeze(1)
                            .expand([-1, k, i], false)
                            .masked_fill(forbidden, MASKED_LOGIT);
                        let lsm = item_logits.log_softmax(-1, Kind::Float);
                        let lp_items = lsm.gather(2, &subset.unsqueeze(-1), false).squeeze_dim(-1);
                        let ent_items = (lsm.exp() * &lsm).sum_dim_intlist(-1, false, Kind::Float);
                        let lp_sum = (lp_items * drawn).sum_dim_intlist(1, false, Kind::Float);
                        let ent_sum = (ent_items * drawn).sum_dim_intlist(1, false, Kind::Float);
                        (lp + lp_sum, ent - ent_sum)
                    }
                    _ => (lp, ent),
                }
            }
        }
    }
}

impl ActionHead {
    /// Log-probabilities `[B, choices]` of every option of the choice part under
    /// `logits` (masked by `forbidden` for a categorical head; the move of the
    /// RIS-UAV head is never masked), differentiable: the imitation term's
    /// reference.
    pub fn choice_log_probs(&self, logits: &Tensor, forbidden: Option<&Tensor>) -> Tensor {
        match *self {
            ActionHead::Categorical { .. } => match forbidden {
                Some(f) => logits.masked_fill(f, MASKED_LOGIT),
                None => logits.shallow_clone(),
            }
            .log_softmax(-1, Kind::Float),
            ActionHead::ChoiceAndSubset { choices, .. } => logits
                .narrow(1, 0, choices as i64)
                .log_softmax(-1, Kind::Float),
        }
    }
}

/// Exact log-probability and entropy of a (masked) categorical.
fn categorical(logits: &Tensor, choice: &Tensor, forbidden: Option<&Tensor>) -> (Tensor, Tensor) {
    let lsm = match forbidden {
        Some(f) => logits.masked_fill(f, MASKED_LOGIT),
        None => logits.shallow_clone(),
    }
    .log_softmax(-1, Kind::Float);
    let lp = lsm.gather(1, &choice.unsqueeze(1), false).squeeze_dim(1);
    let ent = -(lsm.exp() * &lsm).sum_dim_intlist(-1, false, Kind::Float);
    (lp, ent)
}

/// Index of the largest `keys[i]` among those `allowed` accepts (first on ties).
fn argmax(keys: &[f64], allowed: impl Fn(usize) -> bool) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &k) in keys.iter().enumerate() {
        if allowed(i) && !k.is_nan() && best.is_none_or(|b| k > keys[b]) {
            best = Some(i);
        }
    }
    best
}

/// Gumbel-max draw from a categorical over the allowed logits (argmax if greedy).
fn pick<R: RngCore + ?Sized>(
    logits: &[f32],
    allowed: impl Fn(usize) -> bool,
    greedy: bool,
    rng: &mut R,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, &l) in logits.iter().enumerate() {
        if !allowed(i) || !l.is_finite() {
            continue;
        }
        let key = if greedy {
            l as f64
        } else {
            l as f64 + gumbel(rng)
        };
        if best.is_none_or(|(_, b)| key > b) {
            best = Some((i, key));
        }
    }
    best.map(|(i, _)| i)
}
