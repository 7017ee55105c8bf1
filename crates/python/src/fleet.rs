//! `ris_uav._ris_uav.Fleet`: a fleet of UAVs as agents (`ris_uav_env::FleetEnv`),
//! the core of `ris_uav.parallel_env`, PettingZoo's parallel API.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{intern, pyclass, pymethods};
use ris_uav_env::{AgentReward, FleetEnv, FleetEnvConfig, RisUavEnv, TrajectoryConfig};
use ris_uav_rl::Environment;

use crate::config::scenario_config;
use crate::convert::{metrics_dict, slot_info_into};
use crate::error::{Failure, guard, invalid};
use crate::render::render_fleet_rgb;

/// What `reset` and `step` hand to Python besides the reward and flags:
/// every agent's observation `(U, len)` and move mask `(U, 5)`.
type Views<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<i8>>);

/// A fleet of UAVs stepped from Python, one agent per UAV choosing its move.
#[pyclass(module = "ris_uav._ris_uav", name = "Fleet")]
pub struct NativeFleet {
    env: FleetEnv,
    obs: Vec<f32>,
    masks: Vec<bool>,
    /// Every UAV's positions since the episode started (for rendering).
    paths: Vec<Vec<[f64; 2]>>,
}

impl NativeFleet {
    fn views<'py>(&mut self, py: Python<'py>) -> PyResult<Views<'py>> {
        let (u, len) = (self.env.agents(), self.env.observation_len());
        self.env.action_mask(&mut self.masks).map_err(invalid)?;
        let masks: Vec<i8> = self.masks.iter().map(|&m| i8::from(m)).collect();
        Ok((
            PyArray1::from_slice(py, &self.obs).reshape([u, len])?,
            PyArray1::from_vec(py, masks).reshape([u, self.env.choices()])?,
        ))
    }

    fn track(&mut self, restart: bool) {
        let positions = self.env.inner().positions();
        self.paths.resize(positions.len(), Vec::new());
        for (path, p) in self.paths.iter_mut().zip(positions) {
            if restart {
                path.clear();
            }
            path.push([p.x, p.y]);
        }
    }
}

