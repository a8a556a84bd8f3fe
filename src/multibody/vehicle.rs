//! Vehicle data ([`VehicleMechanics`]), its assembly ([`Vehicle`]) and the equations of
//! motion (see the module doc of [`crate::multibody`] for the formulation).

use super::body::{point_inertia, rotation, Inertia};
use super::kinematics::{Corner, CornerKinematics, Hardpoints, KinematicsError};
use super::tyre::Tyre;
use super::vector::{Mat3, Vec3};
use crate::road::Road;

/// Number of generalized coordinates: heave, roll, pitch, four lower-arm angles, fuel slide.
pub const NQ: usize = 8;
/// Index of the chassis heave z (m) in q.
pub const HEAVE: usize = 0;
/// Index of the chassis roll angle (rad, positive lowers the right side) in q.
pub const ROLL: usize = 1;
/// Index of the chassis pitch angle (rad, positive lowers the nose) in q.
pub const PITCH: usize = 2;
/// Index of the first lower-arm angle (FL; then FR, RL, RR; rad, positive in bump) in q.
pub const ARM: usize = 3;
/// Index of the fuel slide (m, forward positive; held at 0 when the fuel is welded) in q.
pub const FUEL: usize = 7;
/// Corner names in order.
pub const CORNERS: [&str; 4] = ["FL", "FR", "RL", "RR"];

/// Chassis: frame, cabin and cargo compartment (thesis 3.2.1), without axle parts and fuel.
#[derive(Clone, Debug, PartialEq)]
pub struct Chassis {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity in vehicle axes, m.
    pub cog: [f64; 3],
    /// Inertia about its centre of gravity (tensor or eq. 6.2 box).
    pub inertia: Inertia,
    /// Factor on the inertia (section 6.5's study), -.
    pub inertia_scale: f64,
}

/// One axle, written for its front-left corner (see [`Hardpoints`]); the right side is the
/// left mirrored in y, the rear axle the front rotated 180 degrees about the vertical axis
/// and moved back by the wheelbase.
#[derive(Clone, Debug, PartialEq)]
pub struct Axle {
    /// Front-left hardpoints relative to the axle centre (x from the axle), m.
    pub hardpoints: Hardpoints,
    /// Track width, m (must equal twice the wheel centre's y: checked).
    pub track: f64,
    /// Unsprung mass per corner, lumped at the wheel centre: wheel, tyre, hub, upright and
    /// half the arms (thesis 3.1.2), kg.
    pub unsprung_mass: f64,
    /// Sprung axle parts (subframe, differential, inner arm halves, cylinders) per axle,
    /// welded to the chassis, kg.
    pub sprung_mass: f64,
    /// Centre of gravity of the sprung axle parts relative to the axle centre (front-axle
    /// form, as the hardpoints), m.
    pub sprung_cog: [f64; 3],
    /// Tyres of this axle.
    pub tyre: Tyre,
    /// Cylinder stroke between the bump stops, m (information for the struts; the mechanics
    /// do not limit travel).
    pub cylinder_stroke: f64,
}

/// How the fuel is held (section 6.6).
#[derive(Clone, Debug, PartialEq)]
pub enum FuelMount {
    /// Welded to the frame (the baseline).
    Welded,
    /// Sliding fore-aft on a spring.
    Free {
        /// Spring stiffness, N/m (1000 in section 6.6).
        stiffness: f64,
        /// Damping, N s/m (0 in section 6.6).
        damping: f64,
    },
}

/// The fuel as one mass.
#[derive(Clone, Debug, PartialEq)]
pub struct Fuel {
    /// Mass, kg.
    pub mass: f64,
    /// Neutral position in vehicle axes, m.
    pub position: [f64; 3],
    /// Welded or free.
    pub mount: FuelMount,
}

