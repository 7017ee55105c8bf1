//! End-to-end PPO training throughput (rollout + update) on the RIS-UAV
//! world, one iteration per sample: the paper preset with
//! [`PpoConfig::ris_uav`] (the item scorer), 8 envs x 100 steps = 800 env
//! steps (one episode each, BCD phases), then 4 epochs of two 400-sample
//! minibatches. Env steps/s = 800 / median. (ris-uav-ppo's `train` bench
//! times the same on CartPole.)
//!
//! The bench re-executes itself with [`ris_uav_ppo::MALLOC_TUNING`] unless
//! any of its variables is set, as `ris-uav train` does.

use criterion::Criterion;
use ris_uav_env::{EnvConfig, RisUavEnv, Shaping};
use ris_uav_ppo::{Ppo, PpoConfig};
use ris_uav_scenario::ScenarioConfig;

fn ris_uav_iteration(c: &mut Criterion) {
    let config = PpoConfig {
        total_timesteps: u64::MAX / 2,
        ..PpoConfig::ris_uav()
    };
    let scenario = ScenarioConfig::preset("paper").expect("preset");
    let env = EnvConfig {
        shaping: Shaping {
            progress_weight: 0.5,
        },
        ..EnvConfig::default()
    };
    let envs = (0..config.num_envs)
        .map(|_| RisUavEnv::new(scenario.clone(), env).expect("valid env"))
        .collect();
    let mut ppo = Ppo::new(config, envs).expect("valid config");
    let mut group = c.benchmark_group("ris_uav");
    group.sample_size(20);
    group.bench_function("paper_preset_iteration_800_steps", |b| {
        b.iter(|| ppo.train_iteration().expect("iteration"))
    });
    group.finish();
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::ris_uav_iteration);
}

fn main() {
    ris_uav_ppo::reexec_with_malloc_tuning();
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
