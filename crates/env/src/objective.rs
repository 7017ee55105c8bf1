//! [`Objective`]: the seam that turns a slot's events into its reward.
//!
//! The world plays the slot (moves, uploads, completions, expiries, energy)
//! and hands the events to its objective, which says what the slot was worth.
//! The objective never changes the step, so trying another one needs no change
//! to the world. Built-ins ([`ObjectiveKind`] names them in
//! [`EnvConfig`](crate::EnvConfig)):
//!
//! - [`Served`]: the paper's reward, the devices whose upload completed in the
//!   slot (problem P1's `Σ ω_i` summed over the episode).
//! - [`AgeOfInformation`]: minus the age the slot adds, so an episode's
//!   rewards sum to minus the mean Age of Information of its devices.
//! - [`EnergyEfficiency`]: the change of problem P2's bits per kJ, so an
//!   episode's rewards sum to its final energy efficiency.
//!
//! **Age of Information.** Device `i`'s data is generated when its window
//! `(T_i, F_i]` opens. If its last bit arrives in slot `c_i ≤ F_i`, its age at
//! delivery is `A_i = c_i − T_i` slots (1 when it completes in the window's
//! first slot); if it is not complete by `F_i`, `A_i = F_i − T_i + P` with the
//! miss penalty `P` ([`AoiPenalty`]). The reward of slot `n` is
//! `−(1/I) · #{i : T_i < n ≤ F_i, data of i not complete before n}` minus
//! `(1/I) · P_i` for each device that expires incomplete in slot `n`, so the
//! episode's summed reward is `−(1/I) Σ_i A_i`, minus the mean AoI.
//! [`EpisodeMetrics`] reports the mean and the peak AoI whatever the objective.

use std::fmt::Debug;

use ris_uav_energy::{DeliveredBits, DeviceBits, energy_efficiency_bits_per_kj};
use ris_uav_scenario::{Device, Scenario};
use serde::{Deserialize, Serialize};

use crate::{EnvError, EpisodeMetrics};

/// Largest [`AoiPenalty::Slots`]: the longest horizon a scenario may have
/// ([`ris_uav_scenario::MAX_HORIZON_SLOTS`]), so every age `F_i − T_i + P`
/// fits a `u32`.
pub const MAX_AOI_PENALTY_SLOTS: u32 = ris_uav_scenario::MAX_HORIZON_SLOTS;

/// The miss penalty `P` of the Age of Information: what a device whose data
/// never arrives adds to its age beyond its window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum AoiPenalty {
    /// Each device's own window length `F_i − T_i` (the default), so a missed
    /// device counts twice its window.
    #[default]
    WindowLength,
    /// The same number of slots for every device (at most
    /// [`MAX_AOI_PENALTY_SLOTS`]).
    Slots(u32),
}

impl AoiPenalty {
    /// `P_i` of `device`, in slots.
    pub fn slots_for(self, device: &Device) -> u32 {
        match self {
            AoiPenalty::WindowLength => device.deadline - device.window_start,
            AoiPenalty::Slots(p) => p,
        }
    }
}

/// The built-in objectives, by name (the config surface of [`Objective`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ObjectiveKind {
    /// [`Served`], the paper's (the default).
    #[default]
    Served,
    /// [`AgeOfInformation`], with the miss penalty of
    /// [`EnvConfig::aoi_penalty`](crate::EnvConfig::aoi_penalty).
    Aoi,
    /// [`EnergyEfficiency`], counting what
    /// [`EnvConfig::delivered_bits`](crate::EnvConfig::delivered_bits) says.
    EnergyEfficiency,
}

impl ObjectiveKind {
    /// Every built-in.
    pub const ALL: [ObjectiveKind; 3] = [
        ObjectiveKind::Served,
        ObjectiveKind::Aoi,
        ObjectiveKind::EnergyEfficiency,
    ];

