//! [`ItemScorer`]: a permutation-equivariant policy network for choice-and-subset
//! actions, and for discrete ones chosen by looking at items (a UAV's move
//! among the devices it sees); our design beyond the paper, selected by
//! [`PolicyArch::ItemScorer`](crate::PolicyArch).
//!
//! The paper's flat MLP maps the whole observation to one logit per device, so it
//! must learn the same "is this device worth a channel" rule separately for each of
//! the `I` output units, from inputs 300 wide. The item scorer applies one small
//! network to every item instead, on that item's features and the global features
//! (located by the environment's [`ItemLayout`]):
//!
//! - encoder: `e_i = tanh(W_2 tanh(W_1 [item_i, global] + b_1) + b_2)`, shared by
//!   all items (2 linear layers, `tanh`);
//! - head (the third linear layer), per item: a schedule logit `s_i`, an attention
//!   logit `a_i`, a value share `u_i` and `choices` move votes `v_i`;
//! - move logits: the attention-weighted vote `sum_i softmax(a)_i v_i`, so the move
//!   follows the items the network attends to (e.g. "fly toward the most urgent
//!   device");
//! - value: `V = sum_i u_i`. The RIS-UAV reward is a sum over devices (served
//!   devices, plus the shaping's per-device progress), so its value is close to a
//!   sum of per-device terms that depend on the device and the UAV; a flat MLP has
//!   to discover that structure from 300 inputs, with noisy returns;
//! - output `[move logits, s_1 .. s_I]`, the same layout as the MLP's, so masking,
//!   Plackett-Luce sampling and log-probabilities are unchanged; for a discrete
//!   action space (no subset part) the move logits alone.
//!
//! Policy and value share the encoder (a shared trunk, trained by the combined PPO
//! loss), so one pass gives both. Relabelling the items permutes the schedule
//! logits the same way and leaves the move logits and the value unchanged
//! (tested).

use rand::RngCore;
use ris_uav_rl::ItemLayout;
use serde::{Deserialize, Serialize};
use tch::{Kind, Tensor, nn};

use crate::net::{Network, Outputs, ParamGrads, Trace};
use crate::{Mlp, MlpConfig, PpoError};

/// [`ItemLayout`] in serialisable form (stored in checkpoints).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutRecord {
    /// Number of items.
    pub items: usize,
    /// Offset of each per-item feature's first item.
    pub feature_offsets: Vec<usize>,
    /// Distance between consecutive items' entries of one feature.
    pub item_stride: usize,
    /// Each feature's own stride, overriding `item_stride` (empty: none;
    /// [`ItemLayout::feature_strides`]). Omitted from files when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub feature_strides: Vec<usize>,
    /// Indices of the global entries.
    pub global: Vec<usize>,
}

impl From<ItemLayout> for LayoutRecord {
    fn from(l: ItemLayout) -> Self {
        LayoutRecord {
            items: l.items,
            feature_offsets: l.feature_offsets,
            item_stride: l.item_stride,
            feature_strides: l.feature_strides,
            global: l.global,
        }
    }
}

impl LayoutRecord {
    /// Checks the layout describes `items` items inside an observation of
    /// `observation_len` entries, with at least one per-item feature.
    pub fn validate(&self, observation_len: usize, items: usize) -> Result<(), PpoError> {
        let bad = |reason: String| PpoError::BadItemLayout { reason };
        if self.items != items {
            return Err(bad(format!(
                "it has {} items, the action space {items}",
                self.items
            )));
        }
        if self.feature_offsets.is_empty() {
            return Err(bad("it lists no per-item feature".into()));
        }
        let features = self.feature_offsets.len();
        if !self.feature_strides.is_empty() && self.feature_strides.len() != features {
            return Err(bad(format!(
                "it lists {} feature strides for {features} features",
                self.feature_strides.len()
            )));
        }
        let too_far = |i: usize| i >= observation_len;
        let last = self.items.saturating_sub(1);
        if let Some(f) = (0..features).find(|&f| too_far(self.entry(last, f))) {
            return Err(bad(format!(
                "feature {f} of item {last} (entry {}) lies past the observation's {observation_len} entries",
                self.entry(last, f)
            )));
        }
        if let Some(&g) = self.global.iter().find(|&&g| too_far(g)) {
            return Err(bad(format!(
                "global index {g} lies past the observation's {observation_len} entries"
            )));
        }
        Ok(())
    }

