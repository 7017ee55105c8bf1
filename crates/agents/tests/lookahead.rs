//! The lookahead at execution (the rollout algorithm, one UAV at a time):
//! with a horizon to the episode's end it never returns less than its base,
//! for a rule and for a network, for the served and the AoI objective; a
//! horizon or a pass count of 0, and a base that moves too few UAVs, are
//! refused. Expert iteration: the lookahead one state at a time flies the
//! episode `fly_fleet_lookahead` flies; its labels do not depend on the
//! threads; the fit lowers the loss on them; bad settings are refused by
//! name.

use ris_uav_agents::{
    ExpertIterationConfig, FleetControllerConfig, FleetMoves, Lookahead, LookaheadConfig,
    PolicyMoves, fit_to_expert, fleet_envs, fleet_lookahead_demonstrations, fly_fleet,
    fly_fleet_lookahead, improve_by_lookahead,
};
use ris_uav_env::{EnvConfig, FleetEnv, ObjectiveKind, RisUavEnv};
use ris_uav_plan::{GreedyDeadline, Stationary};
use ris_uav_ppo::{Ppo, PpoError};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

/// 2 UAVs over 24 devices, 30 slots.
fn world() -> ScenarioConfig {
    let mut c = ScenarioConfig::multi_uav();
    c.devices.count = 24;
    c.ris.elements = 8;
    c.time.horizon_slots = 30;
    c.fleet.uavs = 2;
    c.fleet.starts.clear();
    c
}

fn fleet(objective: ObjectiveKind) -> FleetEnv {
    let config = EnvConfig {
        objective,
        ..EnvConfig::default()
    };
    let world = RisUavEnv::new(world(), config).unwrap();
    FleetEnv::new(world, FleetControllerConfig::ours().view()).unwrap()
}

/// The return of `base` flying every UAV of `env` by itself in the episode
/// of `seed` (its moves, the world's rule scheduling), written out apart
/// from the lookahead's loop.
fn base_return(base: &mut dyn FleetMoves, env: &mut FleetEnv, seed: u64) -> f64 {
    let (u, len) = (env.agent_rows(), env.observation_len());
    let (mut rows, mut mask, mut moves) = (vec![0.0; u * len], vec![false; u * 5], Vec::new());
    base.reset(seed);
    env.reset(seed, &mut rows).unwrap();
    let mut total = 0.0;
    while env.inner().is_running() {
        env.action_mask(&mut mask).unwrap();
        base.fleet_moves(std::slice::from_ref(env), &rows, &mask, &mut moves)
            .unwrap();
        total += env.step_joint(&moves, &mut rows).unwrap().reward;
    }
    total
}

fn lookahead_return(
    base: &mut dyn FleetMoves,
    env: &mut FleetEnv,
    seed: u64,
    config: &LookaheadConfig,
) -> f64 {
    fly_fleet_lookahead(base, env, seed, config)
        .unwrap()
        .total_reward
}

/// The rollout algorithm's cost improvement: every slot the base's move is
/// a candidate and each candidate's reward is the base's true return from
/// there (a deterministic world and base), so the episode returns at least
/// the base's, and a second pass keeps it. Bases: GreedyDeadline, hovering
/// and an untrained network.
#[test]
fn a_lookahead_to_the_end_returns_at_least_its_base() {
    let to_the_end = LookaheadConfig {
        horizon_slots: 30,
        sweeps: 1,
    };
    let twice = LookaheadConfig {
        sweeps: 2,
        ..to_the_end
    };
    let mut gained = 0.0;
    for objective in [ObjectiveKind::Served, ObjectiveKind::Aoi] {
        let mut env = fleet(objective);
        let mut greedy = PolicyMoves::new(GreedyDeadline::new());
        let mut hover = PolicyMoves::new(Stationary::new());
        let config = FleetControllerConfig::ours();
        let envs = fleet_envs(&world(), EnvConfig::default(), &config).unwrap();
        let mut agent = Ppo::new(config.controller.ppo.clone(), envs)
            .unwrap()
            .into_agent();
        for seed in 0..3 {
            let bases: [&mut dyn FleetMoves; 3] = [&mut greedy, &mut hover, &mut agent];
            for base in bases {
                let alone = base_return(base, &mut env, seed);
                for config in [&to_the_end, &twice] {
                    let improved = lookahead_return(base, &mut env, seed, config);
                    assert!(
                        improved >= alone - 1e-9,
                        "{objective:?}, seed {seed}: {improved} against the base's {alone}"
                    );
                    gained += improved - alone;
                }
            }
        }
    }
    assert!(gained > 0.0, "the lookahead never improved on a base");
}

