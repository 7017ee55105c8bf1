//! The paper's feed-forward network: 3 linear layers, 64 hidden units, `tanh`.

use rand::RngCore;
use tch::{Kind, Tensor, nn, nn::Module};

use crate::PpoError;

/// Shape and initialisation of an [`Mlp`].
///
/// The paper (Sec. V) uses 3 linear layers with 64 units and `tanh` between them,
/// with a softmax on the policy output; the softmax is applied by the action
/// distribution, so the network returns logits.
#[derive(Debug, Clone, PartialEq)]
pub struct MlpConfig {
    /// Input width (observation length).
    pub inputs: i64,
    /// Width of each hidden layer.
    pub hidden: i64,
    /// Number of hidden layers; `2` gives the paper's 3 linear layers.
    pub hidden_layers: usize,
    /// Output width (number of logits, or 1 for a value network).
    pub outputs: i64,
    /// Orthogonal-init gain of the hidden layers (`sqrt(2)` in CleanRL and SB3).
    pub hidden_gain: f64,
    /// Orthogonal-init gain of the output layer: `0.01` for a policy (near-uniform
    /// initial action distribution), `1.0` for a value network.
    pub output_gain: f64,
}

/// Parameters of the networks `configs` stacked by [`Mlp::stacked_seeded`]
/// (members agree on hidden width and depth; the input and output layers are
/// as wide as the widest member's): every layer's weights and biases,
/// saturating at `u64::MAX`, a negative width counting as unbounded.
pub(crate) fn stacked_parameter_count(configs: &[MlpConfig]) -> u64 {
    let Some(first) = configs.first() else {
        return 0;
    };
    let width = |w: i64| u64::try_from(w).unwrap_or(u64::MAX);
    let outputs = configs.iter().map(|c| width(c.outputs)).max().unwrap_or(1);
    let hidden = width(first.hidden);
    let mut per_member = 0u64;
    let mut inputs = configs.iter().map(|c| width(c.inputs)).max().unwrap_or(1);
    for k in 0..=first.hidden_layers {
        let out = if k == first.hidden_layers {
            outputs
        } else {
            hidden
        };
        let layer = inputs.saturating_mul(out).saturating_add(out);
        per_member = per_member.saturating_add(layer);
        inputs = out;
    }
    per_member.saturating_mul(configs.len() as u64)
}

impl MlpConfig {
    /// The paper's policy network: 64-64 `tanh`, output gain 0.01.
    pub fn policy(inputs: i64, actions: i64) -> Self {
        MlpConfig {
            inputs,
            hidden: 64,
            hidden_layers: 2,
            outputs: actions,
            hidden_gain: std::f64::consts::SQRT_2,
            output_gain: 0.01,
        }
    }

    /// The paper's value network: 64-64 `tanh`, one output, output gain 1.
    pub fn value(inputs: i64) -> Self {
        MlpConfig {
            outputs: 1,
            output_gain: 1.0,
            ..Self::policy(inputs, 1)
        }
    }

    /// Checks every dimension is at least 1 and the gains are finite and positive.
    pub fn validate(&self) -> Result<(), PpoError> {
        for (field, value) in [
            ("inputs", self.inputs),
            ("hidden", self.hidden),
            ("outputs", self.outputs),
        ] {
            if value < 1 {
                return Err(PpoError::BadDimension { field, value });
            }
        }
        for (field, value) in [
            ("hidden_gain", self.hidden_gain),
            ("output_gain", self.output_gain),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PpoError::OutOfRange {
                    field,
                    value,
                    range: "(0, inf)",
                });
            }
        }
        Ok(())
    }
}

