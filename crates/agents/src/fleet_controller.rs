//! The learned multi-UAV controller: one policy shared by every UAV of a
//! fleet, acting on each UAV's own observation ([`FleetEnv`]: the network
//! flies each UAV, the earliest-deadline rule schedules it among the devices
//! the UAVs before it left, BCD sets the phases), with a value network on the
//! global state (MAPPO, [`Critic::Centralised`]) or on each UAV's observation
//! (IPPO, [`Critic::Local`]). Trained as the single-UAV controller is: by
//! imitating the fleet planner, then PPO on the team reward (every agent's
//! advantage from the shared reward and its own value).
//!
//! The policy's input does not depend on the number of UAVs (each UAV sees
//! its nearest [`FleetControllerConfig::neighbours`] others, padded), so a
//! policy trained with 3 UAVs flies 2 or 4 ([`fly_fleet`]).
//!
//! ```no_run
//! use ris_uav_env::{EnvConfig, FleetEnv, RisUavEnv};
//! use ris_uav_agents::{FleetControllerConfig, fly_fleet, train_fleet_controller};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! let world = ScenarioConfig::preset("multi-uav")?;
//! let config = FleetControllerConfig::ours();
//! let (ppo, imitation) = train_fleet_controller(&world, EnvConfig::default(), &config, |_| Ok(()))?;
//! println!("agreement with the planner {:.2}", imitation.agreement);
//! let agent = ppo.into_agent();
//! // The same agent flying 4 UAVs.
//! let mut four = world.clone();
//! four.fleet.uavs = 4;
//! four.fleet.starts.clear();
//! let mut env = FleetEnv::new(RisUavEnv::new(four, EnvConfig::default())?, config.view())?;
//! let metrics = fly_fleet(&agent, &mut env, 1_000_000)?;
//! println!("4 UAVs served {}", metrics.served);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{
    AgentReward, EnvConfig, EpisodeMetrics, FleetEnv, FleetEnvConfig, Move, Policy, RisUavEnv,
    TrajectoryConfig,
};
use ris_uav_plan::{Planner, PlannerConfig};
use ris_uav_rl::{Environment, episode_seed};
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use ris_uav_ppo::{
    Actor, Agent, Demonstrations, ImitationStats, IterationStats, PolicyArch, Ppo, PpoConfig,
    PpoError, collect_joint_demonstrations,
};

use crate::ControllerConfig;
use crate::controller::{demonstrations_on_threads, max_threads};

/// Stream of the teacher's training scenarios, apart from the PPO environments'.
const TEACHER_STREAM: usize = usize::MAX - 2;
/// Stream of the roll-in scenarios, apart from the teacher's.
const ROLL_IN_STREAM: usize = usize::MAX - 3;

/// What the value network reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Critic {
    /// MAPPO: the UAV's observation and the world's state (every device's
    /// position, window and data, the slot); the policy still reads only
    /// the UAV's observation.
    Centralised,
    /// IPPO: the UAV's observation only, as the policy (the default: it
    /// learned better here, docs/marl.md).
    #[default]
    Local,
}

impl Critic {
    /// The name used on the command line (`centralised`, `local`).
    pub fn name(self) -> &'static str {
        match self {
            Critic::Centralised => "centralised",
            Critic::Local => "local",
        }
    }
}

/// How the multi-UAV controller is trained: the single-UAV recipe
/// ([`ControllerConfig`]: PPO, the trajectory view, the teacher and the
/// imitation) with the fleet's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FleetControllerConfig {
    /// PPO (`ppo.total_timesteps` counts world steps, each of every UAV),
    /// the view of the devices, the teacher (the fleet planner at this
    /// budget) and the imitation.
    pub controller: ControllerConfig,
    /// Nearest other UAVs each UAV sees (0 to
    /// [`MAX_NEIGHBOURS`](ris_uav_env::MAX_NEIGHBOURS)).
    pub neighbours: usize,
    /// What the value network reads.
    pub critic: Critic,
    /// What each UAV's row is rewarded with in PPO and in the imitation's
    /// value targets (the team's when a stored config does not say).
    #[serde(default, skip_serializing_if = "AgentReward::is_team")]
    pub reward: AgentReward,
}

