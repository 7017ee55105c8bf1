//! CartPole-v1, the classic control task, as an [`Environment`] that has nothing
//! to do with RIS: it proves learners built on the trait are generic.
//!
//! Dynamics, thresholds and rewards follow Gymnasium's `CartPole-v1` (Barto,
//! Sutton, Anderson 1983): Euler steps of 0.02 s, force ±10 N, failure when
//! `|x| > 2.4` or `|θ| > 12°` (terminated), reward 1 for every step including the
//! last, truncation after 500 steps.

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use serde::{Deserialize, Serialize};

use crate::snapshot::{bad_state, from_bytes, to_bytes};
use crate::{ActionSpace, Environment, RlError, Transition, check_len};

const GRAVITY: f64 = 9.8;
const MASS_CART: f64 = 1.0;
const MASS_POLE: f64 = 0.1;
const TOTAL_MASS: f64 = MASS_CART + MASS_POLE;
const HALF_LENGTH: f64 = 0.5;
const POLE_MOMENT: f64 = MASS_POLE * HALF_LENGTH;
const FORCE: f64 = 10.0;
const DT: f64 = 0.02;
const THETA_LIMIT: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
const X_LIMIT: f64 = 2.4;

/// CartPole-v1. Actions: `0` pushes left, `1` pushes right. Observation:
/// `[x, ẋ, θ, θ̇]`.
#[derive(Debug, Clone)]
pub struct CartPole {
    state: [f64; 4],
    steps: u32,
    max_steps: u32,
    running: bool,
}

impl Default for CartPole {
    fn default() -> Self {
        Self::new()
    }
}

impl CartPole {
    /// CartPole-v1 with its 500-step limit.
    pub fn new() -> Self {
        Self::with_max_steps(500)
    }

    /// CartPole with another step limit (>= 1; `0` is treated as an error on reset).
    pub fn with_max_steps(max_steps: u32) -> Self {
        CartPole {
            state: [0.0; 4],
            steps: 0,
            max_steps,
            running: false,
        }
    }

    /// The state `[x, ẋ, θ, θ̇]`.
    pub fn state(&self) -> [f64; 4] {
        self.state
    }

    fn write(&self, observation: &mut [f32]) {
        for (o, s) in observation.iter_mut().zip(self.state) {
            *o = s as f32;
        }
    }
}

impl Environment for CartPole {
    type Error = RlError;
    type Action = usize;
    type Info = ();

    fn observation_len(&self) -> usize {
        4
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete { n: 2 }
    }

    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), RlError> {
        check_len("observation", observation.len(), 4)?;
        if self.max_steps == 0 {
            return Err(RlError::InvalidConfig {
                field: "max_steps",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for s in &mut self.state {
            *s = rng.random_range(-0.05..0.05);
        }
        self.steps = 0;
        self.running = true;
        self.write(observation);
        Ok(())
    }

    fn step(&mut self, action: &usize, observation: &mut [f32]) -> Result<Transition<()>, RlError> {
        check_len("observation", observation.len(), 4)?;
        if !self.running {
            return Err(RlError::EpisodeOver);
        }
        let force = match action {
            0 => -FORCE,
            1 => FORCE,
            &other => {
                return Err(RlError::UnknownChoice {
                    choice: other,
                    n: 2,
                });
            }
        };
        let [x, x_dot, theta, theta_dot] = self.state;
        let (sin, cos) = theta.sin_cos();
        let temp = (force + POLE_MOMENT * theta_dot * theta_dot * sin) / TOTAL_MASS;
        let theta_acc = (GRAVITY * sin - cos * temp)
            / (HALF_LENGTH * (4.0 / 3.0 - MASS_POLE * cos * cos / TOTAL_MASS));
        let x_acc = temp - POLE_MOMENT * theta_acc * cos / TOTAL_MASS;
        self.state = [
            x + DT * x_dot,
            x_dot + DT * x_acc,
            theta + DT * theta_dot,
            theta_dot + DT * theta_acc,
        ];
        self.steps += 1;
        let terminated = self.state[0].abs() > X_LIMIT || self.state[2].abs() > THETA_LIMIT;
        let truncated = !terminated && self.steps >= self.max_steps;
        self.running = !(terminated || truncated);
        self.write(observation);
        Ok(Transition {
            reward: 1.0,
            terminated,
            truncated,
            info: (),
        })
    }

    /// The state, the step count and whether the episode runs, as JSON.
    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, RlError> {
        let state = CartPoleState {
            state: self.state,
            steps: self.steps,
            max_steps: self.max_steps,
            running: self.running,
        };
        to_bytes(STATE_KIND, state).map(Some)
    }

    /// Puts back a state of a CartPole with the same step limit (finite
    /// numbers, at most that many steps taken).
    fn restore_state(&mut self, state: &[u8]) -> Result<(), RlError> {
        let s: CartPoleState = from_bytes(STATE_KIND, state)?;
        if s.max_steps != self.max_steps {
            return Err(bad_state(format!(
                "a CartPole limited to {} steps, restored into one limited to {}",
                s.max_steps, self.max_steps
            )));
        }
        if s.steps > s.max_steps || s.state.iter().any(|v| !v.is_finite()) {
            return Err(bad_state(format!(
                "state {:?} after {} steps",
                s.state, s.steps
            )));
        }
        self.state = s.state;
        self.steps = s.steps;
        self.running = s.running;
        Ok(())
    }
}

/// The tag of a [`CartPole`]'s episode states.
const STATE_KIND: &str = "cartpole";

/// A [`CartPole`]'s episode state.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CartPoleState {
    state: [f64; 4],
    steps: u32,
    max_steps: u32,
    running: bool,
}
