//! Road profiles the vehicle drives over: the thesis's ramp (section 5), the blocked road of
//! section 6.8, ISO 8608 random roads with correlated left and right tracks, and profiles read
//! from CSV.
//!
//! **Owns:** road geometry as a height field `h(x, y)` and reading road files.
//! **Must not:** know the vehicle or the hydraulics; a road is only a surface.

/// A road surface: height above the reference plane at a point.
///
/// `x` is the distance along the road (m, from the road's start, increasing in the driving
/// direction), `y` the lateral position (m, left positive, 0 on the road's centre line).
pub trait Road: Send + Sync {
    /// Road height, m.
    fn height(&self, x: f64, y: f64) -> f64;
    /// Length over which the road is defined, m (flat beyond).
    fn length(&self) -> f64;
}

/// A flat road: height zero everywhere.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flat;

impl Road for Flat {
    fn height(&self, _x: f64, _y: f64) -> f64 {
        0.0
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}
