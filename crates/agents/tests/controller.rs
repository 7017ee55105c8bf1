//! The learned controller's pieces on a small world: PPO learns the trajectory
//! formulation, behaviour cloning imitates GreedyDeadline, the planner-taught
//! controller plays the paper's MDP, and a bad teacher label is refused.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_agents::{ControllerConfig, ControllerPolicy, MAX_TEACHER_EPISODES, train_controller};
use ris_uav_env::{
    EnvConfig, Policy, RisUavEnv, TrajectoryConfig, TrajectoryEnv, TrajectoryView, run_episode,
};
use ris_uav_plan::GreedyDeadline;
use ris_uav_ppo::{
    Actor, Agent, Demonstrations, MAX_BATCH_SIZE, MAX_THREADS, MAX_UPDATE_EPOCHS, Ppo, PpoConfig,
    PpoError, collect_demonstrations,
};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

/// 8 devices in 150 m x 150 m, M = 16, 40 slots of which each device is awake
/// for 10; data sizes the UAV must hover nearby to collect.
fn small_world() -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 8;
    c.ris.elements = 16;
    c.ris.x_m = 75.0;
    c.area.size_x_m = 150.0;
    c.area.size_y_m = 150.0;
    c.uav.start_x_m = 70.0;
    c.uav.start_y_m = 70.0;
    c.time.horizon_slots = 40;
    c
}

fn trajectory_envs(n: usize) -> Vec<TrajectoryEnv> {
    (0..n)
        .map(|_| {
            TrajectoryEnv::generate(
                small_world(),
                EnvConfig::default(),
                TrajectoryConfig::default(),
            )
            .unwrap()
        })
        .collect()
}

/// Mean served devices of `agent` playing greedily on `seeds`.
fn served(agent: &Agent<usize>, seeds: std::ops::Range<u64>) -> f64 {
    let mut env = RisUavEnv::new(small_world(), EnvConfig::default()).unwrap();
    let view = TrajectoryView::new(TrajectoryConfig::default()).unwrap();
    let mut policy = ControllerPolicy::new(agent.try_clone().unwrap(), view, true).unwrap();
    mean_served(&mut env, &mut policy, seeds)
}

fn mean_served(env: &mut RisUavEnv, policy: &mut dyn Policy, seeds: std::ops::Range<u64>) -> f64 {
    let n = seeds.end - seeds.start;
    seeds
        .map(|s| f64::from(run_episode(env, policy, s).unwrap().served))
        .sum::<f64>()
        / n as f64
}

