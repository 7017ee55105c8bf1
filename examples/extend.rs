//! Extending the world from your own crate, through the public API only: a
//! channel model, an objective, a phase solver and a policy of our own,
//! played with `run_episode`, compared in a small sweep with 95 %
//! intervals, and the policy flying a fleet of three UAVs.
//! docs/extending.md walks through each seam and gives the Cargo.toml lines
//! a crate of one's own needs (tests/downstream/world builds this file so).
//!
//! Run with `cargo run --release --example extend`.

use num_complex::Complex64;
use ris_uav_channel::{Point3, distance, horizontal_distance};
use ris_uav_env::{
    ChannelModel, EnvConfig, EnvError, EpisodeMetrics, LinkRequest, Move, Objective, PaperChannel,
    Policy, RateCase, RateScheduler, RateScratch, RisUavEnv, SlotDraws, SlotEvents, UavAction,
    WorldView, per_uav, run_episode,
};
use ris_uav_phase::{Codebook, PhaseError, ProblemRef, SolveStats, Solver};
use ris_uav_plan::GreedyDeadline;
use ris_uav_scenario::{Scenario, ScenarioConfig};
use ris_uav_stats::Interval;

/// A channel of our own: the paper's, with the direct link's propagation
/// phase `exp(−j 2π D / λ)` that the paper's real gain leaves out. The
/// coefficients are complex, so the RIS can now add to or cancel the direct
/// path depending on where the UAV is.
#[derive(Debug, Clone, Default)]
struct PhasedDirect {
    paper: PaperChannel,
    wavelength_m: f64,
    devices: Vec<Point3>,
}

impl ChannelModel for PhasedDirect {
    fn name(&self) -> &str {
        "phased-direct"
    }

    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.wavelength_m = scenario.config.channel.wavelength_m;
        self.devices = scenario.device_positions();
        self.paper.prepare(scenario)
    }

    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.paper.fill(request, draws, direct, cascaded)?;
        for (h, &i) in direct.iter_mut().zip(request.devices) {
            let d = distance(request.uav, self.devices[i]);
            *h *= Complex64::from_polar(1.0, -std::f64::consts::TAU * d / self.wavelength_m);
        }
        Ok(())
    }

    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        // Ideally aligned phases reach |h_d| + Σ|a_m| whatever the direct
        // link's phase: the paper's best case holds unchanged.
        self.paper.best_case_bits(request, case, scratch, bits)
    }
}

/// An objective of our own: a device's data is worth more the earlier in
/// its window it completes, `1 − (c_i − T_i − 1) / (F_i − T_i)`.
#[derive(Debug, Clone)]
struct EarlyCompletion;

impl Objective for EarlyCompletion {
    fn name(&self) -> &str {
        "early-completion"
    }

    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        let n = events.slot();
        events
            .completed()
            .map(|i| {
                let d = &events.devices()[i];
                let window = f64::from(d.deadline - d.window_start);
                1.0 - f64::from(n - d.window_start - 1) / window
            })
            .sum()
    }

    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        metrics.total_reward
    }
}

/// A phase solver of our own: every element takes the same codebook level,
/// the best of the `Q` common levels (a cheap, array-wide beam tilt).
#[derive(Debug, Clone)]
struct CommonLevel;

impl Solver for CommonLevel {
    fn name(&self) -> &'static str {
        "common-level"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        let mut best = (f64::NEG_INFINITY, 0);
        for q in 0..codebook.levels() {
            indices.fill(q);
            let value = problem.objective(codebook, indices)?;
            if value > best.0 {
                best = (value, q);
            }
        }
        indices.fill(best.1);
        Ok(SolveStats {
            objective: best.0,
            sweeps: 1,
            evaluations: codebook.levels() as u64,
            converged: true,
        })
    }
}

/// A policy of our own, for any world: fly to the nearest device that is
/// awake and unfinished, and give the channels to the best rates there.
#[derive(Debug, Clone)]
struct NearestAwake {
    scheduler: RateScheduler,
}

