//! [`PolicyAction`]: how a sampled (choice, subset) becomes an environment action.

use ris_uav_env::{ActionSpace, Move, UavAction};

use crate::PpoError;

/// An environment action type the PPO policy can produce.
///
/// Every policy sample has two parts: a `choice` (an index into the first part of
/// the action space) and a `subset` (distinct item indices, in draw order; empty
/// for [`ActionSpace::Discrete`]). This trait maps them onto the environment's own
/// action type, so [`Ppo`](crate::Ppo) is generic over [`ris_uav_env::Environment`].
pub trait PolicyAction: Clone + Sized {
    /// An action to fill buffers with before the first sample, after checking
    /// that this type can act in `space` (else [`PpoError::UnsupportedActionSpace`]).
    fn initial(space: &ActionSpace) -> Result<Self, PpoError>;

    /// Overwrites `self` with the sample (reusing its allocations).
    fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), PpoError>;
}

fn unsupported(action: &'static str, space: &ActionSpace) -> PpoError {
    PpoError::UnsupportedActionSpace {
        action,
        space: format!("{space:?}"),
    }
}

/// A plain discrete action, for [`ActionSpace::Discrete`] (e.g. CartPole).
impl PolicyAction for usize {
    fn initial(space: &ActionSpace) -> Result<Self, PpoError> {
        match space {
            ActionSpace::Discrete { n } if *n >= 1 => Ok(0),
            other => Err(unsupported("usize", other)),
        }
    }

    fn assign(&mut self, choice: usize, _subset: &[usize]) -> Result<(), PpoError> {
        *self = choice;
        Ok(())
    }
}

/// The RIS-UAV action, for [`ActionSpace::ChoiceAndSubset`] with the paper's 5 moves:
/// the choice is the move `a_U^n`, the subset the schedule `a_i^n` (Sec. IV-A).
impl PolicyAction for UavAction {
    fn initial(space: &ActionSpace) -> Result<Self, PpoError> {
        match space {
            ActionSpace::ChoiceAndSubset { choices: 5, .. } => {
                Ok(UavAction::new(Move::Hover, Vec::new()))
            }
            other => Err(unsupported("UavAction", other)),
        }
    }

    fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), PpoError> {
        self.movement = Move::from_index(choice).map_err(|_| PpoError::BadSample {
            part: "movement",
            index: choice,
            n: Move::ALL.len(),
        })?;
        self.schedule.clear();
        self.schedule.extend_from_slice(subset);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usize_needs_discrete() {
        assert_eq!(usize::initial(&ActionSpace::Discrete { n: 2 }).unwrap(), 0);
        let uav = ActionSpace::ChoiceAndSubset {
            choices: 5,
            items: 4,
            max_chosen: 2,
        };
        assert!(matches!(
            usize::initial(&uav),
            Err(PpoError::UnsupportedActionSpace {
                action: "usize",
                ..
            })
        ));
    }

    #[test]
    fn uav_action_maps_move_and_schedule() {
        let space = ActionSpace::ChoiceAndSubset {
            choices: 5,
            items: 4,
            max_chosen: 2,
        };
        let mut a = UavAction::initial(&space).unwrap();
        a.assign(2, &[3, 1]).unwrap();
        assert_eq!(a, UavAction::new(Move::Forward, vec![3, 1]));
        assert!(matches!(
            a.assign(5, &[]),
            Err(PpoError::BadSample {
                part: "movement",
                index: 5,
                n: 5
            })
        ));
        assert!(UavAction::initial(&ActionSpace::Discrete { n: 5 }).is_err());
        let six = ActionSpace::ChoiceAndSubset {
            choices: 6,
            items: 4,
            max_chosen: 2,
        };
        assert!(UavAction::initial(&six).is_err());
    }
}
