//! # Flow source (`kind: pump`) and laminar leakage (`kind: leak`)
//!
//! Two simple branches for test rigs and circuits: an ideal flow source (the constant-flow
//! bench of chapter 4, a charge pump, the pump of a tank rig driven by a recorded voltage)
//! and a laminar leakage path (a spool clearance, a bleed).
//!
//! ## Equations
//! ```text
//! pump:  r = q - k Q_set               (dr/dq = 1, dr/d(dp) = 0)
//! leak:  r = q - G dp                  (dr/dq = 1, dr/d(dp) = -G)
//! ```
//! The pump delivers `k Q_set` from its `from` node to its `to` node whatever the pressure
//! (so `dp = p_from - p_to` is usually negative across a pump that raises pressure), `k` the
//! `flow_scale` (a calibration factor on the delivered flow, default 1, so that a pump's
//! calibration can be an uncertain parameter of an experiment).
//!
//! `Q_set` is the branch's control input, which is the `flow` parameter unless a recording
//! drives it: a channel `PUMP.flow [L/min]` of `hydronet simulate --inputs` or of an
//! experiment's recording sets `Q_set` at every instant ([`crate::sim::drive`]). The control
//! is always the set flow (its default is the parameter, never "0 means unset"), so a driven
//! pump can stand still. To change a constant pump's flow, change the parameter
//! (`--set PUMP.flow=50 L/min`).
//!
//! ## Parameters
//! | kind | name | unit | default | meaning |
//! |---|---|---|---|---|
//! | `pump` | `flow` | L/min | required | set flow `Q_set` (when no recording drives it) |
//! | `pump` | `flow_scale` | - | 1 | factor `k` on the delivered flow |
//! | `leak` | `conductance` | L/min/bar | required | laminar conductance `G` |
//!
//! ## Assumptions
//! Ideal source (no slip, no pressure limit: put a relief valve across it); a leakage that
//! is laminar at every drop (Hagen-Poiseuille through a clearance).

use super::nc_valve::CONDUCTANCE;
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// An ideal flow source: delivers `flow_scale` times its control input, the set flow
/// (default `flow`).
#[derive(Clone, Debug, PartialEq)]
pub struct Pump {
    /// Set flow when no recording drives it, m^3/s.
    pub flow: f64,
    /// Factor on the delivered flow, -.
    pub flow_scale: f64,
}

impl BranchLaw for Pump {
    fn kind(&self) -> &'static str {
        "pump"
    }

    fn eval(&self, q: f64, _dp: f64, input: &LawInput) -> LawEval {
        LawEval { residual: q - self.flow_scale * input.control, d_dq: 1.0, d_ddp: 0.0 }
    }

    fn default_control(&self) -> f64 {
        self.flow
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

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::quantity("flow", Dim::FLOW, "L/min", ParamDefault::Required, "set flow from `from` to `to` (a recording's `PUMP.flow` channel drives it in time)").bounded(-10.0, 10.0),
    ParamSpec::quantity("flow_scale", Dim::DIMENSIONLESS, "-", ParamDefault::Value(1.0), "factor on the delivered flow (a pump's calibration)").bounded(0.0, 10.0),
    ParamSpec::flag("hold", false, "a recorded `PUMP.flow` is held from each sample to the next (a DAQ's zero-order hold) instead of interpolated linearly"),
];

/// Fields of a pump a recording channel `PUMP.FIELD` drives in time.
pub const DRIVABLE: &[&str] = &["flow"];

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
        return Err(ParamError {
            param: "flow",
            message: "`flow` is missing".into(),
            help: "add e.g. `flow: 50 L/min`".into(),
        });
    }
    Ok(Box::new(Pump { flow, flow_scale: p.opt_num("flow_scale").unwrap_or(1.0) }))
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
    fn pump_ignores_pressure_and_delivers_its_set_flow() {
        // the set flow is the control input, by default the `flow` parameter; a driven pump
        // (control 0) stands still, and `flow_scale` multiplies whatever is set
        let f = Fluid::default();
        let p = Pump { flow: 1e-3, flow_scale: 1.0 };
        let c0 = p.default_control();
        assert_eq!(c0, 1e-3);
        for &(q, dp) in &[(0.0, 0.0), (1e-3, 1e9), (-10.0, -1e9)] {
            let e = p.eval(q, dp, &LawInput { fluid: &f, control: c0 });
            assert_eq!(e, LawEval { residual: q - 1e-3, d_dq: 1.0, d_ddp: 0.0 });
            assert_eq!(p.eval(q, dp, &LawInput { fluid: &f, control: 0.0 }).residual, q);
        }
        let scaled = Pump { flow: 1e-3, flow_scale: 0.5 };
        assert_eq!(scaled.eval(0.0, 0.0, &LawInput { fluid: &f, control: 2e-3 }).residual, -1e-3);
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
        assert!(crate::components::pressure_drop_at(law.as_ref(), 1e-6, &input, 1e9)
            .is_some_and(|dp| (dp - 1e5).abs() < 1e-3));
    }
}
