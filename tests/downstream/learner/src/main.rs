//! PPO on an environment of our own, from outside the workspace: a corridor
//! of 6 cells where the agent walks left or right and is paid on reaching
//! the right end; with a mask that forbids walking off the left end. Only
//! `ris-uav-rl` and `ris-uav-ppo` are needed.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_ppo::{Ppo, PpoConfig, PpoError};
use ris_uav_rl::{ActionSpace, Environment, RlError, Transition, check_len};

const CELLS: usize = 6;

/// The corridor: one-hot position, actions 0 (left) and 1 (right).
#[derive(Debug, Clone, Default)]
struct Corridor {
    at: usize,
    steps: u32,
    running: bool,
}

impl Corridor {
    fn write(&self, obs: &mut [f32]) {
        obs.fill(0.0);
        obs[self.at] = 1.0;
    }
}

impl Environment for Corridor {
    type Error = RlError;
    type Action = usize;
    type Info = ();

    fn observation_len(&self) -> usize {
        CELLS
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete { n: 2 }
    }

    fn reset(&mut self, _seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
        check_len("observation", obs.len(), CELLS)?;
        (self.at, self.steps, self.running) = (0, 0, true);
        self.write(obs);
        Ok(())
    }

    fn step(&mut self, action: &usize, obs: &mut [f32]) -> Result<Transition<()>, RlError> {
        check_len("observation", obs.len(), CELLS)?;
        if !self.running {
            return Err(RlError::EpisodeOver);
        }
        match action {
            0 => self.at = self.at.saturating_sub(1),
            1 => self.at += 1,
            &choice => return Err(RlError::UnknownChoice { choice, n: 2 }),
        }
        self.steps += 1;
        let terminated = self.at == CELLS - 1;
        let truncated = !terminated && self.steps == 20;
        self.running = !(terminated || truncated);
        self.write(obs);
        Ok(Transition {
            reward: if terminated { 1.0 } else { 0.0 },
            terminated,
            truncated,
            info: (),
        })
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), RlError> {
        check_len("mask", mask.len(), 2)?;
        mask[0] = self.at > 0;
        mask[1] = true;
        Ok(())
    }
}

fn main() -> Result<(), PpoError> {
    let config = PpoConfig {
        total_timesteps: 8 * 32 * 24,
        ..PpoConfig::cartpole_zoo()
    };
    let mut ppo = Ppo::new(config.clone(), vec![Corridor::default(); config.num_envs])?;
    let mut last = None;
    while !ppo.is_done() {
        last = ppo.train_iteration()?.mean_return.or(last);
    }
    let last = last.expect("episodes ended during training");
    // Greedily, the trained agent walks right from every cell.
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut obs = [0.0f32; CELLS];
    for cell in 0..CELLS - 1 {
        obs.fill(0.0);
        obs[cell] = 1.0;
        let mask = [cell > 0, true];
        let action: usize = ppo.agent().act(&obs, &mask, true, &mut rng)?;
        assert_eq!(action, 1, "cell {cell}: the agent should walk right");
    }
    // A bad observation is an error naming the buffer, not a panic.
    let err = Corridor::default().reset(0, &mut [0.0; 3]).unwrap_err();
    assert!(matches!(
        err,
        RlError::BufferLength {
            name: "observation",
            ..
        }
    ));
    println!("downstream learner: mean return {last:.2}, the agent walks right from every cell");
    Ok(())
}
