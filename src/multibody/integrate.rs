//! Time integration of the vehicle: fixed-step classic RK4 over
//! `[q, qd, strut states, work quadratures]`, with a step API for recording outputs.

use super::statics::{equilibrium_at_lengths, equilibrium_free, StaticState};
use super::strut::StrutForces;
use super::vehicle::{MechOutputs, Vehicle, VehicleMechanics, FUEL, NQ};
use crate::road::Road;

/// Number of work quadratures at the end of the state: strut work, road work, tyre damping.
pub const WORKS: usize = 3;

/// Energy balance of the mechanics at an instant (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy relative to the frame moving at the cruise speed.
    pub kinetic: f64,
    /// Gravitational potential energy (zero at road level).
    pub gravity: f64,
    /// Tyre springs.
    pub tyre_springs: f64,
    /// Fuel spring.
    pub fuel_spring: f64,
    /// Work done on the vehicle by the struts since the start, `int sum F l_dot dt`.
    pub strut_work: f64,
    /// Work done on the vehicle by the road since the start, `int sum F_tyre h_dot dt`.
    pub road_work: f64,
    /// Energy dissipated by the tyre dampers since the start.
    pub tyre_damping_loss: f64,
}

impl Energy {
    /// `kinetic + gravity + tyre_springs + fuel_spring - strut_work - road_work +
    /// tyre_damping_loss`: constant in time for the exact solution (the cruise control's
    /// work drops out in the moving frame, thesis 3.2's constant speed).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.gravity + self.tyre_springs + self.fuel_spring - self.strut_work - self.road_work
            + self.tyre_damping_loss
    }
}

/// A running vehicle simulation over one road with one set of strut force elements.
///
/// State layout: `y[0..8] = q`, `y[8..16] = qd`, then the struts' states, then the three
/// work quadratures. Nothing is allocated per step.
pub struct Simulation<'r, S: StrutForces> {
    vehicle: Vehicle,
    road: &'r dyn Road,
    struts: S,
    t: f64,
    y: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    out: MechOutputs,
    scratch: MechOutputs,
    out_valid: bool,
    ns: usize,
}

#[allow(clippy::too_many_arguments)]
fn derivative<S: StrutForces>(
    vehicle: &Vehicle,
    road: &dyn Road,
    struts: &mut S,
    ns: usize,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    out: &mut MechOutputs,
) -> Result<(), String> {
    let (q, rest) = y.split_at(NQ);
    let (qd, rest) = rest.split_at(NQ);
    let states = &rest[..ns];
    let kin = vehicle.corner_kinematics(q)?;
    let length: [f64; 4] = std::array::from_fn(|i| kin[i].length);
    let rate: [f64; 4] = std::array::from_fn(|i| kin[i].length_d * qd[super::vehicle::ARM + i]);
    let mut force = [0.0; 4];
    {
        let dstates = &mut dy[2 * NQ..2 * NQ + ns];
        struts.evaluate(t, &length, &rate, states, &mut force, dstates)?;
    }
    if force.iter().any(|f| !f.is_finite()) {
        return Err(format!("a strut force is not finite at t = {t} s: {force:?}"));
    }
    vehicle.evaluate(t, q, qd, &kin, &force, road, out)?;
    dy[..NQ].copy_from_slice(qd);
    dy[NQ..2 * NQ].copy_from_slice(&out.qdd);
    let w = 2 * NQ + ns;
    dy[w] = out.strut_power;
    dy[w + 1] = out.road_power;
    dy[w + 2] = out.tyre_damping_power;
    Ok(())
}

impl<'r, S: StrutForces> Simulation<'r, S> {
    /// A simulation at t = 0 with the chassis at the design position (q = 0, at rest) and
    /// the struts' initial states. Use [`Simulation::set_q`] with a static solution
    /// ([`crate::multibody::statics`]) to start from equilibrium.
    pub fn new(mech: &VehicleMechanics, road: &'r dyn Road, struts: S) -> Result<Self, String> {
        let vehicle = Vehicle::new(mech)?;
        Self::from_vehicle(vehicle, road, struts)
    }

    /// As [`Simulation::new`] from an assembled vehicle.
    pub fn from_vehicle(vehicle: Vehicle, road: &'r dyn Road, struts: S) -> Result<Self, String> {
        if struts.struts() != 4 {
            return Err(format!("the vehicle has 4 struts, the force elements {}", struts.struts()));
        }
        let ns = struts.states();
        let n = 2 * NQ + ns + WORKS;
        let mut y = vec![0.0; n];
        struts.initial_states(&mut y[2 * NQ..2 * NQ + ns]);
        Ok(Simulation {
            vehicle,
            road,
            struts,
            t: 0.0,
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
            y,
            out: MechOutputs::default(),
            scratch: MechOutputs::default(),
            out_valid: false,
            ns,
        })
    }

