//! `ris_uav._ris_uav.Policy`: the baselines and the planner, acting on an
//! `Env` or playing whole episodes with the interpreter detached.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{pyclass, pymethods};
use ris_uav_env::{EpisodeMetrics, Policy, UavAction};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use ris_uav_rl::Environment;

use crate::convert::metrics_dict;
use crate::core::{CoreAction, CoreEnv, Encoding};
use crate::env::NativeEnv;
use crate::error::{Failure, guard, invalid};

/// Which policy, before it is built for an environment's `M`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    GreedyDeadline,
    Stationary,
    RandomWalk,
    Planner(PlannerConfig),
}

/// A built policy.
#[derive(Debug, Clone)]
enum Built {
    GreedyDeadline(GreedyDeadline),
    Stationary(Stationary),
    RandomWalk(Box<RandomWalk>),
    Planner(Box<Planner>),
}

impl Built {
    fn policy(&mut self) -> &mut dyn Policy {
        match self {
            Built::GreedyDeadline(p) => p,
            Built::Stationary(p) => p,
            Built::RandomWalk(p) => p.as_mut(),
            Built::Planner(p) => p.as_mut(),
        }
    }
}

/// A baseline policy (`greedy_deadline`, `stationary`, `random_walk`) or the
/// full-information planner (`planner`).
#[pyclass(module = "ris_uav._ris_uav", name = "Policy")]
pub struct NativePolicy {
    kind: Kind,
    /// The policy, built on first use.
    built: Option<Built>,
    seed: u64,
}

impl NativePolicy {
    /// The policy, built on first use.
    fn built(&mut self) -> Result<&mut dyn Policy, Failure> {
        if self.built.is_none() {
            let b = match self.kind {
                Kind::GreedyDeadline => Built::GreedyDeadline(GreedyDeadline::new()),
                Kind::Stationary => Built::Stationary(Stationary::new()),
                Kind::RandomWalk => Built::RandomWalk(Box::new(RandomWalk::new())),
                Kind::Planner(c) => Built::Planner(Box::new(Planner::new(c).map_err(invalid)?)),
            };
            self.built = Some(b);
            self.policy_reset();
        }
        match &mut self.built {
            Some(b) => Ok(b.policy()),
            None => Err(Failure::Panic("policy not built".into())),
        }
    }

    fn policy_reset(&mut self) {
        let seed = self.seed;
        if let Some(b) = &mut self.built {
            b.policy().reset(seed);
        }
    }
}

/// Plays one episode of `policy` on `env` from `seed`, as the library's
/// `run_episode` does (the environment and the policy reset with the same
/// seed, then one action per slot), recording the UAV's path. In the
/// trajectory formulation the policy chooses the moves and the formulation's
/// rule the schedule.
fn play(
    env: &mut CoreEnv,
    policy: &mut dyn Policy,
    seed: u64,
    obs: &mut [f32],
    path: &mut Vec<[f64; 2]>,
) -> Result<EpisodeMetrics, Failure> {
    env.reset(seed, obs).map_err(invalid)?;
    policy.reset(seed);
    path.clear();
    let at = |env: &CoreEnv| {
        let p = env.inner().position();
        [p.x, p.y]
    };
    path.push(at(env));
    while env.inner().is_running() {
        let action = policy.act(env.inner()).map_err(invalid)?;
        let action = match env {
            CoreEnv::Paper(_) => CoreAction::Paper(action),
            CoreEnv::Trajectory(_) => CoreAction::Move(action.movement.index()),
        };
        env.step(&action, obs).map_err(invalid)?;
        path.push(at(env));
    }
    Ok(env.inner().metrics())
}

