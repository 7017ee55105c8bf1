//! [`ScenarioConfig`]: one document describing a whole experiment world.

use ris_uav_channel::{ChannelParams, MAX_ELEMENTS};
use ris_uav_energy::PropulsionConfig;
use serde::{Deserialize, Serialize};

use crate::ScenarioError;
use crate::error::{FieldError, FieldErrors};

/// Largest number of devices a config may ask for.
pub const MAX_DEVICES: u32 = 10_000;
/// Largest horizon, in slots, a config may ask for.
pub const MAX_HORIZON_SLOTS: u32 = 1_000_000;
/// Largest number of UAV channels a config may ask for.
pub const MAX_CHANNELS: u32 = 64;
/// Largest number of UAVs a config may ask for.
pub const MAX_UAVS: u32 = 16;

/// A whole experiment world: area, time, devices, RIS, UAV, radio and channel.
///
/// Every section and field is optional in a document: what is missing takes the
/// [`paper`](ScenarioConfig::paper) preset's value, and unknown fields are
/// rejected. Call [`validate`](Self::validate) (generation does) before use.
///
/// The device transmit power `P`, the noise `σ²`, the bandwidth `B`, the slot
/// length `τ`, the wavelength `λ` and the RIS element spacing `ζ` live in the
/// `[channel]` section ([`ChannelParams`]), the one place the model reads them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioConfig {
    /// The rectangular service area.
    pub area: AreaConfig,
    /// The time horizon.
    pub time: TimeConfig,
    /// The IoT devices.
    pub devices: DeviceConfig,
    /// The reconfigurable intelligent surface.
    pub ris: RisConfig,
    /// The UAV (every UAV of the fleet: altitude, speed, propulsion); its
    /// start is the one UAV's, and the centre of a fleet's default spread.
    pub uav: UavConfig,
    /// How many UAVs fly, where they start and how far apart they keep (one
    /// UAV, the paper's, by default; absent from a document that keeps it).
    #[serde(skip_serializing_if = "FleetConfig::is_single")]
    pub fleet: FleetConfig,
    /// Radio resources.
    pub radio: RadioConfig,
    /// Channel model parameters (eqs. 1-10), including `P`, `σ²`, `B`, `τ`, `λ`, `ζ`.
    pub channel: ChannelParams,
}

/// The service area `[0, X] × [0, Y]` (constraints P1 eqs. con4-con5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AreaConfig {
    /// Extent `X` along x, metres.
    pub size_x_m: f64,
    /// Extent `Y` along y, metres.
    pub size_y_m: f64,
}

impl Default for AreaConfig {
    /// The paper's 300 m × 300 m.
    fn default() -> Self {
        AreaConfig {
            size_x_m: 300.0,
            size_y_m: 300.0,
        }
    }
}

/// The time horizon. The slot length `τ` is `channel.slot_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeConfig {
    /// Number of slots `N`; slots are numbered `1..=N`.
    pub horizon_slots: u32,
}

impl Default for TimeConfig {
    /// `N = 100` (the paper gives none; its Fig. 4 shows deadlines up to 82).
    fn default() -> Self {
        TimeConfig { horizon_slots: 100 }
    }
}

/// The data size `Z_i` of each device.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum DataSize {
    /// Every device has this many bits.
    Fixed(f64),
    /// Each device draws its size uniformly from `[min, max)` bits.
    Uniform {
        /// Smallest size, bits.
        min: f64,
        /// Largest size, bits.
        max: f64,
    },
}

/// How the activation start `T_i` of each device is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Activation {
    /// `T_i` uniform over the integers `0..=N - L` (`L` the window length), so each
    /// window `(T_i, T_i + L]` lies inside the horizon (the paper: "their active
    /// periods are uniformly distributed").
    Uniform,
}

/// The IoT devices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeviceConfig {
    /// Number of devices `I`.
    pub count: u32,
    /// Antenna height `z_i`, metres.
    pub height_m: f64,
    /// Data size `Z_i`, bits.
    pub data_bits: DataSize,
    /// Length `L` of the active window `(T_i, F_i]`, slots (`F_i = T_i + L`). The
    /// paper's data lifetime of 10 s at `τ = 1 s` is 10 slots.
    pub window_slots: u32,
    /// How the window starts `T_i` are drawn.
    pub activation: Activation,
}

