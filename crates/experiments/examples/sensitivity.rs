//! How Fig. 5's trend moves with the open channel parameters `beta_1` (direct
//! path-loss exponent) and `rho` (reference gain of the RIS links):
//! GreedyDeadline + BCD and the stationary UAV + BCD at M = 0, 50, 100
//! (M = 0 is the no-RIS world), mean served devices of 50 over 20 test scenarios.
//!
//! ```text
//! cargo run -p ris-uav-experiments --example sensitivity
//! ```

use ris_uav_env::{EnvConfig, Policy, RisUavEnv, run_episode};
use ris_uav_experiments::TEST_SEED_BASE;
use ris_uav_plan::{GreedyDeadline, Stationary};
use ris_uav_scenario::ScenarioConfig;
use ris_uav_stats::Interval;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("| beta_1 | rho (dB) | policy | M = 0 | M = 50 | M = 100 |");
    println!("|---|---|---|---|---|---|");
    for beta_1 in [2.5, 3.0, 3.5] {
        for rho_db in [-20.0, -10.0, 0.0] {
            for name in ["greedy-deadline", "stationary"] {
                let mut row = format!("| {beta_1} | {rho_db} | {name} |");
                for m in [0, 50, 100] {
                    let mut config = ScenarioConfig::preset("paper")?;
                    config.channel.beta_1 = beta_1;
                    config.channel.rho_db = rho_db;
                    config.ris.elements = m;
                    let mut env = RisUavEnv::new(config, EnvConfig::default())?;
                    let mut policy: Box<dyn Policy> = match name {
                        "greedy-deadline" => Box::new(GreedyDeadline::new()),
                        _ => Box::new(Stationary::new()),
                    };
                    let served: Vec<f64> = (TEST_SEED_BASE..TEST_SEED_BASE + 20)
                        .map(|s| {
                            run_episode(&mut env, policy.as_mut(), s).map(|r| f64::from(r.served))
                        })
                        .collect::<Result<_, _>>()?;
                    row.push_str(&format!(
                        " {:.2} |",
                        Interval::of(&served).map_or(f64::NAN, |i| i.mean)
                    ));
                }
                println!("{row}");
            }
        }
    }
    Ok(())
}
