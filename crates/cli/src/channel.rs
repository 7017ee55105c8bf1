//! `ris-uav channel`: our channel model's coefficients for other tools.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav::channel::{Channel, ChannelBatch, Complex64, DeviceRisChannels, Point3};
use ris_uav::scenario::Scenario;
use serde::Serialize;

use crate::args::{ConfigSource, Error, Indices, parse_indices, parse_xy};
use crate::output::emit_json;

/// Arguments of `channel`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    source: ConfigSource,
    /// Scenario seed: which generated world's devices to use. With a sampled
    /// LoS model (`channel.direct_gain = "sampled"`) it also seeds the LoS draws
    /// of this one call (a stream of its own, not an episode's).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// UAV position X,Y in metres (at the config's altitude).
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true)]
    uav: (f64, f64),
    /// Device indices, comma-separated (e.g. 0,3,7).
    #[arg(long, value_parser = parse_indices)]
    devices: Indices,
}

#[derive(Serialize)]
struct DeviceChannel {
    index: usize,
    position_m: [f64; 3],
    /// Direct gain `h_{U,i}` (eq. 3, or a sampled state, eq. 2), amplitude.
    direct_gain: f64,
    /// `a_m = conj(h_RU[m]) h_Ri[m]` as `[re, im]`, m = 0..M.
    cascaded: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct Output {
    uav_m: [f64; 3],
    ris_m: [f64; 3],
    elements: usize,
    /// `P / sigma^2`, linear: the SNR of device i is `snr_scale |h_d + sum_m a_m e^{j theta_m}|^2`.
    snr_scale: f64,
    /// `B tau`: bits per slot are `bits_scale log2(1 + SNR)`.
    bits_scale: f64,
    devices: Vec<DeviceChannel>,
}

/// Prints the coefficients as JSON.
pub fn run(args: &Args) -> Result<(), Error> {
    let config = args.source.load()?;
    let indices = &args.devices.0;
    if indices.is_empty() {
        return Err("--devices needs at least one device index".into());
    }
    let scenario = Scenario::generate(&config, args.seed)?;
    let channel = Channel::new(config.channel.clone())?;
    let m = config.ris.elements as usize;
    let uav = Point3::new(args.uav.0, args.uav.1, config.uav.altitude_m);
    let cache = DeviceRisChannels::new(
        &channel,
        scenario.ris_position(),
        &scenario.device_positions(),
        m,
    )?;
    let mut batch = ChannelBatch::new(m)?;
    let k = indices.len();
    let (mut gains, mut cascaded) = (vec![0.0; k], vec![Complex64::default(); k * m]);
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    batch.fill(&cache, uav, indices, &mut rng, &mut gains, &mut cascaded)?;
    let devices = indices
        .iter()
        .enumerate()
        .map(|(row, &i)| {
            let p = scenario.devices[i].position;
            DeviceChannel {
                index: i,
                position_m: [p.x, p.y, p.z],
                direct_gain: gains[row],
                cascaded: cascaded[row * m..(row + 1) * m]
                    .iter()
                    .map(|a| [a.re, a.im])
                    .collect(),
            }
        })
        .collect();
    let ris = scenario.ris_position();
    let out = Output {
        uav_m: [uav.x, uav.y, uav.z],
        ris_m: [ris.x, ris.y, ris.z],
        elements: m,
        snr_scale: channel.snr_scale(),
        bits_scale: channel.bandwidth_slot_product(),
        devices,
    };
    emit_json(&out)
}