/// Everything the vehicle file carries for the mechanics (SI, vehicle axes: x forward, y
/// left, z up; origin at the front axle centre on the road, thesis 3.1.1).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleMechanics {
    /// Gravitational acceleration, m/s^2.
    pub gravity: f64,
    /// Wheelbase, m.
    pub wheelbase: f64,
    /// Forward speed (cruise control), m/s.
    pub speed: f64,
    /// Road position of the front axle at t = 0, m.
    pub start_position: f64,
    /// Frame, cabin and cargo.
    pub chassis: Chassis,
    /// Front axle.
    pub front: Axle,
    /// Rear axle (front-left form, rotated by code).
    pub rear: Axle,
    /// Fuel.
    pub fuel: Fuel,
}

impl VehicleMechanics {
    /// The GINAF Dakar truck of 2008 with the thesis's figures and assumed hardpoints.
    ///
    /// From the thesis: 11200 kg total with 60/40 front/rear; about 1500 kg of axle parts
    /// per axle; 700 kg of fuel near the rear axle; the frame (with cabin and cargo, without
    /// fuel and axles) centre of gravity 32 % of the wheelbase behind the front axle
    /// (eq. 3.4-3.5); wheelbase 4.40 m, track 2.10 m, tyre radius 0.64 m, tyre stiffness
    /// 600 kN/m (table 3.1, section 6.1); overall centre of gravity height 1.25 m
    /// (section 6.3); speed 77 km/h (chapter 5).
    ///
    /// Assumptions (the thesis keeps them confidential or does not give them; derivation in
    /// docs/ginaf.md):
    /// - unsprung mass 300 kg per corner at the wheel centre: the thesis's definition (rim
    ///   and tyre, hub, half the rods, 3.1.2) with appendix C unpublished; the other 900 kg of
    ///   each axle (subframe, inner rod halves, cylinders) is sprung, 0.70 m high on the axle;
    /// - the fuel (700 kg) on the centre line 1.0 m high, at x = -5.00 m, 0.60 m behind the
    ///   rear axle ("a little behind", 6.6, figure 6.8): with the frame at 32 % of the
    ///   wheelbase this gives the cylinder-force share 59/41 of eqs. 3.2-3.3 (the tyre loads
    ///   then split 58/42, the overall centre of gravity 1.84 m behind the front axle against
    ///   table 3.1's 1.76 m: the thesis's 60/40 and 59/41 cannot both hold once the subframe
    ///   is sprung); welded (the baseline);
    /// - the frame's centre of gravity height follows from the overall 1.25 m (1.521 m);
    /// - frame inertia: eq. 6.2's box with the frame's mass (7500 kg), length 6.7 m, width
    ///   2.2 m and a height of 2.0 m (eq. 6.2 itself, 11200 kg and 4.2 m, is the increased
    ///   inertia of section 6.5: `Inertia::Box { mass: 11200.0, length: 6.7, width: 2.2,
    ///   height: 4.2 }`);
    /// - hardpoints (c01-c09 are confidential): a double wishbone with a 0.64 m lower arm
    ///   and a slightly shorter 0.56 m upper arm (some camber gain, closing over the whole
    ///   travel), kingpin inclined 7 degrees, steering arm
    ///   pointing forward (appendix A: c08 points forward at the front axle), tie rod
    ///   nearly parallel to the lower arm (small bump steer), the cylinder from the frame to
    ///   the lower arm 0.30 m inboard of the lower ball joint (0.34 m from the pivot axis), giving an installation ratio of
    ///   about 0.53 at the static position (the hydraulics' r_i = 0.532/0.525), a cylinder
    ///   stroke of about 250 mm for 200 mm bump and 280 mm rebound wheel travel; wheel
    ///   centre at the loaded radius 0.585 m (0.64 m less the front static tyre deflection);
    /// - tyre damping 2000 N s/m (small).
    pub fn ginaf_dakar_2008() -> VehicleMechanics {
        let g = 9.81;
        let wheelbase = 4.40;
        let total = 11200.0;
        let unsprung = 300.0;
        let axle_sprung = 900.0;
        let axle_z = 0.70;
        let fuel_mass = 700.0;
        let fuel_z = 1.0;
        let frame_mass = total - 2.0 * (2.0 * unsprung + axle_sprung) - fuel_mass; // 7500 kg
        let frame_x = -0.32 * wheelbase;
        let wheel_z = 0.585;
        // a little behind the rear axle, where the cylinder forces split 59/41 (eqs. 3.2-3.3)
        let fuel_x = -wheelbase - 0.60;
        let z_cg = 1.25;
        let frame_z =
            (total * z_cg - 4.0 * unsprung * wheel_z - 2.0 * axle_sprung * axle_z - fuel_mass * fuel_z) / frame_mass;
        let hardpoints = Hardpoints {
            geometry: super::kinematics::Geometry::DoubleWishbone,
            lower_axis: [[0.30, 0.22, 0.44], [-0.30, 0.22, 0.44]],
            lower_ball_joint: [0.0, 0.86, 0.40],
            upper_axis: [[0.25, 0.24, 0.88], [-0.25, 0.24, 0.90]],
            upper_ball_joint: [-0.02, 0.80, 0.865],
            tie_rod_inner: [0.24, 0.26, 0.52],
            tie_rod_outer: [0.24, 0.84, 0.50],
            wheel_centre: [0.0, 1.05, wheel_z],
            cylinder_top: [0.0, 0.523, 1.12],
            cylinder_bottom: [0.0, 0.564, 0.43],
        };
        let axle = Axle {
            hardpoints,
            track: 2.10,
            unsprung_mass: unsprung,
            sprung_mass: axle_sprung,
            sprung_cog: [0.0, 0.0, axle_z],
            tyre: Tyre::default(),
            cylinder_stroke: 0.25,
        };
        VehicleMechanics {
            gravity: g,
            wheelbase,
            speed: 77.0 / 3.6,
            start_position: 0.0,
            chassis: Chassis {
                mass: frame_mass,
                cog: [frame_x, 0.0, frame_z],
                inertia: Inertia::Box { mass: frame_mass, length: 6.7, width: 2.2, height: 2.0 },
                inertia_scale: 1.0,
            },
            front: axle.clone(),
            rear: axle,
            fuel: Fuel { mass: fuel_mass, position: [fuel_x, 0.0, fuel_z], mount: FuelMount::Welded },
        }
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.chassis.mass
            + self.fuel.mass
            + self.front.sprung_mass
            + self.rear.sprung_mass
            + 2.0 * (self.front.unsprung_mass + self.rear.unsprung_mass)
    }

