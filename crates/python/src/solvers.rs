//! The phase solvers, the channel model and the propulsion model on numpy
//! arrays.

use num_complex::Complex64;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, ChannelBatch, DeviceRisChannels, Point3};
use ris_uav_energy::PropulsionModel;
use ris_uav_phase::{
    AlignTo, Bcd, BcdConfig, Codebook, ExactSingleUser, Exhaustive, ExhaustiveConfig, ProblemRef,
    QuantisedAlignment, RandomPhases, Solver,
};
use ris_uav_scenario::Scenario;

use crate::config::scenario_config;
use crate::error::{Failure, guard, invalid};

/// A phase problem copied out of numpy arrays.
struct Owned {
    direct: Vec<Complex64>,
    cascaded: Vec<Complex64>,
    snr_scale: Vec<f64>,
}

impl Owned {
    fn new(
        direct: &PyReadonlyArray1<'_, Complex64>,
        cascaded: &PyReadonlyArray2<'_, Complex64>,
        snr_scale: &PyReadonlyArray1<'_, f64>,
    ) -> Result<Self, Failure> {
        let (k, rows) = (direct.len(), cascaded.shape()[0]);
        if rows != k {
            return Err(Failure::Invalid(format!(
                "`cascaded` has {rows} rows, expected one per device (K = {k})"
            )));
        }
        Ok(Owned {
            direct: direct.as_slice().map_err(invalid)?.to_vec(),
            cascaded: cascaded.as_slice().map_err(invalid)?.to_vec(),
            snr_scale: snr_scale.as_slice().map_err(invalid)?.to_vec(),
        })
    }

    fn problem(&self) -> Result<ProblemRef<'_>, Failure> {
        ProblemRef::new(&self.direct, &self.cascaded, &self.snr_scale).map_err(invalid)
    }
}

/// What a solve returns, before it becomes a dict.
struct Solved {
    indices: Vec<usize>,
    rates: Vec<f64>,
    objective: f64,
    sweeps: usize,
    evaluations: u64,
    converged: bool,
}

/// The solver of `method` with its options (a JSON object).
fn solver(method: &str, options: &serde_json::Value) -> Result<Box<dyn Solver + Send>, Failure> {
    let field = |name: &str| options.get(name);
    let unknown = |allowed: &[&str]| -> Result<(), Failure> {
        let Some(map) = options.as_object() else {
            return Ok(());
        };
        match map.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(Failure::Invalid(format!(
                "unknown option `{k}` of solver {method:?} (options: {})",
                if allowed.is_empty() {
                    "none".to_string()
                } else {
                    allowed.join(", ")
                }
            ))),
            None => Ok(()),
        }
    };
    Ok(match method {
        "bcd" => {
            let config: BcdConfig = serde_json::from_value(options.clone())
                .map_err(|e| Failure::Invalid(format!("bcd options: {e}")))?;
            Box::new(Bcd::new(config).map_err(invalid)?)
        }
        "exhaustive" => {
            unknown(&["max_configurations"])?;
            let mut config = ExhaustiveConfig::default();
            if let Some(v) = field("max_configurations") {
                config.max_configurations = v.as_u64().ok_or_else(|| {
                    Failure::Invalid(format!(
                        "`max_configurations` = {v}: expected an integer >= 1"
                    ))
                })?;
            }
            Box::new(Exhaustive::new(config).map_err(invalid)?)
        }
        "exact_single_user" => {
            unknown(&[])?;
            Box::new(ExactSingleUser::new())
        }
        "quantised_alignment" => {
            unknown(&["device"])?;
            let target = match field("device") {
                None | Some(serde_json::Value::Null) => AlignTo::Strongest,
                Some(v) => AlignTo::Device(v.as_u64().ok_or_else(|| {
                    Failure::Invalid(format!("`device` = {v}: expected a device index >= 0"))
                })? as usize),
            };
            Box::new(QuantisedAlignment::new(target))
        }
        "random" => {
            unknown(&["seed"])?;
            let seed = match field("seed") {
                None => 0,
                Some(v) => v.as_u64().ok_or_else(|| {
                    Failure::Invalid(format!("`seed` = {v}: expected an integer >= 0"))
                })?,
            };
            Box::new(RandomPhases::new(ChaCha8Rng::seed_from_u64(seed)))
        }
        other => {
            return Err(Failure::Invalid(format!(
                "`method` = {other:?}: expected \"bcd\", \"exhaustive\", \"exact_single_user\", \
                 \"quantised_alignment\" or \"random\""
            )));
        }
    })
}

