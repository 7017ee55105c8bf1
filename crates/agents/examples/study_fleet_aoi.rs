//! Study behind docs/marl.md's "What sets the mean AoI": where the age of a
//! fleet's episode comes from. Flies a trained multi-UAV controller (a
//! `ris-uav train --preset multi-uav` directory), GreedyDeadline and,
//! optionally, the fleet planner on the same held-out scenarios, and splits
//! each one's mean AoI into the devices served, the age of a served device
//! (slots from its window's opening to its upload's completion), the part of
//! that age before its first bit arrived and the slots its upload took, and
//! the devices that received bits but missed their deadline.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example study_fleet_aoi -- \
//!     RUN_DIR UAVS EVALS PLANNER
//! ```
//!
//! `RUN_DIR` is required; the rest are optional: the fleet size flown (3),
//! held-out scenarios from seed 1 000 000 (20), and the planner's budget
//! (`none`, the default, `fast` or `strong`; `strong` takes about 9 s per
//! episode of 3 UAVs).
use std::path::Path;

mod common;

use ris_uav_agents::fly_fleet;
use ris_uav_env::{EnvConfig, FleetEnv, RisUavEnv, run_episode};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig};
use ris_uav_ppo::Agent;
use ris_uav_rl::{ActionSpace, Environment};
use ris_uav_scenario::ScenarioConfig;

/// First held-out scenario seed (docs/marl.md's).
const FIRST_TEST_SEED: u64 = 1_000_000;

/// Sums over a method's episodes.
#[derive(Default)]
struct Ages {
    episodes: u32,
    served: u32,
    mean_aoi: f64,
    age: u64,
    before_first_bit: u64,
    upload: u64,
    started_and_missed: u32,
}

impl Ages {
    /// Adds the episode that `env` has just finished (its trace recorded):
    /// the slot of each device's first bit is the first slot it sent any.
    fn add(&mut self, env: &RisUavEnv) {
        let devices = &env.scenario().devices;
        let mut first_bit = vec![None; devices.len()];
        for record in env.trace() {
            for sent in record.sent.iter().filter(|s| s.bits > 0.0) {
                first_bit[sent.device].get_or_insert(record.slot);
            }
        }
        for ((device, completed), first) in devices.iter().zip(env.completed_at()).zip(first_bit) {
            match (completed, first) {
                (Some(c), Some(f)) => {
                    self.served += 1;
                    self.age += u64::from(c - device.window_start);
                    self.before_first_bit += u64::from(f - device.window_start);
                    self.upload += u64::from(c - f + 1);
                }
                (None, Some(_)) => self.started_and_missed += 1,
                // A completed device has had a first bit; one never reached
                // counts only in the mean AoI.
                _ => {}
            }
        }
        self.episodes += 1;
        self.mean_aoi += env.metrics().mean_aoi_slots;
    }

    fn print(&self, name: &str) {
        let per_episode = |x: f64| x / f64::from(self.episodes);
        let per_served = |x: u64| x as f64 / f64::from(self.served.max(1));
        println!(
            "{name:<16} {:>7.2} {:>9.2} {:>9.2} {:>12.2} {:>7.2} {:>14.2}",
            per_episode(f64::from(self.served)),
            per_episode(self.mean_aoi),
            per_served(self.age),
            per_served(self.before_first_bit),
            per_served(self.upload),
            per_episode(f64::from(self.started_and_missed)),
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let Some(run_dir) = args.get(1) else {
        return Err("usage: study_fleet_aoi RUN_DIR [UAVS] [EVALS] [none|fast|strong]".into());
    };
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or(d.to_string());
    let uavs: u32 = arg(2, "3").parse()?;
    let evals: u64 = arg(3, "20").parse()?;
    let planner = match arg(4, "none").as_str() {
        "none" => None,
        budget => Some(PlannerConfig::preset(budget)?),
    };

    // The run's own controller settings give the view it was trained on.
    let (fleet, _) = common::fleet_run(run_dir)?;
    let mut world = ScenarioConfig::preset("multi-uav")?;
    world.fleet.uavs = uavs;
    world.fleet.starts.clear();
    let env_config = EnvConfig {
        record_trace: true,
        ..EnvConfig::default()
    };
    let mut env = FleetEnv::new(RisUavEnv::new(world.clone(), env_config)?, fleet.view())?;
    let agent = Agent::load(
        Path::new(run_dir),
        env.observation_len(),
        ActionSpace::Discrete { n: 5 },
    )?;
    let mut plain = RisUavEnv::new(world, env_config)?;

    let (mut learned, mut greedy, mut planned) =
        (Ages::default(), Ages::default(), Ages::default());
    for seed in FIRST_TEST_SEED..FIRST_TEST_SEED + evals {
        fly_fleet(&agent, &mut env, seed)?;
        learned.add(env.inner());
        run_episode(&mut plain, &mut GreedyDeadline::new(), seed)?;
        greedy.add(&plain);
        if let Some(budget) = planner {
            run_episode(&mut plain, &mut Planner::new(budget)?, seed)?;
            planned.add(&plain);
        }
    }
    println!("{uavs} UAVs, {evals} held-out scenarios; ages in slots, per served device");
    println!(
        "{:<16} {:>7} {:>9} {:>9} {:>12} {:>7} {:>14}",
        "method", "served", "mean AoI", "age", "before a bit", "upload", "bits, missed"
    );
    learned.print("learned");
    greedy.print("GreedyDeadline");
    if planner.is_some() {
        planned.print("planner");
    }
    Ok(())
}
