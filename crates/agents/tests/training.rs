//! PPO on the RIS-UAV world: the paper's MDP and the trajectory formulation
//! resume exactly from a checkpoint, the two gradient paths agree on the
//! paper preset, and the item scorer's parameter count on the paper MDP's
//! item layout matches the agent built.

use std::fs;
use std::path::PathBuf;

use ris_uav_env::{EnvConfig, RisUavEnv, TrajectoryEnv, UavAction};
use ris_uav_ppo::{Agent, AgentShape, IterationStats, PolicyArch, Ppo, PpoConfig, Resumed};
use ris_uav_rl::{Environment, PolicyAction};
use ris_uav_scenario::ScenarioConfig;

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("ris-uav-agents-test-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    dir
}

/// Every network variable's values, by name.
fn weights<A: PolicyAction>(agent: &Agent<A>) -> Vec<(String, Vec<f32>)> {
    let mut vars: Vec<_> = agent
        .var_store()
        .variables()
        .into_iter()
        .map(|(name, t)| (name, Vec::<f32>::try_from(&t.flatten(0, -1)).unwrap()))
        .collect();
    vars.sort_by(|a, b| a.0.cmp(&b.0));
    vars
}

/// The iterations' statistics, wall time aside.
fn curve<E>(ppo: &mut Ppo<E>, iterations: usize) -> Vec<IterationStats>
where
    E: Environment + Send + 'static,
    E::Action: PolicyAction,
{
    (0..iterations)
        .map(|_| {
            let mut s = ppo.train_iteration().unwrap();
            s.wall_seconds = 0.0;
            s
        })
        .collect()
}

/// The paper's MDP and the trajectory formulation resume exactly too: their
/// episodes (100 slots) are always in flight at a checkpoint.
#[test]
fn ris_uav_runs_resume_exactly() {
    let mut world = ScenarioConfig::paper();
    world.devices.count = 12;
    world.ris.elements = 8;
    let config = PpoConfig {
        num_envs: 2,
        n_steps: 24,
        minibatch_size: 24,
        update_epochs: 2,
        ..PpoConfig::default()
    };
    let dir = scratch("ris-uav-resume");
    let paper = || {
        (0..2)
            .map(|_| RisUavEnv::new(world.clone(), EnvConfig::default()).unwrap())
            .collect::<Vec<_>>()
    };
    let mut ppo = Ppo::new(config.clone(), paper()).unwrap();
    curve(&mut ppo, 2);
    ppo.save(&dir).unwrap();
    let mut resumed = Ppo::resume(&dir, paper()).unwrap();
    assert_eq!(resumed.resumed(), Some(Resumed::Exactly));
    assert_eq!(curve(&mut ppo, 2), curve(&mut resumed, 2));
    assert_eq!(weights(ppo.agent()), weights(resumed.agent()));

    let trajectory = || {
        (0..2)
            .map(|_| {
                TrajectoryEnv::generate(world.clone(), EnvConfig::default(), Default::default())
                    .unwrap()
            })
            .collect::<Vec<_>>()
    };
    let mut ppo = Ppo::new(config, trajectory()).unwrap();
    curve(&mut ppo, 2);
    ppo.save(&dir).unwrap();
    let mut resumed = Ppo::resume(&dir, trajectory()).unwrap();
    assert_eq!(curve(&mut ppo, 2), curve(&mut resumed, 2));
    assert_eq!(weights(ppo.agent()), weights(resumed.agent()));
    fs::remove_dir_all(&dir).unwrap();
}

/// One iteration on the RIS-UAV paper preset (the item scorer, Plackett-Luce
/// schedules under real masks, two minibatches per epoch) with analytic
/// gradients and with autograd, from the same seed: the same rollout and, after
/// eight Adam steps, the same networks up to float rounding.
#[test]
fn analytic_and_autograd_iterations_agree_on_the_paper_preset() {
    use ris_uav_ppo::Gradients;
    let run = |gradients| {
        let config = PpoConfig {
            gradients,
            ..PpoConfig::ris_uav()
        };
        let scenario = ScenarioConfig::preset("paper").unwrap();
        let envs = (0..config.num_envs)
            .map(|_| RisUavEnv::new(scenario.clone(), EnvConfig::default()).unwrap())
            .collect();
        let mut ppo = Ppo::new(config, envs).unwrap();
        let stats = ppo.train_iteration().unwrap();
        let mut vars = ppo
            .agent()
            .var_store()
            .variables()
            .into_iter()
            .collect::<Vec<_>>();
        vars.sort_by(|a, b| a.0.cmp(&b.0));
        (stats, vars)
    };
    let (fast, fast_vars) = run(Gradients::Analytic);
    let (reference, reference_vars) = run(Gradients::Autograd);
    assert_eq!(fast.mean_return, reference.mean_return);
    for (a, b) in [
        (fast.policy_loss, reference.policy_loss),
        (fast.value_loss, reference.value_loss),
        (fast.entropy, reference.entropy),
    ] {
        assert!((a - b).abs() < 1e-4 * b.abs().max(1.0), "{a} vs {b}");
    }
    for ((name, a), (_, b)) in fast_vars.iter().zip(&reference_vars) {
        let diff = (a - b).abs().max().double_value(&[]);
        assert!(
            diff < 1e-5,
            "`{name}` differs by {diff} after one iteration"
        );
    }
}

/// The item scorer's and the MLP's parameter counts on the paper MDP's item
/// layout equal the values their variable stores hold.
#[test]
fn parameter_counts_match_on_the_paper_layout() {
    let numel =
        |vs: &tch::nn::VarStore| -> u64 { vs.variables().values().map(|t| t.numel() as u64).sum() };
    let env = RisUavEnv::new(ScenarioConfig::paper(), EnvConfig::default()).unwrap();
    for (arch, item_hidden) in [(PolicyArch::Mlp, 64), (PolicyArch::ItemScorer, 32)] {
        let shape = AgentShape {
            observation_len: env.observation_len(),
            action_space: env.action_space(),
            hidden: 16,
            hidden_layers: 2,
            arch,
            item_hidden,
            item_layout: env.item_layout().map(Into::into),
            policy_inputs: None,
        };
        let agent: Agent<UavAction> = Agent::new(shape.clone(), 0).unwrap();
        assert_eq!(
            shape.parameter_count().unwrap(),
            numel(agent.var_store()),
            "{arch:?}"
        );
    }
}
