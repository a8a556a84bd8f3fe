//! Corner kinematics from hardpoints: the double wishbone (thesis appendix A, c01-c09),
//! written out here, and the McPherson strut ([`super::mcpherson`]); [`Geometry`] in the
//! [`Hardpoints`] selects one. Both give the same [`CornerKinematics`] and share the
//! interpolation table, so the equations of motion do not know which linkage a corner is.
//!
//! # Double wishbone
//!
//! One coordinate per corner, the lower-arm angle `a` (rad, 0 at the design position,
//! positive in bump: the lower ball joint rises). Everything else follows from loop closure,
//! in closed form:
//! 1. the lower ball joint `B_L(a)` and the cylinder bottom `C_b(a)` rotate with the lower arm
//!    about its pivot axis (Rodrigues' formula);
//! 2. the upper ball joint `B_U` lies on its circle about the upper pivot axis at the fixed
//!    upright (kingpin) length `|B_U - B_L|`: `A cos b + B sin b = C`, solved by `atan2`/`acos`
//!    on the branch of the design position;
//! 3. the upright's rotation about the kingpin axis `k = (B_U - B_L)/|B_U - B_L|` is fixed by
//!    the tie-rod length `|T_o - T_i|`, again `A cos g + B sin g = C`;
//! 4. the wheel centre is a fixed point of the upright frame `(u1, u2, k)`.
//!
//! The computation runs over [`D2`] scalars, so the wheel centre and cylinder length come
//! with their exact first and second derivatives in `a`.
//!
//! Assumptions: rigid links and ideal joints; the cylinder is massless (thesis 3.2.3) between
//! a chassis point and a lower-arm point, so its length depends on `a` only; no collision
//! between links is checked (the cylinder passes between the legs of the upper A-arm).

use super::vector::{DVec3, Vec3, D2};

/// Which linkage a corner's hardpoints describe.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Geometry {
    /// Double wishbone (the GINAF truck, thesis appendix A): lower and upper A-arms, the
    /// cylinder from the chassis to the lower arm.
    #[default]
    DoubleWishbone,
    /// McPherson strut ([`super::mcpherson`]): the strut (the hydro-pneumatic cylinder) guides
    /// the upright as a prismatic joint from its top mount on the body; lower A-arm, tie rod.
    /// `cylinder_top` is the top mount, `cylinder_bottom` a point of the strut axis fixed to
    /// the upright; `upper_axis` and `upper_ball_joint` are not used.
    McPherson,
}

/// Hardpoints of one corner in vehicle axes (x forward, y left, z up, m), at the design
/// position (chassis level at the vehicle axes' origin, thesis 3.1.1).
///
/// In an axle's data they describe the front-left corner of that axle relative to the axle
/// centre (x measured from the axle); the vehicle mirrors them for the right side and rotates
/// them about the vertical axis for the rear axle (appendix A).
#[derive(Clone, Debug, PartialEq)]
pub struct Hardpoints {
    /// The linkage (double wishbone unless stated).
    pub geometry: Geometry,
    /// Lower arm pivot axis on the chassis: two points, m.
    pub lower_axis: [[f64; 3]; 2],
    /// Lower ball joint (lower arm to upright), m.
    pub lower_ball_joint: [f64; 3],
    /// Upper arm pivot axis on the chassis: two points, m.
    pub upper_axis: [[f64; 3]; 2],
    /// Upper ball joint (upper arm to upright), m.
    pub upper_ball_joint: [f64; 3],
    /// Tie rod inner point (on the chassis; steering held straight), m.
    pub tie_rod_inner: [f64; 3],
    /// Tie rod outer point (on the upright's steering arm), m.
    pub tie_rod_outer: [f64; 3],
    /// Wheel centre (on the upright), m.
    pub wheel_centre: [f64; 3],
    /// Cylinder top (spherical joint on the chassis; a McPherson strut's top mount), m.
    pub cylinder_top: [f64; 3],
    /// Cylinder bottom (universal joint on the lower arm; for a McPherson strut a point of
    /// the strut axis fixed to the upright, its lower mount), m.
    pub cylinder_bottom: [f64; 3],
}

