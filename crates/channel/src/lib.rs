//! Channel physics of RIS-assisted UAV data collection (eqs. 1-10 of the paper
//! "RIS-Assisted UAV for Timely Data Collection in IoT Networks").
//!
//! A device `i` on the ground sends to a UAV over a direct link (LoS probability
//! eq. 1, gain eqs. 2-3) and over an RIS of `M` elements (channels eqs. 4-7).
//! With the cascaded coefficients `a_m = conj(h_RU[m]) h_Ri[m]` the received
//! amplitude is `h_d + Σ_m a_m e^{jθ_m}`, the SNR is eq. 8 (expanded: eq. 9) and
//! a slot carries `B τ log2(1 + Γ)` bits (eq. 10).
//!
//! ```
//! use ris_uav_channel::{Channel, ChannelBatch, Complex64, DeviceRisChannels, Point3, aligned_phases};
//! use rand::SeedableRng;
//!
//! let channel = Channel::paper();
//! let ris = Point3::new(150.0, 0.0, 1.0);
//! let uav = Point3::new(150.0, 20.0, 50.0);
//! let devices = [Point3::new(140.0, 40.0, 1.0), Point3::new(60.0, 200.0, 1.0)];
//! let m = 100;
//!
//! // Once per scenario: the RIS-device channels of the static devices.
//! let cache = DeviceRisChannels::new(&channel, ris, &devices, m)?;
//! // Once per slot: direct gains and cascaded coefficients, no allocation.
//! let mut batch = ChannelBatch::new(m)?;
//! let mut direct = [Complex64::default(); 2];
//! let mut cascaded = vec![Default::default(); 2 * m];
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1); // used only by sampled LoS states
//! batch.fill(&cache, uav, &[0, 1], &mut rng, &mut direct, &mut cascaded)?;
//!
//! // Device 0 with the RIS phases aligned to it versus all phases zero.
//! let a0 = &cascaded[..m];
//! let mut theta = vec![0.0; m];
//! let h_d = direct[0].re; // the paper's direct gain is real (eqs. 2-3)
//! let unaligned = channel.snr(h_d, a0, &theta)?;
//! aligned_phases(h_d, a0, &mut theta)?;
//! let aligned = channel.snr(h_d, a0, &theta)?;
//! assert!(aligned > unaligned);
//! assert!((aligned - channel.aligned_snr(h_d, a0)).abs() <= 1e-12 * aligned);
//! // The near device gets several bits per slot, the far one almost none.
//! assert!(channel.bits_per_slot(aligned)? > 5.0);
//! assert!(channel.bits_per_slot(channel.snr_of_amplitude(direct[1]))? < 0.1);
//! # Ok::<(), ris_uav_channel::ChannelError>(())
//! ```
//!
//! Modules: [`units`] (dB/dBm conversions), [`geometry`], [`params`]
//! ([`ChannelParams`] and the `paper()` preset), [`direct`] (eqs. 1-3),
//! [`array`](mod@array) (eqs. 5, 7), [`ris`] (eqs. 4, 6, cascaded coefficients), [`snr`]
//! (eqs. 8-10), [`batch`] (per-slot API), [`fading`] (the scattered part of
//! the RIS links, eqs. 4 and 6), [`link_budget`](mod@link_budget).

pub mod array;
pub mod batch;
mod channel;
pub mod direct;
mod error;
pub mod fading;
pub mod geometry;
pub mod link_budget;
pub mod params;
pub mod ris;
pub mod snr;
pub mod units;

#[doc(no_inline)]
pub use array::{MAX_ELEMENTS, array_response};
#[doc(no_inline)]
pub use batch::{ChannelBatch, DeviceRisChannels};
pub use channel::Channel;
#[doc(no_inline)]
pub use direct::{
    DirectGeometry, LinkState, direct_gain_in_state, expected_direct_gain, los_probability,
};
pub use error::ChannelError;
#[doc(no_inline)]
pub use fading::{add_scattered, standard_complex_normal};
#[doc(no_inline)]
pub use geometry::{Point3, distance, horizontal_distance};
#[doc(no_inline)]
pub use link_budget::{LinkBudgetRow, LinkBudgetSetup, link_budget};
#[doc(no_inline)]
pub use params::{ChannelParams, DirectGainModel, DirectHeight};
#[doc(no_inline)]
pub use ris::{RisLink, cascade};
#[doc(no_inline)]
pub use snr::{aligned_amplitude, aligned_phases, received_amplitude};

// Re-exported so callers name the same complex type.
pub use num_complex::Complex64;

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
