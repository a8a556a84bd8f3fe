//! # Hose with its connectors (`kind: hose`)
//!
//! A length of hose with wall friction, plus the crimped connectors at its ends, tested as
//! one part on the bench (thesis section 4.4, figure 4.18). Section 3.1.3.3 notes that most
//! of the drop of a short hose is in its connectors, whose bore is smaller than the hose's:
//! both are in this one law so that a circuit lists a hose once.
//!
//! ## Equation
//! The drop is the wall friction of the hose plus the loss of its connectors, in series:
//! ```text
//! dp(q) = f(Re) (L/D) rho v|v| / 2  +  n K_c rho q sqrt(q^2 + q_t^2) / (2 A_c^2)
//! v = q / A,  Re = |v| D / nu,  q_t = Re_c nu A_c / D_c
//! f(Re) = (1 - w) 64/Re + w s f_turb(Re),   w = smoothstep(Re; Re_lam, Re_turb)
//! f_turb = 0.3164 Re^(-1/4)                                   (Blasius, roughness = 0)
//! 1/sqrt(f_turb) = -1.8 log10[(eps/(3.7 D))^1.11 + 6.9/Re]    (Haaland, roughness eps > 0)
//! f_turb = 0.25 / log10[eps/(3.7 D) + 5.74/Re^0.9]^2           (Swamee-Jain, `swamee_jain: true`)
//! ```
//! Haaland is the default (the bench fits of chapter 4 were made with it); Swamee-Jain is the
//! correlation EPANET's Darcy-Weisbach head loss uses above Re = 4000, so a pipe imported from
//! EPANET (`hydronet import epanet`) takes it. Both approximate Colebrook-White within about
//! 1.5 % in `f` over 4000 < Re < 1e8, 1e-6 < eps/D < 0.05; they differ from each other by up to
//! about 2 %. In the transition band EPANET interpolates `f` by a cubic in Re (Dunlop) and
//! hydronet blends by a smoothstep, so pipes at 2000 < Re < 4000 differ more (both are
//! continuous; neither models intermittent turbulence). The roughness terms
//! (`(eps/(3.7 D))^1.11`, `eps/(3.7 D)`) are constant per hose and computed once, when the
//! law is built.
//! The laminar part `64/Re (L/D) rho v|v|/2 = 32 rho nu L v / D^2` is linear in `q`, so the law
//! has a finite, nonzero slope through zero flow; the C1 smoothstep blends it into the
//! turbulent correlation between `Re_lam` and `Re_turb`; the connectors use the pressure-form
//! quadratic with a laminar core below the connector Reynolds number `Re_c`. `dp(q)` is odd,
//! smooth (C1) and strictly increasing.
//!
//! ## Residual
//! The hose is written in pressure form, scaled to flow units (as the check valve is):
//! ```text
//! r(q, dp) = (dp(q) - dp) / S(q),      S(q) = dp(q) / q   (S(0) = dp'(0))
//! ```
//! `S` is the secant resistance of the hose: even and positive (the secant of an odd,
//! strictly increasing law through zero), C1, and below the tangent `dp'(q)` by a modest
//! factor: 1 in the laminar regime, 1.75 in Blasius turbulence, 2 in the connectors'
//! quadratic, up to about 3 inside the laminar-turbulent blend (whose slope carries the jump
//! in friction factor). So `r` is one to three times the flow error `q - Q(dp)` of the old
//! flow form, whose root it shares exactly. `S` is computed term by term, without the `0/0`
//! at zero flow: the laminar wall drop is linear (secant `c_lam`), the connectors' secant is
//! `n K_c rho sqrt(q^2 + q_t^2) / (2 A_c^2)`, and the turbulent blend only starts at `Re_lam`,
//! far from zero flow. One evaluation is one pass of `dp(q)`, no inner iteration;
//! `dr/d(dp) = -1/S` never vanishes and `dr/dq = dp'(q)/S - (dp(q) - dp) S'(q)/S^2` is exact.
//! [`Hose::flow_at`] keeps the inverse `Q(dp)` for callers that need the flow at a drop.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `bore` | mm | required | inner diameter `D` of the hose |
//! | `length` | m | required | length `L` |
//! | `roughness` | mm | 0 | wall roughness `eps`; 0 is a hydraulically smooth hose (Blasius) |
//! | `swamee_jain` | - | false | turbulent friction by Swamee-Jain (EPANET's) instead of Haaland / Blasius |
//! | `friction_scale` | - | 1 | factor `s` on the turbulent friction correlation (bench fit) |
//! | `laminar_reynolds` | - | 2000 | end of the laminar regime `Re_lam` |
//! | `turbulent_reynolds` | - | 4000 | start of the fully turbulent regime `Re_turb` |
//! | `connectors` | - | 2 | number of connectors `n` (0 for the bare hose) |
//! | `connector_bore` | mm | `bore` | inner diameter `D_c` of a connector |
//! | `connector_k` | - | 1.0 | loss factor `K_c` of one connector referred to `D_c` |
//! | `connector_reynolds` | - | 100 | laminar core `Re_c` of the connector loss |
//!
//! ## Assumptions
//! Incompressible, fully developed flow; rigid wall (the hose's compliance is a node
//! property, not part of this law); no fluid inertia; symmetric in the flow direction. The
//! transition band is a smooth blend, not a model of intermittent turbulence.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::smooth::{smooth_square, smoothstep};
use super::{BranchLaw, Fluid, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// The turbulent friction correlation of a hose, with its roughness term computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// Blasius, `0.3164 Re^(-1/4)` (a smooth wall, the default at zero roughness).
    Blasius,
    /// Haaland; `roughness_term` is `(eps/(3.7 D))^1.11`.
    Haaland { roughness_term: f64 },
    /// Swamee-Jain (EPANET's); `roughness_term` is `eps/(3.7 D)`.
    SwameeJain { roughness_term: f64 },
}