impl Hardpoints {
    /// Every point mapped by `f`.
    pub fn map(&self, f: impl Fn([f64; 3]) -> [f64; 3]) -> Hardpoints {
        Hardpoints {
            geometry: self.geometry,
            lower_axis: [f(self.lower_axis[0]), f(self.lower_axis[1])],
            lower_ball_joint: f(self.lower_ball_joint),
            upper_axis: [f(self.upper_axis[0]), f(self.upper_axis[1])],
            upper_ball_joint: f(self.upper_ball_joint),
            tie_rod_inner: f(self.tie_rod_inner),
            tie_rod_outer: f(self.tie_rod_outer),
            wheel_centre: f(self.wheel_centre),
            cylinder_top: f(self.cylinder_top),
            cylinder_bottom: f(self.cylinder_bottom),
        }
    }
    /// Mirrored in the vehicle's longitudinal plane (y -> -y): left to right.
    pub fn mirrored(&self) -> Hardpoints {
        self.map(|[x, y, z]| [x, -y, z])
    }
    /// Rotated 180 degrees about the vertical axis and moved back by `wheelbase`, then
    /// mirrored back to the same side: the front-left corner's points become the rear-left
    /// corner's, `(x, y, z) -> (-x - wheelbase, y, z)` (thesis 3.1.2, appendix A).
    pub fn to_rear(&self, wheelbase: f64) -> Hardpoints {
        self.map(|[x, y, z]| [-x - wheelbase, y, z])
    }
}

/// Kinematic error: the linkage cannot close (or the hardpoints are degenerate).
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicsError(pub String);

impl std::fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for KinematicsError {}

/// A corner's kinematic state at one lower-arm angle, in chassis axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerKinematics {
    /// Lower-arm angle, rad.
    pub angle: f64,
    /// Wheel centre, m.
    pub wheel: Vec3,
    /// d(wheel centre)/da, m/rad.
    pub wheel_d: Vec3,
    /// d2(wheel centre)/da2, m/rad^2.
    pub wheel_dd: Vec3,
    /// Cylinder (strut) length, m.
    pub length: f64,
    /// d(length)/da, m/rad.
    pub length_d: f64,
}

impl CornerKinematics {
    /// Installation ratio: cylinder compression per unit vertical wheel-centre travel relative
    /// to the chassis, `-dl/dz_w` (dimensionless; the thesis's r_i, about 0.53).
    pub fn installation_ratio(&self) -> f64 {
        -self.length_d / self.wheel_d.z
    }
}

/// The suspension points of a corner at one angle (chassis axes, m), for checks and drawing.
/// For a McPherson corner `upper_ball_joint` is the strut's top mount (fixed on the body) and
/// `cylinder_bottom` the strut's lower mount on the upright.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerPoints {
    /// Lower ball joint.
    pub lower_ball_joint: Vec3,
    /// Upper ball joint.
    pub upper_ball_joint: Vec3,
    /// Tie rod outer point.
    pub tie_rod_outer: Vec3,
    /// Wheel centre.
    pub wheel_centre: Vec3,
    /// Cylinder bottom.
    pub cylinder_bottom: Vec3,
}

/// A corner (double wishbone or McPherson strut) prepared for fast evaluation (see the
/// module doc and [`super::mcpherson`]).
#[derive(Clone, Debug)]
pub struct Corner {
    /// The hardpoints it was built from (chassis axes).
    pub hardpoints: Hardpoints,
    lo: Vec3,
    ln: Vec3,
    // lower ball joint relative to `lo`, split for Rodrigues' formula:
    // p(a) = lo + par + perp cos a + cross sin a
    bl: [Vec3; 3],
    linkage: Linkage,
    ctop: Vec3,
    table: Vec<[f64; 24]>,
    table_start: f64,
    table_step: f64,
}

