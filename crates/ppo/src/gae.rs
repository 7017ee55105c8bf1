//! Generalised advantage estimation (Schulman et al. 2016), as in CleanRL's `ppo.py`.

use crate::PpoError;

/// Discount and GAE parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gae {
    /// Discount factor gamma in [0, 1].
    pub gamma: f64,
    /// GAE lambda in [0, 1]; 1 gives Monte Carlo returns minus the baseline, 0 gives
    /// one-step TD errors.
    pub lambda: f64,
}

impl Gae {
    /// Checks both parameters lie in [0, 1].
    pub fn validate(&self) -> Result<(), PpoError> {
        for (field, value) in [("gamma", self.gamma), ("lambda", self.lambda)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(PpoError::OutOfRange {
                    field,
                    value,
                    range: "[0, 1]",
                });
            }
        }
        Ok(())
    }
}

/// Computes advantages and returns of one environment's rollout of `T` steps.
///
/// `rewards[t]`, `values[t]` and `dones[t]` belong to step `t`, where `dones[t]`
/// says the episode ended *after* step `t` (terminated; the value beyond it is 0).
/// `last_value` is the critic's value of the state after the last step (ignored
/// when `dones[T-1]`). Writes `A_t = delta_t + gamma*lambda*(1-done_t)*A_{t+1}`
/// with `delta_t = r_t + gamma*(1-done_t)*V_{t+1} - V_t` into `advantages`, and
/// `advantages[t] + values[t]` into `returns`.
pub fn gae(
    params: Gae,
    rewards: &[f32],
    values: &[f32],
    dones: &[bool],
    last_value: f32,
    advantages: &mut [f32],
    returns: &mut [f32],
) -> Result<(), PpoError> {
    params.validate()?;
    let t = rewards.len();
    for (field, got) in [
        ("values", values.len()),
        ("dones", dones.len()),
        ("advantages", advantages.len()),
        ("returns", returns.len()),
    ] {
        if got != t {
            return Err(PpoError::LengthMismatch {
                field,
                got,
                expected: t,
            });
        }
    }
    let (gamma, lambda) = (params.gamma as f32, params.lambda as f32);
    let mut next_value = last_value;
    let mut next_advantage = 0.0f32;
    for i in (0..t).rev() {
        let live = if dones[i] { 0.0 } else { 1.0 };
        let delta = rewards[i] + gamma * live * next_value - values[i];
        next_advantage = delta + gamma * lambda * live * next_advantage;
        advantages[i] = next_advantage;
        returns[i] = next_advantage + values[i];
        next_value = values[i];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Hand-worked 3-step rollout, gamma = 0.9, lambda = 0.5, no terminal:
    /// deltas: d2 = 1 + 0.9*4 - 3 = 1.6, d1 = 0 + 0.9*3 - 2 = 0.7,
    /// d0 = 2 + 0.9*2 - 1 = 2.8; A2 = 1.6, A1 = 0.7 + 0.45*1.6 = 1.42,
    /// A0 = 2.8 + 0.45*1.42 = 3.439.
    #[test]
    fn three_steps_by_hand() {
        let p = Gae {
            gamma: 0.9,
            lambda: 0.5,
        };
        let (mut adv, mut ret) = ([0.0; 3], [0.0; 3]);
        gae(
            p,
            &[2.0, 0.0, 1.0],
            &[1.0, 2.0, 3.0],
            &[false; 3],
            4.0,
            &mut adv,
            &mut ret,
        )
        .unwrap();
        for (got, want) in adv.iter().zip([3.439f32, 1.42, 1.6]) {
            assert_relative_eq!(*got, want, max_relative = 1e-6);
        }
        for (got, want) in ret.iter().zip([4.439f32, 3.42, 4.6]) {
            assert_relative_eq!(*got, want, max_relative = 1e-6);
        }
    }

    /// A terminal after step 1 cuts both the bootstrap and the advantage trace:
    /// d1 = 0 - 2 = -2, A1 = -2; d0 = 2 + 0.9*2 - 1 = 2.8, A0 = 2.8 + 0.45*(-2) = 1.9;
    /// step 2 starts a new episode: A2 = 1 + 0.9*4 - 3 = 1.6.
    #[test]
    fn terminal_cuts_the_trace() {
        let p = Gae {
            gamma: 0.9,
            lambda: 0.5,
        };
        let (mut adv, mut ret) = ([0.0; 3], [0.0; 3]);
        gae(
            p,
            &[2.0, 0.0, 1.0],
            &[1.0, 2.0, 3.0],
            &[false, true, false],
            4.0,
            &mut adv,
            &mut ret,
        )
        .unwrap();
        for (got, want) in adv.iter().zip([1.9f32, -2.0, 1.6]) {
            assert_relative_eq!(*got, want, max_relative = 1e-6);
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = Gae {
            gamma: 1.5,
            lambda: 0.5,
        };
        let err = gae(p, &[1.0], &[0.0], &[false], 0.0, &mut [0.0], &mut [0.0]).unwrap_err();
        assert!(
            matches!(
                err,
                PpoError::OutOfRange {
                    field: "gamma",
                    value: 1.5,
                    range: "[0, 1]"
                }
            ),
            "{err}"
        );
        let p = Gae {
            gamma: 0.9,
            lambda: 0.5,
        };
        let err = gae(
            p,
            &[1.0, 2.0],
            &[0.0],
            &[false, false],
            0.0,
            &mut [0.0; 2],
            &mut [0.0; 2],
        )
        .unwrap_err();
        assert!(matches!(
            err,
            PpoError::LengthMismatch {
                field: "values",
                got: 1,
                expected: 2
            }
        ));
    }
}
