//! The planner, the upper bound and the snapshot API they rest on.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::Point3;
use ris_uav_energy::trajectory_energy;
use ris_uav_env::{
    EnvConfig, EnvError, Move, PhaseMethod, Policy, RisUavEnv, UavAction, run_episode,
};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use ris_uav_rl::Environment;
use ris_uav_scenario::{Device, Scenario, ScenarioConfig};

fn small(devices: u32, elements: u32, horizon: u32) -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.devices.count = devices;
    c.ris.elements = elements;
    c.time.horizon_slots = horizon;
    c
}

fn traced() -> EnvConfig {
    EnvConfig {
        record_trace: true,
        ..Default::default()
    }
}

/// A uniformly random move and a uniformly random subset of the allowed devices.
struct RandomMasked(ChaCha8Rng);

impl Policy for RandomMasked {
    fn name(&self) -> &str {
        "random-masked"
    }
    fn reset(&mut self, seed: u64) {
        self.0 = ChaCha8Rng::seed_from_u64(seed);
    }
    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        let mut mask = vec![false; env.scenario().devices.len()];
        env.action_mask(&mut mask)?;
        let c = env.scenario().config.radio.channels as usize;
        let mut allowed: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
        let mut schedule = Vec::new();
        while schedule.len() < c && !allowed.is_empty() {
            schedule.push(allowed.swap_remove(self.0.random_range(0..allowed.len())));
        }
        Ok(UavAction::new(
            Move::ALL[self.0.random_range(0..5)],
            schedule,
        ))
    }
}

