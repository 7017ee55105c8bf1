//! [`Agent`]: the policy and value networks with their action head; what a trained
//! run hands to evaluation code.

use std::marker::PhantomData;

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_rl::{ActionSpace, PolicyAction};
use tch::{Device, Kind, Tensor, nn};

use crate::item_scorer::network_config as item_network;
use crate::net::{MlpPair, Network};
use crate::network::stacked_parameter_count;
use crate::{ActionHead, ItemScorer, LayoutRecord, MlpConfig, PolicyArch, PpoError, Sample};

/// Shape of an agent: what a checkpoint must agree with to be loaded into it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AgentShape {
    /// Observation length (network input).
    pub observation_len: usize,
    /// The environment's action space (sets the policy output).
    pub action_space: ActionSpace,
    /// Hidden units per layer.
    pub hidden: i64,
    /// Hidden layers.
    pub hidden_layers: usize,
    /// The policy network.
    pub arch: PolicyArch,
    /// Width of the item scorer's encoder (ignored by the MLP).
    pub item_hidden: i64,
    /// Where the items' features sit in the observation (required by the item
    /// scorer, `None` for the MLP).
    pub item_layout: Option<LayoutRecord>,
    /// The leading entries of an observation the policy reads, the rest
    /// being the value network's only (a centralised critic's global state,
    /// [`Environment::policy_inputs`](ris_uav_rl::Environment::policy_inputs));
    /// `None`: the policy reads the whole observation. MLP only.
    pub policy_inputs: Option<usize>,
}

impl AgentShape {
    /// Number of network parameters an [`Agent`] of this shape holds (both
    /// networks of the MLP, or the item scorer), from the widths alone,
    /// without building it; saturates at `u64::MAX`.
    ///
    /// ```
    /// use ris_uav_rl::ActionSpace;
    /// use ris_uav_ppo::{AgentShape, PolicyArch};
    ///
    /// let shape = AgentShape {
    ///     observation_len: 4,
    ///     action_space: ActionSpace::Discrete { n: 2 },
    ///     hidden: 64,
    ///     hidden_layers: 2,
    ///     arch: PolicyArch::Mlp,
    ///     item_hidden: 64,
    ///     item_layout: None,
    ///     policy_inputs: None,
    /// };
    /// // Policy 4-64-64-2 and value 4-64-64-1, stacked with 2 outputs each.
    /// assert_eq!(shape.parameter_count().unwrap(), 2 * (4 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2));
    /// ```
    ///
    /// # Errors
    /// As [`Agent::new`] for an action space or item layout it cannot use.
    pub fn parameter_count(&self) -> Result<u64, PpoError> {
        let head = ActionHead::new(self.action_space)?;
        Ok(match self.arch {
            PolicyArch::Mlp => {
                stacked_parameter_count(&mlp_configs(self.observation_len, head, self))
            }
            PolicyArch::ItemScorer => {
                let (layout, choices, _) = self.item_scorer_inputs(head)?;
                stacked_parameter_count(&[item_network(layout, choices, self.item_hidden)])
            }
        })
    }

    /// The item layout, the number of choices and of items the item scorer
    /// is built on.
    ///
    /// # Errors
    /// [`PpoError::BadItemLayout`] when the environment reports no layout.
    /// A discrete action space (no subset part) scores the moves alone, over
    /// the layout's items.
    fn item_scorer_inputs(
        &self,
        head: ActionHead,
    ) -> Result<(&LayoutRecord, usize, usize), PpoError> {
        match (&self.item_layout, head) {
            (Some(layout), ActionHead::ChoiceAndSubset { choices, items, .. }) => {
                Ok((layout, choices, items))
            }
            (Some(layout), ActionHead::Categorical { n }) => Ok((layout, n, layout.items)),
            (None, _) => Err(PpoError::BadItemLayout {
                reason: "the environment reports no item layout".into(),
            }),
        }
    }
}

/// A PPO actor-critic: separate policy and value networks (the paper's 3 linear
/// layers, 64 `tanh` units; CleanRL's and SB3's default for MLP policies), acting
/// through an [`ActionHead`] built from the environment's action space.
///
/// The policy outputs `choices + items` logits for a [`ActionSpace::ChoiceAndSubset`]
/// (one per move, one per device): with [`PolicyArch::Mlp`] from the flat
/// observation (its size grows linearly with `I`), with [`PolicyArch::ItemScorer`]
/// from one network shared by the items (its size does not depend on `I`).
#[derive(Debug)]
pub struct Agent<A> {
    vs: nn::VarStore,
    /// The policy and value networks, whichever [`PolicyArch`] built them.
    net: Box<dyn Network>,
    head: ActionHead,
    shape: AgentShape,
    _action: PhantomData<fn() -> A>,
}

/// Where the stacked MLP's variables live in the `VarStore` (checkpoints
/// store them by these names).
const MLP_PATH: &str = "mlp";
/// Where the item scorer's variables live in the `VarStore`.
const ITEMS_PATH: &str = "policy";

/// The MLP agent's policy and value networks, stacked (see [`Agent`]).
/// The policy reads the first `shape.policy_inputs` entries, the value all.
fn mlp_configs(inputs: usize, head: ActionHead, shape: &AgentShape) -> [MlpConfig; 2] {
    let policy = shape.policy_inputs.unwrap_or(inputs);
    [
        network(policy, head.logits_len(), shape, 0.01),
        network(inputs, 1, shape, 1.0),
    ]
}

fn network(inputs: usize, outputs: usize, shape: &AgentShape, gain: f64) -> MlpConfig {
    MlpConfig {
        inputs: inputs as i64,
        hidden: shape.hidden,
        hidden_layers: shape.hidden_layers,
        outputs: outputs as i64,
        hidden_gain: std::f64::consts::SQRT_2,
        output_gain: gain,
    }
}

