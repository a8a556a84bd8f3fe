//! Rigid-body data: inertia tensors, the box formula of eq. 6.2, rotations.

use super::vector::{Mat3, Vec3};

/// Inertia of the chassis about its centre of gravity, in chassis axes.
#[derive(Clone, Debug, PartialEq)]
pub enum Inertia {
    /// A full tensor, kg m^2 (symmetric, positive definite).
    Tensor([[f64; 3]; 3]),
    /// A homogeneous box (thesis eq. 6.2): `mass` (kg), `length` along x, `width` along y,
    /// `height` along z (m): `J = m/12 diag(b^2 + h^2, L^2 + h^2, L^2 + b^2)`.
    Box {
        /// Mass used in the formula, kg (eq. 6.2 uses the full 11200 kg).
        mass: f64,
        /// Length L, m.
        length: f64,
        /// Width b, m.
        width: f64,
        /// Height h, m.
        height: f64,
    },
}

impl Inertia {
    /// The tensor, kg m^2.
    pub fn tensor(&self) -> Mat3 {
        match *self {
            Inertia::Tensor(t) => {
                Mat3::new(t[0][0], t[0][1], t[0][2], t[1][0], t[1][1], t[1][2], t[2][0], t[2][1], t[2][2])
            }
            Inertia::Box { mass, length, width, height } => box_inertia(mass, length, width, height),
        }
    }
}

/// Eq. 6.2: a homogeneous box of mass `m` (kg), length `l`, width `b`, height `h` (m).
pub fn box_inertia(m: f64, l: f64, b: f64, h: f64) -> Mat3 {
    Mat3::from_diagonal(&Vec3::new(m / 12.0 * (b * b + h * h), m / 12.0 * (l * l + h * h), m / 12.0 * (l * l + b * b)))
}

/// Inertia of a point mass `m` at offset `r` from the reference point (parallel axis), kg m^2.
pub fn point_inertia(m: f64, r: &Vec3) -> Mat3 {
    m * (Mat3::identity() * r.norm_squared() - r * r.transpose())
}

/// Chassis attitude: `R = R_y(pitch) R_x(roll)` (yaw held at zero), mapping chassis axes to
/// world axes. Positive roll lowers the right side, positive pitch lowers the nose.
pub fn rotation(roll: f64, pitch: f64) -> Mat3 {
    let (sp, cp) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    Mat3::new(ct, st * sp, st * cp, 0.0, cp, -sp, -st, ct * sp, ct * cp)
}
