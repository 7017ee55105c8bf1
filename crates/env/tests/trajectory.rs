//! The trajectory formulation: its observation by hand, its mask, and that a
//! step is the paper MDP's step with the rule's schedule.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::Point3;
use ris_uav_env::{
    DEVICE_FEATURES, EnvConfig, Move, RateScheduler, RisUavEnv, TrajectoryConfig, TrajectoryEnv,
    TrajectoryView, UavAction,
};
use ris_uav_plan::GreedyDeadline;
use ris_uav_rl::Environment;
use ris_uav_scenario::{Device, Scenario, ScenarioConfig};

fn two_devices() -> Scenario {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 2;
    c.ris.elements = 16;
    let device = |x, y, window_start: u32| Device {
        position: Point3::new(x, y, 1.0),
        window_start,
        deadline: window_start + 10,
        data_bits: 50.0,
    };
    Scenario::from_devices(&c, vec![device(180.0, 110.0, 20), device(150.0, 160.0, 0)]).unwrap()
}

fn close(got: f32, want: f64, what: &str) {
    assert!(
        (f64::from(got) - want).abs() < 1e-6,
        "{what}: {got} vs {want}"
    );
}

#[test]
fn the_observation_is_the_documented_features() {
    let scenario = two_devices();
    let inner = RisUavEnv::with_scenario(scenario.clone(), EnvConfig::default()).unwrap();
    let mut rates = RateScheduler::new();
    let overhead = |rates: &mut RateScheduler, i: usize| {
        let p = scenario.devices[i].position;
        rates.rate(&inner, Point3::new(p.x, p.y, 50.0), i).unwrap()
    };
    let (r0, r1) = (overhead(&mut rates, 0), overhead(&mut rates, 1));
    let mut env = TrajectoryEnv::new(
        inner.clone(),
        TrajectoryConfig {
            observed_devices: 3,
        },
    )
    .unwrap();
    assert_eq!(env.observation_len(), 3 + 3 * DEVICE_FEATURES);
    let mut obs = vec![9.0; env.observation_len()];
    env.reset(0, &mut obs).unwrap();
    // Global: the UAV at the centre, slot 0.
    close(obs[0], 0.5, "x_U / X");
    close(obs[1], 0.5, "y_U / Y");
    close(obs[2], 0.0, "n / N");
    // Device 1 (deadline 10) comes first: 10 m north of the UAV, awake from slot 1.
    let need1 = (50.0 / r1).ceil();
    let first = &obs[3..3 + DEVICE_FEATURES];
    let want1 = [
        1.0,
        0.0,
        10.0 / 300.0,
        0.1,                         // 1 move / L = 10
        0.0,                         // opens in (0 - 0) / 10
        1.0,                         // closes in 10 / 10
        1.0,                         // nothing received yet
        need1 / 10.0,                // slots of upload above it
        (10.0 - 1.0 - need1) / 10.0, // slack: F - max(n + travel, T) - need
        1.0,                         // can finish
        0.0,                         // 0 moves east
        1.0,                         // 1 move north
    ];
    for (k, (&got, want)) in first.iter().zip(want1).enumerate() {
        close(got, want, &format!("device 1, feature {k}"));
    }
    // Device 0 (deadline 30): 30 m east, 40 m south: 50 m, 5 moves.
    let need0 = (50.0 / r0).ceil();
    let second = &obs[3 + DEVICE_FEATURES..3 + 2 * DEVICE_FEATURES];
    let want0 = [
        1.0,
        30.0 / 300.0,
        -40.0 / 300.0,
        0.5,
        2.0,
        3.0,
        1.0,
        need0 / 10.0,
        (30.0 - 20.0 - need0) / 10.0,
        1.0,
        3.0,  // 3 moves east
        -3.0, // 4 moves south, clamped to 3
    ];
    for (k, (&got, want)) in second.iter().zip(want0).enumerate() {
        close(got, want, &format!("device 0, feature {k}"));
    }
    // No third device: an empty block.
    assert!(obs[3 + 2 * DEVICE_FEATURES..].iter().all(|&x| x == 0.0));

    // After moving east: device 1 is awake, partly uploaded, one move west.
    env.step(&Move::Right.index(), &mut obs).unwrap();
    let fetched = env.inner().fetched()[1];
    assert!(fetched > 0.0, "the rule schedules the awake device");
    let first = &obs[3..3 + DEVICE_FEATURES];
    close(first[1], -10.0 / 300.0, "dx after the move");
    close(first[4], -0.1, "opened one slot ago");
    close(first[5], 0.9, "closes in 9 slots");
    close(first[6], (50.0 - fetched) / 50.0, "remaining share");
    close(first[10], -1.0, "one move west");
}

