//! The learned UAV controller (ours): PPO's agent on the trajectory
//! formulation ([`TrajectoryEnv`]: the network flies the UAV, the
//! earliest-deadline rule schedules, BCD sets the phases), started by
//! imitating the full-information [`Planner`] and then, optionally, improved by
//! PPO on the paper's reward.
//!
//! Why ([docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) gives the measurements): on the paper's joint
//! move + schedule action, PPO from scratch serves about as many devices as
//! the naive baselines; on the trajectory formulation it learns quickly but
//! stays below GreedyDeadline; imitating the planner, which serves about 1.7x
//! GreedyDeadline, is what puts a learned controller above the heuristic.
//!
//! ```no_run
//! use ris_uav_env::EnvConfig;
//! use ris_uav_agents::{ControllerConfig, train_controller};
//! use ris_uav_scenario::ScenarioConfig;
//!
//! let world = ScenarioConfig::preset("paper")?;
//! let config = ControllerConfig::ours();
//! let (ppo, imitation) = train_controller(&world, EnvConfig::default(), &config, |_| Ok(()))?;
//! println!("agreement with the planner {:.2}", imitation.agreement);
//! let agent = ppo.into_agent(); // acts in a TrajectoryEnv
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{EnvConfig, TrajectoryConfig, TrajectoryEnv};
use ris_uav_plan::{Planner, PlannerConfig};
use ris_uav_rl::episode_seed;
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use ris_uav_ppo::{
    Actor, Demonstrations, ImitationStats, IterationStats, Ppo, PpoConfig, PpoError,
    collect_demonstrations,
};

/// Stream of the teacher's training scenarios, apart from the PPO environments'.
const TEACHER_STREAM: usize = usize::MAX - 1;

/// Largest accepted [`ControllerConfig::teacher_episodes`]: 100 000 planner
/// episodes. Imitation keeps every demonstrated step (an observation each),
/// so the cap bounds the demonstration set at a few GiB on the paper preset;
/// the presets use 150 to 2 000.
pub const MAX_TEACHER_EPISODES: u64 = 100_000;

/// How the learned controller is trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// The network, the optimiser and PPO's settings; `total_timesteps` are
    /// the PPO steps after imitation (at least one iteration's worth).
    pub ppo: PpoConfig,
    /// The observation of the trajectory formulation.
    pub trajectory: TrajectoryConfig,
    /// The teacher's search budget.
    pub teacher: PlannerConfig,
    /// Teacher episodes (training scenarios) to imitate.
    pub teacher_episodes: u64,
    /// Passes over the demonstrations.
    pub imitation_epochs: usize,
    /// States per imitation minibatch.
    pub imitation_minibatch: usize,
    /// Adam's learning rate during imitation (PPO's is `ppo.learning_rate`).
    pub imitation_learning_rate: f64,
    /// Threads that play the teacher's episodes (`0`: every core). The
    /// demonstrations do not depend on it: each episode is a function of its
    /// seed, and the episodes are put together in seed order.
    pub teacher_threads: usize,
}

