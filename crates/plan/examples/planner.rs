//! Plays GreedyDeadline, a one-step lookahead and the planner on held-out
//! scenarios, and the upper bound, with the time each takes per episode.
//!
//! `cargo run --release -p ris-uav-plan --example planner -- [--preset P] [--seeds N]
//! [--first S] [--budget fast|strong|all] [--no-lookahead]`
//!
//! Defaults: the paper preset, 100 scenarios from seed 1 000 000 (the held-out
//! test seeds), both planner budgets. The one-step lookahead tries the 5 moves
//! and rolls GreedyDeadline out for 40 slots on a copy of the environment; the
//! planner must clearly beat it.

use std::time::Instant;

use ris_uav_env::{EnvConfig, EnvError, Move, Policy, RisUavEnv, UavAction, run_episode};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use ris_uav_rl::Environment;
use ris_uav_scenario::ScenarioConfig;

/// Tries every move, follows it with GreedyDeadline for `horizon` slots on a
/// copy of the environment, and plays the move with the most devices served
/// (ties: the earlier move in `Move::ALL`); the schedule is GreedyDeadline's.
struct Lookahead {
    greedy: GreedyDeadline,
    horizon: u32,
}

impl Policy for Lookahead {
    fn name(&self) -> &str {
        "lookahead-1"
    }

    fn reset(&mut self, seed: u64) {
        self.greedy.reset(seed);
    }

    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        let mut obs = vec![0.0; env.observation_len()];
        let mut best = (f64::MIN, Move::Hover);
        self.greedy.act(env)?; // computes the per-episode rates once
        for m in Move::ALL {
            let mut copy = env.clone();
            let mut rollout = self.greedy.clone();
            let at = env.target_of(m).unwrap_or(env.position());
            let action = UavAction::new(m, rollout.schedule_at(env, at)?);
            copy.step(&action, &mut obs)?;
            let end = env.slot() + self.horizon;
            while copy.is_running() && copy.slot() < end {
                let a = rollout.act(&copy)?;
                copy.step(&a, &mut obs)?;
            }
            let served = f64::from(copy.metrics().served);
            if served > best.0 {
                best = (served, m);
            }
        }
        let at = env.target_of(best.1).unwrap_or(env.position());
        Ok(UavAction::new(best.1, self.greedy.schedule_at(env, at)?))
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut preset = "paper".to_string();
    let mut seeds = 100u64;
    let mut first = 1_000_000u64;
    let mut budget = "all".to_string();
    let mut lookahead = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--preset" => preset = args.next().ok_or("--preset needs a value")?,
            "--seeds" => seeds = args.next().ok_or("--seeds needs a value")?.parse()?,
            "--first" => first = args.next().ok_or("--first needs a value")?.parse()?,
            "--budget" => budget = args.next().ok_or("--budget needs a value")?,
            "--no-lookahead" => lookahead = false,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let config = ScenarioConfig::preset(&preset)?;
    let mut env = RisUavEnv::new(config, EnvConfig::default())?;
    let mut policies: Vec<Box<dyn Policy>> = vec![
        Box::new(GreedyDeadline::new()),
        Box::new(RandomWalk::new()),
        Box::new(Stationary::new()),
    ];
    if lookahead {
        policies.push(Box::new(Lookahead {
            greedy: GreedyDeadline::new(),
            horizon: 40,
        }));
    }
    for name in ["fast", "strong"] {
        if budget == name || budget == "all" {
            policies.push(Box::new(Planner::new(PlannerConfig::preset(name)?)?));
        }
    }
    println!("{preset} preset, {seeds} scenarios from seed {first}");
    let mut greedy_mean = 0.0;
    for (p, policy) in policies.iter_mut().enumerate() {
        let t = Instant::now();
        let mut served = Vec::new();
        for seed in first..first + seeds {
            served.push(f64::from(
                run_episode(&mut env, policy.as_mut(), seed)?.served,
            ));
        }
        let secs = t.elapsed().as_secs_f64() / seeds as f64;
        let mean = served.iter().sum::<f64>() / seeds as f64;
        if p == 0 {
            greedy_mean = mean;
        }
        println!(
            "{:<16} served {:>6.2}  x greedy {:>5.2}  {:>7.3} s/episode",
            policy.name(),
            mean,
            mean / greedy_mean,
            secs
        );
    }
    let t = Instant::now();
    let mut bound = 0.0;
    for seed in first..first + seeds {
        let mut obs = vec![0.0; env.observation_len()];
        env.reset(seed, &mut obs)?;
        bound += f64::from(upper_bound(&env)?.served);
    }
    println!(
        "{:<16} served {:>6.2}  x greedy {:>5.2}  {:>7.3} s/episode",
        "upper bound",
        bound / seeds as f64,
        bound / seeds as f64 / greedy_mean,
        t.elapsed().as_secs_f64() / seeds as f64
    );
    Ok(())
}
