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

/// A multilayer perceptron with orthogonally initialised weights and zero biases.
#[derive(Debug)]
pub struct Mlp {
    layers: Vec<nn::Linear>,
}

impl Mlp {
    /// Creates the network's variables under `path` (named `l0`, `l1`, ...).
    pub fn new(path: &nn::Path, config: &MlpConfig) -> Result<Self, PpoError> {
        config.validate()?;
        Self::build(path, config, |gain| nn::Init::Orthogonal { gain })
    }

    /// As [`new`](Self::new), but the orthogonal weights come from `rng` instead
    /// of libtorch's global generator, so concurrent code (parallel tests, other
    /// threads) cannot change them: same `rng` state, same weights.
    pub fn new_seeded<R: RngCore + ?Sized>(
        path: &nn::Path,
        config: &MlpConfig,
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        config.validate()?;
        let zero = MlpConfig {
            hidden_gain: 1.0,
            output_gain: 1.0,
            ..config.clone()
        };
        let mut net = Self::build(path, &zero, |_| nn::Init::Const(0.0))?;
        let last = net.layers.len() - 1;
        for (i, layer) in net.layers.iter_mut().enumerate() {
            let gain = if i == last {
                config.output_gain
            } else {
                config.hidden_gain
            };
            let size = layer.ws.size();
            let w = orthogonal(size[0], size[1], gain, rng);
            tch::no_grad(|| layer.ws.f_copy_(&w))?;
        }
        Ok(net)
    }

    fn build(
        path: &nn::Path,
        config: &MlpConfig,
        init: impl Fn(f64) -> nn::Init,
    ) -> Result<Self, PpoError> {
        let mut layers = Vec::with_capacity(config.hidden_layers + 1);
        let mut width = config.inputs;
        for i in 0..=config.hidden_layers {
            let last = i == config.hidden_layers;
            let (out, gain) = if last {
                (config.outputs, config.output_gain)
            } else {
                (config.hidden, config.hidden_gain)
            };
            let layer_config = nn::LinearConfig {
                ws_init: init(gain),
                bs_init: Some(nn::Init::Const(0.0)),
                bias: true,
            };
            layers.push(nn::linear(path / format!("l{i}"), width, out, layer_config));
            width = out;
        }
        Ok(Mlp { layers })
    }

    /// Applies the network to a batch `[batch, inputs]`, giving `[batch, outputs]`.
    pub fn forward(&self, input: &Tensor) -> Tensor {
        let last = self.layers.len() - 1;
        self.layers
            .iter()
            .enumerate()
            .fold(input.shallow_clone(), |x, (i, layer)| {
                let y = layer.forward(&x);
                if i == last { y } else { tanh(&y) }
            })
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

/// `tanh(x)` computed as `2 sigmoid(2x) - 1` (the same function): this libtorch's
/// CPU `tanh` kernel is about 4x slower than its `sigmoid` (68 µs against 15 µs
/// on a 256 x 64 batch), and the hidden activations dominate the update's time.
pub fn tanh(x: &Tensor) -> Tensor {
    (x * 2.0).sigmoid() * 2.0 - 1.0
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

    #[test]
    fn tanh_via_sigmoid_is_tanh() {
        let x = Tensor::linspace(-20.0, 20.0, 4001, (tch::Kind::Float, tch::Device::Cpu));
        let diff = (tanh(&x) - x.tanh()).abs().max().double_value(&[]);
        assert!(diff < 3e-7, "max |difference| {diff}");
    }
}
