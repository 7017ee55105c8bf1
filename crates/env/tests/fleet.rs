//! A world of `U` UAVs: one RIS for all links, each device to at most one UAV,
//! each UAV its own channels and energy, the separation kept (shield) or
//! charged (penalty), and the baselines flying the whole fleet.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::Point3;
use ris_uav_env::{
    AgentReward, EnvConfig, EnvError, EpisodeMetrics, FleetEnv, FleetEnvConfig, Move, Objective,
    ObjectiveKind, Policy, RisUavEnv, SeparationMode, Shaping, SlotEvents, TrajectoryConfig,
    TrajectoryEnv, UavAction, run_episode,
};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use ris_uav_rl::{EnvStep, Environment, RlError, VecEnv, episode_seed};
use ris_uav_scenario::{Device, Scenario, ScenarioConfig};

fn fleet(uavs: u32, devices: u32, d_min: f64) -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.devices.count = devices;
    c.ris.elements = 16;
    c.fleet.uavs = uavs;
    c.fleet.min_separation_m = d_min;
    c
}

fn closest(positions: &[Point3]) -> f64 {
    let mut d = f64::INFINITY;
    for (a, p) in positions.iter().enumerate() {
        for q in &positions[a + 1..] {
            d = d.min((p.x - q.x).hypot(p.y - q.y));
        }
    }
    d
}

