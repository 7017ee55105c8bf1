//! How an update computes the gradient of the PPO loss: the one seam between
//! the algorithm ([`Ppo`](crate::Ppo)) and its two gradient paths, chosen by
//! [`Gradients`]:
//!
//! - [`Gradients::Analytic`] (the default, [`analytic`]): the loss
//!   differentiated by hand, one graph-free pass of the network and
//!   backpropagation written into the optimiser's gradient buffer;
//! - [`Gradients::Autograd`] ([`autograd`]): the loss written with tensor
//!   operations and differentiated by libtorch's autograd, the reference and
//!   test oracle of the other.
//!
//! Both compute the same loss (tested to float rounding): the clipped surrogate,
//! the value loss (clipped or not), the entropy bonus and the imitation term,
//! with the coefficients of [`LossCoefs`].

mod analytic;
mod autograd;
mod path;

use ris_uav_rl::PolicyAction;

use crate::{Adam, Agent, Gradients, PpoError};

use analytic::Analytic;
use autograd::Autograd;
pub(crate) use path::{GradientPath, LossCoefs, LossStats};

/// The gradient path `kind` for `agent`, whose variables `adam` optimises.
pub(crate) fn gradient_path<A: PolicyAction>(
    kind: Gradients,
    agent: &Agent<A>,
    adam: &mut Adam,
) -> Result<Box<dyn GradientPath<A>>, PpoError> {
    Ok(match kind {
        Gradients::Analytic => Box::new(Analytic::new(agent, adam)?),
        Gradients::Autograd => Box::new(Autograd::default()),
    })
}
