//! What an episode produced: per-slot records and episode metrics.

use serde::{Deserialize, Serialize};

use crate::Move;

/// Per-step details returned in [`Transition::info`](ris_uav_rl::Transition::info).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub struct SlotInfo {
    /// The slot `n` just played (`1..=N`).
    pub slot: u32,
    /// Devices whose upload completed in this slot (the paper's reward).
    pub served_now: u32,
    /// Bits received in this slot, all devices.
    pub bits: f64,
    /// Scheduled devices that could not send (asleep, expired or finished, or
    /// taken by an earlier UAV of a fleet): each wastes its channel for the
    /// slot.
    pub wasted_channels: u32,
    /// The move would have left the area, so the UAV stayed (Algorithm 1).
    pub blocked_move: bool,
    /// The phase objective `Σ_k log2(1 + Γ_k)` of the slot's scheduled devices.
    pub phase_objective: f64,
    /// Propulsion energy of the slot, joules (eq. 13 over `τ`), all UAVs.
    pub energy_j: f64,
    /// UAVs whose move the separation shield turned into hovering.
    pub blocked_moves: u32,
    /// Pairs of UAVs closer than the minimum separation after the moves
    /// ([`SeparationMode::Penalty`](crate::SeparationMode::Penalty)).
    pub separation_violations: u32,
    /// Channels wasted on a device that an earlier UAV (in UAV order)
    /// scheduled in the same slot (also counted in `wasted_channels`).
    pub contested_channels: u32,
}

/// One scheduled device's share of a slot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeviceSlot {
    /// Device index.
    pub device: usize,
    /// SNR `Γ_i^n` (eq. 8), linear.
    pub snr: f64,
    /// Bits `l_i^n` (eq. 10).
    pub bits: f64,
}

/// One slot of the trace (with [`EnvConfig::record_trace`](crate::EnvConfig::record_trace)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotRecord {
    /// The slot `n`.
    pub slot: u32,
    /// UAV position `(x_U^n, y_U^n)` after the move, metres.
    pub position: [f64; 2],
    /// The move asked for.
    pub movement: Move,
    /// The schedule as given.
    pub schedule: Vec<usize>,
    /// The scheduled devices that could send, with their SNR and bits.
    pub sent: Vec<DeviceSlot>,
    /// Devices completed in this slot.
    pub completed: Vec<usize>,
    /// The step's summary.
    pub info: SlotInfo,
    /// With several UAVs, each UAV's position after the move, move and
    /// schedule, in UAV order (`position`, `movement` and `schedule` above
    /// are the first UAV's); empty for one UAV.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fleet: Vec<FleetSlot>,
}

/// One UAV's part of a slot in a [`SlotRecord`] of a fleet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetSlot {
    /// Its position `(x_u^n, y_u^n)` after the move, metres.
    pub position: [f64; 2],
    /// The move asked for.
    pub movement: Move,
    /// The schedule as given.
    pub schedule: Vec<usize>,
}

/// What a fleet of UAVs did in an episode so far
/// ([`RisUavEnv::fleet_metrics`](crate::RisUavEnv::fleet_metrics)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub struct FleetMetrics {
    /// Number of UAVs `U`.
    pub uavs: u32,
    /// The smallest horizontal distance between two UAVs at any slot
    /// boundary of the episode, the start included, metres (`None` for one
    /// UAV).
    pub min_separation_m: Option<f64>,
    /// Moves the separation shield turned into hovering.
    pub blocked_moves: u32,
    /// Pairs of UAVs closer than the minimum separation, summed over the
    /// slots (penalty mode).
    pub separation_violations: u32,
    /// Channels wasted on devices an earlier UAV scheduled in the same slot.
    pub contested_channels: u32,
    /// Each UAV's propulsion energy, joules, in UAV order.
    pub energy_j: Vec<f64>,
}

/// Metrics of an episode so far (final once the episode ended). Non-exhaustive:
/// metrics grow; outside this crate start from `EpisodeMetrics::default()`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub struct EpisodeMetrics {
    /// Slots played.
    pub slots: u32,
    /// Devices in the scenario `I`.
    pub devices: u32,
    /// Devices served: `Σ ω_i` of P1.
    pub served: u32,
    /// `served / devices`.
    pub served_share: f64,
    /// All bits received, served or not (`Σ U_i`).
    pub bits_received: f64,
    /// Data of the served devices (`Σ s_i Z_i`).
    pub bits_served: f64,
    /// Propulsion energy, joules.
    pub energy_j: f64,
    /// Distance flown, metres.
    pub distance_m: f64,
    /// P2's energy efficiency in bits per kJ, counting what
    /// [`EnvConfig::delivered_bits`](crate::EnvConfig::delivered_bits) says; `0`
    /// before the first slot (no energy spent yet).
    pub energy_efficiency_bits_per_kj: f64,
    /// Mean Age of Information over the devices, slots
    /// ([`objective`](crate::objective) defines it; while the episode runs,
    /// the age so far).
    #[serde(default)]
    pub mean_aoi_slots: f64,
    /// Largest Age of Information of a device, slots.
    #[serde(default)]
    pub peak_aoi_slots: u32,
    /// Sum of the rewards (equals `served` with the default objective and no
    /// shaping).
    pub total_reward: f64,
}