    /// Hardpoints of corner `i` (FL, FR, RL, RR) in vehicle axes.
    pub fn corner_hardpoints(&self, i: usize) -> Hardpoints {
        match i {
            0 => self.front.hardpoints.clone(),
            1 => self.front.hardpoints.mirrored(),
            2 => self.rear.hardpoints.to_rear(self.wheelbase),
            _ => self.rear.hardpoints.to_rear(self.wheelbase).mirrored(),
        }
    }

    /// Axle data of corner `i`.
    pub fn corner_axle(&self, i: usize) -> &Axle {
        if i < 2 {
            &self.front
        } else {
            &self.rear
        }
    }

    /// Check the data: positive masses and stiffnesses, finite figures, consistent track.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{what} must be positive, got {v}"))
            }
        };
        let nonneg = |v: f64, what: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{what} must be >= 0, got {v}"))
            }
        };
        pos(self.gravity, "gravity")?;
        pos(self.wheelbase, "wheelbase")?;
        if !self.speed.is_finite() || !self.start_position.is_finite() {
            return Err("speed and start position must be finite".into());
        }
        pos(self.chassis.mass, "chassis mass")?;
        pos(self.chassis.inertia_scale, "chassis inertia scale")?;
        if self.chassis.cog.iter().any(|v| !v.is_finite()) {
            return Err("chassis centre of gravity must be finite".into());
        }
        let t = self.chassis.inertia.tensor();
        if t.iter().any(|v| !v.is_finite()) || (t - t.transpose()).norm() > 1e-9 * t.norm() || t.cholesky().is_none() {
            return Err("chassis inertia must be symmetric positive definite".into());
        }
        for (name, a) in [("front", &self.front), ("rear", &self.rear)] {
            pos(a.unsprung_mass, &format!("{name} unsprung mass"))?;
            nonneg(a.sprung_mass, &format!("{name} sprung axle mass"))?;
            pos(a.tyre.radius, &format!("{name} tyre radius"))?;
            pos(a.tyre.stiffness, &format!("{name} tyre stiffness"))?;
            nonneg(a.tyre.damping, &format!("{name} tyre damping"))?;
            nonneg(a.tyre.damping_ramp, &format!("{name} tyre damping ramp"))?;
            if (2.0 * a.hardpoints.wheel_centre[1] - a.track).abs() > 1e-6 {
                return Err(format!(
                    "{name} track {} m differs from twice the wheel centre's y ({} m)",
                    a.track,
                    2.0 * a.hardpoints.wheel_centre[1]
                ));
            }
            if a.sprung_cog.iter().any(|v| !v.is_finite()) {
                return Err(format!("{name} sprung axle centre of gravity must be finite"));
            }
        }
        nonneg(self.fuel.mass, "fuel mass")?;
        if self.fuel.position.iter().any(|v| !v.is_finite()) {
            return Err("fuel position must be finite".into());
        }
        if let FuelMount::Free { stiffness, damping } = self.fuel.mount {
            pos(stiffness, "fuel spring stiffness")?;
            nonneg(damping, "fuel damping")?;
            pos(self.fuel.mass, "free fuel mass")?;
        }
        Ok(())
    }
}

