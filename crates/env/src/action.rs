//! The RIS-UAV action: a move and a schedule (Sec. IV-A, "Action").

use ris_uav_rl::{ActionSpace, PolicyAction, RlError};
use serde::{Deserialize, Serialize};

use crate::EnvError;

/// One of the paper's 5 UAV moves, each covering the move distance `V = speed · τ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Move {
    /// −x.
    Left,
    /// +x.
    Right,
    /// +y.
    Forward,
    /// −y.
    Backward,
    /// Stay.
    Hover,
}

impl Move {
    /// All moves, in index order (`Move::ALL[m.index()] == m`).
    pub const ALL: [Move; 5] = [
        Move::Left,
        Move::Right,
        Move::Forward,
        Move::Backward,
        Move::Hover,
    ];

    /// The move's index in `0..5`.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The move of index `i`, or [`RlError::UnknownChoice`](ris_uav_rl::RlError::UnknownChoice).
    pub fn from_index(i: usize) -> Result<Move, EnvError> {
        Move::ALL
            .get(i)
            .copied()
            .ok_or(EnvError::Rl(RlError::UnknownChoice {
                choice: i,
                n: Move::ALL.len(),
            }))
    }

    /// The unit step `(dx, dy)` of this move.
    pub fn direction(self) -> (f64, f64) {
        match self {
            Move::Left => (-1.0, 0.0),
            Move::Right => (1.0, 0.0),
            Move::Forward => (0.0, 1.0),
            Move::Backward => (0.0, -1.0),
            Move::Hover => (0.0, 0.0),
        }
    }
}

/// An action of the RIS-UAV MDP: where the UAV goes and which devices send.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UavAction {
    /// The move `a_U^n`.
    pub movement: Move,
    /// The schedule `a_i^n`: at most `C` distinct device indices.
    pub schedule: Vec<usize>,
}

impl UavAction {
    /// A move with a schedule.
    pub fn new(movement: Move, schedule: Vec<usize>) -> Self {
        UavAction { movement, schedule }
    }
}

/// The RIS-UAV action for a learner, in [`ActionSpace::ChoiceAndSubset`] with
/// the paper's 5 moves: the choice is the move `a_U^n`, the subset the
/// schedule `a_i^n` (Sec. IV-A).
impl PolicyAction for UavAction {
    fn initial(space: &ActionSpace) -> Result<Self, RlError> {
        match space {
            ActionSpace::ChoiceAndSubset { choices, .. } if *choices == Move::ALL.len() => {
                Ok(UavAction::new(Move::Hover, Vec::new()))
            }
            other => Err(RlError::UnsupportedActionSpace {
                action: "UavAction",
                space: format!("{other:?}"),
            }),
        }
    }

    fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), RlError> {
        self.movement = Move::ALL
            .get(choice)
            .copied()
            .ok_or(RlError::UnknownChoice {
                choice,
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
    fn a_sample_maps_onto_move_and_schedule() {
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
            Err(RlError::UnknownChoice { choice: 5, n: 5 })
        ));
        assert!(UavAction::initial(&ActionSpace::Discrete { n: 5 }).is_err());
        let six = ActionSpace::ChoiceAndSubset {
            choices: 6,
            items: 4,
            max_chosen: 2,
        };
        assert!(matches!(
            UavAction::initial(&six),
            Err(RlError::UnsupportedActionSpace {
                action: "UavAction",
                ..
            })
        ));
    }
}
