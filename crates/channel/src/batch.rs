//! The per-slot batch API: for one UAV position, the direct gains and the
//! `K × M` cascaded coefficients of a set of devices, written into caller-owned
//! buffers without allocating.
//!
//! `h_RU` depends only on the UAV position, so it is computed once per call;
//! `h_Ri` depends only on the (static) device, so [`DeviceRisChannels`] computes
//! it once per scenario, and a slot then costs `M` conjugate products per device.
//! Both paths run the same code as the one-link functions
//! ([`Channel::direct_gain`], [`Channel::cascaded_coefficients`]) and give
//! bit-identical results.

use num_complex::Complex64;
use rand::Rng;

use crate::array::check_elements;
use crate::ris::{cascade_in_place, cascade_unchecked};
use crate::{Channel, ChannelError, Point3};

/// RIS-device channels `h_Ri` (eq. 6) of a fixed device set, precomputed once.
/// Holds the [`Channel`] they were computed with, so they cannot be mixed with
/// another parameter set.
///
/// ```
/// use ris_uav_channel::{Channel, DeviceRisChannels, Point3};
/// let (channel, ris) = (Channel::paper(), Point3::new(150.0, 0.0, 1.0));
/// let devices = [Point3::new(140.0, 40.0, 1.0), Point3::new(60.0, 200.0, 1.0)];
/// let cache = DeviceRisChannels::new(&channel, ris, &devices, 64)?;
/// assert_eq!((cache.len(), cache.elements(), cache.ris()), (2, 64, ris));
/// assert_eq!((cache.channel(), cache.devices()), (&channel, &devices[..]));
/// assert!(!cache.is_empty());
/// assert!(DeviceRisChannels::new(&channel, ris, &[], 64)?.is_empty());
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceRisChannels {
    channel: Channel,
    ris: Point3,
    elements: usize,
    devices: Vec<Point3>,
    /// Row-major `len × elements`.
    h_ri: Vec<Complex64>,
}

impl DeviceRisChannels {
    /// Computes `h_Ri` for every device in `devices` with `M = elements`.
    pub fn new(
        channel: &Channel,
        ris: Point3,
        devices: &[Point3],
        elements: usize,
    ) -> Result<Self, ChannelError> {
        check_elements(elements)?;
        let ris = ris.checked("ris")?;
        let mut h_ri = vec![Complex64::default(); devices.len() * elements];
        for (k, &device) in devices.iter().enumerate() {
            let device = device.checked("device")?;
            let row = &mut h_ri[k * elements..(k + 1) * elements];
            channel
                .ris_link_unchecked(ris, device)
                .fill_channel_unchecked(row);
        }
        Ok(Self {
            channel: channel.clone(),
            ris,
            elements,
            devices: devices.to_vec(),
            h_ri,
        })
    }

    /// The channel model these vectors belong to.
    #[must_use]
    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The RIS position.
    #[must_use]
    pub fn ris(&self) -> Point3 {
        self.ris
    }

    /// Number of RIS elements `M`.
    #[must_use]
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// Number of devices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.devices.len()
    }

    /// Whether there are no devices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.devices.is_empty()
    }

    /// Device positions.
    #[must_use]
    pub fn devices(&self) -> &[Point3] {
        &self.devices
    }

    /// `h_Ri` of device `device` (length `M`), or `None` if out of range.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Complex64, DeviceRisChannels, Point3};
    /// let channel = Channel::paper();
    /// let (ris, device) = (Point3::new(150.0, 0.0, 1.0), Point3::new(140.0, 40.0, 1.0));
    /// let cache = DeviceRisChannels::new(&channel, ris, &[device], 8)?;
    /// let mut h_ri = [Complex64::default(); 8];
    /// channel.ris_device_channel(ris, device, &mut h_ri)?; // eq. 6
    /// assert_eq!(cache.h_ri(0), Some(&h_ri[..])); // bit for bit
    /// assert_eq!(cache.h_ri(1), None);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn h_ri(&self, device: usize) -> Option<&[Complex64]> {
        (device < self.len())
            .then(|| &self.h_ri[device * self.elements..(device + 1) * self.elements])
    }
}

/// Reusable workspace of the batch API (holds `h_RU`).
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelBatch {
    h_ru: Vec<Complex64>,
}

impl ChannelBatch {
    /// A workspace for `M = elements` RIS elements.
    pub fn new(elements: usize) -> Result<Self, ChannelError> {
        check_elements(elements)?;
        Ok(Self {
            h_ru: vec![Complex64::default(); elements],
        })
    }

    /// Number of RIS elements `M`.
    ///
    /// ```
    /// use ris_uav_channel::{ChannelBatch, MAX_ELEMENTS};
    /// assert_eq!(ChannelBatch::new(100)?.elements(), 100);
    /// assert!(ChannelBatch::new(MAX_ELEMENTS + 1).is_err());
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn elements(&self) -> usize {
        self.h_ru.len()
    }

