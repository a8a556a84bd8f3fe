//! McPherson strut corner kinematics from hardpoints (issue 7: the second vehicle's front).
//!
//! **Owns:** the loop closure of a McPherson corner over [`D2`] scalars. **Must not:** know
//! the vehicle or the hydraulics; [`super::kinematics::Corner`] tabulates it and serves it to
//! the equations of motion exactly as it serves the double wishbone.
//!
//! # Why a McPherson strut (and not a rigid axle)
//! The vehicle's formulation has one coordinate per corner (the lower-arm angle `a`) and a
//! strut force element whose length depends on that corner alone. A McPherson corner has
//! exactly one degree of freedom per wheel and closes in closed form, so it drops into the
//! same formulation, the same interpolation table and the same energy-consistent equations
//! of motion. A rigid (beam) axle couples the two wheels of an axle (axle heave and roll in
//! place of two arm angles), which would need new coordinates and a different mass-matrix
//! assembly: more change for the same demonstration.
//!
//! # Linkage
//! - The **lower arm** rotates about its pivot axis on the body: lower ball joint `B_L(a)`
//!   by Rodrigues' formula (as in the double wishbone).
//! - The **strut** is the upright's guide: a prismatic joint whose rod is held at the top
//!   mount `T` (a spherical joint on the body) and whose tube is fixed to the upright. The
//!   strut axis is a line fixed in the upright that must pass through `T`. The
//!   hydro-pneumatic cylinder *is* the strut: its length is the distance from `T` to the
//!   strut's lower mount `S_b` (a point of the axis fixed to the upright).
//! - The **tie rod** (steering held straight) fixes the upright's rotation about the
//!   steering axis `B_L -> T`.
//!
//! In the upright, the axis is the line `P + s e` with `P` the foot of the perpendicular from
//! `B_L` (offset `d = |P - B_L|`, constant) and `e` its direction; `(p, e, n)` with
//! `p = (P - B_L)/d`, `n = p x e` is an upright-fixed orthonormal frame. With
//! `v = T - B_L(a)`, `L = |v|`, `k = v/L`: the top mount sits at `s = sqrt(L^2 - d^2)` along the
//! axis, so the **strut length** is `l = s - s_b` (`s_b` the lower mount's axial coordinate),
//! and, with `n` at angle `g` about `k` (`n = f1 cos g + f2 sin g`, `m = n x k`),
//! ```text
//! p = (d k - s m) / L,   e = (s k + d m) / L.
//! ```
//! The tie rod's outer point `T_o = B_L + t_p p + t_e e + t_n n` runs on a circle about `k`,
//! and `|T_o - T_i| = const` is again `A cos g + B sin g = C` (branch of the design
//! position). The wheel centre is the upright-fixed `W = B_L + w_p p + w_e e + w_n n`.
//!
//! Assumptions: rigid links, ideal joints; the strut's bending and the top mount's rubber are
//! rigid (its side loads are constraint forces and do no work); the cylinder's mass is in
//! the unsprung corner mass; the lower ball joint must be offset from the strut axis
//! (`d >= 1 mm`, as on real struts: otherwise the frame `(p, e, n)` is undefined).

use super::kinematics::{perp_frame, pick_branch, solve_trig, v3, Hardpoints, KinematicsError};
use super::vector::{DVec3, Vec3, D2};

/// McPherson constants: upright-fixed coordinates of the strut axis, wheel centre and tie
/// rod, computed from the design position.
#[derive(Clone, Debug)]
pub struct McPherson {
    /// Offset of the lower ball joint from the strut axis, m.
    d: f64,
    /// Axial coordinate of the strut's lower mount, m (from the foot `P`).
    s_b: f64,
    /// Tie rod outer point in (p, e, n), m.
    tie: Vec3,
    /// Wheel centre in (p, e, n), m.
    wheel: Vec3,
    ti: Vec3,
    lt2: f64,
    tie_sign: f64,
}

