//! Points, distances and the LoS elevation angle.

use serde::{Deserialize, Serialize};

use crate::ChannelError;

/// A point in 3-D space, metres. `z` is the height above ground.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point3 {
    /// x coordinate (the RIS array axis), metres.
    pub x: f64,
    /// y coordinate, metres.
    pub y: f64,
    /// Height above ground, metres.
    pub z: f64,
}

impl Point3 {
    /// Creates a point from its coordinates in metres.
    #[must_use]
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    /// Returns `Ok(self)` if every coordinate is finite, otherwise a
    /// [`ChannelError::NonFinitePosition`] naming the point as `name`.
    ///
    /// ```
    /// use ris_uav_channel::{ChannelError, Point3};
    /// let uav = Point3::new(150.0, 20.0, 50.0);
    /// assert_eq!(uav.checked("uav")?, uav);
    /// let lost = Point3::new(f64::NAN, 0.0, 50.0).checked("uav");
    /// assert!(matches!(lost, Err(ChannelError::NonFinitePosition { name: "uav", .. })));
    /// # Ok::<(), ChannelError>(())
    /// ```
    pub fn checked(self, name: &'static str) -> Result<Self, ChannelError> {
        if self.x.is_finite() && self.y.is_finite() && self.z.is_finite() {
            Ok(self)
        } else {
            Err(ChannelError::NonFinitePosition {
                name,
                x: self.x,
                y: self.y,
                z: self.z,
            })
        }
    }
}

/// Euclidean distance between two points, metres.
///
/// ```
/// use ris_uav_channel::{distance, Point3};
/// let (uav, device) = (Point3::new(0.0, 0.0, 13.0), Point3::new(3.0, 4.0, 1.0));
/// assert_eq!(distance(uav, device), 13.0); // sqrt(9 + 16 + 144)
/// assert_eq!(distance(device, uav), distance(uav, device));
/// ```
#[must_use]
pub fn distance(a: Point3, b: Point3) -> f64 {
    let (dx, dy, dz) = (a.x - b.x, a.y - b.y, a.z - b.z);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

/// Horizontal (ground-plane) distance between two points, metres: the paper's
/// `D̂_{U→i}`.
///
/// ```
/// use ris_uav_channel::{distance, horizontal_distance, Point3};
/// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(3.0, 4.0, 1.0));
/// assert_eq!(horizontal_distance(uav, device), 5.0); // heights ignored
/// let d = distance(uav, device);
/// assert!((d * d - (5.0 * 5.0 + 49.0 * 49.0)).abs() < 1e-9);
/// ```
#[must_use]
pub fn horizontal_distance(a: Point3, b: Point3) -> f64 {
    // sqrt of the sum of squares rather than `hypot`: several times faster, and
    // over/underflow cannot occur at the scales of this model.
    let (dx, dy) = (a.x - b.x, a.y - b.y);
    (dx * dx + dy * dy).sqrt()
}

/// The LoS elevation angle of eq. 1 in **degrees**:
/// `θ = 180/π · atan(vertical / horizontal)`.
///
/// The paper writes `vertical = z_U` (see
/// [`DirectHeight`](crate::DirectHeight) for the choice). `atan2` is used so that
/// `horizontal = 0` gives exactly 90°.
///
/// ```
/// use ris_uav_channel::geometry::elevation_angle_deg;
/// assert!((elevation_angle_deg(50.0, 50.0) - 45.0).abs() < 1e-12);
/// assert_eq!(elevation_angle_deg(50.0, 0.0), 90.0);
/// ```
#[must_use]
pub fn elevation_angle_deg(vertical_m: f64, horizontal_m: f64) -> f64 {
    vertical_m.atan2(horizontal_m).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_by_hand() {
        let a = Point3::new(0.0, 0.0, 0.0);
        let b = Point3::new(3.0, 4.0, 12.0);
        assert_eq!(distance(a, b), 13.0);
        assert_eq!(horizontal_distance(a, b), 5.0);
        assert_eq!(distance(b, a), 13.0);
    }

    #[test]
    fn elevation_by_hand() {
        // tan(30°) = 1/sqrt(3).
        let angle = elevation_angle_deg(1.0, 3f64.sqrt());
        assert!((angle - 30.0).abs() < 1e-12, "{angle}");
    }

    #[test]
    fn non_finite_points_are_rejected() {
        let err = Point3::new(f64::NAN, 0.0, 1.0).checked("uav").unwrap_err();
        assert!(matches!(
            err,
            ChannelError::NonFinitePosition { name: "uav", .. }
        ));
        assert!(Point3::new(1.0, 2.0, 3.0).checked("uav").is_ok());
    }
}