impl ControllerConfig {
    /// The setup [docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) reports: 2 000 fast-planner episodes, 40 epochs
    /// of imitation, the paper's MLP shape with 128 units, then 2.5 M steps of
    /// PPO with a small learning rate.
    pub fn ours() -> Self {
        ControllerConfig {
            ppo: PpoConfig {
                num_envs: 8,
                n_steps: 100,
                minibatch_size: 200,
                total_timesteps: 2_500_000,
                learning_rate: 3e-4,
                gamma: 0.95,
                gae_lambda: 0.9,
                ent_coef: 0.0,
                hidden: 128,
                ..PpoConfig::default()
            },
            trajectory: TrajectoryConfig::default(),
            teacher: PlannerConfig::fast(),
            teacher_episodes: 2000,
            imitation_epochs: 40,
            imitation_minibatch: 256,
            imitation_learning_rate: 1e-3,
            teacher_threads: 0,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PpoError> {
        self.ppo.validate()?;
        self.trajectory.validate().map_err(PpoError::env)?;
        self.teacher.validate().map_err(PpoError::env)?;
        for (field, value) in [
            ("teacher_episodes", self.teacher_episodes),
            ("imitation_epochs", self.imitation_epochs as u64),
            ("imitation_minibatch", self.imitation_minibatch as u64),
        ] {
            if value == 0 {
                return Err(PpoError::InvalidCount {
                    field,
                    value,
                    expected: "at least 1".into(),
                });
            }
        }
        for (field, value, max, name) in [
            (
                "teacher_episodes",
                self.teacher_episodes,
                MAX_TEACHER_EPISODES,
                "MAX_TEACHER_EPISODES",
            ),
            (
                "imitation_epochs",
                self.imitation_epochs as u64,
                ris_uav_ppo::MAX_UPDATE_EPOCHS as u64,
                "MAX_UPDATE_EPOCHS",
            ),
            (
                "imitation_minibatch",
                self.imitation_minibatch as u64,
                ris_uav_ppo::MAX_BATCH_SIZE as u64,
                "MAX_BATCH_SIZE",
            ),
            (
                "teacher_threads",
                self.teacher_threads as u64,
                ris_uav_ppo::MAX_THREADS as u64,
                "MAX_THREADS",
            ),
        ] {
            ris_uav_ppo::at_most(field, value, max, name)?;
        }
        let lr = self.imitation_learning_rate;
        if !(lr.is_finite() && lr > 0.0) {
            return Err(PpoError::OutOfRange {
                field: "imitation_learning_rate",
                value: lr,
                range: "(0, inf)",
            });
        }
        Ok(())
    }
}

impl Default for ControllerConfig {
    /// [`ControllerConfig::ours`].
    fn default() -> Self {
        Self::ours()
    }
}

/// The PPO environments of a controller run: `num_envs` trajectory
/// environments over `world`.
pub fn controller_envs(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &ControllerConfig,
) -> Result<Vec<TrajectoryEnv>, PpoError> {
    (0..config.ppo.num_envs)
        .map(|_| TrajectoryEnv::generate(world.clone(), env_config, config.trajectory))
        .collect::<Result<_, _>>()
        .map_err(PpoError::env)
}

/// Trains the controller on random worlds of `world`: imitation of the planner
/// on `teacher_episodes` training scenarios (seeded from the run seed, never
/// the held-out test seeds), then PPO for `ppo.total_timesteps` steps,
/// reporting each PPO iteration to `on_iteration`. Returns the run (to save,
/// resume or take the agent from) and the imitation's statistics.
pub fn train_controller(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &ControllerConfig,
    mut on_iteration: impl FnMut(&IterationStats) -> Result<(), PpoError>,
) -> Result<(Ppo<TrajectoryEnv>, ImitationStats), PpoError> {
    config.validate()?;
    let mut ppo = Ppo::new(
        config.ppo.clone(),
        controller_envs(world, env_config, config)?,
    )?;
    let imitation = imitate_planner(&mut ppo, world, env_config, config)?;
    while !ppo.is_done() {
        let stats = ppo.train_iteration()?;
        on_iteration(&stats)?;
    }
    Ok((ppo, imitation))
}

/// The imitation phase of [`train_controller`] on an existing run.
pub fn imitate_planner(
    ppo: &mut Ppo<TrajectoryEnv>,
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &ControllerConfig,
) -> Result<ImitationStats, PpoError> {
    let demos = planner_demonstrations(world, env_config, config)?;
    ppo.imitate(
        &demos,
        config.imitation_epochs,
        config.imitation_minibatch,
        config.imitation_learning_rate,
    )
}

/// The planner's episodes on the `teacher_episodes` training scenarios of the
/// run seed, as demonstrations, played on `teacher_threads` threads.
pub fn planner_demonstrations(
    world: &ScenarioConfig,
    env_config: EnvConfig,
    config: &ControllerConfig,
) -> Result<Demonstrations, PpoError> {
    let seed = config.ppo.seed;
    let seeds: Vec<u64> = (0..config.teacher_episodes)
        .map(|k| episode_seed(seed, TEACHER_STREAM, k))
        .collect();
    demonstrations_on_threads(
        &seeds,
        config.teacher_threads,
        "teacher demonstrations",
        |part| {
            let mut env = TrajectoryEnv::generate(world.clone(), env_config, config.trajectory)
                .map_err(PpoError::env)?;
            let mut planner = Planner::new(config.teacher).map_err(PpoError::env)?;
            // The teacher acts: nothing is drawn from this generator.
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            collect_demonstrations(
                &mut env,
                part.iter().copied(),
                Actor::Teacher,
                |e: &TrajectoryEnv| e.teacher_choice(&mut planner),
                config.ppo.gamma,
                &mut rng,
            )
        },
    )
}

/// The threads a `teacher_threads` setting asks for (`0`: every core).
pub(crate) fn max_threads(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    }
}

/// The demonstrations `play` records on the episodes of `seeds`, a share of
/// them per thread (`threads`; 0: every core), put together in seed order:
/// each episode is a function of its seed, so the result does not depend on
/// the thread count. `what` names the work if a thread panics.
pub(crate) fn demonstrations_on_threads<F>(
    seeds: &[u64],
    threads: usize,
    what: &'static str,
    play: F,
) -> Result<Demonstrations, PpoError>
where
    F: Fn(&[u64]) -> Result<Demonstrations, PpoError> + Sync,
{
    let threads = max_threads(threads);
    let chunk = seeds.len().div_ceil(threads.max(1)).max(1);
    let play = &play;
    let parts: Vec<Result<Demonstrations, PpoError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .chunks(chunk)
            .map(|part| scope.spawn(move || play(part)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(PpoError::ThreadPanicked { what }))
            })
            .collect()
    });
    let mut parts = parts.into_iter();
    // Callers ask for at least one episode, so there is a first part.
    let mut demos = parts.next().ok_or(PpoError::InvalidCount {
        field: "teacher_episodes",
        value: 0,
        expected: "at least 1".into(),
    })??;
    for part in parts {
        demos.extend(&part?)?;
    }
    Ok(demos)
}
