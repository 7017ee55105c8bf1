//! `ris-uav simulate`: episodes of a baseline policy or the planner and their
//! metrics, optionally against the planner and the upper bound.

use ris_uav_env::{
    EnvConfig, EpisodeMetrics, FleetMetrics, PhaseMethod, Policy, RisUavEnv, SlotRecord,
    run_episode,
};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use serde::Serialize;

use crate::args::{ConfigSource, Error, Format, Seeds, WorldArgs, parse_seeds};
use crate::output::print_rows_and_summary;

/// A baseline policy by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PolicyName {
    /// The paper's random-walk UAV, channels to the best rates.
    RandomWalk,
    /// The paper's stationary UAV at the centre, channels to the best rates.
    Stationary,
    /// Earliest deadline first with travel (ours).
    Greedy,
    /// The full-information beam-search planner (ours; `--planner-budget`).
    Planner,
}

/// The planner's search budget by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlannerBudget {
    /// Beam of 10 states: about 0.1 s per paper-preset episode.
    Fast,
    /// Beam of 150 states: about 0.7 s per paper-preset episode.
    Strong,
}

impl PlannerBudget {
    fn config(self) -> PlannerConfig {
        match self {
            PlannerBudget::Fast => PlannerConfig::fast(),
            PlannerBudget::Strong => PlannerConfig::strong(),
        }
    }
}

/// A phase method by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PhasesName {
    /// BCD, Algorithm 2 (the paper's).
    Bcd,
    /// Random phases each slot (the paper's "Random Theta").
    Random,
    /// The RIS ignored (the paper's "without RIS").
    None,
    /// Exact optimum when one device sends, else BCD.
    Exact,
    /// Continuous alignment to the strongest sender, rounded.
    Quantised,
}

impl PhasesName {
    /// The name of an environment method (`None` for a method this command
    /// line has no name for).
    pub fn from_method(method: PhaseMethod) -> Option<Self> {
        Some(match method {
            PhaseMethod::Bcd => PhasesName::Bcd,
            PhaseMethod::Random => PhasesName::Random,
            PhaseMethod::NoRis => PhasesName::None,
            PhaseMethod::ExactSingleUser => PhasesName::Exact,
            PhaseMethod::QuantisedAlignment => PhasesName::Quantised,
            _ => return None,
        })
    }

    /// The environment's method.
    pub fn method(self) -> PhaseMethod {
        match self {
            PhasesName::Bcd => PhaseMethod::Bcd,
            PhasesName::Random => PhaseMethod::Random,
            PhasesName::None => PhaseMethod::NoRis,
            PhasesName::Exact => PhaseMethod::ExactSingleUser,
            PhasesName::Quantised => PhaseMethod::QuantisedAlignment,
        }
    }
}

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    source: ConfigSource,
    /// The UAV policy.
    #[arg(long, value_enum, default_value = "greedy")]
    policy: PolicyName,
    /// How the RIS phases are set each slot.
    #[arg(long, value_enum, default_value = "bcd")]
    phases: PhasesName,
    #[command(flatten)]
    world: WorldArgs,
    /// Scenario seeds: N, A..B (B excluded) or A,B,C.
    #[arg(long, value_parser = parse_seeds, default_value = "0..10")]
    seeds: Seeds,
    /// Search budget of the planner (`--policy planner` and `--reference`).
    #[arg(long, value_enum, default_value = "strong")]
    planner_budget: PlannerBudget,
    /// Also play the planner and compute the upper bound on each scenario, and
    /// report the policy's served devices as a fraction of both.
    #[arg(long)]
    reference: bool,
    /// Include each episode's per-slot trace (JSON output only).
    #[arg(long)]
    trace: bool,
    /// Output format. A table ends with the summary over the seeds.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// With `--format csv` or `json`: add the summary over the seeds (mean, sd,
    /// 95 % confidence interval of every metric).
    #[arg(long)]
    summary: bool,
}

/// One episode's row.
#[derive(Serialize)]
pub struct Row {
    /// Scenario seed.
    pub seed: u64,
    /// Policy.
    pub policy: String,
    /// Phase method.
    pub phases: PhasesName,
    /// The episode's metrics.
    #[serde(flatten)]
    pub metrics: EpisodeMetrics,
    /// The planner and the bound on the same scenario, with `--reference`.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// With several UAVs: the smallest separation, blocked moves,
    /// violations, contested channels and each UAV's energy.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub fleet: Option<FleetColumns>,
    /// Per-slot trace, with `--trace`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace: Option<Vec<SlotRecord>>,
}

