//! Study behind docs/marl.md's "Expert iteration": how much of the
//! lookahead at execution ([`ris_uav_agents::Lookahead`]) a trained multi-UAV
//! controller keeps once fitted to the lookahead's moves
//! ([`fleet_lookahead_demonstrations`], [`fit_to_expert`]), flown alone on
//! each UAV's observation, on held-out scenarios with 3, 2 and 4 UAVs.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example study_fleet_expert -- \
//!     RUN_DIR EPISODES HORIZON SHARE FITS OBJECTIVE EVALS MIN_GAIN
//! ```
//!
//! `RUN_DIR` (a `ris-uav train --preset multi-uav` directory) is required;
//! the rest are optional: labelled training scenarios (160), the
//! lookahead's horizon (20), the share of the expert's moves flown (0), the
//! fits to compare on the same labels (`EPOCHS:LR,...`, each from the
//! trained run; `10:1e-4`), the lookahead's reward (`served` or `aoi`; the
//! run's objective by default), held-out scenarios from seed 1 000 000
//! (20) and the margin a label needs to change (0.05).
use std::path::Path;
use std::time::Instant;

mod common;

use ris_uav_agents::{
    ExpertIterationConfig, FleetControllerConfig, LookaheadConfig, fit_to_expert,
    fleet_lookahead_demonstrations, fly_fleet,
};
use ris_uav_env::{EnvConfig, EpisodeMetrics, FleetEnv, RisUavEnv};
use ris_uav_ppo::{Agent, Ppo};
use ris_uav_scenario::ScenarioConfig;

/// First held-out scenario seed (docs/marl.md's).
const FIRST_TEST_SEED: u64 = 1_000_000;

/// Mean served and mean AoI of `agent` over `evals` held-out scenarios with
/// `uavs` UAVs.
fn evaluate(
    agent: &Agent<usize>,
    fleet: &FleetControllerConfig,
    env_config: EnvConfig,
    uavs: u32,
    evals: u64,
) -> Result<(f64, f64), Box<dyn std::error::Error>> {
    let mut world = ScenarioConfig::preset("multi-uav")?;
    world.fleet.uavs = uavs;
    world.fleet.starts.clear();
    let mut env = FleetEnv::new(RisUavEnv::new(world, env_config)?, fleet.view())?;
    let (mut served, mut aoi) = (0.0, 0.0);
    for seed in FIRST_TEST_SEED..FIRST_TEST_SEED + evals {
        let m: EpisodeMetrics = fly_fleet(agent, &mut env, seed)?;
        served += f64::from(m.served);
        aoi += m.mean_aoi_slots;
    }
    Ok((served / evals as f64, aoi / evals as f64))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let Some(run_dir) = args.get(1) else {
        return Err(
            "usage: study_fleet_expert RUN_DIR [EPISODES] [HORIZON] [SHARE] \
                    [EPOCHS:LR,...] [served|aoi] [EVALS] [MIN_GAIN]"
                .into(),
        );
    };
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or(d.to_string());
    let expert = ExpertIterationConfig {
        episodes: arg(2, "160").parse()?,
        lookahead: LookaheadConfig {
            horizon_slots: arg(3, "20").parse()?,
            sweeps: 1,
        },
        teacher_share: arg(4, "0").parse()?,
        min_gain: arg(8, "0.05").parse()?,
        ..ExpertIterationConfig::default()
    };
    expert.validate()?;
    let fits = arg(5, "10:1e-4");
    let evals: u64 = arg(7, "20").parse()?;

    let (fleet, mut env_config) = common::fleet_run(run_dir)?;
    if let Some(objective) = args.get(6) {
        env_config.objective = serde_json::from_value(objective.as_str().into())?;
    }
    let world = ScenarioConfig::preset("multi-uav")?;
    let envs = ris_uav_agents::fleet_envs(&world, env_config, &fleet)?;
    let ppo = Ppo::resume(Path::new(run_dir), envs)?;
    println!(
        "{:<10} {:>7} {:>9} {:>7} {:>7} {:>10} {:>8}",
        "fit", "served", "mean AoI", "2 UAVs", "4 UAVs", "agreement", "wall s"
    );
    let report = |name: &str, agent: &Agent<usize>, agreement: f64, wall: f64| {
        let (s3, a3) = evaluate(agent, &fleet, env_config, 3, evals)?;
        let (s2, _) = evaluate(agent, &fleet, env_config, 2, evals)?;
        let (s4, _) = evaluate(agent, &fleet, env_config, 4, evals)?;
        println!(
            "{name:<10} {s3:>7.2} {a3:>9.3} {s2:>7.2} {s4:>7.2} {agreement:>10.3} {wall:>8.1}"
        );
        Ok::<(), Box<dyn std::error::Error>>(())
    };
    report("trained", ppo.agent(), f64::NAN, 0.0)?;
    let t = Instant::now();
    let demos =
        fleet_lookahead_demonstrations(&world, env_config, &fleet, ppo.agent(), &expert, 0)?;
    eprintln!(
        "{} states labelled in {:.1} s; agreement before the fit {:.3}",
        demos.len(),
        t.elapsed().as_secs_f64(),
        ppo.agent().agreement(&demos)?
    );
    for fit in fits.split(',') {
        let (epochs, lr) = fit.split_once(':').ok_or("FITS: EPOCHS:LR,...")?;
        let expert = ExpertIterationConfig {
            epochs: epochs.parse()?,
            learning_rate: lr.parse()?,
            ..expert
        };
        let envs = ris_uav_agents::fleet_envs(&world, env_config, &fleet)?;
        let mut ppo = Ppo::resume(Path::new(run_dir), envs)?;
        let t = Instant::now();
        let stats = fit_to_expert(&mut ppo, &demos, &fleet, &expert)?;
        report(fit, ppo.agent(), stats.agreement, t.elapsed().as_secs_f64())?;
    }
    Ok(())
}
