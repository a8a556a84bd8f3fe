//! # Check valve (`kind: check_valve`, valve type 1)
//!
//! The spring-loaded poppet check valve of the damper manifold (thesis section 4.1): it
//! lets oil flow from the accumulator to the cylinder once a small crack pressure is
//! exceeded, opens further with flow by the fourth-root law of eq. 4.1 until it is fully
//! open, and blocks the reverse direction down to a seat leakage.
//!
//! ## Equation
//! With the opening rate of eq. 4.1, `r(q) = min(1, (q/q_open)^(1/4))` (C1 blend of
//! half-width 0.05 into the stop), the forward drop is the larger of the crack-pressure
//! plateau and the orifice loss of the opening (eq. 4.2), joined by a smooth maximum:
//! ```text
//! P(q)  = p_crack tanh(L(q)/p_crack) (1 + 0.02 q/q_open)         poppet held off its seat
//! D(q)  = rho q^2 / (2 Cd^2 (r(q) a_max)^2)                       eqs. 4.1-4.2
//! dp(q) = (P^8 + D^8)^(1/8)                                       q > 0
//! dp(q) = L(q) = rho / (2 (Cd a_leak)^2) q sqrt(q^2 + q_t^2)      q <= 0 (seat leakage)
//! ```
//! The factor `tanh(L/p_crack)` is the seated poppet before it cracks: the drop first builds
//! along the leakage curve and saturates at `p_crack` within a few mL/min, so `dp(q)` is
//! continuous with a continuous slope `L'(0)` through zero flow.
//!
//! ## Why the law is monotone although the bench is not
//! On the bench the drop falls from ~0.4 bar at 0.1 L/min to ~0.05 bar at 16 L/min before
//! rising quadratically: as the poppet opens, flow forces carry more of the spring. A law
//! with that falling band has three flows for one drop, and a network of such valves then has
//! several solutions: the Newton iteration wanders between them and fails (seen on the GINAF
//! manifold). A network whose branch laws are all strictly increasing has exactly one
//! solution (the monotone-resistor theorem), so hydronet keeps `dp(q)` increasing: the falling
//! band, a static hysteresis of at most 0.4 bar next to drops of tens of bar, is represented
//! by the plateau at the crack pressure. The bench replay quantifies the cost (nrmse in
//! BENCHMARKS.md and the component tests).
//!
//! ## Residual
//! The check valve is written in pressure form, scaled to flow units:
//! ```text
//! r(q, dp) = (dp(q) - dp) / S(q)
//! ```
//! `S` is the slope of the fully open valve (its resistance) plus, for reverse flow, that of
//! the seat leakage (see [`CheckValve::scale`]); smooth and positive, so `r` is a flow error
//! of the active path and `dr/d(dp) = -1/S` never vanishes.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `max_area` | mm^2 | required | flow area `a_max` when fully open |
//! | `full_open_flow` | L/min | required | flow `q_open` at which the poppet reaches its stop (eq. 4.1) |
//! | `crack_pressure` | bar | 0.5 | drop `p_crack` that lifts the poppet off its seat |
//! | `discharge_coefficient` | - | 0.65 | `Cd` |
//! | `leak_area` | mm^2 | 0.01 | effective seat leakage opening `a_leak` (with `Cd`) |
//! | `leak_transition_flow` | L/min | 0.006 | laminar core `q_t` of the seat leakage |
//!
//! ## Assumptions
//! Quasi-static poppet (no poppet mass or damping: the thesis's "rewriting to a flow
//! dependency in order not to get stuck with high stiffness equations"), incompressible,
//! constant `Cd`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::smooth::{smooth_min, smooth_square, OPENING_STOP_SMOOTHING};
use super::{BranchLaw, Fluid, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// A spring-loaded poppet check valve.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckValve {
    pub max_area: f64,
    pub full_open_flow: f64,
    pub crack_pressure: f64,
    pub discharge_coefficient: f64,
    pub leak_area: f64,
    pub leak_transition_flow: f64,
}

impl CheckValve {
    /// Opening rate `r(q)` (eq. 4.1 with the C1 stop) and `dr/dq`, for `q > 0`.
    pub fn opening(&self, q: f64) -> (f64, f64) {
        if !(q > 0.0) {
            return (0.0, 0.0);
        }
        let qo = self.full_open_flow;
        let u = q / qo;
        if u >= 2.0 {
            return (1.0, 0.0);
        }
        let s = u.sqrt().sqrt();
        let (r, dr_ds) = smooth_min(s, 1.0, OPENING_STOP_SMOOTHING);
        (r, dr_ds * 0.25 * s / (u * qo))
    }

