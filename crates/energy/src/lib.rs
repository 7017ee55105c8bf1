//! UAV propulsion power, trajectory energy and energy efficiency for the
//! RIS-assisted UAV data-collection model (the paper's eq. 13 and problem P2).
//!
//! ```
//! use ris_uav_energy::{
//!     energy_efficiency_bits_per_kj, trajectory_energy, PaperEq13, PropulsionModel, RotaryWing,
//! };
//!
//! // Zeng, Xu, Zhang 2019, Table I: hover costs 168.49 W.
//! let uav = RotaryWing::zeng2019();
//! let hover = uav.power(0.0)?;
//! assert!((hover - 168.49).abs() < 0.01);
//!
//! // A 3-slot trajectory (4 positions), tau = 1 s: 10 m, then hover, then 10 m.
//! let path = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
//! let energy = trajectory_energy(&uav, &path, 1.0)?;
//! let expected = 2.0 * uav.power(10.0)? + hover;
//! assert!((energy - expected).abs() < 1e-9);
//!
//! // P2's objective: 150 delivered bits for that energy, in bits per kJ.
//! let efficiency = energy_efficiency_bits_per_kj(150.0, energy)?;
//! assert!((efficiency - 150.0 / (energy / 1000.0)).abs() < 1e-9);
//!
//! // The paper's eq. 13 with the same constants lacks Zeng's induced-power
//! // correction k, so it is lower by k W v0 = 8.06 W in hover.
//! let paper = PaperEq13::consistent_with(&uav);
//! assert!((hover - paper.power(0.0)? - 8.06).abs() < 0.01);
//! # Ok::<(), ris_uav_energy::EnergyError>(())
//! ```
//!
//! # Contents
//!
//! * [`PropulsionModel`]: power in W at a horizontal speed; raw speeds are
//!   validated into a [`Speed`] (finite, `0 ..= 1e4` m/s), after which
//!   evaluation is infallible and always finite and positive.
//! * [`RotaryWing`]: Zeng, Xu, Zhang 2019, eq. (12), from physical rotor
//!   parameters ([`RotaryWingParams`], preset = their Table I).
//! * [`PaperEq13`]: the paper's eq. 13 as printed, with its lost speed in the
//!   blade-profile term restored ([`PaperEq13Params`]); how and why it differs
//!   from [`RotaryWing`] is documented there and in
//!   [docs/energy.md](https://github.com/ris-uav/ris-uav/blob/main/docs/energy.md).
//! * [`PropulsionConfig`] / [`Propulsion`]: selecting either model from a
//!   config file.
//! * [`trajectory_energy`], [`speeds_energy`], [`hover_energy`],
//!   [`constant_speed_energy`] and the per-slot [`EnergyMeter`]:
//!   `E = sum_n P(v^n) tau`.
//! * [`energy_efficiency_bits_per_kj`] and [`DeliveredBits`]: problem P2's
//!   objective.
//! * [`characteristic_speeds`]: minimum-power and maximum-range speeds.
//!
//! All quantities are SI: metres, seconds, watts, joules (efficiency in
//! bits per kJ, the unit of the paper's Fig. 8).

mod characteristic;
mod config;
mod efficiency;
mod error;
mod model;
mod paper_eq13;
mod rotary_wing;
mod speed;
mod trajectory;

pub use characteristic::{
    CharacteristicSpeeds, SpeedSearch, characteristic_speeds, max_range_speed, min_power_speed,
};
pub use config::{Propulsion, PropulsionConfig};
pub use efficiency::{DeliveredBits, DeviceBits, energy_efficiency_bits_per_kj};
pub use error::{EnergyError, Result};
pub use model::{PowerTerms, PropulsionModel};
pub use paper_eq13::{PaperEq13, PaperEq13Params, STANDARD_GRAVITY_M_S2};
pub use rotary_wing::{RotaryWing, RotaryWingParams};
pub use speed::Speed;
pub use trajectory::{
    EnergyMeter, MeterReading, constant_speed_energy, hover_energy, speeds_energy,
    trajectory_energy,
};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
