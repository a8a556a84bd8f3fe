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