#[test]
fn a_step_is_the_paper_step_with_the_rule_s_schedule() {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 20;
    c.ris.elements = 16;
    let mut env =
        TrajectoryEnv::generate(c.clone(), EnvConfig::default(), TrajectoryConfig::default())
            .unwrap();
    let mut paper = RisUavEnv::new(c, EnvConfig::default()).unwrap();
    let mut rule = GreedyDeadline::new();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut obs = vec![0.0; env.observation_len()];
    let mut paper_obs = vec![0.0; paper.observation_len()];
    env.reset(8, &mut obs).unwrap();
    paper.reset(8, &mut paper_obs).unwrap();
    while paper.is_running() {
        let choice = rng.random_range(0..5);
        let movement = Move::ALL[choice];
        let at = paper.target_of(movement).unwrap_or(paper.position());
        let schedule = rule.schedule_at(&paper, at).unwrap();
        let want = paper
            .step(&UavAction::new(movement, schedule), &mut paper_obs)
            .unwrap();
        let got = env.step(&choice, &mut obs).unwrap();
        assert_eq!(got, want);
    }
    assert_eq!(env.inner().metrics(), paper.metrics());
}

#[test]
fn the_mask_allows_exactly_the_moves_that_stay_inside() {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 5;
    c.ris.elements = 8;
    c.uav.start_x_m = 0.0;
    c.uav.start_y_m = 0.0;
    let mut env =
        TrajectoryEnv::generate(c, EnvConfig::default(), TrajectoryConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    let mut mask = [false; 5];
    env.reset(1, &mut obs).unwrap();
    env.action_mask(&mut mask).unwrap();
    // In the south-west corner: no move west or south.
    assert_eq!(mask, [false, true, true, false, true]);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    while env.inner().is_running() {
        env.action_mask(&mut mask).unwrap();
        for (m, &allowed) in Move::ALL.iter().zip(&mask) {
            assert_eq!(
                allowed,
                *m == Move::Hover || env.inner().target_of(*m).is_some()
            );
        }
        let allowed: Vec<usize> = (0..5).filter(|&i| mask[i]).collect();
        let choice = allowed[rng.random_range(0..allowed.len())];
        let t = env.step(&choice, &mut obs).unwrap();
        assert!(
            !t.info.blocked_move,
            "an allowed move never leaves the area"
        );
    }
    // A wrong mask length and an unknown move are errors.
    assert!(env.action_mask(&mut [true; 4]).is_err());
    let mut fresh = obs.clone();
    env.reset(2, &mut fresh).unwrap();
    assert!(env.step(&5, &mut fresh).is_err());
}

#[test]
fn the_view_of_a_paper_env_is_the_trajectory_env_s_observation() {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 15;
    c.ris.elements = 8;
    let config = TrajectoryConfig {
        observed_devices: 6,
    };
    let mut env = TrajectoryEnv::generate(c, EnvConfig::default(), config).unwrap();
    let mut view = TrajectoryView::new(config).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    let mut seen = vec![0.0; view.observation_len()];
    env.reset(4, &mut obs).unwrap();
    for step in 0..40 {
        view.observe(env.inner(), &mut seen).unwrap();
        assert_eq!(seen, obs, "slot {step}");
        env.step(&(step % 5), &mut obs).unwrap();
    }
    assert!(
        TrajectoryConfig {
            observed_devices: 0
        }
        .validate()
        .is_err()
    );
}