#[pymethods]
impl NativeFleet {
    /// Builds a fleet. `preset` or `toml_path` gives the world, `config`
    /// (JSON text) is laid over it, `uavs` and `min_separation` set the
    /// fleet's size and separation (a new size takes the default spread of
    /// starts), `env_config` (JSON text) the MDP's options and `phase` the
    /// phase method; `observed_devices` sizes each agent's trajectory view
    /// and `agent_reward` (`team`, `own`, `completions`) says what each
    /// agent is rewarded with.
    #[new]
    #[pyo3(signature = (preset=None, toml_path=None, config=None, env_config="{}", phase=None, uavs=None, min_separation=None, observed_devices=12, agent_reward="team"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        preset: Option<&str>,
        toml_path: Option<&str>,
        config: Option<&str>,
        env_config: &str,
        phase: Option<&str>,
        uavs: Option<u32>,
        min_separation: Option<f64>,
        observed_devices: usize,
        agent_reward: &str,
    ) -> PyResult<Self> {
        Ok(guard(|| {
            let mut scenario = scenario_config(preset, toml_path, config)?;
            if let Some(u) = uavs
                && u != scenario.fleet.uavs
            {
                scenario.fleet.uavs = u;
                scenario.fleet.starts.clear();
            }
            if let Some(d) = min_separation {
                scenario.fleet.min_separation_m = d;
            }
            scenario.validate().map_err(invalid)?;
            let settings = crate::config::env_config(env_config, phase)?;
            let world = RisUavEnv::new(scenario, settings).map_err(invalid)?;
            let view = FleetEnvConfig {
                trajectory: TrajectoryConfig { observed_devices },
                reward: AgentReward::from_name(agent_reward).map_err(invalid)?,
                ..FleetEnvConfig::default()
            };
            let env = FleetEnv::new(world, view).map_err(invalid)?;
            Ok::<_, Failure>(NativeFleet {
                obs: vec![0.0; env.agents() * env.observation_len()],
                masks: vec![false; env.agents() * env.choices()],
                paths: Vec::new(),
                env,
            })
        })?)
    }

    /// Number of agents, the UAVs `U`.
    #[getter]
    fn agents(&self) -> usize {
        self.env.agents()
    }

    /// Length of one agent's observation.
    #[getter]
    fn observation_len(&self) -> usize {
        self.env.observation_len()
    }

    /// Length of the global state.
    #[getter]
    fn state_len(&self) -> usize {
        self.env.state_len()
    }

    /// Number of slots `N` of an episode.
    #[getter]
    fn horizon(&self) -> u32 {
        self.env.inner().scenario().config.time.horizon_slots
    }

    /// The resolved scenario config as JSON text.
    fn config_json(&self) -> String {
        self.env.inner().scenario().config.to_json_string()
    }

    /// Starts the episode of `seed`; returns every agent's observation and
    /// move mask.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Views<'py>> {
        let (env, obs) = (&mut self.env, &mut self.obs);
        guard(|| env.reset(seed, obs).map_err(invalid))?;
        self.track(true);
        self.views(py)
    }

    /// Plays every agent's move (`moves[u]`, an index of the 5 moves);
    /// returns `(observations, masks, reward, terminated, truncated, info)`,
    /// the reward shared by the agents.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        moves: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray2<i8>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let values = moves.as_slice().map_err(invalid)?;
        let mut chosen = Vec::with_capacity(values.len());
        for (u, &m) in values.iter().enumerate() {
            let m = usize::try_from(m)
                .ok()
                .filter(|&m| m < self.env.choices())
                .ok_or_else(|| {
                    Failure::Invalid(format!(
                        "`actions` of uav_{u} = {m}: expected a move in 0..5"
                    ))
                })?;
            chosen.push(m);
        }
        let (env, obs) = (&mut self.env, &mut self.obs);
        let t = guard(|| env.step_joint(&chosen, obs).map_err(invalid))?;
        self.track(false);
        let info = PyDict::new(py);
        slot_info_into(&info, &t.info)?;
        info.set_item(intern!(py, "blocked_moves"), t.info.blocked_moves)?;
        info.set_item(
            intern!(py, "separation_violations"),
            t.info.separation_violations,
        )?;
        info.set_item(intern!(py, "contested_channels"), t.info.contested_channels)?;
        let (obs, masks) = self.views(py)?;
        Ok((obs, masks, t.reward, t.terminated, t.truncated, info))
    }

    /// Each agent's own reward of the latest step, or `None` when the
    /// agents share the step's reward (`agent_reward="team"`).
    fn agent_rewards<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let mut own = vec![0.0; self.env.agents()];
        let given = self.env.agent_rewards(&mut own).map_err(invalid)?;
        Ok(given.then(|| PyArray1::from_vec(py, own)))
    }

    /// The global state (the world's observation, for a centralised critic).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let mut state = vec![0.0; self.env.state_len()];
        self.env.state(&mut state).map_err(invalid)?;
        Ok(PyArray1::from_vec(py, state))
    }

    /// The episode's metrics so far, with the fleet's: `min_separation_m`
    /// (`None` for one UAV), `blocked_moves`, `separation_violations`,
    /// `contested_channels` and `uav_energy_j` (a list, one per UAV).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = metrics_dict(py, &self.env.inner().metrics())?;
        let f = self.env.inner().fleet_metrics();
        d.set_item(intern!(py, "min_separation_m"), f.min_separation_m)?;
        d.set_item(intern!(py, "blocked_moves"), f.blocked_moves)?;
        d.set_item(
            intern!(py, "separation_violations"),
            f.separation_violations,
        )?;
        d.set_item(intern!(py, "contested_channels"), f.contested_channels)?;
        d.set_item(intern!(py, "uav_energy_j"), f.energy_j)?;
        Ok(d)
    }

    /// Every UAV's position, `(U, 2)` metres.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .env
            .inner()
            .positions()
            .iter()
            .flat_map(|p| [p.x, p.y])
            .collect();
        PyArray1::from_vec(py, flat).reshape([self.env.agents(), 2])
    }

    /// The area, the devices, every UAV with its path and its separation
    /// circle as a `(height, width, 3)` `uint8` RGB image.
    #[pyo3(signature = (width=480, height=480))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let pixels = guard(|| render_fleet_rgb(self.env.inner(), &self.paths, width, height))?;
        PyArray1::from_vec(py, pixels).reshape([height as usize, width as usize, 3])
    }
}
