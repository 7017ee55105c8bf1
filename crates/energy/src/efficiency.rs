//! UAV energy efficiency, the objective of problem (P2): delivered bits per
//! unit of propulsion energy, in bits per kJ (the unit of the paper's Fig. 8).

use serde::{Deserialize, Serialize};

use crate::error::{EnergyError, Result, non_negative_finite, positive_finite};

/// What the numerator of the energy efficiency counts.
///
/// The paper's (P2) objective is `sum_i s_i Z_i / E_total`: the data sizes of
/// the served devices only ([`DeliveredBits::ServedDevices`], the default).
/// [`DeliveredBits::AllReceived`] counts every bit received, including the
/// partial uploads of devices that were never completed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum DeliveredBits {
    /// `sum_i s_i Z_i`: the data size `Z_i` of every served device (`s_i = 1`).
    #[default]
    ServedDevices,
    /// `sum_i U_i`: all bits received from every device, served or not.
    AllReceived,
}

/// One device's bit tally at the end of an episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceBits {
    /// `Z_i`: the bits the device had to deliver.
    pub required_bits: f64,
    /// `U_i`: the bits actually received from it.
    pub received_bits: f64,
    /// `s_i`: whether it counts as served (delivered `Z_i` within its window;
    /// the caller decides).
    pub served: bool,
}

impl DeliveredBits {
    /// The numerator over `devices`, in bits.
    ///
    /// ```
    /// use ris_uav_energy::{DeliveredBits, DeviceBits};
    /// let devices = [
    ///     DeviceBits { required_bits: 50.0, received_bits: 53.0, served: true },
    ///     DeviceBits { required_bits: 50.0, received_bits: 20.0, served: false },
    /// ];
    /// assert_eq!(DeliveredBits::ServedDevices.count(&devices).unwrap(), 50.0);
    /// assert_eq!(DeliveredBits::AllReceived.count(&devices).unwrap(), 73.0);
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidDeviceBits`] for a negative or non-finite count.
    pub fn count(self, devices: &[DeviceBits]) -> Result<f64> {
        self.count_each(devices.iter().copied())
    }

    /// [`count`](Self::count) over any sequence of tallies, without collecting
    /// them first (same sum, same order, same errors).
    ///
    /// ```
    /// use ris_uav_energy::{DeliveredBits, DeviceBits};
    /// let tally = (1..=3).map(|k| DeviceBits {
    ///     required_bits: 10.0,
    ///     received_bits: f64::from(k) * 5.0,
    ///     served: k >= 2,
    /// });
    /// assert_eq!(DeliveredBits::ServedDevices.count_each(tally).unwrap(), 20.0);
    /// ```
    ///
    /// # Errors
    /// As [`count`](Self::count).
    pub fn count_each(self, devices: impl IntoIterator<Item = DeviceBits>) -> Result<f64> {
        let mut total = 0.0;
        for (index, d) in devices.into_iter().enumerate() {
            for (field, value) in [
                ("required_bits", d.required_bits),
                ("received_bits", d.received_bits),
            ] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(EnergyError::InvalidDeviceBits {
                        index,
                        field,
                        value,
                    });
                }
            }
            total += match self {
                DeliveredBits::ServedDevices if d.served => d.required_bits,
                DeliveredBits::ServedDevices => 0.0,
                DeliveredBits::AllReceived => d.received_bits,
            };
        }
        Ok(total)
    }
}

/// Energy efficiency `bits / E`, in bits per kJ (the objective of (P2)).
///
/// ```
/// use ris_uav_energy::energy_efficiency_bits_per_kj;
/// // 500 bits for 100 kJ:
/// assert_eq!(energy_efficiency_bits_per_kj(500.0, 1.0e5).unwrap(), 5.0);
/// assert!(energy_efficiency_bits_per_kj(500.0, 0.0).is_err());
/// ```
///
/// # Errors
/// [`EnergyError::InvalidParameter`] if `delivered_bits` is negative or not
/// finite (`delivered_bits`), or `energy_j` is not positive and finite
/// (`energy_j`; a zero energy is an error, not an infinite efficiency).
pub fn energy_efficiency_bits_per_kj(delivered_bits: f64, energy_j: f64) -> Result<f64> {
    let bits = non_negative_finite("delivered_bits", delivered_bits)?;
    let energy_j = positive_finite("energy_j", energy_j)?;
    let efficiency = bits / energy_j * 1000.0;
    if efficiency.is_finite() {
        Ok(efficiency)
    } else {
        // Only for subnormal-scale energies.
        Err(EnergyError::InvalidParameter {
            field: "energy_j",
            value: energy_j,
            requirement: "large enough for a finite bits/kJ ratio",
        })
    }
}
