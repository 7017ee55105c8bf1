//! Study behind docs/ppo.md's "measured along the way": the learned
//! controller's imitation of the planner, then PPO, with one setting changed at
//! a time; prints the held-out served devices after imitation and every 200 k
//! PPO steps, and GreedyDeadline's on the same 100 scenarios.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example study_imitation -- \
//!     PRESET EPISODES EPOCHS HIDDEN PPO_STEPS PPO_LR BUDGET SEED ENT
//! ```
//!
//! Positional, all optional: preset (`paper`), teacher episodes (600),
//! imitation epochs (60), hidden units (128), PPO steps after imitation (0),
//! PPO learning rate (3e-4), teacher budget (`fast` or `strong`), seed (1),
//! entropy coefficient (0).
use ris_uav_agents::{ControllerConfig, ControllerPolicy, controller_envs, imitate_planner};
use ris_uav_env::{EnvConfig, RisUavEnv, TrajectoryView, run_episode};
use ris_uav_plan::{GreedyDeadline, PlannerConfig};
use ris_uav_ppo::{Agent, Ppo};
use ris_uav_scenario::ScenarioConfig;
use std::time::Instant;

fn eval(
    agent: &Agent<usize>,
    scenario: &ScenarioConfig,
    n: u64,
    config: &ControllerConfig,
) -> Result<f64, Box<dyn std::error::Error>> {
    let mut env = RisUavEnv::new(scenario.clone(), EnvConfig::default())?;
    let copy = agent.try_clone()?;
    let view = TrajectoryView::new(config.trajectory)?;
    let mut p = ControllerPolicy::new(copy, view, true)?;
    let mut a = 0.0;
    for seed in 1_000_000..1_000_000 + n {
        a += f64::from(run_episode(&mut env, &mut p, seed)?.served);
    }
    Ok(a / n as f64)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // glibc reads the malloc tuning only at start-up: start over with it.
    ris_uav_ppo::reexec_with_malloc_tuning();
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or(d.to_string());
    let preset = arg(1, "paper");
    let scenario = ScenarioConfig::preset(&preset)?;
    let mut config = ControllerConfig::ours();
    config.teacher_episodes = arg(2, "600").parse()?;
    config.imitation_epochs = arg(3, "60").parse()?;
    config.ppo.hidden = arg(4, "128").parse()?;
    let ppo_steps: u64 = arg(5, "0").parse()?;
    let ppo_lr: f64 = arg(6, "3e-4").parse()?;
    config.teacher = PlannerConfig::preset(&arg(7, "fast"))?;
    config.ppo.seed = arg(8, "1").parse()?;
    config.ppo.ent_coef = arg(9, "0.0").parse()?;
    config.ppo.total_timesteps = ppo_steps.max(800);
    config.ppo.learning_rate = ppo_lr;
    let t = Instant::now();
    let mut ppo = Ppo::new(
        config.ppo.clone(),
        controller_envs(&scenario, EnvConfig::default(), &config)?,
    )?;
    let s = imitate_planner(&mut ppo, &scenario, EnvConfig::default(), &config)?;
    let evals = 100;
    println!(
        "bc: loss {:.3} agree {:.3} t {:.1} served {:.2}",
        s.imitation_loss,
        s.agreement,
        t.elapsed().as_secs_f64(),
        eval(ppo.agent(), &scenario, evals, &config)?
    );
    if ppo_steps > 0 {
        let mut next = 200_000;
        while !ppo.is_done() {
            let st = ppo.train_iteration()?;
            if st.env_steps >= next {
                next += 200_000;
                println!(
                    "ppo {} steps: ret {:?} kl {:.1e} clip {:.3} ev {:.2} ent {:.2} t {:.1} served {:.2}",
                    st.env_steps,
                    st.rolling_return,
                    st.approx_kl,
                    st.clip_fraction,
                    st.explained_variance,
                    st.entropy,
                    t.elapsed().as_secs_f64(),
                    eval(ppo.agent(), &scenario, evals, &config)?
                );
            }
        }
    }
    let mut base = RisUavEnv::new(scenario.clone(), EnvConfig::default())?;
    let mut g = 0.0;
    let mut greedy = GreedyDeadline::new();
    for seed in 1_000_000..1_000_000 + evals {
        g += f64::from(run_episode(&mut base, &mut greedy, seed)?.served);
    }
    println!("greedy {:.2}", g / evals as f64);
    Ok(())
}
