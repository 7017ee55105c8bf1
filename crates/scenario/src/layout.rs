//! Explicit device layouts (measured deployments), from CSV or TOML.
//!
//! CSV: a header line naming the columns `x_m,y_m,z_m,window_start,deadline,data_bits`
//! (in any order; `z_m` may be left out and then takes `devices.height_m`), one
//! device per line, `#` starting a comment line. TOML: `[[device]]` tables with
//! the same keys.

use std::path::Path;

use ris_uav_channel::Point3;
use serde::{Deserialize, Serialize};

use crate::parse::{self, Format};
use crate::{Device, Scenario, ScenarioConfig, ScenarioError};

/// One device as written in a layout file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutDevice {
    /// x, metres.
    pub x_m: f64,
    /// y, metres.
    pub y_m: f64,
    /// Height, metres; `devices.height_m` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_m: Option<f64>,
    /// Window start `T_i` (the device sends in slots `T_i < n <= F_i`).
    pub window_start: u32,
    /// Deadline `F_i`.
    pub deadline: u32,
    /// Data size `Z_i`, bits.
    pub data_bits: f64,
}

/// A list of devices given explicitly rather than generated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DeviceLayout {
    /// The devices, in index order.
    #[serde(default, rename = "device")]
    pub devices: Vec<LayoutDevice>,
}

const CSV_COLUMNS: [&str; 6] = ["x_m", "y_m", "z_m", "window_start", "deadline", "data_bits"];

impl DeviceLayout {
    /// Parses a TOML layout (`[[device]]` tables).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        parse::from_toml(text)
    }

    /// Parses a CSV layout (see the module docs for the columns).
    pub fn from_csv_str(text: &str) -> Result<Self, ScenarioError> {
        let csv_err = |line: usize, column: usize, message: String| ScenarioError::Parse {
            format: "CSV",
            line,
            column,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines
            .next()
            .ok_or_else(|| csv_err(1, 1, "empty layout: expected a header line".into()))?;
        // For each known column, its position in the file.
        let mut position = [None; 6];
        for (at, name) in header.split(',').map(str::trim).enumerate() {
            let known = CSV_COLUMNS.iter().position(|c| *c == name).ok_or_else(|| {
                csv_err(
                    header_line,
                    at + 1,
                    format!(
                        "unknown column `{name}`, expected one of {}",
                        CSV_COLUMNS.join(", ")
                    ),
                )
            })?;
            if position[known].replace(at).is_some() {
                return Err(csv_err(
                    header_line,
                    at + 1,
                    format!("duplicate column `{name}`"),
                ));
            }
        }
        for (k, name) in CSV_COLUMNS.iter().enumerate() {
            if position[k].is_none() && *name != "z_m" {
                return Err(csv_err(header_line, 1, format!("missing column `{name}`")));
            }
        }
        let width = header.split(',').count();
        let mut devices = Vec::new();
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            if cells.len() != width {
                return Err(csv_err(
                    line,
                    1,
                    format!("{} fields, expected {width} as in the header", cells.len()),
                ));
            }
            let number = |k: usize| -> Result<Option<f64>, ScenarioError> {
                let Some(at) = position[k] else {
                    return Ok(None);
                };
                cells[at].parse::<f64>().map(Some).map_err(|_| {
                    csv_err(
                        line,
                        at + 1,
                        format!("`{}` is not a number ({})", cells[at], CSV_COLUMNS[k]),
                    )
                })
            };
            let slot = |k: usize| -> Result<u32, ScenarioError> {
                let at = position[k].unwrap_or_default();
                cells[at].parse::<u32>().map_err(|_| {
                    csv_err(
                        line,
                        at + 1,
                        format!(
                            "`{}` is not a slot number >= 0 ({})",
                            cells[at], CSV_COLUMNS[k]
                        ),
                    )
                })
            };
            devices.push(LayoutDevice {
                x_m: number(0)?.unwrap_or_default(),
                y_m: number(1)?.unwrap_or_default(),
                z_m: number(2)?,
                window_start: slot(3)?,
                deadline: slot(4)?,
                data_bits: number(5)?.unwrap_or_default(),
            });
        }
        Ok(DeviceLayout { devices })
    }

    /// Reads a layout file by its extension: `.csv`, `.toml` or `.json`.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        if path.extension().and_then(|e| e.to_str()) == Some("csv") {
            return Self::from_csv_str(&parse::read(path)?);
        }
        match Format::from_path(path) {
            Some(_) => parse::load(path),
            None => Err(ScenarioError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// The scenario of this layout under `config`, checked as
    /// [`Scenario::from_devices`] checks.
    pub fn scenario(&self, config: &ScenarioConfig) -> Result<Scenario, ScenarioError> {
        let devices = self
            .devices
            .iter()
            .map(|d| Device {
                position: Point3::new(d.x_m, d.y_m, d.z_m.unwrap_or(config.devices.height_m)),
                window_start: d.window_start,
                deadline: d.deadline,
                data_bits: d.data_bits,
            })
            .collect();
        Scenario::from_devices(config, devices)
    }
}