#[test]
fn a_restored_copy_replays_the_original_exactly() {
    let mut env = RisUavEnv::new(small(20, 16, 60), traced()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(11, &mut obs).unwrap();
    let mut walk = RandomMasked(ChaCha8Rng::seed_from_u64(0));
    walk.reset(4);
    for _ in 0..25 {
        let a = walk.act(&env).unwrap();
        env.step(&a, &mut obs).unwrap();
    }
    let snapshot = env.snapshot();
    let mut copy = env.clone();
    let actions: Vec<UavAction> = (0..20).map(|_| walk.act(&env).unwrap()).collect();
    let mut original = Vec::new();
    for a in &actions {
        let t = env.step(a, &mut obs).unwrap();
        original.push((t, obs.clone()));
    }
    // The copy diverges first, then is rewound and replays the same actions.
    let mut obs2 = vec![0.0; copy.observation_len()];
    copy.step(&UavAction::new(Move::Left, vec![]), &mut obs2)
        .unwrap();
    copy.restore(&snapshot).unwrap();
    assert!(copy.snapshot().same_state(&snapshot));
    for (a, (t, o)) in actions.iter().zip(&original) {
        let t2 = copy.step(a, &mut obs2).unwrap();
        assert_eq!(&t2, t);
        assert_eq!(&obs2, o);
    }
    assert_eq!(copy.metrics(), env.metrics());
    assert_eq!(copy.trace(), env.trace());

    // A snapshot of another scenario is refused and changes nothing.
    let mut other = RisUavEnv::new(small(20, 16, 60), traced()).unwrap();
    other.reset(12, &mut obs).unwrap();
    let before = other.snapshot();
    assert!(matches!(
        other.restore(&snapshot),
        Err(EnvError::SnapshotMismatch { .. })
    ));
    assert!(other.snapshot().same_state(&before));
}

/// One device far to the north with the earliest deadline and two side by side
/// far to the south, 180 m from it. Best-case rates on the paper channel
/// (direct link only: `NoRis`, so scheduling every awake device is optimal):
/// 9.3 bits per slot overhead, 7.9 at 30 m, 4.9 at 60 m, 1.7 at 90 m, under
/// 0.4 beyond 120 m. Each device needs 20 bits in its 4-slot window, so it
/// needs the UAV within about 30 m for 2-3 slots, and 180 m is 6 moves of 30 m:
/// serving the northern device rules out both southern ones. GreedyDeadline
/// sees the northern device as feasible (3 slots to fly, 3 to upload, by its
/// deadline 6) and takes it first: 1 served. Flying south serves 2.
fn trap() -> Scenario {
    let mut c = small(3, 16, 8);
    c.area.size_x_m = 200.0;
    c.area.size_y_m = 200.0;
    c.uav.start_x_m = 100.0;
    c.uav.start_y_m = 100.0;
    c.uav.speed_m_s = 30.0;
    c.devices.window_slots = 4;
    let at = |x, y| Point3::new(x, y, 1.0);
    let device = |x, y, window_start: u32| Device {
        position: at(x, y),
        window_start,
        deadline: window_start + 4,
        data_bits: 20.0,
    };
    let devices = vec![
        device(100.0, 190.0, 2), // north, awake in slots 3..=6
        device(100.0, 10.0, 3),  // south, 4..=7
        device(110.0, 10.0, 4),  // south, 5..=8
    ];
    Scenario::from_devices(&c, devices).unwrap()
}

/// The most devices any move sequence serves when every awake device sends
/// every slot (depth-first over all 5^N sequences).
fn brute_force(env: &mut RisUavEnv, obs: &mut [f32]) -> u32 {
    if !env.is_running() {
        return env.metrics().served;
    }
    let here = env.snapshot();
    let mut best = 0;
    for m in Move::ALL {
        env.restore(&here).unwrap();
        let next = env.slot() + 1;
        let schedule: Vec<usize> = (0..3).filter(|&i| env.can_send(i, next)).collect();
        env.step(&UavAction::new(m, schedule), obs).unwrap();
        best = best.max(brute_force(env, obs));
    }
    env.restore(&here).unwrap();
    best
}

#[test]
fn on_a_hand_built_trap_the_planner_finds_the_optimum_and_greedy_does_not() {
    let config = EnvConfig {
        phases: PhaseMethod::NoRis,
        ..Default::default()
    };
    let mut env = RisUavEnv::with_scenario(trap(), config).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(0, &mut obs).unwrap();
    let optimum = brute_force(&mut env, &mut obs);
    // The optimum flies south and serves both southern devices; the northern
    // one (earliest deadline) is a trap: serving it leaves no time for them.
    assert_eq!(optimum, 2);
    let mut greedy = GreedyDeadline::new();
    assert_eq!(run_episode(&mut env, &mut greedy, 0).unwrap().served, 1);
    for budget in ["fast", "strong"] {
        let mut planner = Planner::new(PlannerConfig::preset(budget).unwrap()).unwrap();
        let m = run_episode(&mut env, &mut planner, 0).unwrap();
        assert_eq!(m.served, optimum, "{budget}");
    }
    assert!(upper_bound(&env).unwrap().served >= optimum);
}

#[test]
fn the_planner_is_legal_and_its_energy_is_the_trajectory_energy() {
    let mut env = RisUavEnv::new(small(20, 16, 60), traced()).unwrap();
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    for seed in 0..3 {
        let m = run_episode(&mut env, &mut planner, seed).unwrap();
        let c = env.scenario().config.radio.channels as usize;
        let start = env.scenario().uav_start();
        let mut positions = vec![[start.x, start.y]];
        for record in env.trace() {
            assert!(record.schedule.len() <= c);
            // The planner schedules only devices that can send.
            assert_eq!(record.info.wasted_channels, 0);
            positions.push(record.position);
        }
        let propulsion = env.propulsion();
        let expected = trajectory_energy(propulsion, &positions, 1.0).unwrap();
        assert!(
            (m.energy_j - expected).abs() <= 1e-9 * expected,
            "seed {seed}"
        );
    }
}

#[test]
fn the_planner_is_deterministic() {
    let mut env = RisUavEnv::new(small(20, 16, 60), traced()).unwrap();
    let mut a = Planner::new(PlannerConfig::fast()).unwrap();
    let mut b = Planner::new(PlannerConfig::fast()).unwrap();
    run_episode(&mut env, &mut a, 9).unwrap();
    let first = env.trace().to_vec();
    run_episode(&mut env, &mut b, 9).unwrap();
    assert_eq!(env.trace(), &first[..]);
}

#[test]
fn recording_the_trace_changes_nothing_the_planner_does() {
    // The planner builds its model once per world and plays its plan; a world
    // that records its trace is the same world (one UAV and a fleet of two).
    for uavs in [1, 2] {
        let mut world = small(20, 16, 60);
        world.fleet.uavs = uavs;
        world.fleet.starts.clear();
        let slots = world.time.horizon_slots as usize;
        let mut plain = RisUavEnv::new(world.clone(), EnvConfig::default()).unwrap();
        let mut recording = RisUavEnv::new(world, traced()).unwrap();
        for seed in 0..3 {
            let mut a = Planner::new(PlannerConfig::fast()).unwrap();
            let mut b = Planner::new(PlannerConfig::fast()).unwrap();
            let unrecorded = run_episode(&mut plain, &mut a, seed).unwrap();
            let recorded = run_episode(&mut recording, &mut b, seed).unwrap();
            assert_eq!(recorded, unrecorded, "{uavs} UAVs, seed {seed}");
            assert_eq!(recording.trace().len(), slots);
            assert!(plain.trace().is_empty());
        }
    }
}

#[test]
fn the_planner_beats_greedy_deadline_clearly() {
    let mut env = RisUavEnv::new(small(50, 16, 100), EnvConfig::default()).unwrap();
    let mut greedy = GreedyDeadline::new();
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    let (mut g, mut p) = (0, 0);
    for seed in 0..4 {
        g += run_episode(&mut env, &mut greedy, seed).unwrap().served;
        p += run_episode(&mut env, &mut planner, seed).unwrap().served;
    }
    // Measured: about 1.7x on the paper preset; 1.3x leaves room for small worlds.
    assert!(
        f64::from(p) >= 1.3 * f64::from(g),
        "planner {p} vs greedy {g}"
    );
}

#[test]
fn the_planner_replans_when_the_state_leaves_its_plan() {
    let mut env = RisUavEnv::new(small(20, 16, 60), EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(2, &mut obs).unwrap();
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    planner.reset(2);
    let mut walk = RandomMasked(ChaCha8Rng::seed_from_u64(1));
    // Another policy flies the first 10 slots; the planner takes over from there.
    for _ in 0..10 {
        let a = walk.act(&env).unwrap();
        env.step(&a, &mut obs).unwrap();
    }
    while env.is_running() {
        let a = planner.act(&env).unwrap();
        env.step(&a, &mut obs).unwrap();
    }
    // It plays its plan to the letter after taking over: what it planned is what it got.
    assert_eq!(env.metrics().served, planner.planned_served());
}

#[test]
fn planner_budgets_are_validated() {
    assert!(matches!(
        PlannerConfig::preset("huge"),
        Err(EnvError::InvalidConfig { .. })
    ));
    let zero = PlannerConfig {
        beam_width: 0,
        ..PlannerConfig::fast()
    };
    assert!(matches!(
        Planner::new(zero),
        Err(EnvError::InvalidConfig {
            field: "beam_width",
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    /// No policy beats the bound: the baselines, a random masked policy and the planner.
    #[test]
    fn the_bound_is_above_every_policy(
        devices in 2u32..10,
        horizon in 10u32..40,
        window in 2u32..10,
        sampled in any::<bool>(),
        seed in 0u64..1000,
    ) {
        let mut c = small(devices, 8, horizon);
        c.devices.window_slots = window.min(horizon);
        c.channel.rho_db = 0.0;
        c.channel.beta_1 = 3.2;
        if sampled {
            c.channel.direct_gain = ris_uav_channel::DirectGainModel::Sampled;
        }
        let mut env = RisUavEnv::new(c, EnvConfig::default()).unwrap();
        let mut policies: Vec<Box<dyn Policy>> = vec![
            Box::new(GreedyDeadline::new()),
            Box::new(RandomWalk::new()),
            Box::new(Stationary::new()),
            Box::new(RandomMasked(ChaCha8Rng::seed_from_u64(0))),
            Box::new(Planner::new(PlannerConfig::fast()).unwrap()),
        ];
        for p in &mut policies {
            let served = run_episode(&mut env, p.as_mut(), seed).unwrap().served;
            let bound = upper_bound(&env).unwrap();
            prop_assert!(bound.served >= served, "{} served {served} > bound {}", p.name(), bound.served);
            prop_assert!(bound.servable_alone >= bound.served);
        }
    }
}

#[test]
fn scheduled_replanning_only_ever_improves_the_plan() {
    let mut env = RisUavEnv::new(small(20, 16, 60), EnvConfig::default()).unwrap();
    let mut once = Planner::new(PlannerConfig::fast()).unwrap();
    let mut often = Planner::new(PlannerConfig {
        replan_every_slots: 5,
        ..PlannerConfig::fast()
    })
    .unwrap();
    for seed in 0..3 {
        let first = run_episode(&mut env, &mut once, seed).unwrap().served;
        let replanned = run_episode(&mut env, &mut often, seed).unwrap().served;
        assert!(replanned >= first, "seed {seed}: {replanned} < {first}");
        assert_eq!(replanned, often.planned_served());
    }
}
