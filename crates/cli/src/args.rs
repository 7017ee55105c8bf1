//! Arguments shared by several subcommands.

use std::path::PathBuf;

use ris_uav_env::{AoiPenalty, ChannelKind, EnvConfig, ObjectiveKind, SeparationMode};
use ris_uav_scenario::ScenarioConfig;

/// The error type of every subcommand: printed as one line, exit code 1.
pub type Error = Box<dyn std::error::Error>;

/// A whole text file, or an error naming it.
pub fn read_file(path: &std::path::Path) -> Result<String, Error> {
    std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()).into())
}

/// Where the scenario config comes from: a file or a preset (default `paper`).
#[derive(Debug, Clone, clap::Args)]
pub struct ConfigSource {
    /// A scenario config file (.toml or .json; missing fields take the paper
    /// preset's values).
    #[arg(long, value_name = "FILE", conflicts_with = "preset")]
    pub config: Option<PathBuf>,
    /// A scenario preset by name (see `ris-uav presets`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

impl ConfigSource {
    /// The validated config.
    pub fn load(&self) -> Result<ScenarioConfig, Error> {
        Ok(match (&self.config, &self.preset) {
            (Some(path), _) => ScenarioConfig::load(path)?,
            (None, Some(name)) => ScenarioConfig::preset(name)?,
            (None, None) => ScenarioConfig::preset("paper")?,
        })
    }
}

/// A built-in channel model by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ChannelName {
    /// The paper's model: the LoS part of the Rician RIS links.
    Paper,
    /// Rician fading on the RIS links: the scattered part drawn each slot.
    Rician,
}

/// A built-in objective by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveName {
    /// Devices served by their deadline (the paper's reward).
    Served,
    /// Minus the Age of Information (rewards sum to minus the mean AoI).
    Aoi,
    /// Bits per kJ of problem P2 (rewards sum to the final efficiency).
    EnergyEfficiency,
}

/// The world's channel model, objective and fleet (shared by `simulate`,
/// `train` and `evaluate`). A flag not given keeps the environment config's
/// setting (the defaults for `simulate` and a fresh `train`, the trained
/// run's for `evaluate` and a resumed `train`).
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct WorldArgs {
    /// The channel model [default: paper].
    #[arg(long, value_enum)]
    pub channel: Option<ChannelName>,
    /// Rician factor K of the RIS links in dB (default: the scenario's; the
    /// paper preset's is 10 dB).
    #[arg(long, value_name = "DB", allow_negative_numbers = true)]
    pub rician_k_db: Option<f64>,
    /// The reward [default: served]. Every row reports served devices,
    /// energy efficiency and the mean and peak AoI whatever it is.
    #[arg(long, value_enum)]
    pub objective: Option<ObjectiveName>,
    /// AoI miss penalty in slots for a device whose data never arrives
    /// (default: each device's window length).
    #[arg(long, value_name = "SLOTS")]
    pub aoi_miss_penalty: Option<u32>,
    /// Number of UAVs U (default: the scenario's; 1 in the paper). Each has
    /// its own C channels and energy; a different count drops the
    /// scenario's fleet start positions for the default spread.
    #[arg(long, value_name = "N")]
    pub uavs: Option<u32>,
    /// Minimum separation between two UAVs, metres (default: the
    /// scenario's).
    #[arg(long, value_name = "METRES", allow_negative_numbers = true)]
    pub min_separation: Option<f64>,
    /// How the UAVs keep apart [default: shield].
    #[arg(long, value_enum)]
    pub separation: Option<SeparationName>,
    /// Reward lost per pair of UAVs too close in a slot, with
    /// `--separation penalty` [default: 1].
    #[arg(long, value_name = "REWARD", allow_negative_numbers = true)]
    pub separation_penalty: Option<f64>,
}

/// A separation mode by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SeparationName {
    /// A move that breaks the separation becomes hovering.
    Shield,
    /// Moves happen; each pair too close costs reward.
    Penalty,
}

