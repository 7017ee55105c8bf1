//! An [`Mlp`]'s passes without autograd, for the hand-differentiated loss: a
//! forward pass that keeps its hidden activations ([`forward_traced`]) and
//! backpropagation written out ([`backward_into`]) into the optimiser's
//! gradient slots.

use tch::{Kind, Tensor};

use crate::Mlp;

/// The hidden activations of a [`forward_traced`] pass, which [`backward_into`]
/// needs.
#[derive(Debug)]
pub(crate) struct Activations {
    /// The input, `[S, N, inputs]` (one batch expanded over the members).
    input: Tensor,
    /// `h_k = tanh(z_k)` of every hidden layer, `[S, N, hidden]`.
    hidden: Vec<Tensor>,
}

/// Every member of `mlp` on the batch `[N, inputs]`, without autograd, giving
/// the outputs **transposed**, `[S, outputs, N]`, and the hidden activations for
/// [`backward_into`] (references to tensors the pass makes anyway: dropping them
/// is all inference needs).
///
/// Same function as [`Mlp::forward_stacked`] (equal to float rounding,
/// tested), computed for speed without a graph: `tanh(z)` as `2 sigmoid(2z) - 1`
/// with the factor 2 in the matrix product's `alpha` and `beta`, and the output
/// layer as `W^T h^T`, because libtorch's CPU matrix product is about 5x slower
/// for a skinny right factor (64 x 2) than for a skinny left one here.
pub(crate) fn forward_traced(mlp: &Mlp, input: &Tensor) -> (Tensor, Activations) {
    let _guard = tch::no_grad_guard();
    let x = mlp.expanded(input);
    let last = mlp.depth() - 1;
    let mut hidden = Vec::with_capacity(last);
    let mut h = x.shallow_clone();
    for (w, b) in mlp.layers().take(last) {
        let mut s = b.baddbmm(&h, w, 2.0, 2.0);
        let _ = s.sigmoid_().g_mul_scalar_(2.0).g_sub_scalar_(1.0);
        hidden.push(s.shallow_clone());
        h = s;
    }
    let (w_out, b_out) = mlp.layers().last().expect("an Mlp has at least one layer");
    let out_t = b_out
        .transpose(1, 2)
        .baddbmm(&w_out.transpose(1, 2), &h.transpose(1, 2), 1.0, 1.0);
    (out_t, Activations { input: x, hidden })
}

/// The gradient of a loss with respect to every weight and bias of `mlp`,
/// given the loss's gradient `d_out_t` with respect to the transposed outputs
/// `[S, outputs, N]` of the traced pass; written into `grads` (shaped like
/// [`Mlp::parameters`]: layer by layer, weight then bias).
///
/// Backpropagation written out: for the output layer `dW = h^T dY`,
/// `db = sum_n dY`, `dh = dY W^T`; through a hidden layer `dz = dh (1 - h^2)`
/// (`tanh' = 1 - tanh^2`), then the same for its weights. Tested equal to
/// libtorch's autograd.
pub(crate) fn backward_into(mlp: &Mlp, trace: &Activations, d_out_t: &Tensor, grads: &[Tensor]) {
    let _guard = tch::no_grad_guard();
    let weights: Vec<&Tensor> = mlp.layers().map(|(w, _)| w).collect();
    let last = weights.len() - 1;
    let (grad_w, grad_b) = (|k: usize| &grads[2 * k], |k: usize| &grads[2 * k + 1]);
    let below = |k: usize| {
        if k == 0 {
            &trace.input
        } else {
            &trace.hidden[k - 1]
        }
    };
    let (s, out) = (mlp.members(), d_out_t.size()[1]);
    // [S, 1, out] and [S, out, 1] share one memory layout.
    let _ = d_out_t.sum_intlist_out(
        &grad_b(last).view([s, out, 1]),
        [2i64].as_slice(),
        true,
        Kind::Float,
    );
    let d_w_t = d_out_t.bmm(below(last));
    grad_w(last).shallow_clone().copy_(&d_w_t.transpose(1, 2));
    let mut dh = d_out_t.transpose(1, 2).bmm(&weights[last].transpose(1, 2));
    for k in (0..last).rev() {
        let dz = Tensor::tanh_backward(&dh, &trace.hidden[k]);
        let _ = dz.sum_intlist_out(grad_b(k), [1i64].as_slice(), true, Kind::Float);
        let _ = below(k).transpose(1, 2).bmm_out(grad_w(k), &dz);
        if k > 0 {
            dh = dz.bmm(&weights[k].transpose(1, 2));
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use tch::nn;

    use super::*;
    use crate::MlpConfig;

    /// The traced (graph-free) pass equals the autograd pass, and its hand-written
    /// backward pass equals autograd's gradients, for 1 to 3 hidden layers.
    #[test]
    fn traced_pass_and_backward_equal_autograd() {
        for layers in 1..=3 {
            let vs = nn::VarStore::new(tch::Device::Cpu);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(layers as u64);
            let configs = [
                MlpConfig {
                    hidden: 8,
                    hidden_layers: layers,
                    output_gain: 2.0,
                    ..MlpConfig::policy(3, 4)
                },
                MlpConfig {
                    hidden: 8,
                    hidden_layers: layers,
                    ..MlpConfig::value(3)
                },
            ];
            let net = Mlp::stacked_seeded(&vs.root(), &configs, &mut rng).unwrap();
            tch::no_grad(|| {
                for (_, b) in net.layers() {
                    b.shallow_clone().copy_(&(b.rand_like() - 0.5));
                }
            });
            let x = Tensor::linspace(-2.0, 2.0, 30, (Kind::Float, tch::Device::Cpu)).view([10, 3]);
            let out = net.forward_stacked(&x);
            let (out_t, trace) = forward_traced(&net, &x);
            let diff = (out_t.transpose(1, 2) - &out).abs().max().double_value(&[]);
            assert!(diff < 1e-5, "{layers} layers: outputs differ by {diff}");
            // A loss sum(out * G) has gradient G with respect to the outputs.
            let g =
                Tensor::linspace(-1.0, 1.0, 80, (Kind::Float, tch::Device::Cpu)).view([2, 10, 4]);
            (&out * &g).sum(Kind::Float).backward();
            let grads: Vec<Tensor> = net.parameters().iter().map(|p| p.zeros_like()).collect();
            backward_into(&net, &trace, &g.transpose(1, 2).contiguous(), &grads);
            let weights = net.layers().map(|(w, _)| w).zip(grads.iter().step_by(2));
            let biases = net
                .layers()
                .map(|(_, b)| b)
                .zip(grads.iter().skip(1).step_by(2));
            for (k, (var, got)) in weights.chain(biases).enumerate() {
                let want = var.grad();
                let diff = (got - &want).abs().max().double_value(&[]);
                let scale = want.abs().max().double_value(&[]);
                assert!(
                    scale > 1e-3 && diff < 1e-5 * scale.max(1.0),
                    "{layers} layers, tensor {k}: differs by {diff} (scale {scale})"
                );
            }
        }
    }
}
