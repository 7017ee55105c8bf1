//! `ris_uav._ris_uav.Env`: one environment, the core of `ris_uav.RisUavEnv`.

use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{intern, pyclass, pymethods};
use ris_uav_rl::Environment;

use crate::config::{env_config, scenario_config};
use crate::convert::{metrics_dict, scenario_dict, slot_info_into, state_dict};
use crate::core::{CoreAction, CoreEnv, EnvSpec};
use crate::error::{Failure, guard, invalid};
use crate::render::render_rgb;

/// What `reset` and `step` hand to Python.
type StepResult<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// One RIS-UAV environment (the paper's MDP or the trajectory formulation),
/// stepped from Python. `ris_uav.RisUavEnv` wraps it as a `gymnasium.Env`.
#[pyclass(module = "ris_uav._ris_uav", name = "Env")]
pub struct NativeEnv {
    pub(crate) spec: EnvSpec,
    pub(crate) env: CoreEnv,
    pub(crate) obs: Vec<f32>,
    mask: Vec<bool>,
    /// The UAV's positions since the episode started (for rendering).
    pub(crate) path: Vec<[f64; 2]>,
}

impl NativeEnv {
    /// An environment of `spec`.
    pub(crate) fn from_spec(spec: EnvSpec) -> Result<Self, Failure> {
        let env = CoreEnv::new(&spec)?;
        Ok(NativeEnv {
            obs: vec![0.0; env.observation_len()],
            mask: vec![false; env.mask_len()],
            path: Vec::new(),
            spec,
            env,
        })
    }

    /// Records the UAV's position after a reset or a step.
    pub(crate) fn track(&mut self, restart: bool) {
        if restart {
            self.path.clear();
        }
        let p = self.env.inner().position();
        self.path.push([p.x, p.y]);
    }

    fn mask_array<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        self.env.action_mask(&mut self.mask).map_err(invalid)?;
        Ok(PyArray1::from_slice(py, &self.mask))
    }

    fn finish_step<'py>(
        &mut self,
        py: Python<'py>,
        action: &CoreAction,
    ) -> PyResult<StepResult<'py>> {
        let (env, obs) = (&mut self.env, &mut self.obs);
        let t = guard(|| env.step(action, obs).map_err(invalid))?;
        self.track(false);
        let info = PyDict::new(py);
        slot_info_into(&info, &t.info.slot)?;
        info.set_item(intern!(py, "action_mask"), self.mask_array(py)?)?;
        if let Some(m) = &t.info.metrics {
            info.set_item(intern!(py, "metrics"), metrics_dict(py, m)?)?;
        }
        Ok((
            PyArray1::from_slice(py, &self.obs),
            t.reward,
            t.terminated,
            t.truncated,
            info,
        ))
    }
}

#[pymethods]
impl NativeEnv {
    /// Builds an environment. `preset` or `toml_path` gives the world
    /// (`"paper"` by default), `config` (JSON text of a dict) is laid over it,
    /// `env_config` (JSON text) sets the MDP's options and `phase` the phase
    /// method; `action_space` is `"multi_discrete"`, `"dict"` or
    /// `"trajectory"`; `observed_devices` sizes the trajectory formulation's
    /// observation.
    #[new]
    #[pyo3(signature = (preset=None, toml_path=None, config=None, env_config="{}", phase=None, action_space="multi_discrete", observed_devices=12))]
    fn new(
        preset: Option<&str>,
        toml_path: Option<&str>,
        config: Option<&str>,
        env_config: &str,
        phase: Option<&str>,
        action_space: &str,
        observed_devices: usize,
    ) -> PyResult<Self> {
        Ok(guard(|| {
            let spec = EnvSpec::new(
                scenario_config(preset, toml_path, config)?,
                crate::config::env_config(env_config, phase)?,
                action_space,
                observed_devices,
            )?;
            NativeEnv::from_spec(spec)
        })?)
    }

    /// Length of the observation.
    #[getter]
    fn observation_len(&self) -> usize {
        self.obs.len()
    }