/// A uniformly random allowed move each slot (the rule schedules).
fn random_served(seeds: std::ops::Range<u64>) -> f64 {
    let mut env = TrajectoryEnv::generate(
        small_world(),
        EnvConfig::default(),
        TrajectoryConfig::default(),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut obs = vec![0.0; env.observation_len()];
    let mut mask = [true; 5];
    let n = seeds.end - seeds.start;
    let mut total = 0.0;
    for seed in seeds {
        env.reset(seed, &mut obs).unwrap();
        while env.inner().is_running() {
            env.action_mask(&mut mask).unwrap();
            let allowed: Vec<usize> = (0..5).filter(|&i| mask[i]).collect();
            env.step(&allowed[rng.random_range(0..allowed.len())], &mut obs)
                .unwrap();
        }
        total += f64::from(env.inner().metrics().served);
    }
    total / n as f64
}

const TEST: std::ops::Range<u64> = 1_000_000..1_000_030;

/// Measured on the 30 test seeds: uniformly random allowed moves serve 3.8
/// devices here, PPO after 60k steps 5.6 (GreedyDeadline 4.2). With the
/// advantage's sign flipped the agent learns to avoid devices and serves 1.1.
#[test]
fn ppo_learns_the_trajectory_formulation() {
    let config = PpoConfig {
        num_envs: 8,
        n_steps: 40,
        minibatch_size: 160,
        total_timesteps: 60_000,
        gamma: 0.95,
        gae_lambda: 0.9,
        ent_coef: 0.003,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(config, trajectory_envs(8)).unwrap();
    let mut last = None;
    while !ppo.is_done() {
        last = Some(ppo.train_iteration().unwrap());
    }
    let last = last.unwrap();
    // The diagnostics a user reads in train.csv are there and sane.
    assert!(last.explained_variance.is_finite() && last.explained_variance <= 1.0);
    assert!(last.approx_kl > 0.0 && last.entropy > 0.0);
    assert_eq!(last.imitation_loss, 0.0);
    let random = random_served(TEST);
    let learned = served(ppo.agent(), TEST);
    assert!(
        learned > random + 0.8,
        "PPO {learned} vs random moves {random}"
    );
}

/// Cloning GreedyDeadline's moves from 150 of its episodes: the clone agrees
/// with it on most states (measured 0.89) and serves close to what it serves
/// (measured 4.5 against 4.2).
#[test]
fn behaviour_cloning_imitates_greedy_deadline() {
    let config = PpoConfig {
        num_envs: 1,
        n_steps: 40,
        minibatch_size: 40,
        total_timesteps: 40,
        learning_rate: 1e-3,
        hidden: 64,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(config, trajectory_envs(1)).unwrap();
    let mut env = trajectory_envs(1).pop().unwrap();
    let mut greedy = GreedyDeadline::new();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let demos = collect_demonstrations(
        &mut env,
        0..150,
        Actor::Teacher,
        |e: &TrajectoryEnv| e.teacher_choice(&mut greedy),
        0.95,
        &mut rng,
    )
    .unwrap();
    assert_eq!(demos.len(), 150 * 40);
    let stats = ppo.imitate(&demos, 60, 256, 1e-3).unwrap();
    assert!(stats.agreement > 0.8, "agreement {}", stats.agreement);
    let mut paper = RisUavEnv::new(small_world(), EnvConfig::default()).unwrap();
    let heuristic = mean_served(&mut paper, &mut greedy, TEST);
    let clone = served(ppo.agent(), TEST);
    assert!(
        clone >= 0.8 * heuristic,
        "clone {clone} vs GreedyDeadline {heuristic}"
    );
}

/// The whole pipeline on the small world: imitation of the planner, a short
/// PPO phase, and the controller beats GreedyDeadline (measured 5.3 against
/// 4.2, agreement with the planner 0.84).
#[test]
fn the_planner_taught_controller_beats_greedy_deadline() {
    let mut config = ControllerConfig::ours();
    config.ppo.n_steps = 40;
    config.ppo.minibatch_size = 160;
    config.ppo.total_timesteps = 320;
    config.teacher_episodes = 150;
    config.imitation_epochs = 60;
    let (ppo, imitation) =
        train_controller(&small_world(), EnvConfig::default(), &config, |_| Ok(())).unwrap();
    assert!(imitation.agreement > 0.6, "{imitation:?}");
    let mut paper = RisUavEnv::new(small_world(), EnvConfig::default()).unwrap();
    let mut greedy = GreedyDeadline::new();
    let heuristic = mean_served(&mut paper, &mut greedy, TEST);
    let learned = served(ppo.agent(), TEST);
    assert!(
        learned > heuristic,
        "controller {learned} vs GreedyDeadline {heuristic}"
    );
}

#[test]
fn demonstrations_refuse_what_does_not_fit() {
    let mut d = Demonstrations::new(3, 5);
    assert!(d.push(&[0.0; 3], &[true; 5], 2, 1.0).is_ok());
    // A choice the mask forbids, a wrong observation, a wrong mask.
    assert!(
        d.push(&[0.0; 3], &[true, true, false, true, true], 2, 1.0)
            .is_err()
    );
    assert!(d.push(&[0.0; 4], &[true; 5], 2, 1.0).is_err());
    assert!(d.push(&[0.0; 3], &[true; 4], 2, 1.0).is_err());
    assert!(d.push(&[0.0; 3], &[true; 5], 5, 1.0).is_err());
    assert_eq!(d.len(), 1);
    let mut config = ControllerConfig::ours();
    config.teacher_episodes = 0;
    assert!(config.validate().is_err());
}

// The census of bad controller configurations: each size at its maximum
// and just past it, each refused with a typed error naming the field.

/// Asserts the controller config is refused with `InvalidCount` for `field`.
fn assert_controller_count(config: &ControllerConfig, field: &str, value: u64) {
    match config.validate() {
        Err(PpoError::InvalidCount {
            field: got,
            value: v,
            ..
        }) => assert_eq!((got, v), (field, value)),
        other => panic!("expected InvalidCount for {field}, got {other:?}"),
    }
}

#[test]
fn controller_sizes_at_their_maximum_are_accepted() {
    let c = ControllerConfig {
        teacher_episodes: MAX_TEACHER_EPISODES,
        imitation_epochs: MAX_UPDATE_EPOCHS,
        imitation_minibatch: MAX_BATCH_SIZE,
        teacher_threads: MAX_THREADS,
        ..ControllerConfig::ours()
    };
    c.validate().unwrap();
}

#[test]
fn teacher_episodes_past_the_maximum_are_refused() {
    let c = ControllerConfig {
        teacher_episodes: MAX_TEACHER_EPISODES + 1,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "teacher_episodes", 100_001);
    assert!(c.validate().unwrap_err().to_string().contains("100000"));
}

#[test]
fn imitation_epochs_past_the_maximum_are_refused() {
    let c = ControllerConfig {
        imitation_epochs: MAX_UPDATE_EPOCHS + 1,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "imitation_epochs", 10_001);
}

#[test]
fn an_imitation_minibatch_past_the_maximum_is_refused() {
    let c = ControllerConfig {
        imitation_minibatch: MAX_BATCH_SIZE + 1,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "imitation_minibatch", (1 << 32) + 1);
}

#[test]
fn teacher_threads_past_the_maximum_are_refused() {
    let c = ControllerConfig {
        teacher_threads: MAX_THREADS + 1,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "teacher_threads", 1025);
}

#[test]
fn zero_teacher_episodes_are_refused() {
    let c = ControllerConfig {
        teacher_episodes: 0,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "teacher_episodes", 0);
}

#[test]
fn zero_imitation_minibatch_is_refused() {
    let c = ControllerConfig {
        imitation_minibatch: 0,
        ..ControllerConfig::ours()
    };
    assert_controller_count(&c, "imitation_minibatch", 0);
}

#[test]
fn a_nan_imitation_learning_rate_is_refused() {
    let c = ControllerConfig {
        imitation_learning_rate: f64::NAN,
        ..ControllerConfig::ours()
    };
    assert!(matches!(
        c.validate(),
        Err(PpoError::OutOfRange {
            field: "imitation_learning_rate",
            ..
        })
    ));
}

#[test]
fn a_controller_teacher_past_the_beam_maximum_is_refused() {
    let mut c = ControllerConfig::ours();
    c.teacher.beam_width = u32::MAX;
    let err = c.validate().unwrap_err();
    assert!(
        matches!(&err, PpoError::Env(e) if e.to_string().contains("beam_width")),
        "{err}"
    );
    // The environment's error travels as the source, typed.
    let source =
        std::error::Error::source(&err).and_then(|s| s.downcast_ref::<ris_uav_env::EnvError>());
    assert!(
        matches!(source, Some(ris_uav_env::EnvError::InvalidConfig { .. })),
        "{source:?}"
    );
}
