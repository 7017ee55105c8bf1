//! Baseline policies: determinism, behaviour, and the ranking they should show.

use ris_uav_env::{EnvConfig, Policy, RateScheduler, RisUavEnv, run_episode};
use ris_uav_plan::{GreedyDeadline, RandomWalk, Stationary};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

fn config() -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.ris.elements = 32;
    c
}

fn mean_served(policy: &mut dyn Policy, seeds: u64) -> f64 {
    let mut env = RisUavEnv::new(config(), EnvConfig::default()).unwrap();
    (0..seeds)
        .map(|s| f64::from(run_episode(&mut env, policy, s).unwrap().served))
        .sum::<f64>()
        / seeds as f64
}

#[test]
fn baselines_are_deterministic_given_the_seed() {
    let mut env = RisUavEnv::new(config(), EnvConfig::default()).unwrap();
    let policies: Vec<Box<dyn Policy>> = vec![
        Box::new(RandomWalk::new()),
        Box::new(Stationary::new()),
        Box::new(GreedyDeadline::new()),
    ];
    for mut p in policies {
        let a = run_episode(&mut env, p.as_mut(), 5).unwrap();
        let b = run_episode(&mut env, p.as_mut(), 5).unwrap();
        assert_eq!(a, b, "{}", p.name());
        assert_eq!(a.slots, 100);
    }
    // The random walk's path depends on the seed.
    let mut walk = RandomWalk::new();
    let d1 = run_episode(&mut env, &mut walk, 1).unwrap().distance_m;
    let mut env2 = RisUavEnv::with_scenario(env.scenario().clone(), EnvConfig::default()).unwrap();
    let d2 = run_episode(&mut env2, &mut walk, 2).unwrap().distance_m;
    let d1_again = run_episode(&mut env2, &mut walk, 1).unwrap().distance_m;
    assert_eq!(d1, d1_again);
    assert_ne!(d1, d2);
}

#[test]
fn stationary_flies_to_the_centre_and_stays() {
    let mut c = config();
    c.uav.start_x_m = 50.0;
    c.uav.start_y_m = 280.0;
    let mut env = RisUavEnv::new(
        c,
        EnvConfig {
            record_trace: true,
            ..Default::default()
        },
    )
    .unwrap();
    let mut p = Stationary::new();
    let m = run_episode(&mut env, &mut p, 0).unwrap();
    // 100 m east and 130 m south at 10 m per move: 23 moves.
    assert_eq!(m.distance_m, 230.0);
    let last = env.trace().last().unwrap();
    assert_eq!(last.position, [150.0, 150.0]);
}

#[test]
fn rate_scheduler_picks_the_best_senders() {
    let mut env = RisUavEnv::new(config(), EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(3, &mut obs).unwrap();
    let mut s = RateScheduler::new();
    let at = env.position();
    let picked = s.schedule(&env, at).unwrap();
    let senders: Vec<usize> = (0..50).filter(|&i| env.can_send(i, 1)).collect();
    assert_eq!(picked.len(), senders.len().min(3));
    let worst_picked = picked
        .iter()
        .map(|&i| s.rate(&env, at, i).unwrap())
        .fold(f64::INFINITY, f64::min);
    for i in senders.iter().filter(|i| !picked.contains(i)) {
        assert!(s.rate(&env, at, *i).unwrap() <= worst_picked);
    }
}

#[test]
fn greedy_deadline_beats_the_papers_baselines() {
    let seeds = 10;
    let greedy = mean_served(&mut GreedyDeadline::new(), seeds);
    let walk = mean_served(&mut RandomWalk::new(), seeds);
    let still = mean_served(&mut Stationary::new(), seeds);
    assert!(
        greedy > walk && greedy > still,
        "greedy {greedy}, walk {walk}, stationary {still}"
    );
}

#[test]
fn greedy_copes_with_devices_it_cannot_reach() {
    // A huge area, slow UAV and tiny rates far away: the feasibility arithmetic
    // must not overflow, and the policy just hovers or heads somewhere valid.
    let mut c = config();
    c.area.size_x_m = 1.0e6;
    c.area.size_y_m = 1.0e6;
    c.ris.x_m = 5.0e5;
    c.ris.y_m = 0.0;
    c.uav.start_x_m = 0.0;
    c.uav.start_y_m = 0.0;
    c.uav.speed_m_s = 0.001;
    let mut env = RisUavEnv::new(c, EnvConfig::default()).unwrap();
    let m = run_episode(&mut env, &mut GreedyDeadline::new(), 0).unwrap();
    assert_eq!(m.slots, 100);
}

#[test]
fn rate_scheduler_follows_the_environment_s_link() {
    // With the RIS ignored the ranking rate is the direct link's alone; with it,
    // the aligned cascade adds to it. Both use the expected gain (eq. 3).
    let mut env = RisUavEnv::new(config(), EnvConfig::default()).unwrap();
    let no_ris = EnvConfig {
        phases: ris_uav_env::PhaseMethod::NoRis,
        ..Default::default()
    };
    let mut env_no_ris = RisUavEnv::new(config(), no_ris).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(4, &mut obs).unwrap();
    env_no_ris.reset(4, &mut obs).unwrap();
    let mut s = RateScheduler::new();
    let at = env.position();
    let device = env.scenario().devices[0].position;
    let gain = env.channel().expected_direct_gain(at, device).unwrap();
    let direct_only = (1.0 + env.channel().snr_scale() * gain * gain).log2();
    let r_no_ris = s.rate(&env_no_ris, at, 0).unwrap();
    assert!((r_no_ris - direct_only).abs() <= 1e-12 * direct_only.max(1e-12));
    assert!(s.rate(&env, at, 0).unwrap() > r_no_ris);
    assert!(s.rate(&env, at, 50).is_err());
}

#[test]
fn fixed_scenarios_are_checked() {
    let mut scenario = ris_uav_scenario::Scenario::generate(&config(), 0).unwrap();
    scenario.devices[3].data_bits = 0.0;
    let err = RisUavEnv::with_scenario(scenario, EnvConfig::default())
        .err()
        .unwrap();
    assert!(err.to_string().contains("devices[3].data_bits"), "{err}");
}

/// The `ris-regime` preset is the regime its name promises: GreedyDeadline + BCD
/// serves several times more devices with M = 100 than without an RIS (the
/// paper preset's direct link makes the two nearly equal), and M = 50 lies between.
#[test]
fn in_the_ris_regime_the_ris_multiplies_served_devices() {
    let served = |m: u32| -> f64 {
        let mut config = ScenarioConfig::preset("ris-regime").unwrap();
        config.ris.elements = m;
        let mut env = RisUavEnv::new(config, EnvConfig::default()).unwrap();
        let mut policy = GreedyDeadline::new();
        (1_000_000..1_000_020)
            .map(|s| f64::from(run_episode(&mut env, &mut policy, s).unwrap().served))
            .sum::<f64>()
            / 20.0
    };
    let (none, half, full) = (served(0), served(50), served(100));
    assert!(
        none > 0.5,
        "the direct link alone should still serve some: {none}"
    );
    assert!(none < half && half < full, "{none} {half} {full}");
    assert!(full > 4.0 * none, "M = 100 gives {full}, no RIS {none}");
}
