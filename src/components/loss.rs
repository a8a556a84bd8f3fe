//! # Loss factor (`kind: loss`, `elbow`, `fitting`, `connector`)
//!
//! A stagnation pressure loss on a bore: the loss-factor law of thesis eq. 2.23, which the
//! thesis fits to the elbows, straight fittings and hose connectors of the GINAF tubing
//! (section 4.4, figures 4.16 and 4.17). The four kinds share one law and differ only in
//! their default loss factor and their documentation.
//!
//! ## Equation
//! ```text
//! dp = K rho q|q| / (2 A^2)                      (eq. 2.23, v = q/A)
//! ```
//! written, like every opening in hydronet, in the flow form of [`super::flow_law`] with the
//! equivalent effective area `Cd a = A / sqrt(K)` (since `K = 1/Cd^2` for an orifice):
//! ```text
//! q = (A/sqrt(K)) sqrt(2/rho) dp / (dp^2 + dp_cr^2)^(1/4)
//! ```
//! The transition pressure `dp_cr` follows from the critical Reynolds number on the bore,
//! `dp_cr = K rho/2 (Re_cr nu / D)^2`: below it the part behaves laminar (finite slope at
//! zero flow), above `7 dp_cr` it is the quadratic law to within 1 %.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `bore` | mm | optional | inner diameter `D`; `A = pi D^2 / 4` |
//! | `area` | mm^2 | optional | flow-through area `A` (give `bore` or `area`, not both) |
//! | `k` | - | required for `loss`; 0.9 `elbow`, 0.4 `fitting`, 1.0 `connector` | loss factor `K` referred to `A` |
//! | `critical_reynolds` | - | 100 | Reynolds number of the laminar core on the bore |
//!
//! Default loss factors are handbook values of a threaded 90-degree elbow, a straight
//! union and a crimped hose connector with a reduced bore; the bench fits of section 4.4
//! are shipped as `components/elbow_A.yaml` etc.
//!
//! ## Assumptions
//! Incompressible, turbulent flow with a constant `K` (no Reynolds dependence above the
//! laminar core), symmetric in the flow direction, no inertia of the fluid column.

use super::flow_law::orifice_flow;
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// Default critical Reynolds number of a fitting's laminar core (on its bore).
pub const RE_CRITICAL_FITTING: f64 = 100.0;

/// A loss-factor part: `loss`, `elbow`, `fitting` or `connector`.
#[derive(Clone, Debug, PartialEq)]
pub struct LossFactor {
    /// Which of the four kinds this is (for messages; the law is the same).
    pub kind: &'static str,
    /// Flow-through area `A`, m^2.
    pub area: f64,
    /// Loss factor `K` referred to `A`.
    pub k: f64,
    pub critical_reynolds: f64,
}

impl LossFactor {
    /// Effective opening `Cd a = A / sqrt(K)`, m^2.
    pub fn effective_area(&self) -> f64 {
        self.area / self.k.sqrt()
    }

    /// Hydraulic diameter of the bore, m.
    pub fn bore(&self) -> f64 {
        (4.0 * self.area / std::f64::consts::PI).sqrt()
    }

    /// Transition pressure of the laminar core, Pa.
    pub fn transition_pressure(&self, fluid: &super::Fluid) -> f64 {
        let v_cr = self.critical_reynolds * fluid.kinematic_viscosity / self.bore();
        (0.5 * self.k * fluid.density * v_cr * v_cr).max(1e-9)
    }
}

impl BranchLaw for LossFactor {
    fn kind(&self) -> &'static str {
        self.kind
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let dp_cr = self.transition_pressure(input.fluid);
        let (qf, dq_ddp, _) = orifice_flow(self.effective_area(), dp, dp_cr, input.fluid.density);
        LawEval { residual: q - qf, d_dq: 1.0, d_ddp: -dq_ddp }
    }
}

const BORE: ParamSpec = ParamSpec::positive(
    "bore",
    Dim::LENGTH,
    "mm",
    ParamDefault::Optional,
    "inner diameter D of the bore the loss factor refers to (or give `area`)",
);
const AREA: ParamSpec = ParamSpec::positive(
    "area",
    Dim::AREA,
    "mm^2",
    ParamDefault::Optional,
    "flow-through area A the loss factor refers to (or give `bore`)",
);
const RE_CR: ParamSpec = ParamSpec::quantity(
    "critical_reynolds",
    Dim::DIMENSIONLESS,
    "-",
    ParamDefault::Value(RE_CRITICAL_FITTING),
    "Reynolds number on the bore below which the loss turns laminar (smoothing at zero flow)",
)
.bounded(1.0, 1e4);

const fn k_param(default: ParamDefault, doc: &'static str) -> ParamSpec {
    ParamSpec::quantity("k", Dim::DIMENSIONLESS, "-", default, doc).bounded(1e-4, 1e4)
}

pub const PARAMS: &[ParamSpec] =
    &[BORE, AREA, k_param(ParamDefault::Required, "loss factor K referred to the bore (eq. 2.23)"), RE_CR];
pub const ELBOW_PARAMS: &[ParamSpec] = &[
    BORE,
    AREA,
    k_param(ParamDefault::Value(0.9), "loss factor K of the elbow referred to its bore (eq. 2.23)"),
    RE_CR,
];
pub const FITTING_PARAMS: &[ParamSpec] = &[
    BORE,
    AREA,
    k_param(ParamDefault::Value(0.4), "loss factor K of the straight fitting referred to its bore (eq. 2.23)"),
    RE_CR,
];
pub const CONNECTOR_PARAMS: &[ParamSpec] = &[
    BORE,
    AREA,
    k_param(ParamDefault::Value(1.0), "loss factor K of the hose connector referred to its (reduced) bore"),
    RE_CR,
];

