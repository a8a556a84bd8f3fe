//! # Flow source (`kind: pump`) and laminar leakage (`kind: leak`)
//!
//! Two simple branches for test rigs and circuits: an ideal flow source (the constant-flow
//! bench of chapter 4, a charge pump) and a laminar leakage path (a spool clearance, a
//! bleed).
//!
//! ## Equations
//! ```text
//! pump:  r = q - Q_set                 (dr/dq = 1, dr/d(dp) = 0)
//! leak:  r = q - G dp                  (dr/dq = 1, dr/d(dp) = -G)
//! ```
//! The pump delivers `Q_set` from its `from` node to its `to` node whatever the pressure
//! (so `dp = p_from - p_to` is usually negative across a pump that raises pressure).
//!
//! The pump reads its flow from its `flow` parameter only, never from the branch's control
//! input: a control value that overrode the parameter "when nonzero" could not command a
//! pump to stand still, and would make `0` mean two things. To change a pump's flow, change
//! the parameter (`--set PUMP.flow=50 L/min`) or write a time profile in the circuit.
//!
//! ## Parameters
//! | kind | name | unit | default | meaning |
//! |---|---|---|---|---|
//! | `pump` | `flow` | L/min | required | delivered flow `Q_set` |
//! | `leak` | `conductance` | L/min/bar | required | laminar conductance `G` |
//!
//! ## Assumptions
//! Ideal source (no slip, no pressure limit: put a relief valve across it); a leakage that
//! is laminar at every drop (Hagen-Poiseuille through a clearance).

use super::nc_valve::CONDUCTANCE;
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// An ideal flow source.
#[derive(Clone, Debug, PartialEq)]
pub struct Pump {
    /// Delivered flow, m^3/s.
    pub flow: f64,
}

impl BranchLaw for Pump {
    fn kind(&self) -> &'static str {
        "pump"
    }

    fn eval(&self, q: f64, _dp: f64, _input: &LawInput) -> LawEval {
        LawEval { residual: q - self.flow, d_dq: 1.0, d_ddp: 0.0 }
    }
}

/// A laminar leakage path.
#[derive(Clone, Debug, PartialEq)]
pub struct Leak {
    /// Conductance, m^3/(s Pa).
    pub conductance: f64,
}

impl BranchLaw for Leak {
    fn kind(&self) -> &'static str {
        "leak"
    }

    fn eval(&self, q: f64, dp: f64, _input: &LawInput) -> LawEval {
        LawEval { residual: q - self.conductance * dp, d_dq: 1.0, d_ddp: -self.conductance }
    }
}

pub const PARAMS: &[ParamSpec] =
    &[ParamSpec::quantity("flow", Dim::FLOW, "L/min", ParamDefault::Required, "delivered flow from `from` to `to`").bounded(-10.0, 10.0)];

pub const LEAK_PARAMS: &[ParamSpec] = &[ParamSpec::quantity(
    "conductance",
    CONDUCTANCE,
    "L/min/bar",
    ParamDefault::Required,
    "laminar conductance G: flow per unit pressure drop",
)
.bounded(0.0, 1.0)];

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    let flow = p.num("flow");
    if !flow.is_finite() {
        return Err(ParamError { param: "flow", message: "`flow` is missing".into(), help: "add e.g. `flow: 50 L/min`".into() });
    }
    Ok(Box::new(Pump { flow }))
}

fn build_leak(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    let g = p.num("conductance");
    if !(g >= 0.0 && g.is_finite()) {
        return Err(ParamError {
            param: "conductance",
            message: "`conductance` must be zero or positive".into(),
            help: "add e.g. `conductance: 0.01 L/min/bar`".into(),
        });
    }
    Ok(Box::new(Leak { conductance: g }))
}

pub const KIND: KindSpec = KindSpec {
    name: "pump",
    summary: "ideal flow source delivering its `flow` parameter",
    reference: "thesis chapter 4 (constant-flow bench)",
    params: PARAMS,
    build,
};

pub const LEAK: KindSpec = KindSpec {
    name: "leak",
    summary: "laminar leakage, q = G dp",
    reference: "Hagen-Poiseuille leakage through a clearance",
    params: LEAK_PARAMS,
    build: build_leak,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::{Fluid, ParamValue};

    #[test]
    fn pump_ignores_pressure_and_control() {
        let f = Fluid::default();
        let p = Pump { flow: 1e-3 };
        for &(q, dp, c) in &[(0.0, 0.0, 0.0), (1e-3, 1e9, 5.0), (-10.0, -1e9, 0.4)] {
            let e = p.eval(q, dp, &LawInput { fluid: &f, control: c });
            assert_eq!(e, LawEval { residual: q - 1e-3, d_dq: 1.0, d_ddp: 0.0 });
        }
    }

    #[test]
    fn leak_is_linear_odd_and_its_derivatives_are_exact() {
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        let mut prm = Params::default();
        prm.set("conductance", ParamValue::Number(1e-11));
        let law = build_leak(&prm).unwrap();
        for &q in &[-10.0, -1e-5, 0.0, 3e-4, 10.0] {
            for &dp in &[-1e9, -1e3, 0.0, 2e5, 1e9] {
                let e = law.eval(q, dp, &input);
                let o = law.eval(-q, -dp, &input);
                assert!((e.residual + o.residual).abs() < 1e-12);
                crate::components::smooth::check_partials(law.as_ref(), q, dp, &input, true);
                assert!(e.residual.is_finite());
            }
        }
        assert!(crate::components::pressure_drop_at(law.as_ref(), 1e-6, &input, 1e9).is_some_and(|dp| (dp - 1e5).abs() < 1e-3));
    }
}
