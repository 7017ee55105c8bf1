//! Characteristic speeds: minimum power (maximum endurance) and maximum range.
//!
//! * The **minimum-power speed** `v_mp` minimises `P(v)` over `v >= 0`: the
//!   speed that keeps the UAV aloft longest on a given battery.
//! * The **maximum-range speed** `v_mr` minimises the energy per metre
//!   `P(v) / v` over `v > 0`: the speed that flies furthest on a given
//!   battery. At `v_mr` the tangent to `P(v)` passes through the origin,
//!   `P'(v_mr) = P(v_mr) / v_mr`; since `P'(v_mp) = 0 < P'(v_mr)`,
//!   `v_mp < v_mr` for the convex-above-`v_mp` curves of both models here.
//!
//! Both are found numerically for any [`PropulsionModel`]: a uniform grid on
//! `[0, upper]` brackets the minimiser between the neighbours of the best grid
//! point, then golden-section search shrinks that bracket to `tolerance_m_s`.
//! Because both objectives are smooth, the attainable accuracy is also limited
//! to about `sqrt(f64::EPSILON) * v` (roughly 1e-7 m/s here), so tolerances
//! below 1e-7 m/s buy nothing. For Zeng's Table I:
//! `v_mp` = 10.21 m/s (P = 125.99 W) and `v_mr` = 18.29 m/s (8.83 J/m),
//! matching the 10.2 m/s and 18.3 m/s that Zeng, Xu, Zhang 2019 report.

use crate::error::{EnergyError, Result, positive_finite};
use crate::model::PropulsionModel;
use crate::speed::Speed;

/// How the characteristic speeds are searched for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedSearch {
    /// Upper end of the search interval, m/s (at most [`Speed::MAX_M_S`]).
    pub upper_m_s: f64,
    /// Number of grid points on `[0, upper_m_s]` used to bracket the minimum
    /// (3 ..= [`SpeedSearch::MAX_GRID_POINTS`]).
    pub grid_points: usize,
    /// Width of the final bracket, m/s.
    pub tolerance_m_s: f64,
}

impl Default for SpeedSearch {
    /// `[0, 100]` m/s, 1001 grid points (0.1 m/s apart), tolerance 1e-6 m/s.
    fn default() -> Self {
        SpeedSearch {
            upper_m_s: 100.0,
            grid_points: 1001,
            tolerance_m_s: 1.0e-6,
        }
    }
}

impl SpeedSearch {
    /// The largest accepted `grid_points` (bounds the work of one search).
    pub const MAX_GRID_POINTS: usize = 10_000_000;

    /// Checks the search settings.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyError, SpeedSearch};
    /// SpeedSearch::default().validate()?;
    /// // Two grid points cannot bracket an interior minimum.
    /// let coarse = SpeedSearch { grid_points: 2, ..SpeedSearch::default() };
    /// assert!(matches!(
    ///     coarse.validate(),
    ///     Err(EnergyError::InvalidParameter { field: "grid_points", .. })
    /// ));
    /// # Ok::<(), EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] naming `upper_m_s` (must be positive
    /// and at most [`Speed::MAX_M_S`]), `grid_points`
    /// (3 ..= [`SpeedSearch::MAX_GRID_POINTS`]) or `tolerance_m_s` (positive
    /// and finite).
    pub fn validate(&self) -> Result<()> {
        let upper = positive_finite("upper_m_s", self.upper_m_s)?;
        if upper > Speed::MAX_M_S {
            return Err(EnergyError::InvalidParameter {
                field: "upper_m_s",
                value: upper,
                requirement: "at most Speed::MAX_M_S",
            });
        }
        if !(3..=Self::MAX_GRID_POINTS).contains(&self.grid_points) {
            return Err(EnergyError::InvalidParameter {
                field: "grid_points",
                value: self.grid_points as f64,
                requirement: "between 3 and SpeedSearch::MAX_GRID_POINTS",
            });
        }
        positive_finite("tolerance_m_s", self.tolerance_m_s)?;
        Ok(())
    }
}

/// The characteristic speeds of a model and the values at them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharacteristicSpeeds {
    /// Minimum-power (maximum-endurance) speed.
    pub min_power: Speed,
    /// `P(v_mp)`, W.
    pub min_power_w: f64,
    /// Maximum-range speed.
    pub max_range: Speed,
    /// `P(v_mr) / v_mr`, J/m.
    pub max_range_energy_j_per_m: f64,
}

/// Both characteristic speeds of `model`.
///
/// ```
/// use ris_uav_energy::{characteristic_speeds, RotaryWing, SpeedSearch};
/// let c = characteristic_speeds(&RotaryWing::zeng2019(), &SpeedSearch::default()).unwrap();
/// assert!((c.min_power.get() - 10.2).abs() < 0.05);
/// assert!((c.max_range.get() - 18.3).abs() < 0.05);
/// ```
///
/// # Errors
/// As [`min_power_speed`] and [`max_range_speed`].
pub fn characteristic_speeds<M: PropulsionModel>(
    model: &M,
    search: &SpeedSearch,
) -> Result<CharacteristicSpeeds> {
    let min_power = min_power_speed(model, search)?;
    let max_range = max_range_speed(model, search)?;
    Ok(CharacteristicSpeeds {
        min_power,
        min_power_w: model.power_at(min_power),
        max_range,
        max_range_energy_j_per_m: model.power_at(max_range) / max_range.get(),
    })
}