/// The network's base alone is the controller as `fly_fleet` flies it.
#[test]
fn the_network_base_is_the_greedy_controller() {
    let config = FleetControllerConfig::ours();
    let envs = fleet_envs(&world(), EnvConfig::default(), &config).unwrap();
    let mut agent = Ppo::new(config.controller.ppo.clone(), envs)
        .unwrap()
        .into_agent();
    let mut env = fleet(ObjectiveKind::Served);
    for seed in 0..2 {
        let alone = base_return(&mut agent, &mut env, seed);
        let flown = fly_fleet(&agent, &mut env, seed).unwrap();
        assert_eq!(alone, f64::from(flown.served));
    }
}

#[test]
fn a_horizon_or_pass_count_of_zero_is_refused() {
    let mut env = fleet(ObjectiveKind::Served);
    let mut greedy = PolicyMoves::new(GreedyDeadline::new());
    for (config, name) in [
        (
            LookaheadConfig {
                horizon_slots: 0,
                sweeps: 1,
            },
            "horizon_slots",
        ),
        (
            LookaheadConfig {
                horizon_slots: 5,
                sweeps: 0,
            },
            "sweeps",
        ),
    ] {
        assert!(matches!(
            fly_fleet_lookahead(&mut greedy, &mut env, 0, &config),
            Err(PpoError::InvalidCount { field, value: 0, .. }) if field == name
        ));
    }
}

/// A base of the user's own that moves one UAV of a fleet of two.
struct OneMove;

impl FleetMoves for OneMove {
    fn fleet_moves(
        &mut self,
        worlds: &[FleetEnv],
        _rows: &[f32],
        _masks: &[bool],
        moves: &mut Vec<usize>,
    ) -> Result<(), PpoError> {
        moves.clear();
        moves.extend(worlds.iter().map(|_| 0));
        Ok(())
    }
}

#[test]
fn a_base_that_moves_too_few_uavs_is_refused() {
    let mut env = fleet(ObjectiveKind::Served);
    let result = fly_fleet_lookahead(&mut OneMove, &mut env, 0, &LookaheadConfig::default());
    assert!(matches!(
        result,
        Err(PpoError::LengthMismatch {
            got: 1,
            expected: 2,
            ..
        })
    ));
}

fn aoi() -> EnvConfig {
    EnvConfig {
        objective: ObjectiveKind::Aoi,
        ..EnvConfig::default()
    }
}

/// A short lookahead over few scenarios, the expert flying.
fn expert(threads: usize) -> (FleetControllerConfig, ExpertIterationConfig) {
    let mut config = FleetControllerConfig::ours();
    config.controller.teacher_threads = threads;
    config.controller.imitation_minibatch = 60;
    let expert = ExpertIterationConfig {
        episodes: 3,
        lookahead: LookaheadConfig {
            horizon_slots: 4,
            sweeps: 1,
        },
        min_gain: 0.0,
        teacher_share: 1.0,
        epochs: 40,
        learning_rate: 1e-3,
    };
    (config, expert)
}

/// Stepping the world with `Lookahead::moves` (which writes the rows from a
/// copy of the world) gives the episode `fly_fleet_lookahead` flies (which
/// reads the rows each step wrote).
#[test]
fn the_lookahead_state_by_state_flies_the_lookaheads_episode() {
    let config = LookaheadConfig {
        horizon_slots: 6,
        sweeps: 1,
    };
    let fleet = FleetControllerConfig::ours();
    let mut env = FleetEnv::new(RisUavEnv::new(world(), aoi()).unwrap(), fleet.view()).unwrap();
    let mut greedy = PolicyMoves::new(GreedyDeadline::new());
    // The network reads the rows, the rule does not.
    let envs = fleet_envs(&world(), aoi(), &fleet).unwrap();
    let mut agent = Ppo::new(fleet.controller.ppo.clone(), envs)
        .unwrap()
        .into_agent();
    for seed in 0..2 {
        let bases: [&mut dyn FleetMoves; 2] = [&mut greedy, &mut agent];
        for base in bases {
            let flown = fly_fleet_lookahead(base, &mut env, seed, &config).unwrap();
            let mut lookahead = Lookahead::new(config).unwrap();
            let (u, len) = (env.agent_rows(), env.observation_len());
            let (mut rows, mut moves) = (vec![0.0; u * len], Vec::new());
            base.reset(seed);
            env.reset(seed, &mut rows).unwrap();
            while env.inner().is_running() {
                lookahead.moves(base, &env, &mut moves).unwrap();
                env.step_joint(&moves, &mut rows).unwrap();
            }
            assert_eq!(env.inner().metrics(), flown, "seed {seed}");
        }
    }
}