/// The geometry-specific part of a corner.
#[derive(Clone, Debug)]
enum Linkage {
    Wishbone(Wishbone),
    McPherson(super::mcpherson::McPherson),
}

/// Double-wishbone constants (see the module doc).
#[derive(Clone, Debug)]
struct Wishbone {
    // cylinder bottom relative to `lo`, split as `bl`
    cb: [Vec3; 3],
    u0: Vec3,
    ue1: Vec3,
    ue2: Vec3,
    rho: f64,
    lk: f64,
    upper_sign: f64,
    zeta_t: f64,
    sigma: f64,
    ti: Vec3,
    lt2: f64,
    tie_sign: f64,
    w_local: Vec3,
}

/// Spacing of the interpolation table in lower-arm angle, rad.
pub const TABLE_STEP: f64 = 0.02;

/// Quintic Hermite coefficients on [0, 1] from values, first and second derivatives (in t).
fn quintic(p0: f64, d0: f64, s0: f64, p1: f64, d1: f64, s1: f64) -> [f64; 6] {
    let dp = p1 - p0;
    [
        p0,
        d0,
        0.5 * s0,
        10.0 * dp - 6.0 * d0 - 4.0 * d1 - 1.5 * s0 + 0.5 * s1,
        -15.0 * dp + 8.0 * d0 + 7.0 * d1 + 1.5 * s0 - s1,
        6.0 * dp - 3.0 * d0 - 3.0 * d1 - 0.5 * s0 + 0.5 * s1,
    ]
}

#[inline(always)]
fn horner(c: &[f64], t: f64) -> (f64, f64, f64) {
    let v = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    let d = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
    let dd = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
    (v, d, dd)
}

pub(crate) fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

pub(crate) fn split(p: Vec3, lo: Vec3, n: Vec3) -> [Vec3; 3] {
    let v = p - lo;
    let par = n * n.dot(&v);
    [par, v - par, n.cross(&v)]
}

pub(crate) fn rot(lo: &Vec3, s: &[Vec3; 3], c: D2, si: D2) -> DVec3 {
    DVec3::c(&(lo + s[0])) + DVec3::cs(&s[1], c) + DVec3::cs(&s[2], si)
}

pub(crate) fn wrap(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    x - tau * (x / tau).round()
}

/// Solve `A cos x + B sin x = C` on the branch `sign` (+1 or -1).
pub(crate) fn solve_trig(a: D2, b: D2, c: D2, sign: f64) -> Option<D2> {
    let r = (a * a + b * b).sqrt();
    let u = c / r;
    if !(u.v > -1.0 && u.v < 1.0) {
        return None;
    }
    let mut x = b.atan2(a) + u.acos() * sign;
    x.v = wrap(x.v);
    Some(x)
}

/// Orthonormal frame perpendicular to the kingpin axis `k`, smooth in `k` while `k` is far
/// from the x axis.
pub(crate) fn perp_frame(k: &DVec3) -> (DVec3, DVec3) {
    let kx = k.x;
    let f = DVec3 { x: D2::c(1.0) - kx * kx, y: -(kx * k.y), z: -(kx * k.z) };
    let n = (D2::c(1.0) - kx * kx).sqrt();
    let f1 = f.scale(D2::c(1.0) / n);
    let f2 = k.cross(&f1);
    (f1, f2)
}

/// The branch sign (+1 or -1) of `A cos x + B sin x = C` whose root is `target` (the design
/// position must be reproduced at a = 0).
pub(crate) fn pick_branch(abc: (D2, D2, D2), target: f64) -> Result<f64, KinematicsError> {
    let best = [1.0, -1.0]
        .iter()
        .filter_map(|&s| solve_trig(abc.0, abc.1, abc.2, s).map(|x| (s, wrap(x.v - target).abs())))
        .min_by(|p, q| p.1.total_cmp(&q.1));
    match best {
        Some((s, e)) if e < 1e-6 => Ok(s),
        _ => Err(KinematicsError("the design position does not close the linkage".into())),
    }
}