/// Everything one evaluation of the equations of motion yields (all preallocated arrays).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MechOutputs {
    /// Generalized accelerations.
    pub qdd: [f64; NQ],
    /// Generalized forces `Q` (applied minus convective and gyroscopic), the right-hand side.
    pub gen_force: [f64; NQ],
    /// Corner kinematics (chassis axes).
    pub kin: [CornerKinematics; 4],
    /// Strut length, m.
    pub strut_length: [f64; 4],
    /// Strut length rate, m/s.
    pub strut_rate: [f64; 4],
    /// Strut force, N (positive pushes apart).
    pub strut_force: [f64; 4],
    /// Tyre vertical force, N.
    pub tyre_force: [f64; 4],
    /// Tyre deflection, m (negative when airborne).
    pub tyre_deflection: [f64; 4],
    /// Tyre deflection rate, m/s (0 when airborne).
    pub tyre_deflection_rate: [f64; 4],
    /// Road height under each wheel centre, m.
    pub road_height: [f64; 4],
    /// Rate of the road height along each wheel's path, m/s (0 when airborne).
    pub road_height_rate: [f64; 4],
    /// Wheel centres in world axes (x along the road), m.
    pub wheel_centre: [[f64; 3]; 4],
    /// Wheel centre velocities in world axes (m/s; x includes the cruise speed).
    pub wheel_velocity: [[f64; 3]; 4],
    /// Kinetic energy relative to the frame moving at the cruise speed, J.
    pub kinetic_energy: f64,
    /// Gravitational potential energy (zero at road level), J.
    pub gravity_energy: f64,
    /// Energy in the tyre springs, J.
    pub tyre_energy: f64,
    /// Energy in the fuel spring, J.
    pub fuel_spring_energy: f64,
    /// Power delivered by the struts, `sum F l_dot`, W.
    pub strut_power: f64,
    /// Power delivered by the road, `sum F_tyre h_dot`, W.
    pub road_power: f64,
    /// Power dissipated by the tyre dampers, `sum (F - k delta+) delta_dot`, W.
    pub tyre_damping_power: f64,
}