    /// Seat leakage drop `L(q)` and its slope.
    pub fn leakage_drop(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        let cda = self.discharge_coefficient * self.leak_area;
        let b = fluid.density / (2.0 * cda * cda);
        let (g, dg) = smooth_square(q, self.leak_transition_flow);
        (b * g, b * dg)
    }

    /// `rho / (2 (Cd a_max)^2)`, the coefficient of the fully open valve.
    fn open_coefficient(&self, fluid: &Fluid) -> f64 {
        let cda = self.discharge_coefficient * self.max_area;
        fluid.density / (2.0 * cda * cda)
    }

    /// The drop `dp(q)` and its slope `dp'(q)`: the law in its explicit form.
    pub fn pressure_drop(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        let (l, dl) = self.leakage_drop(q, fluid);
        if !(q > 0.0) {
            return (l, dl);
        }
        let k = self.open_coefficient(fluid);
        let qo = self.full_open_flow;
        let u = q / qo;
        let w = OPENING_STOP_SMOOTHING;
        // orifice term D = k q^2 / r^2 and opening r, r'
        let (r, dr, d, dd) = if u < (1.0 - w).powi(4) {
            // pure fourth root: r = u^(1/4), D = k qo^2 u^(3/2), written without 0 * inf
            let s = u.sqrt().sqrt();
            let su = u.sqrt();
            (s, 0.25 * s / (u * qo), k * qo * qo * u * su, 1.5 * k * qo * su)
        } else {
            let (r, dr) = self.opening(q);
            (r, dr, k * q * q / (r * r), k * (2.0 * q / (r * r) - 2.0 * q * q * dr / (r * r * r)))
        };
        // plateau P = p_c tanh(L/p_c) (1 + PLATEAU_RISE q/q_open): the poppet held off its
        // seat at the crack pressure, with a slight rise so the law stays strictly monotone
        let pc = self.crack_pressure;
        let (pl, dpl) = if pc > 0.0 {
            let t = (l / pc).tanh();
            let dt = (1.0 - t * t) * dl / pc;
            let g = 1.0 + PLATEAU_RISE * q / qo;
            (pc * t * g, pc * (dt * g + t * PLATEAU_RISE / qo))
        } else {
            (0.0, 0.0)
        };
        let _ = (r, dr);
        smooth_max8(pl, dpl, d, dd)
    }

    /// The residual scale `S(q)` and `S'(q)`: the resistance of the fully open valve plus
    /// the seat-leakage slope where the seat governs,
    /// `S = 2 k_open sqrt(q^2 + q_open^2) + L'(q) w(q)`, with `w = 1` in reverse and
    /// `w = 1 - tanh(L(q)/p_crack)` forward (fading out exactly as the poppet lifts onto its
    /// plateau). So the residual is a flow error of whichever path is active, and it never
    /// degenerates: in reverse a blocked valve's row is not ~1e8 times larger per unit flow
    /// than any other branch's, and forward on the plateau it is not ~1e8 times smaller.
    pub fn scale(&self, q: f64, fluid: &Fluid) -> (f64, f64) {
        let k = self.open_coefficient(fluid);
        // sqrt of the sum of squares rather than hypot: the same to rounding at these magnitudes,
        // and a third of the cost (hypot guards against overflow that flows never reach)
        let m = (q * q + self.full_open_flow * self.full_open_flow).sqrt();
        let (l, dl) = self.leakage_drop(q, fluid);
        let cda = self.discharge_coefficient * self.leak_area;
        let b = fluid.density / (2.0 * cda * cda);
        let qt = self.leak_transition_flow;
        let sq = (q * q + qt * qt).sqrt();
        let ddl = b * q * (2.0 * q * q + 3.0 * qt * qt) / (sq * sq * sq);
        let (w, dw) = if q > 0.0 {
            let p_fade = if self.crack_pressure > 0.0 { self.crack_pressure } else { 1e4 };
            let t = (l / p_fade).tanh();
            (1.0 - t, -(1.0 - t * t) * dl / p_fade)
        } else {
            (1.0, 0.0)
        };
        (2.0 * k * m + dl * w, 2.0 * k * q / m + ddl * w + dl * dw)
    }
}

/// Relative rise of the crack-pressure plateau per `q_open` of flow: keeps `dp(q)` strictly
/// increasing, so that every drop has one flow and a network of such valves one solution.
pub const PLATEAU_RISE: f64 = 0.02;

