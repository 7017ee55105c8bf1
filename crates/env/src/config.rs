//! [`EnvConfig`]: how the MDP is run on top of a scenario.

use ris_uav_energy::DeliveredBits;
use ris_uav_phase::BcdConfig;
use serde::{Deserialize, Serialize};

use crate::objective::MAX_AOI_PENALTY_SLOTS;
use crate::{AoiPenalty, ChannelKind, EnvError, ObjectiveKind};

/// How the RIS phases of each slot are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PhaseMethod {
    /// BCD, Algorithm 2 of the paper (the default).
    #[default]
    Bcd,
    /// The exact optimum when one device is scheduled (Ren et al. 2022); BCD when
    /// several are (no exact multi-device solver is known to be cheap).
    ExactSingleUser,
    /// The continuous optimum for the strongest scheduled device, rounded to the
    /// codebook.
    QuantisedAlignment,
    /// Uniform random phases each slot (the paper's "Random Θ" baseline).
    Random,
    /// The RIS is ignored: only the direct link carries data (the paper's
    /// "without RIS", as `M = 0`).
    NoRis,
}

/// Optional reward shaping, off by default (the paper's reward is the number of
/// devices whose upload completed in the slot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Shaping {
    /// Adds `weight · Σ_i min(l_i^n, Z_i − U_i) / Z_i` each slot: the share of each
    /// device's data delivered in the slot, counting only bits that still
    /// mattered. It pays for progress toward completions, so a learner sees a
    /// signal before its first served device. `0` = off.
    pub progress_weight: f64,
}

/// How a fleet keeps the scenario's minimum separation `d_min`
/// ([`FleetConfig::min_separation_m`](ris_uav_scenario::FleetConfig)),
/// checked on the positions after every move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SeparationMode {
    /// After all UAVs choose, any UAV whose move would break the separation
    /// hovers instead, repeated until no pair breaks it (hovering everywhere
    /// is safe, so this ends); each such UAV is a blocked move. No two UAVs
    /// are ever closer than `d_min` (the default).
    #[default]
    Shield,
    /// The moves happen; each pair closer than `d_min` after a slot's moves
    /// is a separation violation and costs
    /// [`EnvConfig::separation_penalty`] of the reward.
    Penalty,
}

/// Settings of [`RisUavEnv`](crate::RisUavEnv) beyond the scenario itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// Phase optimisation per slot (the built-ins; a solver of your own goes
    /// to [`RisUavEnv::with_solver`](crate::RisUavEnv::with_solver)).
    pub phases: PhaseMethod,
    /// The channel model (the built-ins; a model of your own goes to
    /// [`RisUavEnv::with_channel_model`](crate::RisUavEnv::with_channel_model)).
    pub channel: ChannelKind,
    /// The reward (the built-ins; an objective of your own goes to
    /// [`RisUavEnv::with_objective`](crate::RisUavEnv::with_objective)).
    pub objective: ObjectiveKind,
    /// The miss penalty `P` of the Age of Information, used by
    /// [`ObjectiveKind::Aoi`] and by the AoI that
    /// [`EpisodeMetrics`](crate::EpisodeMetrics) reports for every objective.
    pub aoi_penalty: AoiPenalty,
    /// BCD settings (used by [`PhaseMethod::Bcd`] and multi-device
    /// [`PhaseMethod::ExactSingleUser`]).
    pub bcd: BcdConfig,
    /// Reward shaping (off by default).
    pub shaping: Shaping,
    /// What the energy-efficiency metric (and [`ObjectiveKind::EnergyEfficiency`])
    /// counts as delivered (P2's `Σ s_i Z_i` by default).
    pub delivered_bits: DeliveredBits,
    /// Record a per-slot trace (allocates per slot; off for training).
    pub record_trace: bool,
    /// How several UAVs keep their minimum separation (shield by default;
    /// nothing to keep with one UAV).
    pub separation: SeparationMode,
    /// Reward lost per pair of UAVs closer than the minimum separation in a
    /// slot, in [`SeparationMode::Penalty`] (default 1, one device's worth
    /// of the paper's reward).
    pub separation_penalty: f64,
}

impl Default for EnvConfig {
    /// The paper's MDP: BCD phases, the paper's channel and reward, no
    /// shaping, no trace; a fleet is shielded, a penalty costs 1.
    fn default() -> Self {
        EnvConfig {
            phases: PhaseMethod::default(),
            channel: ChannelKind::default(),
            objective: ObjectiveKind::default(),
            aoi_penalty: AoiPenalty::default(),
            bcd: BcdConfig::default(),
            shaping: Shaping::default(),
            delivered_bits: DeliveredBits::default(),
            record_trace: false,
            separation: SeparationMode::default(),
            separation_penalty: 1.0,
        }
    }
}

impl EnvConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), EnvError> {
        self.bcd.validate()?;
        if let AoiPenalty::Slots(p) = self.aoi_penalty
            && p > MAX_AOI_PENALTY_SLOTS
        {
            return Err(EnvError::InvalidConfig {
                field: "aoi_penalty.slots",
                value: p.to_string(),
                expected: "at most 1000000 slots (MAX_AOI_PENALTY_SLOTS)",
            });
        }
        let p = self.separation_penalty;
        if !(p.is_finite() && p >= 0.0) {
            return Err(EnvError::InvalidConfig {
                field: "separation_penalty",
                value: p.to_string(),
                expected: "a finite number >= 0",
            });
        }
        let w = self.shaping.progress_weight;
        if !(w.is_finite() && w >= 0.0) {
            return Err(EnvError::InvalidConfig {
                field: "shaping.progress_weight",
                value: w.to_string(),
                expected: "a finite number >= 0",
            });
        }
        Ok(())
    }
}