    /// The name used on the command line and in reports (`served`, `aoi`,
    /// `energy-efficiency`).
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::Served => "served",
            ObjectiveKind::Aoi => "aoi",
            ObjectiveKind::EnergyEfficiency => "energy-efficiency",
        }
    }

    /// The built-in called `name`.
    pub fn from_name(name: &str) -> Result<Self, EnvError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| EnvError::InvalidConfig {
                field: "objective",
                value: name.to_string(),
                expected: "served, aoi or energy-efficiency",
            })
    }

    /// The objective of this kind with the given settings.
    pub fn build(self, aoi_penalty: AoiPenalty, delivered: DeliveredBits) -> Box<dyn Objective> {
        match self {
            ObjectiveKind::Served => Box::new(Served),
            ObjectiveKind::Aoi => Box::new(AgeOfInformation {
                penalty: aoi_penalty,
            }),
            ObjectiveKind::EnergyEfficiency => Box::new(EnergyEfficiency { delivered }),
        }
    }
}

/// What happened in one slot, as the world hands it to its [`Objective`]:
/// the uploads, completions, expiries and the energy, and the episode state
/// after the slot. Lists are computed on demand, so an objective pays only for
/// what it reads.
#[derive(Debug, Clone, Copy)]
pub struct SlotEvents<'a> {
    pub(crate) slot: u32,
    pub(crate) devices: &'a [Device],
    pub(crate) senders: &'a [usize],
    pub(crate) bits: &'a [f64],
    /// `U_i` of each sender before the slot, in `senders` order.
    pub(crate) fetched_before: &'a [f64],
    pub(crate) fetched: &'a [f64],
    pub(crate) completed_at: &'a [Option<u32>],
    pub(crate) served_now: u32,
    pub(crate) energy_j: f64,
    pub(crate) episode_energy_j: f64,
    pub(crate) episode_energy_before_j: f64,
}

impl<'a> SlotEvents<'a> {
    /// The slot `n` just played (`1..=N`).
    pub fn slot(&self) -> u32 {
        self.slot
    }

    /// The scenario's devices.
    pub fn devices(&self) -> &'a [Device] {
        self.devices
    }

    /// `(device, bits)` of every device that sent in the slot (eq. 10's
    /// `l_i^n`), in schedule order.
    pub fn uploads(&self) -> impl Iterator<Item = (usize, f64)> + 'a {
        self.senders.iter().copied().zip(self.bits.iter().copied())
    }

    /// Devices whose upload completed in this slot.
    pub fn completed(&self) -> impl Iterator<Item = usize> + 'a {
        let (n, done) = (self.slot, self.completed_at);
        self.senders
            .iter()
            .copied()
            .filter(move |&i| done[i] == Some(n))
    }

    /// Number of devices whose upload completed in this slot.
    pub fn served_now(&self) -> u32 {
        self.served_now
    }

    /// Devices whose window closed with this slot (`F_i = n`) with their data
    /// incomplete: they expired.
    pub fn expired(&self) -> impl Iterator<Item = usize> + 'a {
        let (n, done) = (self.slot, self.completed_at);
        self.devices
            .iter()
            .enumerate()
            .filter(move |(i, d)| d.deadline == n && done[*i].is_none())
            .map(|(i, _)| i)
    }

    /// Devices whose window is open in this slot (`T_i < n ≤ F_i`) and whose
    /// data was not complete at its start (those completing in it included).
    pub fn waiting(&self) -> usize {
        let n = self.slot;
        self.devices
            .iter()
            .zip(self.completed_at)
            .filter(|(d, c)| d.is_active(n) && c.is_none_or(|c| c == n))
            .count()
    }

    /// Bits received so far from each device, this slot's included (`U_i^n`).
    pub fn fetched(&self) -> &'a [f64] {
        self.fetched
    }

    /// The slot in which each device completed, this slot's completions
    /// included.
    pub fn completed_at(&self) -> &'a [Option<u32>] {
        self.completed_at
    }

    /// Propulsion energy of this slot, joules (eq. 13 over `τ`).
    pub fn energy_j(&self) -> f64 {
        self.energy_j
    }

    /// Propulsion energy of the episode so far, this slot's included, joules.
    pub fn episode_energy_j(&self) -> f64 {
        self.episode_energy_j
    }

    /// Propulsion energy of the episode before this slot, joules (exactly what
    /// the metrics reported after the previous slot).
    pub fn episode_energy_before_j(&self) -> f64 {
        self.episode_energy_before_j
    }

    /// Bits received from device `i` before this slot (`U_i^{n−1}`), exactly
    /// as they stood.
    pub fn fetched_before(&self, i: usize) -> f64 {
        self.senders
            .iter()
            .position(|&s| s == i)
            .map_or(self.fetched[i], |k| self.fetched_before[k])
    }
}

