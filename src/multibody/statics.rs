//! Static equilibrium of the vehicle standing on the road.
//!
//! At rest (`qd = 0`) the equations of motion reduce to `Q(q) = 0`: gravity, tyre, strut
//! and fuel-spring generalized forces in balance.
//! - [`equilibrium_at_lengths`]: ride-height control. The strut lengths are given, so the
//!   arm angles are known; each strut force enters only its own arm equation
//!   (`Q_a = F dl/da + ...`), so the chassis equations (heave, roll, pitch, fuel slide) are
//!   solved alone by Newton and the strut forces then follow, linearly, from the arm
//!   equations. The hydraulics then set oil so that these forces are produced.
//! - [`equilibrium_free`]: given force elements with fixed states (springs, or a circuit's
//!   gas volumes), Newton on all coordinates.
//!
//! Both use a finite-difference Jacobian (the unknowns are few) with a backtracking line
//! search on the residual norm.

use super::strut::StrutForces;
use super::vehicle::{MechOutputs, Vehicle, ARM, FUEL, HEAVE, NQ, PITCH, ROLL};
use crate::road::Road;

/// A static equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StaticState {
    /// Generalized coordinates (qd = 0).
    pub q: [f64; NQ],
    /// Strut lengths, m.
    pub strut_length: [f64; 4],
    /// Strut forces, N (positive pushes apart).
    pub strut_force: [f64; 4],
    /// Installation ratios at the equilibrium, -.
    pub installation_ratio: [f64; 4],
    /// Tyre loads, N.
    pub tyre_force: [f64; 4],
    /// Tyre deflections, m.
    pub tyre_deflection: [f64; 4],
    /// Residual max |Q| (N or N m).
    pub residual: f64,
}

fn residual(
    v: &Vehicle,
    road: &dyn Road,
    t: f64,
    q: &[f64; NQ],
    force: &[f64; 4],
    out: &mut MechOutputs,
) -> Result<(), String> {
    let kin = v.corner_kinematics(q)?;
    v.evaluate(t, q, &[0.0; NQ], &kin, force, road, out)
}