impl WorldArgs {
    /// Applies the flags given to a scenario config and an environment
    /// config, and checks both again.
    pub fn apply(&self, scenario: &mut ScenarioConfig, env: &mut EnvConfig) -> Result<(), Error> {
        if let Some(k) = self.rician_k_db {
            scenario.channel.rician_k_db = k;
            scenario.validate()?;
        }
        if let Some(channel) = self.channel {
            env.channel = match channel {
                ChannelName::Paper => ChannelKind::Paper,
                ChannelName::Rician => ChannelKind::Rician,
            };
        }
        if let Some(objective) = self.objective {
            env.objective = match objective {
                ObjectiveName::Served => ObjectiveKind::Served,
                ObjectiveName::Aoi => ObjectiveKind::Aoi,
                ObjectiveName::EnergyEfficiency => ObjectiveKind::EnergyEfficiency,
            };
        }
        if let Some(p) = self.aoi_miss_penalty {
            env.aoi_penalty = AoiPenalty::Slots(p);
        }
        if let Some(u) = self.uavs
            && u != scenario.fleet.uavs
        {
            scenario.fleet.uavs = u;
            scenario.fleet.starts.clear();
        }
        if let Some(d) = self.min_separation {
            scenario.fleet.min_separation_m = d;
        }
        if self.uavs.is_some() || self.min_separation.is_some() {
            scenario.validate()?;
        }
        if let Some(mode) = self.separation {
            env.separation = match mode {
                SeparationName::Shield => SeparationMode::Shield,
                SeparationName::Penalty => SeparationMode::Penalty,
            };
        }
        if let Some(p) = self.separation_penalty {
            env.separation_penalty = p;
        }
        env.validate()?;
        Ok(())
    }
}

/// Output format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Aligned columns for people.
    Table,
    /// Comma-separated values with a header line.
    Csv,
    /// JSON, for scripts (Python, MATLAB, ...).
    Json,
}

/// A list of seeds (a newtype so clap takes it as one value).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

/// A list of device indices (one clap value).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Indices(pub Vec<usize>);

/// Most seeds one `--seeds` list or range may name: 10 000 000 episodes,
/// days of simulation on one core. The list is allocated, so the cap is
/// checked before it is.
pub const MAX_SEEDS: u64 = 10_000_000;

/// Parses seeds: `N`, `A..B` (B excluded), or a comma list `1,5,9`
/// (at most [`MAX_SEEDS`] seeds).
pub fn parse_seeds(text: &str) -> Result<Seeds, String> {
    seed_list(text).map(Seeds)
}

fn seed_list(text: &str) -> Result<Vec<u64>, String> {
    let bad = || format!("`{text}` is not a seed list: use N, A..B or A,B,C");
    if let Some((a, b)) = text.split_once("..") {
        let (a, b): (u64, u64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if a >= b {
            return Err(format!("seed range `{text}` is empty (A..B needs A < B)"));
        }
        if b - a > MAX_SEEDS {
            return Err(format!(
                "seed range `{text}` has more than 10,000,000 seeds"
            ));
        }
        return Ok((a..b).collect());
    }
    text.split(',')
        .map(|s| s.trim().parse().map_err(|_| bad()))
        .collect()
}

/// Parses `X,Y` metres.
pub fn parse_xy(text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{text}` is not a position: use X,Y in metres");
    let (x, y) = text.split_once(',').ok_or_else(bad)?;
    let (x, y): (f64, f64) = (
        x.trim().parse().map_err(|_| bad())?,
        y.trim().parse().map_err(|_| bad())?,
    );
    if !(x.is_finite() && y.is_finite()) {
        return Err(bad());
    }
    Ok((x, y))
}

/// Parses a comma list of device indices.
pub fn parse_indices(text: &str) -> Result<Indices, String> {
    index_list(text).map(Indices)
}

fn index_list(text: &str) -> Result<Vec<usize>, String> {
    text.split(',')
        .map(|s| {
            s.trim()
                .parse()
                .map_err(|_| format!("`{s}` is not a device index (use 0,3,7)"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_in_every_form() {
        assert_eq!(parse_seeds("3").unwrap().0, [3]);
        assert_eq!(parse_seeds("2..5").unwrap().0, [2, 3, 4]);
        assert_eq!(parse_seeds("1, 5,9").unwrap().0, [1, 5, 9]);
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("a..b").is_err());
        assert!(parse_seeds("-1").is_err());
        assert_eq!(parse_xy("10, 20.5").unwrap(), (10.0, 20.5));
        assert!(parse_xy("10").is_err());
        assert!(parse_xy("nan,1").is_err());
        assert_eq!(parse_indices("0,3").unwrap().0, [0, 3]);
        assert!(parse_indices("0,x").is_err());
    }
}
