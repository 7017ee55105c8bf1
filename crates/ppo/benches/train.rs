//! End-to-end PPO training throughput (rollout + update) on CartPole with the
//! rl-zoo hyperparameters: one iteration = 8 envs x 32 steps = 256 env steps,
//! then 20 epochs of one 256-sample minibatch. Env steps/s = 256 / median.

use criterion::{Criterion, criterion_main};
use ris_uav_env::CartPole;
use ris_uav_ppo::{Ppo, PpoConfig};

fn cartpole_iteration(c: &mut Criterion) {
    let config = PpoConfig {
        total_timesteps: u64::MAX / 2,
        ..PpoConfig::cartpole_zoo()
    };
    let envs = (0..config.num_envs).map(|_| CartPole::new()).collect();
    let mut ppo = Ppo::new(config, envs).expect("valid config");
    c.bench_function("cartpole_zoo_iteration_256_steps", |b| {
        b.iter(|| ppo.train_iteration().expect("iteration"))
    });
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::cartpole_iteration);
}
use group::benches;
criterion_main!(benches);