/// The assembled vehicle: corners prepared from the hardpoints, the chassis body (frame plus
/// sprung axle parts) reduced to one mass, centre of gravity and inertia.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The data it was built from.
    pub data: VehicleMechanics,
    /// Corners FL, FR, RL, RR (vehicle axes).
    pub corners: [Corner; 4],
    /// Sprung body mass (frame, cabin, cargo, sprung axle parts; not the fuel), kg.
    pub body_mass: f64,
    /// Sprung body centre of gravity (chassis axes), m.
    pub body_cog: Vec3,
    /// Sprung body inertia about its centre of gravity (chassis axes), kg m^2.
    pub body_inertia: Mat3,
    unsprung: [f64; 4],
    tyres: [Tyre; 4],
    fuel_mass: f64,
    fuel_pos: Vec3,
    fuel_spring: Option<(f64, f64)>,
}

#[inline]
fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    a.cross(b)
}

type MassMatrix = nalgebra::SMatrix<f64, NQ, NQ>;
type GenVector = nalgebra::SVector<f64, NQ>;

/// The chassis attitude and rates shared by every body in one evaluation.
struct Frame {
    rm: Mat3,
    gphi: Vec3,
    gth: Vec3,
    omega: Vec3,
    alpha_c: Vec3,
    zref: f64,
    g: f64,
    /// The forward (x) parts of the body centre of gravity's Jacobian columns for roll and
    /// pitch and of its convective acceleration: the reference point moves so that the
    /// centre of gravity's forward position is the prescribed one, so every point's x
    /// Jacobian and convective term lose these (the body's own become zero).
    cog_x: [f64; 3],
}

impl Frame {
    /// Add a point mass `m` at chassis point `w` moving along its own coordinate `k` (with
    /// `dw/dq_k = wd`, `d2w/dq_k2 = wdd`), loaded by a vertical external force `fz_ext`, to
    /// the mass matrix and generalized forces; return its gravitational potential energy.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn point(
        &self,
        mm: &mut MassMatrix,
        qf: &mut GenVector,
        qd: &[f64],
        m: f64,
        w: &Vec3,
        wd: &Vec3,
        wdd: &Vec3,
        k: Option<usize>,
        fz_ext: f64,
    ) -> f64 {
        let ez = Vec3::z();
        let r = self.rm * w;
        let qk = k.map_or(0.0, |k| qd[k]);
        let jk = self.rm * wd;
        let u = jk * qk;
        let ex = Vec3::x();
        let j = [ez, cross(&self.gphi, &r) - ex * self.cog_x[0], cross(&self.gth, &r) - ex * self.cog_x[1], jk];
        let conv = cross(&self.alpha_c, &r)
            + cross(&self.omega, &cross(&self.omega, &r))
            + cross(&self.omega, &u) * 2.0
            + self.rm * wdd * (qk * qk)
            - ex * self.cog_x[2];
        let f = ez * (fz_ext - m * self.g) - conv * m;
        let idx = [HEAVE, ROLL, PITCH, k.unwrap_or(0)];
        let n = if k.is_some() { 4 } else { 3 };
        for a in 0..n {
            qf[idx[a]] += j[a].dot(&f);
            for b in a..n {
                let v = m * j[a].dot(&j[b]);
                mm[(idx[a], idx[b])] += v;
                if b != a {
                    mm[(idx[b], idx[a])] += v;
                }
            }
        }
        m * self.g * (self.zref + r.z)
    }
}

/// Solve `M x = b` for the vehicle's mass matrix, which is an arrowhead: a dense 3x3 chassis
/// block (heave, roll, pitch), each further coordinate (arm angles, fuel slide) coupled only
/// to the chassis block and itself. Eliminating those five (Schur complement on the chassis
/// block) costs a 3x3 Cholesky and a few dot products instead of an 8x8 factorization.
/// `None` when `M` is not positive definite.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN diagonal must fail
fn solve_arrowhead(mm: &MassMatrix, b: &GenVector) -> Option<GenVector> {
    let mut a = Mat3::from_fn(|r, c| mm[(r, c)]);
    let mut bc = Vec3::new(b[0], b[1], b[2]);
    let mut cs = [Vec3::zeros(); NQ - 3];
    for j in 3..NQ {
        let d = mm[(j, j)];
        if !(d > 0.0) {
            return None;
        }
        let c = Vec3::new(mm[(0, j)], mm[(1, j)], mm[(2, j)]);
        a -= c * (c.transpose() / d);
        bc -= c * (b[j] / d);
        cs[j - 3] = c;
    }
    let xc = a.cholesky()?.solve(&bc);
    let mut x = GenVector::zeros();
    x[0] = xc[0];
    x[1] = xc[1];
    x[2] = xc[2];
    for j in 3..NQ {
        x[j] = (b[j] - cs[j - 3].dot(&xc)) / mm[(j, j)];
    }
    Some(x)
}