/// What a slot is worth: the reward seam. Implement it (and `Clone`; the
/// [`CloneObjective`] supertrait then comes for free) to learn or evaluate
/// toward an objective of your own.
///
/// The world adds its optional [`Shaping`](crate::Shaping) on top, and checks
/// what a user's objective returns: a NaN or infinite reward stops the
/// episode with [`EnvError::Seam`].
pub trait Objective: Debug + Send + Sync + CloneObjective {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// The reward of the slot described by `events`.
    fn reward(&self, events: &SlotEvents<'_>) -> f64;

    /// The episode's value in the objective's own unit (served devices, mean
    /// AoI in slots, bits per kJ), from its metrics.
    fn summary(&self, metrics: &EpisodeMetrics) -> f64;

    /// Whether a larger [`summary`](Self::summary) is better (`false` for AoI).
    fn higher_is_better(&self) -> bool {
        true
    }

    /// What completing device `device`'s upload in slot `slot` is worth to
    /// the UAV that completed it, for an objective whose episode value is,
    /// up to a term no action changes, the sum of such credits: each UAV of
    /// a fleet can then be rewarded with its own completions
    /// ([`AgentReward::Own`](crate::AgentReward::Own)). `None` (the default)
    /// when the objective does not split that way.
    fn completion_credit(&self, devices: &[Device], device: usize, slot: u32) -> Option<f64> {
        let _ = (devices, device, slot);
        None
    }
}

/// Cloning behind a `Box<dyn Objective>`. Implemented for every `Clone`
/// objective.
pub trait CloneObjective {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Objective>;
}

impl<T: Objective + Clone + 'static> CloneObjective for T {
    fn clone_box(&self) -> Box<dyn Objective> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn Objective> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The paper's reward: the number of devices whose upload completed in the
/// slot, so an episode sums to its served count.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Served;

impl Objective for Served {
    fn name(&self) -> &str {
        "served"
    }

    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        f64::from(events.served_now)
    }

    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        f64::from(metrics.served)
    }

    /// 1: the served count is the number of completions.
    fn completion_credit(&self, _: &[Device], _: usize, _: u32) -> Option<f64> {
        Some(1.0)
    }
}

/// Minus the Age of Information the slot adds (module docs), so an episode
/// sums to minus its mean AoI.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AgeOfInformation {
    /// The miss penalty `P`.
    pub penalty: AoiPenalty,
}

impl Objective for AgeOfInformation {
    fn name(&self) -> &str {
        "aoi"
    }

    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        let count = events.devices.len().max(1) as f64;
        let missed: u64 = events
            .expired()
            .map(|i| u64::from(self.penalty.slots_for(&events.devices[i])))
            .sum();
        -((events.waiting() as f64 + missed as f64) / count)
    }

    /// The episode's mean AoI as [`EpisodeMetrics`] reports it, with the
    /// world's [`EnvConfig::aoi_penalty`](crate::EnvConfig::aoi_penalty):
    /// give this objective the same penalty.
    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        metrics.mean_aoi_slots
    }

    fn higher_is_better(&self) -> bool {
        false
    }

    /// The age the completion saves against a miss, `(F_i − c + P_i) / I`
    /// for a completion in slot `c`: minus the mean AoI is
    /// `−(1/I) Σ_i (F_i − T_i + P_i)`, set by the scenario, plus these
    /// credits summed over the served devices.
    fn completion_credit(&self, devices: &[Device], device: usize, slot: u32) -> Option<f64> {
        let d = devices.get(device)?;
        let saved = f64::from(d.deadline) - f64::from(slot) + f64::from(self.penalty.slots_for(d));
        Some(saved / devices.len() as f64)
    }
}