/// Solves the discrete phase problem of eq. 16 with `method`: direct terms
/// `direct` (K), cascaded coefficients `cascaded` (K x M), SNR scales
/// `snr_scale` (K), a codebook of `bits` bits; `options` (JSON text) holds
/// the solver's settings and `start` (M indices) BCD's given start.
/// Returns `indices`, `rates` (log2(1 + SNR) per device), `objective`,
/// `sweeps`, `evaluations` and `converged`.
#[pyfunction]
#[pyo3(signature = (method, direct, cascaded, snr_scale, bits, options="{}", start=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn phase_solve<'py>(
    py: Python<'py>,
    method: &str,
    direct: PyReadonlyArray1<'py, Complex64>,
    cascaded: PyReadonlyArray2<'py, Complex64>,
    snr_scale: PyReadonlyArray1<'py, f64>,
    bits: u32,
    options: &str,
    start: Option<PyReadonlyArray1<'py, i64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let owned = Owned::new(&direct, &cascaded, &snr_scale)?;
    let options: serde_json::Value = serde_json::from_str(options)
        .map_err(|e| Failure::Invalid(format!("solver options: {e}")))?;
    let m = cascaded.shape()[1];
    let mut indices = vec![0usize; m];
    if let Some(start) = &start {
        let s = start.as_slice().map_err(invalid)?;
        if s.len() != m {
            return Err(Failure::Invalid(format!(
                "`start` has {} entries, expected one per RIS element (M = {m})",
                s.len()
            ))
            .into());
        }
        for (slot, (e, &q)) in indices.iter_mut().zip(s.iter().enumerate()) {
            *slot = usize::try_from(q).map_err(|_| {
                Failure::Invalid(format!(
                    "`start[{e}]` = {q}: expected a codebook level >= 0"
                ))
            })?;
        }
    }
    let method = method.to_string();
    let solved = py.detach(|| {
        guard(|| {
            let codebook = Codebook::new(bits).map_err(invalid)?;
            let problem = owned.problem()?;
            let mut solver = solver(&method, &options)?;
            let mut rates = vec![0.0; problem.devices()];
            let stats = solver
                .solve_with_rates(&problem, &codebook, &mut indices, &mut rates)
                .map_err(invalid)?;
            Ok(Solved {
                indices,
                rates,
                objective: stats.objective,
                sweeps: stats.sweeps,
                evaluations: stats.evaluations,
                converged: stats.converged,
            })
        })
    })?;
    let d = PyDict::new(py);
    let indices: Vec<i64> = solved.indices.iter().map(|&q| q as i64).collect();
    d.set_item("indices", PyArray1::from_vec(py, indices))?;
    d.set_item("rates", PyArray1::from_vec(py, solved.rates))?;
    d.set_item("objective", solved.objective)?;
    d.set_item("sweeps", solved.sweeps)?;
    d.set_item("evaluations", solved.evaluations)?;
    d.set_item("converged", solved.converged)?;
    Ok(d)
}