impl<W: WorldView + ?Sized> Policy<W> for NearestAwake {
    fn name(&self) -> &str {
        "nearest-awake"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, world: &W) -> Result<UavAction, EnvError> {
        let next = world.slot() + 1;
        let here = world.position();
        let goal = (0..world.scenario().devices.len())
            .filter(|&i| world.can_send(i, next))
            .map(|i| world.scenario().devices[i].position)
            .min_by(|a, b| horizontal_distance(here, *a).total_cmp(&horizontal_distance(here, *b)));
        let movement = goal.map_or(Move::Hover, |g| {
            Move::ALL
                .into_iter()
                .filter_map(|m| world.target_of(m).map(|p| (horizontal_distance(p, g), m)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map_or(Move::Hover, |(_, m)| m)
        });
        let at = world.target_of(movement).unwrap_or(here);
        Ok(UavAction::new(
            movement,
            self.scheduler.schedule(world, at)?,
        ))
    }

    /// A fleet: each UAV in turn, among the devices the UAVs before it left.
    fn act_all(&mut self, world: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        per_uav(world, actions, |_, view| self.act(view))
    }
}

/// Plays one episode with every seam of our own, then the sweep.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The regime where the RIS carries much of the data (docs/reproduction.md).
    let mut config = ScenarioConfig::preset("ris-regime")?;
    config.devices.count = 30;
    config.ris.elements = 32;

    // One world with all four of our pieces plugged in.
    let mut ours = RisUavEnv::new(config.clone(), EnvConfig::default())?
        .with_channel_model(Box::new(PhasedDirect::default()))?
        .with_objective(Box::new(EarlyCompletion))?
        .with_solver(Box::new(CommonLevel))?;
    let mut nearest = NearestAwake {
        scheduler: RateScheduler::new(),
    };
    let metrics = run_episode(&mut ours, &mut nearest, 1)?;
    println!(
        "one episode, {} on {} with common-level phases: {} served, early-completion value {:.2}, mean AoI {:.1} slots",
        Policy::<RisUavEnv>::name(&nearest),
        ours.channel_model().name(),
        metrics.served,
        ours.objective().summary(&metrics),
        metrics.mean_aoi_slots,
    );

    // A small sweep: two policies, two channel models, 20 scenarios each,
    // means with 95 % intervals (Student t over the scenarios).
    println!(
        "\n{:<16} {:<14} {:>8} {:>16}",
        "policy", "channel", "served", "95 % interval"
    );
    for channel in ["paper", "phased-direct"] {
        for policy in ["greedy-deadline", "nearest-awake"] {
            let mut env = RisUavEnv::new(config.clone(), EnvConfig::default())?;
            if channel == "phased-direct" {
                env = env.with_channel_model(Box::new(PhasedDirect::default()))?;
            }
            let mut player: Box<dyn Policy> = match policy {
                "greedy-deadline" => Box::new(GreedyDeadline::new()),
                _ => Box::new(NearestAwake {
                    scheduler: RateScheduler::new(),
                }),
            };
            let served: Vec<f64> = (100..120)
                .map(|seed| {
                    run_episode(&mut env, player.as_mut(), seed).map(|r| f64::from(r.served))
                })
                .collect::<Result<_, _>>()?;
            let ci = Interval::of(&served).ok_or("no episodes")?;
            println!(
                "{policy:<16} {channel:<14} {:>8.2} [{:>6.2}, {:>6.2}]",
                ci.mean, ci.low, ci.high
            );
        }
    }

    // The same policy flies a fleet of three UAVs kept 20 m apart.
    let mut fleet_config = config;
    fleet_config.fleet.uavs = 3;
    fleet_config.fleet.min_separation_m = 20.0;
    let mut fleet = RisUavEnv::new(fleet_config, EnvConfig::default())?
        .with_channel_model(Box::new(PhasedDirect::default()))?;
    let metrics = run_episode(&mut fleet, &mut nearest, 1)?;
    let apart = fleet
        .fleet_metrics()
        .min_separation_m
        .ok_or("a fleet reports it")?;
    println!(
        "\nthree UAVs, nearest-awake: {} served, smallest distance between two UAVs {apart:.1} m",
        metrics.served,
    );
    Ok(())
}