/// One demonstration per UAV and slot, the same on one thread and on two;
/// with no margin the lookahead changes some of the untrained network's
/// moves, with a margin beyond any slot's reward none; and the fit lowers
/// the loss on the labels.
#[test]
fn the_experts_labels_are_learned_and_do_not_depend_on_the_threads() {
    let (one, expert_config) = expert(1);
    let (two, _) = expert(2);
    let envs = || fleet_envs(&world(), aoi(), &one).unwrap();
    let mut ppo = Ppo::new(one.controller.ppo.clone(), envs()).unwrap();
    let demos =
        fleet_lookahead_demonstrations(&world(), aoi(), &one, ppo.agent(), &expert_config, 0)
            .unwrap();
    let again =
        fleet_lookahead_demonstrations(&world(), aoi(), &two, ppo.agent(), &expert_config, 0)
            .unwrap();
    assert_eq!(demos.len(), 3 * 30 * 2);
    assert_eq!(demos.choices(), again.choices());
    assert_eq!(demos.returns(), again.returns());
    assert!(ppo.agent().agreement(&demos).unwrap() < 1.0);
    // The AoI reward of a slot is at most 1 + the largest miss penalty over
    // the devices (every device waiting, every one missing): 100 is beyond
    // what any horizon of 4 slots can gain.
    let unchanged = ExpertIterationConfig {
        min_gain: 100.0,
        ..expert_config
    };
    let own =
        fleet_lookahead_demonstrations(&world(), aoi(), &one, ppo.agent(), &unchanged, 0).unwrap();
    assert_eq!(ppo.agent().agreement(&own).unwrap(), 1.0);

    let short = ExpertIterationConfig {
        epochs: 1,
        ..expert_config
    };
    let first = fit_to_expert(&mut ppo, &demos, &one, &short).unwrap();
    let mut longer = Ppo::new(one.controller.ppo.clone(), envs()).unwrap();
    let fitted = improve_by_lookahead(&mut longer, &world(), aoi(), &one, &expert_config).unwrap();
    assert!(
        fitted.imitation_loss < first.imitation_loss,
        "loss {} after {} epochs, {} after 1",
        fitted.imitation_loss,
        expert_config.epochs,
        first.imitation_loss
    );
}

#[test]
fn bad_settings_are_refused_by_name() {
    let good = ExpertIterationConfig::default();
    assert!(good.validate().is_ok());
    let cases = [
        (
            ExpertIterationConfig {
                episodes: 0,
                ..good
            },
            "expert_iteration.episodes",
        ),
        (
            ExpertIterationConfig { epochs: 0, ..good },
            "expert_iteration.epochs",
        ),
        (
            ExpertIterationConfig {
                min_gain: -0.1,
                ..good
            },
            "expert_iteration.min_gain",
        ),
        (
            ExpertIterationConfig {
                teacher_share: 1.5,
                ..good
            },
            "expert_iteration.teacher_share",
        ),
        (
            ExpertIterationConfig {
                learning_rate: f64::NAN,
                ..good
            },
            "expert_iteration.learning_rate",
        ),
        (
            ExpertIterationConfig {
                lookahead: LookaheadConfig {
                    horizon_slots: 0,
                    sweeps: 1,
                },
                ..good
            },
            "horizon_slots",
        ),
    ];
    let lookahead = Lookahead::new(LookaheadConfig::default()).unwrap();
    assert!(matches!(
        lookahead.with_min_gain(f64::NAN),
        Err(PpoError::OutOfRange {
            field: "min_gain",
            ..
        })
    ));
    for (config, name) in cases {
        let field = match config.validate() {
            Err(PpoError::InvalidCount { field, .. } | PpoError::OutOfRange { field, .. }) => field,
            other => panic!("{name}: {other:?}"),
        };
        assert_eq!(field, name);
    }
}