impl Default for DeviceConfig {
    /// The paper's 50 devices at 1 m with 50 bits each and a 10-slot lifetime.
    fn default() -> Self {
        DeviceConfig {
            count: 50,
            height_m: 1.0,
            data_bits: DataSize::Fixed(50.0),
            window_slots: 10,
            activation: Activation::Uniform,
        }
    }
}

/// The RIS: a uniform linear array along the x axis (eqs. 5, 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RisConfig {
    /// `x_R`, metres; inside the area.
    pub x_m: f64,
    /// `y_R`, metres; inside the area.
    pub y_m: f64,
    /// `z_R`, metres.
    pub z_m: f64,
    /// Number of elements `M`; `0` means no RIS.
    pub elements: u32,
    /// Control bits `b` of each element, `Q = 2^b` phase levels, in `1..=8`.
    pub bits: u32,
}

impl Default for RisConfig {
    /// `M = 100`, `b = 2`, `z_R = 1 m` (paper) at the middle of the area's
    /// southern edge, `(150, 0)` (the paper does not place it; see
    /// [docs/parameters.md](https://github.com/ris-uav/ris-uav/blob/main/docs/parameters.md)).
    fn default() -> Self {
        RisConfig {
            x_m: 150.0,
            y_m: 0.0,
            z_m: 1.0,
            elements: 100,
            bits: 2,
        }
    }
}

/// The UAV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavConfig {
    /// Flight altitude `z_U`, metres.
    pub altitude_m: f64,
    /// Flight speed of one move, m/s; a move covers `V = speed · τ` metres
    /// (constraint P1 eq. con3).
    pub speed_m_s: f64,
    /// Start position x, metres; inside the area.
    pub start_x_m: f64,
    /// Start position y, metres; inside the area.
    pub start_y_m: f64,
    /// Propulsion power model (eq. 13 or Zeng et al. 2019).
    pub propulsion: PropulsionConfig,
}

impl Default for UavConfig {
    /// `z_U = 50 m` (paper), 10 m/s (near the minimum-power speed of Zeng's
    /// rotary-wing UAV), starting at the area's centre.
    fn default() -> Self {
        UavConfig {
            altitude_m: 50.0,
            speed_m_s: 10.0,
            start_x_m: 150.0,
            start_y_m: 150.0,
            propulsion: PropulsionConfig::default(),
        }
    }
}

/// The fleet: `U` UAVs of the [`UavConfig`] kind, each with its own start,
/// its own `C` channels and its own propulsion energy (the paper's future
/// work; `U = 1` is the paper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FleetConfig {
    /// Number of UAVs `U`, 1 to [`MAX_UAVS`].
    pub uavs: u32,
    /// Start `[x, y]` of each UAV in metres, inside the area; empty: the
    /// default spread ([`ScenarioConfig::uav_starts`]).
    pub starts: Vec<[f64; 2]>,
    /// Minimum horizontal separation `d_min` between any two UAVs, metres
    /// (0: none). The starts must keep it.
    pub min_separation_m: f64,
}

impl Default for FleetConfig {
    /// One UAV, no separation rule: the paper.
    fn default() -> Self {
        FleetConfig {
            uavs: 1,
            starts: Vec::new(),
            min_separation_m: 0.0,
        }
    }
}

impl FleetConfig {
    /// Whether this is the paper's fleet of one UAV with nothing else set.
    pub fn is_single(&self) -> bool {
        *self == FleetConfig::default()
    }
}

/// Radio resources of the UAV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadioConfig {
    /// Number of FDMA channels `C`: at most `C` devices per slot (P1 eq. con6).
    pub channels: u32,
}

impl Default for RadioConfig {
    /// The paper's `C = 3`.
    fn default() -> Self {
        RadioConfig { channels: 3 }
    }
}

impl ScenarioConfig {
    /// The paper preset: its simulation-parameter table plus the documented
    /// choices for what it leaves open ([docs/parameters.md](https://github.com/ris-uav/ris-uav/blob/main/docs/parameters.md)).
    pub fn paper() -> Self {
        ScenarioConfig::default()
    }

    /// The trajectory figure (Fig. 4): 10 devices of 60 bits, `M = 50`.
    pub fn fig4() -> Self {
        let mut c = ScenarioConfig::paper();
        c.devices.count = 10;
        c.devices.data_bits = DataSize::Fixed(60.0);
        c.ris.elements = 50;
        c
    }

    /// Distance one move covers, `V = speed · τ`, metres.
    pub fn move_distance_m(&self) -> f64 {
        self.uav.speed_m_s * self.channel.slot_s
    }

