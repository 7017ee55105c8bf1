//! The seam between the agent's networks and the gradient paths: [`Network`],
//! a policy-and-value network with the passes both paths need. Implemented by
//! the paper's stacked policy and value MLPs ([`MlpPair`]) and by the
//! [`ItemScorer`](crate::ItemScorer).
//!
//! This module lies below both the [`Agent`](crate::Agent), which holds its
//! network through the trait, and [`crate::grad`], which differentiates
//! through it: neither needs to know which network it has.

mod mlp;

use std::fmt;
use std::panic::{RefUnwindSafe, UnwindSafe};

use rand::RngCore;
use tch::{Tensor, nn};

use crate::{Adam, Mlp, MlpConfig, PpoError};

/// A policy-and-value network: policy logits and a value per observation,
/// through autograd ([`logits_and_values`](Self::logits_and_values)) or
/// without a graph and differentiated by hand
/// ([`forward_traced`](Self::forward_traced), then [`backward`](Self::backward)).
///
/// The supertraits keep [`Agent`](crate::Agent), which holds a
/// `Box<dyn Network>`, `Send` and unwind-safe, as it was with concrete fields.
pub(crate) trait Network: fmt::Debug + Send + UnwindSafe + RefUnwindSafe {
    /// Policy logits `[B, logits_len]` and values `[B]` of observations
    /// `[B, observation_len]`, differentiable.
    fn logits_and_values(&self, obs: &Tensor) -> (Tensor, Tensor);

    /// The same function on observations `[N, observation_len]`, without a
    /// graph: the logits into `out.logits` (`[N, logits_len]`, row-major) and
    /// the values into `out.values` (`[N]`), in `f64`. The returned trace is
    /// what [`backward`](Self::backward) needs; inference just drops it.
    fn forward_traced(&self, obs: &Tensor, out: &mut Outputs) -> Result<Trace, PpoError>;

    /// The trainable variables, in the order [`backward`](Self::backward)
    /// writes their gradients (see [`ParamGrads::bind`]).
    fn parameters(&self) -> Vec<&Tensor>;

    /// The gradient of a loss with respect to every parameter, given its
    /// gradient with respect to the logits (`d_logits`, laid out as
    /// `out.logits`) and values (`d_values`) of the traced pass that gave
    /// `trace` and `out`; written into `grads` (replacing what was there).
    fn backward(
        &self,
        trace: Trace,
        out: &mut Outputs,
        d_logits: &[f64],
        d_values: &[f64],
        grads: &ParamGrads,
    );
}

/// What a [`Network::forward_traced`] pass keeps for its backward pass: the
/// hidden activations of the network's MLP and the shape of its outputs.
#[derive(Debug)]
pub(crate) struct Trace {
    activations: mlp::Activations,
    /// `[S, outputs, N]` of the MLP's transposed outputs.
    shape: Vec<i64>,
}

impl Trace {
    /// Outputs per member of the MLP's transposed outputs (`outputs` of `[S, outputs, N]`).
    pub(crate) fn rows(&self) -> usize {
        self.shape[1] as usize
    }

    /// Columns of the MLP's transposed outputs (`N` of `[S, outputs, N]`).
    pub(crate) fn columns(&self) -> usize {
        self.shape[2] as usize
    }
}

/// A network's outputs of a traced pass and the buffers its passes reuse
/// between minibatches (so an update allocates none of them).
#[derive(Debug, Default)]
pub(crate) struct Outputs {
    /// Policy logits `[N, logits_len]`, row-major.
    pub logits: Vec<f64>,
    /// Values `[N]`.
    pub values: Vec<f64>,
    /// The MLP's transposed outputs `[S, outputs, N]`, flat.
    pub(crate) raw: Vec<f32>,
    /// The loss's gradient with respect to `raw`, same layout.
    pub(crate) d_raw: Vec<f32>,
    /// Per-sample quantities of the pass the backward pass reuses (the item
    /// scorer's attention weights).
    pub(crate) pool: Vec<f64>,
    /// Scratch for the backward pass through the pooling.
    pub(crate) d_pool: Vec<f64>,
}

impl Outputs {
    /// The traced pass of `mlp` on `input` `[N, inputs]`: its transposed
    /// outputs copied into `raw`, and the trace.
    pub(crate) fn run_mlp(&mut self, mlp: &Mlp, input: &Tensor) -> Result<Trace, PpoError> {
        let (out_t, activations) = mlp::forward_traced(mlp, input);
        let shape = out_t.size();
        let numel = shape.iter().product::<i64>() as usize;
        self.raw.resize(numel, 0.0);
        out_t.f_copy_data(&mut self.raw, numel)?;
        Ok(Trace { activations, shape })
    }

