//! Static equilibrium of a corner (thesis eq. 3.1 / 2.18).
//!
//! At rest no oil flows, so every chamber of a corner is at the accumulator pressure and the
//! cylinder carries its corner's sprung load through the stamp (rod) area:
//! ```text
//! p_acc A_stamp = m_s g / (2 r_i)
//! ```
//! with `m_s` the sprung mass of the axle (half of it per corner) and `r_i` the cylinder's
//! compression per unit of wheel travel (the installation ratio, so the cylinder force is the
//! wheel load over `r_i`). The thesis's truck: 11200 kg, 60/40 front/rear, about 1500 kg of
//! axle, wheels and tyres per axle; with the stamp areas of `networks/` (38.48 cm^2 front,
//! 24.63 cm^2 rear) and one installation ratio of 0.53 for both axles this gives 125.5 bar
//! front and 111.9 bar rear, the thesis's 125 and 113 bar within 1 % (docs/ginaf.md).

use crate::model::GRAVITY;

/// Static accumulator pressure (gauge, as eq. 3.1 balances the load alone), Pa.
pub fn static_pressure(axle_mass: f64, unsprung_mass: f64, installation_ratio: f64, stamp_area: f64) -> f64 {
    (axle_mass - unsprung_mass) * GRAVITY / (2.0 * installation_ratio * stamp_area)
}

/// Axle masses of a vehicle: `(front, rear)` from its total mass and front share.
pub fn axle_masses(total_mass: f64, front_share: f64) -> (f64, f64) {
    (total_mass * front_share, total_mass * (1.0 - front_share))
}

/// Ride-height control (thesis 3.2.3): oil is added or drained at rest until the static
/// position sits where asked. The cylinders then carry the static forces the vehicle's weight
/// puts on them, and each accumulator's gas is compressed isothermally (slowly, at rest) from
/// its precharge to the pressure that produces them.
///
/// `forces[k]` is the static force wanted of cylinder `cylinders[k]` (N, positive pushes the
/// cylinder out). At rest no oil flows, so every chamber sits at the pressure of the
/// accumulator(s) it connects to and the cylinder forces are linear in the accumulator
/// pressures: `F = J p_acc + F_0`. `J` is measured by solving the network at rest for unit
/// changes of each accumulator pressure (which also finds which chamber belongs to which
/// accumulator, for any circuit), and `p_acc` follows by least squares. The accumulators'
/// static pressures in `circuit` are overwritten; returns them (Pa, in accumulator node order).
///
/// Errors when the circuit cannot carry the forces: fewer accumulators than independent
/// forces (the least-squares residual stays above 0.1 % of the largest force), or a pressure
/// at or below an accumulator's precharge (the gas would fill the accumulator: give the
/// cylinder a larger stamp area or the accumulator a lower precharge).
pub fn ride_height(
    circuit: &mut crate::model::Circuit,
    cylinders: &[usize],
    forces: &[f64],
) -> Result<Vec<f64>, String> {
    use crate::model::NodeKind;
    use crate::network::CircuitSolver;
    let accs: Vec<usize> = circuit
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| matches!(n.kind, NodeKind::Accumulator(_)))
        .map(|(i, _)| i)
        .collect();
    if accs.is_empty() {
        return Err(format!("circuit `{}` has no accumulator to set the ride height with", circuit.name));
    }
    if cylinders.len() != forces.len() {
        return Err(format!("{} cylinders but {} static forces", cylinders.len(), forces.len()));
    }
    let (jac, f0) = {
        let mut s = CircuitSolver::new(circuit).map_err(|e| format!("circuit `{}` at rest: {e}", circuit.name))?;
        s.op.cylinder_velocity.iter_mut().for_each(|v| *v = 0.0);
        let p0: Vec<f64> = accs.iter().map(|&a| s.op.reference_pressure[a]).collect();
        let force_at = |s: &mut CircuitSolver, p: &[f64]| -> Result<Vec<f64>, String> {
            for (k, &a) in accs.iter().enumerate() {
                s.op.reference_pressure[a] = p[k];
            }
            let sol = s.solve().map_err(|e| format!("circuit `{}` at rest: {e}", circuit.name))?;
            Ok(cylinders.iter().map(|&i| sol.cylinder_force[i]).collect())
        };
        let f_base = force_at(&mut s, &p0)?;
        let mut jac = nalgebra::DMatrix::<f64>::zeros(cylinders.len(), accs.len());
        let dp = 1e5;
        for k in 0..accs.len() {
            let mut p = p0.clone();
            p[k] += dp;
            let f = force_at(&mut s, &p)?;
            for i in 0..cylinders.len() {
                jac[(i, k)] = (f[i] - f_base[i]) / dp;
            }
        }
        // F = J (p - p0) + f_base
        let f0: Vec<f64> = (0..cylinders.len())
            .map(|i| f_base[i] - (0..accs.len()).map(|k| jac[(i, k)] * p0[k]).sum::<f64>())
            .collect();
        (jac, f0)
    };
    let rhs = nalgebra::DVector::from_iterator(forces.len(), forces.iter().zip(&f0).map(|(f, b)| f - b));
    let svd = jac.clone().svd(true, true);
    let p = svd.solve(&rhs, 1e-12 * svd.singular_values.max()).map_err(|e| e.to_string())?;
    let fit = &jac * &p - &rhs;
    let fmax = forces.iter().fold(0.0f64, |m, f| m.max(f.abs())).max(1.0);
    if fit.amax() > 1e-3 * fmax {
        return Err(format!(
            "circuit `{}` cannot carry the static forces [{}] kN: its {} accumulator(s) leave a mismatch of {:.2} kN (each independently loaded cylinder needs its own accumulator)",
            circuit.name,
            forces.iter().map(|f| format!("{:.2}", f / 1e3)).collect::<Vec<_>>().join(", "),
            accs.len(),
            fit.amax() / 1e3
        ));
    }
    for (k, &a) in accs.iter().enumerate() {
        let name = circuit.nodes[a].name.clone();
        if let NodeKind::Accumulator(ac) = &mut circuit.nodes[a].kind {
            if p[k] <= ac.precharge_pressure {
                return Err(format!(
                    "accumulator `{name}` would need {:.1} bar to carry the static load, at or below its precharge {:.1} bar: the gas would fill it (lower the precharge or reduce the stamp area)",
                    p[k] / 1e5,
                    ac.precharge_pressure / 1e5
                ));
            }
            ac.initial_pressure = p[k];
        }
    }
    Ok(p.iter().copied().collect())
}