/// Newton with a finite-difference Jacobian and backtracking on `unknowns` of q, the
/// residual `f(q) -> components` (same count).
fn newton(
    q: &mut [f64; NQ],
    unknowns: &[usize],
    scale: f64,
    mut f: impl FnMut(&[f64; NQ], &mut [f64; NQ]) -> Result<(), String>,
) -> Result<f64, String> {
    let n = unknowns.len();
    let mut r = [0.0; NQ];
    let norm = |r: &[f64; NQ]| r[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    f(q, &mut r)?;
    let mut rn = norm(&r);
    for _ in 0..100 {
        if rn < 1e-9 * scale {
            return Ok(rn);
        }
        let mut jac = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut rp = [0.0; NQ];
        for (c, &u) in unknowns.iter().enumerate() {
            let h = 1e-7;
            let mut qp = *q;
            qp[u] += h;
            let mut rm = [0.0; NQ];
            let mut qm = *q;
            qm[u] -= h;
            f(&qp, &mut rp)?;
            f(&qm, &mut rm)?;
            for i in 0..n {
                jac[(i, c)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let rhs = nalgebra::DVector::from_iterator(n, r[..n].iter().map(|v| -v));
        let dx = jac.lu().solve(&rhs).ok_or("singular Jacobian in the static solve")?;
        let mut lam = 1.0;
        loop {
            let mut qt = *q;
            for (c, &u) in unknowns.iter().enumerate() {
                qt[u] += lam * dx[c];
            }
            let ok = f(&qt, &mut rp).is_ok();
            let rt = norm(&rp);
            if ok && rt < rn {
                *q = qt;
                r = rp;
                rn = rt;
                break;
            }
            lam *= 0.5;
            if lam < 1e-6 {
                return Err(format!("static solve stalled at residual {rn:.3e}"));
            }
        }
    }
    Err(format!("static solve did not converge (residual {rn:.3e})"))
}

fn finish(
    v: &Vehicle,
    road: &dyn Road,
    t: f64,
    q: [f64; NQ],
    force: [f64; 4],
    res: f64,
) -> Result<StaticState, String> {
    let mut out = MechOutputs::default();
    residual(v, road, t, &q, &force, &mut out)?;
    Ok(StaticState {
        q,
        strut_length: out.strut_length,
        strut_force: force,
        installation_ratio: std::array::from_fn(|i| out.kin[i].installation_ratio()),
        tyre_force: out.tyre_force,
        tyre_deflection: out.tyre_deflection,
        residual: res,
    })
}

fn chassis_unknowns(v: &Vehicle) -> &'static [usize] {
    if v.fuel_free() {
        &[HEAVE, ROLL, PITCH, FUEL]
    } else {
        &[HEAVE, ROLL, PITCH]
    }
}

/// The equilibrium with the given strut lengths (m, FL FR RL RR) at time `t` (the road
/// position `start + speed t`): the chassis pose, the strut forces that hold it and the tyre
/// loads.
pub fn equilibrium_at_lengths(v: &Vehicle, road: &dyn Road, t: f64, lengths: &[f64; 4]) -> Result<StaticState, String> {
    let mut q = [0.0; NQ];
    for i in 0..4 {
        q[ARM + i] = v.corners[i].angle_for_length(lengths[i]).map_err(|e| e.to_string())?;
    }
    let mut out = MechOutputs::default();
    let unk = chassis_unknowns(v);
    let scale = v.data.total_mass() * v.data.gravity;
    // place the chassis so that the tyres carry roughly the weight before Newton
    q[HEAVE] = 0.0;
    let res = newton(&mut q, unk, scale, |q, r| {
        residual(v, road, t, q, &[0.0; 4], &mut out)?;
        for (i, &u) in unk.iter().enumerate() {
            r[i] = out.gen_force[u];
        }
        Ok(())
    })?;
    residual(v, road, t, &q, &[0.0; 4], &mut out)?;
    let force: [f64; 4] = std::array::from_fn(|i| -out.gen_force[ARM + i] / out.kin[i].length_d);
    finish(v, road, t, q, force, res)
}

/// The equilibrium with the force elements `struts` at fixed states `states` (rates zero),
/// starting from `guess` (e.g. the design position, all zeros).
pub fn equilibrium_free(
    v: &Vehicle,
    road: &dyn Road,
    t: f64,
    struts: &mut dyn StrutForces,
    states: &[f64],
    guess: &[f64; NQ],
) -> Result<StaticState, String> {
    if struts.struts() != 4 || states.len() != struts.states() {
        return Err("the force elements need 4 struts and their states".into());
    }
    let mut out = MechOutputs::default();
    let mut unk: Vec<usize> = vec![HEAVE, ROLL, PITCH, ARM, ARM + 1, ARM + 2, ARM + 3];
    if v.fuel_free() {
        unk.push(FUEL);
    }
    let mut dy = vec![0.0; states.len()];
    let mut q = *guess;
    if !v.fuel_free() {
        q[FUEL] = 0.0;
    }
    let scale = v.data.total_mass() * v.data.gravity;
    let mut force = [0.0; 4];
    let res = newton(&mut q, &unk, scale, |q, r| {
        let kin = v.corner_kinematics(q)?;
        let length: [f64; 4] = std::array::from_fn(|i| kin[i].length);
        struts.evaluate(t, &length, &[0.0; 4], states, &mut force, &mut dy)?;
        v.evaluate(t, q, &[0.0; NQ], &kin, &force, road, &mut out)?;
        for (i, &u) in unk.iter().enumerate() {
            r[i] = out.gen_force[u];
        }
        Ok(())
    })?;
    let kin = v.corner_kinematics(&q)?;
    let length: [f64; 4] = std::array::from_fn(|i| kin[i].length);
    struts.evaluate(t, &length, &[0.0; 4], states, &mut force, &mut dy)?;
    finish(v, road, t, q, force, res)
}
