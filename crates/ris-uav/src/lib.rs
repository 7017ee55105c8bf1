//! RIS-assisted UAV data collection from time-constrained IoT devices: the
//! system of *"RIS-Assisted UAV for Timely Data Collection in IoT Networks"*
//! (Al-Hilo et al.), as one facade over small crates you can also use alone.
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`channel`] | `ris-uav-channel` | LoS probability, direct link, RIS array response and cascaded channel, SNR, bits per slot (eqs. 1-10) |
//! | [`phase`] | `ris-uav-phase` | discrete RIS phases: BCD (Algorithm 2), exhaustive, random, quantised alignment, exact single-device optimum |
//! | [`energy`] | `ris-uav-energy` | rotary-wing propulsion power (eq. 13 / Zeng 2019), trajectory energy, energy efficiency |
//! | [`scenario`] | `ris-uav-scenario` | TOML/JSON configs, presets, seeded scenarios |
//! | [`rl`] | `ris-uav-rl` | the environment protocol (single and multi-agent), action spaces, snapshots, `VecEnv`, CartPole; no RIS in it |
//! | [`env`](mod@env) | `ris-uav-env` | the RIS world: the MDP, its seams, its trajectory and fleet views |
//! | [`plan`] | `ris-uav-plan` | the baselines, the full-information planner, the upper bound |
//! | [`stats`] | `ris-uav-stats` | means and 95 % confidence intervals over test scenarios and training seeds |
//! | `ppo` (feature `ppo`, default) | `ris-uav-ppo` | PPO on tch (libtorch) for any environment of `rl`; no RIS in it |
//! | `agents` (feature `ppo`) | `ris-uav-agents` | the learned controllers: `ppo` trained on `env`'s world, lookahead, expert iteration |
//!
//! With `default-features = false` everything but `ppo` and `agents` is
//! available and nothing links libtorch.
//!
//! # A five-minute tour
//!
//! Build the paper's world, look at one slot's RIS phases, then play a whole
//! episode with a baseline policy:
//!
//! ```
//! use ris_uav::prelude::*;
//!
//! // 1. The paper preset: 50 devices in 300 m x 300 m, M = 100, b = 2, C = 3.
//! let config = ScenarioConfig::preset("paper")?;
//! let scenario = Scenario::generate(&config, 0)?;
//!
//! // 2. One slot: channels of three devices from the UAV's start, then BCD.
//! let channel = Channel::new(config.channel.clone())?;
//! let m = config.ris.elements as usize;
//! let devices = scenario.device_positions();
//! let cache = DeviceRisChannels::new(&channel, scenario.ris_position(), &devices, m)?;
//! let mut batch = ChannelBatch::new(m)?;
//! let (mut direct, mut cascaded) = ([Complex64::default(); 3], vec![Complex64::default(); 3 * m]);
//! let mut rng = ChaCha8Rng::seed_from_u64(0); // drawn from only with sampled LoS states
//! batch.fill(&cache, scenario.uav_start(), &[0, 1, 2], &mut rng, &mut direct, &mut cascaded)?;
//! let snr = [channel.snr_scale(); 3];
//! let problem = ProblemRef::new(&direct, &cascaded, &snr)?;
//! let bcd = Bcd::default().solve(&problem, &Codebook::new(config.ris.bits)?)?;
//! assert!(bcd.stats.converged);
//!
//! // 3. A whole episode of the earliest-deadline heuristic, BCD every slot.
//! let mut env = RisUavEnv::new(config, EnvConfig::default())?;
//! let metrics = run_episode(&mut env, &mut GreedyDeadline::new(), 0)?;
//! assert_eq!(metrics.slots, 100);
//! println!("served {} of 50, {:.1} bits/kJ", metrics.served, metrics.energy_efficiency_bits_per_kj);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