impl Friction {
    /// The correlation of a wall of roughness `eps` (m) and bore `d` (m): Swamee-Jain when
    /// asked for, else Haaland on a rough wall and Blasius on a smooth one.
    pub fn of(roughness: f64, bore: f64, swamee_jain: bool) -> Friction {
        if swamee_jain {
            Friction::SwameeJain { roughness_term: roughness.max(0.0) / (3.7 * bore) }
        } else if roughness > 0.0 {
            Friction::Haaland { roughness_term: (roughness / (3.7 * bore)).powf(1.11) }
        } else {
            Friction::Blasius
        }
    }
}

/// A hose with wall friction and connectors.
#[derive(Clone, Debug, PartialEq)]
pub struct Hose {
    pub bore: f64,
    pub length: f64,
    pub roughness: f64,
    /// The turbulent correlation, [`Friction::of`] `roughness` and `bore` (kept in step with
    /// them by whoever changes either).
    pub friction: Friction,
    pub friction_scale: f64,
    pub laminar_reynolds: f64,
    pub turbulent_reynolds: f64,
    pub connectors: f64,
    pub connector_bore: f64,
    pub connector_k: f64,
    pub connector_reynolds: f64,
}

impl Hose {
    fn area(&self) -> f64 {
        std::f64::consts::PI * self.bore * self.bore / 4.0
    }

    fn connector_area(&self) -> f64 {
        std::f64::consts::PI * self.connector_bore * self.connector_bore / 4.0
    }

    /// Turbulent friction factor (times `friction_scale`) and its derivative in `Re`.
    fn turbulent_friction(&self, re: f64) -> (f64, f64) {
        let s = self.friction_scale;
        match self.friction {
            Friction::Haaland { roughness_term } => {
                let x = roughness_term + 6.9 / re;
                let l = -1.8 * x.log10();
                let dl = 1.8 * 6.9 / (std::f64::consts::LN_10 * x * re * re);
                (s / (l * l), -2.0 * s * dl / (l * l * l))
            }
            Friction::SwameeJain { roughness_term } => {
                // f = 0.25 / L^2, L = log10(x), x = eps/(3.7 D) + 5.74 Re^-0.9
                let y = 5.74 / re.powf(0.9);
                let x = roughness_term + y;
                let l = x.log10();
                let dl = -0.9 * y / (re * x * std::f64::consts::LN_10);
                (s * 0.25 / (l * l), -s * 0.5 * dl / (l * l * l))
            }
            Friction::Blasius => {
                // Re^(-1/4) as two square roots (powf costs several times more)
                let f = 0.3164 / re.sqrt().sqrt();
                (s * f, -0.25 * s * f / re)
            }
        }
    }

