//! [`SweepMethod`]: what a sweep plays. The built-in [`Method`](crate::Method)s implement
//! it, and so can a method of another crate, which then enters a sweep
//! ([`SweepExperiment::with_methods`](crate::SweepExperiment::with_methods))
//! and its files and figures exactly as a built-in one does.

use ris_uav_env::{EpisodeMetrics, PhaseMethod, Policy, RisUavEnv, UavAction, run_episode};
use ris_uav_plan::PlannerConfig;
use ris_uav_ppo::Agent;
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::plot::LineStyle;
use crate::record::MethodName;
use crate::{ExperimentError, TrainingConfig};

/// A method as a sweep's results describe it: its name in records, how
/// plots draw it, the environment's phase method while it plays and the PPO
/// agent it plays, if any. Kept in a result beside its records, so that
/// figures and merges of results read back from files need no code of the
/// method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSpec {
    /// The name in records and files: 1 to 64 ASCII letters, digits, `-`,
    /// `_` or `.` (it goes into CSV cells unquoted), no built-in method's.
    pub name: MethodName,
    /// The legend label of the plots (not empty).
    pub label: String,
    /// How the environment sets the RIS phases while the method plays.
    pub phases: PhaseMethod,
    /// The PPO agent the method plays, trained by the sweep once per
    /// training seed and point (`None`: no training, one arm).
    pub agent: Option<AgentKind>,
    /// Whether every metric of an episode is meaningful (a method that only
    /// bounds the served devices says `false` and is left out of Fig. 8).
    pub every_metric: bool,
    /// The line's style in plots.
    pub style: LineStyle,
    /// The line's colour, an index into the palette of
    /// [`plot`](crate::plot) (taken modulo its length).
    pub color: usize,
}

impl MethodSpec {
    /// A method named `name` with the legend label `label`: BCD phases, no
    /// training, every metric, a solid grey line (a look no built-in method
    /// has).
    pub fn new(name: impl Into<MethodName>, label: impl Into<String>) -> MethodSpec {
        MethodSpec {
            name: name.into(),
            label: label.into(),
            phases: PhaseMethod::Bcd,
            agent: None,
            every_metric: true,
            style: LineStyle::Solid,
            color: 8,
        }
    }

    /// Whether the sweep trains agents for the method (one arm per training
    /// seed).
    pub fn is_trained(&self) -> bool {
        self.agent.is_some()
    }

    /// Checks the name and the label.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] naming `method.name` or `method.label`
    /// and the bad value.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let name = self.name.as_str();
        let fits = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
        if name.is_empty() || name.len() > 64 || !name.chars().all(fits) {
            return Err(ExperimentError::Invalid {
                field: "method.name",
                value: format!("{name:?}"),
                expected: "1 to 64 ASCII letters, digits, '-', '_' or '.'",
            });
        }
        if self.label.trim().is_empty() || self.label.contains(['\n', '\r']) {
            return Err(ExperimentError::Invalid {
                field: "method.label",
                value: format!("{:?}", self.label),
                expected: "a label on one line, not empty",
            });
        }
        Ok(())
    }
}

/// The kind of PPO agent a trained method plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum AgentKind {
    /// An agent of the paper's MDP ([`train_agent`](crate::train_agent)),
    /// trained in the world [`TrainingConfig::agent_world`] gives for the
    /// point and the method's phase method.
    Paper,
    /// The learned controller
    /// ([`train_controller_agent`](crate::train_controller_agent)), trained
    /// on the point's world.
    Controller,
    /// The multi-UAV controller, one policy shared by the UAVs
    /// ([`train_fleet_agent`](crate::train_fleet_agent)), trained in the
    /// world [`fleet_training_world`](crate::fleet_training_world) gives for
    /// the point, with the sweep's objective.
    Fleet,
}

/// A trained agent a sweep hands to a trained method's player (its own
/// copy).
#[derive(Debug)]
pub enum SweepAgent {
    /// Acts in the paper's MDP ([`AgentKind::Paper`]).
    Paper(Agent<UavAction>),
    /// Acts in the trajectory formulation ([`AgentKind::Controller`]).
    Controller(Agent<usize>),
    /// Moves each UAV of a fleet from its own row ([`AgentKind::Fleet`]).
    Fleet(Agent<usize>),
}

impl SweepAgent {
    /// A copy with its own network.
    pub(crate) fn try_clone(&self) -> Result<SweepAgent, ExperimentError> {
        Ok(match self {
            SweepAgent::Paper(a) => SweepAgent::Paper(a.try_clone()?),
            SweepAgent::Controller(a) => SweepAgent::Controller(a.try_clone()?),
            SweepAgent::Fleet(a) => SweepAgent::Fleet(a.try_clone()?),
        })
    }
}

/// The sweep point a player plays at.
#[derive(Debug, Clone, Copy)]
pub struct SweepPoint<'a> {
    /// The swept parameter's value.
    pub value: f64,
    /// The point's world.
    pub config: &'a ScenarioConfig,
    /// How the sweep's agents are trained (the controller's trajectory view
    /// is in `training.controller.trajectory`).
    pub training: &'a TrainingConfig,
    /// The planner's budget of the sweep.
    pub planner: &'a PlannerConfig,
}