impl<A: PolicyAction> Agent<A> {
    /// Fresh networks, orthogonally initialised from a ChaCha8 stream of `seed`
    /// (not libtorch's global generator, so nothing running concurrently can
    /// change them).
    pub fn new(shape: AgentShape, seed: u64) -> Result<Self, PpoError> {
        A::initial(&shape.action_space)?;
        let head = ActionHead::new(shape.action_space)?;
        if shape.observation_len == 0 {
            return Err(PpoError::BadDimension {
                field: "observation_len",
                value: 0,
            });
        }
        let obs = shape.observation_len;
        if let Some(n) = shape.policy_inputs
            && (n == 0 || n > obs || shape.arch != PolicyArch::Mlp)
        {
            return Err(PpoError::BadDimension {
                field: "policy_inputs (1 to the observation length, MLP only)",
                value: n as i64,
            });
        }
        let vs = nn::VarStore::new(Device::Cpu);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(0x1417);
        let net: Box<dyn Network> = match shape.arch {
            PolicyArch::Mlp => Box::new(MlpPair::new_seeded(
                &(vs.root() / MLP_PATH),
                &mlp_configs(obs, head, &shape),
                &mut rng,
            )?),
            PolicyArch::ItemScorer => {
                let (layout, choices, items) = shape.item_scorer_inputs(head)?;
                if shape.item_hidden < 1 {
                    return Err(PpoError::BadDimension {
                        field: "item_hidden",
                        value: shape.item_hidden,
                    });
                }
                layout.validate(obs, items)?;
                Box::new(ItemScorer::new(
                    &(vs.root() / ITEMS_PATH),
                    layout,
                    choices,
                    matches!(head, ActionHead::ChoiceAndSubset { .. }),
                    shape.item_hidden,
                    &mut rng,
                )?)
            }
        };
        Ok(Agent {
            vs,
            net,
            head,
            shape,
            _action: PhantomData,
        })
    }

    /// The agent's shape.
    pub fn shape(&self) -> &AgentShape {
        &self.shape
    }

    /// The action head.
    pub fn head(&self) -> ActionHead {
        self.head
    }

    /// The variables of the networks (`mlp.l0.weight`, ..., `mlp.l2.bias`, each
    /// with the policy at index 0 and the value at index 1, for the MLP;
    /// `policy.l0.weight`, ... for the item scorer).
    pub fn var_store(&self) -> &nn::VarStore {
        &self.vs
    }

    /// Mutable access to the variables (for loading checkpoints).
    pub fn var_store_mut(&mut self) -> &mut nn::VarStore {
        &mut self.vs
    }

    /// Policy logits `[B, logits_len]` of observations `[B, observation_len]`.
    pub fn logits(&self, obs: &Tensor) -> Tensor {
        self.logits_and_values(obs).0
    }

    /// Values `[B]` of observations `[B, observation_len]`.
    pub fn values(&self, obs: &Tensor) -> Tensor {
        self.logits_and_values(obs).1
    }

    /// Policy logits `[B, logits_len]` and values `[B]`, differentiable (for a
    /// loss to backpropagate through): both networks come out of one batched
    /// pass, so asking for one costs as much as asking for both.
    pub fn logits_and_values(&self, obs: &Tensor) -> (Tensor, Tensor) {
        self.net.logits_and_values(obs)
    }

    /// [`logits_and_values`](Self::logits_and_values) without autograd, for
    /// acting and evaluation: contiguous logits `[B, logits_len]` and values `[B]`.
    pub fn infer(&self, obs: &Tensor) -> (Tensor, Tensor) {
        tch::no_grad(|| {
            let (logits, values) = self.logits_and_values(obs);
            (logits.contiguous(), values)
        })
    }

    /// The networks, as the gradient paths see them.
    pub(crate) fn network(&self) -> &dyn Network {
        &*self.net
    }

    /// Policy logits and value of one observation, as plain numbers.
    pub fn evaluate_one(&self, obs: &[f32]) -> Result<(Vec<f32>, f32), PpoError> {
        if obs.len() != self.shape.observation_len {
            return Err(PpoError::LengthMismatch {
                field: "observation",
                got: obs.len(),
                expected: self.shape.observation_len,
            });
        }
        let x = Tensor::from_slice(obs).view([1, obs.len() as i64]);
        let (logits, value) = self.infer(&x);
        let logits = Vec::<f32>::try_from(logits.view([-1]))?;
        let value = value.to_kind(Kind::Float).double_value(&[0]) as f32;
        Ok((logits, value))
    }

    /// The action for one observation and its action mask (see
    /// [`ris_uav_rl::Environment::action_mask`]): sampled from the policy, or with
    /// `greedy` its most probable action (argmax move, the `C` highest-logit allowed
    /// devices). `rng` is used only when sampling.
    pub fn act<R: RngCore + ?Sized>(
        &self,
        obs: &[f32],
        mask: &[bool],
        greedy: bool,
        rng: &mut R,
    ) -> Result<A, PpoError> {
        let (logits, _) = self.evaluate_one(obs)?;
        let mut sample = Sample::default();
        self.head.sample(&logits, mask, greedy, rng, &mut sample)?;
        let mut action = A::initial(&self.shape.action_space)?;
        action.assign(sample.choice, &sample.subset)?;
        Ok(action)
    }

    /// An independent copy with the same weights (libtorch's variables are not
    /// shared between threads, so each parallel player gets its own copy).
    pub fn try_clone(&self) -> Result<Self, PpoError> {
        let mut copy = Agent::new(self.shape.clone(), 0)?;
        copy.var_store_mut().copy(self.var_store())?;
        Ok(copy)
    }
}