/// `S` multilayer perceptrons of one shape (same inputs, hidden widths and depth),
/// evaluated together in one batched pass: the paper's separate policy and value
/// networks are `S = 2` members of one `Mlp`, a single network is `S = 1`.
///
/// Variables (under the path given to [`new_seeded`](Self::new_seeded)):
/// `l<k>.weight` of shape `[S, in, out]` (input-major, the layout `baddbmm`
/// takes) and `l<k>.bias` of shape `[S, 1, out]`, member `s` at index `s`. A
/// member with fewer outputs than the widest one has its extra output columns
/// initialised to zero; they receive no gradient from a loss that reads only the
/// member's own outputs, so Adam leaves them at zero. Likewise a member with
/// fewer inputs than the widest reads only the leading entries of each input
/// row: the rest are zeroed in its copy of the batch and its weights on them
/// are zero and get no gradient, so it is exactly a network on its own inputs
/// (a policy on an agent's observation beside a value on more).
///
/// Hidden activations are `tanh`, computed as `tanh(z) = 2 sigmoid(2z) - 1` with
/// the affine parts folded into the neighbouring layers' (small) weights and
/// biases (factors of 2, and a bias correction `b - sum_in W` for the `-1`): a
/// hidden layer then costs one `baddbmm` and one `sigmoid` on the activations.
/// The function is the plain definition's (tested); libtorch's CPU `tanh` kernel
/// is about 5x slower than its `sigmoid` (54 µs against 10 µs on a 256 x 64
/// batch here), and the hidden activations dominate an update's time.
#[derive(Debug)]
pub struct Mlp {
    weights: Vec<Tensor>,
    biases: Vec<Tensor>,
    members: i64,
    inputs: i64,
    /// `[S, 1, inputs]`: 1 where a member reads the input, 0 where it does
    /// not; `None` when every member reads every input.
    input_mask: Option<Tensor>,
}

/// The `[S, 1, inputs]` mask of the inputs each member of `configs` reads,
/// or `None` when all read all `inputs`.
fn input_mask(configs: &[MlpConfig], inputs: i64) -> Option<Tensor> {
    if configs.iter().all(|c| c.inputs == inputs) {
        return None;
    }
    let mask: Vec<f32> = configs
        .iter()
        .flat_map(|c| (0..inputs).map(move |j| f32::from(u8::from(j < c.inputs))))
        .collect();
    Some(Tensor::from_slice(&mask).view([configs.len() as i64, 1, inputs]))
}

impl Mlp {
    /// One network (`S = 1`), orthogonal weights drawn from `rng` (not libtorch's
    /// global generator, so concurrent code cannot change them: same `rng` state,
    /// same weights) and zero biases.
    pub fn new_seeded<R: RngCore + ?Sized>(
        path: &nn::Path,
        config: &MlpConfig,
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        Self::stacked_seeded(path, std::slice::from_ref(config), rng)
    }

    /// `configs.len()` networks stacked into one (see the type's docs). They must
    /// agree on `hidden` and `hidden_layers`; `inputs`, `outputs` and the gains
    /// may differ. Weights are drawn member by member, layer by layer, from `rng`.
    pub fn stacked_seeded<R: RngCore + ?Sized>(
        path: &nn::Path,
        configs: &[MlpConfig],
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        let first = configs.first().ok_or(PpoError::BadDimension {
            field: "members",
            value: 0,
        })?;
        for config in configs {
            config.validate()?;
            for (field, value, expected) in [
                ("hidden", config.hidden, first.hidden),
                (
                    "hidden_layers",
                    config.hidden_layers as i64,
                    first.hidden_layers as i64,
                ),
            ] {
                if value != expected {
                    return Err(PpoError::MemberMismatch {
                        field,
                        got: value,
                        expected,
                    });
                }
            }
        }
        let members = configs.len() as i64;
        let outputs = configs.iter().map(|c| c.outputs).max().unwrap_or(1);
        let layers = first.hidden_layers + 1;
        let mut weights = Vec::with_capacity(layers);
        let mut biases = Vec::with_capacity(layers);
        let inputs = configs.iter().map(|c| c.inputs).max().unwrap_or(1);
        let mut width = inputs;
        for k in 0..layers {
            let out = if k + 1 == layers {
                outputs
            } else {
                first.hidden
            };
            let zero = nn::Init::Const(0.0);
            let lp = path / format!("l{k}");
            weights.push(lp.var("weight", &[members, width, out], zero));
            biases.push(lp.var("bias", &[members, 1, out], zero));
            width = out;
        }
        for (s, config) in configs.iter().enumerate() {
            let mut width = config.inputs;
            for (k, w) in weights.iter_mut().enumerate() {
                let last = k + 1 == layers;
                let (out, gain) = if last {
                    (config.outputs, config.output_gain)
                } else {
                    (config.hidden, config.hidden_gain)
                };
                // torch's [out, in] orthogonal matrix, stored input-major.
                let q = orthogonal(out, width, gain, rng).tr();
                tch::no_grad(|| {
                    w.get(s as i64)
                        .narrow(0, 0, width)
                        .narrow(1, 0, out)
                        .f_copy_(&q)
                })?;
                width = out;
            }
        }
        Ok(Mlp {
            weights,
            biases,
            members,
            inputs,
            input_mask: input_mask(configs, inputs),
        })
    }