impl Vehicle {
    /// Assemble and validate.
    pub fn new(data: &VehicleMechanics) -> Result<Vehicle, String> {
        data.validate()?;
        let mk = |i: usize| {
            Corner::new(&data.corner_hardpoints(i)).map_err(|e: KinematicsError| format!("corner {}: {e}", CORNERS[i]))
        };
        let corners = [mk(0)?, mk(1)?, mk(2)?, mk(3)?];
        let ch = &data.chassis;
        let frame_cog = Vec3::from(ch.cog);
        let fa = Vec3::from(data.front.sprung_cog);
        let r = data.rear.sprung_cog;
        let ra = Vec3::new(-r[0] - data.wheelbase, r[1], r[2]);
        let parts = [(ch.mass, frame_cog), (data.front.sprung_mass, fa), (data.rear.sprung_mass, ra)];
        let m: f64 = parts.iter().map(|p| p.0).sum();
        let cog = parts.iter().map(|p| p.1 * p.0).sum::<Vec3>() / m;
        let mut inertia = ch.inertia.tensor() * ch.inertia_scale;
        for (mi, ri) in parts {
            inertia += point_inertia(mi, &(ri - cog));
        }
        let fuel_spring = match data.fuel.mount {
            FuelMount::Welded => None,
            FuelMount::Free { stiffness, damping } => Some((stiffness, damping)),
        };
        Ok(Vehicle {
            corners,
            body_mass: m,
            body_cog: cog,
            body_inertia: inertia,
            unsprung: std::array::from_fn(|i| data.corner_axle(i).unsprung_mass),
            tyres: std::array::from_fn(|i| data.corner_axle(i).tyre.clone()),
            fuel_mass: data.fuel.mass,
            fuel_pos: Vec3::from(data.fuel.position),
            fuel_spring,
            data: data.clone(),
        })
    }

    /// Whether the fuel slides (its coordinate is free).
    pub fn fuel_free(&self) -> bool {
        self.fuel_spring.is_some()
    }

    /// Corner kinematics at the arm angles in `q`.
    pub fn corner_kinematics(&self, q: &[f64]) -> Result<[CornerKinematics; 4], String> {
        let k = |i: usize| self.corners[i].evaluate_fast(q[ARM + i]).map_err(|e| format!("corner {}: {e}", CORNERS[i]));
        Ok([k(0)?, k(1)?, k(2)?, k(3)?])
    }