    /// Wall-friction drop of the hose alone and its slope in `q`.
    pub fn wall_drop(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        let a = self.area();
        let d = self.bore;
        let (rho, nu) = (fluid.density, fluid.kinematic_viscosity);
        let v = q / a;
        let re = v.abs() * d / nu;
        let c_lam = 32.0 * rho * nu * self.length / (d * d * a); // dp_lam = c_lam q
        let lam = c_lam * q;
        let (w, dw_dre) = smoothstep(re, self.laminar_reynolds, self.turbulent_reynolds);
        if w == 0.0 {
            return (lam, c_lam);
        }
        let dre_dq = q.signum() * d / (nu * a);
        let (f, df_dre) = self.turbulent_friction(re);
        let g = self.length / d * rho * 0.5; // dp_t = f g v|v|
        let turb = f * g * v * v.abs();
        let dturb = g * (df_dre * dre_dq * v * v.abs() + f * 2.0 * v.abs() / a);
        let dp = (1.0 - w) * lam + w * turb;
        let ddp = (1.0 - w) * c_lam + w * dturb + dw_dre * dre_dq * (turb - lam);
        (dp, ddp)
    }

    /// Drop of all connectors together and its slope in `q`.
    pub fn connector_drop(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        if self.connectors <= 0.0 {
            return (0.0, 0.0);
        }
        let ac = self.connector_area();
        let q_t = self.connector_reynolds * fluid.kinematic_viscosity * ac / self.connector_bore;
        let b = self.connectors * self.connector_k * fluid.density / (2.0 * ac * ac);
        let (g, dg) = smooth_square(q, q_t);
        (b * g, b * dg)
    }

    /// The total drop `dp(q)` and its slope: the law in its explicit pressure form.
    pub fn pressure_drop(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        let (w, dw) = self.wall_drop(q, fluid);
        let (c, dc) = self.connector_drop(q, fluid);
        (w + c, dw + dc)
    }

    /// The drop `dp(q)`, its slope `dp'(q)`, the secant resistance `S(q) = dp(q)/q` and its
    /// slope `S'(q)`, in one pass (see the module documentation, section Residual).
    pub fn drop_and_scale(&self, q: f64, fluid: &Fluid) -> (f64, f64, f64, f64) {
        let (wd, dwd) = self.wall_drop(q, fluid);
        let a = self.area();
        let re = (q / a).abs() * self.bore / fluid.kinematic_viscosity;
        // below Re_lam the wall drop is exactly linear (`wall_drop` returns `c_lam q` there);
        // above it |q| >= Re_lam nu A / D, so the secant has no 0/0
        let (ws, dws) = if re <= self.laminar_reynolds {
            (dwd, 0.0)
        } else {
            let sec = wd / q;
            (sec, (dwd - sec) / q)
        };
        if self.connectors <= 0.0 {
            return (wd, dwd, ws, dws);
        }
        let (cd, dcd) = self.connector_drop(q, fluid);
        // connectors: B q sqrt(q^2 + q_t^2), secant B sqrt(q^2 + q_t^2)
        let ac = self.connector_area();
        let q_t = self.connector_reynolds * fluid.kinematic_viscosity * ac / self.connector_bore;
        let b = self.connectors * self.connector_k * fluid.density / (2.0 * ac * ac);
        let h = (q * q + q_t * q_t).sqrt();
        let (cs, dcs) = (b * h, if h > 0.0 { b * q / h } else { 0.0 });
        (wd + cd, dwd + dcd, ws + cs, dws + dcs)
    }

    /// The flow `Q(dp)` that gives the drop `dp`, and `dQ/d(dp)`.
    pub fn flow_at(&self, dp: f64, fluid: &Fluid) -> (f64, f64) {
        let target = dp.abs();
        let slope0 = self.pressure_drop(0.0, fluid).1;
        if !(target > 0.0) || !target.is_finite() || !(slope0 > 0.0) {
            return (0.0, if slope0 > 0.0 { 1.0 / slope0 } else { 0.0 });
        }
        // dp(q) >= slope0 q, so dp / slope0 bounds the root from above.
        let (mut lo, mut hi) = (0.0_f64, target / slope0);
        let mut guard = 0;
        while self.pressure_drop(hi, fluid).0 < target && guard < 60 {
            lo = hi;
            hi *= 2.0;
            guard += 1;
        }
        // Newton from the upper end (dp(q) is convex enough that it approaches monotonically),
        // bisection whenever a step leaves the bracket.
        let mut q = hi;
        for _ in 0..100 {
            let (f, df) = self.pressure_drop(q, fluid);
            let r = f - target;
            if r == 0.0 {
                break;
            }
            if r > 0.0 {
                hi = q;
            } else {
                lo = q;
            }
            let mut next = if df > 0.0 { q - r / df } else { f64::NAN };
            if !(next >= lo && next <= hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - q).abs() <= 4.0 * f64::EPSILON * q.abs() || hi - lo <= 4.0 * f64::EPSILON * hi;
            q = next;
            if done {
                break;
            }
        }
        let slope = self.pressure_drop(q, fluid).1;
        (q.copysign(dp), if slope > 0.0 { 1.0 / slope } else { 0.0 })
    }
}

