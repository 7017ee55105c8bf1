//! Study: PPO on the trajectory formulation (TrajectoryEnv), evaluated on the held-out seeds.
use rand::SeedableRng;
use ris_uav_env::{
    EnvConfig, Environment, GreedyDeadline, Policy, RisUavEnv, TrajectoryConfig, TrajectoryEnv,
    run_episode,
};
use ris_uav_ppo::{Agent, Ppo, PpoConfig};
use ris_uav_scenario::ScenarioConfig;

fn play(
    agent: &Agent<usize>,
    env: &mut TrajectoryEnv,
    seed: u64,
) -> Result<u32, Box<dyn std::error::Error>> {
    let mut obs = vec![0.0; env.observation_len()];
    let mut mask = vec![true; 5];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    env.reset(seed, &mut obs)?;
    while env.inner().is_running() {
        env.action_mask(&mut mask)?;
        let a = agent.act(&obs, &mask, true, &mut rng)?;
        env.step(&a, &mut obs)?;
    }
    Ok(env.inner().metrics().served)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = PpoConfig {
        num_envs: 8,
        n_steps: 100,
        minibatch_size: 200,
        total_timesteps: 1_000_000,
        gamma: 0.95,
        gae_lambda: 0.9,
        ent_coef: 0.003,
        ..PpoConfig::default()
    };
    let mut args = std::env::args().skip(1);
    let mut preset = "paper".to_string();
    while let Some(arg) = args.next() {
        let value = args.next().ok_or("value")?;
        match arg.as_str() {
            "--steps" => config.total_timesteps = value.parse()?,
            "--seed" => config.seed = value.parse()?,
            "--gamma" => config.gamma = value.parse()?,
            "--lr" => config.learning_rate = value.parse()?,
            "--ent" => config.ent_coef = value.parse()?,
            "--preset" => preset = value,
            _ => return Err("arg".into()),
        }
    }
    let scenario = ScenarioConfig::preset(&preset)?;
    let envs = (0..config.num_envs)
        .map(|_| {
            TrajectoryEnv::generate(
                scenario.clone(),
                EnvConfig::default(),
                TrajectoryConfig::default(),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut ppo = Ppo::new(config.clone(), envs)?;
    while !ppo.is_done() {
        let s = ppo.train_iteration()?;
        if s.iteration % 50 == 0 {
            println!(
                "it {} steps {} ret {:?} kl {:.2e} clip {:.3} ent {:.3} vloss {:.3} t {:.0}",
                s.iteration,
                s.env_steps,
                s.rolling_return,
                s.approx_kl,
                s.clip_fraction,
                s.entropy,
                s.value_loss,
                s.wall_seconds
            );
        }
    }
    let agent = ppo.into_agent();
    let mut env = TrajectoryEnv::generate(
        scenario.clone(),
        EnvConfig::default(),
        TrajectoryConfig::default(),
    )?;
    let mut base = RisUavEnv::new(scenario.clone(), EnvConfig::default())?;
    let mut greedy = GreedyDeadline::new(scenario.ris.elements as usize)?;
    let (mut a, mut g) = (0.0, 0.0);
    for seed in 1_000_000..1_000_100u64 {
        a += f64::from(play(&agent, &mut env, seed)?);
        g += f64::from(run_episode(&mut base, &mut greedy, seed)?.served);
    }
    println!(
        "agent {:.2} greedy {:.2} ratio {:.3} ({})",
        a / 100.0,
        g / 100.0,
        a / g,
        greedy.name()
    );
    Ok(())
}
