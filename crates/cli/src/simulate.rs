//! `ris-uav simulate`: episodes of a baseline policy and their metrics.

use ris_uav::env::{
    EnvConfig, EpisodeMetrics, GreedyDeadline, PhaseMethod, Policy, RandomWalk, RisUavEnv,
    SlotRecord, Stationary, run_episode,
};
use serde::Serialize;

use crate::args::{ConfigSource, Error, Format, Seeds, parse_seeds};
use crate::output::print_rows;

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
    /// The name of an environment method.
    pub fn from_method(method: PhaseMethod) -> Self {
        match method {
            PhaseMethod::Bcd => PhasesName::Bcd,
            PhaseMethod::Random => PhasesName::Random,
            PhaseMethod::NoRis => PhasesName::None,
            PhaseMethod::ExactSingleUser => PhasesName::Exact,
            PhaseMethod::QuantisedAlignment => PhasesName::Quantised,
        }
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
    /// Scenario seeds: N, A..B (B excluded) or A,B,C.
    #[arg(long, value_parser = parse_seeds, default_value = "0..10")]
    seeds: Seeds,
    /// Include each episode's per-slot trace (JSON output only).
    #[arg(long)]
    trace: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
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
    /// Per-slot trace, with `--trace`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace: Option<Vec<SlotRecord>>,
}

/// Plays the episodes and prints one row per seed.
pub fn run(args: &Args) -> Result<(), Error> {
    if args.trace && args.format != Format::Json {
        return Err("--trace needs --format json".into());
    }
    let config = args.source.load()?;
    let m = config.ris.elements as usize;
    let env_config = EnvConfig {
        phases: args.phases.method(),
        record_trace: args.trace,
        ..Default::default()
    };
    let mut env = RisUavEnv::new(config, env_config)?;
    let mut policy: Box<dyn Policy> = match args.policy {
        PolicyName::RandomWalk => Box::new(RandomWalk::new(m)?),
        PolicyName::Stationary => Box::new(Stationary::new(m)?),
        PolicyName::Greedy => Box::new(GreedyDeadline::new(m)?),
    };
    let seeds = &args.seeds.0;
    let mut rows = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        let metrics = run_episode(&mut env, policy.as_mut(), seed)?;
        rows.push(Row {
            seed,
            policy: policy.name().to_string(),
            phases: args.phases,
            metrics,
            trace: args.trace.then(|| env.trace().to_vec()),
        });
    }
    print_rows(&rows, args.format)
}
