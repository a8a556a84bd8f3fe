//! # Free outfall (`kind: outfall`)
//!
//! An opening that discharges as a free jet: a tank's bottom outlet falling into another
//! tank below it or into a drain (the Cascaded Tanks benchmark of Schoukens, Mattsson, Wigren
//! and Noel). Torricelli's law with the pressure behind the jet, not the receiver's level:
//!
//! ## Equation
//! ```text
//! q = Cd a sqrt(2 max(p_from - p_ref, 0) / rho)
//! p_ref = max(p_to, p_surface)
//! ```
//! For an outfall into a tank, `p_ref` is that tank's surface pressure (the jet leaves the
//! outlet into the air above the receiving tank's level, so the level does not throttle it);
//! into any other node it is the node's pressure (a submerged outlet feels it). From a tank at
//! level `h` into the open this is `q = Cd a sqrt(2 g h)`, and a tank of area `A` drains from
//! `h0` in `T = (A / (Cd a)) sqrt(2 h0 / g)`.
//!
//! The law sees the drop `dp = p_from - p_to` like every branch, and the head of the
//! receiving tank that the jet does not feel, `p_to - p_surface` (Pa), as its control input,
//! which the time simulation sets at every instant ([`crate::sim`]; 0 elsewhere, so a static
//! solve takes `p_ref = p_to`). With `dp_eff = dp + control`:
//! ```text
//! q = Cd a sqrt(2/rho) dp_eff / (dp_eff^2 + dp_cr^2)^(1/4)      dp_eff > 0  (flow_law)
//! q = 1e-6 Cd a sqrt(2/rho) dp_eff / sqrt(dp_cr)                dp_eff <= 0
//! ```
//! the shared orifice law with its laminar transition `dp_cr` near zero, and for a drop that
//! would push the jet backwards a leak a million times below the laminar slope: the law stays
//! strictly increasing (a regular Newton Jacobian) while no liquid flows back up a free jet.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `area` | mm^2 | required | outlet area `a` |
//! | `discharge_coefficient` | - | 0.6 | `Cd` (a sharp-edged outlet: 0.6-0.62) |
//! | `critical_reynolds` | - | 12 | laminar transition of the smoothing |
//!
//! ## Assumptions
//! Quasi-steady, incompressible flow (the jet's inertia ignored), constant `Cd`, an outlet above
//! the receiving tank's level (a free jet), no back flow.

use super::flow_law::{orifice_flow, transition_pressure, RE_CRITICAL_ORIFICE};
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// Ratio of the back-flow leak's slope to the laminar slope at zero drop.
pub const BACK_FLOW_RATIO: f64 = 1e-6;

/// A free outfall.
#[derive(Clone, Debug, PartialEq)]
pub struct Outfall {
    pub area: f64,
    pub discharge_coefficient: f64,
    pub critical_reynolds: f64,
}

impl BranchLaw for Outfall {
    fn kind(&self) -> &'static str {
        "outfall"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let cd = self.discharge_coefficient;
        let dp_cr = transition_pressure(self.area, cd, input.fluid, self.critical_reynolds);
        let dp_eff = dp + input.control;
        let (qf, dq) = if dp_eff > 0.0 {
            let (qf, dq, _) = orifice_flow(cd * self.area, dp_eff, dp_cr, input.fluid.density);
            (qf, dq)
        } else {
            let g = BACK_FLOW_RATIO * cd * self.area * (2.0 / input.fluid.density).sqrt() / dp_cr.sqrt();
            (g * dp_eff, g)
        };
        LawEval { residual: q - qf, d_dq: 1.0, d_ddp: -dq }
    }
}

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive("area", Dim::AREA, "mm^2", ParamDefault::Required, "outlet area a"),
    ParamSpec::quantity(
        "discharge_coefficient",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(0.6),
        "discharge coefficient Cd of the outlet",
    )
    .bounded(0.05, 1.0),
    ParamSpec::quantity(
        "critical_reynolds",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(RE_CRITICAL_ORIFICE),
        "critical Reynolds number of the laminar transition",
    )
    .bounded(1.0, 1e4),
];

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(Outfall {
        area: p.num("area"),
        discharge_coefficient: p.num("discharge_coefficient"),
        critical_reynolds: p.num("critical_reynolds"),
    }))
}

pub const KIND: KindSpec = KindSpec {
    name: "outfall",
    summary: "free outfall (Torricelli), q = Cd a sqrt(2 (p_from - p_ref)^+ / rho) with p_ref a receiving tank's surface pressure",
    reference: "Torricelli; the Cascaded Tanks benchmark (Schoukens, Mattsson, Wigren, Noel 2016)",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::Fluid;

    #[test]
    fn torricelli_far_from_zero_no_back_flow_and_exact_partials() {
        let f = Fluid { density: 1000.0, kinematic_viscosity: 1e-6, bulk_modulus: 2.2e9 };
        let law = Outfall { area: 20e-6, discharge_coefficient: 0.6, critical_reynolds: 12.0 };
        // 0.3 m of water above the outlet, into the open
        let dp = 1000.0 * crate::model::GRAVITY * 0.3;
        let q = 0.6 * 20e-6 * (2.0 * crate::model::GRAVITY * 0.3).sqrt();
        let e = law.eval(0.0, dp, &LawInput { fluid: &f, control: 0.0 });
        assert!(((-e.residual - q) / q).abs() < 1e-4, "{} {q}", -e.residual);
        // into a tank whose 0.2 m of head the jet does not feel: the same flow
        let head = 1000.0 * crate::model::GRAVITY * 0.2;
        let e2 = law.eval(0.0, dp - head, &LawInput { fluid: &f, control: head });
        assert!((e2.residual - e.residual).abs() < 1e-15);
        // a drop pushing back (1 m of water): a millionth of the laminar slope, under 1 % of
        // the forward flow at 0.3 m
        let back = law.eval(0.0, -1e4, &LawInput { fluid: &f, control: 0.0 });
        let dp_cr = transition_pressure(20e-6, 0.6, &f, 12.0);
        let laminar = 0.6 * 20e-6 * (2.0f64 / 1000.0).sqrt() / dp_cr.sqrt();
        assert!((back.residual - BACK_FLOW_RATIO * laminar * 1e4).abs() < 1e-12 * back.residual, "{}", back.residual);
        assert!(back.residual > 0.0 && back.residual < 0.01 * q, "{} vs {q}", back.residual);
        for &dp in &[-1e4, -1.0, 1e-3, 1.0, 300.0, 3e3, 1e5] {
            crate::components::smooth::check_partials(&law, 1e-5, dp, &LawInput { fluid: &f, control: 0.0 }, true);
        }
    }
}
