//! Study behind docs/marl.md's "A lookahead at execution": how much the
//! rollout algorithm ([`fly_fleet_lookahead`], one UAV at a time, on copies
//! of the world) adds to a trained multi-UAV controller and to
//! GreedyDeadline, on the same held-out scenarios.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example study_fleet_lookahead -- \
//!     RUN_DIR UAVS EVALS HORIZON OBJECTIVE BASE SWEEPS
//! ```
//!
//! `RUN_DIR` (a `ris-uav train --preset multi-uav` directory) is required;
//! the rest are optional: the fleet size flown (3), held-out scenarios from
//! seed 1 000 000 (20), the lookahead's horizon in slots (50), the reward
//! the lookahead adds up (`served` or `aoi`; the run's objective by
//! default; the metrics, the mean AoI included, do not depend on it), and
//! the base (`controller`, the default, `greedy` or `both`) and the passes
//! over the UAVs each slot (1).
use std::path::Path;
use std::time::Instant;

mod common;

use ris_uav_agents::{LookaheadConfig, PolicyMoves, fly_fleet, fly_fleet_lookahead};
use ris_uav_env::{EpisodeMetrics, FleetEnv, RisUavEnv, run_episode};
use ris_uav_plan::GreedyDeadline;
use ris_uav_ppo::Agent;
use ris_uav_rl::{ActionSpace, Environment};
use ris_uav_scenario::ScenarioConfig;

/// First held-out scenario seed (docs/marl.md's).
const FIRST_TEST_SEED: u64 = 1_000_000;

/// Means over a method's episodes and its seconds per episode.
#[derive(Default)]
struct Mean {
    episodes: u32,
    served: f64,
    mean_aoi: f64,
    seconds: f64,
}

impl Mean {
    fn add(&mut self, m: &EpisodeMetrics, started: Instant) {
        self.episodes += 1;
        self.served += f64::from(m.served);
        self.mean_aoi += m.mean_aoi_slots;
        self.seconds += started.elapsed().as_secs_f64();
    }

    fn print(&self, name: &str) {
        let n = f64::from(self.episodes.max(1));
        println!(
            "{name:<28} {:>7.2} {:>9.2} {:>10.3}",
            self.served / n,
            self.mean_aoi / n,
            self.seconds / n
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let Some(run_dir) = args.get(1) else {
        return Err(
            "usage: study_fleet_lookahead RUN_DIR [UAVS] [EVALS] [HORIZON] \
                    [served|aoi] [controller|greedy|both] [SWEEPS]"
                .into(),
        );
    };
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or(d.to_string());
    let uavs: u32 = arg(2, "3").parse()?;
    let evals: u64 = arg(3, "20").parse()?;
    let lookahead = LookaheadConfig {
        horizon_slots: arg(4, "50").parse()?,
        sweeps: arg(7, "1").parse()?,
    };
    lookahead.validate()?;
    let base = arg(6, "controller");
    if !["controller", "greedy", "both"].contains(&base.as_str()) {
        return Err(format!("BASE `{base}`: controller, greedy or both").into());
    }
    tch::set_num_threads(1);

    // The run's own settings give the view and the objective it was trained on.
    let (fleet, mut env_config) = common::fleet_run(run_dir)?;
    if let Some(objective) = args.get(5) {
        env_config.objective = serde_json::from_value(objective.as_str().into())?;
    }
    let mut world = ScenarioConfig::preset("multi-uav")?;
    world.fleet.uavs = uavs;
    world.fleet.starts.clear();
    let mut env = FleetEnv::new(RisUavEnv::new(world.clone(), env_config)?, fleet.view())?;
    let mut agent = Agent::load(
        Path::new(run_dir),
        env.observation_len(),
        ActionSpace::Discrete { n: 5 },
    )?;
    let mut plain = RisUavEnv::new(world, env_config)?;
    let mut greedy = PolicyMoves::new(GreedyDeadline::new());

    let [mut alone, mut improved, mut rule, mut rule_improved] =
        std::array::from_fn(|_| Mean::default());
    for seed in FIRST_TEST_SEED..FIRST_TEST_SEED + evals {
        if base != "greedy" {
            let t = Instant::now();
            alone.add(&fly_fleet(&agent, &mut env, seed)?, t);
            let t = Instant::now();
            let m = fly_fleet_lookahead(&mut agent, &mut env, seed, &lookahead)?;
            improved.add(&m, t);
        }
        if base != "controller" {
            let t = Instant::now();
            rule.add(
                &run_episode(&mut plain, &mut GreedyDeadline::new(), seed)?,
                t,
            );
            let t = Instant::now();
            let m = fly_fleet_lookahead(&mut greedy, &mut env, seed, &lookahead)?;
            rule_improved.add(&m, t);
        }
    }
    println!(
        "{uavs} UAVs, {evals} held-out scenarios, a lookahead of {} slots of the {:?} reward, {} pass(es)",
        lookahead.horizon_slots, env_config.objective, lookahead.sweeps
    );
    println!(
        "{:<28} {:>7} {:>9} {:>10}",
        "method", "served", "mean AoI", "s/episode"
    );
    if base != "greedy" {
        alone.print("controller");
        improved.print("controller + lookahead");
    }
    if base != "controller" {
        rule.print("GreedyDeadline");
        rule_improved.print("GreedyDeadline + lookahead");
    }
    Ok(())
}
