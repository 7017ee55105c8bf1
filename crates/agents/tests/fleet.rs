//! The multi-UAV controller: one policy shared by the UAVs, each acting on
//! its own row; a centralised critic the policy never reads; the item
//! scorer reading each device alike; a policy trained with one fleet size
//! flying others; a fleet run that resumes exactly.

use std::fs;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_agents::{
    Critic, FleetControllerConfig, fleet_envs, fleet_planner_demonstrations,
    fleet_roll_in_demonstrations, fly_fleet, imitate_fleet_planner, train_fleet_controller,
};
use ris_uav_env::{AgentReward, EnvConfig, FleetEnv, Move, RisUavEnv};
use ris_uav_ppo::{Actor, Ppo, PpoConfig, Resumed, collect_joint_demonstrations};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

/// 3 UAVs over 16 devices, 30 slots.
fn world(uavs: u32) -> ScenarioConfig {
    let mut c = ScenarioConfig::multi_uav();
    c.devices.count = 16;
    c.ris.elements = 8;
    c.time.horizon_slots = 30;
    c.fleet.uavs = uavs;
    c.fleet.starts.clear();
    c
}

/// The recipe of `critic` (MAPPO keeps the MLP, IPPO is the item scorer),
/// shrunk.
fn config(critic: Critic) -> FleetControllerConfig {
    let mut c = match critic {
        Critic::Centralised => FleetControllerConfig::mappo(),
        Critic::Local => FleetControllerConfig::ours(),
    };
    c.controller.teacher_episodes = 2;
    c.controller.teacher_threads = 1;
    c.controller.imitation_epochs = 2;
    c.controller.imitation_minibatch = 30;
    c.controller.ppo = PpoConfig {
        num_envs: 2,
        n_steps: 15,
        minibatch_size: 30,
        update_epochs: 2,
        total_timesteps: 60,
        ..c.controller.ppo
    };
    c
}

fn weights(ppo: &Ppo<FleetEnv>) -> Vec<(String, Vec<f32>)> {
    let mut vars: Vec<_> = ppo
        .agent()
        .var_store()
        .variables()
        .into_iter()
        .map(|(name, t)| (name, Vec::<f32>::try_from(&t.flatten(0, -1)).unwrap()))
        .collect();
    vars.sort_by(|a, b| a.0.cmp(&b.0));
    vars
}

/// The teacher's demonstrations hold one state per UAV and slot; after
/// imitation and PPO, the policy's logits ignore the critic's part of a row
/// (MAPPO), the value reads it, and the same agent flies 1, 2 and 4 UAVs.
#[test]
fn a_shared_policy_trains_on_rows_and_flies_any_fleet() {
    let config = config(Critic::Centralised);
    let demos = fleet_planner_demonstrations(&world(3), EnvConfig::default(), &config).unwrap();
    assert_eq!(demos.len(), 2 * 30 * 3);
    let mut ppo = Ppo::new(
        config.controller.ppo.clone(),
        fleet_envs(&world(3), EnvConfig::default(), &config).unwrap(),
    )
    .unwrap();
    let stats = imitate_fleet_planner(&mut ppo, &world(3), EnvConfig::default(), &config).unwrap();
    assert!((0.0..=1.0).contains(&stats.agreement));
    while !ppo.is_done() {
        let s = ppo.train_iteration().unwrap();
        assert!(s.approx_kl.is_finite() && s.entropy > 0.0);
    }
    // 2 worlds x 30 slots per iteration: env steps count worlds, not UAVs.
    assert_eq!(ppo.env_steps(), 60);
    let shape = ppo.agent().shape().clone();
    let local = shape.policy_inputs.expect("a centralised critic's row");
    assert_eq!(shape.observation_len, local + 6 * 16 + 1);
    let mut row = vec![0.1f32; shape.observation_len];
    let (logits, value) = ppo.agent().evaluate_one(&row).unwrap();
    for x in &mut row[local..] {
        *x = -0.7;
    }
    let (logits_changed, value_changed) = ppo.agent().evaluate_one(&row).unwrap();
    assert_eq!(
        logits, logits_changed,
        "the policy reads the critic's entries"
    );
    assert_ne!(value, value_changed, "the critic ignores the world's state");
    let agent = ppo.into_agent();
    for uavs in [1, 2, 4] {
        let env = RisUavEnv::new(world(uavs), EnvConfig::default()).unwrap();
        let mut env = FleetEnv::new(env, config.view()).unwrap();
        let m = fly_fleet(&agent, &mut env, 1_000_000).unwrap();
        assert_eq!(m.slots, 30);
        assert!(m.served <= 16);
        let f = env.inner().fleet_metrics();
        assert_eq!(f.energy_j.len(), uavs as usize);
        if uavs > 1 {
            assert!(f.min_separation_m.unwrap() >= 20.0);
        }
    }
}

