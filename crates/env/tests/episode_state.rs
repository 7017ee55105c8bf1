//! Episode states as bytes (`Environment::snapshot_state` / `restore_state`):
//! a fresh environment built the same way continues a restored episode
//! exactly, for every built-in environment and through a `VecEnv`; states it
//! cannot use are typed errors that change nothing.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{
    ChannelKind, EnvConfig, EnvError, Move, PhaseMethod, RisUavEnv, TrajectoryConfig,
    TrajectoryEnv, UavAction,
};
use ris_uav_rl::{CartPole, EnvStep, Environment, RlError, Transition, VecEnv};
use ris_uav_scenario::{Scenario, ScenarioConfig};

fn small(devices: u32, horizon: u32) -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.devices.count = devices;
    c.ris.elements = 8;
    c.time.horizon_slots = horizon;
    c.devices.window_slots = c.devices.window_slots.min(horizon);
    c
}

/// Every stochastic part on: sampled LoS states, Rician fading, random
/// phases, and the trace recorded.
fn stochastic() -> EnvConfig {
    EnvConfig {
        channel: ChannelKind::Rician,
        phases: PhaseMethod::Random,
        record_trace: true,
        ..Default::default()
    }
}

/// A random move and a random schedule of the allowed devices.
fn random_action(env: &RisUavEnv, rng: &mut ChaCha8Rng) -> UavAction {
    let mut mask = vec![false; env.scenario().devices.len()];
    env.action_mask(&mut mask).unwrap();
    let mut allowed: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
    let c = env.scenario().config.radio.channels as usize;
    let mut schedule = Vec::new();
    while schedule.len() < c && !allowed.is_empty() {
        schedule.push(allowed.swap_remove(rng.random_range(0..allowed.len())));
    }
    UavAction::new(Move::ALL[rng.random_range(0..5)], schedule)
}

