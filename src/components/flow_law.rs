//! The turbulent orifice law with a smooth laminar transition, shared by every part that
//! loses pressure through an opening (orifices, valves, fittings, connectors).
//!
//! # Equation
//! The quadratic law `dp = rho q|q| / (2 Cd^2 a^2)` (thesis eqs. 2.10, 2.20, 4.2) has an
//! infinite slope `dq/d(dp)` at zero flow, which makes a Newton Jacobian singular whenever a
//! branch stands still. Like Simscape and Hopsan, hydronet writes the flow as
//!
//! ```text
//! q = Cd a sqrt(2/rho) * dp / (dp^2 + dp_cr^2)^(1/4)
//! ```
//!
//! which is the quadratic law to within 1 % once `|dp| > 7 dp_cr` and a linear (laminar)
//! law `q = Cd a sqrt(2/rho) dp / sqrt(dp_cr)` near zero. The transition pressure follows from a
//! critical Reynolds number on the hydraulic diameter of the opening `D_h = sqrt(4a/pi)`:
//!
//! ```text
//! v_cr = Re_cr nu / D_h,   dp_cr = rho/2 (v_cr / Cd)^2
//! ```
//!
//! with `Re_cr = 12` by default (Simscape's orifice default). For the valve openings of the GINAF
//! manifold (5-100 mm^2) `dp_cr` is 1-50 Pa: the law is the thesis's quadratic law everywhere
//! that matters and differentiable everywhere.

use super::Fluid;

/// Default critical Reynolds number of an orifice-type opening.
pub const RE_CRITICAL_ORIFICE: f64 = 12.0;

/// Transition pressure `dp_cr` (Pa) of an opening of area `a` (m^2) with discharge coefficient
/// `cd` for the given fluid and critical Reynolds number.
pub fn transition_pressure(a: f64, cd: f64, fluid: &Fluid, re_cr: f64) -> f64 {
    let a = a.max(1e-12);
    let d_h = (4.0 * a / std::f64::consts::PI).sqrt();
    let v_cr = re_cr * fluid.kinematic_viscosity / d_h;
    0.5 * fluid.density * (v_cr / cd).powi(2)
}

/// Flow through an opening with effective area `cd_a = Cd a` (m^2) at pressure drop `dp` (Pa),
/// and its derivatives with respect to `dp` and to `cd_a`. `dp_cr` > 0.
#[inline]
pub fn orifice_flow(cd_a: f64, dp: f64, dp_cr: f64, density: f64) -> (f64, f64, f64) {
    let k = (2.0 / density).sqrt();
    let s = dp * dp + dp_cr * dp_cr;
    let s_q = s.sqrt().sqrt(); // s^(1/4)
    let shape = dp / s_q; // dp / s^(1/4)
    let dshape = (0.5 * dp * dp + dp_cr * dp_cr) / (s * s_q); // (dp^2/2 + c^2) s^(-5/4)
    (cd_a * k * shape, cd_a * k * dshape, k * shape)
}

/// The inverse of the pure quadratic law, `dp = rho q|q| / (2 (Cd a)^2)`: for documentation,
/// bench identification and tests (not used by the network, which needs the smooth law).
pub fn quadratic_drop(cd_a: f64, q: f64, density: f64) -> f64 {
    density * q * q.abs() / (2.0 * cd_a * cd_a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_quadratic_law_far_from_zero() {
        let rho = 860.0;
        let cd_a = 0.65 * 20e-6;
        let dp_cr = transition_pressure(20e-6, 0.65, &Fluid::default(), RE_CRITICAL_ORIFICE);
        for dp in [1e4, 1e5, 1e6, -3e6] {
            let (q, _, _) = orifice_flow(cd_a, dp, dp_cr, rho);
            let back = quadratic_drop(cd_a, q, rho);
            assert!(((back - dp) / dp).abs() < 1e-3, "dp {dp} back {back}");
        }
    }

    #[test]
    fn slope_is_finite_and_positive_at_zero_and_matches_finite_difference() {
        let rho = 860.0;
        let cd_a = 1e-5;
        let dp_cr = 20.0;
        for dp in [-1e5, -50.0, -1.0, 0.0, 1.0, 30.0, 2e6] {
            let (_, dq, _) = orifice_flow(cd_a, dp, dp_cr, rho);
            let h = 1e-6 * (1.0 + dp.abs());
            let fd = (orifice_flow(cd_a, dp + h, dp_cr, rho).0 - orifice_flow(cd_a, dp - h, dp_cr, rho).0) / (2.0 * h);
            assert!(dq.is_finite() && dq > 0.0);
            assert!(((dq - fd) / fd).abs() < 1e-6, "dp {dp}: {dq} vs {fd}");
        }
    }

    #[test]
    fn transition_pressure_is_small_for_manifold_openings() {
        let f = Fluid::default();
        let p = transition_pressure(10e-6, 0.65, &f, RE_CRITICAL_ORIFICE);
        assert!(p > 1.0 && p < 100.0, "{p}");
    }
}