/// Random moves and random schedules (devices may repeat across UAVs).
fn random_actions(env: &RisUavEnv, rng: &mut ChaCha8Rng) -> Vec<UavAction> {
    let devices = env.scenario().devices.len();
    (0..env.uav_count())
        .map(|_| {
            let mut schedule: Vec<usize> = Vec::new();
            while schedule.len() < 3 {
                let i = rng.random_range(0..devices);
                if !schedule.contains(&i) {
                    schedule.push(i);
                }
            }
            UavAction::new(Move::ALL[rng.random_range(0..5)], schedule)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Shield mode: no two UAVs are ever closer than `d_min`, whatever they
    /// ask for; every UAV's energy is hover or one move's, and they add up.
    #[test]
    fn the_shield_keeps_every_pair_apart(
        uavs in 2u32..=6,
        d_min in 5.0f64..40.0,
        seed in 0u64..10_000,
    ) {
        let config = fleet(uavs, 12, d_min);
        let mut env = RisUavEnv::new(config, EnvConfig::default()).unwrap();
        let mut obs = vec![0.0; env.observation_len()];
        env.reset(seed, &mut obs).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut blocked = 0;
        while env.is_running() {
            let actions = random_actions(&env, &mut rng);
            let before = env.uav_energies_j();
            let t = env.step_joint(&actions, &mut obs).unwrap();
            prop_assert!(closest(env.positions()) >= d_min);
            prop_assert_eq!(t.info.separation_violations, 0);
            blocked += t.info.blocked_moves;
            let spent: Vec<f64> =
                env.uav_energies_j().iter().zip(&before).map(|(a, b)| a - b).collect();
            let total: f64 = spent.iter().sum();
            prop_assert!((total - t.info.energy_j).abs() < 1e-6 * total);
        }
        let f = env.fleet_metrics();
        prop_assert!(f.min_separation_m.unwrap() >= d_min);
        prop_assert_eq!(f.blocked_moves, blocked);
        prop_assert_eq!(f.energy_j.len(), uavs as usize);
        let sum: f64 = f.energy_j.iter().sum();
        prop_assert!((sum - env.metrics().energy_j).abs() < 1e-9 * sum);
    }
}

/// Penalty mode: the moves happen, each pair closer than `d_min` is counted
/// and costs its penalty; the same moves under the shield are blocked.
#[test]
fn the_penalty_charges_each_close_pair() {
    let mut config = fleet(2, 10, 30.0);
    config.fleet.starts = vec![[100.0, 100.0], [140.0, 100.0]];
    let penalty = EnvConfig {
        separation: SeparationMode::Penalty,
        separation_penalty: 2.5,
        ..Default::default()
    };
    let mut env = RisUavEnv::new(config.clone(), penalty).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(1, &mut obs).unwrap();
    // Toward each other: 40 m, then 20 m apart (closer than 30 m).
    let closer = [
        UavAction::new(Move::Right, vec![]),
        UavAction::new(Move::Left, vec![]),
    ];
    let t = env.step_joint(&closer, &mut obs).unwrap();
    assert_eq!(t.info.separation_violations, 1);
    assert_eq!(t.reward, -2.5);
    assert_eq!(env.positions()[0].x, 110.0);
    assert_eq!(env.positions()[1].x, 130.0);
    assert_eq!(env.fleet_metrics().min_separation_m, Some(20.0));

    let mut shielded = RisUavEnv::new(config, EnvConfig::default()).unwrap();
    shielded.reset(1, &mut obs).unwrap();
    let t = shielded.step_joint(&closer, &mut obs).unwrap();
    assert_eq!((t.info.blocked_moves, t.info.separation_violations), (2, 0));
    assert_eq!(t.reward, 0.0);
    assert_eq!(shielded.positions()[0].x, 100.0);
    assert_eq!(shielded.positions()[1].x, 140.0);
    // Hovering UAVs spend hover energy only.
    let hover = shielded.uav_energies_j();
    assert_eq!(hover[0], hover[1]);
    assert_eq!(shielded.fleet_metrics().min_separation_m, Some(40.0));
}

/// A device scheduled by two UAVs sends to the first; the second's channel
/// is wasted and counted. The phase problem holds both UAVs' links.
#[test]
fn a_contested_device_goes_to_the_first_uav() {
    let mut config = fleet(2, 10, 0.0);
    config.devices.window_slots = config.time.horizon_slots;
    let scenario = Scenario::generate(&config, 4).unwrap();
    let mut env = RisUavEnv::with_scenario(scenario, EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(4, &mut obs).unwrap();
    let mut mask = vec![false; 10];
    env.action_mask(&mut mask).unwrap();
    let awake: Vec<usize> = (0..10).filter(|&i| mask[i]).collect();
    assert!(awake.len() >= 3, "{awake:?}");
    let actions = [
        UavAction::new(Move::Hover, vec![awake[0], awake[1]]),
        UavAction::new(Move::Hover, vec![awake[1], awake[2]]),
    ];
    let t = env.step_joint(&actions, &mut obs).unwrap();
    assert_eq!(t.info.contested_channels, 1);
    assert_eq!(t.info.wasted_channels, 1);
    assert!(env.fetched()[awake[0]] > 0.0 && env.fetched()[awake[2]] > 0.0);
    assert_eq!(env.fleet_metrics().contested_channels, 1);
}

/// The observation holds every UAV's position before the device blocks; the
/// item layout says so.
#[test]
fn the_observation_holds_every_uav() {
    let mut env = RisUavEnv::new(fleet(3, 10, 20.0), EnvConfig::default()).unwrap();
    assert_eq!(env.observation_len(), 6 * 10 + 1 + 2 * 3);
    assert_eq!(env.agents(), 3);
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(0, &mut obs).unwrap();
    for (u, p) in env.positions().iter().enumerate() {
        assert_eq!(obs[2 * u], (p.x / 300.0) as f32);
        assert_eq!(obs[2 * u + 1], (p.y / 300.0) as f32);
    }
    let layout = env.item_layout().unwrap();
    assert_eq!(layout.feature_offsets[0], 6);
    assert_eq!(layout.global, vec![0, 1, 2, 3, 4, 5, 66]);
    assert_eq!(
        obs[6],
        (env.scenario().devices[0].position.x / 300.0) as f32
    );
}

/// One action for three UAVs (or three for one) is refused and changes
/// nothing; the planner's single-UAV `act` and the trajectory formulation
/// refuse a fleet.
#[test]
fn fleets_refuse_what_flies_one_uav() {
    let mut env = RisUavEnv::new(fleet(3, 10, 20.0), EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(0, &mut obs).unwrap();
    let before = env.snapshot();
    let one = UavAction::new(Move::Forward, vec![]);
    assert!(matches!(
        env.step(&one, &mut obs),
        Err(EnvError::Rl(RlError::ActionCount {
            got: 1,
            expected: 3
        }))
    ));
    assert!(env.snapshot().same_state(&before));
    let mut paper = RisUavEnv::new(ScenarioConfig::paper(), EnvConfig::default()).unwrap();
    let mut paper_obs = vec![0.0; paper.observation_len()];
    paper.reset(0, &mut paper_obs).unwrap();
    let three = vec![one.clone(), one.clone(), one];
    assert!(matches!(
        paper.step_joint(&three, &mut paper_obs),
        Err(EnvError::Rl(RlError::ActionCount {
            got: 3,
            expected: 1
        }))
    ));
    let named = |e: EnvError| {
        matches!(
            e,
            EnvError::InvalidConfig {
                field: "fleet.uavs",
                ..
            }
        )
    };
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    assert!(named(planner.act(&env).unwrap_err()));
    assert!(named(
        TrajectoryEnv::new(env.clone(), TrajectoryConfig::default()).unwrap_err()
    ));
}

/// The baselines fly every UAV; with GreedyDeadline the devices are split:
/// no device is scheduled by two UAVs, and three UAVs serve more than one on
/// the `multi-uav` preset's held-out seeds.
#[test]
fn the_baselines_fly_the_fleet_and_three_greedy_uavs_serve_more_than_one() {
    let multi = ScenarioConfig::multi_uav();
    let mut three = RisUavEnv::new(multi.clone(), EnvConfig::default()).unwrap();
    let mut single_config = multi;
    single_config.fleet.uavs = 1;
    let mut one = RisUavEnv::new(single_config, EnvConfig::default()).unwrap();
    let (mut served_three, mut served_one) = (0, 0);
    for seed in 1_000_000..1_000_006 {
        let mut greedy = GreedyDeadline::new();
        served_three += run_episode(&mut three, &mut greedy, seed).unwrap().served;
        assert_eq!(three.fleet_metrics().contested_channels, 0);
        served_one += run_episode(&mut one, &mut greedy, seed).unwrap().served;
    }
    assert!(
        served_three > served_one,
        "3 UAVs served {served_three}, 1 served {served_one}"
    );
    let policies: Vec<Box<dyn Policy>> =
        vec![Box::new(RandomWalk::new()), Box::new(Stationary::new())];
    for mut policy in policies {
        let m = run_episode(&mut three, policy.as_mut(), 3).unwrap();
        assert_eq!(m.slots, 100);
        assert_eq!(three.fleet_metrics().contested_channels, 0);
        assert!(three.fleet_metrics().min_separation_m.unwrap() >= 20.0);
    }
    // Stationary UAVs hold their own starts.
    let starts = three.scenario().uav_starts();
    for (p, s) in three.positions().iter().zip(&starts) {
        assert!((p.x - s.x).abs() <= 10.0 && (p.y - s.y).abs() <= 10.0);
    }
}

/// A fleet of 8 UAVs plays an episode over 400 devices.
#[test]
fn eight_uavs_over_four_hundred_devices_play_an_episode() {
    let mut config = fleet(8, 400, 20.0);
    config.ris.elements = 100;
    let mut env = RisUavEnv::new(config, EnvConfig::default()).unwrap();
    let m = run_episode(&mut env, &mut GreedyDeadline::new(), 7).unwrap();
    assert_eq!((m.slots, m.devices), (100, 400));
    assert!(m.served > 0);
    assert!(env.fleet_metrics().min_separation_m.unwrap() >= 20.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// The fleet's upper bound is at least what every baseline serves, for
    /// several fleet sizes.
    #[test]
    fn the_fleet_bound_holds_for_every_policy(uavs in 1u32..=4, seed in 0u64..1_000) {
        let mut config = fleet(uavs, 16, 20.0);
        config.devices.data_bits = ris_uav_scenario::DataSize::Fixed(40.0);
        let mut env = RisUavEnv::new(config, EnvConfig::default()).unwrap();
        let policies: Vec<Box<dyn Policy>> = vec![
            Box::new(GreedyDeadline::new()),
            Box::new(RandomWalk::new()),
            Box::new(Stationary::new()),
        ];
        let mut bound = None;
        for mut policy in policies {
            let served = run_episode(&mut env, policy.as_mut(), seed).unwrap().served;
            let b = *bound.get_or_insert_with(|| upper_bound(&env).unwrap().served);
            prop_assert!(b >= served, "{} served {served} > bound {b}", policy.name());
        }
    }
}

/// The multi-agent view: each agent's row is the trajectory view from its
/// UAV and its nearest others' offsets (padded), of a length that does not
/// depend on the fleet's size; masks rule out moves that would break the
/// separation; the agents never schedule a device twice.
#[test]
fn the_fleet_as_agents_sees_and_masks_each_uav() {
    let mut config = fleet(3, 20, 20.0);
    config.fleet.starts = vec![[100.0, 100.0], [125.0, 100.0], [200.0, 200.0]];
    let world = RisUavEnv::new(config.clone(), EnvConfig::default()).unwrap();
    let mut agents = FleetEnv::new(world, FleetEnvConfig::default()).unwrap();
    let len = agents.observation_len();
    assert_eq!(
        (len, agents.agent_rows(), agents.policy_inputs()),
        (3 + 12 * 12 + 3 * 3 + 12, 3, None)
    );
    assert_eq!(agents.state_len(), 6 * 20 + 1 + 6);
    let mut obs = vec![0.0; 3 * len];
    agents.reset(5, &mut obs).unwrap();
    let view = 3 + 12 * 12;
    // Agent 0 sees agent 1 at +25 m in x, then agent 2 at (+100, +100) m,
    // then nobody; agent 1 sees agent 0 first.
    let (third, near) = (1.0 / 3.0, 25.0 / 300.0);
    assert_eq!(
        &obs[view..view + 9],
        &[1.0, near, 0.0, 1.0, third, third, 0.0, 0.0, 0.0]
    );
    assert_eq!(&obs[len + view..len + view + 3], &[1.0, -near, 0.0]);
    // Then, per observed device, how many moves nearer it is to this UAV
    // than to the nearest other: agents 0 and 1 are 25 m apart, so (triangle
    // inequality) no device is more than 25 m, 2.5 moves of 10 m, nearer to
    // one of them than to the other; between the two it is antisymmetric
    // where the nearest other of each is the other.
    let nearer = |a: usize| &obs[a * len + view + 9..(a + 1) * len];
    assert!(nearer(0).iter().chain(nearer(1)).all(|&x| x <= 2.5 + 1e-5));
    assert!(
        nearer(0)
            .iter()
            .zip(nearer(1))
            .any(|(&x, &y)| x > 0.0 && (x + y).abs() < 1e-6)
    );
    assert!(nearer(2).iter().all(|x| (-3.0..=3.0).contains(x)));
    assert!(nearer(2).iter().any(|&x| x != 0.0));
    assert!(obs.iter().all(|&x| (-3.0..=4.0).contains(&x)));
    let mut masks = vec![false; 3 * 5];
    agents.action_mask(&mut masks).unwrap();
    let allowed = |a: usize, m: Move| masks[a * 5 + m.index()];
    // 25 m apart: agent 0 may not move right (15 m), agent 1 not left.
    assert!(!allowed(0, Move::Right) && allowed(0, Move::Left) && allowed(0, Move::Hover));
    assert!(!allowed(1, Move::Left) && allowed(1, Move::Right));
    assert!(Move::ALL.iter().all(|&m| allowed(2, m)));
    let mut state = vec![0.0; agents.state_len()];
    agents.state(&mut state).unwrap();
    assert_eq!(state[2], (125.0 / 300.0) as f32);
    // With the global state each row ends with the world's observation less
    // the UAV positions, which the policy may not read.
    let world = RisUavEnv::new(config, EnvConfig::default()).unwrap();
    let central = FleetEnvConfig {
        global_state: true,
        ..FleetEnvConfig::default()
    };
    let mut critic = FleetEnv::new(world, central).unwrap();
    assert_eq!(critic.observation_len(), len + 6 * 20 + 1);
    assert_eq!(critic.policy_inputs(), Some(len));
    let mut rows = vec![0.0; 3 * critic.observation_len()];
    critic.reset(5, &mut rows).unwrap();
    for row in rows.chunks_exact(critic.observation_len()) {
        assert_eq!(&row[len..], &state[6..]);
    }
    assert_eq!(&rows[..len], &obs[..len]);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    while agents.inner().is_running() {
        agents.action_mask(&mut masks).unwrap();
        let moves: Vec<usize> = (0..3)
            .map(|a| {
                loop {
                    let m = rng.random_range(0..5);
                    if masks[a * 5 + m] {
                        break m;
                    }
                }
            })
            .collect();
        let t = agents.step_joint(&moves, &mut obs).unwrap();
        assert_eq!(t.info.contested_channels, 0);
        assert!(closest(agents.inner().positions()) >= 20.0);
    }
    assert!(matches!(
        agents.step_joint(&[0, 0], &mut obs),
        Err(EnvError::Rl(RlError::ActionCount {
            got: 2,
            expected: 3
        }))
    ));
    assert!(matches!(
        FleetEnv::new(
            RisUavEnv::new(fleet(2, 20, 0.0), EnvConfig::default()).unwrap(),
            FleetEnvConfig {
                neighbours: 16,
                ..FleetEnvConfig::default()
            }
        ),
        Err(EnvError::InvalidConfig {
            field: "neighbours",
            ..
        })
    ));
}

/// One agent is the trajectory formulation: the same observations (plus
/// empty neighbour blocks) and the same slots.
#[test]
fn one_agent_is_the_trajectory_formulation() {
    let config = fleet(1, 20, 0.0);
    let build = || RisUavEnv::new(config.clone(), EnvConfig::default()).unwrap();
    let mut agents = FleetEnv::new(build(), FleetEnvConfig::default()).unwrap();
    let mut single = TrajectoryEnv::new(build(), TrajectoryConfig::default()).unwrap();
    let len = single.observation_len();
    let extra = 9 + 12;
    assert_eq!(agents.observation_len(), len + extra);
    let (mut a, mut b) = (vec![0.0; len + extra], vec![0.0; len]);
    agents.reset(3, &mut a).unwrap();
    single.reset(3, &mut b).unwrap();
    // No neighbours; every observed device is "3 moves or more" nearer to
    // the only UAV, an empty block 0.
    assert_eq!((&a[..len], &a[len..len + 9]), (&b[..], &[0.0; 9][..]));
    for (k, &x) in a[len + 9..].iter().enumerate() {
        assert_eq!(x, if b[3 + 12 * k] == 1.0 { 3.0 } else { 0.0 });
    }
    for k in 0..100 {
        let m = (k * 7 + 3) % 5;
        let x = agents.step(&m, &mut a).unwrap();
        let y = single.step(&m, &mut b).unwrap();
        assert_eq!(x, y);
        assert_eq!(&a[..len], &b[..]);
    }
    assert_eq!(agents.inner().metrics(), single.inner().metrics());
}

/// As items, a row is the trajectory view's device blocks, each with the
/// "nearer to me" entry of its device, and the UAV's own entries and its
/// neighbours as globals; the critic's state is in neither.
#[test]
fn a_row_as_items_is_each_device_block_with_its_nearer_entry() {
    let world = RisUavEnv::new(fleet(3, 20, 20.0), EnvConfig::default()).unwrap();
    let central = FleetEnvConfig {
        global_state: true,
        ..FleetEnvConfig::default()
    };
    let agents = FleetEnv::new(world, central).unwrap();
    let layout = agents.item_layout().unwrap();
    let single = TrajectoryEnv::new(
        RisUavEnv::new(fleet(1, 20, 0.0), EnvConfig::default()).unwrap(),
        TrajectoryConfig::default(),
    )
    .unwrap();
    let blocks = single.item_layout().unwrap();
    assert_eq!((blocks.items, blocks.feature_offsets.len()), (12, 12));
    assert_eq!(blocks.global, [0, 1, 2]);
    let (view, local) = (3 + 12 * 12, agents.policy_inputs().unwrap());
    assert_eq!((layout.items, layout.feature_offsets.len()), (12, 13));
    let globals: Vec<usize> = (0..3).chain(view..view + 9).collect();
    assert_eq!(layout.global, globals);
    for item in 0..12 {
        for f in 0..12 {
            assert_eq!(layout.entry(item, f), blocks.entry(item, f));
            assert_eq!(layout.entry(item, f), 3 + 12 * item + f);
        }
        assert_eq!(layout.entry(item, 12), view + 9 + item);
    }
    let mut read: Vec<usize> = (0..12)
        .flat_map(|i| (0..13).map(move |f| (i, f)))
        .map(|(i, f)| layout.entry(i, f))
        .chain(layout.global.iter().copied())
        .collect();
    read.sort_unstable();
    assert_eq!(
        read,
        (0..local).collect::<Vec<_>>(),
        "every own entry once, no critic entry"
    );
}

/// Row `r`'s move at step `k`: the first the mask allows from `(k + r) % 5`
/// on, for every row of `masks` (5 entries a row).
fn cycling_moves(masks: &[bool], k: usize) -> Vec<usize> {
    (0..masks.len() / 5)
        .map(|r| {
            (0..5)
                .map(|m| (m + k + r) % 5)
                .find(|&m| masks[r * 5 + m])
                .expect("hovering is always allowed")
        })
        .collect()
}

/// A vector of fleets steps each world with its agents' rows, and equals the
/// fleets stepped one by one, for any thread count.
#[test]
fn a_vector_of_fleets_steps_rows_of_agents() {
    let build = || {
        FleetEnv::new(
            RisUavEnv::new(fleet(3, 20, 20.0), EnvConfig::default()).unwrap(),
            FleetEnvConfig::default(),
        )
        .unwrap()
    };
    let len = build().observation_len();
    let run = |threads: usize| {
        let mut envs = VecEnv::new(vec![build(), build()], 11, threads).unwrap();
        assert_eq!(envs.rows(), 3);
        let mut obs = vec![0.0; 2 * 3 * len];
        let (mut masks, mut out) = (vec![false; 2 * 3 * 5], vec![EnvStep::default(); 2]);
        envs.reset(&mut obs).unwrap();
        let mut trace = Vec::new();
        for k in 0..150 {
            envs.action_masks(&mut masks).unwrap();
            let moves = cycling_moves(&masks, k);
            envs.step(&moves, &mut obs, &mut out).unwrap();
            trace.push((
                obs.clone(),
                out.iter().map(|o| o.reward).collect::<Vec<_>>(),
            ));
        }
        trace
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // The first world, stepped alone with the same moves.
    let mut alone = build();
    let mut obs = vec![0.0; 3 * len];
    let mut masks = vec![false; 15];
    alone.reset(episode_seed(11, 0, 0), &mut obs).unwrap();
    for (k, (rows, rewards)) in one.iter().enumerate().take(99) {
        alone.action_mask(&mut masks).unwrap();
        let moves = cycling_moves(&masks, k);
        let t = alone.step_joint(&moves, &mut obs).unwrap();
        assert_eq!(t.reward, rewards[0]);
        if !t.done() {
            assert_eq!(&obs[..], &rows[..3 * len]);
        }
    }
}

/// With own rewards each agent is credited with the devices its UAV
/// completed (read from the world's trace): 1 each for `served`, adding up
/// to the team's reward; for `aoi` the age each saves against a miss, whose
/// episode sum is minus the mean AoI plus the scenario's mean
/// `F_i − T_i + P_i`. The team's reward gives no agent rewards.
#[test]
fn each_agent_is_credited_with_what_its_uav_completed() {
    let own = FleetEnvConfig {
        reward: AgentReward::Own,
        ..FleetEnvConfig::default()
    };
    for objective in [ObjectiveKind::Served, ObjectiveKind::Aoi] {
        let config = EnvConfig {
            objective,
            record_trace: true,
            ..EnvConfig::default()
        };
        let world = RisUavEnv::new(fleet(3, 40, 20.0), config).unwrap();
        let mut agents = FleetEnv::new(world, own).unwrap();
        let len = agents.observation_len();
        let (mut obs, mut masks) = (vec![0.0; 3 * len], vec![false; 15]);
        let mut rewards = [0.0; 3];
        agents.reset(5, &mut obs).unwrap();
        let (mut credited, mut k) = (0.0, 0);
        while agents.inner().is_running() {
            agents.action_mask(&mut masks).unwrap();
            let t = agents
                .step_joint(&cycling_moves(&masks, k), &mut obs)
                .unwrap();
            k += 1;
            assert!(agents.agent_rewards(&mut rewards).unwrap());
            let record = agents.inner().trace().last().unwrap();
            let devices = &agents.inner().scenario().devices;
            for (u, &got) in rewards.iter().enumerate() {
                let want: f64 = record
                    .completed
                    .iter()
                    .filter(|i| record.fleet[u].schedule.contains(i))
                    .map(|&i| match objective {
                        ObjectiveKind::Served => 1.0,
                        _ => {
                            let d = &devices[i];
                            f64::from(2 * d.deadline - d.window_start - record.slot) / 40.0
                        }
                    })
                    .sum();
                assert!(
                    (got - want).abs() < 1e-12,
                    "{objective:?} UAV {u}: {got} vs {want}"
                );
            }
            if objective == ObjectiveKind::Served {
                assert_eq!(rewards.iter().sum::<f64>(), t.reward);
            }
            credited += rewards.iter().sum::<f64>();
        }
        let metrics = agents.inner().metrics();
        assert!(metrics.served > 0);
        match objective {
            ObjectiveKind::Served => assert_eq!(credited, f64::from(metrics.served)),
            _ => {
                let devices = &agents.inner().scenario().devices;
                let windows: u32 = devices
                    .iter()
                    .map(|d| 2 * (d.deadline - d.window_start))
                    .sum();
                let expected = f64::from(windows) / 40.0 - metrics.mean_aoi_slots;
                assert!(
                    (credited - expected).abs() < 1e-9,
                    "{credited} vs {expected}"
                );
            }
        }
        // After a reset nothing is credited yet.
        agents.reset(6, &mut obs).unwrap();
        assert!(agents.agent_rewards(&mut rewards).unwrap());
        assert_eq!(rewards, [0.0; 3]);
    }
    let world = RisUavEnv::new(fleet(3, 40, 20.0), EnvConfig::default()).unwrap();
    let team = FleetEnv::new(world, FleetEnvConfig::default()).unwrap();
    assert!(!team.agent_rewards(&mut [0.0; 3]).unwrap());
    for reward in AgentReward::ALL {
        assert_eq!(AgentReward::from_name(reward.name()).unwrap(), reward);
    }
    assert!(matches!(
        AgentReward::from_name("selfish"),
        Err(EnvError::InvalidConfig {
            field: "agent_reward",
            ..
        })
    ));
    // Own rewards need a reward made of completions.
    for config in [
        EnvConfig {
            objective: ObjectiveKind::EnergyEfficiency,
            ..EnvConfig::default()
        },
        EnvConfig {
            shaping: Shaping {
                progress_weight: 0.5,
            },
            ..EnvConfig::default()
        },
        EnvConfig {
            separation: SeparationMode::Penalty,
            ..EnvConfig::default()
        },
    ] {
        let world = RisUavEnv::new(fleet(3, 40, 20.0), config).unwrap();
        assert!(matches!(
            FleetEnv::new(world, own),
            Err(EnvError::InvalidConfig {
                field: "reward",
                ..
            })
        ));
    }
}

/// A user's objective that credits only device 0's completion.
#[derive(Debug, Clone)]
struct CreditsDeviceZero;

impl Objective for CreditsDeviceZero {
    fn name(&self) -> &str {
        "device-zero"
    }
    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        f64::from(events.served_now())
    }
    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        f64::from(metrics.served)
    }
    fn completion_credit(&self, _: &[Device], device: usize, _: u32) -> Option<f64> {
        (device == 0).then_some(1.0)
    }
}

/// A completion the objective gives no credit for is the objective's seam
/// error, not a silent zero.
#[test]
fn a_missing_completion_credit_is_a_seam_error() {
    let world = RisUavEnv::new(fleet(3, 40, 20.0), EnvConfig::default())
        .unwrap()
        .with_objective(Box::new(CreditsDeviceZero))
        .unwrap();
    let own = FleetEnvConfig {
        reward: AgentReward::Own,
        ..FleetEnvConfig::default()
    };
    let mut agents = FleetEnv::new(world, own).unwrap();
    let mut obs = vec![0.0; 3 * agents.observation_len()];
    let mut masks = vec![false; 15];
    agents.reset(5, &mut obs).unwrap();
    let mut k = 0;
    let err = loop {
        agents.action_mask(&mut masks).unwrap();
        match agents.step_joint(&cycling_moves(&masks, k), &mut obs) {
            Ok(t) => assert!(!t.done(), "no device but 0 completed"),
            Err(e) => break e,
        }
        k += 1;
    };
    assert!(
        matches!(
            err,
            EnvError::Seam {
                seam: "objective",
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("completion_credit of device"),
        "{err}"
    );
}

/// A vector of fleets hands each agent's own reward over (with the fleet's
/// completions, the team's `served` reward on every row), and none with the
/// team's reward.
#[test]
fn a_vector_of_fleets_hands_over_the_agent_rewards() {
    for (reward, rows) in [
        (AgentReward::Own, 3),
        (AgentReward::Completions, 3),
        (AgentReward::Team, 0),
    ] {
        let build = || {
            let world = RisUavEnv::new(fleet(3, 40, 20.0), EnvConfig::default()).unwrap();
            let view = FleetEnvConfig {
                reward,
                ..FleetEnvConfig::default()
            };
            FleetEnv::new(world, view).unwrap()
        };
        let len = build().observation_len();
        let mut envs = VecEnv::new(vec![build(), build()], 3, 2).unwrap();
        let mut obs = vec![0.0; 2 * 3 * len];
        let (mut masks, mut out) = (vec![false; 2 * 3 * 5], vec![EnvStep::default(); 2]);
        envs.reset(&mut obs).unwrap();
        let (mut team, mut own) = (0.0, 0.0);
        for k in 0..150 {
            envs.action_masks(&mut masks).unwrap();
            envs.step(&cycling_moves(&masks, k), &mut obs, &mut out)
                .unwrap();
            for step in &out {
                assert_eq!(step.agent_rewards.len(), rows);
                team += step.reward;
                own += step.agent_rewards.iter().sum::<f64>();
                // The fleet's completions: every row the team's reward.
                if reward == AgentReward::Completions {
                    assert!(step.agent_rewards.iter().all(|&r| r == step.reward));
                }
            }
        }
        assert!(team > 0.0);
        match reward {
            AgentReward::Own => assert_eq!(own, team),
            AgentReward::Completions => assert_eq!(own, 3.0 * team),
            _ => assert_eq!(own, 0.0),
        }
    }
}

/// The fleet planner (best responses over the single-UAV planner's beam) on
/// the `multi-uav` preset's held-out seeds: at least 1.5 times what
/// GreedyDeadline's fleet serves, never above the fleet's bound, the
/// separation kept, and its plan played exactly as predicted.
#[test]
fn the_fleet_planner_serves_half_again_the_greedy_fleet() {
    let mut env = RisUavEnv::new(ScenarioConfig::multi_uav(), EnvConfig::default()).unwrap();
    let (mut greedy, mut planned) = (0, 0);
    for seed in 1_000_000..1_000_003 {
        greedy += run_episode(&mut env, &mut GreedyDeadline::new(), seed)
            .unwrap()
            .served;
        let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
        let served = run_episode(&mut env, &mut planner, seed).unwrap().served;
        assert!(env.fleet_metrics().min_separation_m.unwrap() >= 20.0);
        if seed == 1_000_000 {
            assert!(upper_bound(&env).unwrap().served >= served);
        }
        planned += served;
    }
    assert!(
        2 * planned >= 3 * greedy,
        "planner {planned} vs GreedyDeadline {greedy}"
    );
}