impl McPherson {
    /// Constants from the hardpoints at the design position (`cylinder_top` = top mount,
    /// `cylinder_bottom` = lower mount on the upright).
    pub fn new(hp: &Hardpoints) -> Result<McPherson, KinematicsError> {
        let err = |m: &str| Err(KinematicsError(m.to_string()));
        let bl0 = v3(hp.lower_ball_joint);
        let top = v3(hp.cylinder_top);
        let sb0 = v3(hp.cylinder_bottom);
        let axis = top - sb0;
        if axis.norm() < 1e-6 {
            return err("the strut's top mount and lower mount coincide");
        }
        let e0 = axis.normalize();
        let foot = sb0 + e0 * (bl0 - sb0).dot(&e0);
        let d = (foot - bl0).norm();
        if d < 1e-3 {
            return err("the lower ball joint lies on the strut axis (offset it by at least 1 mm, as on a real strut)");
        }
        let p0 = (foot - bl0) / d;
        let n0 = p0.cross(&e0);
        let s_b = (sb0 - bl0).dot(&e0);
        let s_t = (top - bl0).dot(&e0);
        if s_t <= 0.0 {
            return err("the strut's top mount lies below the lower ball joint along the strut axis");
        }
        let local = |x: Vec3| Vec3::new(x.dot(&p0), x.dot(&e0), x.dot(&n0));
        let to0 = v3(hp.tie_rod_outer);
        let ti = v3(hp.tie_rod_inner);
        let lt2 = (to0 - ti).norm_squared();
        if lt2 < 1e-12 {
            return err("the tie rod has zero length");
        }
        let k0 = (top - bl0).normalize();
        if k0.x.abs() > 0.9 {
            return err("the steering axis (lower ball joint to top mount) is nearly horizontal fore-aft");
        }
        let mut m = McPherson {
            d,
            s_b,
            tie: local(to0 - bl0),
            wheel: local(v3(hp.wheel_centre) - bl0),
            ti,
            lt2,
            tie_sign: 1.0,
        };
        let bl = DVec3::c(&bl0);
        let (l, k, s) = m
            .axis(bl, &top)
            .ok_or_else(|| KinematicsError("the strut cannot reach its top mount at the design position".into()))?;
        if (m.tie.z * m.tie.z + m.coeffs(l, s).1.v.powi(2)).sqrt() < 1e-6 {
            return err("the tie rod outer point lies on the steering axis");
        }
        // the design frame: n0 = f1 cos g0 + f2 sin g0
        let (f1, f2) = perp_frame(&DVec3::c(&k0));
        let g0 = n0.dot(&f2.value()).atan2(n0.dot(&f1.value()));
        m.tie_sign = pick_branch(m.tie_abc(bl, k, l, s), g0)?;
        Ok(m)
    }

    /// `L = |T - B_L|`, `k`, and the top mount's axial coordinate `s`; `None` if the top mount
    /// is closer to the lower ball joint than the axis offset.
    fn axis(&self, bl: DVec3, top: &Vec3) -> Option<(D2, DVec3, D2)> {
        let v = DVec3::c(top) - bl;
        let l2 = v.dot(&v);
        let s2 = l2 - D2::c(self.d * self.d);
        if !(s2.v > 0.0) {
            return None;
        }
        let l = l2.sqrt();
        Some((l, v.scale(D2::c(1.0) / l), s2.sqrt()))
    }

    /// The tie rod outer point's coefficients along `k` and `m` (`A_k`, `A_m`) at this `L`, `s`.
    fn coeffs(&self, l: D2, s: D2) -> (D2, D2) {
        let (tp, te) = (self.tie.x, self.tie.y);
        let inv = D2::c(1.0) / l;
        ((s * te + D2::c(tp * self.d)) * inv, (D2::c(te * self.d) - s * tp) * inv)
    }

    fn tie_abc(&self, bl: DVec3, k: DVec3, l: D2, s: D2) -> (D2, D2, D2) {
        let (ak, am) = self.coeffs(l, s);
        let (f1, f2) = perp_frame(&k);
        let tn = self.tie.z;
        let dd = bl + k.scale(ak) - DVec3::c(&self.ti);
        let u = f1.scalec(tn) - f2.scale(am);
        let w = f1.scale(am) + f2.scalec(tn);
        let sigma2 = am * am + D2::c(tn * tn);
        (dd.dot(&u) * 2.0, dd.dot(&w) * 2.0, D2::c(self.lt2) - sigma2 - dd.dot(&dd))
    }

    /// Points at lower-arm angle `angle` given the lower ball joint `bl(a)`: (lower ball joint,
    /// top mount, tie rod outer, wheel centre, strut lower mount).
    pub(crate) fn solve(
        &self,
        angle: f64,
        bl: DVec3,
        top: &Vec3,
    ) -> Result<(DVec3, DVec3, DVec3, DVec3, DVec3), KinematicsError> {
        let fail = |what: &str| KinematicsError(format!("the {what} cannot close at lower-arm angle {angle:.4} rad"));
        let (l, k, s) = self.axis(bl, top).ok_or_else(|| fail("strut"))?;
        let (ta, tb, tc) = self.tie_abc(bl, k, l, s);
        let g = solve_trig(ta, tb, tc, self.tie_sign).ok_or_else(|| fail("tie rod"))?;
        let (sg, cg) = g.sin_cos();
        let (f1, f2) = perp_frame(&k);
        let n = f1.scale(cg) + f2.scale(sg);
        let m = n.cross(&k);
        let inv = D2::c(1.0) / l;
        let p = (k.scalec(self.d) - m.scale(s)).scale(inv);
        let e = (k.scale(s) + m.scalec(self.d)).scale(inv);
        let at = |c: &Vec3| bl + p.scalec(c.x) + e.scalec(c.y) + n.scalec(c.z);
        let sb = bl + p.scalec(self.d) + e.scalec(self.s_b);
        Ok((bl, DVec3::c(top), at(&self.tie), at(&self.wheel), sb))
    }
}
