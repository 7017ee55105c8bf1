//! The lookahead at execution (the rollout algorithm, one UAV at a time):
//! with a horizon to the episode's end it never returns less than its base,
//! for a rule and for a network, for the served and the AoI objective; a
//! horizon or a pass count of 0, and a base that moves too few UAVs, are
//! refused.

use ris_uav_env::{
    EnvConfig, Environment, FleetEnv, GreedyDeadline, ObjectiveKind, RisUavEnv, Stationary,
};
use ris_uav_ppo::{
    FleetControllerConfig, FleetMoves, LookaheadConfig, PolicyMoves, Ppo, PpoError, fleet_envs,
    fly_fleet, fly_fleet_lookahead,
};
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