impl FleetControllerConfig {
    /// The recipe docs/marl.md reports: 800 episodes of the fleet planner
    /// with the [`teacher`](Self::teacher) budget, 60 epochs of imitation,
    /// then 1 000 000 world steps of PPO (learning rate 3e-4, annealed), the
    /// item scorer as the network ([`PolicyArch::ItemScorer`], width 64: one
    /// small network reads each device the UAV sees, and the move is the
    /// attention-weighted vote of the devices) over a view of
    /// [`OBSERVED_DEVICES`](Self::OBSERVED_DEVICES) devices, a local critic
    /// (IPPO), 3 neighbours, the team's reward.
    pub fn ours() -> Self {
        let mlp = Self::mlp();
        FleetControllerConfig {
            controller: ControllerConfig {
                ppo: PpoConfig {
                    policy_arch: PolicyArch::ItemScorer,
                    item_hidden: 64,
                    ..mlp.controller.ppo
                },
                trajectory: TrajectoryConfig {
                    observed_devices: Self::OBSERVED_DEVICES,
                },
                imitation_epochs: 60,
                ..mlp.controller
            },
            ..mlp
        }
    }

    /// Devices in each UAV's view in [`ours`](Self::ours): 16, where the
    /// single-UAV view and [`mlp`](Self::mlp) see 12 (with 3 UAVs over the
    /// `multi-uav` preset's 100 devices, 12 are about the devices awake;
    /// 16 also show those about to wake; docs/marl.md).
    pub const OBSERVED_DEVICES: usize = 16;

    /// The recipe with the stacked MLP over the whole row
    /// ([`PolicyArch::Mlp`], 2 x 128), 30 epochs of imitation and the
    /// trajectory view's default 12 devices, otherwise as
    /// [`ours`](Self::ours): the recipe before the item scorer, and the base
    /// of the MAPPO ablation ([`mappo`](Self::mappo)).
    pub fn mlp() -> Self {
        let single = ControllerConfig::ours();
        FleetControllerConfig {
            controller: ControllerConfig {
                ppo: PpoConfig {
                    num_envs: 4,
                    n_steps: 100,
                    minibatch_size: 400,
                    total_timesteps: 1_000_000,
                    policy_arch: PolicyArch::Mlp,
                    ..single.ppo
                },
                teacher: Self::teacher(),
                teacher_episodes: 800,
                imitation_epochs: 30,
                imitation_minibatch: 256,
                ..single
            },
            neighbours: 3,
            critic: Critic::Local,
            reward: AgentReward::Team,
        }
    }

    /// The MAPPO ablation: [`mlp`](Self::mlp) with a centralised critic (the
    /// item scorer's value reads only the UAV's own devices, so MAPPO keeps
    /// the MLP, whose value member reads the world's state).
    pub fn mappo() -> Self {
        FleetControllerConfig {
            critic: Critic::Centralised,
            ..Self::mlp()
        }
    }

    /// The fleet planner's budget the recipe imitates: a beam of 2 states
    /// and no value to go (no subgradient steps). Its best responses follow
    /// what is in reach of each UAV (the devices' progress), not the
    /// relaxation's view of the whole episode, so a policy on one UAV's
    /// observation imitates it much better than the `fast` budget, which
    /// also costs 3 times as much per episode (docs/marl.md, "What helped").
    pub fn teacher() -> PlannerConfig {
        PlannerConfig {
            beam_width: 2,
            replan_every_slots: 0,
            dual_iterations: 0,
        }
    }

    /// The observation of each UAV this recipe trains on, with the team's
    /// reward: what flying the trained policy needs ([`fly_fleet`]).
    pub fn view(&self) -> FleetEnvConfig {
        FleetEnvConfig {
            trajectory: self.controller.trajectory,
            neighbours: self.neighbours,
            global_state: self.critic == Critic::Centralised,
            reward: AgentReward::Team,
        }
    }

    /// [`view`](Self::view) with the agent rewards the recipe trains on
    /// ([`reward`](Self::reward)).
    pub fn training_view(&self) -> FleetEnvConfig {
        FleetEnvConfig {
            reward: self.reward,
            ..self.view()
        }
    }

    /// Checks every field, and that a centralised critic comes with the
    /// MLP (the item scorer's value is a sum over the UAV's own devices and
    /// would not read the world's state).
    pub fn validate(&self) -> Result<(), PpoError> {
        self.controller.validate()?;
        self.view().validate().map_err(PpoError::env)?;
        if self.critic == Critic::Centralised
            && self.controller.ppo.policy_arch == PolicyArch::ItemScorer
        {
            return Err(PpoError::Incompatible {
                first: "critic = centralised",
                second: "policy_arch = item_scorer",
                reason: "the item scorer's value reads only the UAV's own devices, not the \
                         world's state; a centralised critic needs policy_arch = mlp",
            });
        }
        Ok(())
    }
}

