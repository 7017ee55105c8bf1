//! Plays each baseline policy on the paper preset and prints its metrics.
//!
//! `cargo run --release -p ris-uav-plan --example baselines [-- SEEDS]`
//!
//! SEEDS (default 20) scenarios per policy, seeds 0..SEEDS; the means are printed.

use ris_uav_env::{EnvConfig, EpisodeMetrics, PhaseMethod, Policy, RisUavEnv, run_episode};
use ris_uav_plan::{GreedyDeadline, RandomWalk, Stationary};
use ris_uav_scenario::ScenarioConfig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: u64 = std::env::args().nth(1).map_or(Ok(20), |s| s.parse())?;
    let config = ScenarioConfig::preset("paper")?;
    let m = config.ris.elements as usize;
    println!(
        "paper preset: I = {}, M = {m}, C = {}, N = {} slots, {seeds} seeds",
        config.devices.count, config.radio.channels, config.time.horizon_slots
    );
    println!(
        "{:<18} {:<8} {:>8} {:>8} {:>12} {:>12} {:>10}",
        "policy", "phases", "served", "share", "bits recv", "energy kJ", "bits/kJ"
    );
    let policies: Vec<Box<dyn Policy>> = vec![
        Box::new(RandomWalk::new()),
        Box::new(Stationary::new()),
        Box::new(GreedyDeadline::new()),
    ];
    for mut policy in policies {
        for phases in [PhaseMethod::Bcd, PhaseMethod::Random, PhaseMethod::NoRis] {
            let env_config = EnvConfig {
                phases,
                ..Default::default()
            };
            let mut env = RisUavEnv::new(config.clone(), env_config)?;
            let runs: Vec<EpisodeMetrics> = (0..seeds)
                .map(|seed| run_episode(&mut env, policy.as_mut(), seed))
                .collect::<Result<_, _>>()?;
            let mean =
                |f: fn(&EpisodeMetrics) -> f64| runs.iter().map(f).sum::<f64>() / seeds as f64;
            println!(
                "{:<18} {:<8} {:>8.2} {:>8.3} {:>12.1} {:>12.2} {:>10.2}",
                policy.name(),
                format!("{phases:?}"),
                mean(|m| f64::from(m.served)),
                mean(|m| m.served_share),
                mean(|m| m.bits_received),
                mean(|m| m.energy_j / 1000.0),
                mean(|m| m.energy_efficiency_bits_per_kj),
            );
        }
    }
    Ok(())
}