#[pymethods]
impl NativePolicy {
    /// A policy of `kind` (`"greedy_deadline"`, `"stationary"`,
    /// `"random_walk"` or `"planner"`). The planner takes a `budget`
    /// (`"fast"` or `"strong"`) and optional overrides of its
    /// `beam_width`, `replan_every_slots` and `dual_iterations`.
    #[new]
    #[pyo3(signature = (kind, budget="fast", beam_width=None, replan_every_slots=None, dual_iterations=None))]
    fn new(
        kind: &str,
        budget: &str,
        beam_width: Option<u32>,
        replan_every_slots: Option<u32>,
        dual_iterations: Option<u32>,
    ) -> PyResult<Self> {
        let kind = match kind {
            "greedy_deadline" => Kind::GreedyDeadline,
            "stationary" => Kind::Stationary,
            "random_walk" => Kind::RandomWalk,
            "planner" => {
                let mut c = PlannerConfig::preset(budget).map_err(|_| {
                    Failure::Invalid(format!(
                        "`budget` = {budget:?}: expected \"fast\" or \"strong\""
                    ))
                })?;
                if let Some(b) = beam_width {
                    c.beam_width = b;
                }
                if let Some(r) = replan_every_slots {
                    c.replan_every_slots = r;
                }
                if let Some(d) = dual_iterations {
                    c.dual_iterations = d;
                }
                c.validate().map_err(invalid)?;
                Kind::Planner(c)
            }
            other => {
                return Err(Failure::Invalid(format!(
                    "`kind` = {other:?}: expected \"greedy_deadline\", \"stationary\", \
                     \"random_walk\" or \"planner\""
                ))
                .into());
            }
        };
        Ok(NativePolicy {
            kind,
            built: None,
            seed: 0,
        })
    }

    /// The policy's name in reports.
    #[getter]
    fn name(&self) -> &'static str {
        match self.kind {
            Kind::GreedyDeadline => "greedy-deadline",
            Kind::Stationary => "stationary",
            Kind::RandomWalk => "random-walk",
            Kind::Planner(_) => "planner",
        }
    }

    /// Prepares for a new episode; `seed` drives the random walk's moves.
    fn reset(&mut self, seed: u64) {
        self.seed = seed;
        self.policy_reset();
    }

    /// The action for `env`'s next slot, as a flat array in `env`'s encoding:
    /// `[move, device per channel..]` (unused channels hold `I`) or `[move]`.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        env: PyRef<'_, NativeEnv>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let inner = env.env.inner();
        if !inner.is_running() {
            return Err(Failure::Invalid(
                "the episode is over (or was never started): call reset first".into(),
            )
            .into());
        }
        let action: UavAction = guard(|| self.built()?.act(inner).map_err(invalid))?;
        let flat = match env.spec.encoding {
            Encoding::Trajectory => vec![action.movement.index() as i64],
            Encoding::MultiDiscrete | Encoding::Dict => {
                let devices = inner.scenario().devices.len() as i64;
                let channels = inner.scenario().config.radio.channels as usize;
                let mut flat = Vec::with_capacity(1 + channels);
                flat.push(action.movement.index() as i64);
                flat.extend(action.schedule.iter().map(|&d| d as i64));
                flat.resize(1 + channels, devices);
                flat
            }
        };
        Ok(PyArray1::from_vec(py, flat))
    }

    /// Resets `env` with `seed` and plays one whole episode on it (the
    /// interpreter detached); returns the episode's metrics.
    fn run_episode<'py>(
        &mut self,
        py: Python<'py>,
        mut env: PyRefMut<'_, NativeEnv>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.seed = seed;
        let env = &mut *env;
        let (core, obs, path) = (&mut env.env, &mut env.obs, &mut env.path);
        let metrics = py.detach(|| {
            guard(|| {
                let policy = self.built()?;
                play(core, policy, seed, obs, path)
            })
        })?;
        metrics_dict(py, &metrics)
    }
}

/// The upper bound on the devices any policy serves in `env`'s current
/// scenario (`ris_uav_plan::upper_bound`), with the interpreter detached:
/// `served`, `dual` (the smallest Lagrangian value found) and
/// `servable_alone`.
#[pyfunction]
pub(crate) fn served_upper_bound<'py>(
    py: Python<'py>,
    env: PyRef<'_, NativeEnv>,
) -> PyResult<Bound<'py, PyDict>> {
    let inner = env.env.inner();
    let bound = py.detach(|| guard(|| upper_bound(inner).map_err(invalid)))?;
    let d = PyDict::new(py);
    d.set_item("served", bound.served)?;
    d.set_item("dual", bound.dual)?;
    d.set_item("servable_alone", bound.servable_alone)?;
    Ok(d)
}