/// The planner taking over from a learner records only its own slots (a
/// row per UAV, fewer than whole episodes), the same on one thread as on
/// two and per scenario of its stream; a hand-over at the first slot is
/// the teacher's own episode.
#[test]
fn the_planner_takes_over_from_the_learner() {
    let config = config(Critic::Local);
    let ppo = Ppo::new(
        config.controller.ppo.clone(),
        fleet_envs(&world(3), EnvConfig::default(), &config).unwrap(),
    )
    .unwrap();
    let rolled = |threads: usize| {
        let mut c = config.clone();
        c.controller.teacher_threads = threads;
        fleet_roll_in_demonstrations(&world(3), EnvConfig::default(), &c, ppo.agent(), 0, 4)
            .unwrap()
    };
    let one = rolled(1);
    assert_eq!(one, rolled(2));
    // Scenarios 2 and 3 of the stream, on their own, are the last two of
    // the four.
    let last =
        fleet_roll_in_demonstrations(&world(3), EnvConfig::default(), &config, ppo.agent(), 2, 2)
            .unwrap();
    assert!(!last.is_empty() && last.len() < one.len());
    assert!(one.choices().ends_with(last.choices()));
    assert_eq!(one.len() % 3, 0);
    assert!(one.len() < 4 * 30 * 3, "{} states", one.len());

    let mut env = fleet_envs(&world(3), EnvConfig::default(), &config)
        .unwrap()
        .remove(0);
    let hover = |_: &FleetEnv, labels: &mut [usize]| {
        labels.fill(Move::Hover.index());
        Ok(())
    };
    let mut play = |actor: Actor<'_>| {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        collect_joint_demonstrations(&mut env, [3, 4], actor, hover, 0.95, &mut rng).unwrap()
    };
    let taught = play(Actor::Teacher);
    assert_eq!(taught.len(), 2 * 30 * 3);
    let handed_over = play(Actor::RollIn {
        agent: ppo.agent(),
        max_steps: 0,
    });
    assert_eq!(handed_over, taught);
}

/// With own rewards the teacher's choices are the same, and each UAV's row
/// is taught the return of its own completions: with the `served`
/// objective the rows' targets add up to the team's, which every row gets
/// with the team's reward.
#[test]
fn own_rewards_teach_each_row_its_own_return() {
    let team = config(Critic::Local);
    let own = FleetControllerConfig {
        reward: AgentReward::Own,
        ..team.clone()
    };
    let demos = |c: &FleetControllerConfig| {
        fleet_planner_demonstrations(&world(3), EnvConfig::default(), c).unwrap()
    };
    let (shared, split) = (demos(&team), demos(&own));
    assert_eq!(shared.choices(), split.choices());
    let (shared, split) = (shared.returns(), split.returns());
    assert_eq!(shared.len(), 2 * 30 * 3);
    let mut differ = false;
    for (team, own) in shared.chunks_exact(3).zip(split.chunks_exact(3)) {
        assert!(team.iter().all(|&r| r == team[0]));
        let sum: f32 = own.iter().sum();
        assert!(
            (sum - team[0]).abs() <= 1e-4 * team[0].max(1.0),
            "{own:?} vs {team:?}"
        );
        differ |= own.iter().any(|&r| r != own[0]);
    }
    assert!(shared[0] > 0.0 && differ, "the teacher served nobody");
    // The evaluation view flies with the team's reward, whatever trained.
    assert_eq!(own.view(), team.view());
    assert_eq!(own.training_view().reward, AgentReward::Own);
    // A stored config that does not name the reward (every one before it
    // could be chosen) is the team's, and the team's is not written.
    let stored = serde_json::to_value(&team).unwrap();
    assert!(stored.get("reward").is_none());
    let read: FleetControllerConfig = serde_json::from_value(stored).unwrap();
    assert_eq!(read, team);
    let named = serde_json::to_value(&own).unwrap();
    assert_eq!(named["reward"], "own");
}