impl BranchLaw for Hose {
    fn kind(&self) -> &'static str {
        "hose"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        self.eval_and_drop(q, dp, input).0
    }

    fn eval_and_drop(&self, q: f64, dp: f64, input: &LawInput) -> (LawEval, Option<(f64, f64)>) {
        let (f, df, s, ds) = self.drop_and_scale(q, input.fluid);
        let e = f - dp;
        (LawEval { residual: e / s, d_dq: df / s - e * ds / (s * s), d_ddp: -1.0 / s }, Some((f, df)))
    }
}

const DIMLESS: Dim = Dim::DIMENSIONLESS;

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive("bore", Dim::LENGTH, "mm", ParamDefault::Required, "inner diameter D of the hose"),
    ParamSpec::positive("length", Dim::LENGTH, "m", ParamDefault::Required, "length L of the hose"),
    ParamSpec::quantity(
        "roughness",
        Dim::LENGTH,
        "mm",
        ParamDefault::Value(0.0),
        "wall roughness; 0 = hydraulically smooth (Blasius), > 0 uses Haaland",
    )
    .bounded(0.0, 0.01),
    ParamSpec::flag(
        "swamee_jain",
        false,
        "turbulent friction by Swamee-Jain, as EPANET's Darcy-Weisbach head loss, instead of Haaland / Blasius",
    ),
    ParamSpec::quantity(
        "friction_scale",
        DIMLESS,
        "-",
        ParamDefault::Value(1.0),
        "factor on the turbulent friction correlation (identified on the bare hose)",
    )
    .bounded(0.7, 5.0),
    ParamSpec::quantity(
        "laminar_reynolds",
        DIMLESS,
        "-",
        ParamDefault::Value(2000.0),
        "Reynolds number where the laminar regime ends",
    )
    .bounded(1500.0, 1e5),
    ParamSpec::quantity(
        "turbulent_reynolds",
        DIMLESS,
        "-",
        ParamDefault::Value(4000.0),
        "Reynolds number where the flow is fully turbulent",
    )
    .bounded(1500.0, 1e6),
    ParamSpec::quantity(
        "connectors",
        DIMLESS,
        "-",
        ParamDefault::Value(2.0),
        "number of connectors (0 for a bare hose)",
    )
    .bounded(0.0, 100.0),
    ParamSpec::positive(
        "connector_bore",
        Dim::LENGTH,
        "mm",
        ParamDefault::Optional,
        "inner diameter of a connector (default: the hose bore)",
    ),
    ParamSpec::quantity(
        "connector_k",
        DIMLESS,
        "-",
        ParamDefault::Value(1.0),
        "loss factor of one connector referred to its bore (eq. 2.23)",
    )
    .bounded(0.0, 1e4),
    ParamSpec::quantity(
        "connector_reynolds",
        DIMLESS,
        "-",
        ParamDefault::Value(100.0),
        "Reynolds number of the laminar core of the connector loss",
    )
    .bounded(1.0, 1e4),
];

/// Build the law from checked parameters (also used by bench identification).
pub fn from_params(p: &Params) -> Result<Hose, ParamError> {
    let bore = p.num("bore");
    let length = p.num("length");
    for (name, v) in [("bore", bore), ("length", length)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ParamError {
                param: name,
                message: format!("`{name}` must be a positive length"),
                help: format!("give `{name}`"),
            });
        }
    }
    let num = |n: &str, d: f64| p.opt_num(n).filter(|v| v.is_finite()).unwrap_or(d);
    let roughness = num("roughness", 0.0).max(0.0);
    let h = Hose {
        bore,
        length,
        roughness,
        friction: Friction::of(roughness, bore, p.flag("swamee_jain")),
        friction_scale: num("friction_scale", 1.0),
        laminar_reynolds: num("laminar_reynolds", 2000.0),
        turbulent_reynolds: num("turbulent_reynolds", 4000.0),
        connectors: num("connectors", 2.0).max(0.0),
        connector_bore: num("connector_bore", bore),
        connector_k: num("connector_k", 1.0).max(0.0),
        connector_reynolds: num("connector_reynolds", 100.0),
    };
    if h.turbulent_reynolds <= h.laminar_reynolds {
        return Err(ParamError {
            param: "turbulent_reynolds",
            message: format!(
                "turbulent_reynolds {} is not above laminar_reynolds {}",
                h.turbulent_reynolds, h.laminar_reynolds
            ),
            help: "the transition band needs turbulent_reynolds > laminar_reynolds, e.g. 2000 and 4000".into(),
        });
    }
    if !(h.friction_scale > 0.0) {
        return Err(ParamError {
            param: "friction_scale",
            message: "friction_scale must be positive".into(),
            help: "use 1 for the plain correlation".into(),
        });
    }
    Ok(h)
}

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(from_params(p)?))
}

