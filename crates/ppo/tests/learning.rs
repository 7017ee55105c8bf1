//! PPO learns: CartPole with a fixed seed (short run, lower bar), and a toy
//! move-and-schedule environment that only the subset head can solve; and the
//! same seed gives the same curve.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_ppo::{Ppo, PpoConfig, PpoError};
use ris_uav_rl::{ActionSpace, CartPole, Environment, PolicyAction, RlError, Transition};

/// A random policy scores about 22 on CartPole; the zoo hyperparameters pass
/// 150 well before 20k steps (about 300 at 18k for seed 1 in the example). A
/// learner with a sign error, no update or a broken log-prob stays far below.
#[test]
fn cartpole_return_rises_within_20k_steps() {
    let config = PpoConfig {
        total_timesteps: 100_000,
        ..PpoConfig::cartpole_zoo()
    };
    let envs = (0..config.num_envs).map(|_| CartPole::new()).collect();
    let mut ppo = Ppo::new(config, envs).unwrap();
    let first = ppo.train_iteration().unwrap();
    let mut last = first.clone();
    while ppo.env_steps() < 20_480 {
        last = ppo.train_iteration().unwrap();
    }
    let start = first.mean_return.unwrap();
    let end = last.rolling_return.unwrap();
    assert!(start < 40.0, "random-policy return {start}");
    assert!(
        end > 150.0,
        "rolling return after {} steps: {end}",
        ppo.env_steps()
    );
}

