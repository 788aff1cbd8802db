//! What a point of the runway is like: its elevation and tilt.

use glam::DVec2;

/// The runway surface at a point, in the map frame (x forward along the
/// runway, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Elevation (m).
    pub z_m: f64,
    /// Slope along +x, `atan(∂z/∂x)`; positive uphill toward +x.
    pub grade_rad: f64,
    /// Slope along +y, `atan(∂z/∂y)`; positive: the surface rises to the left.
    pub bank_rad: f64,
    /// (∂z/∂x, ∂z/∂y), the same tilt as a vector.
    pub gradient: DVec2,
    /// Index of the piece (in the spec's `pieces`) that carries this point:
    /// the highest one where pieces overlap.
    pub piece: usize,
}

impl Surface {
    /// Grade along a heading (rad, from +x counter-clockwise): positive when
    /// driving that way goes uphill.
    pub fn grade_along_rad(&self, yaw_rad: f64) -> f64 {
        let (sin, cos) = yaw_rad.sin_cos();
        (self.gradient.x * cos + self.gradient.y * sin).atan()
    }

    /// Cross slope seen from a heading: positive when the surface rises to
    /// the driver's left.
    pub fn bank_across_rad(&self, yaw_rad: f64) -> f64 {
        let (sin, cos) = yaw_rad.sin_cos();
        (-self.gradient.x * sin + self.gradient.y * cos).atan()
    }
}
