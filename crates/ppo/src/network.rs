//! The paper's feed-forward network: 3 linear layers, 64 hidden units, `tanh`.

use tch::{Tensor, nn, nn::Module};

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
                ws_init: nn::Init::Orthogonal { gain },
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
                if i == last { y } else { y.tanh() }
            })
    }
}

impl Module for Mlp {
    fn forward(&self, xs: &Tensor) -> Tensor {
        Mlp::forward(self, xs)
    }
}
