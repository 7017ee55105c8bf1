//! Adam (Kingma & Ba 2015) written out on libtorch tensors, so that its moment
//! estimates can be checkpointed (tch's built-in optimiser does not expose them)
//! and every detail is visible. Same update as `torch.optim.Adam` (no weight decay,
//! no AMSGrad), plus global gradient-norm clipping as `clip_grad_norm_`.

use std::collections::HashMap;

use tch::{Device, Kind, Tensor, nn::VarStore};

use crate::PpoError;

/// Adam's state for every trainable variable of a [`VarStore`].
///
/// The variables, their gradients and both moments live in four flat buffers
/// (each variable re-pointed at its slice of the parameter buffer with
/// `set_data`, its gradient likewise after the first backward pass), so zeroing,
/// clipping and the update are a handful of libtorch calls whatever the number
/// of variables: per-call overhead, not arithmetic, dominates these small
/// networks' updates. Every variable is expected to take part in every loss; one
/// that does not gets a zero gradient (its moments decay), where
/// `torch.optim.Adam` would skip it. Use one `Adam` per `VarStore`: a second one
/// re-points the variables at its own buffer, and the first then updates a
/// buffer nobody reads.
#[derive(Debug)]
pub struct Adam {
    names: Vec<String>,
    params: Vec<Tensor>,
    /// `(offset, length)` of each variable in the flat buffers.
    spans: Vec<(i64, i64)>,
    flat_params: Tensor,
    flat_grads: Tensor,
    /// Whether every variable's gradient already points into `flat_grads`.
    grads_bound: bool,
    m: Tensor,
    v: Tensor,
    step: u64,
    beta1: f64,
    beta2: f64,
    eps: f64,
}

impl Adam {
    /// Zero moments for every trainable variable of `vs`, in name order; the
    /// variables keep their values but now share one buffer.
    pub fn new(vs: &VarStore, beta1: f64, beta2: f64, eps: f64) -> Self {
        let mut named: Vec<(String, Tensor)> = vs
            .variables()
            .into_iter()
            .filter(|(_, t)| t.requires_grad())
            .collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let (names, mut params): (Vec<_>, Vec<_>) = named.into_iter().unzip();
        let mut spans = Vec::with_capacity(params.len());
        let mut total = 0;
        for p in &params {
            let n = p.numel() as i64;
            spans.push((total, n));
            total += n;
        }
        let options = (Kind::Float, Device::Cpu);
        let flat_params = Tensor::zeros([total], options);
        tch::no_grad(|| {
            for (p, &(offset, n)) in params.iter_mut().zip(&spans) {
                let slot = flat_params.narrow(0, offset, n).view(p.size().as_slice());
                slot.shallow_clone().copy_(p);
                p.set_data(&slot);
            }
        });
        Adam {
            names,
            params,
            spans,
            flat_grads: Tensor::zeros([total], options),
            grads_bound: false,
            m: Tensor::zeros([total], options),
            v: Tensor::zeros([total], options),
            flat_params,
            step: 0,
            beta1,
            beta2,
            eps,
        }
    }