    /// The UAV-RIS channel `h_RU` (eq. 4) of the last successful fill.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelBatch, Complex64, DeviceRisChannels, Point3};
    /// use rand::SeedableRng;
    /// let channel = Channel::paper();
    /// let (ris, uav) = (Point3::new(150.0, 0.0, 1.0), Point3::new(150.0, 20.0, 50.0));
    /// let cache = DeviceRisChannels::new(&channel, ris, &[Point3::new(140.0, 40.0, 1.0)], 8)?;
    /// let mut batch = ChannelBatch::new(8)?;
    /// let (mut direct, mut cascaded) = ([Complex64::default()], [Complex64::default(); 8]);
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    /// batch.fill(&cache, uav, &[0], &mut rng, &mut direct, &mut cascaded)?;
    /// let mut h_ru = [Complex64::default(); 8];
    /// channel.ris_uav_channel(ris, uav, &mut h_ru)?;
    /// assert_eq!(batch.h_ru(), &h_ru[..]);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn h_ru(&self) -> &[Complex64] {
        &self.h_ru
    }

    /// For the UAV at `uav`, writes the direct coefficient of each device in
    /// `indices` into `direct[k]` (the real gain of eq. 2 or 3, as the
    /// channel's [`DirectGainModel`](crate::DirectGainModel) says, as the
    /// complex `h_d` of eq. 8 that the phase optimisers take) and its cascaded
    /// coefficients `a_m` into row `k` of the row-major `cascaded`
    /// (`indices.len() × M`). In sampled mode one `f64` is drawn from `rng`
    /// per device, in `indices` order.
    ///
    /// Errors (before writing anything) on a non-finite UAV position, an index
    /// out of range, wrong buffer lengths, or a cache with a different `M`.
    pub fn fill<R: Rng + ?Sized>(
        &mut self,
        devices: &DeviceRisChannels,
        uav: Point3,
        indices: &[usize],
        rng: &mut R,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), ChannelError> {
        let m = self.elements();
        if devices.elements() != m {
            return Err(ChannelError::BufferLength {
                name: "ChannelBatch elements",
                expected: devices.elements(),
                got: m,
            });
        }
        let uav = uav.checked("uav")?;
        check_buffers(indices.len(), m, direct, cascaded)?;
        if let Some(&index) = indices.iter().find(|&&i| i >= devices.len()) {
            return Err(ChannelError::DeviceIndexOutOfRange {
                index,
                len: devices.len(),
            });
        }

        let channel = devices.channel();
        channel
            .ris_link_unchecked(devices.ris(), uav)
            .fill_channel_unchecked(&mut self.h_ru);
        for (d, &i) in direct.iter_mut().zip(indices) {
            let g = channel.direct_geometry_unchecked(uav, devices.devices[i]);
            *d = Complex64::new(channel.direct_gain_at(&g, rng), 0.0);
        }
        if m > 0 {
            for (row, &i) in cascaded.chunks_exact_mut(m).zip(indices) {
                cascade_unchecked(&self.h_ru, &devices.h_ri[i * m..(i + 1) * m], row);
            }
        }
        Ok(())
    }

    /// As [`fill`](Self::fill), but from raw device positions, computing each
    /// `h_Ri` on the fly (no precomputed [`DeviceRisChannels`]).
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelBatch, Complex64, Point3};
    /// use rand::SeedableRng;
    /// let channel = Channel::paper();
    /// let (ris, uav) = (Point3::new(150.0, 0.0, 1.0), Point3::new(150.0, 20.0, 50.0));
    /// let devices = [Point3::new(140.0, 40.0, 1.0), Point3::new(60.0, 200.0, 1.0)];
    /// let mut batch = ChannelBatch::new(16)?;
    /// let (mut direct, mut cascaded) = ([Complex64::default(); 2], [Complex64::default(); 32]);
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1); // not drawn from: eq. 3
    /// let (h_d, a) = (&mut direct[..], &mut cascaded[..]);
    /// batch.fill_from_positions(&channel, ris, uav, &devices, &mut rng, h_d, a)?;
    /// // Bit for bit the one-link functions' values.
    /// assert_eq!(direct[1].re, channel.expected_direct_gain(uav, devices[1])?);
    /// assert_eq!(cascaded[16..], channel.cascaded_coefficients(ris, uav, devices[1], 16)?[..]);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn fill_from_positions<R: Rng + ?Sized>(
        &mut self,
        channel: &Channel,
        ris: Point3,
        uav: Point3,
        devices: &[Point3],
        rng: &mut R,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), ChannelError> {
        let m = self.elements();
        let ris = ris.checked("ris")?;
        let uav = uav.checked("uav")?;
        check_buffers(devices.len(), m, direct, cascaded)?;
        for &device in devices {
            device.checked("device")?;
        }

        channel
            .ris_link_unchecked(ris, uav)
            .fill_channel_unchecked(&mut self.h_ru);
        for (d, &device) in direct.iter_mut().zip(devices) {
            let g = channel.direct_geometry_unchecked(uav, device);
            *d = Complex64::new(channel.direct_gain_at(&g, rng), 0.0);
        }
        if m > 0 {
            for (row, &device) in cascaded.chunks_exact_mut(m).zip(devices) {
                channel
                    .ris_link_unchecked(ris, device)
                    .fill_channel_unchecked(row);
                cascade_in_place(&self.h_ru, row);
            }
        }
        Ok(())
    }
}

fn check_buffers(
    count: usize,
    elements: usize,
    direct: &[Complex64],
    cascaded: &[Complex64],
) -> Result<(), ChannelError> {
    if direct.len() != count {
        return Err(ChannelError::BufferLength {
            name: "direct",
            expected: count,
            got: direct.len(),
        });
    }
    if cascaded.len() != count * elements {
        return Err(ChannelError::BufferLength {
            name: "cascaded",
            expected: count * elements,
            got: cascaded.len(),
        });
    }
    Ok(())
}