/// `(a^8 + b^8)^(1/8)` for `a, b >= 0` and its derivative, given `a'` and `b'`: a smooth
/// maximum that is exact (to 9 %) away from the crossover and monotone in both arguments.
#[inline]
fn smooth_max8(a: f64, da: f64, b: f64, db: f64) -> (f64, f64) {
    let m = a.max(b);
    if m <= 0.0 {
        return (0.0, da.max(db));
    }
    let (ta, tb) = (a / m, b / m);
    let s = ta.powi(8) + tb.powi(8);
    // s^(1/8) as three square roots (powf costs several times more)
    let v = m * s.sqrt().sqrt().sqrt();
    // dv/da = (a/v)^7, dv/db = (b/v)^7
    let (wa, wb) = ((a / v).powi(7), (b / v).powi(7));
    (v, wa * da + wb * db)
}

impl BranchLaw for CheckValve {
    fn kind(&self) -> &'static str {
        "check_valve"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let (f, df) = self.pressure_drop(q, input.fluid);
        let (s, ds) = self.scale(q, input.fluid);
        let e = f - dp;
        LawEval { residual: e / s, d_dq: df / s - e * ds / (s * s), d_ddp: -1.0 / s }
    }
}

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive("max_area", Dim::AREA, "mm^2", ParamDefault::Required, "flow area when fully open"),
    ParamSpec::positive(
        "full_open_flow",
        Dim::FLOW,
        "L/min",
        ParamDefault::Required,
        "flow at which the poppet reaches its stop (eq. 4.1)",
    ),
    ParamSpec::quantity(
        "crack_pressure",
        Dim::PRESSURE,
        "bar",
        ParamDefault::Value(0.5e5),
        "pressure drop that lifts the poppet off its seat",
    )
    .bounded(0.0, 1e7),
    ParamSpec::quantity(
        "discharge_coefficient",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(0.65),
        "discharge coefficient Cd (thesis 2.1: 0.65)",
    )
    .bounded(0.05, 1.0),
    ParamSpec::positive(
        "leak_area",
        Dim::AREA,
        "mm^2",
        ParamDefault::Value(0.01e-6),
        "seat leakage opening in the blocked direction",
    ),
    ParamSpec::positive(
        "leak_transition_flow",
        Dim::FLOW,
        "L/min",
        ParamDefault::Value(0.006e-3 / 60.0),
        "laminar core of the seat leakage",
    ),
];

/// Build from checked parameters.
pub fn from_params(p: &Params) -> Result<CheckValve, ParamError> {
    let num = |n: &str, d: f64| p.opt_num(n).filter(|v| v.is_finite()).unwrap_or(d);
    let v = CheckValve {
        max_area: p.num("max_area"),
        full_open_flow: p.num("full_open_flow"),
        crack_pressure: num("crack_pressure", 0.5e5).max(0.0),
        discharge_coefficient: num("discharge_coefficient", 0.65),
        leak_area: num("leak_area", 0.01e-6),
        leak_transition_flow: num("leak_transition_flow", 1e-7),
    };
    for (name, x) in [
        ("max_area", v.max_area),
        ("full_open_flow", v.full_open_flow),
        ("leak_area", v.leak_area),
        ("leak_transition_flow", v.leak_transition_flow),
    ] {
        if !(x > 0.0 && x.is_finite()) {
            return Err(ParamError {
                param: name,
                message: format!("`{name}` must be positive"),
                help: format!("give a positive `{name}`"),
            });
        }
    }
    if v.leak_area >= v.max_area {
        return Err(ParamError {
            param: "leak_area",
            message: "the seat leakage is not smaller than the full opening".into(),
            help: "leak_area is a small leakage past the seat, far below max_area".into(),
        });
    }
    Ok(v)
}

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(from_params(p)?))
}