    /// Number of stacked networks `S`.
    pub fn members(&self) -> i64 {
        self.members
    }

    /// Applies every member to the same batch `[N, inputs]`, giving
    /// `[S, N, outputs]` (member `s`'s own outputs are the first columns of row `s`).
    pub fn forward_stacked(&self, input: &Tensor) -> Tensor {
        self.forward_batched(&self.expanded(input), self.members)
    }

    /// The batch `[N, inputs]` seen by every member: `[S, N, inputs]` (a view
    /// when every member reads every input).
    pub(crate) fn expanded(&self, input: &Tensor) -> Tensor {
        let n = input.size()[0];
        let x = input
            .unsqueeze(0)
            .expand([self.members, n, self.inputs], false);
        self.hide_unread(x)
    }

    /// `x` (`[S', N, inputs]`, the first `S'` members' batches) with the
    /// inputs each member does not read zeroed (a new tensor), if there are any.
    fn hide_unread(&self, x: Tensor) -> Tensor {
        match &self.input_mask {
            None => x,
            Some(mask) => {
                let members = x.size()[0];
                x * mask.narrow(0, 0, members)
            }
        }
    }

    /// Applies the first member to `[..., inputs]` (any leading dimensions),
    /// giving `[..., outputs]`.
    pub fn forward(&self, input: &Tensor) -> Tensor {
        let mut size = input.size();
        let x = self.hide_unread(input.reshape([1, -1, self.inputs]));
        let out = self.forward_batched(&x, 1).get(0);
        if let Some(last) = size.last_mut() {
            *last = out.size()[1];
        }
        out.reshape(size)
    }

    /// The folded forward pass of the first `members` members on
    /// `[members, N, inputs]` (see the type's docs).
    fn forward_batched(&self, x: &Tensor, members: i64) -> Tensor {
        let last = self.weights.len() - 1;
        // `act` holds either the input (`folded == false`) or `s` with h = 2s - 1.
        let mut act = x.shallow_clone();
        let mut folded = false;
        for (k, (w, b)) in self.weights.iter().zip(&self.biases).enumerate() {
            let (w, b) = if members < self.members {
                (&w.narrow(0, 0, members), &b.narrow(0, 0, members))
            } else {
                (w, b)
            };
            // z = b + h W; with h = 2s - 1 that is (b - sum_in W) + s (2W).
            let (bias, weight) = if folded {
                (b - w.sum_dim_intlist(1, true, Kind::Float), w * 2.0)
            } else {
                (b.shallow_clone(), w.shallow_clone())
            };
            if k == last {
                return bias.baddbmm(&act, &weight, 1.0, 1.0);
            }
            // tanh(z) = 2 sigmoid(2z) - 1: keep s = sigmoid(2z). The factors go on
            // the (small) parameters: `baddbmm`'s alpha and beta would cost a
            // multiplication of the (large) activation gradients in the backward pass.
            act = (bias * 2.0)
                .baddbmm(&act, &(weight * 2.0), 1.0, 1.0)
                .sigmoid();
            folded = true;
        }
        unreachable!("an Mlp has at least one layer")
    }
}