//!
//! # Training an agent (feature `ppo`)
//!
//! PPO (Algorithm 1) on the same environment, briefly, then the trained agent
//! plays through the same [`run_episode`](crate::env::run_episode) as the baselines:
//!
//! ```
//! # #[cfg(feature = "ppo")] {
//! use ris_uav::ppo::{Ppo, PpoConfig};
//! use ris_uav::agents::AgentPolicy;
//! use ris_uav::prelude::*;
//!
//! let world = ScenarioConfig::preset("fig4")?; // 10 devices, M = 50
//! let config = PpoConfig {
//!     num_envs: 2,
//!     n_steps: 100,
//!     minibatch_size: 100,
//!     total_timesteps: 400,
//!     ..PpoConfig::default()
//! };
//! let envs = (0..config.num_envs)
//!     .map(|_| RisUavEnv::new(world.clone(), EnvConfig::default()))
//!     .collect::<Result<Vec<_>, _>>()?;
//! let mut ppo = Ppo::new(config, envs)?;
//! while !ppo.is_done() {
//!     let stats = ppo.train_iteration()?;
//!     assert!(stats.entropy.is_finite());
//! }
//! let mut agent = AgentPolicy::new(ppo.into_agent(), true);
//! let mut env = RisUavEnv::new(world, EnvConfig::default())?;
//! let metrics = run_episode(&mut env, &mut agent, 0)?;
//! assert_eq!(metrics.slots, 100);
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The learned controller (ours, feature `ppo`)
//!
//! "DRL + BCD (ours)": the network flies the UAV, the earliest-deadline rule
//! schedules, BCD sets the phases; it starts by imitating the full-information
//! [`Planner`](crate::plan::Planner) and is then trained by PPO
//! ([docs/ppo.md](https://github.com/ris-uav/ris-uav/blob/main/docs/ppo.md) says why). `ControllerConfig::ours()` is the full setup
//! (about five minutes on two cores); here a tiny one:
//!
//! ```
//! # #[cfg(feature = "ppo")] {
//! use ris_uav::env::TrajectoryView;
//! use ris_uav::plan::upper_bound;
//! use ris_uav::agents::{ControllerConfig, ControllerPolicy, train_controller};
//! use ris_uav::prelude::*;
//!
//! let world = ScenarioConfig::preset("fig4")?; // 10 devices, M = 50
//! let mut config = ControllerConfig::ours();
//! config.teacher_episodes = 4;
//! config.imitation_epochs = 2;
//! config.imitation_minibatch = 100;
//! config.ppo.total_timesteps = 800; // one PPO iteration
//! let (ppo, imitation) = train_controller(&world, EnvConfig::default(), &config, |_| Ok(()))?;
//! assert!(imitation.agreement > 0.0);
//! let view = TrajectoryView::new(config.trajectory)?;
//! let mut controller = ControllerPolicy::new(ppo.into_agent(), view, true)?;
//! let mut env = RisUavEnv::new(world, EnvConfig::default())?;
//! let metrics = run_episode(&mut env, &mut controller, 0)?;
//! assert!(metrics.served <= upper_bound(&env)?.served);
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The learned controllers of the world (`ris-uav-agents`, feature `ppo`).
#[cfg(feature = "ppo")]
pub use ris_uav_agents as agents;
/// Channel physics (`ris-uav-channel`).
pub use ris_uav_channel as channel;
/// UAV propulsion energy (`ris-uav-energy`).
pub use ris_uav_energy as energy;
/// The RIS world: the MDP, its seams and policies (`ris-uav-env`).
pub use ris_uav_env as env;
/// Discrete RIS phase optimisation (`ris-uav-phase`).
pub use ris_uav_phase as phase;
/// Baselines, the planner and the upper bound (`ris-uav-plan`).
pub use ris_uav_plan as plan;
/// The PPO agent, for any environment (`ris-uav-ppo`, feature `ppo`).
#[cfg(feature = "ppo")]
pub use ris_uav_ppo as ppo;
/// The environment protocol, `VecEnv` and CartPole (`ris-uav-rl`).
pub use ris_uav_rl as rl;
/// Configs, presets and scenario generation (`ris-uav-scenario`).
pub use ris_uav_scenario as scenario;
/// Means and 95 % intervals over scenarios and training seeds (`ris-uav-stats`).
pub use ris_uav_stats as stats;

/// The handful of types most programs need.
pub mod prelude {
    pub use ris_uav_channel::{
        Channel, ChannelBatch, ChannelParams, Complex64, DeviceRisChannels, Point3,
    };
    pub use ris_uav_energy::{PropulsionConfig, PropulsionModel};
    pub use ris_uav_env::{
        EnvConfig, EpisodeMetrics, Move, PhaseMethod, Policy, RisUavEnv, UavAction, run_episode,
    };
    pub use ris_uav_phase::{Bcd, Codebook, ExactSingleUser, ProblemRef, Solver};
    pub use ris_uav_plan::{
        GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound,
    };
    pub use ris_uav_rl::{Environment, VecEnv};
    pub use ris_uav_scenario::{Scenario, ScenarioConfig};

    /// The seeded generator the workspace uses everywhere, and its seeding trait.
    pub use rand::SeedableRng;
    pub use rand_chacha::ChaCha8Rng;
}

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
