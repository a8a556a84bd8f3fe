//! Small vector algebra for the mechanics: `Vec3` (nalgebra's fixed-size 3-vector) and
//! second-order forward-mode automatic differentiation in one scalar ([`D2`], [`DVec3`]).
//!
//! The suspension kinematics are written once over [`D2`] so that every point of a corner
//! comes with its exact first and second derivatives with respect to the lower-arm angle.
//! Those derivatives are the kinematic Jacobian and its convective term in the equations of
//! motion; being exact (not finite differences), they keep the continuous equations exactly
//! energy-conserving.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// 3-vector in SI units.
pub type Vec3 = nalgebra::Vector3<f64>;
/// 3x3 matrix (rotations, inertia tensors).
pub type Mat3 = nalgebra::Matrix3<f64>;

/// A scalar with its first and second derivative with respect to one variable.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct D2 {
    /// Value.
    pub v: f64,
    /// First derivative.
    pub d: f64,
    /// Second derivative.
    pub dd: f64,
}

impl D2 {
    /// A constant (zero derivatives).
    pub const fn c(v: f64) -> Self {
        D2 { v, d: 0.0, dd: 0.0 }
    }
    /// The independent variable at value `v` (first derivative 1).
    pub const fn var(v: f64) -> Self {
        D2 { v, d: 1.0, dd: 0.0 }
    }
    /// Square root (the argument must be positive).
    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        D2 { v: s, d: self.d / (2.0 * s), dd: self.dd / (2.0 * s) - self.d * self.d / (4.0 * s * s * s) }
    }
    /// Sine and cosine together.
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        let d2 = self.d * self.d;
        (D2 { v: s, d: c * self.d, dd: c * self.dd - s * d2 }, D2 { v: c, d: -s * self.d, dd: -s * self.dd - c * d2 })
    }
    /// `atan2(self, x)`.
    pub fn atan2(self, x: D2) -> Self {
        let y = self;
        let r2 = x.v * x.v + y.v * y.v;
        let num = x.v * y.d - y.v * x.d;
        let d = num / r2;
        // d/da of num: x y'' - y x'' (the x'y' terms cancel); of r2: 2 (x x' + y y')
        let dnum = x.v * y.dd - y.v * x.dd;
        let dr2 = 2.0 * (x.v * x.d + y.v * y.d);
        D2 { v: y.v.atan2(x.v), d, dd: (dnum * r2 - num * dr2) / (r2 * r2) }
    }
    /// Arc cosine (the argument must lie strictly inside -1..1).
    pub fn acos(self) -> Self {
        let u = self.v;
        let w = 1.0 - u * u;
        let sw = w.sqrt();
        D2 { v: u.acos(), d: -self.d / sw, dd: -self.dd / sw - u * self.d * self.d / (w * sw) }
    }
}

impl Add for D2 {
    type Output = D2;
    fn add(self, o: D2) -> D2 {
        D2 { v: self.v + o.v, d: self.d + o.d, dd: self.dd + o.dd }
    }
}
impl Sub for D2 {
    type Output = D2;
    fn sub(self, o: D2) -> D2 {
        D2 { v: self.v - o.v, d: self.d - o.d, dd: self.dd - o.dd }
    }
}
impl Neg for D2 {
    type Output = D2;
    fn neg(self) -> D2 {
        D2 { v: -self.v, d: -self.d, dd: -self.dd }
    }
}
impl Mul for D2 {
    type Output = D2;
    fn mul(self, o: D2) -> D2 {
        D2 { v: self.v * o.v, d: self.d * o.v + self.v * o.d, dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd }
    }
}
impl Mul<f64> for D2 {
    type Output = D2;
    fn mul(self, o: f64) -> D2 {
        D2 { v: self.v * o, d: self.d * o, dd: self.dd * o }
    }
}
impl Add<f64> for D2 {
    type Output = D2;
    fn add(self, o: f64) -> D2 {
        D2 { v: self.v + o, d: self.d, dd: self.dd }
    }
}
impl Div for D2 {
    type Output = D2;
    fn div(self, o: D2) -> D2 {
        let r = 1.0 / o.v;
        let inv = D2 { v: r, d: -o.d * r * r, dd: 2.0 * o.d * o.d * r * r * r - o.dd * r * r };
        self * inv
    }
}

/// A 3-vector of [`D2`] scalars: a point with its first and second derivative.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DVec3 {
    /// x component.
    pub x: D2,
    /// y component.
    pub y: D2,
    /// z component.
    pub z: D2,
}

impl DVec3 {
    /// A constant vector.
    pub fn c(v: &Vec3) -> Self {
        DVec3 { x: D2::c(v.x), y: D2::c(v.y), z: D2::c(v.z) }
    }
    /// Dot product.
    pub fn dot(&self, o: &DVec3) -> D2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Dot product with a constant vector.
    pub fn dotc(&self, o: &Vec3) -> D2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    pub fn cross(&self, o: &DVec3) -> DVec3 {
        DVec3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
    /// Scaled by a [`D2`] scalar.
    pub fn scale(&self, s: D2) -> DVec3 {
        DVec3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// Scaled by a constant.
    pub fn scalec(&self, s: f64) -> DVec3 {
        DVec3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// A constant vector times a [`D2`] scalar.
    pub fn cs(v: &Vec3, s: D2) -> DVec3 {
        DVec3 { x: s * v.x, y: s * v.y, z: s * v.z }
    }
    /// Values.
    pub fn value(&self) -> Vec3 {
        Vec3::new(self.x.v, self.y.v, self.z.v)
    }
    /// First derivatives.
    pub fn d1(&self) -> Vec3 {
        Vec3::new(self.x.d, self.y.d, self.z.d)
    }
    /// Second derivatives.
    pub fn d2(&self) -> Vec3 {
        Vec3::new(self.x.dd, self.y.dd, self.z.dd)
    }
}

impl Add for DVec3 {
    type Output = DVec3;
    fn add(self, o: DVec3) -> DVec3 {
        DVec3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}
impl Sub for DVec3 {
    type Output = DVec3;
    fn sub(self, o: DVec3) -> DVec3 {
        DVec3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(f: impl Fn(D2) -> D2, a: f64) {
        let h = 1e-4;
        let v = |x: f64| f(D2::c(x)).v;
        let r = f(D2::var(a));
        let d_fd = (v(a + h) - v(a - h)) / (2.0 * h);
        let dd_fd = (v(a + h) - 2.0 * v(a) + v(a - h)) / (h * h);
        assert!((r.v - v(a)).abs() < 1e-14);
        assert!((r.d - d_fd).abs() < 1e-6 * (1.0 + d_fd.abs()), "d {} vs {}", r.d, d_fd);
        assert!((r.dd - dd_fd).abs() < 1e-4 * (1.0 + dd_fd.abs()), "dd {} vs {}", r.dd, dd_fd);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        check(|x| (x * x + 2.0).sqrt(), 0.7);
        check(|x| x.sin_cos().0 * x.sin_cos().1, 0.3);
        check(|x| (x * 0.5 + 0.1).acos(), 0.4);
        check(|x| (x * x).atan2(x + (-2.0)), 0.9);
        check(|x| D2::c(1.0) / (x * x + 1.0), 0.6);
    }
}