/// Plays a method's episodes on one point's environment, one test scenario
/// after another. Every [`Policy`] is a player (one [`run_episode`] per
/// scenario).
pub trait Player {
    /// Plays the test scenario `seed` on `env` (reset it first) and returns
    /// the episode's metrics.
    ///
    /// # Errors
    /// Whatever the environment or the method reports.
    fn play(&mut self, env: &mut RisUavEnv, seed: u64) -> Result<EpisodeMetrics, ExperimentError>;
}

impl<P: Policy> Player for P {
    fn play(&mut self, env: &mut RisUavEnv, seed: u64) -> Result<EpisodeMetrics, ExperimentError> {
        Ok(run_episode(env, self, seed)?)
    }
}

/// A method a sweep can play: what its records and plots call it
/// ([`spec`](Self::spec)) and a [`Player`] per work unit (up to 8
/// consecutive test scenarios of one point). The built-in
/// [`Method`](crate::Method)s are
/// sweep methods; a method of another crate enters a sweep through
/// [`SweepExperiment::with_methods`](crate::SweepExperiment::with_methods)
/// and is recorded, summarised (mean and 95 % interval per point), merged
/// and drawn exactly like them.
///
/// A player must be a pure function of the point and the test seed (and the
/// agent): that is what makes a sweep's result independent of the thread
/// count and of sharding.
///
/// ```
/// use ris_uav_env::{EnvError, Move, Policy, RisUavEnv, UavAction};
/// use ris_uav_experiments::{
///     ExperimentError, Method, MethodSpec, Player, Runner, SeedRange, SweepAgent,
///     SweepExperiment, SweepFigure, SweepMethod, SweepPoint, TrainingConfig, summarise,
/// };
/// use ris_uav_scenario::SweepSpec;
///
/// /// Hovers where it starts and lets the first device that can send do so.
/// struct HoverFirst;
///
/// impl Policy for HoverFirst {
///     fn name(&self) -> &str {
///         "hover-first"
///     }
///     fn reset(&mut self, _seed: u64) {}
///     fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
///         let next = env.slot() + 1;
///         let first = (0..env.scenario().devices.len()).find(|&i| env.can_send(i, next));
///         Ok(UavAction::new(Move::Hover, first.into_iter().collect()))
///     }
/// }
///
/// /// The policy as a sweep method: no training, BCD phases.
/// struct HoverFirstBcd;
///
/// impl SweepMethod for HoverFirstBcd {
///     fn spec(&self) -> MethodSpec {
///         MethodSpec::new("hover-first-bcd", "Hover, first sender + BCD")
///     }
///
///     fn player(
///         &self,
///         _point: &SweepPoint<'_>,
///         _agent: Option<SweepAgent>,
///     ) -> Result<Box<dyn Player + '_>, ExperimentError> {
///         Ok(Box::new(HoverFirst))
///     }
/// }
///
/// let mut sweep = SweepSpec::preset("fig5")?;
/// sweep.values = vec![0.0, 100.0];
/// let experiment = SweepExperiment {
///     sweep,
///     methods: vec![Method::StationaryBcd],
///     test_seeds: SeedRange { first: 1_000_000, count: 2 },
///     training: TrainingConfig::quick(),
///     planner: ris_uav_plan::PlannerConfig::fast(),
///     objective: ris_uav_env::ObjectiveKind::Served,
/// };
/// let runner = Runner { threads: 2, quiet: true };
/// let result = experiment.with_methods(&[&HoverFirstBcd]).run(None, &runner)?;
/// // 2 methods x 2 points x 2 scenarios; the user's rows after the built-in's.
/// assert_eq!(result.records.len(), 8);
/// assert!(result.to_csv().lines().any(|l| l.starts_with("hover-first-bcd,,100,")));
/// // Summarised like every method: a mean and a 95 % interval per point.
/// let rows = summarise(&result, SweepFigure::Fig5);
/// assert_eq!(rows.iter().filter(|r| r.method == "hover-first-bcd").count(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// A trained method names the agent it plays in its spec
/// ([`MethodSpec::agent`]); the sweep trains one per training seed and point
/// (sharing it with every method that needs the same one) and hands each
/// player its own copy.
pub trait SweepMethod: Sync {
    /// The method's name, looks, phase method and agent. A sweep asks once.
    fn spec(&self) -> MethodSpec;

    /// The player of one work unit at `point`; `agent` is the trained agent
    /// of the spec's [`agent`](MethodSpec::agent) kind for this point and
    /// training seed (`None` for a method without training).
    ///
    /// # Errors
    /// When the method cannot play at this point (a bad config, a missing
    /// agent).
    fn player(
        &self,
        point: &SweepPoint<'_>,
        agent: Option<SweepAgent>,
    ) -> Result<Box<dyn Player + '_>, ExperimentError>;
}