    /// The observation index of feature `feature` of item `item`
    /// ([`ItemLayout::entry`]).
    pub fn entry(&self, item: usize, feature: usize) -> usize {
        let stride = self.feature_strides.get(feature).copied();
        // Saturating: a huge offset or stride gives an entry past any
        // observation, which the checks refuse, rather than an overflow.
        let step = item.saturating_mul(stride.unwrap_or(self.item_stride));
        self.feature_offsets[feature].saturating_add(step)
    }
}

/// The permutation-equivariant policy network (see the module docs).
#[derive(Debug)]
pub struct ItemScorer {
    /// `[I * F]` observation indices, item-major: item `i`'s feature `f` at `i * F + f`.
    item_index: Tensor,
    /// `[G]` observation indices of the global features.
    global_index: Tensor,
    items: i64,
    features: i64,
    choices: i64,
    /// Whether the head has a subset part (schedule logits after the moves).
    schedule: bool,
    /// Encoder (2 `tanh` layers) and head (the third linear layer) in one network.
    net: Mlp,
}

/// The shared network of an item scorer on `layout` with `choices` moves and
/// encoder width `hidden`: each item's features and the global ones in, two
/// `tanh` layers, and per item its score, attention weight and value share
/// plus one vote per choice.
pub(crate) fn network_config(layout: &LayoutRecord, choices: usize, hidden: i64) -> MlpConfig {
    MlpConfig {
        inputs: (layout.feature_offsets.len() + layout.global.len()) as i64,
        hidden,
        hidden_layers: 2,
        outputs: 3 + choices as i64,
        hidden_gain: std::f64::consts::SQRT_2,
        output_gain: 0.01,
    }
}

impl ItemScorer {
    /// Creates the variables under `path` (`l0`, `l1`: the encoder, `l2`: the
    /// head), orthogonally initialised from `rng` (gain `sqrt 2` for the encoder,
    /// 0.01 for the head, so the initial policy is near uniform and the initial
    /// value near 0), with the gathers precomputed once from `layout` (validate it
    /// first). `schedule` says whether the action has a subset part: the
    /// logits are then the `choices` move logits and one schedule score per
    /// item, else (a discrete action space of `choices`) the move logits alone.
    pub fn new<R: RngCore + ?Sized>(
        path: &nn::Path,
        layout: &LayoutRecord,
        choices: usize,
        schedule: bool,
        hidden: i64,
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        let features = layout.feature_offsets.len();
        let item_index: Vec<i64> = (0..layout.items)
            .flat_map(|i| (0..features).map(move |f| layout.entry(i, f) as i64))
            .collect();
        let global: Vec<i64> = layout.global.iter().map(|&g| g as i64).collect();
        let net = Mlp::new_seeded(path, &network_config(layout, choices, hidden), rng)?;
        Ok(ItemScorer {
            item_index: Tensor::from_slice(&item_index),
            global_index: Tensor::from_slice(&global),
            items: layout.items as i64,
            features: features as i64,
            choices: choices as i64,
            schedule,
            net,
        })
    }

    /// Logits per observation: the moves, then a schedule score per item if
    /// the head has a schedule part.
    fn logits_width(&self) -> usize {
        let items = if self.schedule { self.items } else { 0 };
        (self.choices + items) as usize
    }

    /// The shared network's input `[B, I, F + G]`: each item's features, then the
    /// global ones, gathered from observations `[B, L]`.
    fn inputs(&self, obs: &Tensor) -> Tensor {
        let b = obs.size()[0];
        let items = obs
            .index_select(1, &self.item_index)
            .view([b, self.items, self.features]);
        let global = obs.index_select(1, &self.global_index);
        let g = global.size()[1];
        let global = global.unsqueeze(1).expand([b, self.items, g], false);
        Tensor::cat(&[items, global], 2)
    }

