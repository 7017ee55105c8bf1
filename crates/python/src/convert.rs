//! Rust results as Python values: dicts of numbers and numpy arrays.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::{Bound, PyResult, Python, intern};
use ris_uav_env::{EpisodeMetrics, RisUavEnv, SlotInfo};

/// The slot's summary into `info` (`slot`, `served_now`, `bits`,
/// `wasted_channels`, `blocked_move`, `phase_objective`).
pub(crate) fn slot_info_into(info: &Bound<'_, PyDict>, s: &SlotInfo) -> PyResult<()> {
    let py = info.py();
    info.set_item(intern!(py, "slot"), s.slot)?;
    info.set_item(intern!(py, "served_now"), s.served_now)?;
    info.set_item(intern!(py, "bits"), s.bits)?;
    info.set_item(intern!(py, "wasted_channels"), s.wasted_channels)?;
    info.set_item(intern!(py, "blocked_move"), s.blocked_move)?;
    info.set_item(intern!(py, "phase_objective"), s.phase_objective)?;
    info.set_item(intern!(py, "energy_j"), s.energy_j)?;
    Ok(())
}

/// An episode's metrics as a dict (the fields of [`EpisodeMetrics`], in
/// [`METRICS`]' order; counts as integers).
pub(crate) fn metrics_dict<'py>(
    py: Python<'py>,
    m: &EpisodeMetrics,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, get) in METRICS {
        if is_count(name) {
            // Counts are `u32` fields: exact as `f64` and back.
            d.set_item(name, get(m) as i64)?;
        } else {
            d.set_item(name, get(m))?;
        }
    }
    Ok(d)
}

/// Reads one metric.
pub(crate) type Getter = fn(&EpisodeMetrics) -> f64;

/// The metric names, in the order of [`metrics_dict`] and of a vector's
/// `metrics` columns, with a getter each.
pub(crate) const METRICS: [(&str, Getter); 12] = [
    ("slots", |m| f64::from(m.slots)),
    ("devices", |m| f64::from(m.devices)),
    ("served", |m| f64::from(m.served)),
    ("served_share", |m| m.served_share),
    ("bits_received", |m| m.bits_received),
    ("bits_served", |m| m.bits_served),
    ("energy_j", |m| m.energy_j),
    ("distance_m", |m| m.distance_m),
    ("energy_efficiency_bits_per_kj", |m| {
        m.energy_efficiency_bits_per_kj
    }),
    ("mean_aoi_slots", |m| m.mean_aoi_slots),
    ("peak_aoi_slots", |m| f64::from(m.peak_aoi_slots)),
    ("total_reward", |m| m.total_reward),
];

/// Whether metric `name` is a count (an integer array in a vector's infos).
pub(crate) fn is_count(name: &str) -> bool {
    matches!(name, "slots" | "devices" | "served" | "peak_aoi_slots")
}

/// The current episode's world: area, RIS, UAV start and the devices
/// (positions, windows, data sizes) as arrays.
pub(crate) fn scenario_dict<'py>(py: Python<'py>, env: &RisUavEnv) -> PyResult<Bound<'py, PyDict>> {
    let s = env.scenario();
    let c = &s.config;
    let d = PyDict::new(py);
    d.set_item("seed", s.seed)?;
    d.set_item("area_m", (c.area.size_x_m, c.area.size_y_m))?;
    let ris = s.ris_position();
    d.set_item("ris_m", (ris.x, ris.y, ris.z))?;
    let start = s.uav_start();
    d.set_item("uav_start_m", (start.x, start.y, start.z))?;
    d.set_item("horizon_slots", c.time.horizon_slots)?;
    d.set_item("channels", c.radio.channels)?;
    d.set_item("elements", c.ris.elements)?;
    let column =
        |f: fn(&ris_uav_scenario::Device) -> f64| -> Vec<f64> { s.devices.iter().map(f).collect() };
    let positions: Vec<f64> = s
        .devices
        .iter()
        .flat_map(|d| [d.position.x, d.position.y, d.position.z])
        .collect();
    d.set_item(
        "device_positions_m",
        PyArray1::from_vec(py, positions).reshape([s.devices.len(), 3])?,
    )?;
    let starts: Vec<i64> = s
        .devices
        .iter()
        .map(|d| i64::from(d.window_start))
        .collect();
    let deadlines: Vec<i64> = s.devices.iter().map(|d| i64::from(d.deadline)).collect();
    d.set_item("window_start", PyArray1::from_vec(py, starts))?;
    d.set_item("deadline", PyArray1::from_vec(py, deadlines))?;
    d.set_item("data_bits", PyArray1::from_vec(py, column(|d| d.data_bits)))?;
    Ok(d)
}

/// The episode state: slot, UAV position, bits received per device and the
/// slot each device was served in (`-1` for not yet).
pub(crate) fn state_dict<'py>(py: Python<'py>, env: &RisUavEnv) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("slot", env.slot())?;
    let p = env.position();
    d.set_item("position_m", (p.x, p.y, p.z))?;
    d.set_item("fetched_bits", PyArray1::from_slice(py, env.fetched()))?;
    let served: Vec<i64> = env
        .completed_at()
        .iter()
        .map(|c| c.map_or(-1, i64::from))
        .collect();
    d.set_item("served_at", PyArray1::from_vec(py, served))?;
    d.set_item("running", env.is_running())?;
    Ok(d)
}