/// The change of problem P2's energy efficiency (bits per kJ) in the slot:
/// `EE_n − EE_{n−1}`, each exactly the efficiency the metrics report after
/// slots `n` and `n − 1`, so an episode sums to its final energy efficiency
/// up to the rounding of the sum (0 before any energy is spent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EnergyEfficiency {
    /// What counts as delivered.
    pub delivered: DeliveredBits,
}

impl Objective for EnergyEfficiency {
    fn name(&self) -> &str {
        "energy-efficiency"
    }

    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        let after = delivered_bits(
            self.delivered,
            events.devices,
            events.fetched,
            events.completed_at,
        );
        // The tally before the slot, exactly as it stood: each device's bits
        // then, and the completions of earlier slots.
        let n = events.slot;
        let before_tally = events.devices.iter().enumerate().map(|(i, d)| DeviceBits {
            required_bits: d.data_bits,
            received_bits: events.fetched_before(i),
            served: events.completed_at[i].is_some_and(|c| c < n),
        });
        let before = self.delivered.count_each(before_tally).unwrap_or(0.0);
        let efficiency = |bits: f64, energy: f64| {
            energy_efficiency_bits_per_kj(bits.max(0.0), energy).unwrap_or(0.0)
        };
        efficiency(after, events.episode_energy_j)
            - efficiency(before, events.episode_energy_before_j)
    }

    /// The episode's efficiency as [`EpisodeMetrics`] reports it, counting
    /// what the world's
    /// [`EnvConfig::delivered_bits`](crate::EnvConfig::delivered_bits) says:
    /// give this objective the same rule.
    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        metrics.energy_efficiency_bits_per_kj
    }
}

/// P2's numerator: the bits `rule` counts as delivered (no allocation; `0`
/// for an invalid tally, which the world's own bits never are).
pub(crate) fn delivered_bits(
    rule: DeliveredBits,
    devices: &[Device],
    fetched: &[f64],
    completed_at: &[Option<u32>],
) -> f64 {
    let tally = devices
        .iter()
        .zip(fetched)
        .zip(completed_at)
        .map(|((d, &u), c)| DeviceBits {
            required_bits: d.data_bits,
            received_bits: u,
            served: c.is_some(),
        });
    rule.count_each(tally).unwrap_or(0.0)
}

/// Each device's Age of Information so far after slot `n` (module docs): its
/// age at delivery if complete, `F_i − T_i + P_i` once expired, and the slots
/// its window has been open otherwise.
pub(crate) fn age_of(device: &Device, completed: Option<u32>, n: u32, penalty: AoiPenalty) -> u32 {
    match completed {
        Some(c) => c - device.window_start,
        None if device.deadline <= n => {
            device.deadline - device.window_start + penalty.slots_for(device)
        }
        None => n.saturating_sub(device.window_start),
    }
}

/// `(mean, peak)` AoI over the devices of `scenario` after slot `n`.
pub(crate) fn aoi_summary(
    scenario: &Scenario,
    completed_at: &[Option<u32>],
    n: u32,
    penalty: AoiPenalty,
) -> (f64, u32) {
    let (mut total, mut peak) = (0u64, 0u32);
    for (d, &c) in scenario.devices.iter().zip(completed_at) {
        let a = age_of(d, c, n, penalty);
        total += u64::from(a);
        peak = peak.max(a);
    }
    (total as f64 / scenario.devices.len().max(1) as f64, peak)
}
