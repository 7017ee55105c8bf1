//! [`Scenario`]: a concrete world drawn from a [`ScenarioConfig`] and a seed.

use ris_uav_channel::Point3;
use serde::{Deserialize, Serialize};

use crate::config::{Activation, DataSize, ScenarioConfig};
use crate::error::{FieldError, FieldErrors};
use crate::{ScenarioError, rng};

/// One IoT device of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Device {
    /// Position `(x_i, y_i, z_i)`, metres.
    pub position: Point3,
    /// Window start `T_i`: the device can send in slots `n` with `T_i < n <= F_i`
    /// (P1 eqs. con7-con8).
    pub window_start: u32,
    /// Deadline `F_i`, the last slot the device can send in.
    pub deadline: u32,
    /// Data size `Z_i`, bits.
    pub data_bits: f64,
}

impl Device {
    /// Whether the device is awake in slot `n` (`T_i < n <= F_i`).
    pub fn is_active(&self, n: u32) -> bool {
        self.window_start < n && n <= self.deadline
    }
}

/// A concrete world: the config it came from, its devices, the RIS and the UAV start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// The (validated) config.
    pub config: ScenarioConfig,
    /// The devices, in index order.
    pub devices: Vec<Device>,
    /// The seed it was generated from; `None` for an explicit layout.
    pub seed: Option<u64>,
}

impl Scenario {
    /// Draws a scenario from `config` with `seed`, after validating the config.
    ///
    /// For each device `i = 0, 1, ...` in turn the ChaCha8 stream of `seed` gives
    /// `x_i = X·u`, `y_i = Y·u` (`u` uniform in `[0, 1)`), the window start
    /// `T_i` uniform over `0..=N - L` (so `F_i = T_i + L <= N`), and, for a
    /// uniform data size only, `Z_i = min + (max - min)·u`. The same config and
    /// seed give the same scenario on any machine (see the golden test).
    pub fn generate(config: &ScenarioConfig, seed: u64) -> Result<Scenario, ScenarioError> {
        config.validate()?;
        let mut rng = rng::seeded(seed);
        let d = &config.devices;
        let (n, l) = (config.time.horizon_slots, d.window_slots);
        let devices = (0..d.count)
            .map(|_| {
                let x = config.area.size_x_m * rng::unit(&mut rng);
                let y = config.area.size_y_m * rng::unit(&mut rng);
                let window_start = match d.activation {
                    Activation::Uniform => rng::below(&mut rng, u64::from(n - l) + 1) as u32,
                };
                let data_bits = match d.data_bits {
                    DataSize::Fixed(z) => z,
                    DataSize::Uniform { min, max } => min + (max - min) * rng::unit(&mut rng),
                };
                Device {
                    position: Point3::new(x, y, d.height_m),
                    window_start,
                    deadline: window_start + l,
                    data_bits,
                }
            })
            .collect();
        Ok(Scenario {
            config: config.clone(),
            devices,
            seed: Some(seed),
        })
    }

    /// A scenario with explicitly given devices (a measured deployment), checked
    /// like generated ones: every device inside the area, `T_i < F_i <= N`, a
    /// finite positive data size, a finite height below the UAV, and as many
    /// devices as `devices.count` says. Windows may differ in length.
    pub fn from_devices(
        config: &ScenarioConfig,
        devices: Vec<Device>,
    ) -> Result<Scenario, ScenarioError> {
        config.validate()?;
        let mut errs = Vec::new();
        if devices.len() != config.devices.count as usize {
            errs.push(FieldError::new(
                "devices",
                format!("{} devices", devices.len()),
                format!("devices.count = {} devices", config.devices.count),
            ));
        }
        let (x_max, y_max) = (config.area.size_x_m, config.area.size_y_m);
        for (i, dev) in devices.iter().enumerate() {
            let p = dev.position;
            if !(p.x.is_finite() && (0.0..=x_max).contains(&p.x)) {
                errs.push(FieldError::new(
                    format!("devices[{i}].x_m"),
                    p.x,
                    format!("a number in [0, {x_max}]"),
                ));
            }
            if !(p.y.is_finite() && (0.0..=y_max).contains(&p.y)) {
                errs.push(FieldError::new(
                    format!("devices[{i}].y_m"),
                    p.y,
                    format!("a number in [0, {y_max}]"),
                ));
            }
            if !(p.z.is_finite() && p.z >= 0.0 && p.z < config.uav.altitude_m) {
                errs.push(FieldError::new(
                    format!("devices[{i}].z_m"),
                    p.z,
                    "a finite number >= 0 below uav.altitude_m",
                ));
            }
            if !(dev.window_start < dev.deadline && dev.deadline <= config.time.horizon_slots) {
                errs.push(FieldError::new(
                    format!("devices[{i}].deadline"),
                    dev.deadline,
                    format!(
                        "window_start ({}) < deadline <= time.horizon_slots ({})",
                        dev.window_start, config.time.horizon_slots
                    ),
                ));
            }
            if !(dev.data_bits.is_finite() && dev.data_bits > 0.0) {
                errs.push(FieldError::new(
                    format!("devices[{i}].data_bits"),
                    dev.data_bits,
                    "a finite number > 0",
                ));
            }
        }
        if !errs.is_empty() {
            return Err(ScenarioError::Layout(FieldErrors(errs)));
        }
        Ok(Scenario {
            config: config.clone(),
            devices,
            seed: None,
        })
    }

    /// The RIS position `(x_R, y_R, z_R)`.
    pub fn ris_position(&self) -> Point3 {
        let r = &self.config.ris;
        Point3::new(r.x_m, r.y_m, r.z_m)
    }

    /// The UAV start position `(x_U^0, y_U^0, z_U)`.
    pub fn uav_start(&self) -> Point3 {
        let u = &self.config.uav;
        Point3::new(u.start_x_m, u.start_y_m, u.altitude_m)
    }

    /// Where each UAV of the fleet starts, at the flight altitude
    /// ([`ScenarioConfig::uav_starts`](crate::ScenarioConfig::uav_starts));
    /// for one UAV, `[uav_start()]`.
    pub fn uav_starts(&self) -> Vec<Point3> {
        let z = self.config.uav.altitude_m;
        self.config
            .uav_starts()
            .into_iter()
            .map(|[x, y]| Point3::new(x, y, z))
            .collect()
    }

    /// The device positions, in index order.
    pub fn device_positions(&self) -> Vec<Point3> {
        self.devices.iter().map(|d| d.position).collect()
    }
}
