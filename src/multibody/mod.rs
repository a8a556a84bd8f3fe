//! Full-vehicle mechanics of the GINAF Dakar truck (thesis ch. 3.1-3.2, ch. 6; issue 5),
//! knowing nothing of hydraulics.
//!
//! **Owns:** the vehicle's mechanical data ([`VehicleMechanics`]), corner kinematics from
//! hardpoints: double wishbone ([`kinematics`]) and McPherson strut ([`mcpherson`]), one
//! [`Geometry`] per axle, the chassis and fuel bodies, vertical
//! point-contact tyres ([`tyre`]), the equations of motion ([`vehicle`]), their time
//! integration ([`integrate`]) and static equilibrium ([`statics`]).
//! **Must not:** know the hydraulics (a strut is a force element along its length, the
//! [`StrutForces`] trait), read files, or define roads (it uses [`crate::road::Road`]).
//!
//! # Formulation, and why
//! *Minimal coordinates* (8): chassis heave `z`, roll `phi`, pitch `theta` with an exact 3-D
//! rotation `R = R_y(theta) R_x(phi)` (no small angles); one lower-arm angle `a_i` per corner
//! (FL, FR, RL, RR), the upper arm (or McPherson strut), upright and tie rod following by
//! loop closure in closed form; the fuel's fore-aft slide `s` (held at 0 when welded). The forward position of
//! the sprung body's centre of gravity is prescribed, `x_cg = x_cg0 + V t` (cruise control,
//! thesis 3.2): the reference point (the front axle centre on the road) moves back as the body
//! pitches forward, `x_ref = x0 + V t - ((R c)_x - c_x)`, so that pitching does not drag the
//! centre of gravity horizontally and its height has only its physical effect (issue 15:
//! prescribing the reference point made the height act as pitch inertia, thesis 6.3 finds it
//! negligible); lateral position and yaw are held
//! (straight steering): vertical point-contact tyres give no lateral force, so these degrees
//! of freedom have no restoring force and would only drift. Minimal coordinates were chosen
//! over a constrained (DAE) multibody formulation because the double wishbone closes in
//! closed form: no constraint drift, no index reduction, an 8x8 mass matrix, and the cost per
//! evaluation stays well under a microsecond-scale budget.
//!
//! *Equations* by virtual power (Kane): each body's velocity is linear in `qd`,
//! `v = J(q) qd + V e_x`, with `J` from the exact derivatives of the kinematics
//! (forward-mode AD, [`vector::D2`]); its acceleration `J qdd + Jdot qd`. Then
//! ```text
//! M(q) qdd = Q(q, qd, t),   M = sum m J^T J + J_w^T I J_w,
//! Q = sum J^T (F - m Jdot qd) - J_w^T (I alpha_c + w x I w)
//! ```
//! with the convective terms `Jdot qd` (centripetal, Coriolis, `d2w/da2 a_dot^2`) and the
//! gyroscopic term written out, so the continuous equations conserve energy exactly
//! (checked by `tests/multibody_dynamics.rs`, `energy_is_conserved_and_converges_fourth_order`). Bodies: the sprung body (frame, cabin, cargo
//! and the sprung axle parts) with its inertia tensor; one point mass per corner at the
//! wheel centre (wheel, tyre, hub, upright, half the arms; thesis 3.1.2: the wheel's spin
//! and the upright's rotary inertia are neglected); the fuel as a point mass on the chassis
//! (welded, or on a 1000 N/m fore-aft spring, section 6.6). Forces: gravity (9.81 m/s^2),
//! tyres (vertical at the wheel centre, only while in contact: the truck can fly), struts
//! (force `F` along the strut gives `F dl/da` on its arm angle), the fuel spring.
//!
//! *Energy* in the frame moving at `V`: the balance
//! `T' + V_grav + E_tyres + E_fuel - W_struts - W_road + W_tyre_damping` is constant, where `W_road = int sum F_tyre h_dot dt` is the work of the
//! road lifting the contact points; the cruise control's work (the horizontal force that
//! keeps `x_cg = x_cg0 + V t` while the bodies' horizontal momentum changes) drops out in that
//! frame.
//!
//! *Integrators* ([`integrate`]) over `[q, qd, strut states, work quadratures]`: the
//! error-controlled Bogacki-Shampine 3(2) pair with dense output ([`Simulation::adaptive_step`],
//! [`Tolerance`]; Dormand-Prince 5(4) selectable), which steps exactly to the road's
//! breakpoints ([`crate::road::Road::next_breakpoint`]: the ramp's drop, the blocks' faces)
//! so that no jump of the road lies inside a step, and fixed-step classic RK4
//! ([`Simulation::step`], the reference). The fastest mechanical mode is the wheel hop,
//! `sqrt((k_tyre + k_strut r^2) / m_u)` = about 7.5 Hz with 600 kN/m tyres and 300 kg corners (the
//! hydraulics' stiff accumulators raise it little): the system is not stiff, an explicit
//! method is right, and the adaptive steps (up to 20 ms) are set by accuracy, not stability.
//! Contact onsets and valve crackings are kinks (force continuous, derivative not): the
//! error control shortens the steps around them. The stepping loops allocate nothing.
//!
//! *Mass matrix*: an arrowhead (the chassis block coupled to each arm angle and the fuel
//! slide, which are not coupled to one another), solved by a Schur complement on the 3x3
//! chassis block rather than an 8x8 Cholesky.
pub mod body;
pub mod integrate;
pub mod kinematics;
pub mod mcpherson;
pub mod statics;
pub mod strut;
pub mod tyre;
pub mod vector;
pub mod vehicle;

pub use body::{box_inertia, Inertia};
pub use integrate::{AdaptiveStats, Energy, Pair, Simulation, Tolerance};
pub use kinematics::{Corner, CornerKinematics, Geometry, Hardpoints};
pub use statics::{equilibrium_at_lengths, equilibrium_free, StaticState};
pub use strut::{SpringDamper, StrutForces};
pub use tyre::Tyre;
pub use vehicle::{Axle, Chassis, Fuel, FuelMount, MechOutputs, Vehicle, VehicleMechanics};
