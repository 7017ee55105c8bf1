//! Propulsion energy of a trajectory: `E = sum_n P(v^n) tau`.
//!
//! A trajectory of `n + 1` positions `p^0 .. p^n` has `n` slots; slot `k`
//! (zero-based) is the move from `p^k` to `p^{k+1}`, flown at the constant
//! speed `v^k = |p^{k+1} - p^k| / tau`, so it costs `P(v^k) tau`. A slot with
//! zero displacement is hovering and costs `P(0) tau`. Positions are
//! `[f64; 2]` (the paper's fixed-altitude UAV) or `[f64; 3]`; for 3-D points
//! the full Euclidean distance is used, which matches the level-flight models
//! only when the altitude is constant.

use crate::error::{EnergyError, Result, non_negative_finite, positive_finite};
use crate::model::PropulsionModel;
use crate::speed::Speed;
use serde::{Deserialize, Serialize};

/// What an [`EnergyMeter`] has counted: enough to put a meter back exactly
/// where it was ([`EnergyMeter::reading`], [`EnergyMeter::resume_from`]), for
/// environments whose episodes are checkpointed mid-flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeterReading {
    /// Hover (zero-speed) slots.
    pub hover_slots: u64,
    /// Slots flown at a positive speed.
    pub moving_slots: u64,
    /// Energy of the moving slots, J (their sum, in the order added).
    pub moving_energy_j: f64,
    /// Distance flown, m.
    pub distance_m: f64,
}

/// Accumulates propulsion energy one slot at a time, without allocating: the
/// per-slot counterpart of [`trajectory_energy`], for an environment that
/// steps the UAV slot by slot.
///
/// Hover slots are counted, not summed, so `n` hover slots cost exactly
/// `n * (P(0) * tau)` in floating point.
///
/// ```
/// use ris_uav_energy::{EnergyMeter, PropulsionModel, RotaryWing};
/// let uav = RotaryWing::zeng2019();
/// let mut meter = EnergyMeter::new(uav, 1.0).unwrap();
/// meter.add_hover();
/// meter.add_move(&[0.0, 0.0], &[10.0, 0.0]).unwrap(); // 10 m in 1 s
/// let expected = uav.power(0.0).unwrap() + uav.power(10.0).unwrap();
/// assert!((meter.energy_j() - expected).abs() < 1e-9);
/// assert_eq!(meter.slots(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyMeter<M> {
    model: M,
    tau_s: f64,
    hover_slot_energy_j: f64,
    hover_slots: u64,
    moving_slots: u64,
    moving_energy_j: f64,
    distance_m: f64,
}

