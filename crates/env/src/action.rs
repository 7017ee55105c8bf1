//! The RIS-UAV action: a move and a schedule (Sec. IV-A, "Action").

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

    /// The move of index `i`, or [`EnvError::UnknownChoice`].
    pub fn from_index(i: usize) -> Result<Move, EnvError> {
        Move::ALL.get(i).copied().ok_or(EnvError::UnknownChoice {
            choice: i,
            n: Move::ALL.len(),
        })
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