    /// The multi-UAV preset: the paper's world with 100 devices and 3 UAVs
    /// kept at least 20 m (two moves) apart.
    pub fn multi_uav() -> Self {
        let mut c = ScenarioConfig::paper();
        c.devices.count = 100;
        c.fleet = FleetConfig {
            uavs: 3,
            starts: Vec::new(),
            min_separation_m: 20.0,
        };
        c
    }

    /// Where each UAV starts, `[x, y]` in metres: [`FleetConfig::starts`]
    /// when given, else the default spread. One UAV starts at
    /// `(uav.start_x_m, uav.start_y_m)` (the paper); `U >= 2` start evenly
    /// on the circle of radius `min(X, Y) / 4` around that point (the first
    /// on its +x side), each clamped into the area.
    pub fn uav_starts(&self) -> Vec<[f64; 2]> {
        if !self.fleet.starts.is_empty() {
            return self.fleet.starts.clone();
        }
        spread(
            self.fleet.uavs,
            [self.uav.start_x_m, self.uav.start_y_m],
            self.area.size_x_m.min(self.area.size_y_m) / 4.0,
            [self.area.size_x_m, self.area.size_y_m],
        )
    }

    /// Checks every field and returns every problem at once
    /// ([`ScenarioError::Invalid`]), each naming its dotted path, the value and
    /// the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let mut errs = Vec::new();
        let mut positive = |path: &str, v: f64| {
            if !(v.is_finite() && v > 0.0) {
                errs.push(FieldError::new(path, v, "a finite number > 0"));
            }
        };
        positive("area.size_x_m", self.area.size_x_m);
        positive("area.size_y_m", self.area.size_y_m);
        positive("uav.altitude_m", self.uav.altitude_m);
        positive("uav.speed_m_s", self.uav.speed_m_s);

        let mut in_range = |path: &str, v: u32, lo: u32, hi: u32| {
            if !(lo..=hi).contains(&v) {
                errs.push(FieldError::new(
                    path,
                    v,
                    format!("an integer in {lo}..={hi}"),
                ));
            }
        };
        in_range(
            "time.horizon_slots",
            self.time.horizon_slots,
            1,
            MAX_HORIZON_SLOTS,
        );
        in_range("devices.count", self.devices.count, 1, MAX_DEVICES);
        in_range(
            "devices.window_slots",
            self.devices.window_slots,
            1,
            self.time.horizon_slots.max(1),
        );
        in_range("ris.bits", self.ris.bits, 1, 8);
        in_range("ris.elements", self.ris.elements, 0, MAX_ELEMENTS as u32);
        in_range("radio.channels", self.radio.channels, 1, MAX_CHANNELS);

        let h = self.devices.height_m;
        if !(h.is_finite()
            && h >= 0.0
            && (h < self.uav.altitude_m || !self.uav.altitude_m.is_finite()))
        {
            errs.push(FieldError::new(
                "devices.height_m",
                h,
                "a finite number >= 0 below uav.altitude_m",
            ));
        }
        match self.devices.data_bits {
            DataSize::Fixed(z) => {
                if !(z.is_finite() && z > 0.0) {
                    errs.push(FieldError::new(
                        "devices.data_bits.fixed",
                        z,
                        "a finite number > 0",
                    ));
                }
            }
            DataSize::Uniform { min, max } => {
                if !(min.is_finite() && min > 0.0) {
                    errs.push(FieldError::new(
                        "devices.data_bits.uniform.min",
                        min,
                        "a finite number > 0",
                    ));
                }
                if !(max.is_finite() && max >= min) {
                    errs.push(FieldError::new(
                        "devices.data_bits.uniform.max",
                        max,
                        "a finite number >= devices.data_bits.uniform.min",
                    ));
                }
            }
        }

        let (x_max, y_max) = (self.area.size_x_m, self.area.size_y_m);
        let mut inside = |path: &str, v: f64, hi: f64, axis: &str| {
            if !(v.is_finite() && v >= 0.0 && v <= hi) {
                errs.push(FieldError::new(
                    path,
                    v,
                    format!("a number in [0, area.size_{axis}_m = {hi}]"),
                ));
            }
        };
        inside("ris.x_m", self.ris.x_m, x_max, "x");
        inside("ris.y_m", self.ris.y_m, y_max, "y");
        inside("uav.start_x_m", self.uav.start_x_m, x_max, "x");
        inside("uav.start_y_m", self.uav.start_y_m, y_max, "y");
        if !(self.ris.z_m.is_finite() && self.ris.z_m >= 0.0) {
            errs.push(FieldError::new(
                "ris.z_m",
                self.ris.z_m,
                "a finite number >= 0",
            ));
        }