    /// `d_raw` sized like `raw`, zeroed when it was not (entries a network
    /// does not write then stay zero).
    pub(crate) fn d_raw_sized(&mut self) -> &mut [f32] {
        if self.d_raw.len() != self.raw.len() {
            self.d_raw = vec![0.0; self.raw.len()];
        }
        &mut self.d_raw
    }

    /// Backpropagates `d_raw` through `mlp`, whose traced pass gave `trace`,
    /// into `grads` (the MLP's parameters, layer by layer, weight then bias).
    pub(crate) fn backward_mlp(&self, mlp: &Mlp, trace: Trace, grads: &[Tensor]) {
        let d_out_t = Tensor::from_slice(&self.d_raw).view(trace.shape.as_slice());
        mlp::backward_into(mlp, &trace.activations, &d_out_t, grads);
    }
}

/// A network's gradient slots in an [`Adam`]'s flat gradient buffer, one per
/// [`Network::parameters`] entry, in that order.
#[derive(Debug)]
pub(crate) struct ParamGrads(Vec<Tensor>);

impl ParamGrads {
    /// The slots of `net`'s parameters in `adam`, which must optimise exactly
    /// those variables (from then on Adam reads the gradients written there,
    /// see [`Adam::gradient_slots`]).
    pub(crate) fn bind(net: &dyn Network, adam: &mut Adam) -> Result<Self, PpoError> {
        Ok(ParamGrads(adam.gradient_slots(&net.parameters())?))
    }

    /// The slots, in the network's parameter order.
    pub(crate) fn slots(&self) -> &[Tensor] {
        &self.0
    }
}

/// The paper's separate policy and value MLPs, stacked into one [`Mlp`]
/// (member 0 the policy, member 1 the value): the logits are member 0's
/// outputs, the value is member 1's first output.
#[derive(Debug)]
pub(crate) struct MlpPair {
    mlp: Mlp,
    /// The policy's outputs (the logits' width).
    logits: i64,
}

impl MlpPair {
    /// The `[policy, value]` networks stacked under `path` (see
    /// [`Mlp::stacked_seeded`]); the policy's outputs are the logits.
    pub(crate) fn new_seeded<R: RngCore + ?Sized>(
        path: &nn::Path,
        [policy, value]: &[MlpConfig; 2],
        rng: &mut R,
    ) -> Result<Self, PpoError> {
        let mlp = Mlp::stacked_seeded(path, &[policy.clone(), value.clone()], rng)?;
        Ok(MlpPair {
            mlp,
            logits: policy.outputs,
        })
    }
}

impl Network for MlpPair {
    fn logits_and_values(&self, obs: &Tensor) -> (Tensor, Tensor) {
        let out = self.mlp.forward_stacked(obs);
        (
            out.get(0).narrow(1, 0, self.logits),
            out.get(1).select(1, 0),
        )
    }

    fn forward_traced(&self, obs: &Tensor, out: &mut Outputs) -> Result<Trace, PpoError> {
        let trace = out.run_mlp(&self.mlp, obs)?;
        let (width, rows, len) = (self.logits as usize, trace.rows(), trace.columns());
        out.logits.resize(len * width, 0.0);
        out.values.resize(len, 0.0);
        // Member 0's rows are the logits, member 1's first row the value.
        for (b, (logits, value)) in out
            .logits
            .chunks_exact_mut(width)
            .zip(&mut out.values)
            .enumerate()
        {
            for (j, l) in logits.iter_mut().enumerate() {
                *l = f64::from(out.raw[j * len + b]);
            }
            *value = f64::from(out.raw[rows * len + b]);
        }
        Ok(trace)
    }

    fn parameters(&self) -> Vec<&Tensor> {
        self.mlp.parameters()
    }

    fn backward(
        &self,
        trace: Trace,
        out: &mut Outputs,
        d_logits: &[f64],
        d_values: &[f64],
        grads: &ParamGrads,
    ) {
        let (width, rows, len) = (self.logits as usize, trace.rows(), trace.columns());
        // Entries outside the logits and the value stay zero.
        let d_raw = out.d_raw_sized();
        for (i, (d_logits, &dv)) in d_logits.chunks_exact(width).zip(d_values).enumerate() {
            for (j, d) in d_logits.iter().enumerate() {
                d_raw[j * len + i] = *d as f32;
            }
            d_raw[rows * len + i] = dv as f32;
        }
        out.backward_mlp(&self.mlp, trace, grads.slots());
    }
}