/// The minimum-power (maximum-endurance) speed: the minimiser of `P(v)` on
/// `[0, upper_m_s]` (zero if power only grows with speed).
///
/// ```
/// use ris_uav_energy::{min_power_speed, PropulsionModel, RotaryWing, SpeedSearch};
/// let uav = RotaryWing::zeng2019();
/// let v = min_power_speed(&uav, &SpeedSearch::default())?.get();
/// assert!((v - 10.2).abs() < 0.05); // Zeng, Xu, Zhang 2019 report 10.2 m/s
/// let p = uav.power(v)?;
/// assert!(p < uav.power(v - 0.5)? && p < uav.power(v + 0.5)? && p < uav.hover_power());
/// # Ok::<(), ris_uav_energy::EnergyError>(())
/// ```
///
/// # Errors
/// [`SpeedSearch::validate`]'s errors; [`EnergyError::NoInteriorMinimum`] if
/// the best grid point is `upper_m_s`.
pub fn min_power_speed<M: PropulsionModel>(model: &M, search: &SpeedSearch) -> Result<Speed> {
    search.validate()?;
    minimise(|v| model.power_at(v), search, 0, "power")
}

/// The maximum-range speed: the minimiser of the energy per metre `P(v) / v`
/// on `(0, upper_m_s]`.
///
/// ```
/// use ris_uav_energy::{
///     max_range_speed, min_power_speed, PropulsionModel, RotaryWing, SpeedSearch,
/// };
/// let (uav, search) = (RotaryWing::zeng2019(), SpeedSearch::default());
/// let v = max_range_speed(&uav, &search)?.get();
/// assert!((v - 18.3).abs() < 0.05); // Zeng, Xu, Zhang 2019 report 18.3 m/s
/// assert!(v > min_power_speed(&uav, &search)?.get()); // v_mp < v_mr
/// // The tangent to P(v) at v_mr passes through the origin: P'(v_mr) = P(v_mr) / v_mr.
/// let slope = (uav.power(v + 1e-3)? - uav.power(v - 1e-3)?) / 2e-3;
/// assert!((slope - uav.power(v)? / v).abs() < 1e-4);
/// # Ok::<(), ris_uav_energy::EnergyError>(())
/// ```
///
/// # Errors
/// [`SpeedSearch::validate`]'s errors; [`EnergyError::NoInteriorMinimum`] if
/// the best grid point is the first positive one or `upper_m_s`.
pub fn max_range_speed<M: PropulsionModel>(model: &M, search: &SpeedSearch) -> Result<Speed> {
    search.validate()?;
    // P(v)/v is infinite at v = 0, so the grid starts at its first positive point.
    minimise(
        |v| model.power_at(v) / v.get(),
        search,
        1,
        "power per speed",
    )
}

/// Grid bracketing on grid points `first..grid_points`, then golden section.
/// `search` is validated.
fn minimise(
    f: impl Fn(Speed) -> f64,
    search: &SpeedSearch,
    first: usize,
    objective: &'static str,
) -> Result<Speed> {
    let last = search.grid_points.saturating_sub(1).max(2);
    let step = search.upper_m_s / last as f64;
    // Clamped to [0, upper] <= MAX, so every point is a valid speed.
    let grid = |j: usize| (j as f64 * step).min(search.upper_m_s);
    let at = |v: f64| Speed::new(v).map(&f);
    let mut best = (first, at(grid(first))?);
    for j in first + 1..=last {
        let value = at(grid(j))?;
        if value < best.1 {
            best = (j, value);
        }
    }
    let j = best.0;
    let lower_edge = first > 0 && j == first;
    if j == last || lower_edge {
        return Err(EnergyError::NoInteriorMinimum {
            objective,
            edge_m_s: grid(j),
        });
    }
    let (lo, hi) = (grid(j.saturating_sub(1)), grid(j + 1));
    golden_section(at, lo, hi, search.tolerance_m_s)
}

/// Golden-section search for the minimiser of a unimodal `f` on `[a, b]`,
/// until the bracket is narrower than `tol` (or 200 iterations, which shrink
/// any bracket below one ulp).
fn golden_section(
    f: impl Fn(f64) -> Result<f64>,
    mut a: f64,
    mut b: f64,
    tol: f64,
) -> Result<Speed> {
    let inv_phi = (5.0f64.sqrt() - 1.0) / 2.0;
    let mut c = b - inv_phi * (b - a);
    let mut d = a + inv_phi * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - inv_phi * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + inv_phi * (b - a);
            fd = f(d)?;
        }
    }
    Speed::new(0.5 * (a + b))
}