pub const KIND: KindSpec = KindSpec {
    name: "check_valve",
    summary: "spring-loaded check valve: fourth-root opening with flow, crack pressure, seat leakage in reverse",
    reference: "thesis section 4.1, eqs. 4.1 and 4.2, figures 4.1-4.3",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::smooth::check_partials;
    use crate::components::ParamValue;

    const LPM: f64 = 1e-3 / 60.0;

    fn cv1() -> CheckValve {
        let mut p = Params::default();
        for (n, v) in [
            ("max_area", 120e-6),
            ("full_open_flow", 15.25 * LPM),
            ("crack_pressure", 0.5e5),
            ("discharge_coefficient", 0.65),
            ("leak_area", 0.01e-6),
            ("leak_transition_flow", 0.006 * LPM),
        ] {
            p.set(n, ParamValue::Number(v));
        }
        from_params(&p).unwrap()
    }

    fn bench_fluid() -> Fluid {
        Fluid { density: 860.0, kinematic_viscosity: 3.2e-5, bulk_modulus: 1.5e9 }
    }

    #[test]
    fn holds_the_crack_pressure_then_rises_monotonically_and_blocks_reverse() {
        let law = cv1();
        let f = bench_fluid();
        let input = LawInput { fluid: &f, control: 0.0 };
        let dp = |q_lpm: f64| crate::bench::drop_at(&law, q_lpm * LPM, &input).unwrap() / 1e5;
        let pc = law.crack_pressure / 1e5;
        // plateau at the crack pressure at low flow (the bench's falling band, represented)
        assert!((dp(0.1) - pc).abs() < 0.01 * pc + 1e-3, "{} vs {pc}", dp(0.1));
        // strictly increasing over the whole bench range: one flow per drop
        let mut prev = f64::NEG_INFINITY;
        for k in 0..400 {
            let q = 0.01 * 1.03f64.powi(k);
            if q > 450.0 {
                break;
            }
            let d = dp(q);
            assert!(d > prev, "dp not increasing at {q} L/min: {d} after {prev}");
            prev = d;
        }
        assert!((dp(440.0) - 38.0).abs() < 1.0, "{}", dp(440.0));
        assert!(dp(-0.04) < -30.0);
        // the residual is linear in dp: one Newton step from anywhere
        let q = 3.0 * LPM;
        let e = law.eval(q, 0.0, &input);
        let dp1 = -e.residual / e.d_ddp;
        assert!(law.eval(q, dp1, &input).residual.abs() < 1e-15);
    }

    #[test]
    fn derivatives_match_finite_differences_on_a_grid() {
        let law = cv1();
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for &q in &[-1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-7, 1e-5, 2.0e-4, 2.5e-4, 2.9e-4, 3.3e-4, 5e-3] {
            for &dp in &[-4e6, -1e3, 0.0, 10.0, 2e4, 5e4, 2e5, 3e6] {
                check_partials(&law, q, dp, &input, q != 0.0);
            }
        }
    }

    #[test]
    fn continuous_with_continuous_slope_through_zero_flow() {
        let law = cv1();
        let f = bench_fluid();
        let (d0, s0) = law.pressure_drop(0.0, &f);
        assert_eq!(d0, 0.0);
        for h in [1e-13, 1e-12, 1e-11] {
            let (dl, sl) = law.pressure_drop(-h, &f);
            let (dr, sr) = law.pressure_drop(h, &f);
            assert!((dr - dl) / (2.0 * h) > 0.0);
            assert!(((sl - s0) / s0).abs() < 1e-6, "{h}: {sl} {s0}");
            assert!(((sr - s0) / s0).abs() < 2e-2, "{h}: {sr} {s0}");
        }
        // monotone through the seated range, and beyond full opening
        let mut prev = f64::NEG_INFINITY;
        for i in -100..=20 {
            let v = law.pressure_drop(i as f64 * 1e-9, &f).0;
            assert!(v > prev);
            prev = v;
        }
        let mut prev = 0.0;
        for i in 8..200 {
            let v = law.pressure_drop(i as f64 * 2.5 * LPM, &f).0;
            assert!(v > prev, "{i}");
            prev = v;
        }
        // finite, continuous slope everywhere in between
        let mut last = law.pressure_drop(0.0, &f);
        for i in 1..40000 {
            let q = if i < 20000 { i as f64 * 1e-6 * LPM } else { (i - 19999) as f64 * 2e-2 * LPM };
            let now = law.pressure_drop(q, &f);
            assert!(now.0.is_finite() && now.1.is_finite());
            assert!((now.0 - last.0).abs() < 0.025e5, "jump at {q}");
            last = now;
        }
    }

    #[test]
    fn finite_for_extreme_inputs() {
        let law = cv1();
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for &q in &[-10.0, -1e-300, 0.0, 5e-324, 1e-300, 10.0] {
            for &dp in &[-1e9, 0.0, 1e9] {
                let e = law.eval(q, dp, &input);
                assert!(e.residual.is_finite() && e.d_dq.is_finite() && e.d_ddp.is_finite(), "{q} {dp}: {e:?}");
            }
        }
    }
}
