//! Prints every scenario preset as TOML: a starting point for your own config.
//!
//! `cargo run -p ris-uav-scenario --example print_presets`

use ris_uav_scenario::{ScenarioConfig, scenario_presets};

fn main() -> Result<(), ris_uav_scenario::ScenarioError> {
    for (name, description) in scenario_presets() {
        println!("# preset `{name}`: {description}");
        println!("{}", ScenarioConfig::preset(name)?.to_toml_string()?);
    }
    Ok(())
}
