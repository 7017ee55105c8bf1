//! Trains PPO with rl-zoo's CartPole-v1 hyperparameters until the mean return of
//! the last 20 episodes reaches 475, and reports the env steps and wall time it
//! took and the training throughput (rollouts plus updates).
//!
//! ```text
//! cargo run --release -p ris-uav-ppo --example cartpole [-- --seed N] [--csv path]
//! ```

use std::path::Path;
use std::process::ExitCode;

use rand::SeedableRng;
use ris_uav_ppo::{Ppo, PpoConfig, PpoError, ROLLING_EPISODES, TrainLog};
use ris_uav_rl::{CartPole, Environment};

const GOAL: f64 = 475.0;

fn run() -> Result<bool, PpoError> {
    let mut config = PpoConfig::cartpole_zoo();
    let mut csv = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match (arg.as_str(), args.next()) {
            ("--seed", Some(v)) => config.seed = v.parse().unwrap_or(config.seed),
            ("--csv", Some(v)) => csv = Some(v),
            _ => eprintln!("ignoring argument `{arg}`"),
        }
    }
    let envs = (0..config.num_envs).map(|_| CartPole::new()).collect();
    let mut ppo = Ppo::new(config.clone(), envs)?;
    ppo.set_return_goal(GOAL);
    let mut log = TrainLog::new(csv.as_deref().map(Path::new), false, config.total_timesteps)?;
    while !ppo.is_done() && ppo.goal_reached().is_none() {
        let stats = ppo.train_iteration()?;
        log.record(&stats)?;
    }
    log.finish();
    let (steps, wall) = (ppo.env_steps(), ppo.wall_seconds());
    println!(
        "seed {}: {} iterations, {steps} env steps in {wall:.2} s = {:.0} env steps/s (rollout + update)",
        config.seed,
        ppo.iteration(),
        steps as f64 / wall
    );
    let (rollout_s, update_s) = ppo.phase_seconds();
    println!("time in rollouts {rollout_s:.2} s, in updates {update_s:.2} s");
    let reached = ppo.goal_reached();
    match reached {
        Some(g) => println!(
            "reached a rolling mean of {:.1} over {ROLLING_EPISODES} episodes (goal {GOAL}) after {} env steps, {:.2} s",
            g.rolling_return, g.env_steps, g.wall_seconds
        ),
        None => println!("did not reach {GOAL} within {steps} env steps"),
    }
    // Greedy evaluation of the trained policy on 10 fresh episodes.
    let agent = ppo.into_agent();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut total = 0.0;
    for episode in 0..10u64 {
        let mut env = CartPole::new();
        let mut obs = [0.0f32; 4];
        env.reset(10_000 + episode, &mut obs)?;
        loop {
            let action = agent.act(&obs, &[true, true], true, &mut rng)?;
            let t = env.step(&action, &mut obs)?;
            total += t.reward;
            if t.done() {
                break;
            }
        }
    }
    println!(
        "greedy policy: mean return {:.1} over 10 episodes",
        total / 10.0
    );
    Ok(reached.is_some())
}

fn main() -> ExitCode {
    // glibc reads the malloc tuning only at start-up: start over with it.
    ris_uav_ppo::reexec_with_malloc_tuning();
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