impl Corner {
    /// Prepare a corner from its hardpoints (chassis axes); `hp.geometry` selects the linkage.
    pub fn new(hp: &Hardpoints) -> Result<Corner, KinematicsError> {
        let err = |m: &str| Err(KinematicsError(m.to_string()));
        let mut all = vec![
            hp.lower_axis[0],
            hp.lower_axis[1],
            hp.lower_ball_joint,
            hp.tie_rod_inner,
            hp.tie_rod_outer,
            hp.wheel_centre,
            hp.cylinder_top,
            hp.cylinder_bottom,
        ];
        if hp.geometry == Geometry::DoubleWishbone {
            all.extend([hp.upper_axis[0], hp.upper_axis[1], hp.upper_ball_joint]);
        }
        if all.iter().flatten().any(|v| !v.is_finite()) {
            return err("a hardpoint is not finite");
        }
        let lo = v3(hp.lower_axis[0]);
        let la = v3(hp.lower_axis[1]) - lo;
        if la.norm() < 1e-6 {
            return err("the lower arm's two pivot points coincide");
        }
        let mut ln = la.normalize();
        let bl0 = v3(hp.lower_ball_joint);
        // positive angle = bump: the lower ball joint rises
        if ln.cross(&(bl0 - lo)).z < 0.0 {
            ln = -ln;
        }
        if ln.cross(&(bl0 - lo)).norm() < 1e-6 {
            return err("the lower ball joint lies on the lower pivot axis");
        }
        let ctop = v3(hp.cylinder_top);
        let bl = split(bl0, lo, ln);
        let linkage = match hp.geometry {
            Geometry::DoubleWishbone => Linkage::Wishbone(Wishbone::new(hp, lo, ln, &bl)?),
            Geometry::McPherson => Linkage::McPherson(super::mcpherson::McPherson::new(hp)?),
        };
        let mut c = Corner {
            hardpoints: hp.clone(),
            lo,
            ln,
            bl,
            linkage,
            ctop,
            table: Vec::new(),
            table_start: 0.0,
            table_step: TABLE_STEP,
        };
        c.build_table()?;
        Ok(c)
    }

    /// The linkage this corner is.
    pub fn geometry(&self) -> Geometry {
        self.hardpoints.geometry
    }

