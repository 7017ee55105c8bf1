//! End-to-end PPO training throughput (rollout + update), one iteration per
//! sample:
//!
//! - CartPole with the rl-zoo hyperparameters: 8 envs x 32 steps = 256 env
//!   steps, then 20 epochs of one 256-sample minibatch. Env steps/s = 256 / median.
//!
//! The same on the RIS-UAV world is ris-uav-agents' `train` bench.
//!
//! The bench re-executes itself with [`ris_uav_ppo::MALLOC_TUNING`] unless
//! any of its variables is set, as `ris-uav train` does.

use criterion::Criterion;
use ris_uav_ppo::{Ppo, PpoConfig};
use ris_uav_rl::CartPole;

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

fn main() {
    ris_uav_ppo::reexec_with_malloc_tuning();
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
