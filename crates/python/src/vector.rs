//! `ris_uav._ris_uav.VecEnv`: `n` environments stepped in one call, with the
//! interpreter detached, the core of `ris_uav.VecRisUavEnv`.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{intern, pyclass, pymethods};
use ris_uav_rl::{EnvStep, Environment, VecEnv};

use crate::config::scenario_config;
use crate::convert::{METRICS, is_count, metrics_dict};
use crate::core::{CoreAction, CoreEnv, EnvSpec, StepInfo};
use crate::error::{Failure, guard, invalid};

/// `n` environments in lockstep with same-step autoreset (Rust's `VecEnv`).
#[pyclass(module = "ris_uav._ris_uav", name = "VecEnv")]
pub struct NativeVecEnv {
    spec: EnvSpec,
    proto: CoreEnv,
    vec: Option<VecEnv<CoreEnv>>,
    n: usize,
    threads: usize,
    obs_len: usize,
    mask_len: usize,
    /// Entries of one flat action: `1 + C` (paper) or 1 (trajectory).
    action_len: usize,
    obs: Vec<f32>,
    masks: Vec<bool>,
    out: Vec<EnvStep<StepInfo>>,
    actions: Vec<CoreAction>,
    final_obs: Vec<f32>,
    /// The step's results, kept between steps so that a step allocates none.
    cols: Columns,
}

/// Observations `(n, L)` and action masks `(n, W)`.
type Batch<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<bool>>);

/// Per-step results, filled with the interpreter detached.
#[derive(Default)]
struct Columns {
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    ended: Vec<bool>,
    slot: Vec<i64>,
    served_now: Vec<i64>,
    bits: Vec<f64>,
    wasted_channels: Vec<i64>,
    blocked_move: Vec<bool>,
    phase_objective: Vec<f64>,
    energy_j: Vec<f64>,
    episode_return: Vec<f64>,
    episode_length: Vec<i64>,
    /// `METRICS.len()` columns of `n`, zero where no episode ended.
    metrics: Vec<Vec<f64>>,
    /// `n x mask_len`: the last action mask of the episodes that ended.
    final_mask: Vec<bool>,
}

impl Columns {
    fn new(n: usize, mask_len: usize) -> Self {
        Columns {
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            ended: vec![false; n],
            slot: vec![0; n],
            served_now: vec![0; n],
            bits: vec![0.0; n],
            wasted_channels: vec![0; n],
            blocked_move: vec![false; n],
            phase_objective: vec![0.0; n],
            energy_j: vec![0.0; n],
            episode_return: vec![0.0; n],
            episode_length: vec![0; n],
            metrics: vec![vec![0.0; n]; METRICS.len()],
            final_mask: vec![false; n * mask_len],
        }
    }

    /// Back to the values of [`Columns::new`], keeping the buffers.
    fn clear(&mut self) {
        for column in [
            &mut self.reward,
            &mut self.bits,
            &mut self.phase_objective,
            &mut self.energy_j,
            &mut self.episode_return,
        ] {
            column.fill(0.0);
        }
        for column in [
            &mut self.terminated,
            &mut self.truncated,
            &mut self.ended,
            &mut self.blocked_move,
        ] {
            column.fill(false);
        }
        for column in [
            &mut self.slot,
            &mut self.served_now,
            &mut self.wasted_channels,
            &mut self.episode_length,
        ] {
            column.fill(0);
        }
        for column in &mut self.metrics {
            column.fill(0.0);
        }
        self.final_mask.fill(false);
    }
}

impl NativeVecEnv {
    /// Decodes the flat `[n, action_len]` actions into `self.actions`.
    fn decode(&mut self, values: &[i64]) -> Result<(), Failure> {
        if values.len() != self.n * self.action_len {
            return Err(Failure::Invalid(format!(
                "`actions` has {} entries, expected {} envs x {} = {}",
                values.len(),
                self.n,
                self.action_len,
                self.n * self.action_len
            )));
        }
        self.actions.clear();
        for (i, row) in values.chunks_exact(self.action_len).enumerate() {
            let action = self
                .proto
                .decode(self.spec.encoding, row)
                .map_err(|e| match e {
                    Failure::Invalid(m) => Failure::Invalid(format!("env {i}: {m}")),
                    other => other,
                })?;
            self.actions.push(action);
        }
        Ok(())
    }
}

/// A numpy array of `values`.
fn array<'py, T: numpy::Element + Copy>(py: Python<'py>, values: &[T]) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_slice(py, values)
}