impl Mlp {
    /// The layers' `(weight, bias)`, input layer first: weights `[S, in, out]`,
    /// biases `[S, 1, out]`.
    pub(crate) fn layers(&self) -> impl Iterator<Item = (&Tensor, &Tensor)> {
        self.weights.iter().zip(&self.biases)
    }

    /// Number of layers (hidden layers + 1).
    pub(crate) fn depth(&self) -> usize {
        self.weights.len()
    }

    /// Every variable, layer by layer, input layer first, weight then bias.
    pub(crate) fn parameters(&self) -> Vec<&Tensor> {
        self.layers().flat_map(|(w, b)| [w, b]).collect()
    }
}

/// A `rows x cols` matrix with orthonormal rows or columns, times `gain`, as
/// `torch.nn.init.orthogonal_` builds it (QR of a standard normal matrix, signs
/// fixed by `R`'s diagonal), from normals drawn with `rng` (Box-Muller).
pub fn orthogonal<R: RngCore + ?Sized>(rows: i64, cols: i64, gain: f64, rng: &mut R) -> Tensor {
    let n = (rows * cols) as usize;
    let mut normal = Vec::with_capacity(n + 1);
    while normal.len() < n {
        let u1 = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        normal.push(r * phi.cos());
        normal.push(r * phi.sin());
    }
    normal.truncate(n);
    let a = Tensor::from_slice(&normal).view([rows, cols]);
    let tall = if rows < cols { a.tr() } else { a };
    let (q, r) = Tensor::linalg_qr(&tall, "reduced");
    let q = q * r.diagonal(0, 0, 1).sign().unsqueeze(0);
    let q = if rows < cols { q.tr() } else { q };
    (q * gain).to_kind(Kind::Float).contiguous()
}

impl Module for Mlp {
    fn forward(&self, xs: &Tensor) -> Tensor {
        Mlp::forward(self, xs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_orthogonal_is_orthogonal_and_reproducible() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (rows, cols) in [(64, 4), (2, 64), (64, 64)] {
            let w = orthogonal(rows, cols, 2.0, &mut rng);
            // The smaller Gram matrix is gain^2 * identity.
            let gram = if rows >= cols {
                w.tr().matmul(&w)
            } else {
                w.matmul(&w.tr())
            };
            let k = rows.min(cols);
            let eye = Tensor::eye(k, (Kind::Float, tch::Device::Cpu)) * 4.0;
            let err = (gram - eye).abs().max().double_value(&[]);
            assert!(err < 1e-4, "{rows}x{cols}: |W^T W - 4 I| = {err}");
        }
        let a = orthogonal(8, 3, 1.0, &mut rand_chacha::ChaCha8Rng::seed_from_u64(9));
        let b = orthogonal(8, 3, 1.0, &mut rand_chacha::ChaCha8Rng::seed_from_u64(9));
        assert_eq!(a, b);
    }

    /// The folded pass equals the plain definition `tanh(x W + b)` layer by layer,
    /// for every stacked member, with their own output widths.
    #[test]
    fn folded_forward_is_the_tanh_mlp() {
        use rand::SeedableRng;
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let policy = MlpConfig {
            output_gain: 3.0,
            ..MlpConfig::policy(5, 3)
        };
        let net =
            Mlp::stacked_seeded(&vs.root(), &[policy, MlpConfig::value(5)], &mut rng).unwrap();
        // Non-zero biases, so the bias folding is exercised.
        tch::no_grad(|| {
            for b in &net.biases {
                b.shallow_clone().copy_(&(b.rand_like() - 0.5));
            }
        });
        let x = Tensor::linspace(-3.0, 3.0, 35, (Kind::Float, tch::Device::Cpu)).view([7, 5]);
        let out = net.forward_stacked(&x);
        assert_eq!(out.size(), [2, 7, 3]);
        for s in 0..2 {
            let mut h = x.shallow_clone();
            for (k, (w, b)) in net.weights.iter().zip(&net.biases).enumerate() {
                h = h.matmul(&w.get(s)) + b.get(s);
                if k + 1 < net.weights.len() {
                    h = h.tanh();
                }
            }
            let diff = (out.get(s) - h).abs().max().double_value(&[]);
            assert!(diff < 1e-5, "member {s}: max |difference| {diff}");
        }
        // The value member's padding columns start (and, untouched, stay) at zero.
        let w_out = net.weights.last().unwrap().get(1);
        assert_eq!(
            w_out
                .narrow(1, 1, 2)
                .abs()
                .sum(Kind::Float)
                .double_value(&[]),
            0.0
        );
        // A single member over leading dimensions equals member 0 of the stack.
        let one = net.forward(&x.view([7, 1, 5]));
        assert_eq!(one.size(), [7, 1, 3]);
        let diff = (one.view([7, 3]) - out.get(0))
            .abs()
            .max()
            .double_value(&[]);
        assert!(diff < 1e-5, "{diff}");
    }

    #[test]
    fn mismatched_members_are_refused() {
        use rand::SeedableRng;
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let wide = MlpConfig {
            hidden: 32,
            ..MlpConfig::value(5)
        };
        let err = Mlp::stacked_seeded(&vs.root(), &[MlpConfig::policy(5, 3), wide], &mut rng)
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "stacked networks disagree on `hidden`: 32 against the first member's 64"
        );
    }