/// A fleet's episode as row columns: `min_separation_m`, `blocked_moves`,
/// `separation_violations`, `contested_channels`, then `energy_j_uav_<u>`
/// for each UAV.
pub struct FleetColumns(
    /// The fleet's metrics of the episode.
    pub FleetMetrics,
);

impl FleetColumns {
    /// The columns of `env`'s episode, for a fleet of several UAVs.
    pub fn of(env: &RisUavEnv) -> Option<Self> {
        (env.uav_count() > 1).then(|| FleetColumns(env.fleet_metrics()))
    }
}

impl Serialize for FleetColumns {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let f = &self.0;
        let mut map = serializer.serialize_map(Some(4 + f.energy_j.len()))?;
        map.serialize_entry("min_separation_m", &f.min_separation_m)?;
        map.serialize_entry("blocked_moves", &f.blocked_moves)?;
        map.serialize_entry("separation_violations", &f.separation_violations)?;
        map.serialize_entry("contested_channels", &f.contested_channels)?;
        for (u, e) in f.energy_j.iter().enumerate() {
            map.serialize_entry(&format!("energy_j_uav_{u}"), e)?;
        }
        map.end()
    }
}

/// Reference levels of one scenario (`--reference`).
#[derive(Serialize)]
pub struct Reference {
    /// Devices the planner serves.
    pub planner_served: u32,
    /// No policy serves more devices than this ([`upper_bound`]).
    pub bound_served: u32,
    /// The policy's served devices over the planner's (empty if the planner serves none).
    pub of_planner: Option<f64>,
    /// The policy's served devices over the bound (empty if the bound is 0).
    pub of_bound: Option<f64>,
}

/// Plays the episodes and prints one row per seed.
pub fn run(args: &Args) -> Result<(), Error> {
    if args.trace && args.format != Format::Json {
        return Err("--trace needs --format json".into());
    }
    let mut config = args.source.load()?;
    let mut env_config = EnvConfig {
        phases: args.phases.method(),
        record_trace: args.trace,
        ..Default::default()
    };
    args.world.apply(&mut config, &mut env_config)?;
    let mut env = RisUavEnv::new(config, env_config)?;
    let mut policy: Box<dyn Policy> = match args.policy {
        PolicyName::RandomWalk => Box::new(RandomWalk::new()),
        PolicyName::Stationary => Box::new(Stationary::new()),
        PolicyName::Greedy => Box::new(GreedyDeadline::new()),
        PolicyName::Planner => Box::new(Planner::new(args.planner_budget.config())?),
    };
    // The planner of `--reference` on its own copy of the world (unless the
    // policy is the planner itself, whose episode is then the reference).
    let mut reference = match (args.reference, args.policy) {
        (true, PolicyName::Planner) | (false, _) => None,
        (true, _) => Some((
            Planner::new(args.planner_budget.config())?,
            RisUavEnv::new(
                env.scenario().config.clone(),
                EnvConfig {
                    record_trace: false,
                    ..env_config
                },
            )?,
        )),
    };
    let seeds = &args.seeds.0;
    let mut rows = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        let metrics = run_episode(&mut env, policy.as_mut(), seed)?;
        let levels = if args.reference {
            let planner_served = match &mut reference {
                Some((planner, world)) => run_episode(world, planner, seed)?.served,
                None => metrics.served,
            };
            let bound_served = upper_bound(&env)?.served;
            let of = |level: u32| (level > 0).then(|| f64::from(metrics.served) / f64::from(level));
            Some(Reference {
                planner_served,
                bound_served,
                of_planner: of(planner_served),
                of_bound: of(bound_served),
            })
        } else {
            None
        };
        rows.push(Row {
            seed,
            policy: policy.name().to_string(),
            phases: args.phases,
            metrics,
            reference: levels,
            fleet: FleetColumns::of(&env),
            trace: args.trace.then(|| env.trace().to_vec()),
        });
    }
    print_rows_and_summary(&rows, args.format, args.summary)
}