        self.fleet_errors(&mut errs);

        if let Err(e) = self.uav.propulsion.validate() {
            errs.push(propulsion_field_error(&e));
        }
        if let Err(e) = self.channel.validate() {
            errs.push(channel_field_error(&e));
        }

        if errs.is_empty() {
            Ok(())
        } else {
            Err(ScenarioError::Invalid(FieldErrors(errs)))
        }
    }
}

impl ScenarioConfig {
    /// The fleet's problems: its size, its separation, its starts (one per
    /// UAV, inside the area, at least `d_min` apart).
    fn fleet_errors(&self, errs: &mut Vec<FieldError>) {
        let f = &self.fleet;
        if !(1..=MAX_UAVS).contains(&f.uavs) {
            errs.push(FieldError::new(
                "fleet.uavs",
                f.uavs,
                format!("an integer in 1..={MAX_UAVS}"),
            ));
        }
        let d_min = f.min_separation_m;
        if !(d_min.is_finite() && d_min >= 0.0) {
            errs.push(FieldError::new(
                "fleet.min_separation_m",
                d_min,
                "a finite number >= 0",
            ));
        }
        if !f.starts.is_empty() && f.starts.len() != f.uavs as usize {
            errs.push(FieldError::new(
                "fleet.starts",
                format!("{} positions", f.starts.len()),
                format!("none (the default spread) or one per UAV ({})", f.uavs),
            ));
        }
        let size = [self.area.size_x_m, self.area.size_y_m];
        for (u, start) in f.starts.iter().enumerate() {
            for (axis, (v, hi)) in ["x", "y"].into_iter().zip(start.iter().zip(size)) {
                if !(v.is_finite() && *v >= 0.0 && *v <= hi) {
                    errs.push(FieldError::new(
                        format!("fleet.starts[{u}].{axis}"),
                        v,
                        format!("a number in [0, area.size_{axis}_m = {hi}]"),
                    ));
                }
            }
        }
        let size_ok = size.iter().all(|v| v.is_finite() && *v > 0.0);
        let fleet_ok = (1..=MAX_UAVS).contains(&f.uavs)
            && d_min.is_finite()
            && (f.starts.is_empty() || f.starts.len() == f.uavs as usize);
        if !(size_ok && fleet_ok) {
            return;
        }
        let at = self.uav_starts();
        for (a, p) in at.iter().enumerate() {
            for (b, q) in at.iter().enumerate().skip(a + 1) {
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                if d < d_min {
                    errs.push(FieldError::new(
                        "fleet.starts",
                        format!("UAVs {a} and {b} start {d} m apart"),
                        format!("starts at least fleet.min_separation_m = {d_min} m apart"),
                    ));
                    return;
                }
            }
        }
    }
}

/// `count` points evenly on the circle of `radius` around `centre` (the
/// first on its +x side), each clamped into `[0, size]`; one point is the
/// centre.
fn spread(count: u32, centre: [f64; 2], radius: f64, size: [f64; 2]) -> Vec<[f64; 2]> {
    if count <= 1 {
        return vec![centre; count as usize];
    }
    (0..count)
        .map(|u| {
            let angle = std::f64::consts::TAU * f64::from(u) / f64::from(count);
            [
                (centre[0] + radius * angle.cos()).clamp(0.0, size[0]),
                (centre[1] + radius * angle.sin()).clamp(0.0, size[1]),
            ]
        })
        .collect()
}

/// Maps a propulsion-parameter error onto the `uav.propulsion.` path.
fn propulsion_field_error(e: &ris_uav_energy::EnergyError) -> FieldError {
    match e {
        ris_uav_energy::EnergyError::InvalidParameter {
            field,
            value,
            requirement,
        } => FieldError::new(format!("uav.propulsion.{field}"), value, *requirement),
        other => FieldError::new("uav.propulsion", "(see reason)", other.to_string()),
    }
}

/// Maps a channel-parameter error onto the `channel.` path of this document.
fn channel_field_error(e: &ris_uav_channel::ChannelError) -> FieldError {
    match e {
        ris_uav_channel::ChannelError::InvalidParameter {
            field,
            value,
            reason,
        } => FieldError::new(format!("channel.{field}"), value, *reason),
        other => FieldError::new("channel", "(see reason)", other.to_string()),
    }
}
