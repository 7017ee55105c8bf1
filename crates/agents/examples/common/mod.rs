//! What the fleet studies read from a `ris-uav train --preset multi-uav`
//! run directory.

use std::path::Path;

use ris_uav_agents::FleetControllerConfig;
use ris_uav_env::EnvConfig;

/// The fleet recipe (its view, the one the agent was trained on) and the
/// world's settings (its objective) stored in `run_dir`'s `run.json`.
pub fn fleet_run(
    run_dir: &str,
) -> Result<(FleetControllerConfig, EnvConfig), Box<dyn std::error::Error>> {
    let path = Path::new(run_dir).join("run.json");
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?,
    )?;
    let part = |name: &str, missing: &str| {
        run.get(name)
            .cloned()
            .ok_or_else(|| format!("run.json has no `{name}`: {missing}"))
    };
    let fleet = serde_json::from_value(part("fleet", "not a multi-UAV run")?)?;
    let env = serde_json::from_value(part("env", "not a run of the CLI")?)?;
    Ok((fleet, env))
}