#[pymethods]
impl NativeVecEnv {
    /// `n` environments of one spec (arguments as `Env`), stepped on
    /// `threads` threads.
    #[new]
    #[pyo3(signature = (n, preset=None, toml_path=None, config=None, env_config="{}", phase=None, action_space="multi_discrete", observed_devices=12, threads=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        preset: Option<&str>,
        toml_path: Option<&str>,
        config: Option<&str>,
        env_config: &str,
        phase: Option<&str>,
        action_space: &str,
        observed_devices: usize,
        threads: usize,
    ) -> PyResult<Self> {
        Ok(guard(|| {
            if n == 0 {
                return Err(Failure::Invalid(
                    "`num_envs` = 0: expected at least 1".into(),
                ));
            }
            if threads == 0 {
                return Err(Failure::Invalid(
                    "`threads` = 0: expected at least 1".into(),
                ));
            }
            let spec = EnvSpec::new(
                scenario_config(preset, toml_path, config)?,
                crate::config::env_config(env_config, phase)?,
                action_space,
                observed_devices,
            )?;
            let proto = CoreEnv::new(&spec)?;
            let (obs_len, mask_len) = (proto.observation_len(), proto.mask_len());
            let action_len = proto.action_len();
            Ok(NativeVecEnv {
                vec: None,
                n,
                threads,
                obs_len,
                mask_len,
                action_len,
                obs: vec![0.0; n * obs_len],
                masks: vec![false; n * mask_len],
                out: vec![EnvStep::default(); n],
                actions: Vec::with_capacity(n),
                final_obs: vec![0.0; n * obs_len],
                cols: Columns::new(n, mask_len),
                proto,
                spec,
            })
        })?)
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }

    /// Length of one observation.
    #[getter]
    fn observation_len(&self) -> usize {
        self.obs_len
    }

    /// Width of one action mask.
    #[getter]
    fn mask_len(&self) -> usize {
        self.mask_len
    }

    /// Entries of one flat action.
    #[getter]
    fn action_len(&self) -> usize {
        self.action_len
    }

    /// Threads stepping the environments.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }

    /// Starts every environment afresh with `seed`: environment `i` plays
    /// the episodes of seeds `episode_seed(seed, i, 0)`, `.., 1)`, ...
    /// Returns the observations `(n, L)` and the action masks.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Batch<'py>> {
        let (proto, n, threads) = (&self.proto, self.n, self.threads);
        let old = self.vec.take();
        let (obs, masks) = (&mut self.obs, &mut self.masks);
        let vec = py.detach(|| {
            guard(|| {
                // The environments and worker threads are kept across resets:
                // a re-seeded vector plays as a new one would.
                let mut vec = match old {
                    Some(vec) => vec,
                    None => VecEnv::new(vec![proto.clone(); n], seed, threads).map_err(invalid)?,
                };
                vec.reseed(seed, obs).map_err(invalid)?;
                vec.action_masks(masks).map_err(invalid)?;
                Ok(vec)
            })
        })?;
        self.vec = Some(vec);
        Ok((
            PyArray1::from_slice(py, &self.obs).reshape([self.n, self.obs_len])?,
            PyArray1::from_slice(py, &self.masks).reshape([self.n, self.mask_len])?,
        ))
    }

    /// Steps every environment with its row of `actions` (flat, `n` rows of
    /// `action_len`), resetting those whose episode ended. Returns a dict of
    /// arrays: `obs`, `reward`, `terminated`, `truncated`, `action_mask`,
    /// the slot info columns (`slot`, `served_now`, `bits`,
    /// `wasted_channels`, `blocked_move`, `phase_objective`, `energy_j`),
    /// `ended`, and for
    /// the environments whose episode ended `final_obs` (rows), the episode's
    /// `episode_return`, `episode_length`, its metrics (`metrics`, a dict
    /// of columns) and its last action mask (`final_action_mask`).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let values = actions.as_slice().map_err(invalid)?;
        self.decode(values)?;
        let (n, obs_len, mask_len) = (self.n, self.obs_len, self.mask_len);
        let vec = self
            .vec
            .as_mut()
            .ok_or_else(|| Failure::Invalid("call reset before step".into()))?;
        let (actions, obs, out, masks, final_obs, c) = (
            &self.actions,
            &mut self.obs,
            &mut self.out,
            &mut self.masks,
            &mut self.final_obs,
            &mut self.cols,
        );
        py.detach(|| {
            guard(|| {
                vec.step(actions, obs, out).map_err(invalid)?;
                vec.action_masks(masks).map_err(invalid)?;
                c.clear();
                for (i, r) in out.iter().enumerate() {
                    c.reward[i] = r.reward;
                    c.terminated[i] = r.terminated;
                    c.truncated[i] = r.truncated;
                    let Some(info) = &r.info else { continue };
                    let s = &info.slot;
                    c.slot[i] = i64::from(s.slot);
                    c.served_now[i] = i64::from(s.served_now);
                    c.bits[i] = s.bits;
                    c.wasted_channels[i] = i64::from(s.wasted_channels);
                    c.blocked_move[i] = s.blocked_move;
                    c.phase_objective[i] = s.phase_objective;
                    c.energy_j[i] = s.energy_j;
                    if let Some(done) = &r.finished {
                        c.ended[i] = true;
                        c.episode_return[i] = done.episode_return;
                        c.episode_length[i] = i64::from(done.length);
                        vec.final_observation(i, &mut final_obs[i * obs_len..(i + 1) * obs_len])
                            .map_err(invalid)?;
                        if let Some(m) = &info.metrics {
                            for (column, (_, get)) in c.metrics.iter_mut().zip(METRICS) {
                                column[i] = get(m);
                            }
                        }
                        if let Some(mask) = &info.final_mask {
                            c.final_mask[i * mask_len..(i + 1) * mask_len].copy_from_slice(mask);
                        }
                    }
                }
                Ok(())
            })
        })?;

        let cols = &self.cols;
        let d = PyDict::new(py);
        d.set_item(
            intern!(py, "obs"),
            PyArray1::from_slice(py, &self.obs).reshape([n, obs_len])?,
        )?;
        d.set_item(intern!(py, "reward"), array(py, &cols.reward))?;
        d.set_item(intern!(py, "terminated"), array(py, &cols.terminated))?;
        d.set_item(intern!(py, "truncated"), array(py, &cols.truncated))?;
        d.set_item(
            intern!(py, "action_mask"),
            PyArray1::from_slice(py, &self.masks).reshape([n, self.mask_len])?,
        )?;
        d.set_item(intern!(py, "slot"), array(py, &cols.slot))?;
        d.set_item(intern!(py, "served_now"), array(py, &cols.served_now))?;
        d.set_item(intern!(py, "bits"), array(py, &cols.bits))?;
        d.set_item(
            intern!(py, "wasted_channels"),
            array(py, &cols.wasted_channels),
        )?;
        d.set_item(intern!(py, "blocked_move"), array(py, &cols.blocked_move))?;
        d.set_item(
            intern!(py, "phase_objective"),
            array(py, &cols.phase_objective),
        )?;
        d.set_item(intern!(py, "energy_j"), array(py, &cols.energy_j))?;
        d.set_item(intern!(py, "ended"), array(py, &cols.ended))?;
        if cols.ended.iter().any(|&e| e) {
            d.set_item(
                intern!(py, "final_obs"),
                PyArray1::from_slice(py, &self.final_obs).reshape([n, obs_len])?,
            )?;
            d.set_item(
                intern!(py, "episode_return"),
                array(py, &cols.episode_return),
            )?;
            d.set_item(
                intern!(py, "episode_length"),
                array(py, &cols.episode_length),
            )?;
            let metrics = PyDict::new(py);
            for ((name, _), column) in METRICS.iter().zip(&cols.metrics) {
                if is_count(name) {
                    let ints: Vec<i64> = column.iter().map(|&v| v as i64).collect();
                    metrics.set_item(*name, PyArray1::from_vec(py, ints))?;
                } else {
                    metrics.set_item(*name, array(py, column))?;
                }
            }
            d.set_item(intern!(py, "metrics"), metrics)?;
            d.set_item(
                intern!(py, "final_action_mask"),
                PyArray1::from_slice(py, &cols.final_mask).reshape([n, mask_len])?,
            )?;
        }
        Ok(d)
    }

    /// The current action masks, `(n, mask_len)`.
    fn action_masks<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let (n, w) = (self.n, self.mask_len);
        let masks = &mut self.masks;
        let vec = self
            .vec
            .as_ref()
            .ok_or_else(|| Failure::Invalid("call reset before asking for action masks".into()))?;
        guard(|| vec.action_masks(masks).map_err(invalid))?;
        PyArray1::from_slice(py, &self.masks).reshape([n, w])
    }

    /// The episode metrics so far of environment `i`, as a dict.
    fn metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let vec = self
            .vec
            .as_ref()
            .ok_or_else(|| Failure::Invalid("call reset first".into()))?;
        let m = vec.with_env(i, |e| e.inner().metrics()).ok_or_else(|| {
            Failure::Invalid(format!(
                "`i` = {i}: expected an environment in 0..{}",
                self.n
            ))
        })?;
        metrics_dict(py, &m)
    }

    /// The environment settings as JSON text.
    fn env_config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.spec.env).map_err(|e| invalid(e).into())
    }

    /// The resolved scenario config as JSON text.
    fn config_json(&self) -> String {
        self.spec.scenario.to_json_string()
    }

    /// Stops the worker threads (the environments are dropped; `reset`
    /// starts new ones).
    fn close(&mut self, py: Python<'_>) {
        let old = self.vec.take();
        py.detach(|| drop(old));
    }
}
