//! `step` on the paper preset (I = 50, M = 100, C = 3, BCD each slot), and
//! `VecEnv` throughput of 8 and 16 environments on one and two threads (a
//! vector step includes the action masks and writing the actions, in place,
//! on the caller's thread).
//!
//! `fleet/step_u1` and `fleet/step_u4`: one slot of a fleet of 1 and 4 UAVs
//! with 3 channels each on the same world. `fleet/agents_step_u3`: one slot
//! of `FleetEnv` on the `multi-uav` preset, every agent's row written (with
//! the centralised critic's global state), the moves from the masks.
//!
//! `cargo bench -p ris-uav-env --bench step`

// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ris_uav_env::{EnvConfig, FleetEnv, FleetEnvConfig, Move, RisUavEnv, UavAction};
use ris_uav_rl::{EnvStep, Environment, VecEnv};
use ris_uav_scenario::ScenarioConfig;

/// The action of step `k`: a move cycling through the 5 and the first `C`
/// devices the mask allows (so BCD runs on up to 3 senders every slot).
fn action(mask: &[bool], k: usize) -> UavAction {
    let mut action = UavAction::new(Move::Hover, Vec::with_capacity(3));
    set_action(&mut action, mask, k);
    action
}

/// [`action`] written into an existing action (no allocation).
fn set_action(action: &mut UavAction, mask: &[bool], k: usize) {
    action.movement = Move::ALL[k % 5];
    action.schedule.clear();
    action
        .schedule
        .extend((0..mask.len()).filter(|&i| mask[i]).take(3));
}

fn env() -> RisUavEnv {
    RisUavEnv::new(ScenarioConfig::paper(), EnvConfig::default()).expect("paper preset")
}

fn bench_step(c: &mut Criterion) {
    let mut env = env();
    let mut obs = vec![0.0; env.observation_len()];
    let mut mask = vec![false; 50];
    let (mut k, mut seed) = (0usize, 0u64);
    let mut action = action(&[], 0);
    env.reset(seed, &mut obs).unwrap();
    let mut group = c.benchmark_group("env");
    group.throughput(Throughput::Elements(1));
    group.bench_function("step_paper_bcd", |b| {
        b.iter(|| {
            env.action_mask(&mut mask).unwrap();
            set_action(&mut action, &mask, k);
            let t = env.step(&action, &mut obs).unwrap();
            k += 1;
            if t.done() {
                seed += 1;
                env.reset(seed, &mut obs).unwrap();
            }
            t.reward
        })
    });
    group.finish();
}

fn bench_vec_env(c: &mut Criterion) {
    let mut group = c.benchmark_group("vec_env");
    for n in [8, 16] {
        group.throughput(Throughput::Elements(n as u64));
        for threads in [1, 2] {
            let mut venv = VecEnv::new((0..n).map(|_| env()).collect(), 0, threads).unwrap();
            let mut obs = vec![0.0; n * venv.observation_len()];
            let mut masks = vec![false; n * 50];
            let mut out = vec![EnvStep::default(); n];
            let mut k = 0usize;
            let mut actions: Vec<UavAction> = (0..n).map(|_| action(&[], 0)).collect();
            venv.reset(&mut obs).unwrap();
            group.bench_function(format!("step_{n}_envs_{threads}_threads"), |b| {
                b.iter(|| {
                    venv.action_masks(&mut masks).unwrap();
                    for (action, mask) in actions.iter_mut().zip(masks.chunks(50)) {
                        set_action(action, mask, k);
                    }
                    k += 1;
                    venv.step(&actions, &mut obs, &mut out).unwrap();
                })
            });
        }
    }
    group.finish();
}

/// One slot of a fleet of `U` UAVs on the paper preset (`I = 50`, `M = 100`,
/// `C = 3` per UAV, 20 m apart, shielded): each UAV cycles through the moves
/// (offset by its index) and schedules its own 3 of the devices the mask
/// allows, so BCD runs on up to `3 U` links every slot. `fleet/step_u1` is
/// the same rule for one UAV, the baseline of the `U = 4` ratio.
fn bench_fleet(c: &mut Criterion) {
    let mut group = c.benchmark_group("fleet");
    group.throughput(Throughput::Elements(1));
    for uavs in [1usize, 4] {
        let mut config = ScenarioConfig::paper();
        config.fleet.uavs = uavs as u32;
        config.fleet.min_separation_m = 20.0;
        let mut env = RisUavEnv::new(config, EnvConfig::default()).expect("fleet preset");
        let mut obs = vec![0.0; env.observation_len()];
        let mut mask = vec![false; 50];
        let mut actions: Vec<UavAction> = (0..uavs).map(|_| action(&[], 0)).collect();
        let (mut k, mut seed) = (0usize, 0u64);
        env.reset(seed, &mut obs).unwrap();
        group.bench_function(format!("step_u{uavs}"), |b| {
            b.iter(|| {
                env.action_mask(&mut mask).unwrap();
                let mut allowed = (0..mask.len()).filter(|&i| mask[i]);
                for (u, a) in actions.iter_mut().enumerate() {
                    a.movement = Move::ALL[(k + u) % 5];
                    a.schedule.clear();
                    a.schedule.extend(allowed.by_ref().take(3));
                }
                let t = env.step_joint(&actions, &mut obs).unwrap();
                k += 1;
                if t.done() {
                    seed += 1;
                    env.reset(seed, &mut obs).unwrap();
                }
                t.reward
            })
        });
    }
    let world = RisUavEnv::new(ScenarioConfig::multi_uav(), EnvConfig::default())
        .expect("multi-uav preset");
    let view = FleetEnvConfig {
        global_state: true,
        ..FleetEnvConfig::default()
    };
    let mut agents = FleetEnv::new(world, view).expect("fleet view");
    let (rows, len) = (agents.agent_rows(), agents.observation_len());
    let mut obs = vec![0.0; rows * len];
    let mut mask = vec![false; rows * 5];
    let mut moves = vec![0usize; rows];
    let (mut k, mut seed) = (0usize, 0u64);
    agents.reset(seed, &mut obs).unwrap();
    group.bench_function(format!("agents_step_u{rows}"), |b| {
        b.iter(|| {
            agents.action_mask(&mut mask).unwrap();
            for (u, m) in moves.iter_mut().enumerate() {
                *m = (0..5)
                    .map(|j| (k + u + j) % 5)
                    .find(|&j| mask[u * 5 + j])
                    .unwrap_or(4);
            }
            let t = agents.step_joint(&moves, &mut obs).unwrap();
            k += 1;
            if t.done() {
                seed += 1;
                agents.reset(seed, &mut obs).unwrap();
            }
            t.reward
        })
    });
    group.finish();
}

criterion_group!(benches, bench_step, bench_vec_env, bench_fleet);
criterion_main!(benches);