    /// Tabulate the exact kinematics over the whole closable travel (nodes every
    /// [`TABLE_STEP`], up to +-1.2 rad) as quintic Hermite pieces matching value, first and
    /// second derivative at the nodes, kept where the pieces match the closed form at their
    /// midpoints to 1e-9 m (1e-7 m/rad, 1e-5 m/rad^2).
    fn build_table(&mut self) -> Result<(), KinematicsError> {
        let h = self.table_step;
        let node = |a: f64| -> Option<[D2; 4]> {
            let (_, _, _, w, cb) = self.solve(a).ok()?;
            let d = DVec3::c(&self.ctop) - cb;
            Some([w.x, w.y, w.z, d.dot(&d).sqrt()])
        };
        let mut lo = 0i32;
        while lo > -60 && node((lo - 1) as f64 * h).is_some() {
            lo -= 1;
        }
        let mut hi = 0i32;
        while hi < 60 && node((hi + 1) as f64 * h).is_some() {
            hi += 1;
        }
        if hi - lo < 2 {
            return Err(KinematicsError("the linkage barely moves from its design position".into()));
        }
        let nodes: Vec<[D2; 4]> = (lo..=hi).map(|i| node(i as f64 * h).expect("node closed above")).collect();
        self.table = nodes
            .windows(2)
            .map(|w| {
                let mut row = [0.0; 24];
                for ch in 0..4 {
                    let (a, b) = (w[0][ch], w[1][ch]);
                    let c = quintic(a.v, a.d * h, a.dd * h * h, b.v, b.d * h, b.dd * h * h);
                    row[6 * ch..6 * ch + 6].copy_from_slice(&c);
                }
                row
            })
            .collect();
        self.table_start = lo as f64 * h;
        // keep only the pieces whose midpoints match the closed form (near a toggle position
        // the derivatives grow without bound and no polynomial follows them)
        let ok = |c: &Corner, k: usize| -> bool {
            let a = c.table_start + (k as f64 + 0.5) * h;
            let (Ok(e), Ok(f)) = (c.evaluate(a), c.evaluate_fast(a)) else { return false };
            (e.wheel - f.wheel).norm() < 1e-9
                && (e.length - f.length).abs() < 1e-9
                && (e.wheel_d - f.wheel_d).norm() < 1e-7
                && (e.wheel_dd - f.wheel_dd).norm() < 1e-5
        };
        let centre = (-lo) as usize;
        let mut last = centre;
        while last + 1 < self.table.len() && ok(self, last + 1) {
            last += 1;
        }
        let mut first = centre.min(self.table.len() - 1);
        while first > 0 && ok(self, first - 1) {
            first -= 1;
        }
        if !(ok(self, first) && ok(self, last)) || last < first + 1 {
            return Err(KinematicsError(
                "the linkage's kinematics cannot be tabulated near the design position".into(),
            ));
        }
        self.table.truncate(last + 1);
        self.table.drain(..first);
        self.table_start += first as f64 * h;
        Ok(())
    }

    /// Range of lower-arm angle the table covers (the linkage's closable travel), rad.
    pub fn angle_range(&self) -> (f64, f64) {
        (self.table_start, self.table_start + self.table.len() as f64 * self.table_step)
    }

    /// As [`Corner::evaluate`] from the interpolation table (quintic Hermite, C2, error below
    /// 1e-9 m; its derivatives are the interpolant's own, so the equations of motion stay
    /// exactly consistent). Used in the time loop: about 20x cheaper than the closed form.
    #[inline]
    pub fn evaluate_fast(&self, angle: f64) -> Result<CornerKinematics, KinematicsError> {
        let x = (angle - self.table_start) / self.table_step;
        let i = x.floor();
        if !(i >= 0.0 && (i as usize) < self.table.len()) {
            return Err(KinematicsError(format!(
                "lower-arm angle {angle:.4} rad is beyond the linkage's travel {:.3}..{:.3} rad",
                self.angle_range().0,
                self.angle_range().1
            )));
        }
        let row = &self.table[i as usize];
        let t = x - i;
        let inv = 1.0 / self.table_step;
        let inv2 = inv * inv;
        let (wx, wxd, wxdd) = horner(&row[0..6], t);
        let (wy, wyd, wydd) = horner(&row[6..12], t);
        let (wz, wzd, wzdd) = horner(&row[12..18], t);
        let (l, ld, _) = horner(&row[18..24], t);
        Ok(CornerKinematics {
            angle,
            wheel: Vec3::new(wx, wy, wz),
            wheel_d: Vec3::new(wxd, wyd, wzd) * inv,
            wheel_dd: Vec3::new(wxdd, wydd, wzdd) * inv2,
            length: l,
            length_d: ld * inv,
        })
    }

    fn solve(&self, angle: f64) -> Result<(DVec3, DVec3, DVec3, DVec3, DVec3), KinematicsError> {
        let a = D2::var(angle);
        let (sn, cs) = a.sin_cos();
        let bl = rot(&self.lo, &self.bl, cs, sn);
        match &self.linkage {
            Linkage::Wishbone(w) => w.solve(angle, &self.lo, bl, cs, sn),
            Linkage::McPherson(m) => m.solve(angle, bl, &self.ctop),
        }
    }