/// A fleet run checkpointed mid-episode resumes exactly: every agent row of
/// every world comes back (IPPO: no critic entries in the rows).
#[test]
fn a_fleet_run_resumes_exactly() {
    let config = config(Critic::Local);
    let envs = || fleet_envs(&world(3), EnvConfig::default(), &config).unwrap();
    let mut ppo = Ppo::new(config.controller.ppo.clone(), envs()).unwrap();
    assert_eq!(ppo.agent().shape().policy_inputs, None);
    ppo.train_iteration().unwrap();
    let dir = std::env::temp_dir().join(format!("ris-uav-fleet-resume-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    ppo.save(&dir).unwrap();
    let mut resumed = Ppo::resume(&dir, envs()).unwrap();
    assert_eq!(resumed.resumed(), Some(Resumed::Exactly));
    let mut a = ppo.train_iteration().unwrap();
    let mut b = resumed.train_iteration().unwrap();
    (a.wall_seconds, b.wall_seconds) = (0.0, 0.0);
    assert_eq!(a, b);
    assert_eq!(weights(&ppo), weights(&resumed));
    fs::remove_dir_all(&dir).unwrap();
}

/// The item scorer flies a fleet from each UAV's devices alone: its move
/// logits do not change when the row's neighbour-free entries are
/// permuted block by block, and it refuses a centralised critic, whose
/// world state it could not read.
#[test]
fn the_item_scorer_reads_each_device_and_refuses_a_central_critic() {
    use ris_uav_ppo::{PolicyArch, PpoError};
    let config = config(Critic::Local);
    assert_eq!(config.controller.ppo.policy_arch, PolicyArch::ItemScorer);
    let mut ppo = Ppo::new(
        config.controller.ppo.clone(),
        fleet_envs(&world(3), EnvConfig::default(), &config).unwrap(),
    )
    .unwrap();
    imitate_fleet_planner(&mut ppo, &world(3), EnvConfig::default(), &config).unwrap();
    let env = RisUavEnv::new(world(3), EnvConfig::default()).unwrap();
    let mut env = FleetEnv::new(env, config.view()).unwrap();
    let mut rows = vec![0.0; 3 * env.observation_len()];
    env.reset(7, &mut rows).unwrap();
    let row = &rows[..env.observation_len()];
    let (logits, _) = ppo.agent().evaluate_one(row).unwrap();
    // Swap devices 0 and 1: their blocks and their "nearer" entries.
    let mut swapped = row.to_vec();
    let k = config.controller.trajectory.observed_devices;
    let nearer = 3 + 12 * k + 9;
    for f in 0..12 {
        swapped.swap(3 + f, 3 + 12 + f);
    }
    swapped.swap(nearer, nearer + 1);
    assert_ne!(row, &swapped[..]);
    let (same, _) = ppo.agent().evaluate_one(&swapped).unwrap();
    for (a, b) in logits.iter().zip(&same) {
        assert!((a - b).abs() < 1e-5, "{logits:?} {same:?}");
    }
    let central = FleetControllerConfig {
        critic: Critic::Centralised,
        ..config
    };
    let err = central.validate().unwrap_err();
    assert!(matches!(err, PpoError::Incompatible { .. }), "{err}");
    assert!(err.to_string().contains("policy_arch = mlp"), "{err}");
    let err = train_fleet_controller(&world(3), EnvConfig::default(), &central, |_| Ok(()));
    assert!(matches!(err, Err(PpoError::Incompatible { .. })));
}

/// A policy reading none or more than the whole row, or an item scorer told
/// to read part of it, is refused before anything is built; an agent flown
/// on rows of another length is refused by name.
#[test]
fn bad_policy_inputs_and_rows_are_refused() {
    use ris_uav_ppo::{Agent, AgentShape, PolicyArch, PpoError};
    use ris_uav_rl::ActionSpace;
    let shape = |policy_inputs: Option<usize>, arch: PolicyArch| AgentShape {
        observation_len: 10,
        action_space: ActionSpace::Discrete { n: 5 },
        hidden: 8,
        hidden_layers: 1,
        arch,
        item_hidden: 8,
        item_layout: None,
        policy_inputs,
    };
    for (n, arch) in [
        (0, PolicyArch::Mlp),
        (11, PolicyArch::Mlp),
        (4, PolicyArch::ItemScorer),
    ] {
        let err = Agent::<usize>::new(shape(Some(n), arch), 0).unwrap_err();
        assert!(
            matches!(err, PpoError::BadDimension { value, .. } if value == n as i64),
            "{err}"
        );
        assert!(err.to_string().contains("policy_inputs"), "{err}");
    }
    let agent = Agent::<usize>::new(shape(Some(4), PolicyArch::Mlp), 0).unwrap();
    let env = RisUavEnv::new(world(2), EnvConfig::default()).unwrap();
    let mut env = FleetEnv::new(env, config(Critic::Local).view()).unwrap();
    let err = fly_fleet(&agent, &mut env, 0).unwrap_err();
    assert!(
        matches!(
            err,
            PpoError::LengthMismatch {
                field: "fleet observation row",
                expected: 10,
                ..
            }
        ),
        "{err}"
    );
}