impl Default for FleetControllerConfig {
    /// [`FleetControllerConfig::ours`].
    fn default() -> Self {
        Self::ours()
    }
}

/// The PPO environments of a fleet run: `num_envs` fleets of `world`, each
/// UAV rewarded as [`FleetControllerConfig::reward`] says.
pub fn fleet_envs(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
) -> Result<Vec<FleetEnv>, PpoError> {
    (0..config.controller.ppo.num_envs)
        .map(|_| {
            FleetEnv::new(
                RisUavEnv::new(world.clone(), env_config)?,
                config.training_view(),
            )
        })
        .collect::<Result<_, _>>()
        .map_err(PpoError::env)
}

/// Trains the multi-UAV controller on random worlds of `world` (its fleet
/// size is the one trained with): imitation of the fleet planner on
/// `teacher_episodes` training scenarios (seeded from the run seed, never
/// the held-out test seeds), then PPO, reporting each iteration to
/// `on_iteration`. Returns the run and the imitation's statistics.
pub fn train_fleet_controller(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
    mut on_iteration: impl FnMut(&IterationStats) -> Result<(), PpoError>,
) -> Result<(Ppo<FleetEnv>, ImitationStats), PpoError> {
    config.validate()?;
    let mut ppo = Ppo::new(
        config.controller.ppo.clone(),
        fleet_envs(world, env_config, config)?,
    )?;
    let imitation = imitate_fleet_planner(&mut ppo, world, env_config, config)?;
    while !ppo.is_done() {
        let stats = ppo.train_iteration()?;
        on_iteration(&stats)?;
    }
    Ok((ppo, imitation))
}

/// The imitation phase of [`train_fleet_controller`] on an existing run.
pub fn imitate_fleet_planner(
    ppo: &mut Ppo<FleetEnv>,
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
) -> Result<ImitationStats, PpoError> {
    let demos = fleet_planner_demonstrations(world, env_config, config)?;
    let c = &config.controller;
    ppo.imitate(
        &demos,
        c.imitation_epochs,
        c.imitation_minibatch,
        c.imitation_learning_rate,
    )
}

/// The fleet planner's episodes on the `teacher_episodes` training scenarios
/// of the run seed, played in [`FleetEnv`] with the planner's moves (the
/// rule schedules, as for the learner), as one demonstration per UAV and
/// slot, on `teacher_threads` threads. A planned move the mask forbids (it
/// would come closer than the separation to another UAV's current position;
/// the shield would turn it into hovering) is recorded as hovering.
pub fn fleet_planner_demonstrations(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
) -> Result<Demonstrations, PpoError> {
    let c = &config.controller;
    let seeds: Vec<u64> = (0..c.teacher_episodes)
        .map(|k| episode_seed(c.ppo.seed, TEACHER_STREAM, k))
        .collect();
    demonstrations(world, env_config, config, &seeds, None)
}

/// The fleet planner taking over from `agent` on `episodes` training
/// scenarios of the run seed, apart from the teacher's, from the roll-in
/// stream's scenario `first` on (rounds of imitation pass
/// `round · episodes` to see new scenarios each): in each, the agent
/// flies every UAV for a number of slots drawn uniformly from the horizon,
/// then the planner plans from the state it was left in and flies to the end
/// ([`Actor::RollIn`]); only the planner's slots are recorded, as in
/// [`fleet_planner_demonstrations`]. It shows the learner how to go on from
/// the states its own mistakes lead to, at the teacher's cost per episode.
pub fn fleet_roll_in_demonstrations(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
    agent: &Agent<usize>,
    first: u64,
    episodes: u64,
) -> Result<Demonstrations, PpoError> {
    let seed = config.controller.ppo.seed;
    let seeds: Vec<u64> = (first..first.saturating_add(episodes))
        .map(|k| episode_seed(seed, ROLL_IN_STREAM, k))
        .collect();
    demonstrations(world, env_config, config, &seeds, Some(agent))
}

