//! What a checkpoint costs against the training it protects, for the two
//! runs `ris-uav train` makes (on the paper preset):
//!
//! - `paper_formulation`: [`PpoConfig::default`] on [`RisUavEnv`] (the
//!   paper's MLP and joint action), 4 envs x 128 steps an iteration;
//! - `controller`: [`ControllerConfig::ours`]'s PPO on [`TrajectoryEnv`],
//!   8 envs x 100 steps an iteration.
//!
//! For each, `iteration` is one PPO iteration and `save` one checkpoint
//! (weights, Adam's moments and the episodes in flight, written and synced
//! into a fresh directory). At `ris-uav train`'s default of a checkpoint
//! every 50 iterations, the overhead is `save / (50 iteration)`.
//!
//! The bench re-executes itself with [`ris_uav_ppo::MALLOC_TUNING`] unless
//! any of its variables is set, as `ris-uav train` does.

use criterion::Criterion;
use ris_uav_agents::{ControllerConfig, controller_envs};
use ris_uav_env::{EnvConfig, RisUavEnv, TrajectoryEnv};
use ris_uav_ppo::{Ppo, PpoConfig};
use ris_uav_rl::Environment;
use ris_uav_rl::PolicyAction;
use ris_uav_scenario::ScenarioConfig;

fn bench_run<E>(c: &mut Criterion, name: &str, mut ppo: Ppo<E>)
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    let dir = std::env::temp_dir().join(format!("ris-uav-bench-checkpoint-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    ppo.train_iteration().expect("iteration");
    let mut group = c.benchmark_group(format!("checkpoint_{name}"));
    group.sample_size(20);
    group.bench_function("iteration", |b| {
        b.iter(|| ppo.train_iteration().expect("iteration"))
    });
    group.bench_function("save", |b| b.iter(|| ppo.save(&dir).expect("save")));
    group.finish();
    let bytes: u64 = std::fs::read_dir(&dir)
        .expect("checkpoint directory")
        .flatten()
        .filter_map(|e| e.metadata().ok())
        .map(|m| m.len())
        .sum();
    eprintln!("checkpoint_{name}: {bytes} bytes on disk");
    let _ = std::fs::remove_dir_all(&dir);
}

fn paper_formulation(c: &mut Criterion) {
    let config = PpoConfig {
        total_timesteps: u64::MAX / 2,
        ..PpoConfig::default()
    };
    let scenario = ScenarioConfig::preset("paper").expect("preset");
    let envs = (0..config.num_envs)
        .map(|_| RisUavEnv::new(scenario.clone(), EnvConfig::default()).expect("valid env"))
        .collect();
    bench_run(
        c,
        "paper_formulation",
        Ppo::new(config, envs).expect("valid config"),
    );
}

fn controller(c: &mut Criterion) {
    let mut config = ControllerConfig::ours();
    config.ppo.total_timesteps = u64::MAX / 2;
    let scenario = ScenarioConfig::preset("paper").expect("preset");
    let envs: Vec<TrajectoryEnv> =
        controller_envs(&scenario, EnvConfig::default(), &config).expect("valid envs");
    bench_run(
        c,
        "controller",
        Ppo::new(config.ppo, envs).expect("valid config"),
    );
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::paper_formulation, super::controller);
}

fn main() {
    ris_uav_ppo::reexec_with_malloc_tuning();
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