/// Steps `env` with `actions` to the end of the episode (or of the actions),
/// returning every observation and transition.
fn play<E: Environment>(
    env: &mut E,
    actions: &[E::Action],
) -> Vec<(Vec<f32>, Transition<E::Info>)> {
    let mut out = Vec::new();
    for a in actions {
        let mut obs = vec![0.0; env.observation_len()];
        let t = env.step(a, &mut obs).unwrap();
        let done = t.done();
        out.push((obs, t));
        if done {
            break;
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// A world drawing its scenarios: the fresh copy is built on another
    /// scenario (seed 0's) and regenerates the state's from its seed.
    #[test]
    fn a_restored_world_continues_exactly(seed in 0u64..1_000, at in 0usize..12, fixed: bool) {
        let config = small(12, 16);
        let build = || if fixed {
            RisUavEnv::with_scenario(Scenario::generate(&config, 3).unwrap(), stochastic()).unwrap()
        } else {
            RisUavEnv::new(config.clone(), stochastic()).unwrap()
        };
        let mut env = build();
        let mut obs = vec![0.0; env.observation_len()];
        env.reset(seed, &mut obs).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..at {
            let a = random_action(&env, &mut rng);
            env.step(&a, &mut obs).unwrap();
        }
        let state = env.snapshot_state().unwrap().unwrap();
        let mut copy = build();
        copy.restore_state(&state).unwrap();
        prop_assert!(copy.snapshot().same_state(&env.snapshot()));
        prop_assert_eq!(copy.scenario(), env.scenario());
        let (mut a, mut b) = (vec![0.0; obs.len()], vec![0.0; obs.len()]);
        env.observe(&mut a).unwrap();
        copy.observe(&mut b).unwrap();
        prop_assert_eq!(&a, &b);
        let actions: Vec<UavAction> = (0..16).map(|_| random_action(&env, &mut rng)).collect();
        prop_assert_eq!(play(&mut env, &actions), play(&mut copy, &actions));
        prop_assert_eq!(env.metrics(), copy.metrics());
        prop_assert_eq!(env.trace(), copy.trace());
    }
}

#[test]
fn the_trajectory_formulation_continues_exactly() {
    let build = || {
        TrajectoryEnv::generate(
            small(20, 24),
            EnvConfig::default(),
            TrajectoryConfig::default(),
        )
        .unwrap()
    };
    let mut env = build();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(11, &mut obs).unwrap();
    for k in 0..9 {
        env.step(&(k % 5), &mut obs).unwrap();
    }
    let mut copy = build();
    copy.restore_state(&env.snapshot_state().unwrap().unwrap())
        .unwrap();
    let moves: Vec<usize> = (0..24).map(|k| (k * 3) % 5).collect();
    let (first, second) = (play(&mut env, &moves), play(&mut copy, &moves));
    assert_eq!(first.len(), 24 - 9);
    assert_eq!(first, second);
    assert_eq!(env.inner().metrics(), copy.inner().metrics());
}

/// A vector restored from a snapshot, on another thread count, goes on as
/// the original across episode ends (the horizon is 6 slots).
#[test]
fn a_restored_vector_continues_exactly() {
    let envs = || {
        (0..5)
            .map(|_| {
                TrajectoryEnv::generate(small(8, 6), stochastic(), TrajectoryConfig::default())
            })
            .collect::<Result<Vec<_>, _>>()
            .unwrap()
    };
    let mut a = VecEnv::new(envs(), 21, 2).unwrap();
    let len = 5 * a.observation_len();
    let (mut obs, mut out) = (vec![0.0; len], vec![EnvStep::default(); 5]);
    a.reset(&mut obs).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut moves = || {
        (0..5)
            .map(|_| rng.random_range(0..5))
            .collect::<Vec<usize>>()
    };
    for _ in 0..8 {
        a.step(&moves(), &mut obs, &mut out).unwrap();
    }
    let state = a.snapshot().unwrap().unwrap();
    assert_eq!(state.seed, 21);
    assert!(state.envs.iter().all(|e| e.episode == 1));
    let mut b = VecEnv::new(envs(), 0, 1).unwrap();
    b.restore(&state).unwrap();
    let mut obs_b = obs.clone();
    let mut out_b = out.clone();
    let mut ended = 0;
    for _ in 0..10 {
        let m = moves();
        a.step(&m, &mut obs, &mut out).unwrap();
        b.step(&m, &mut obs_b, &mut out_b).unwrap();
        assert_eq!((&obs, &out), (&obs_b, &out_b));
        ended += out.iter().filter(|s| s.finished.is_some()).count();
    }
    assert_eq!(
        ended, 10,
        "two more episode ends in each of the 5 environments"
    );
    assert_eq!(a.snapshot().unwrap(), b.snapshot().unwrap());
    let short = VecEnv::new(envs().into_iter().take(2).collect(), 0, 1);
    assert!(matches!(
        short.unwrap().restore(&state),
        Err(EnvError::Rl(RlError::BadSnapshot { .. }))
    ));
}

/// States an environment cannot use are refused, and leave it as it was.
#[test]
fn unusable_states_are_typed_errors_that_change_nothing() {
    let config = small(10, 12);
    let mut env = RisUavEnv::with_scenario(
        Scenario::generate(&config, 1).unwrap(),
        EnvConfig::default(),
    )
    .unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(2, &mut obs).unwrap();
    env.step(&UavAction::new(Move::Right, vec![]), &mut obs)
        .unwrap();
    let before = env.snapshot();
    // Another fixed world's state.
    let mut other = RisUavEnv::with_scenario(
        Scenario::generate(&config, 9).unwrap(),
        EnvConfig::default(),
    )
    .unwrap();
    other.reset(2, &mut obs).unwrap();
    let foreign = other.snapshot_state().unwrap().unwrap();
    assert!(matches!(
        env.restore_state(&foreign),
        Err(EnvError::SnapshotMismatch { .. })
    ));
    // Another kind of environment's, garbage, a truncated one, one whose
    // lengths disagree with its device count, and inconsistent slots.
    let mut pole = CartPole::new();
    pole.reset(0, &mut [0.0; 4]).unwrap();
    let own = env.snapshot_state().unwrap().unwrap();
    let text = String::from_utf8(own.clone()).unwrap();
    let inconsistent = text.replacen("\"devices\":10", "\"devices\":11", 1);
    assert_ne!(inconsistent, text);
    // A slot past the horizon (and one the energy meter never counted).
    let late = text.replacen("\"slot\":1,", "\"slot\":4000000000,", 1);
    let uncounted = text.replacen("\"slot\":1,", "\"slot\":2,", 1);
    assert!(late != text && uncounted != text);
    for bad in [
        pole.snapshot_state().unwrap().unwrap(),
        b"not json".to_vec(),
        own[..own.len() / 2].to_vec(),
        inconsistent.into_bytes(),
        late.into_bytes(),
        uncounted.into_bytes(),
    ] {
        let e = env.restore_state(&bad).unwrap_err();
        assert!(
            matches!(e, EnvError::Rl(RlError::BadSnapshot { .. })),
            "{e}"
        );
    }
    assert!(env.snapshot().same_state(&before));
    env.restore_state(&own).unwrap();
    assert!(env.snapshot().same_state(&before));
}

/// A fleet's state (every UAV's position and energy, its counters) restores
/// into a fresh world that goes on exactly.
#[test]
fn a_restored_fleet_continues_exactly() {
    let mut config = small(12, 20);
    config.fleet.uavs = 3;
    config.fleet.min_separation_m = 20.0;
    let build = || RisUavEnv::new(config.clone(), stochastic()).unwrap();
    let mut env = build();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(8, &mut obs).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut joint = |env: &RisUavEnv| -> Vec<UavAction> {
        (0..3).map(|_| random_action(env, &mut rng)).collect()
    };
    for _ in 0..7 {
        let actions = joint(&env);
        env.step_joint(&actions, &mut obs).unwrap();
    }
    let mut copy = build();
    copy.restore_state(&env.snapshot_state().unwrap().unwrap())
        .unwrap();
    assert_eq!(copy.fleet_metrics(), env.fleet_metrics());
    let mut copy_obs = obs.clone();
    while env.is_running() {
        let actions = joint(&env);
        let a = env.step_joint(&actions, &mut obs).unwrap();
        let b = copy.step_joint(&actions, &mut copy_obs).unwrap();
        assert_eq!((a, &obs), (b, &copy_obs));
    }
    assert_eq!(copy.fleet_metrics(), env.fleet_metrics());
    assert_eq!(copy.metrics(), env.metrics());
}

/// A fleet's state restored into a world of another fleet size is refused
/// before anything changes.
#[test]
fn a_state_of_another_fleet_size_is_refused() {
    let mut three = small(10, 12);
    three.fleet.uavs = 3;
    let mut env = RisUavEnv::new(three, EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(6, &mut obs).unwrap();
    let state = env.snapshot_state().unwrap().unwrap();
    let mut one = RisUavEnv::new(small(10, 12), EnvConfig::default()).unwrap();
    let mut one_obs = vec![0.0; one.observation_len()];
    one.reset(1, &mut one_obs).unwrap();
    let before = one.snapshot();
    let e = one.restore_state(&state).unwrap_err();
    assert!(e.to_string().contains("3 UAVs"), "{e}");
    assert!(one.snapshot().same_state(&before));
    assert_eq!(one.scenario().seed, Some(1));
}
