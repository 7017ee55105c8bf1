//! `ris-uav channel`: our channel model's coefficients for other tools.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, ChannelBatch, Complex64, DeviceRisChannels, Point3};
use ris_uav_scenario::{Scenario, ScenarioConfig};
use serde::{Deserialize, Serialize};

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
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true, required_unless_present = "jsonl")]
    uav: Option<(f64, f64)>,
    /// Device indices, comma-separated (e.g. 0,3,7).
    #[arg(long, value_parser = parse_indices, required_unless_present = "jsonl")]
    devices: Option<Indices>,
    /// Serve a stream instead: one request per line of standard input,
    /// `{"uav": [x, y], "devices": [i, ..], "seed": s}` (`seed` optional, default
    /// 0), one compact JSON answer per line of standard output, in order; a bad
    /// line gets `{"line": N, "error": ..}` and the stream goes on (exit code 1
    /// at the end if any line failed). The world comes from `--config` or
    /// `--preset`.
    #[arg(long, conflicts_with_all = ["uav", "devices", "seed"])]
    jsonl: bool,
}

/// One request of a `--jsonl` stream.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    uav: [f64; 2],
    devices: Vec<usize>,
    #[serde(default)]
    seed: u64,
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

/// A world's channels, for the requests of one scenario seed.
struct World {
    seed: u64,
    scenario: Scenario,
    cache: DeviceRisChannels,
}

/// The channel model of one config, answering requests.
struct Coefficients {
    config: ScenarioConfig,
    channel: Channel,
    batch: ChannelBatch,
    world: Option<World>,
}

impl Coefficients {
    fn new(config: ScenarioConfig) -> Result<Self, Error> {
        let channel = Channel::new(config.channel.clone())?;
        let batch = ChannelBatch::new(config.ris.elements as usize)?;
        Ok(Coefficients {
            config,
            channel,
            batch,
            world: None,
        })
    }

    /// The coefficients of `indices` with the UAV at `uav` (X, Y) in world `seed`.
    fn answer(&mut self, seed: u64, uav: (f64, f64), indices: &[usize]) -> Result<Output, Error> {
        if indices.is_empty() {
            return Err("`devices` needs at least one device index".into());
        }
        if !(uav.0.is_finite() && uav.1.is_finite()) {
            return Err(format!("`uav` = [{}, {}]: not finite", uav.0, uav.1).into());
        }
        let m = self.config.ris.elements as usize;
        if self.world.as_ref().is_none_or(|w| w.seed != seed) {
            let scenario = Scenario::generate(&self.config, seed)?;
            let cache = DeviceRisChannels::new(
                &self.channel,
                scenario.ris_position(),
                &scenario.device_positions(),
                m,
            )?;
            self.world = Some(World {
                seed,
                scenario,
                cache,
            });
        }
        let world = self.world.as_ref().ok_or("internal: no world")?;
        let uav = Point3::new(uav.0, uav.1, self.config.uav.altitude_m);
        let k = indices.len();
        let (mut direct, mut cascaded) = (
            vec![Complex64::default(); k],
            vec![Complex64::default(); k * m],
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.batch.fill(
            &world.cache,
            uav,
            indices,
            &mut rng,
            &mut direct,
            &mut cascaded,
        )?;
        let devices = indices
            .iter()
            .enumerate()
            .map(|(row, &i)| {
                let p = world.scenario.devices[i].position;
                DeviceChannel {
                    index: i,
                    position_m: [p.x, p.y, p.z],
                    // The paper's direct gain is real (eqs. 2-3).
                    direct_gain: direct[row].re,
                    cascaded: cascaded[row * m..(row + 1) * m]
                        .iter()
                        .map(|a| [a.re, a.im])
                        .collect(),
                }
            })
            .collect();
        let ris = world.scenario.ris_position();
        Ok(Output {
            uav_m: [uav.x, uav.y, uav.z],
            ris_m: [ris.x, ris.y, ris.z],
            elements: m,
            snr_scale: self.channel.snr_scale(),
            bits_scale: self.channel.bandwidth_slot_product(),
            devices,
        })
    }
}

/// Prints the coefficients as JSON (one request, or a stream with `--jsonl`).
pub fn run(args: &Args) -> Result<(), Error> {
    let config = args.source.load()?;
    let mut model = Coefficients::new(config.clone())?;
    if args.jsonl {
        return crate::jsonl::serve_stdio(|| {
            // One model per thread; the config was checked above.
            let mut model = Coefficients::new(config.clone()).map_err(|e| e.to_string());
            move |line: &str| {
                let model = model.as_mut().map_err(|e| e.clone())?;
                let request: Request =
                    serde_json::from_str(line).map_err(|e| format!("bad channel request: {e}"))?;
                let (x, y) = (request.uav[0], request.uav[1]);
                model
                    .answer(request.seed, (x, y), &request.devices)
                    .and_then(|o| Ok(serde_json::to_string(&o)?))
                    .map_err(|e| e.to_string())
            }
        });
    }
    let (Some(uav), Some(devices)) = (args.uav, &args.devices) else {
        return Err("--uav and --devices are needed (or --jsonl)".into());
    };
    emit_json(&model.answer(args.seed, uav, &devices.0)?)
}