    /// Logits `[B, choices + I]` (moves, then items; `[B, choices]` without a
    /// schedule part) and values `[B]` of observations `[B, L]`.
    pub fn forward(&self, obs: &Tensor) -> (Tensor, Tensor) {
        let input = self.inputs(obs);
        let out = self.net.forward(&input);
        let scores = out.select(2, 0);
        let attention = out.select(2, 1).softmax(1, Kind::Float).unsqueeze(1);
        let values = out.select(2, 2).sum_dim_intlist(1, false, Kind::Float);
        let votes = out.narrow(2, 3, self.choices);
        let moves = attention.bmm(&votes).squeeze_dim(1);
        if self.schedule {
            (Tensor::cat(&[moves, scores], 1), values)
        } else {
            (moves, values)
        }
    }
}

/// The hand-differentiated passes: the shared network on every item of the
/// batch (its outputs transposed, `[1, 3 + choices, N * I]`, rows: schedule
/// score, attention logit, value share, move votes; columns item-major within
/// each observation), then the pooling in plain loops. Its gradient: with move
/// logits `m = sum_i alpha_i v_i`, `alpha = softmax(a)`, and value
/// `V = sum_i u_i`, `d v_i = alpha_i dm`,
/// `d a_i = alpha_i (v_i . dm - sum_j alpha_j v_j . dm)`, `d u_i = dV`, and
/// each schedule score's gradient is its logit's.
impl Network for ItemScorer {
    fn logits_and_values(&self, obs: &Tensor) -> (Tensor, Tensor) {
        self.forward(obs)
    }

    fn forward_traced(&self, obs: &Tensor, out: &mut Outputs) -> Result<Trace, PpoError> {
        let input = tch::no_grad(|| self.inputs(obs));
        let width = input.size()[2];
        let trace = out.run_mlp(&self.net, &input.view([-1, width]))?;
        let (choices, items) = (self.choices as usize, self.items as usize);
        let len = trace.columns() / items;
        let width = self.logits_width();
        out.logits.resize(len * width, 0.0);
        out.values.resize(len, 0.0);
        out.pool.resize(len * items, 0.0);
        let rows = out
            .logits
            .chunks_exact_mut(width)
            .zip(out.pool.chunks_exact_mut(items))
            .zip(&mut out.values);
        for (b, ((logits, alpha), value)) in rows.enumerate() {
            *value = pool_items(&out.raw, len, b, choices, alpha, logits);
        }
        Ok(trace)
    }

    fn parameters(&self) -> Vec<&Tensor> {
        self.net.parameters()
    }

    fn backward(
        &self,
        trace: Trace,
        out: &mut Outputs,
        d_logits: &[f64],
        d_values: &[f64],
        grads: &ParamGrads,
    ) {
        let (choices, items) = (self.choices as usize, self.items as usize);
        let len = trace.columns() / items;
        out.d_raw_sized();
        out.d_pool.resize(items, 0.0);
        let rows = d_logits.chunks_exact(self.logits_width()).zip(d_values);
        for (b, (d_logits, &dv)) in rows.enumerate() {
            pool_gradient(out, len, b, choices, d_logits, dv);
        }
        out.backward_mlp(&self.net, trace, grads.slots());
    }
}

/// The item scorer's pooling for observation `b` of `len`, from its outputs
/// `out` (`[1, 3 + choices, len * I]`, flat): the attention weights into
/// `alpha` (length `I`), the head's logits (moves, then the schedule scores
/// when `logits` has room for them) into `logits`; returns the value.
fn pool_items(
    out: &[f32],
    len: usize,
    b: usize,
    choices: usize,
    alpha: &mut [f64],
    logits: &mut [f64],
) -> f64 {
    let items = alpha.len();
    let m = len * items;
    let row = |r: usize| &out[r * m + b * items..r * m + (b + 1) * items];
    let attention = row(1);
    let max = attention.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut total = 0.0;
    for (a, &x) in alpha.iter_mut().zip(attention) {
        *a = f64::from((x - max).exp());
        total += *a;
    }
    alpha.iter_mut().for_each(|a| *a /= total);
    for (c, l) in logits[..choices].iter_mut().enumerate() {
        *l = alpha
            .iter()
            .zip(row(3 + c))
            .map(|(a, &v)| a * f64::from(v))
            .sum();
    }
    for (l, &score) in logits[choices..].iter_mut().zip(row(0)) {
        *l = f64::from(score);
    }
    row(2).iter().map(|&u| f64::from(u)).sum()
}

