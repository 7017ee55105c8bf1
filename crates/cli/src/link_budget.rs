//! `ris-uav link-budget`: the link-budget table of a scenario config.

use ris_uav_channel::{Channel, LinkBudgetSetup, Point3, link_budget};

use crate::args::{ConfigSource, Error, Format};
use crate::output::print_rows;

/// Most distance rows one table may have: 100 000 (`--max-distance-m` over
/// `--step-m`). The rows are allocated, so the cap is checked before they are.
pub const MAX_ROWS: usize = 100_000;

/// Arguments of `link-budget`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    source: ConfigSource,
    /// Number of RIS elements M (default: the config's `ris.elements`).
    #[arg(long)]
    elements: Option<usize>,
    /// Largest horizontal UAV-device distance, metres.
    #[arg(long, default_value_t = 300.0)]
    max_distance_m: f64,
    /// Distance step, metres.
    #[arg(long, default_value_t = 10.0)]
    step_m: f64,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// Prints SNR (dB) and bits per slot against distance, the UAV hovering above the
/// config's RIS and the device moving away along +y (into the paper's area).
pub fn run(args: &Args) -> Result<(), Error> {
    let config = args.source.load()?;
    if !(args.step_m.is_finite() && args.step_m > 0.0) {
        return Err(format!(
            "--step-m must be a positive number of metres, got {}",
            args.step_m
        )
        .into());
    }
    if !(args.max_distance_m.is_finite() && args.max_distance_m >= 0.0) {
        return Err(format!(
            "--max-distance-m must be >= 0 metres, got {}",
            args.max_distance_m
        )
        .into());
    }
    let steps = (args.max_distance_m / args.step_m).floor() as usize;
    if steps >= MAX_ROWS {
        return Err(format!(
            "{} rows asked for, more than {MAX_ROWS}; use a larger --step-m",
            steps.saturating_add(1)
        )
        .into());
    }
    let channel = Channel::new(config.channel.clone())?;
    let ris = Point3::new(config.ris.x_m, config.ris.y_m, config.ris.z_m);
    let setup = LinkBudgetSetup {
        uav: Point3::new(ris.x, ris.y, config.uav.altitude_m),
        ris,
        device_height_m: config.devices.height_m,
        bearing_rad: std::f64::consts::FRAC_PI_2,
        elements: args.elements.unwrap_or(config.ris.elements as usize),
        distances_m: (0..=steps).map(|k| k as f64 * args.step_m).collect(),
    };
    print_rows(&link_budget(&channel, &setup)?, args.format)
}
