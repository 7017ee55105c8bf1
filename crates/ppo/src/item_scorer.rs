//! [`ItemScorer`]: a permutation-equivariant policy network for choice-and-subset
//! actions (our design beyond the paper, selected by
//! [`PolicyArch::ItemScorer`](crate::PolicyArch)).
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
//!   logit `a_i` and `choices` move votes `v_i`;
//! - move logits: the attention-weighted vote `sum_i softmax(a)_i v_i`, so the move
//!   follows the items the network attends to (e.g. "fly toward the most urgent
//!   device");
//! - output `[move logits, s_1 .. s_I]`, the same layout as the MLP's, so masking,
//!   Plackett-Luce sampling and log-probabilities are unchanged.
//!
//! Relabelling the items permutes the schedule logits the same way and leaves the
//! move logits unchanged (tested). The value network stays the paper's flat MLP.

use rand::RngCore;
use ris_uav_env::ItemLayout;
use serde::{Deserialize, Serialize};
use tch::{Kind, Tensor, nn};

use crate::network::tanh;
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
    /// Indices of the global entries.
    pub global: Vec<usize>,
}

impl From<ItemLayout> for LayoutRecord {
    fn from(l: ItemLayout) -> Self {
        LayoutRecord {
            items: l.items,
            feature_offsets: l.feature_offsets,
            item_stride: l.item_stride,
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
        let last_item = self.items.saturating_sub(1) * self.item_stride;
        let too_far = |i: usize| i >= observation_len;
        if let Some(&f) = self
            .feature_offsets
            .iter()
            .find(|&&f| too_far(f + last_item))
        {
            return Err(bad(format!(
                "feature offset {f} + {last_item} lies past the observation's {observation_len} entries"
            )));
        }
        if let Some(&g) = self.global.iter().find(|&&g| too_far(g)) {
            return Err(bad(format!(
                "global index {g} lies past the observation's {observation_len} entries"
            )));
        }
        Ok(())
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
    encoder: Mlp,
    head: Mlp,
}

impl ItemScorer {
    /// Creates the variables under `path` (`encoder/l0`, `encoder/l1`, `head/l0`),
    /// orthogonally initialised from `rng` (gain `sqrt 2` for the encoder, 0.01 for
    /// the head, so the initial policy is near uniform), gathers precomputed once
    /// from `layout` (validate it first).
    pub fn new<R: RngCore + ?Sized>(
        path: &nn::Path,
        layout: &LayoutRecord,
        choices: usize,
        hidden: i64,
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        let features = layout.feature_offsets.len();
        let item_index: Vec<i64> = (0..layout.items)
            .flat_map(|i| {
                layout
                    .feature_offsets
                    .iter()
                    .map(move |&f| (f + i * layout.item_stride) as i64)
            })
            .collect();
        let global: Vec<i64> = layout.global.iter().map(|&g| g as i64).collect();
        let inputs = (features + global.len()) as i64;
        let encoder = Mlp::new_seeded(
            &(path / "encoder"),
            &MlpConfig {
                inputs,
                hidden,
                hidden_layers: 1,
                outputs: hidden,
                hidden_gain: std::f64::consts::SQRT_2,
                output_gain: std::f64::consts::SQRT_2,
            },
            rng,
        )?;
        let head = Mlp::new_seeded(
            &(path / "head"),
            &MlpConfig {
                inputs: hidden,
                hidden,
                hidden_layers: 0,
                outputs: 2 + choices as i64,
                hidden_gain: std::f64::consts::SQRT_2,
                output_gain: 0.01,
            },
            rng,
        )?;
        Ok(ItemScorer {
            item_index: Tensor::from_slice(&item_index),
            global_index: Tensor::from_slice(&global),
            items: layout.items as i64,
            features: features as i64,
            choices: choices as i64,
            encoder,
            head,
        })
    }

    /// Logits `[B, choices + I]` (moves, then items) of observations `[B, L]`.
    pub fn forward(&self, obs: &Tensor) -> Tensor {
        let b = obs.size()[0];
        let items = obs
            .index_select(1, &self.item_index)
            .view([b, self.items, self.features]);
        let global = obs.index_select(1, &self.global_index);
        let g = global.size()[1];
        let global = global.unsqueeze(1).expand([b, self.items, g], false);
        let input = Tensor::cat(&[items, global], 2);
        let embedding = tanh(&self.encoder.forward(&input));
        let out = self.head.forward(&embedding);
        let scores = out.select(2, 0);
        let attention = out.select(2, 1).softmax(1, Kind::Float).unsqueeze(1);
        let votes = out.narrow(2, 2, self.choices);
        let moves = attention.bmm(&votes).squeeze_dim(1);
        Tensor::cat(&[moves, scores], 1)
    }
}
