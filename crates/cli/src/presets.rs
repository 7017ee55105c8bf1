//! `ris-uav presets` and `ris-uav preset show NAME`.

use ris_uav_scenario::{SweepSpec, preset_toml, scenario_presets, sweep_presets};
use serde::Serialize;

use crate::args::{Error, Format};
use crate::output::{emit, print_rows};

/// Arguments of `presets`.
#[derive(Debug, clap::Args)]
pub struct ListArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// Arguments of `preset`.
#[derive(Debug, clap::Args)]
pub struct PresetArgs {
    #[command(subcommand)]
    action: PresetAction,
}

#[derive(Debug, clap::Subcommand)]
enum PresetAction {
    /// Print preset NAME as TOML: the complete document for a scenario preset,
    /// the sweep description for a sweep preset.
    Show {
        /// The preset (see `ris-uav presets`).
        name: String,
    },
}

#[derive(Serialize)]
struct Row {
    name: String,
    kind: &'static str,
    description: String,
}

/// Lists every preset.
pub fn list(args: &ListArgs) -> Result<(), Error> {
    let mut rows: Vec<Row> = scenario_presets()
        .map(|(name, description)| Row {
            name: name.into(),
            kind: "scenario",
            description: description.into(),
        })
        .collect();
    for name in sweep_presets() {
        rows.push(Row {
            name: name.into(),
            kind: "sweep",
            description: SweepSpec::preset(name)?.description,
        });
    }
    print_rows(&rows, args.format)
}

/// Prints one preset.
pub fn show(args: &PresetArgs) -> Result<(), Error> {
    let PresetAction::Show { name } = &args.action;
    match ris_uav_scenario::ScenarioConfig::preset(name) {
        Ok(config) => emit(&config.to_toml_string()?),
        // Sweeps are short documents: print them as written.
        Err(_) => emit(preset_toml(name)?),
    }
}