/// The objective of eq. 16 and each device's rate `log2(1 + SNR)` at the
/// phase indices `indices` (M levels of a `bits`-bit codebook).
#[pyfunction]
pub(crate) fn phase_objective<'py>(
    py: Python<'py>,
    direct: PyReadonlyArray1<'py, Complex64>,
    cascaded: PyReadonlyArray2<'py, Complex64>,
    snr_scale: PyReadonlyArray1<'py, f64>,
    bits: u32,
    indices: PyReadonlyArray1<'py, i64>,
) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
    let owned = Owned::new(&direct, &cascaded, &snr_scale)?;
    let levels: Vec<usize> = indices
        .as_slice()
        .map_err(invalid)?
        .iter()
        .enumerate()
        .map(|(e, &q)| {
            usize::try_from(q).map_err(|_| {
                Failure::Invalid(format!(
                    "`indices[{e}]` = {q}: expected a codebook level >= 0"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let (objective, rates) = guard(|| {
        let codebook = Codebook::new(bits).map_err(invalid)?;
        let problem = owned.problem()?;
        let objective = problem.objective(&codebook, &levels).map_err(invalid)?;
        let mut rates = vec![0.0; problem.devices()];
        problem
            .rates_into(&codebook, &levels, &mut rates)
            .map_err(invalid)?;
        Ok((objective, rates))
    })?;
    Ok((objective, PyArray1::from_vec(py, rates)))
}

/// The channel coefficients of devices `devices` of the world `seed` (of the
/// config of `preset`/`toml_path`/`config`) with the UAV at `uav` (X, Y at
/// the config's altitude): direct gains, cascaded coefficients (K x M), the
/// SNR scale `P / sigma^2` and the bits scale `B tau`, as the CLI's `channel`
/// gives them.
#[pyfunction]
#[pyo3(signature = (uav, devices, preset=None, toml_path=None, config=None, seed=0))]
pub(crate) fn channel_coefficients<'py>(
    py: Python<'py>,
    uav: (f64, f64),
    devices: Vec<usize>,
    preset: Option<&str>,
    toml_path: Option<&str>,
    config: Option<&str>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    struct Out {
        gains: Vec<f64>,
        cascaded: Vec<Complex64>,
        positions: Vec<f64>,
        uav: Point3,
        ris: Point3,
        m: usize,
        snr_scale: f64,
        bits_scale: f64,
    }
    let out = guard(|| {
        let config = scenario_config(preset, toml_path, config)?;
        if devices.is_empty() {
            return Err(Failure::Invalid(
                "`devices` needs at least one device index".into(),
            ));
        }
        if !(uav.0.is_finite() && uav.1.is_finite()) {
            return Err(Failure::Invalid(format!(
                "`uav` = ({}, {}): not finite",
                uav.0, uav.1
            )));
        }
        let channel = Channel::new(config.channel.clone()).map_err(invalid)?;
        let m = config.ris.elements as usize;
        let scenario = Scenario::generate(&config, seed).map_err(invalid)?;
        let cache = DeviceRisChannels::new(
            &channel,
            scenario.ris_position(),
            &scenario.device_positions(),
            m,
        )
        .map_err(invalid)?;
        let at = Point3::new(uav.0, uav.1, config.uav.altitude_m);
        let k = devices.len();
        let (mut direct, mut cascaded) = (
            vec![Complex64::default(); k],
            vec![Complex64::default(); k * m],
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        ChannelBatch::new(m)
            .map_err(invalid)?
            .fill(&cache, at, &devices, &mut rng, &mut direct, &mut cascaded)
            .map_err(invalid)?;
        let positions = devices
            .iter()
            .flat_map(|&i| {
                let p = scenario.devices[i].position;
                [p.x, p.y, p.z]
            })
            .collect();
        Ok(Out {
            // The paper's direct gains are real (eqs. 2-3).
            gains: direct.iter().map(|d| d.re).collect(),
            cascaded,
            positions,
            uav: at,
            ris: scenario.ris_position(),
            m,
            snr_scale: channel.snr_scale(),
            bits_scale: channel.bandwidth_slot_product(),
        })
    })?;
    let k = devices.len();
    let d = PyDict::new(py);
    d.set_item(
        "devices",
        PyArray1::from_vec(py, devices.iter().map(|&i| i as i64).collect()),
    )?;
    d.set_item("direct_gain", PyArray1::from_vec(py, out.gains))?;
    d.set_item(
        "cascaded",
        PyArray1::from_vec(py, out.cascaded).reshape([k, out.m])?,
    )?;
    d.set_item(
        "positions_m",
        PyArray1::from_vec(py, out.positions).reshape([k, 3])?,
    )?;
    d.set_item("uav_m", (out.uav.x, out.uav.y, out.uav.z))?;
    d.set_item("ris_m", (out.ris.x, out.ris.y, out.ris.z))?;
    d.set_item("elements", out.m)?;
    d.set_item("snr_scale", out.snr_scale)?;
    d.set_item("bits_scale", out.bits_scale)?;
    Ok(d)
}

/// Propulsion power in watts at each horizontal speed of `speeds` (m/s), with
/// the UAV's propulsion model of the config of `preset`/`toml_path`/`config`.
#[pyfunction]
#[pyo3(signature = (speeds, preset=None, toml_path=None, config=None))]
pub(crate) fn energy_power<'py>(
    py: Python<'py>,
    speeds: PyReadonlyArray1<'py, f64>,
    preset: Option<&str>,
    toml_path: Option<&str>,
    config: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let speeds = speeds.as_slice().map_err(invalid)?;
    let power = guard(|| {
        let config = scenario_config(preset, toml_path, config)?;
        let model = config.uav.propulsion.build().map_err(invalid)?;
        speeds
            .iter()
            .map(|&v| model.power(v).map_err(invalid))
            .collect::<Result<Vec<f64>, Failure>>()
    })?;
    Ok(PyArray1::from_vec(py, power))
}