/// The planner's demonstrations on `seeds`, with `learner` rolling in each
/// episode when given.
fn demonstrations(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &FleetControllerConfig,
    seeds: &[u64],
    learner: Option<&Agent<usize>>,
) -> Result<Demonstrations, PpoError> {
    let c = &config.controller;
    let horizon = world.time.horizon_slots as usize;
    // libtorch's variables are not shared between threads: a copy per part.
    let copies = match learner {
        Some(agent) => (0..seeds.len().min(max_threads(c.teacher_threads)))
            .map(|_| agent.try_clone())
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    let (copies, rolls_in) = (std::sync::Mutex::new(copies), learner.is_some());
    demonstrations_on_threads(
        seeds,
        c.teacher_threads,
        "fleet teacher demonstrations",
        |part| {
            let copy = copies
                .lock()
                .map_err(|_| PpoError::ThreadPanicked {
                    what: "fleet teacher demonstrations",
                })?
                .pop();
            let actor = match (rolls_in, &copy) {
                (true, Some(agent)) => Actor::RollIn {
                    agent,
                    max_steps: horizon,
                },
                (false, _) => Actor::Teacher,
                // There are as many copies as parts.
                (true, None) => {
                    return Err(PpoError::ThreadPanicked {
                        what: "fleet roll-in demonstrations (no learner copy left)",
                    });
                }
            };
            let mut env = FleetEnv::new(
                RisUavEnv::new(world.clone(), env_config).map_err(PpoError::env)?,
                config.training_view(),
            )
            .map_err(PpoError::env)?;
            let mut planner = Planner::new(c.teacher).map_err(PpoError::env)?;
            let (mut joint, mut mask) = (Vec::new(), vec![false; 5 * env.agents()]);
            let mut demos = Demonstrations::new(env.observation_len(), 5);
            for &episode in part {
                // Draws the roll-in's length (the teacher and the greedy
                // learner draw nothing), from the episode's seed so that the
                // demonstrations do not depend on the threads.
                let mut rng = ChaCha8Rng::seed_from_u64(episode);
                let played = collect_joint_demonstrations(
                    &mut env,
                    [episode],
                    actor,
                    |e: &FleetEnv, labels: &mut [usize]| {
                        planner.act_all(e.inner(), &mut joint)?;
                        e.action_mask(&mut mask)?;
                        for (u, (label, action)) in labels.iter_mut().zip(&joint).enumerate() {
                            let m = action.movement.index();
                            *label = if mask[5 * u + m] {
                                m
                            } else {
                                Move::Hover.index()
                            };
                        }
                        Ok(())
                    },
                    c.ppo.gamma,
                    &mut rng,
                )?;
                demos.extend(&played)?;
            }
            Ok(demos)
        },
    )
}

/// Checks that `env`'s rows are the ones `agent` was trained on: their
/// length, and where the policy's part ends.
pub(crate) fn check_fleet_rows(agent: &Agent<usize>, env: &FleetEnv) -> Result<(), PpoError> {
    let len = env.observation_len();
    if agent.shape().observation_len != len {
        return Err(PpoError::LengthMismatch {
            field: "fleet observation row",
            got: len,
            expected: agent.shape().observation_len,
        });
    }
    // Rows of one length can split differently (more neighbours, fewer
    // devices): the policy's part must end where it was trained to.
    if agent.shape().policy_inputs != env.policy_inputs() {
        return Err(PpoError::CheckpointMismatch {
            what: "policy_inputs (the agent's part of a fleet row)".into(),
            checkpoint: format!("{:?}", agent.shape().policy_inputs),
            current: format!("{:?}", env.policy_inputs()),
        });
    }
    Ok(())
}

/// Plays the episode of `seed` in `env` with `agent` choosing every UAV's
/// move greedily (the most probable allowed move on each UAV's row), and
/// returns the episode's metrics ([`FleetEnv::inner`] holds the fleet's).
/// `env` may have another number of UAVs than the agent was trained with;
/// its rows must have the agent's length and the agent's part of them
/// (the same view settings and, with a centralised critic, the same number
/// of devices).
pub fn fly_fleet(
    agent: &Agent<usize>,
    env: &mut FleetEnv,
    seed: u64,
) -> Result<EpisodeMetrics, PpoError> {
    check_fleet_rows(agent, env)?;
    let (len, rows) = (env.observation_len(), env.agent_rows());
    let mut obs = vec![0.0; rows * len];
    let mut mask = vec![false; rows * 5];
    let mut moves = vec![0; rows];
    // Greedy acting draws nothing from it.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    env.reset(seed, &mut obs).map_err(PpoError::env)?;
    while env.inner().is_running() {
        env.action_mask(&mut mask).map_err(PpoError::env)?;
        for (r, m) in moves.iter_mut().enumerate() {
            *m = agent.act(
                &obs[r * len..(r + 1) * len],
                &mask[r * 5..(r + 1) * 5],
                true,
                &mut rng,
            )?;
        }
        env.step_joint(&moves, &mut obs).map_err(PpoError::env)?;
    }
    Ok(env.inner().metrics())
}