#[test]
fn same_seed_same_curve() {
    let run = |seed| {
        let config = PpoConfig {
            seed,
            ..PpoConfig::cartpole_zoo()
        };
        let envs = (0..config.num_envs).map(|_| CartPole::new()).collect();
        let mut ppo = Ppo::new(config, envs).unwrap();
        (0..3)
            .map(|_| {
                let mut s = ppo.train_iteration().unwrap();
                s.wall_seconds = 0.0;
                s
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(5), run(5));
    assert_eq!(a, b);
    assert_ne!(a, run(6));
}

/// Items with hidden fixed values; the observation says which items are
/// available (the action mask) and a parity bit. Reward per step: the sum of the
/// values of the scheduled items plus 1 if the move's index has the observed
/// parity. Best play: the C most valuable available items and a matching move.
#[derive(Debug, Clone)]
struct ValuableItems {
    rng: ChaCha8Rng,
    available: [bool; ITEMS],
    parity: usize,
    step: u32,
}

const ITEMS: usize = 6;
const VALUES: [f64; ITEMS] = [0.1, 0.9, 0.3, 1.0, 0.0, 0.6];
const HORIZON: u32 = 16;

impl ValuableItems {
    fn new() -> Self {
        ValuableItems {
            rng: ChaCha8Rng::seed_from_u64(0),
            available: [true; ITEMS],
            parity: 0,
            step: 0,
        }
    }

    fn draw(&mut self, obs: &mut [f32]) {
        for a in &mut self.available {
            *a = self.rng.random_bool(0.6);
        }
        self.parity = self.rng.random_range(0..2);
        obs[0] = self.parity as f32;
        for (o, &a) in obs[1..].iter_mut().zip(&self.available) {
            *o = if a { 1.0 } else { 0.0 };
        }
    }
}

impl Environment for ValuableItems {
    type Error = RlError;
    type Action = MoveAndSchedule;
    type Info = ();

    fn observation_len(&self) -> usize {
        1 + ITEMS
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::ChoiceAndSubset {
            choices: 5,
            items: ITEMS,
            max_chosen: 2,
        }
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.step = 0;
        self.draw(obs);
        Ok(())
    }

    fn step(
        &mut self,
        action: &MoveAndSchedule,
        obs: &mut [f32],
    ) -> Result<Transition<()>, RlError> {
        let mut reward = if action.movement % 2 == self.parity {
            1.0
        } else {
            0.0
        };
        for &i in &action.schedule {
            assert!(self.available[i], "scheduled a masked item");
            reward += VALUES[i];
        }
        self.step += 1;
        self.draw(obs);
        Ok(Transition {
            reward,
            terminated: false,
            truncated: self.step >= HORIZON,
            info: (),
        })
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), RlError> {
        mask.copy_from_slice(&self.available);
        Ok(())
    }
}

/// The toy's action: one of 5 moves and a schedule of items.
#[derive(Debug, Clone, PartialEq)]
struct MoveAndSchedule {
    movement: usize,
    schedule: Vec<usize>,
}

impl PolicyAction for MoveAndSchedule {
    fn initial(space: &ActionSpace) -> Result<Self, RlError> {
        match space {
            ActionSpace::ChoiceAndSubset { choices: 5, .. } => Ok(MoveAndSchedule {
                movement: 0,
                schedule: Vec::new(),
            }),
            other => Err(RlError::UnsupportedActionSpace {
                action: "MoveAndSchedule",
                space: format!("{other:?}"),
            }),
        }
    }

    fn assign(&mut self, choice: usize, subset: &[usize]) -> Result<(), RlError> {
        if choice >= 5 {
            return Err(RlError::UnknownChoice { choice, n: 5 });
        }
        self.movement = choice;
        self.schedule.clear();
        self.schedule.extend_from_slice(subset);
        Ok(())
    }
}

/// Mean return of a policy that plays uniformly at random (Monte Carlo).
fn random_return() -> f64 {
    let mut env = ValuableItems::new();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut obs = [0.0; 1 + ITEMS];
    let (mut total, episodes) = (0.0, 2000);
    for e in 0..episodes {
        env.reset(e, &mut obs).unwrap();
        for _ in 0..HORIZON {
            let mut avail: Vec<usize> = (0..ITEMS).filter(|&i| env.available[i]).collect();
            let mut schedule = Vec::new();
            while schedule.len() < 2 && !avail.is_empty() {
                schedule.push(avail.swap_remove(rng.random_range(0..avail.len())));
            }
            let movement = rng.random_range(0..5);
            total += env
                .step(&MoveAndSchedule { movement, schedule }, &mut obs)
                .unwrap()
                .reward;
        }
    }
    total / episodes as f64
}

#[test]
fn subset_head_learns_the_valuable_items() {
    let config = PpoConfig {
        num_envs: 8,
        n_steps: 32,
        minibatch_size: 64,
        update_epochs: 4,
        learning_rate: 3e-3,
        total_timesteps: 40_000,
        gamma: 0.9,
        ..PpoConfig::default()
    };
    let envs = (0..config.num_envs).map(|_| ValuableItems::new()).collect();
    let mut ppo = Ppo::new(config, envs).unwrap();
    let first = ppo.train_iteration().unwrap();
    let mut last = first.clone();
    while !ppo.is_done() {
        last = ppo.train_iteration().unwrap();
    }
    let random = random_return();
    let start = first.mean_return.unwrap();
    let end = last.rolling_return.unwrap();
    eprintln!("random {random:.2}, first iteration {start:.2}, end {end:.2}");
    assert!(
        (start - random).abs() < 0.15 * random,
        "untrained {start} vs random {random}"
    );
    assert!(
        end > 1.5 * random,
        "return only rose from {start} to {end} (random {random})"
    );
}

/// The run plays the environments it is given: their count is the run's
/// `num_envs`, whatever the config said, checked like any config value, and
/// a rollout holds `envs × n_steps` transitions.
#[test]
fn the_environments_given_set_the_run_width() {
    let config = PpoConfig {
        num_envs: 16,
        ..PpoConfig::cartpole_zoo()
    };
    let envs = (0..8).map(|_| CartPole::new()).collect();
    let mut ppo = Ppo::new(config.clone(), envs).unwrap();
    assert_eq!(ppo.config().num_envs, 8);
    ppo.train_iteration().unwrap();
    assert_eq!(ppo.env_steps(), 8 * config.n_steps as u64);
    // 3 environments make a batch the minibatches do not divide.
    let three = (0..3).map(|_| CartPole::new()).collect();
    let e = Ppo::new(config.clone(), three).err().unwrap();
    assert!(
        matches!(
            e,
            PpoError::InvalidCount {
                field: "minibatch_size",
                ..
            }
        ),
        "{e}"
    );
    let none: Vec<CartPole> = Vec::new();
    assert!(
        Ppo::new(config, none).is_err(),
        "no environments is refused"
    );
}
