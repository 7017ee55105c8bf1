//! Adam (Kingma & Ba 2015) written out on libtorch tensors, so that its moment
//! estimates can be checkpointed (tch's built-in optimiser does not expose them)
//! and every detail is visible. Same update as `torch.optim.Adam` (no weight decay,
//! no AMSGrad), plus global gradient-norm clipping as `clip_grad_norm_`.

use std::collections::HashMap;

use tch::{Kind, Tensor, nn::VarStore};

use crate::PpoError;

/// Adam's state for every trainable variable of a [`VarStore`].
#[derive(Debug)]
pub struct Adam {
    names: Vec<String>,
    params: Vec<Tensor>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    step: u64,
    beta1: f64,
    beta2: f64,
    eps: f64,
}

impl Adam {
    /// Zero moments for every trainable variable of `vs`, in name order.
    pub fn new(vs: &VarStore, beta1: f64, beta2: f64, eps: f64) -> Self {
        let mut named: Vec<(String, Tensor)> = vs
            .variables()
            .into_iter()
            .filter(|(_, t)| t.requires_grad())
            .collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let (names, params): (Vec<_>, Vec<_>) = named.into_iter().unzip();
        let zeros = |p: &Tensor| p.zeros_like();
        Adam {
            m: params.iter().map(zeros).collect(),
            v: params.iter().map(zeros).collect(),
            names,
            params,
            step: 0,
            beta1,
            beta2,
            eps,
        }
    }

    /// Number of updates taken so far.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Zeroes every gradient.
    pub fn zero_grad(&mut self) {
        for p in &mut self.params {
            p.zero_grad();
        }
    }

    /// Scales all gradients so their global L2 norm is at most `max`, and returns
    /// the norm before scaling.
    pub fn clip_grad_norm(&mut self, max: f64) -> f64 {
        tch::no_grad(|| {
            let norms: Vec<Tensor> = self
                .params
                .iter()
                .map(|p| p.grad())
                .filter(|g| g.defined())
                .map(|g| g.norm())
                .collect();
            if norms.is_empty() {
                return 0.0;
            }
            let total = Tensor::stack(&norms, 0).norm().double_value(&[]);
            let coef = max / (total + 1e-6);
            if coef < 1.0 {
                for p in &self.params {
                    let mut g = p.grad();
                    if g.defined() {
                        let _ = g.g_mul_scalar_(coef);
                    }
                }
            }
            total
        })
    }

    /// One Adam update with learning rate `lr`.
    pub fn step(&mut self, lr: f64) {
        self.step += 1;
        let t = self.step as i32;
        let bias1 = 1.0 - self.beta1.powi(t);
        let bias2_sqrt = (1.0 - self.beta2.powi(t)).sqrt();
        tch::no_grad(|| {
            for ((p, m), v) in self.params.iter_mut().zip(&mut self.m).zip(&mut self.v) {
                let g = p.grad();
                if !g.defined() {
                    continue;
                }
                // m <- b1 m + (1-b1) g ; v <- b2 v + (1-b2) g^2
                let _ = m.lerp_(&g, 1.0 - self.beta1);
                let _ = v.lerp_(&g.square(), 1.0 - self.beta2);
                // p <- p - lr/bias1 * m / (sqrt(v)/sqrt(bias2) + eps)
                let denom = v.sqrt() / bias2_sqrt + self.eps;
                let update = (&*m / denom) * (lr / bias1);
                let _ = p.f_sub_(&update);
            }
        });
    }

    /// The moments as named tensors (`adam.m/<var>`, `adam.v/<var>`), for checkpoints.
    pub fn state(&self) -> Vec<(String, Tensor)> {
        let mut out = Vec::with_capacity(2 * self.names.len());
        for ((name, m), v) in self.names.iter().zip(&self.m).zip(&self.v) {
            out.push((format!("adam.m/{name}"), m.shallow_clone()));
            out.push((format!("adam.v/{name}"), v.shallow_clone()));
        }
        out
    }

    /// Restores the moments from `tensors` (as written by [`state`](Self::state))
    /// and the step count.
    pub fn load_state(
        &mut self,
        tensors: &HashMap<String, Tensor>,
        step: u64,
        path: &str,
    ) -> Result<(), PpoError> {
        for ((name, m), v) in self.names.iter().zip(&mut self.m).zip(&mut self.v) {
            for (prefix, dst) in [("adam.m", &mut *m), ("adam.v", &mut *v)] {
                let key = format!("{prefix}/{name}");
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
        }
        self.step = step;
        Ok(())
    }
}
