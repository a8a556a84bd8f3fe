//! # Orifice (`kind: orifice`)
//!
//! A fixed sharp-edged opening: the basic turbulent pressure loss of thesis eq. 2.10/3.22,
//! also written with a loss factor as eq. 2.23 (`K = 1/Cd^2`).
//!
//! ## Equation
//! ```text
//! q = Cd a sqrt(2/rho) dp / (dp^2 + dp_cr^2)^(1/4)        (see flow_law)
//! ```
//! equivalently `dp = rho q|q| / (2 Cd^2 a^2)` away from zero flow.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `area` | mm^2 | required | flow-through area `a` |
//! | `discharge_coefficient` | - | 0.65 | `Cd` (thesis section 2.1 fixes 0.65) |
//! | `critical_reynolds` | - | 12 | laminar-turbulent transition of the smoothing |
//!
//! ## Assumptions
//! Incompressible flow, constant `Cd`, symmetric (the same law in both directions).

use super::flow_law::{orifice_flow, transition_pressure, RE_CRITICAL_ORIFICE};
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// A fixed orifice.
#[derive(Clone, Debug, PartialEq)]
pub struct Orifice {
    pub area: f64,
    pub discharge_coefficient: f64,
    pub critical_reynolds: f64,
}

impl BranchLaw for Orifice {
    fn kind(&self) -> &'static str {
        "orifice"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let cd = self.discharge_coefficient;
        let dp_cr = transition_pressure(self.area, cd, input.fluid, self.critical_reynolds);
        let (qf, dq_ddp, _) = orifice_flow(cd * self.area, dp, dp_cr, input.fluid.density);
        LawEval { residual: q - qf, d_dq: 1.0, d_ddp: -dq_ddp }
    }
}

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive("area", Dim::AREA, "mm^2", ParamDefault::Required, "flow-through area a"),
    ParamSpec::quantity(
        "discharge_coefficient",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(0.65),
        "discharge coefficient Cd (thesis 2.1: 0.65)",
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
    Ok(Box::new(Orifice {
        area: p.num("area"),
        discharge_coefficient: p.num("discharge_coefficient"),
        critical_reynolds: p.num("critical_reynolds"),
    }))
}

pub const KIND: KindSpec = KindSpec {
    name: "orifice",
    summary: "fixed orifice, turbulent with a laminar transition at zero flow",
    reference: "thesis eqs. 2.10, 2.23, 3.22",
    params: PARAMS,
    build,
};