/// Observation `b`'s gradient back through the pooling: from the gradient of
/// its head logits `d_logits` (moves, then schedule scores if any) and of its value
/// `dv` to the outputs, into `out.d_raw`, with the forward pass's outputs and
/// attention weights (`out.raw`, `out.pool`) of a batch of `len`.
fn pool_gradient(
    out: &mut Outputs,
    len: usize,
    b: usize,
    choices: usize,
    d_logits: &[f64],
    dv: f64,
) {
    let Outputs {
        raw,
        d_raw,
        pool,
        d_pool,
        ..
    } = out;
    let items = d_pool.len();
    let alpha = &pool[b * items..(b + 1) * items];
    let m = len * items;
    let at = |row: usize, i: usize| row * m + b * items + i;
    let dm = &d_logits[..choices];
    // d alpha_i = v_i . dm; d a_i = alpha_i (d alpha_i - sum_j alpha_j d alpha_j).
    let mut mean = 0.0;
    for (i, (a, d_alpha)) in alpha.iter().zip(d_pool.iter_mut()).enumerate() {
        *d_alpha = dm
            .iter()
            .enumerate()
            .map(|(c, d)| d * f64::from(raw[at(3 + c, i)]))
            .sum();
        mean += a * *d_alpha;
    }
    for (i, (a, d_alpha)) in alpha.iter().zip(&*d_pool).enumerate() {
        d_raw[at(1, i)] = (a * (d_alpha - mean)) as f32;
        d_raw[at(0, i)] = d_logits.get(choices + i).map_or(0.0, |&d| d as f32);
        d_raw[at(2, i)] = dv as f32;
        for (c, d) in dm.iter().enumerate() {
            d_raw[at(3 + c, i)] = (a * d) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// An item scorer of 5 moves and width 8 on `layout`, its weights 50 times
    /// the 0.01-gain init so that the outputs differ visibly; the store holds
    /// its variables.
    fn scaled_scorer(
        layout: &LayoutRecord,
        schedule: bool,
        seed: u64,
    ) -> (nn::VarStore, ItemScorer) {
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let net = ItemScorer::new(&vs.root(), layout, 5, schedule, 8, &mut rng).unwrap();
        tch::no_grad(|| {
            for (_, mut v) in vs.variables() {
                let scaled = &v * 50.0;
                v.copy_(&scaled);
            }
        });
        (vs, net)
    }

    /// Relabelling the items permutes the schedule logits and leaves the move
    /// logits and the value unchanged; the globals are read from their indices.
    #[test]
    fn permuting_items_permutes_scores_only() {
        let (items, features) = (4usize, 2usize);
        // Observation: [g0, f0 of items 0..4, f1 of items 0..4, g1].
        let layout = LayoutRecord {
            items,
            feature_offsets: vec![1, 1 + items],
            item_stride: 1,
            feature_strides: Vec::new(),
            global: vec![0, 1 + features * items],
        };
        layout.validate(2 + features * items, items).unwrap();
        let (_vs, net) = scaled_scorer(&layout, true, 3);
        let obs: Vec<f32> = (0..10)
            .map(|k| ((k * 7 % 10) as f32) / 10.0 - 0.4)
            .collect();
        let perm = [2usize, 0, 3, 1];
        let mut permuted = obs.clone();
        for (new, &old) in perm.iter().enumerate() {
            for f in 0..features {
                permuted[1 + f * items + new] = obs[1 + f * items + old];
            }
        }
        let run = |o: &[f32]| {
            let (l, v) = net.forward(&Tensor::from_slice(o).view([1, 10]));
            (
                Vec::<f32>::try_from(l.view([-1])).unwrap(),
                v.double_value(&[0]),
            )
        };
        let ((a, va), (b, vb)) = (run(&obs), run(&permuted));
        assert_eq!(a.len(), 5 + items);
        for m in 0..5 {
            assert!((a[m] - b[m]).abs() < 1e-5, "move {m}: {} vs {}", a[m], b[m]);
        }
        for (new, &old) in perm.iter().enumerate() {
            assert!((b[5 + new] - a[5 + old]).abs() < 1e-5);
        }
        assert!((va - vb).abs() < 1e-5);
        // Not a constant function: the items' scores differ.
        assert!((a[5] - a[6]).abs() > 1e-4, "scores {:?}", &a[5..]);
    }

    /// On a discrete action (moves only) the logits are the moves', which a
    /// relabelling of the items leaves unchanged, with features of different
    /// strides gathered from their own entries.
    #[test]
    fn moves_alone_ignore_the_items_order() {
        let items = 3usize;
        // [g0, a0 b0 a1 b1 a2 b2, c0 c1 c2, g1]: a and b item by item, c apart.
        let layout = LayoutRecord {
            items,
            feature_offsets: vec![1, 2, 7],
            item_stride: 2,
            feature_strides: vec![2, 2, 1],
            global: vec![0, 10],
        };
        layout.validate(11, items).unwrap();
        assert_eq!(
            (0..items).map(|i| layout.entry(i, 2)).collect::<Vec<_>>(),
            [7, 8, 9]
        );
        let (_vs, net) = scaled_scorer(&layout, false, 4);
        let obs: Vec<f32> = (0..11)
            .map(|k| ((k * 7 % 11) as f32) / 10.0 - 0.5)
            .collect();
        let perm = [2usize, 0, 1];
        let mut permuted = obs.clone();
        for (new, &old) in perm.iter().enumerate() {
            for f in 0..3 {
                permuted[layout.entry(new, f)] = obs[layout.entry(old, f)];
            }
        }
        let run = |o: &[f32]| {
            let (l, _) = net.forward(&Tensor::from_slice(o).view([1, 11]));
            Vec::<f32>::try_from(l.view([-1])).unwrap()
        };
        let (a, b) = (run(&obs), run(&permuted));
        assert_eq!(a.len(), 5);
        for m in 0..5 {
            assert!((a[m] - b[m]).abs() < 1e-5, "move {m}: {} vs {}", a[m], b[m]);
        }
        // The third feature is read: changing it moves the logits.
        let mut changed = obs.clone();
        changed[8] += 1.0;
        let c = run(&changed);
        assert!(
            a.iter().zip(&c).any(|(x, y)| (x - y).abs() > 1e-4),
            "{a:?} {c:?}"
        );
    }

    #[test]
    fn bad_layouts_are_refused() {
        let layout = LayoutRecord {
            items: 3,
            feature_offsets: vec![0, 3],
            item_stride: 1,
            feature_strides: Vec::new(),
            global: vec![6],
        };
        assert!(layout.validate(7, 3).is_ok());
        for (obs_len, items) in [(6, 3), (7, 4)] {
            assert!(matches!(
                layout.validate(obs_len, items),
                Err(PpoError::BadItemLayout { .. })
            ));
        }
        // One stride per feature, and the last item's entries inside.
        let strides = |feature_strides: Vec<usize>| LayoutRecord {
            feature_strides,
            ..layout.clone()
        };
        assert!(strides(vec![1, 1]).validate(7, 3).is_ok());
        assert!(strides(vec![3, 1]).validate(7, 3).is_ok());
        for bad in [vec![1], vec![1, 2], vec![4, 1]] {
            let err = strides(bad.clone()).validate(7, 3);
            assert!(
                matches!(err, Err(PpoError::BadItemLayout { .. })),
                "{bad:?}"
            );
        }
    }
}
