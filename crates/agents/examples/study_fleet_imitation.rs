//! Study behind docs/marl.md's "What helped": the multi-UAV controller's
//! imitation of the fleet planner with one setting changed at a time. Plays
//! the teacher once, fits a cloned policy for each `EPOCHS:HIDDEN` variant on
//! the same demonstrations, and prints each one's held-out served devices
//! (3 UAVs, no PPO) beside the teacher's own and GreedyDeadline's on the same
//! scenarios.
//!
//! ```text
//! cargo run --release -p ris-uav-agents --example study_fleet_imitation -- \
//!     EPISODES BEAM CRITIC SEED EVALS VARIANTS DUAL ROLL_IN EPOCHS ROUNDS
//! ```
//!
//! Positional, all optional: teacher episodes (240), the teacher's beam width
//! (10, the `fast` budget), critic (`local` or `centralised`), seed (1),
//! held-out scenarios (10), variants (`30:128`, comma-separated
//! `EPOCHS:HIDDEN` for the stacked MLP of that width, `EPOCHS:items:WIDTH` for
//! the item scorer), the teacher's subgradient steps (5, the `fast` budget),
//! roll-in episodes per round (0: none; the teacher taking over from each
//! fitted clone, [`fleet_roll_in_demonstrations`]), the epochs each round
//! fits on all demonstrations so far (10) and the rounds (1).
use std::time::Instant;

use ris_uav_agents::{
    Critic, FleetControllerConfig, fleet_envs, fleet_planner_demonstrations,
    fleet_roll_in_demonstrations, fly_fleet,
};
use ris_uav_env::{EnvConfig, FleetEnv, Policy, RisUavEnv, run_episode};
use ris_uav_plan::{GreedyDeadline, Planner};
use ris_uav_ppo::{PolicyArch, Ppo};
use ris_uav_scenario::ScenarioConfig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // glibc reads the malloc tuning only at start-up: start over with it.
    ris_uav_ppo::reexec_with_malloc_tuning();
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or(d.to_string());
    let world = ScenarioConfig::preset("multi-uav")?;
    let env_config = EnvConfig::default();
    let mut config = FleetControllerConfig::ours();
    config.controller.teacher_episodes = arg(1, "240").parse()?;
    config.controller.teacher.beam_width = arg(2, "10").parse()?;
    config.critic = match arg(3, "local").as_str() {
        "centralised" => Critic::Centralised,
        "local" => Critic::Local,
        other => return Err(format!("critic `{other}`: `local` or `centralised`").into()),
    };
    config.controller.ppo.seed = arg(4, "1").parse()?;
    let evals: u64 = arg(5, "10").parse()?;
    let variants = arg(6, "30:128");
    config.controller.teacher.dual_iterations = arg(7, "5").parse()?;
    let roll_in: u64 = arg(8, "0").parse()?;
    let roll_in_epochs: usize = arg(9, "10").parse()?;
    let rounds: usize = arg(10, "1").parse()?;

    let t = Instant::now();
    let demos = fleet_planner_demonstrations(&world, env_config, &config)?;
    println!(
        "teacher: {} episodes, beam {}, {} states, {:.1} s",
        config.controller.teacher_episodes,
        config.controller.teacher.beam_width,
        demos.len(),
        t.elapsed().as_secs_f64()
    );
    let mut env = FleetEnv::new(RisUavEnv::new(world.clone(), env_config)?, config.view())?;
    for variant in variants.split(',') {
        let (epochs, net) = variant
            .split_once(':')
            .ok_or("variant EPOCHS:HIDDEN or EPOCHS:items:WIDTH")?;
        let mut c = config.clone();
        c.controller.imitation_epochs = epochs.parse()?;
        let ppo = &mut c.controller.ppo;
        match net.strip_prefix("items:") {
            Some(width) => {
                ppo.policy_arch = PolicyArch::ItemScorer;
                ppo.item_hidden = width.parse()?;
            }
            None => {
                ppo.policy_arch = PolicyArch::Mlp;
                ppo.hidden = net.parse()?;
            }
        }
        c.validate()?;
        let t = Instant::now();
        let mut ppo = Ppo::new(
            c.controller.ppo.clone(),
            fleet_envs(&world, env_config, &c)?,
        )?;
        let s = ppo.imitate(
            &demos,
            c.controller.imitation_epochs,
            c.controller.imitation_minibatch,
            c.controller.imitation_learning_rate,
        )?;
        let served = held_out(&ppo, &mut env, evals)?;
        println!(
            "{variant}: loss {:.3} agree {:.3} fit {:.1} s served {served:.2}",
            s.imitation_loss,
            s.agreement,
            t.elapsed().as_secs_f64(),
        );
        let mut all = demos.clone();
        for round in 0..if roll_in > 0 { rounds } else { 0 } {
            let t = Instant::now();
            let first = round as u64 * roll_in;
            let more =
                fleet_roll_in_demonstrations(&world, env_config, &c, ppo.agent(), first, roll_in)?;
            let played = t.elapsed().as_secs_f64();
            all.extend(&more)?;
            let s = ppo.imitate(
                &all,
                roll_in_epochs,
                c.controller.imitation_minibatch,
                c.controller.imitation_learning_rate,
            )?;
            let served = held_out(&ppo, &mut env, evals)?;
            println!(
                "  roll-in round {round}: {roll_in} episodes {} states ({played:.1} s), \
                 {roll_in_epochs} epochs on {}: agree {:.3} served {served:.2} ({:.1} s)",
                more.len(),
                all.len(),
                s.agreement,
                t.elapsed().as_secs_f64()
            );
        }
    }
    let mut base = RisUavEnv::new(world, env_config)?;
    let mut teacher = Planner::new(config.controller.teacher)?;
    let mut greedy = GreedyDeadline::new();
    for policy in [&mut teacher as &mut dyn Policy<RisUavEnv>, &mut greedy] {
        let t = Instant::now();
        let mut served = 0.0;
        for seed in 1_000_000..1_000_000 + evals {
            served += f64::from(run_episode(&mut base, policy, seed)?.served);
        }
        println!(
            "{} {:.2} ({:.2} s per episode)",
            policy.name(),
            served / evals as f64,
            t.elapsed().as_secs_f64() / evals as f64
        );
    }
    Ok(())
}

/// Mean served devices of the greedy policy on the first `evals` held-out
/// scenarios.
fn held_out(
    ppo: &Ppo<FleetEnv>,
    env: &mut FleetEnv,
    evals: u64,
) -> Result<f64, Box<dyn std::error::Error>> {
    let mut served = 0.0;
    for seed in 1_000_000..1_000_000 + evals {
        served += f64::from(fly_fleet(ppo.agent(), env, seed)?.served);
    }
    Ok(served / evals as f64)
}
