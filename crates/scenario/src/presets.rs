//! Named presets, embedded in the binary: scenarios and the figures' sweeps.

use crate::parse;
use crate::{ScenarioConfig, ScenarioError, SweepSpec};

/// Scenario presets: name, one-line description, embedded TOML.
const SCENARIOS: [(&str, &str, &str); 4] = [
    (
        "paper",
        "the paper's simulation-parameter table plus documented choices",
        include_str!("../presets/paper.toml"),
    ),
    (
        "fig4",
        "trajectory figure: 10 devices, 60-bit data, M = 50",
        include_str!("../presets/fig4.toml"),
    ),
    (
        "ris-regime",
        "the paper preset where the RIS matters: beta_1 = 3.35, rho = 0 dB",
        include_str!("../presets/ris-regime.toml"),
    ),
    (
        "multi-uav",
        "the paper's world with 100 devices and 3 UAVs kept 20 m apart",
        include_str!("../presets/multi-uav.toml"),
    ),
];

/// Sweep presets: name, embedded TOML (the description is inside).
const SWEEPS: [(&str, &str); 4] = [
    ("fig5", include_str!("../presets/fig5.toml")),
    ("fig6", include_str!("../presets/fig6.toml")),
    ("fig7", include_str!("../presets/fig7.toml")),
    ("fig8", include_str!("../presets/fig8.toml")),
];

/// The error for a missing preset, listing the presets of the kind asked for
/// (`sweeps = false`: scenarios; `true`: sweeps).
fn unknown(name: &str, sweeps: bool) -> ScenarioError {
    let available: Vec<&str> = if sweeps {
        SWEEPS.iter().map(|s| s.0).collect()
    } else {
        SCENARIOS.iter().map(|s| s.0).collect()
    };
    ScenarioError::UnknownPreset {
        name: name.to_string(),
        available: available.join(", "),
    }
}

/// The names and descriptions of the scenario presets.
pub fn scenario_presets() -> impl Iterator<Item = (&'static str, &'static str)> {
    SCENARIOS
        .iter()
        .map(|(name, description, _)| (*name, *description))
}

/// The names of the sweep presets.
pub fn sweep_presets() -> impl Iterator<Item = &'static str> {
    SWEEPS.iter().map(|s| s.0)
}

/// The embedded TOML text of a scenario or sweep preset.
pub fn preset_toml(name: &str) -> Result<&'static str, ScenarioError> {
    SCENARIOS
        .iter()
        .find(|s| s.0 == name)
        .map(|s| s.2)
        .or_else(|| SWEEPS.iter().find(|s| s.0 == name).map(|s| s.1))
        .ok_or_else(|| {
            let mut e = unknown(name, false);
            if let ScenarioError::UnknownPreset { available, .. } = &mut e {
                for s in sweep_presets() {
                    available.push_str(", ");
                    available.push_str(s);
                }
            }
            e
        })
}

impl ScenarioConfig {
    /// The scenario preset `name` (see [`scenario_presets`]), parsed from its
    /// embedded TOML and validated.
    pub fn preset(name: &str) -> Result<ScenarioConfig, ScenarioError> {
        let text = SCENARIOS
            .iter()
            .find(|s| s.0 == name)
            .map(|s| s.2)
            .ok_or_else(|| unknown(name, false))?;
        let config: ScenarioConfig = parse::from_toml(text)?;
        config.validate()?;
        Ok(config)
    }
}

impl SweepSpec {
    /// The sweep preset `name` (`fig5` .. `fig8`), parsed from its embedded TOML
    /// and checked against its base scenario.
    pub fn preset(name: &str) -> Result<SweepSpec, ScenarioError> {
        let text = SWEEPS
            .iter()
            .find(|s| s.0 == name)
            .map(|s| s.1)
            .ok_or_else(|| unknown(name, true))?;
        let spec: SweepSpec = parse::from_toml(text)?;
        spec.points()?;
        Ok(spec)
    }
}
