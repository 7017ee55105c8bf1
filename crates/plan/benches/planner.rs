//! The planner and the upper bound on the paper preset (I = 50, M = 100,
//! C = 3, N = 100): one whole episode of the planner per iteration (each on a
//! new held-out scenario, so the per-scenario relaxation is included), and one
//! bound per iteration; and the fleet planner on the `multi-uav` preset.
//!
//! `cargo bench -p ris-uav-plan --bench planner`

// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use ris_uav_env::{EnvConfig, RisUavEnv, run_episode};
use ris_uav_plan::{Planner, PlannerConfig, upper_bound};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

fn env() -> RisUavEnv {
    RisUavEnv::new(ScenarioConfig::paper(), EnvConfig::default()).expect("paper preset")
}

fn bench_planner(c: &mut Criterion) {
    let mut group = c.benchmark_group("planner");
    group.sample_size(10);
    for budget in ["fast", "strong"] {
        let mut env = env();
        let mut planner = Planner::new(PlannerConfig::preset(budget).unwrap()).unwrap();
        let mut seed = 1_000_000u64;
        group.bench_function(format!("episode_paper_{budget}"), |b| {
            b.iter(|| {
                seed += 1;
                run_episode(&mut env, &mut planner, seed).unwrap().served
            })
        });
    }
    group.finish();
}

fn bench_bound(c: &mut Criterion) {
    let mut env = env();
    let mut obs = vec![0.0; env.observation_len()];
    let mut seed = 1_000_000u64;
    let mut group = c.benchmark_group("bound");
    group.sample_size(10);
    group.bench_function("upper_bound_paper", |b| {
        b.iter(|| {
            seed += 1;
            env.reset(seed, &mut obs).unwrap();
            upper_bound(&env).unwrap().served
        })
    });
    group.finish();
}

/// The fleet planner on the `multi-uav` preset (3 UAVs, I = 100): one whole
/// episode per iteration on a new held-out scenario.
fn bench_fleet_planner(c: &mut Criterion) {
    let mut env = RisUavEnv::new(ScenarioConfig::multi_uav(), EnvConfig::default())
        .expect("multi-uav preset");
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    let mut seed = 1_000_000u64;
    let mut group = c.benchmark_group("planner");
    group.sample_size(10);
    group.bench_function("episode_multi_uav_fast", |b| {
        b.iter(|| {
            seed += 1;
            run_episode(&mut env, &mut planner, seed).unwrap().served
        })
    });
    group.finish();
}

criterion_group!(benches, bench_planner, bench_bound, bench_fleet_planner);
criterion_main!(benches);