    /// Each variable's name and its slice of the flat buffer `flat` (one of
    /// the parameter, gradient or moment buffers), shaped like the variable.
    fn views<'a>(&'a self, flat: &'a Tensor) -> impl Iterator<Item = (&'a String, Tensor)> + 'a {
        self.names.iter().zip(&self.params).zip(&self.spans).map(
            move |((name, p), &(offset, n))| {
                (name, flat.narrow(0, offset, n).view(p.size().as_slice()))
            },
        )
    }

    /// Number of updates taken so far.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Points every variable's gradient at its slice of `flat_grads` (copying
    /// what the backward pass wrote), once every gradient exists; later backward
    /// passes then accumulate into the flat buffer in place.
    fn bind_grads(&mut self) {
        if self.grads_bound {
            return;
        }
        tch::no_grad(|| {
            for (p, (_, mut slot)) in self.params.iter().zip(self.views(&self.flat_grads)) {
                let mut g = p.grad();
                if g.defined() {
                    slot.copy_(&g);
                    g.set_data(&slot);
                } else {
                    let _ = slot.zero_();
                }
            }
        });
        self.grads_bound = self.params.iter().all(|p| p.grad().defined());
    }

    /// The gradient slots in the flat gradient buffer of `vars`, for code that
    /// computes gradients itself instead of calling `backward`: every variable
    /// this optimiser updates, each once, in any order (the slots come in that
    /// order). A variable is recognised by its data, which lives in the flat
    /// parameter buffer, so callers pass their own tensors and no names. From
    /// then on [`clip_grad_norm`](Self::clip_grad_norm) and [`step`](Self::step)
    /// read the buffer as it is (autograd's `.grad` is no longer consulted), so
    /// every slot must be written before each step.
    pub(crate) fn gradient_slots(&mut self, vars: &[&Tensor]) -> Result<Vec<Tensor>, PpoError> {
        let mismatch = || PpoError::LengthMismatch {
            field: "gradient slots",
            got: vars.len(),
            expected: self.params.len(),
        };
        if vars.len() != self.params.len() {
            return Err(mismatch());
        }
        let mut taken = vec![false; self.params.len()];
        let mut slots = Vec::with_capacity(vars.len());
        for var in vars {
            let k = (0..self.params.len())
                .find(|&k| {
                    let p = &self.params[k];
                    !taken[k] && p.data_ptr() == var.data_ptr() && p.size() == var.size()
                })
                .ok_or_else(mismatch)?;
            taken[k] = true;
            let (offset, n) = self.spans[k];
            slots.push(
                self.flat_grads
                    .narrow(0, offset, n)
                    .view(var.size().as_slice()),
            );
        }
        self.grads_bound = true;
        Ok(slots)
    }

    /// Every variable's name and its slot in the flat gradient buffer.
    #[cfg(test)]
    pub(crate) fn gradients_by_name(&self) -> Vec<(String, Tensor)> {
        self.views(&self.flat_grads)
            .map(|(name, slot)| (name.clone(), slot))
            .collect()
    }

    /// Zeroes every gradient.
    pub fn zero_grad(&mut self) {
        if self.grads_bound {
            let _ = self.flat_grads.zero_();
        } else {
            for p in &mut self.params {
                p.zero_grad();
            }
        }
    }

    /// Scales all gradients so their global L2 norm is at most `max`, and returns
    /// the norm before scaling.
    pub fn clip_grad_norm(&mut self, max: f64) -> f64 {
        self.bind_grads();
        tch::no_grad(|| {
            let total = self.flat_grads.norm().double_value(&[]);
            let coef = max / (total + 1e-6);
            if coef < 1.0 {
                let _ = self.flat_grads.g_mul_scalar_(coef);
            }
            total
        })
    }

    /// One Adam update with learning rate `lr`.
    pub fn step(&mut self, lr: f64) {
        self.bind_grads();
        self.step += 1;
        let t = self.step as i32;
        let bias1 = 1.0 - self.beta1.powi(t);
        let bias2_sqrt = (1.0 - self.beta2.powi(t)).sqrt();
        let g = &self.flat_grads;
        tch::no_grad(|| {
            // m <- b1 m + (1-b1) g ; v <- b2 v + (1-b2) g^2
            let _ = self.m.lerp_(g, 1.0 - self.beta1);
            let _ = self.v.lerp_(&g.square(), 1.0 - self.beta2);
            // p <- p - lr/bias1 * m / (sqrt(v)/sqrt(bias2) + eps), as
            // p + m / d with d = -(bias1/lr) (sqrt(v)/sqrt(bias2) + eps).
            let mut denom = self.v.sqrt();
            let _ = denom
                .g_div_scalar_(bias2_sqrt)
                .g_add_scalar_(self.eps)
                .g_mul_scalar_(-bias1 / lr);
            let _ = self.flat_params.addcdiv_(&self.m, &denom);
        });
    }

    /// The moments as named tensors (`adam.m/<var>`, `adam.v/<var>`), for checkpoints.
    pub fn state(&self) -> Vec<(String, Tensor)> {
        let moments = self.views(&self.m).zip(self.views(&self.v));
        moments
            .flat_map(|((name, m), (_, v))| {
                [(format!("adam.m/{name}"), m), (format!("adam.v/{name}"), v)]
            })
            .collect()
    }

    /// Restores the moments from `tensors` (as written by [`state`](Self::state))
    /// and the step count.
    pub fn load_state(
        &mut self,
        tensors: &HashMap<String, Tensor>,
        step: u64,
        path: &str,
    ) -> Result<(), PpoError> {
        // `state` gives every moment's key and a view of its slice, in order.
        for (key, mut dst) in self.state() {
            let src = tensors.get(&key).ok_or_else(|| PpoError::Checkpoint {
                path: path.to_string(),
                reason: format!("tensor `{key}` is missing"),
            })?;
            if src.size() != dst.size() {
                return Err(PpoError::CheckpointMismatch {
                    what: format!("shape of `{key}`"),
                    checkpoint: format!("{:?}", src.size()),
                    current: format!("{:?}", dst.size()),
                });
            }
            tch::no_grad(|| dst.f_copy_(&src.to_kind(Kind::Float)))?;
        }
        self.step = step;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use tch::nn::{self, OptimizerConfig};

    use crate::{Mlp, MlpConfig};

    /// Two identical stacked networks and a regression loss on them.
    fn setup() -> (VarStore, Mlp, Tensor, Tensor) {
        let vs = VarStore::new(Device::Cpu);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let net = Mlp::stacked_seeded(
            &vs.root(),
            &[MlpConfig::policy(3, 2), MlpConfig::value(3)],
            &mut rng,
        )
        .unwrap();
        let x = Tensor::linspace(-1.0, 1.0, 48, (Kind::Float, Device::Cpu)).view([16, 3]);
        let y = (&x * 2.0).sin().narrow(1, 0, 2);
        (vs, net, x, y)
    }

    fn loss(net: &Mlp, x: &Tensor, y: &Tensor) -> Tensor {
        let out = net.forward_stacked(x);
        (out.get(0) - y).square().mean(Kind::Float)
            + out.get(1).select(1, 0).square().mean(Kind::Float)
    }

    /// The flat-buffer Adam, with global-norm clipping, follows libtorch's own
    /// Adam (with `clip_grad_norm`) step for step, and the networks keep their
    /// values when the buffers are bound.
    #[test]
    fn matches_libtorch_adam_with_clipping() {
        let (vs_a, net_a, x, y) = setup();
        let (vs_b, net_b, _, _) = setup();
        let before = loss(&net_a, &x, &y).double_value(&[]);
        let mut ours = Adam::new(&vs_a, 0.9, 0.999, 1e-5);
        assert_eq!(loss(&net_a, &x, &y).double_value(&[]), before);
        let mut theirs = nn::Adam {
            beta1: 0.9,
            beta2: 0.999,
            wd: 0.0,
            eps: 1e-5,
            amsgrad: false,
        }
        .build(&vs_b, 3e-3)
        .unwrap();
        let mut clipped = 0;
        for _ in 0..30 {
            ours.zero_grad();
            loss(&net_a, &x, &y).backward();
            let norm_a = ours.clip_grad_norm(0.5);
            ours.step(3e-3);
            theirs.zero_grad();
            loss(&net_b, &x, &y).backward();
            theirs.clip_grad_norm(0.5);
            theirs.step();
            clipped += usize::from(norm_a > 0.5);
        }
        assert!(clipped > 0, "the test should exercise clipping");
        let (a, b) = (vs_a.variables(), vs_b.variables());
        for (name, va) in &a {
            let diff = (va - &b[name]).abs().max().double_value(&[]);
            assert!(diff < 1e-5, "{name}: max |difference| {diff}");
        }
        assert!(loss(&net_a, &x, &y).double_value(&[]) < before);
        assert_eq!(ours.steps(), 30);
    }
}