/// The flow-through area from `bore` or `area`: exactly one must be given.
pub fn area_from(p: &Params, bore: &'static str, area: &'static str) -> Result<f64, ParamError> {
    match (p.opt_num(bore), p.opt_num(area)) {
        (Some(d), None) => Ok(std::f64::consts::PI * d * d / 4.0),
        (None, Some(a)) => Ok(a),
        (Some(_), Some(_)) => Err(ParamError {
            param: area,
            message: format!("both `{bore}` and `{area}` are given"),
            help: format!("give either `{bore}` (a diameter) or `{area}`, not both"),
        }),
        (None, None) => Err(ParamError {
            param: bore,
            message: format!("neither `{bore}` nor `{area}` is given"),
            help: format!("add `{bore}: 16 mm` or `{area}: 201 mm^2`"),
        }),
    }
}

/// Build a loss-factor law of the given kind from checked parameters.
pub fn build_kind(kind: &'static str, p: &Params) -> Result<LossFactor, ParamError> {
    let area = area_from(p, "bore", "area")?;
    let k = p.num("k");
    if !(k > 0.0 && k.is_finite()) {
        return Err(ParamError {
            param: "k",
            message: format!("loss factor k = {k} is not positive"),
            help: "give a positive loss factor".into(),
        });
    }
    let critical_reynolds = p.opt_num("critical_reynolds").unwrap_or(RE_CRITICAL_FITTING);
    Ok(LossFactor { kind, area, k, critical_reynolds })
}

fn build_loss(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(build_kind("loss", p)?))
}
fn build_elbow(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(build_kind("elbow", p)?))
}
fn build_fitting(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(build_kind("fitting", p)?))
}
fn build_connector(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(build_kind("connector", p)?))
}

pub const KIND: KindSpec = KindSpec {
    name: "loss",
    summary: "generic loss factor K on a bore, dp = K rho q|q| / (2 A^2)",
    reference: "thesis eq. 2.23",
    params: PARAMS,
    build: build_loss,
};

pub const ELBOW: KindSpec = KindSpec {
    name: "elbow",
    summary: "elbow piece: loss factor K on its bore (default 0.9)",
    reference: "thesis eq. 2.23, section 4.4, figure 4.16",
    params: ELBOW_PARAMS,
    build: build_elbow,
};

pub const FITTING: KindSpec = KindSpec {
    name: "fitting",
    summary: "straight fitting: loss factor K on its bore (default 0.4)",
    reference: "thesis eq. 2.23, section 4.4, figure 4.17",
    params: FITTING_PARAMS,
    build: build_fitting,
};

pub const CONNECTOR: KindSpec = KindSpec {
    name: "connector",
    summary: "hose connector: loss factor K on its reduced bore (default 1.0)",
    reference: "thesis eq. 2.23, sections 3.1.3.3 and 4.4",
    params: CONNECTOR_PARAMS,
    build: build_connector,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::drop_at;
    use crate::components::{Fluid, ParamValue};

    fn elbow(bore: f64, k: f64) -> LossFactor {
        let mut p = Params::default();
        p.set("bore", ParamValue::Number(bore));
        p.set("k", ParamValue::Number(k));
        p.set("critical_reynolds", ParamValue::Number(RE_CRITICAL_FITTING));
        build_kind("elbow", &p).unwrap()
    }

    #[test]
    fn matches_eq_2_23_at_bench_flows() {
        let law = elbow(0.016, 0.9);
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        let q = 300.0 / 60_000.0;
        let dp = drop_at(&law, q, &input).unwrap();
        let a = law.area;
        let expect = 0.9 * 860.0 * q * q / (2.0 * a * a);
        assert!(((dp - expect) / expect).abs() < 1e-4, "{dp} vs {expect}");
    }

    #[test]
    fn derivatives_match_finite_differences_including_zero() {
        let law = elbow(0.016, 0.9);
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for &q in &[-5e-3, -1e-5, 0.0, 1e-6, 3e-3] {
            for &dp in &[-5e6, -1e3, -1.0, 0.0, 0.5, 20.0, 1e5, 3e7] {
                crate::components::smooth::check_partials(&law, q, dp, &input, true);
                let e = law.eval(q, dp, &input);
                assert!(e.d_ddp < 0.0 && e.d_ddp.is_finite());
            }
        }
    }

    #[test]
    fn odd_monotone_and_finite_for_extreme_inputs() {
        let law = elbow(0.022, 0.76);
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for &(q, dp) in &[(1.0e-3, 2e5), (-3e-4, 7e3), (0.0, 1e5)] {
            let a = law.eval(q, dp, &input);
            let b = law.eval(-q, -dp, &input);
            assert!((a.residual + b.residual).abs() < 1e-15);
        }
        let mut prev = f64::NEG_INFINITY;
        for i in -200..=200 {
            let q = i as f64 * 2e-5;
            let dp = drop_at(&law, q, &input).unwrap();
            assert!(dp > prev);
            prev = dp;
        }
        for &q in &[-10.0, 10.0] {
            for &dp in &[-1e9, 1e9, 0.0] {
                let e = law.eval(q, dp, &input);
                assert!(e.residual.is_finite() && e.d_dq.is_finite() && e.d_ddp.is_finite());
            }
        }
    }

    #[test]
    fn bore_or_area_exactly_once() {
        let mut p = Params::default();
        p.set("k", ParamValue::Number(1.0));
        assert_eq!(build_kind("loss", &p).unwrap_err().param, "bore");
        p.set("bore", ParamValue::Number(0.01));
        p.set("area", ParamValue::Number(1e-4));
        assert_eq!(build_kind("loss", &p).unwrap_err().param, "area");
    }
}