pub const KIND: KindSpec = KindSpec {
    name: "hose",
    summary: "hose with laminar-turbulent wall friction and its connectors",
    reference: "thesis eq. 2.23, sections 3.1.3.3 and 4.4, figure 4.18",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::smooth::check_partials;
    use crate::components::{pressure_drop_at, ParamValue};

    fn hose_a(connectors: f64, roughness: f64) -> Hose {
        let mut p = Params::default();
        for (n, v) in [
            ("bore", 0.016),
            ("length", 1.0),
            ("roughness", roughness),
            ("friction_scale", 1.0),
            ("laminar_reynolds", 2000.0),
            ("turbulent_reynolds", 4000.0),
            ("connectors", connectors),
            ("connector_bore", 0.011),
            ("connector_k", 1.1),
            ("connector_reynolds", 100.0),
        ] {
            p.set(n, ParamValue::Number(v));
        }
        from_params(&p).unwrap()
    }

    #[test]
    fn turbulent_wall_friction_is_blasius() {
        let h = hose_a(0.0, 0.0);
        let f = Fluid { density: 860.0, kinematic_viscosity: 3.2e-5, bulk_modulus: 1.5e9 };
        let q = 440.0 / 60_000.0;
        let (dp, _) = h.wall_drop(q, &f);
        let v = q / h.area();
        let re = v * 0.016 / 3.2e-5;
        let expect = 0.3164 * re.powf(-0.25) / 0.016 * 860.0 * v * v / 2.0;
        assert!(((dp - expect) / expect).abs() < 1e-12);
        // a bit under 10 bar for the 16 mm hose at 440 L/min
        assert!(dp > 9e5 && dp < 1.0e6, "{dp}");
        // laminar at 20 L/min: Hagen-Poiseuille
        let q = 20.0 / 60_000.0;
        let (dp, _) = h.wall_drop(q, &f);
        let expect = 32.0 * 860.0 * 3.2e-5 * (q / h.area()) / (0.016 * 0.016);
        assert!(((dp - expect) / expect).abs() < 1e-12);
    }

    fn hose_sj(roughness: f64) -> Hose {
        let mut h = hose_a(0.0, roughness);
        h.friction = Friction::of(roughness, h.bore, true);
        h
    }

    #[test]
    fn swamee_jain_is_epanets_correlation() {
        // f = 0.25 / log10(eps/(3.7 D) + 5.74/Re^0.9)^2 in the turbulent range, on a rough and a
        // smooth wall, and it is not Haaland's
        let f = Fluid { density: 998.2, kinematic_viscosity: 1e-6, bulk_modulus: 2.2e9 };
        for eps in [0.0, 0.1e-3] {
            let h = hose_sj(eps);
            let q = 2e-3; // Re about 1.6e5 in the 16 mm bore
            let v = q / h.area();
            let re = v * h.bore / f.kinematic_viscosity;
            let fsj = 0.25 / (eps / (3.7 * h.bore) + 5.74 / re.powf(0.9)).log10().powi(2);
            let (dp, _) = h.wall_drop(q, &f);
            let expect = fsj * h.length / h.bore * f.density * v * v / 2.0;
            assert!(((dp - expect) / expect).abs() < 1e-12, "eps {eps}: {dp} vs {expect}");
            let haaland = hose_a(0.0, eps).wall_drop(q, &f).0;
            assert!(((haaland - dp) / dp).abs() > 1e-4, "eps {eps}: {haaland} vs {dp}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for law in [hose_a(2.0, 0.0), hose_a(0.0, 0.0), hose_a(2.0, 0.05e-3), hose_sj(0.05e-3), hose_sj(0.0)] {
            for &q in &[-6e-3, -1e-3, -1e-6, 0.0, 1e-6, 8.5e-4, 1.5e-3, 4e-3] {
                let (_, d) = law.pressure_drop(q, &f);
                let h = 1e-7 * (1e-4 + q.abs());
                let fd = (law.pressure_drop(q + h, &f).0 - law.pressure_drop(q - h, &f).0) / (2.0 * h);
                assert!((d - fd).abs() <= 1e-5 * d.abs(), "q {q}: {d} vs {fd}");
                assert!(d > 0.0);
            }
            for &dp in &[-5e6, -2e5, -10.0, 0.0, 1.0, 3e4, 1e5, 7e6] {
                // at the flow of that drop and away from it, both partials
                let (q0, _) = law.flow_at(dp, &f);
                for q in [q0, 0.7 * q0 + 1e-5, 1.3 * q0 - 2e-4, 0.0] {
                    check_partials(&law, q, dp, &input, q != 0.0);
                    let e = law.eval(q, dp, &input);
                    assert!(e.d_ddp < 0.0 && e.d_dq > 0.0, "q {q} dp {dp}: {e:?}");
                }
            }
            // the secant scale and its slope, continuous through the laminar limit
            for &q in &[-6e-3, -1e-3, -1e-6, 0.0, 1e-6, 8.5e-4, 1.5e-3, 4e-3] {
                let (_, _, s, ds) = law.drop_and_scale(q, &f);
                let h = 1e-7 * (1e-4 + q.abs());
                let fd = (law.drop_and_scale(q + h, &f).2 - law.drop_and_scale(q - h, &f).2) / (2.0 * h);
                assert!((ds - fd).abs() <= 1e-5 * s / (1e-4 + q.abs()), "q {q}: {ds} vs {fd}");
                assert!(s > 0.0);
            }
        }
    }

    #[test]
    fn residual_is_a_flow_error() {
        // r(q, dp) is between 1 and 4 times q - Q(dp) near the root, in every regime
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for law in [hose_a(2.0, 0.0), hose_a(0.0, 0.0), hose_a(2.0, 0.05e-3)] {
            for &q in &[-6e-3, -1e-3, -1e-6, 1e-6, 8.5e-4, 1.5e-3, 4e-3] {
                let (dp, _) = law.pressure_drop(q, &f);
                let dq = 1e-6 * q.abs();
                let e = law.eval(q + dq, dp, &input);
                let ratio = e.residual / dq;
                assert!((0.99..4.0).contains(&ratio), "q {q}: ratio {ratio}");
            }
            // the tangent-to-secant ratio over the whole range, transition band included
            let mut worst: f64 = 1.0;
            for i in 1..4000 {
                let q = i as f64 * 2.5e-6;
                let (_, d, s, _) = law.drop_and_scale(q, &f);
                worst = worst.max(d / s);
                assert!(d / s >= 1.0 - 1e-12, "q {q}: {}", d / s);
            }
            assert!(worst < 4.0, "{worst}");
        }
    }

    #[test]
    fn inverse_is_exact_odd_and_monotone() {
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        let law = hose_a(2.0, 0.0);
        let mut prev = f64::NEG_INFINITY;
        for i in -300..=300 {
            let q = i as f64 * 2.5e-5;
            let (dp, _) = law.pressure_drop(q, &f);
            let (back, _) = law.flow_at(dp, &f);
            assert!((back - q).abs() <= 1e-13 + 1e-11 * q.abs(), "{q} {back}");
            assert!(dp > prev);
            prev = dp;
            let e = law.eval(q, dp, &input);
            let o = law.eval(-q, -dp, &input);
            assert!((e.residual + o.residual).abs() < 1e-15);
            let via = pressure_drop_at(&law, q, &input, 1e9).unwrap();
            assert!((via - dp).abs() <= 1e-6 * (1.0 + dp.abs()));
        }
        for &q in &[-10.0, 10.0] {
            for &dp in &[-1e9, 0.0, 1e9] {
                let e = law.eval(q, dp, &input);
                assert!(e.residual.is_finite() && e.d_ddp.is_finite() && e.d_ddp < 0.0);
            }
        }
    }

    #[test]
    fn connectors_dominate_a_short_hose() {
        let f = Fluid::default();
        let law = hose_a(2.0, 0.0);
        let q = 400.0 / 60_000.0;
        let (w, _) = law.wall_drop(q, &f);
        let (c, _) = law.connector_drop(q, &f);
        assert!(c > 4.0 * w, "{c} vs {w}");
    }
}
