//! [`PolicyAction`]: how a learner's sample (a choice and a subset) becomes an
//! environment's action.

use crate::{ActionSpace, RlError};

/// An environment action type that a learner's policy can produce.
///
/// Every policy sample has two parts: a `choice` (an index into the first part of
/// the action space) and a `subset` (distinct item indices, in draw order; empty
/// for [`ActionSpace::Discrete`]). This trait maps them onto the environment's own
/// action type, so a learner is generic over [`Environment`](crate::Environment)s
/// whose actions implement it.
///
/// ```
/// use ris_uav_rl::{ActionSpace, PolicyAction, RlError};
///
/// // A task whose action is a choice and a set of items, as the learner samples it.
/// #[derive(Clone, Debug, PartialEq)]
/// struct Pick { lane: usize, items: Vec<usize> }
///
/// impl PolicyAction for Pick {
///     fn initial(space: &ActionSpace) -> Result<Self, RlError> {
///         match space {
///             ActionSpace::ChoiceAndSubset { choices: 3, .. } => Ok(Pick { lane: 0, items: vec![] }),
///             other => Err(RlError::UnsupportedActionSpace { action: "Pick", space: format!("{other:?}") }),
///         }
///     }
///     fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), RlError> {
///         if choice >= 3 {
///             return Err(RlError::UnknownChoice { choice, n: 3 });
///         }
///         self.lane = choice;
///         self.items.clear();
///         self.items.extend_from_slice(subset);
///         Ok(())
///     }
/// }
///
/// let space = ActionSpace::ChoiceAndSubset { choices: 3, items: 8, max_chosen: 2 };
/// let mut a = Pick::initial(&space)?;
/// a.assign(2, &[5, 1])?;
/// assert_eq!(a, Pick { lane: 2, items: vec![5, 1] });
/// assert!(a.assign(3, &[]).is_err());
/// # Ok::<(), RlError>(())
/// ```
pub trait PolicyAction: Clone + Sized {
    /// An action to fill buffers with before the first sample, after checking
    /// that this type can act in `space` (else [`RlError::UnsupportedActionSpace`]).
    fn initial(space: &ActionSpace) -> Result<Self, RlError>;

    /// Overwrites `self` with the sample (reusing its allocations); a choice
    /// the type has no action for is [`RlError::UnknownChoice`].
    fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), RlError>;
}

/// A plain discrete action, for [`ActionSpace::Discrete`] (e.g. CartPole).
impl PolicyAction for usize {
    fn initial(space: &ActionSpace) -> Result<Self, RlError> {
        match space {
            ActionSpace::Discrete { n } if *n >= 1 => Ok(0),
            other => Err(RlError::UnsupportedActionSpace {
                action: "usize",
                space: format!("{other:?}"),
            }),
        }
    }

    fn assign(&mut self, choice: usize, _subset: &[usize]) -> Result<(), RlError> {
        *self = choice;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usize_needs_discrete() {
        assert_eq!(usize::initial(&ActionSpace::Discrete { n: 2 }).unwrap(), 0);
        assert!(usize::initial(&ActionSpace::Discrete { n: 0 }).is_err());
        let subset = ActionSpace::ChoiceAndSubset {
            choices: 5,
            items: 4,
            max_chosen: 2,
        };
        assert!(matches!(
            usize::initial(&subset),
            Err(RlError::UnsupportedActionSpace {
                action: "usize",
                ..
            })
        ));
    }
}