    /// Unit direction of the lower pivot axis, oriented so that a positive angle is bump.
    pub fn lower_axis_direction(&self) -> Vec3 {
        self.ln
    }

    /// Wheel centre and cylinder length with their derivatives at lower-arm angle `angle`.
    pub fn evaluate(&self, angle: f64) -> Result<CornerKinematics, KinematicsError> {
        let (_, _, _, w, cb) = self.solve(angle)?;
        let d = DVec3::c(&self.ctop) - cb;
        let l = d.dot(&d).sqrt();
        Ok(CornerKinematics { angle, wheel: w.value(), wheel_d: w.d1(), wheel_dd: w.d2(), length: l.v, length_d: l.d })
    }

    /// All moving points at lower-arm angle `angle` (chassis axes).
    pub fn points(&self, angle: f64) -> Result<CornerPoints, KinematicsError> {
        let (bl, bu, to, w, cb) = self.solve(angle)?;
        Ok(CornerPoints {
            lower_ball_joint: bl.value(),
            upper_ball_joint: bu.value(),
            tie_rod_outer: to.value(),
            wheel_centre: w.value(),
            cylinder_bottom: cb.value(),
        })
    }

    /// The lower-arm angle at which the cylinder has length `length` (Newton from 0), m -> rad.
    pub fn angle_for_length(&self, length: f64) -> Result<f64, KinematicsError> {
        self.invert(length, |k| (k.length, k.length_d))
    }

    /// The lower-arm angle at which the wheel centre is at height `z` in chassis axes, m -> rad.
    pub fn angle_for_wheel_height(&self, z: f64) -> Result<f64, KinematicsError> {
        self.invert(z, |k| (k.wheel.z, k.wheel_d.z))
    }

    fn invert(&self, target: f64, f: impl Fn(&CornerKinematics) -> (f64, f64)) -> Result<f64, KinematicsError> {
        let mut a = 0.0;
        for _ in 0..50 {
            let (v, d) = f(&self.evaluate(a)?);
            let step = (v - target) / d;
            if !step.is_finite() {
                break;
            }
            a -= step.clamp(-0.2, 0.2);
            if step.abs() < 1e-13 {
                return Ok(a);
            }
        }
        Err(KinematicsError(format!("no lower-arm angle reaches {target} m")))
    }
}

impl Wishbone {
    fn new(hp: &Hardpoints, lo: Vec3, ln: Vec3, bl: &[Vec3; 3]) -> Result<Wishbone, KinematicsError> {
        let err = |m: &str| Err(KinematicsError(m.to_string()));
        let bl0 = v3(hp.lower_ball_joint);
        let uo = v3(hp.upper_axis[0]);
        let ua = v3(hp.upper_axis[1]) - uo;
        if ua.norm() < 1e-6 {
            return err("the upper arm's two pivot points coincide");
        }
        let un = ua.normalize();
        let bu0 = v3(hp.upper_ball_joint);
        let u0 = uo + un * un.dot(&(bu0 - uo));
        let rho = (bu0 - u0).norm();
        if rho < 1e-6 {
            return err("the upper ball joint lies on the upper pivot axis");
        }
        let ue1 = (bu0 - u0) / rho;
        let ue2 = un.cross(&ue1);
        let lk = (bu0 - bl0).norm();
        if lk < 1e-6 {
            return err("the ball joints coincide");
        }
        let k0 = (bu0 - bl0) / lk;
        if k0.x.abs() > 0.9 {
            return err("the kingpin axis is nearly horizontal fore-aft");
        }
        let to0 = v3(hp.tie_rod_outer);
        let ti = v3(hp.tie_rod_inner);
        let zeta_t = (to0 - bl0).dot(&k0);
        let tp = to0 - bl0 - k0 * zeta_t;
        let sigma = tp.norm();
        if sigma < 1e-6 {
            return err("the tie rod outer point lies on the kingpin axis");
        }
        let lt2 = (to0 - ti).norm_squared();
        if lt2 < 1e-12 {
            return err("the tie rod has zero length");
        }
        let mut w = Wishbone {
            cb: split(v3(hp.cylinder_bottom), lo, ln),
            u0,
            ue1,
            ue2,
            rho,
            lk,
            upper_sign: 1.0,
            zeta_t,
            sigma,
            ti,
            lt2,
            tie_sign: 1.0,
            w_local: Vec3::zeros(),
        };
        let (s0, c0) = D2::c(0.0).sin_cos();
        let blv = rot(&lo, bl, c0, s0);
        w.upper_sign = pick_branch(w.upper_abc(&blv), 0.0)?;
        let f = perp_frame(&DVec3::c(&k0));
        let (f1, f2) = (f.0.value(), f.1.value());
        let g0 = tp.dot(&f2).atan2(tp.dot(&f1));
        let kk = DVec3::c(&k0);
        w.tie_sign = pick_branch(w.tie_abc(&blv, &kk, &f.0, &f.1), g0)?;
        let u1 = f1 * g0.cos() + f2 * g0.sin();
        let u2 = k0.cross(&u1);
        let wc = v3(hp.wheel_centre) - bl0;
        w.w_local = Vec3::new(wc.dot(&u1), wc.dot(&u2), wc.dot(&k0));
        Ok(w)
    }