impl<M: PropulsionModel> EnergyMeter<M> {
    /// A meter with zero energy for `model` and slot length `tau_s` seconds.
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] (`tau_s`) unless `tau_s` is positive
    /// and finite.
    pub fn new(model: M, tau_s: f64) -> Result<Self> {
        let tau_s = positive_finite("tau_s", tau_s)?;
        let hover_slot_energy_j = model.hover_power() * tau_s;
        Ok(EnergyMeter {
            model,
            tau_s,
            hover_slot_energy_j,
            hover_slots: 0,
            moving_slots: 0,
            moving_energy_j: 0.0,
            distance_m: 0.0,
        })
    }

    /// Adds one hover slot; returns its energy `P(0) tau` in J.
    pub fn add_hover(&mut self) -> f64 {
        self.hover_slots += 1;
        self.hover_slot_energy_j
    }

    /// Adds one slot flown at a validated speed; returns its energy in J.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, PropulsionModel, RotaryWing, Speed};
    /// let uav = RotaryWing::zeng2019();
    /// let mut meter = EnergyMeter::new(uav, 2.0)?;
    /// let v = Speed::new(10.0)?;
    /// assert_eq!(meter.add_speed_at(v), uav.power_at(v) * 2.0); // P(v) tau
    /// meter.add_speed_at(Speed::ZERO); // zero speed: a hover slot
    /// assert_eq!((meter.slots(), meter.hover_slots()), (2, 1));
    /// assert_eq!(meter.distance_m(), 20.0);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn add_speed_at(&mut self, speed: Speed) -> f64 {
        if speed.is_hover() {
            return self.add_hover();
        }
        let energy = self.model.power_at(speed) * self.tau_s;
        self.moving_slots += 1;
        self.moving_energy_j += energy;
        self.distance_m += speed.get() * self.tau_s;
        energy
    }

    /// Adds one slot flown at `speed_m_s`; returns its energy in J.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, PropulsionModel, RotaryWing};
    /// let uav = RotaryWing::zeng2019();
    /// let mut meter = EnergyMeter::new(uav, 1.0)?;
    /// let energy = meter.add_speed(15.0)?;
    /// assert_eq!(energy, uav.power(15.0)?);
    /// assert!(meter.add_speed(-1.0).is_err());
    /// assert_eq!((meter.energy_j(), meter.slots()), (energy, 1)); // unchanged by the error
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidSpeed`]; the meter is unchanged on error.
    pub fn add_speed(&mut self, speed_m_s: f64) -> Result<f64> {
        Speed::new(speed_m_s).map(|v| self.add_speed_at(v))
    }

    /// Adds one slot covering `distance_m` metres; returns its energy in J.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, PropulsionModel, RotaryWing};
    /// let uav = RotaryWing::zeng2019();
    /// let mut meter = EnergyMeter::new(uav, 2.0)?;
    /// // 30 m in a 2 s slot is 15 m/s for 2 s.
    /// assert!((meter.add_distance(30.0)? - 2.0 * uav.power(15.0)?).abs() < 1e-12);
    /// assert_eq!(meter.add_distance(0.0)?, 2.0 * uav.hover_power()); // no move: hover
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] (`distance_m`) if the distance is
    /// negative or not finite, [`EnergyError::InvalidSpeed`] if
    /// `distance_m / tau` exceeds [`Speed::MAX_M_S`]; the meter is unchanged
    /// on error.
    pub fn add_distance(&mut self, distance_m: f64) -> Result<f64> {
        let d = non_negative_finite("distance_m", distance_m)?;
        self.add_speed(d / self.tau_s)
    }

    /// Adds the slot that moves the UAV from `from` to `to`; returns its
    /// energy in J.
    ///
    /// # Errors
    /// [`EnergyError::InvalidPosition`] (index 0 for `from`, 1 for `to`) for a
    /// non-finite coordinate, [`EnergyError::InvalidSpeed`] for a speed above
    /// [`Speed::MAX_M_S`]; the meter is unchanged on error.
    pub fn add_move<const D: usize>(&mut self, from: &[f64; D], to: &[f64; D]) -> Result<f64> {
        check_position(0, from)?;
        check_position(1, to)?;
        self.add_speed(distance(from, to) / self.tau_s)
    }

    /// Total energy so far, in J.
    pub fn energy_j(&self) -> f64 {
        self.hover_slots as f64 * self.hover_slot_energy_j + self.moving_energy_j
    }

    /// Number of slots added.
    pub fn slots(&self) -> u64 {
        self.hover_slots + self.moving_slots
    }

    /// Number of hover (zero-speed) slots added.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 1.0)?;
    /// meter.add_hover();
    /// meter.add_move(&[5.0, 5.0], &[5.0, 5.0])?; // no displacement
    /// meter.add_speed(8.0)?;
    /// assert_eq!((meter.hover_slots(), meter.slots()), (2, 3));
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn hover_slots(&self) -> u64 {
        self.hover_slots
    }

    /// Distance flown so far, in m.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 0.5)?;
    /// meter.add_move(&[0.0, 0.0, 50.0], &[3.0, 4.0, 50.0])?; // 5 m
    /// meter.add_speed(10.0)?; // 10 m/s for 0.5 s
    /// meter.add_hover();
    /// assert_eq!(meter.distance_m(), 10.0);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn distance_m(&self) -> f64 {
        self.distance_m
    }

    /// Flight time so far, `slots * tau`, in s.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 0.5)?;
    /// meter.add_hover();
    /// meter.add_speed(12.0)?;
    /// meter.add_hover();
    /// assert_eq!(meter.duration_s(), 1.5);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn duration_s(&self) -> f64 {
        self.slots() as f64 * self.tau_s
    }

    /// The slot length tau, in s.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// assert_eq!(EnergyMeter::new(RotaryWing::zeng2019(), 0.5)?.tau_s(), 0.5);
    /// assert!(EnergyMeter::new(RotaryWing::zeng2019(), 0.0).is_err());
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn tau_s(&self) -> f64 {
        self.tau_s
    }

    /// The propulsion model.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, PropulsionModel, RotaryWing};
    /// let uav = RotaryWing::zeng2019();
    /// let mut meter = EnergyMeter::new(uav, 1.0)?;
    /// assert_eq!(meter.model(), &uav);
    /// assert_eq!(meter.add_hover(), meter.model().hover_power()); // P(0) tau, tau = 1 s
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Back to zero energy and zero slots (same model and tau).
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 2.0)?;
    /// meter.add_hover();
    /// meter.add_speed(10.0)?;
    /// meter.reset();
    /// assert_eq!((meter.energy_j(), meter.slots(), meter.distance_m()), (0.0, 0, 0.0));
    /// assert_eq!(meter.tau_s(), 2.0);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn reset(&mut self) {
        self.hover_slots = 0;
        self.moving_slots = 0;
        self.moving_energy_j = 0.0;
        self.distance_m = 0.0;
    }

    /// What the meter has counted so far.
    pub fn reading(&self) -> MeterReading {
        MeterReading {
            hover_slots: self.hover_slots,
            moving_slots: self.moving_slots,
            moving_energy_j: self.moving_energy_j,
            distance_m: self.distance_m,
        }
    }

    /// Puts back the counts of `reading` (same model and tau): the meter then
    /// goes on exactly as the one the reading was taken from.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyMeter, RotaryWing};
    /// let mut meter = EnergyMeter::new(RotaryWing::zeng2019(), 1.0)?;
    /// meter.add_hover();
    /// meter.add_speed(10.0)?;
    /// let mut copy = EnergyMeter::new(RotaryWing::zeng2019(), 1.0)?;
    /// copy.resume_from(meter.reading())?;
    /// assert_eq!(copy.add_speed(5.0)?, meter.add_speed(5.0)?);
    /// assert_eq!(copy, meter);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] (`moving_energy_j` or `distance_m`)
    /// for a negative or non-finite value; the meter is unchanged on error.
    pub fn resume_from(&mut self, reading: MeterReading) -> Result<()> {
        non_negative_finite("moving_energy_j", reading.moving_energy_j)?;
        non_negative_finite("distance_m", reading.distance_m)?;
        self.hover_slots = reading.hover_slots;
        self.moving_slots = reading.moving_slots;
        self.moving_energy_j = reading.moving_energy_j;
        self.distance_m = reading.distance_m;
        Ok(())
    }
}

/// Energy in J of the trajectory through `positions` (one per slot boundary,
/// so `positions.len() - 1` slots; zero or one position is zero slots and
/// zero energy) with slot length `tau_s`.
///
/// # Errors
/// [`EnergyError::InvalidParameter`] (`tau_s`), [`EnergyError::InvalidPosition`]
/// for a non-finite coordinate, [`EnergyError::InvalidSlotSpeed`] for a slot
/// faster than [`Speed::MAX_M_S`].
pub fn trajectory_energy<M: PropulsionModel, const D: usize>(
    model: &M,
    positions: &[[f64; D]],
    tau_s: f64,
) -> Result<f64> {
    let mut meter = EnergyMeter::new(model, tau_s)?;
    for (index, p) in positions.iter().enumerate() {
        check_position(index, p)?;
    }
    for (slot, pair) in positions.windows(2).enumerate() {
        if let [from, to] = pair {
            let v = distance(from, to) / tau_s;
            let speed =
                Speed::new(v).map_err(|_| EnergyError::InvalidSlotSpeed { slot, value: v })?;
            meter.add_speed_at(speed);
        }
    }
    Ok(meter.energy_j())
}

/// Energy in J of one slot per entry of `speeds_m_s` (each slot flown at that
/// speed for `tau_s`).
///
/// ```
/// use ris_uav_energy::{speeds_energy, EnergyError, PropulsionModel, RotaryWing};
/// let uav = RotaryWing::zeng2019();
/// let energy = speeds_energy(&uav, &[0.0, 10.0, 10.0], 0.5)?;
/// let expected = 0.5 * (uav.hover_power() + 2.0 * uav.power(10.0)?); // sum_n P(v^n) tau
/// assert!((energy - expected).abs() < 1e-9);
/// let bad = speeds_energy(&uav, &[5.0, -1.0], 1.0);
/// assert_eq!(bad, Err(EnergyError::InvalidSlotSpeed { slot: 1, value: -1.0 }));
/// # Ok::<(), EnergyError>(())
/// ```
///
/// # Errors
/// [`EnergyError::InvalidParameter`] (`tau_s`), [`EnergyError::InvalidSlotSpeed`]
/// naming the first bad slot.
pub fn speeds_energy<M: PropulsionModel>(model: &M, speeds_m_s: &[f64], tau_s: f64) -> Result<f64> {
    let mut meter = EnergyMeter::new(model, tau_s)?;
    for (slot, &v) in speeds_m_s.iter().enumerate() {
        let speed = Speed::new(v).map_err(|_| EnergyError::InvalidSlotSpeed { slot, value: v })?;
        meter.add_speed_at(speed);
    }
    Ok(meter.energy_j())
}

