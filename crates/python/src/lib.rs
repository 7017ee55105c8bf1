//! ris-uav for Python: the native module `ris_uav._ris_uav` under the Python
//! package `ris_uav` (PyPI `ris-uav`), built by maturin.
//!
//! The Python package (`python/ris_uav`) makes a true `gymnasium.Env`
//! (`ris_uav.RisUavEnv`, registered as `RisUav-v0`) and a Gymnasium
//! `VectorEnv` (`ris_uav.VecRisUavEnv`) over the classes of this module, and
//! wraps the baselines, the planner, the phase solvers, the channel and the
//! propulsion model for numpy. docs/python.md is the guide.
//!
//! This crate holds only the bindings; the physics, the MDP and the solvers
//! are the library crates' (`ris-uav-env`, `-phase`, `-channel`, `-energy`,
//! `-scenario`), and nothing here links libtorch.
//!
//! - `Env`: one environment (the paper's MDP, or the trajectory formulation),
//!   observations as `float32` arrays, infos as dicts, `render()` as an RGB
//!   array drawn with plotters.
//! - `Fleet`: a fleet of UAVs as agents choosing their moves, the core of
//!   `ris_uav.parallel_env` (PettingZoo's parallel API).
//! - `VecEnv`: `n` environments of `ris_uav_rl::VecEnv` stepped in one call
//!   on worker threads with the interpreter detached, numpy arrays in and out,
//!   same-step autoreset.
//! - `Policy`: `GreedyDeadline`, `Stationary`, `RandomWalk` and the planner;
//!   `served_upper_bound`, the bound on served devices.
//! - `phase_solve`, `phase_objective`, `channel_coefficients`, `energy_power`.
//!
//! Errors of the library crates become `ValueError` with their messages;
//! panics are caught and become `RuntimeError` (none crosses into Python).

mod config;
mod convert;
mod core;
mod env;
mod error;
mod fleet;
mod policy;
mod render;
mod solvers;
mod vector;

use pyo3::prelude::*;

/// The seed of episode `episode` of environment `env` in a vector
/// environment seeded `seed` (what `VecRisUavEnv` resets environment `env`
/// with at its `episode`-th episode).
#[pyfunction]
fn episode_seed(seed: u64, env: usize, episode: u64) -> u64 {
    ris_uav_rl::episode_seed(seed, env, episode)
}

/// The scenario presets as `(name, description)` pairs.
#[pyfunction]
fn presets() -> Vec<(&'static str, &'static str)> {
    ris_uav_scenario::scenario_presets().collect()
}

/// The SIMD kernel BCD runs on this machine.
#[pyfunction]
fn simd_kernel() -> &'static str {
    ris_uav_phase::simd_kernel()
}

/// The native core of the `ris_uav` package (use the package, not this module).
#[pymodule]
#[pyo3(name = "_ris_uav")]
mod ris_uav_native {
    #[pymodule_export]
    use super::env::{NativeEnv, resolve_config, resolve_env_config};
    #[pymodule_export]
    use super::fleet::NativeFleet;
    #[pymodule_export]
    use super::policy::{NativePolicy, served_upper_bound};
    #[pymodule_export]
    use super::solvers::{channel_coefficients, energy_power, phase_objective, phase_solve};
    #[pymodule_export]
    use super::vector::NativeVecEnv;
    #[pymodule_export]
    use super::{episode_seed, presets, simd_kernel};
}