    /// Number of devices `I`.
    #[getter]
    fn devices(&self) -> usize {
        self.spec.scenario.devices.count as usize
    }

    /// Number of channels `C`.
    #[getter]
    fn channels(&self) -> usize {
        self.spec.scenario.radio.channels as usize
    }

    /// Number of slots `N` of an episode.
    #[getter]
    fn horizon(&self) -> u32 {
        self.spec.scenario.time.horizon_slots
    }

    /// The action encoding: `"multi_discrete"`, `"dict"` or `"trajectory"`.
    #[getter]
    fn action_space(&self) -> &'static str {
        self.spec.encoding.name()
    }

    /// Width of the action mask (devices, or moves for the trajectory
    /// formulation).
    #[getter]
    fn mask_len(&self) -> usize {
        self.mask.len()
    }

    /// The resolved scenario config as JSON text.
    fn config_json(&self) -> String {
        self.spec.scenario.to_json_string()
    }

    /// The environment settings as JSON text.
    fn env_config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.spec.env).map_err(|e| invalid(e).into())
    }

    /// Starts an episode drawn with `seed`; returns the first observation and
    /// the reset info (`action_mask`).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let (env, obs) = (&mut self.env, &mut self.obs);
        guard(|| env.reset(seed, obs).map_err(invalid))?;
        self.track(true);
        let info = PyDict::new(py);
        info.set_item(intern!(py, "action_mask"), self.mask_array(py)?)?;
        Ok((PyArray1::from_slice(py, &self.obs), info))
    }

    /// Plays the flat action `action` (`[move, device per channel..]` for the
    /// paper's action, `[move]` for the trajectory formulation); returns
    /// `(observation, reward, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<StepResult<'py>> {
        let values = action.as_slice().map_err(invalid)?;
        let action = self.env.decode(self.spec.encoding, values)?;
        self.finish_step(py, &action)
    }

    /// Plays move `movement` (the trajectory formulation's action).
    fn step_move<'py>(&mut self, py: Python<'py>, movement: i64) -> PyResult<StepResult<'py>> {
        let action = self.env.decode(self.spec.encoding, &[movement])?;
        self.finish_step(py, &action)
    }

    /// The current action mask.
    fn action_mask<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        self.mask_array(py)
    }

    /// The current observation.
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs)
    }

    /// The episode's metrics so far.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.env.inner().metrics())
    }

    /// The current episode's world.
    fn scenario<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        scenario_dict(py, self.env.inner())
    }

    /// The episode state (slot, position, bits, completions).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, self.env.inner())
    }

    /// The UAV's positions since the episode started, `(n + 1, 2)` metres.
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let flat: Vec<f64> = self.path.iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([self.path.len(), 2])
    }

    /// The area, the devices and the UAV's path as a `(height, width, 3)`
    /// `uint8` RGB image.
    #[pyo3(signature = (width=480, height=480))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let pixels = guard(|| render_rgb(self.env.inner(), &self.path, width, height))?;
        PyArray1::from_vec(py, pixels).reshape([height as usize, width as usize, 3])
    }
}

/// The merged scenario config of `preset`/`toml_path` and `config` as JSON
/// text (what an environment built with them plays).
#[pyfunction]
#[pyo3(signature = (preset=None, toml_path=None, config=None))]
pub(crate) fn resolve_config(
    preset: Option<&str>,
    toml_path: Option<&str>,
    config: Option<&str>,
) -> PyResult<String> {
    Ok(guard(|| scenario_config(preset, toml_path, config))?.to_json_string())
}

/// Checks an environment-settings document (JSON text) with `phase`; returns
/// the complete settings as JSON text.
#[pyfunction]
#[pyo3(signature = (env_settings="{}", phase=None))]
pub(crate) fn resolve_env_config(env_settings: &str, phase: Option<&str>) -> PyResult<String> {
    let config = guard(|| env_config(env_settings, phase))?;
    serde_json::to_string(&config).map_err(|e| invalid(e).into())
}