    fn upper_abc(&self, bl: &DVec3) -> (D2, D2, D2) {
        let d = DVec3::c(&self.u0) - *bl;
        let a = d.dotc(&self.ue1) * (2.0 * self.rho);
        let b = d.dotc(&self.ue2) * (2.0 * self.rho);
        let c = D2::c(self.lk * self.lk - self.rho * self.rho) - d.dot(&d);
        (a, b, c)
    }

    fn tie_abc(&self, bl: &DVec3, k: &DVec3, f1: &DVec3, f2: &DVec3) -> (D2, D2, D2) {
        let d = *bl + k.scalec(self.zeta_t) - DVec3::c(&self.ti);
        let a = d.dot(f1) * (2.0 * self.sigma);
        let b = d.dot(f2) * (2.0 * self.sigma);
        let c = D2::c(self.lt2 - self.sigma * self.sigma) - d.dot(&d);
        (a, b, c)
    }

    fn solve(
        &self,
        angle: f64,
        lo: &Vec3,
        bl: DVec3,
        c: D2,
        s: D2,
    ) -> Result<(DVec3, DVec3, DVec3, DVec3, DVec3), KinematicsError> {
        let cb = rot(lo, &self.cb, c, s);
        let fail = |what: &str| KinematicsError(format!("the {what} cannot close at lower-arm angle {angle:.4} rad"));
        let (ua, ub, uc) = self.upper_abc(&bl);
        let b = solve_trig(ua, ub, uc, self.upper_sign).ok_or_else(|| fail("upper arm"))?;
        let (sb, cbb) = b.sin_cos();
        let bu = DVec3::c(&self.u0) + DVec3::cs(&self.ue1, cbb * self.rho) + DVec3::cs(&self.ue2, sb * self.rho);
        let k = (bu - bl).scalec(1.0 / self.lk);
        let (f1, f2) = perp_frame(&k);
        let (ta, tb, tc) = self.tie_abc(&bl, &k, &f1, &f2);
        let g = solve_trig(ta, tb, tc, self.tie_sign).ok_or_else(|| fail("tie rod"))?;
        let (sg, cg) = g.sin_cos();
        let u1 = f1.scale(cg) + f2.scale(sg);
        let u2 = k.cross(&u1);
        let wl = &self.w_local;
        let w = bl + u1.scalec(wl.x) + u2.scalec(wl.y) + k.scalec(wl.z);
        let to = bl + k.scalec(self.zeta_t) + u1.scalec(self.sigma);
        Ok((bl, bu, to, w, cb))
    }
}