    /// The equations of motion at time `t`: from `q`, `qd`, the corner kinematics `kin`
    /// (from [`Vehicle::corner_kinematics`] at `q`) and the strut forces, fill `out` (the
    /// accelerations `qdd`, the generalized forces, tyre forces, energies and powers).
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        kin: &[CornerKinematics; 4],
        strut_force: &[f64; 4],
        road: &dyn Road,
        out: &mut MechOutputs,
    ) -> Result<(), String> {
        let g = self.data.gravity;
        let ez = Vec3::z();
        let rm = rotation(q[ROLL], q[PITCH]);
        let (st, ct) = q[PITCH].sin_cos();
        let gphi = Vec3::new(ct, 0.0, -st);
        let gth = Vec3::y();
        let (pd, td) = (qd[ROLL], qd[PITCH]);
        let omega = gphi * pd + gth * td;
        let alpha_c = cross(&gth, &gphi) * (pd * td);
        // The centre of gravity of the sprung body moves forward at the cruise speed (its
        // forward position is prescribed, not the reference point's): the reference point
        // (the front axle centre on the road at rest) moves back as the body pitches forward
        // about it, so the centre of gravity's height has only its physical effect (thesis
        // 6.3; prescribing the reference point dragged the centre of gravity horizontally and
        // made its height act as pitch inertia).
        let rc = rm * self.body_cog;
        let wc = cross(&omega, &rc);
        let cog_x = [cross(&gphi, &rc).x, cross(&gth, &rc).x, (cross(&alpha_c, &rc) + cross(&omega, &wc)).x];
        let xref = self.data.start_position + self.data.speed * t - (rc.x - self.body_cog.x);
        let pref = Vec3::new(xref, 0.0, q[HEAVE]);
        // velocity of the reference point: cruise speed less the centre of gravity's forward
        // velocity relative to it
        let vref = Vec3::new(self.data.speed - wc.x, 0.0, 0.0);

        let mut mm = MassMatrix::zeros();
        let mut qf = GenVector::zeros();
        let mut gravity_energy = 0.0;

        // sprung body: translation of its CoG and rotation
        {
            let m = self.body_mass;
            let r = rc;
            let ex = Vec3::x();
            let j = [ez, cross(&gphi, &r) - ex * cog_x[0], cross(&gth, &r) - ex * cog_x[1]];
            let conv = cross(&alpha_c, &r) + cross(&omega, &cross(&omega, &r)) - ex * cog_x[2];
            let f = ez * (-m * g) - conv * m;
            let iw = rm * self.body_inertia * rm.transpose();
            let jw = [Vec3::zeros(), gphi, gth];
            let gyro = iw * alpha_c + cross(&omega, &(iw * omega));
            let iwj = [Vec3::zeros(), iw * gphi, iw * gth];
            for a in 0..3 {
                qf[a] += j[a].dot(&f) - jw[a].dot(&gyro);
                for b in 0..3 {
                    mm[(a, b)] += m * j[a].dot(&j[b]) + jw[a].dot(&iwj[b]);
                }
            }
            gravity_energy += m * g * (pref.z + r.z);
        }

        let frame = Frame { rm, gphi, gth, omega, alpha_c, zref: pref.z, g, cog_x };
        // wheels: positions and velocities first (tyre forces depend on them)
        let mut tyre_energy = 0.0;
        let mut road_power = 0.0;
        let mut damp_power = 0.0;
        let mut strut_power = 0.0;
        for i in 0..4 {
            let kc = &kin[i];
            let r = rm * kc.wheel;
            let p = pref + r;
            let ad = qd[ARM + i];
            let v = vref + ez * qd[HEAVE] + cross(&omega, &r) + rm * kc.wheel_d * ad;
            let tyre = &self.tyres[i];
            let h = road.height(p.x, p.y);
            if !h.is_finite() {
                return Err(format!("road height is not finite at x = {} m, y = {} m", p.x, p.y));
            }
            let delta = tyre.radius - (p.z - h);
            let (mut hdot, mut ddot, mut f) = (0.0, 0.0, 0.0);
            if delta > 0.0 {
                // the slope of the piece under the wheel (never a difference across a jump)
                let (hx, hy) = road.gradient(p.x, p.y);
                hdot = hx * v.x + hy * v.y;
                ddot = hdot - v.z;
                f = tyre.force(delta, ddot);
            }
            tyre_energy += tyre.energy(delta);
            road_power += f * hdot;
            damp_power += (f - tyre.stiffness * delta.max(0.0)) * ddot;
            out.tyre_force[i] = f;
            out.tyre_deflection[i] = delta;
            out.tyre_deflection_rate[i] = ddot;
            out.road_height[i] = h;
            out.road_height_rate[i] = hdot;
            out.wheel_centre[i] = [p.x, p.y, p.z];
            out.wheel_velocity[i] = [v.x, v.y, v.z];
            gravity_energy += frame.point(
                &mut mm,
                &mut qf,
                qd,
                self.unsprung[i],
                &kc.wheel,
                &kc.wheel_d,
                &kc.wheel_dd,
                Some(ARM + i),
                f,
            );
            // strut
            let fs = strut_force[i];
            qf[ARM + i] += fs * kc.length_d;
            out.strut_length[i] = kc.length;
            out.strut_rate[i] = kc.length_d * ad;
            out.strut_force[i] = fs;
            strut_power += fs * kc.length_d * ad;
        }

        // fuel
        let mut fuel_energy = 0.0;
        if self.fuel_mass > 0.0 {
            match self.fuel_spring {
                None => {
                    gravity_energy += frame.point(
                        &mut mm,
                        &mut qf,
                        qd,
                        self.fuel_mass,
                        &self.fuel_pos,
                        &Vec3::zeros(),
                        &Vec3::zeros(),
                        None,
                        0.0,
                    );
                }
                Some((k, c)) => {
                    let w = self.fuel_pos + Vec3::x() * q[FUEL];
                    gravity_energy += frame.point(
                        &mut mm,
                        &mut qf,
                        qd,
                        self.fuel_mass,
                        &w,
                        &Vec3::x(),
                        &Vec3::zeros(),
                        Some(FUEL),
                        0.0,
                    );
                    qf[FUEL] += -k * q[FUEL] - c * qd[FUEL];
                    fuel_energy = 0.5 * k * q[FUEL] * q[FUEL];
                }
            }
        }
        if self.fuel_spring.is_none() || self.fuel_mass <= 0.0 {
            mm[(FUEL, FUEL)] = 1.0;
            qf[FUEL] = 0.0;
        }

        let qdv = nalgebra::SVector::<f64, NQ>::from_column_slice(qd);
        out.kinetic_energy = 0.5 * qdv.dot(&(mm * qdv));
        if self.fuel_spring.is_none() {
            out.kinetic_energy -= 0.5 * qd[FUEL] * qd[FUEL];
        }
        out.gravity_energy = gravity_energy;
        out.tyre_energy = tyre_energy;
        out.fuel_spring_energy = fuel_energy;
        out.strut_power = strut_power;
        out.road_power = road_power;
        out.tyre_damping_power = damp_power;
        out.kin = *kin;
        out.gen_force.copy_from_slice(qf.as_slice());
        let qdd = solve_arrowhead(&mm, &qf).ok_or_else(|| "the mass matrix is not positive definite".to_string())?;
        if qdd.iter().any(|v| !v.is_finite()) {
            return Err(format!("the accelerations are not finite at t = {t} s"));
        }
        out.qdd.copy_from_slice(qdd.as_slice());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arrowhead solve agrees with a dense Cholesky on the structure the equations of
    /// motion assemble, and refuses an indefinite matrix.
    #[test]
    fn arrowhead_solve_matches_cholesky() {
        let mut mm = MassMatrix::zeros();
        let mut k = 0.37f64;
        let mut next = || {
            k = (k * 9301.0 + 49297.0) % 233280.0;
            k / 233280.0 - 0.5
        };
        let mut c = Mat3::from_fn(|_, _| next());
        c = c * c.transpose() + Mat3::identity() * 3.0;
        for r in 0..3 {
            for q in 0..3 {
                mm[(r, q)] = c[(r, q)];
            }
        }
        for j in 3..NQ {
            mm[(j, j)] = 1.0 + next().abs();
            for r in 0..3 {
                let v = 0.3 * next();
                mm[(r, j)] = v;
                mm[(j, r)] = v;
            }
        }
        let b = GenVector::from_fn(|_, _| next());
        let x = solve_arrowhead(&mm, &b).unwrap();
        let y = mm.cholesky().unwrap().solve(&b);
        assert!((x - y).norm() < 1e-12 * y.norm(), "{x} vs {y}");
        mm[(3, 3)] = -1.0;
        assert!(solve_arrowhead(&mm, &b).is_none());
    }
}