    /// One RK4 step of `h` seconds.
    #[allow(clippy::needless_range_loop)]
    pub fn step(&mut self, h: f64) -> Result<(), String> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("the step must be positive, got {h}"));
        }
        let (v, r, ns, t) = (&self.vehicle, self.road, self.ns, self.t);
        if !self.out_valid {
            derivative(v, r, &mut self.struts, ns, t, &self.y, &mut self.k[0], &mut self.out)?;
        }
        self.out_valid = false;
        let n = self.y.len();
        let [k1, k2, k3, k4] = &mut self.k;
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * k1[i];
        }
        derivative(v, r, &mut self.struts, ns, t + 0.5 * h, &self.tmp, k2, &mut self.scratch)?;
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * k2[i];
        }
        derivative(v, r, &mut self.struts, ns, t + 0.5 * h, &self.tmp, k3, &mut self.scratch)?;
        for i in 0..n {
            self.tmp[i] = self.y[i] + h * k3[i];
        }
        derivative(v, r, &mut self.struts, ns, t + h, &self.tmp, k4, &mut self.scratch)?;
        for i in 0..n {
            self.y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        self.t += h;
        Ok(())
    }

    /// Step until `t_end` with steps of at most `h` (the last one shortened).
    pub fn run_to(&mut self, t_end: f64, h: f64) -> Result<(), String> {
        while self.t < t_end - 1e-12 * t_end.abs().max(1.0) {
            let hh = h.min(t_end - self.t);
            self.step(hh)?;
        }
        Ok(())
    }

    /// Outputs at the current state (computed once per state; the next step reuses the
    /// evaluation as its first stage).
    pub fn outputs(&mut self) -> Result<&MechOutputs, String> {
        if !self.out_valid {
            derivative(&self.vehicle, self.road, &mut self.struts, self.ns, self.t, &self.y, &mut self.k[0], &mut self.out)?;
            self.out_valid = true;
        }
        Ok(&self.out)
    }

    /// Energy balance at the current state.
    pub fn energy(&mut self) -> Result<Energy, String> {
        let w = 2 * NQ + self.ns;
        let (sw, rw, dl) = (self.y[w], self.y[w + 1], self.y[w + 2]);
        let o = self.outputs()?;
        Ok(Energy {
            kinetic: o.kinetic_energy,
            gravity: o.gravity_energy,
            tyre_springs: o.tyre_energy,
            fuel_spring: o.fuel_spring_energy,
            strut_work: sw,
            road_work: rw,
            tyre_damping_loss: dl,
        })
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Generalized coordinates (see [`crate::multibody::vehicle::NQ`] and the index constants).
    pub fn q(&self) -> &[f64] {
        &self.y[..NQ]
    }
    /// Generalized velocities.
    pub fn qd(&self) -> &[f64] {
        &self.y[NQ..2 * NQ]
    }
    /// The struts' states.
    pub fn strut_states(&self) -> &[f64] {
        &self.y[2 * NQ..2 * NQ + self.ns]
    }
    /// The whole state vector.
    pub fn state(&self) -> &[f64] {
        &self.y
    }
    /// Set the coordinates and velocities (e.g. from a static solution); the fuel slide is
    /// forced to 0 when the fuel is welded.
    pub fn set_q(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String> {
        if q.len() != NQ || qd.len() != NQ || q.iter().chain(qd).any(|v| !v.is_finite()) {
            return Err(format!("q and qd need {NQ} finite values each"));
        }
        self.y[..NQ].copy_from_slice(q);
        self.y[NQ..2 * NQ].copy_from_slice(qd);
        if !self.vehicle.fuel_free() {
            self.y[FUEL] = 0.0;
            self.y[NQ + FUEL] = 0.0;
        }
        self.out_valid = false;
        Ok(())
    }
    /// Set the struts' states.
    pub fn set_strut_states(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != self.ns {
            return Err(format!("the struts have {} states, got {}", self.ns, s.len()));
        }
        self.y[2 * NQ..2 * NQ + self.ns].copy_from_slice(s);
        self.out_valid = false;
        Ok(())
    }
    /// Set the time (the road position follows: x = start + speed t).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        self.out_valid = false;
    }
    /// The assembled vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The road.
    pub fn road(&self) -> &'r dyn Road {
        self.road
    }
    /// The strut force elements.
    pub fn struts(&self) -> &S {
        &self.struts
    }
    /// The strut force elements, mutable (invalidates the cached outputs).
    pub fn struts_mut(&mut self) -> &mut S {
        self.out_valid = false;
        &mut self.struts
    }
    /// The static equilibrium at the current time's road position with the given strut
    /// lengths (ride-height control): pose, strut forces and tyre loads
    /// ([`crate::multibody::statics::equilibrium_at_lengths`]).
    pub fn equilibrium_at_lengths(&self, lengths: &[f64; 4]) -> Result<StaticState, String> {
        equilibrium_at_lengths(&self.vehicle, self.road, self.t, lengths)
    }
    /// The static equilibrium with this simulation's force elements at their current states
    /// ([`crate::multibody::statics::equilibrium_free`]), from the current pose as the guess.
    pub fn equilibrium_free(&mut self) -> Result<StaticState, String> {
        let mut guess = [0.0; NQ];
        guess.copy_from_slice(&self.y[..NQ]);
        let states = self.y[2 * NQ..2 * NQ + self.ns].to_vec();
        self.out_valid = false;
        equilibrium_free(&self.vehicle, self.road, self.t, &mut self.struts, &states, &guess)
    }
    /// Place the vehicle at rest in a static state.
    pub fn set_static(&mut self, s: &StaticState) -> Result<(), String> {
        self.set_q(&s.q, &[0.0; NQ])
    }
    /// Chassis heave (m), roll (rad), pitch (rad).
    pub fn chassis(&self) -> (f64, f64, f64) {
        (self.y[0], self.y[1], self.y[2])
    }
}
