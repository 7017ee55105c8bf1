//! Trains PPO on the paper preset of `RisUavEnv` (a new scenario every episode)
//! and compares its greedy policy with the baselines on 100 held-out scenarios.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example train_ris [-- --steps N] [--arch mlp|item_scorer] [--gradients analytic|autograd] [--shaping W] [--seed S] [--csv path] ...
//! ```

use std::path::Path;

use ris_uav_agents::AgentPolicy;
use ris_uav_env::{EnvConfig, Policy, RisUavEnv, Shaping, run_episode};
use ris_uav_plan::{GreedyDeadline, RandomWalk, Stationary};
use ris_uav_ppo::{Ppo, PpoConfig, TrainLog};
use ris_uav_scenario::ScenarioConfig;

/// Held-out scenario seeds: never drawn by the training `VecEnv` streams in practice
/// (those are SplitMix64 outputs of the run seed), and the same for every method.
const TEST_SEEDS: std::ops::Range<u64> = 1_000_000..1_000_100;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // glibc reads the malloc tuning only at start-up: start over with it.
    ris_uav_ppo::reexec_with_malloc_tuning();
    // The setup that beats the paper's baselines (docs/ppo.md).
    let mut config = PpoConfig::ris_uav();
    let mut shaping = 0.5;
    let mut csv = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().ok_or(format!("{arg} needs a value"))?;
        match arg.as_str() {
            "--steps" => config.total_timesteps = value.parse()?,
            "--shaping" => shaping = value.parse()?,
            "--seed" => config.seed = value.parse()?,
            "--arch" => {
                config.policy_arch = serde_json::from_value(serde_json::Value::String(value))?
            }
            "--gamma" => config.gamma = value.parse()?,
            "--lambda" => config.gae_lambda = value.parse()?,
            "--ent" => config.ent_coef = value.parse()?,
            "--lr" => config.learning_rate = value.parse()?,
            "--epochs" => config.update_epochs = value.parse()?,
            "--minibatch" => config.minibatch_size = value.parse()?,
            "--n-steps" => config.n_steps = value.parse()?,
            "--envs" => config.num_envs = value.parse()?,
            "--gradients" => {
                config.gradients = serde_json::from_value(serde_json::Value::String(value))?
            }
            "--torch-threads" => config.torch_threads = value.parse()?,
            "--env-threads" => config.env_threads = value.parse()?,
            "--item-hidden" => config.item_hidden = value.parse()?,
            "--max-grad-norm" => config.max_grad_norm = Some(value.parse()?),
            "--csv" => csv = Some(value),
            other => return Err(format!("unknown argument `{other}`").into()),
        }
    }
    let scenario = ScenarioConfig::preset("paper")?;
    let train_env = EnvConfig {
        shaping: Shaping {
            progress_weight: shaping,
        },
        ..Default::default()
    };
    let envs = (0..config.num_envs)
        .map(|_| RisUavEnv::new(scenario.clone(), train_env))
        .collect::<Result<Vec<_>, _>>()?;
    let mut ppo = Ppo::new(config.clone(), envs)?;
    let mut log = TrainLog::new(csv.as_deref().map(Path::new), false, config.total_timesteps)?;
    while !ppo.is_done() {
        let stats = ppo.train_iteration()?;
        log.record(&stats)?;
    }
    log.finish();
    println!(
        "trained {} env steps in {:.1} s = {:.0} env steps/s (rollout + update), shaping {shaping}, {:?}",
        ppo.env_steps(),
        ppo.wall_seconds(),
        ppo.env_steps() as f64 / ppo.wall_seconds(),
        config.policy_arch
    );

    // Evaluation without shaping: the paper's reward, served devices.
    let mut env = RisUavEnv::new(scenario, EnvConfig::default())?;
    let (rollout_s, update_s) = ppo.phase_seconds();
    println!("time in rollouts {rollout_s:.1} s, in updates {update_s:.1} s");
    let agent = ppo.into_agent();
    let sampled = AgentPolicy::new(agent.try_clone()?, false);
    let mut policies: Vec<Box<dyn Policy>> = vec![
        Box::new(AgentPolicy::new(agent, true)),
        Box::new(sampled),
        Box::new(RandomWalk::new()),
        Box::new(Stationary::new()),
        Box::new(GreedyDeadline::new()),
    ];
    println!(
        "mean served devices (of 50) on {} held-out scenarios:",
        TEST_SEEDS.end - TEST_SEEDS.start
    );
    for policy in &mut policies {
        let served: Vec<f64> = TEST_SEEDS
            .map(|s| run_episode(&mut env, policy.as_mut(), s).map(|m| f64::from(m.served)))
            .collect::<Result<_, _>>()?;
        let mean = served.iter().sum::<f64>() / served.len() as f64;
        let sd = (served.iter().map(|x| (x - mean).powi(2)).sum::<f64>()
            / (served.len() - 1) as f64)
            .sqrt();
        println!("  {:<16} {mean:6.2}  (sd {sd:.2})", policy.name());
    }
    Ok(())
}
