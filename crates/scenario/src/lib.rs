//! Typed, validated experiment configs, presets and seeded scenario generation
//! for RIS-assisted UAV data collection.
//!
//! A [`ScenarioConfig`] describes a whole world (area, time, devices, RIS, UAV,
//! radio, channel) as one TOML or JSON document; [`Scenario::generate`] draws the
//! devices, their activation windows and data sizes from it with a seed.
//!
//! ```
//! use ris_uav_scenario::{Scenario, ScenarioConfig};
//!
//! let config = ScenarioConfig::preset("paper")?;
//! assert_eq!(config.devices.count, 50);
//! let scenario = Scenario::generate(&config, 0)?;
//! assert_eq!(scenario.devices.len(), 50);
//! for d in &scenario.devices {
//!     // Each window (T_i, F_i] is the 10-slot lifetime and fits the horizon.
//!     assert_eq!(d.deadline - d.window_start, 10);
//!     assert!(d.deadline <= config.time.horizon_slots);
//! }
//! // Same config and seed, same world.
//! assert_eq!(scenario, Scenario::generate(&config, 0)?);
//!
//! // A user's own config: missing fields take the paper's values, and every
//! // problem is reported at once with its field path.
//! let err = ScenarioConfig::from_toml_str("[ris]\nbits = 0\n[radio]\nchannels = 0\n")?
//!     .validate()
//!     .unwrap_err();
//! let paths: Vec<_> = err.field_errors().iter().map(|e| e.path.as_str()).collect();
//! assert_eq!(paths, ["ris.bits", "radio.channels"]);
//! # Ok::<(), ris_uav_scenario::ScenarioError>(())
//! ```
//!
//! Presets ([`scenario_presets`], [`sweep_presets`]) are embedded TOML files, so a
//! binary needs no files beside it: `paper`, `fig4`, and the sweeps `fig5` ..
//! `fig8` ([`SweepSpec`]). Devices of a measured deployment load from CSV or TOML
//! ([`DeviceLayout`]).

mod config;
mod error;
mod generate;
mod layout;
mod parse;
mod presets;
mod rng;
mod sweep;

use std::path::Path;

pub use config::{
    Activation, AreaConfig, DataSize, DeviceConfig, FleetConfig, MAX_CHANNELS, MAX_DEVICES,
    MAX_HORIZON_SLOTS, MAX_UAVS, RadioConfig, RisConfig, ScenarioConfig, TimeConfig, UavConfig,
};
pub use error::{FieldError, FieldErrors, ScenarioError};
pub use generate::{Device, Scenario};
pub use layout::{DeviceLayout, LayoutDevice};
pub use parse::Format;
pub use presets::{preset_toml, scenario_presets, sweep_presets};
pub use sweep::{SweepParameter, SweepSetting, SweepSpec};

impl ScenarioConfig {
    /// Parses a TOML document (not yet validated).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        parse::from_toml(text)
    }

    /// Parses a JSON document (not yet validated).
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        parse::from_json(text)
    }

    /// Reads a `.toml` or `.json` file and validates it.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let config: ScenarioConfig = parse::load(path)?;
        config.validate()?;
        Ok(config)
    }

    /// The config as a complete TOML document.
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        parse::to_toml(self)
    }

    /// The config as pretty JSON.
    pub fn to_json_string(&self) -> String {
        // A plain data struct of numbers, strings and enums always serialises.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