    /// A member with fewer inputs is the MLP on the leading entries: its
    /// outputs ignore the rest, its weights there stay zero and get no
    /// gradient, while the other member reads every entry.
    #[test]
    fn a_member_with_fewer_inputs_reads_only_the_leading_ones() {
        use rand::SeedableRng;
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let net = Mlp::stacked_seeded(
            &vs.root(),
            &[MlpConfig::policy(3, 2), MlpConfig::value(5)],
            &mut rng,
        )
        .unwrap();
        let x = Tensor::linspace(-2.0, 2.0, 20, (Kind::Float, tch::Device::Cpu)).view([4, 5]);
        let y = x.copy();
        let _ = y.narrow(1, 3, 2).fill_(7.0);
        let (a, b) = (net.forward_stacked(&x), net.forward_stacked(&y));
        assert!(a.get(0).equal(&b.get(0)), "member 0 read entries 3 and 4");
        assert!(
            !a.get(1).equal(&b.get(1)),
            "member 1 ignored entries 3 and 4"
        );
        // Member 0 is the plain MLP on the first 3 entries.
        let mut h = x.narrow(1, 0, 3);
        for (k, (w, bias)) in net.weights.iter().zip(&net.biases).enumerate() {
            let w = w.get(0);
            let w = if k == 0 { w.narrow(0, 0, 3) } else { w };
            h = h.matmul(&w) + bias.get(0);
            if k + 1 < net.weights.len() {
                h = h.tanh();
            }
        }
        let diff = (a.get(0) - h).abs().max().double_value(&[]);
        assert!(diff < 1e-5, "{diff}");
        // Its first-layer weights on entries 3 and 4: zero, with zero gradient.
        let first = &net.weights[0];
        net.forward_stacked(&y).sum(Kind::Float).backward();
        let unread = |t: &Tensor| {
            t.get(0)
                .narrow(0, 3, 2)
                .abs()
                .sum(Kind::Float)
                .double_value(&[])
        };
        assert_eq!((unread(first), unread(&first.grad())), (0.0, 0.0));
        assert!(
            first
                .grad()
                .get(1)
                .narrow(0, 3, 2)
                .abs()
                .sum(Kind::Float)
                .double_value(&[])
                > 0.0
        );
        // Counted as stored: both members' first layers are 5 wide.
        assert_eq!(
            stacked_parameter_count(&[MlpConfig::policy(3, 2), MlpConfig::value(5)]),
            2 * (5 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2)
        );
    }
}
