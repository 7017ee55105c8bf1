//! What the lookahead at execution costs: one episode of the `multi-uav`
//! preset (3 UAVs, 100 devices, 100 slots) flown by the recipe's network
//! alone (`fly_fleet`) and with 50 slots of lookahead over the AoI reward
//! (`fly_fleet_lookahead`, one pass), and the same lookahead over
//! GreedyDeadline's moves. The network is untrained (its weights do not
//! change the cost); one libtorch thread, as the trials' batches are a few
//! rows.

use criterion::Criterion;
use ris_uav_agents::{
    FleetControllerConfig, LookaheadConfig, PolicyMoves, fleet_envs, fly_fleet, fly_fleet_lookahead,
};
use ris_uav_env::{EnvConfig, FleetEnv, ObjectiveKind, RisUavEnv};
use ris_uav_plan::GreedyDeadline;
use ris_uav_ppo::Ppo;
use ris_uav_scenario::ScenarioConfig;

fn lookahead(c: &mut Criterion) {
    tch::set_num_threads(1);
    let world = ScenarioConfig::preset("multi-uav").expect("preset");
    let env_config = EnvConfig {
        objective: ObjectiveKind::Aoi,
        ..EnvConfig::default()
    };
    let config = FleetControllerConfig::ours();
    let envs = fleet_envs(&world, env_config, &config).expect("valid envs");
    let mut agent = Ppo::new(config.controller.ppo.clone(), envs)
        .expect("valid config")
        .into_agent();
    let mut env = FleetEnv::new(
        RisUavEnv::new(world, env_config).expect("valid world"),
        config.view(),
    )
    .expect("valid view");
    let ahead = LookaheadConfig {
        horizon_slots: 50,
        sweeps: 1,
    };
    let mut greedy = PolicyMoves::new(GreedyDeadline::new());
    let mut group = c.benchmark_group("lookahead_multi_uav_episode");
    group.sample_size(10);
    group.bench_function("controller_alone", |b| {
        b.iter(|| fly_fleet(&agent, &mut env, 1_000_000).expect("episode"))
    });
    group.bench_function("controller_50_slots", |b| {
        b.iter(|| fly_fleet_lookahead(&mut agent, &mut env, 1_000_000, &ahead).expect("episode"))
    });
    group.bench_function("greedy_deadline_50_slots", |b| {
        b.iter(|| fly_fleet_lookahead(&mut greedy, &mut env, 1_000_000, &ahead).expect("episode"))
    });
    group.finish();
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::lookahead);
}

fn main() {
    ris_uav_ppo::reexec_with_malloc_tuning();
    group::benches();
    Criterion::default().configure_from_args().final_summary();
}