/// Energy in J of hovering for `slots` slots of `tau_s`: `slots * (P(0) * tau)`.
///
/// ```
/// use ris_uav_energy::{hover_energy, PropulsionModel, RotaryWing};
/// let uav = RotaryWing::zeng2019();
/// let minute = hover_energy(&uav, 60, 1.0)?;
/// assert_eq!(minute, 60.0 * uav.hover_power());
/// assert!((minute - 60.0 * 168.49).abs() < 1.0); // about 10.1 kJ
/// # Ok::<(), ris_uav_energy::EnergyError>(())
/// ```
///
/// # Errors
/// [`EnergyError::InvalidParameter`] (`tau_s`).
pub fn hover_energy<M: PropulsionModel>(model: &M, slots: u64, tau_s: f64) -> Result<f64> {
    let tau_s = positive_finite("tau_s", tau_s)?;
    Ok(slots as f64 * (model.hover_power() * tau_s))
}

/// Energy in J of a straight flight over `distance_m` at constant speed
/// `speed_m_s`: `P(v) d / v`, the paper's closing formula after eq. 13
/// (`E = integral_0^{d/v} P(v) dt`).
///
/// ```
/// use ris_uav_energy::{constant_speed_energy, speeds_energy, RotaryWing};
/// let uav = RotaryWing::zeng2019();
/// // 100 m at 10 m/s: ten 1 s slots at 10 m/s.
/// let energy = constant_speed_energy(&uav, 100.0, 10.0)?;
/// assert!((energy - speeds_energy(&uav, &[10.0; 10], 1.0)?).abs() < 1e-9);
/// assert_eq!(constant_speed_energy(&uav, 0.0, 0.0)?, 0.0);
/// assert!(constant_speed_energy(&uav, 100.0, 0.0).is_err()); // never arrives
/// # Ok::<(), ris_uav_energy::EnergyError>(())
/// ```
///
/// # Errors
/// [`EnergyError::InvalidParameter`] for a negative or non-finite distance,
/// or for a zero speed with a positive distance (the flight never ends);
/// [`EnergyError::InvalidSpeed`] for a bad speed. A zero distance costs 0.
pub fn constant_speed_energy<M: PropulsionModel>(
    model: &M,
    distance_m: f64,
    speed_m_s: f64,
) -> Result<f64> {
    let d = non_negative_finite("distance_m", distance_m)?;
    let speed = Speed::new(speed_m_s)?;
    if d == 0.0 {
        return Ok(0.0);
    }
    let v = positive_finite("speed_m_s", speed.get())?;
    Ok(model.power_at(speed) * d / v)
}

fn check_position<const D: usize>(index: usize, p: &[f64; D]) -> Result<()> {
    match p.iter().enumerate().find(|(_, c)| !c.is_finite()) {
        Some((axis, &value)) => Err(EnergyError::InvalidPosition { index, axis, value }),
        None => Ok(()),
    }
}

fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (y - x) * (y - x))
        .sum::<f64>()
        .sqrt()
}
