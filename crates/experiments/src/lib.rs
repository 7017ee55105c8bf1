//! Reproduction of the paper's numerical results (Figs. 3-8): seeded Monte
//! Carlo sweeps of every method over the figures' parameters, sharded or not,
//! written as CSV and JSON with the config that produced them, and drawn as SVG and PNG.
//!
//! ```
//! use ris_uav_experiments::{Method, Runner, SweepExperiment, SweepFigure, SeedRange, TrainingConfig};
//! use ris_uav_scenario::SweepSpec;
//!
//! // Fig. 5's sweep (M = 0..100) with two baselines on 2 test scenarios.
//! let mut sweep = SweepSpec::preset("fig5")?;
//! sweep.values = vec![0.0, 100.0];
//! let experiment = SweepExperiment {
//!     sweep,
//!     methods: vec![Method::GreedyDeadlineBcd, Method::StationaryBcd],
//!     test_seeds: SeedRange { first: 1_000_000, count: 2 },
//!     training: TrainingConfig::quick(),
//!     planner: ris_uav_plan::PlannerConfig::fast(),
//!     objective: ris_uav_env::ObjectiveKind::Served,
//! };
//! let runner = Runner { threads: 2, quiet: true };
//! let result = experiment.run(None, &runner)?;
//! assert_eq!(result.records.len(), 2 * 2 * 2);
//! // Same seeds, any thread count: the same numbers.
//! let again = experiment.run(None, &Runner { threads: 1, quiet: true })?;
//! assert_eq!(result.to_csv(), again.to_csv());
//! let dir = std::env::temp_dir().join(format!("ris-uav-doc-{}", std::process::id()));
//! result.write(&dir)?;
//! ris_uav_experiments::write_sweep_figure(&result, SweepFigure::Fig5, &dir)?;
//! assert!(dir.join("fig5.svg").exists() && dir.join("fig5.png").exists());
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`SweepExperiment`] (Figs. 5-8): [`Method`]s × sweep points × test seeds
//!   ([`SeedRange`]) → [`EpisodeRecord`]s; [`SweepResult::merge`] combines
//!   [`Shard`]s into exactly the unsharded result.
//! - Your own method: implement [`SweepMethod`] (a [`MethodSpec`] and a
//!   [`Player`], which any `ris_uav_env::Policy` is) and add it with
//!   [`SweepExperiment::with_methods`]; its records, intervals, figures and
//!   shards are those of a built-in method, which goes through the same trait.
//! - Fig. 3: the training curves of the M sweep's agents at the base point
//!   ([`TrainingCurve`], [`write_convergence_figure`]).
//! - [`TrajectoryExperiment`] (Fig. 4): one scenario without RIS and with
//!   `M = 50`, the UAV path and the served devices.
//! - [`write_claims`]: `claims.md`, the paper's six claims beside our numbers
//!   and their intervals, for every regime.
//! - [`reproduce`] and [`merge_dirs`]: the `ris-uav reproduce` / `merge`
//!   commands' library side, with the [`Profile`]s `quick` and `full`.
//! - The paper's future work ([`reproduce_future`], [`FutureProfile`],
//!   [`merge_future_dirs`]): sweeps of the number of UAVs
//!   ([`SweepParameter::FleetUavs`](ris_uav_scenario::SweepParameter)) with
//!   and without the RIS, of `M` under the AoI objective
//!   ([`SweepExperiment::objective`]), of the minimum separation, with the
//!   multi-UAV controller ([`Method::MarlBcdOurs`]), a 3-UAV trajectory
//!   ([`FleetTrajectoryExperiment`]) and [`write_findings`]' `findings.md`.
//! - DRL agents: one PPO network per sweep point and training seed
//!   ([`TrainingConfig`] says why); figures show the mean over training seeds ×
//!   test scenarios with a 95 % confidence interval ([`PointSummary`]).
//!
//! [docs/reproduction.md](https://github.com/ris-uav/ris-uav/blob/main/docs/reproduction.md) reports the results
//! against the paper's claims.

mod agents;
mod builtin;
mod claims;
mod convergence;
mod error;
mod figures;
mod findings;
mod fleet_trajectory;
mod future;
pub mod io;
mod method;
pub mod plot;
mod progress;
mod record;
mod reproduce;
mod runner;
mod shard;
mod spec;
mod sweep;
mod training;
mod trajectory;

pub use agents::AgentCache;
pub use claims::{CLAIMS_MD, write_claims};
pub use convergence::{
    Curve, TRAINING_CSV, base_value, curve, redraw_convergence_figure, write_convergence_figure,
};
pub use error::ExperimentError;
pub use figures::{
    PointSummary, SeedMean, SweepFigure, redraw_sweep_figure, seed_means, summarise,
    write_pair_figure, write_sweep_figure,
};
pub use findings::{FINDINGS_MD, write_findings};
pub use fleet_trajectory::{
    ClosestApproach, FLEET_TRAJECTORY_JSON, FleetDevice, FleetTrajectoryExperiment,
    FleetTrajectoryResult,
};
pub use future::{FUTURE_DIRS, FutureProfile, is_future_dir, merge_future_dirs, reproduce_future};
pub use method::Method;
pub use progress::Progress;
pub use record::{CURVE_METHODS, EpisodeRecord, MethodName, TrainingCurve, TrainingRow};
pub use reproduce::{Figure, PROGRESS_DIR, Profile, REGIMES, merge_dirs, reproduce};
pub use runner::Runner;
pub use shard::{Shard, selected};
pub use spec::{AgentKind, MethodSpec, Player, SweepAgent, SweepMethod, SweepPoint};
pub use sweep::{
    Arm, Cell, EPISODES_CSV, EPISODES_CSV_HEADER, EPISODES_JSON, FLEET_CSV_COLUMNS, MAX_CELLS,
    SeedRange, Sweep, SweepExperiment, SweepResult, TEST_SEED_BASE,
};
pub use training::{
    FleetTraining, MAX_TRAINING_SEEDS, TrainedAgent, TrainingConfig, fleet_training_world,
    train_agent, train_controller_agent, train_fleet_agent,
};
pub use trajectory::{Panel, TrajectoryExperiment, TrajectoryResult};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
