//! # Normally-closed proportional valve (`kind: nc_valve`, valve types 2 and 3)
//!
//! The solenoid valves of the damper manifold that set the damping (thesis section 4.2):
//! the current sets an opening, and the flow through the valve opens it further, as a share
//! of the area the current has not yet opened (table 4.1, figure 4.7).
//!
//! ## Equation
//! ```text
//! x(I, q) = min(1, rho_I(I) + s(|q|) (1 - rho_I(I)))      opening rate (figures 4.4, 4.7)
//! a       = x a_max
//! q       = Cd a sqrt(2/rho) dp / (dp^2 + dp_cr^2)^(1/4)  +  G_leak dp       (eq. 4.2)
//! rho_I   = opening_vs_current_fast(I)   if that table is given and fast_flow_opening
//!           opening_vs_current(I)        otherwise
//! ```
//! `rho_I` is the opening rate set by the current, `s` the share of the remaining area opened
//! by the flow (table `extra_opening_vs_flow`, table 4.1). The flow enters the law through
//! `a`, so the residual `r = q - Cd a(q) sqrt(2/rho) phi(dp) - G_leak dp` is implicit in `q`,
//! and its exact `dr/dq = -Cd a_max (dx/dq) sqrt(2/rho) phi(dp)` is provided. The law is odd in
//! `(q, dp)`. With `Cd = 0.65` and the current table identified at the lowest bench flow by
//! eq. 4.3, `a = q sqrt(rho / (2 dp)) / Cd`, this is the thesis's model of figure 4.7. Tables
//! are linear with clamped ends (the Simulink lookup tables), so `dr/dq` jumps at table
//! breakpoints (and where the cap `x = 1` engages when a table would exceed it); it is
//! smooth through zero flow whenever the flow table is flat there (its first point at a
//! flow above zero, as identified).
//!
//! ### Slow and fast flow variation (table 4.2)
//! The bench identifies `opening_vs_current` by eq. 4.3 at the lowest flow of a slow
//! (semi-constant) flow test. For the type-2 valve the thesis finds a second, very different
//! opening when the same eq. 4.3 is applied to a test with a fast variation in flow (table 4.2):
//!
//! | current | slow flow variation | fast flow variation |
//! |---|---|---|
//! | 400 mA | 0.92 | 0.059 |
//! | 600 mA | 1 | 0.12 |
//!
//! The fast rates are the *smaller* openings, and section 4.2 concludes that "the smaller
//! orifice areas corresponding to the fast variation in flow measurements would provide the
//! most accurate valve characteristics": the flow already opens the valve at 11 % of the
//! largest bench flow, so the reference area of the slow test is taken too late (too large);
//! in the fast test the largest loss rate is reached at 5 % of the flow. The thesis uses the
//! fast areas in its suspension model (5.1, figure 5.7, "since it gives the most accurate
//! results"). hydronet carries them as data: `opening_vs_current_fast` replaces the current
//! table when it is given and `fast_flow_opening` is true (the default); the flow's further
//! opening (table 4.1) acts on top of either table, as in figure 4.7. A component file that
//! gives no fast table (the bench fit writes none: the bench has only steady tests) uses the
//! slow one.
//!
//! `G_leak` is a small laminar leakage past the spool so that the branch stays regular if a
//! table closes the valve completely; its default (0.0006 L/min per bar) is below a thousandth
//! of the bench flows.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `max_area` | mm^2 | required | area when fully open `a_max` |
//! | `opening_vs_current` | [mA, -] | required | opening rate against current, slow flow variation (figure 4.4, bench) |
//! | `opening_vs_current_fast` | [mA, -] | none (the slow table) | opening rate against current under fast flow variation (table 4.2) |
//! | `fast_flow_opening` | true/false | true | use `opening_vs_current_fast` when it is given |
//! | `extra_opening_vs_flow` | [L/min, -] | none (no flow opening) | share of the unopened area opened by the flow (table 4.1) |
//! | `discharge_coefficient` | - | 0.65 | `Cd` |
//! | `critical_reynolds` | - | 12 | laminar core of the opening (on `a_max`) |
//! | `leak_conductance` | L/min/bar | 0.0006 | laminar spool leakage `G_leak` |
//! | `current` | mA | 0 | solenoid current when the circuit sets none |
//!
//! ## Assumptions
//! Quasi-static spool: the difference between slow and fast flow variation is carried as a
//! second opening table, not as a dynamic lag of the valve piston (figure 4.8's pressure lag
//! behind the piston is described, not quantified, by the thesis); symmetric in the flow
//! direction (section 4.2: the direction does not change the pressure lag), incompressible,
//! constant `Cd`. Between and beyond the table's currents the opening is interpolated
//! linearly and clamped.

use super::flow_law::{orifice_flow, transition_pressure, RE_CRITICAL_ORIFICE};
use super::{BranchLaw, KindSpec, LawEval, LawInput, ParamDefault, ParamError, ParamSpec, ParamValue, Params, Table};
use crate::units::Dim;

/// Laminar conductance, m^3/(s Pa).
pub const CONDUCTANCE: Dim = Dim::new(-1, 4, 1, 0, 0);
/// Default spool/seat leakage of the valves: 0.0006 L/min per bar.
pub const DEFAULT_LEAK_CONDUCTANCE: f64 = 1e-13;

/// A normally-closed proportional valve.
#[derive(Clone, Debug, PartialEq)]
pub struct NcValve {
    pub max_area: f64,
    /// The current's opening table in effect: `opening_vs_current_fast` when the component
    /// gives it and `fast_flow_opening` holds, else `opening_vs_current`.
    pub opening_vs_current: Table,
    pub extra_opening_vs_flow: Option<Table>,
    pub discharge_coefficient: f64,
    pub critical_reynolds: f64,
    pub leak_conductance: f64,
    pub current: f64,
}

impl NcValve {
    /// Opening rate `x(I, q)` and `dx/dq`.
    pub fn opening(&self, current: f64, q: f64) -> (f64, f64) {
        let base = self.opening_vs_current.value(current);
        let (s, ds) = match &self.extra_opening_vs_flow {
            Some(t) => t.eval(q.abs()),
            None => (0.0, 0.0),
        };
        let x = base + s * (1.0 - base);
        if x >= 1.0 {
            (1.0, 0.0)
        } else {
            (x.max(0.0), if x > 0.0 { ds * q.signum() * (1.0 - base) } else { 0.0 })
        }
    }
}

impl BranchLaw for NcValve {
    fn kind(&self) -> &'static str {
        "nc_valve"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let cd = self.discharge_coefficient;
        let (x, dx_dq) = self.opening(input.control, q);
        let dp_cr = transition_pressure(self.max_area, cd, input.fluid, self.critical_reynolds);
        let (qo, dqo_ddp, dqo_dcda) = orifice_flow(cd * x * self.max_area, dp, dp_cr, input.fluid.density);
        LawEval {
            residual: q - qo - self.leak_conductance * dp,
            d_dq: 1.0 - dqo_dcda * cd * self.max_area * dx_dq,
            d_ddp: -dqo_ddp - self.leak_conductance,
        }
    }

    fn default_control(&self) -> f64 {
        self.current
    }

    fn has_current(&self) -> bool {
        true
    }
}

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive("max_area", Dim::AREA, "mm^2", ParamDefault::Required, "flow area when fully open"),
    ParamSpec::table(
        "opening_vs_current",
        Dim::CURRENT,
        "current",
        Dim::DIMENSIONLESS,
        "opening rate",
        "mA, -",
        ParamDefault::Required,
        "opening rate a/a_max set by the solenoid current (figure 4.4)",
    ),
    ParamSpec::table(
        "opening_vs_current_fast",
        Dim::CURRENT,
        "current",
        Dim::DIMENSIONLESS,
        "opening rate",
        "mA, -",
        ParamDefault::Optional,
        "opening rate under fast flow variation (table 4.2); absent: the slow table is used",
    ),
    ParamSpec::flag(
        "fast_flow_opening",
        true,
        "use `opening_vs_current_fast` when it is given (thesis 4.2: the most accurate)",
    ),
    ParamSpec::table(
        "extra_opening_vs_flow",
        Dim::FLOW,
        "flow",
        Dim::DIMENSIONLESS,
        "share",
        "L/min, -",
        ParamDefault::Optional,
        "share of the area not yet opened by the current that the flow opens (table 4.1); absent: none",
    ),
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
        "laminar core of the opening",
    )
    .bounded(1.0, 1e4),
    ParamSpec::quantity(
        "leak_conductance",
        CONDUCTANCE,
        "L/min/bar",
        ParamDefault::Value(DEFAULT_LEAK_CONDUCTANCE),
        "laminar leakage past the spool",
    )
    .bounded(0.0, 1e-6),
    ParamSpec::quantity(
        "current",
        Dim::CURRENT,
        "mA",
        ParamDefault::Value(0.0),
        "solenoid current used when the circuit sets none",
    )
    .bounded(0.0, 10.0),
];

fn check_table(name: &'static str, t: &Table, lo: f64, hi: f64) -> Result<(), ParamError> {
    if t.min_y() < lo || t.max_y() > hi {
        return Err(ParamError {
            param: name,
            message: format!("`{name}` has values outside {lo}..{hi}"),
            help: format!("the values of `{name}` are rates of the maximum area, between {lo} and {hi}"),
        });
    }
    Ok(())
}

/// Build from checked parameters.
pub fn from_params(p: &Params) -> Result<NcValve, ParamError> {
    let num = |n: &str, d: f64| p.opt_num(n).filter(|v| v.is_finite()).unwrap_or(d);
    let max_area = p.num("max_area");
    if !(max_area > 0.0 && max_area.is_finite()) {
        return Err(ParamError {
            param: "max_area",
            message: "`max_area` must be positive".into(),
            help: "give e.g. `max_area: 33 mm^2`".into(),
        });
    }
    let Some(opening) = p.table("opening_vs_current").cloned() else {
        return Err(ParamError {
            param: "opening_vs_current",
            message: "`opening_vs_current` is missing".into(),
            help: "add `- [0 mA, 0.8]` rows".into(),
        });
    };
    check_table("opening_vs_current", &opening, 0.0, 1.0)?;
    let fast = p.table("opening_vs_current_fast").cloned();
    if let Some(t) = &fast {
        check_table("opening_vs_current_fast", t, 0.0, 1.0)?;
    }
    // the table in effect: the fast flow variation's when given and chosen (table 4.2)
    let use_fast = !matches!(p.get("fast_flow_opening"), Some(ParamValue::Bool(false)));
    let opening = match fast {
        Some(t) if use_fast => t,
        _ => opening,
    };
    let extra = p.table("extra_opening_vs_flow").cloned();
    if let Some(t) = &extra {
        check_table("extra_opening_vs_flow", t, 0.0, 1.0)?;
    }
    Ok(NcValve {
        max_area,
        opening_vs_current: opening,
        extra_opening_vs_flow: extra,
        discharge_coefficient: num("discharge_coefficient", 0.65),
        critical_reynolds: num("critical_reynolds", RE_CRITICAL_ORIFICE),
        leak_conductance: num("leak_conductance", DEFAULT_LEAK_CONDUCTANCE).max(0.0),
        current: num("current", 0.0),
    })
}

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(from_params(p)?))
}

pub const KIND: KindSpec = KindSpec {
    name: "nc_valve",
    summary: "normally-closed proportional valve: opening from current, further opening with flow",
    reference: "thesis section 4.2, eqs. 4.2 and 4.3, figures 4.4-4.7, tables 4.1 and 4.2",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::{pressure_drop_at, Fluid};

    const LPM: f64 = 1e-3 / 60.0;

    fn nc3() -> NcValve {
        let mut p = Params::default();
        p.set("max_area", ParamValue::Number(70e-6));
        p.set("opening_vs_current", ParamValue::Table(Table::new(vec![(0.0, 0.4), (0.3, 0.6), (0.9, 0.98)]).unwrap()));
        p.set(
            "extra_opening_vs_flow",
            ParamValue::Table(
                Table::new(vec![(50.0 * LPM, 0.0), (100.0 * LPM, 0.33), (150.0 * LPM, 0.67), (200.0 * LPM, 1.0)])
                    .unwrap(),
            ),
        );
        from_params(&p).unwrap()
    }

    #[test]
    fn reproduces_eq_4_3_at_the_lowest_flow() {
        let law = nc3();
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        let q = 50.0 * LPM;
        let dp = pressure_drop_at(&law, q, &input, 1e9).unwrap();
        let a = q * (f.density / (2.0 * dp)).sqrt() / 0.65;
        assert!((a / 70e-6 - 0.4).abs() < 1e-3, "{}", a / 70e-6);
        // fully open at 200 L/min whatever the current
        let dp0 = pressure_drop_at(&law, 200.0 * LPM, &input, 1e9).unwrap();
        let dp9 = pressure_drop_at(&law, 200.0 * LPM, &LawInput { fluid: &f, control: 0.9 }, 1e9).unwrap();
        assert!((dp0 - dp9).abs() < 1e-6 * dp0);
    }

    #[test]
    fn derivatives_match_finite_differences_on_a_grid() {
        let law = nc3();
        let f = Fluid::default();
        for &i in &[0.0, 0.15, 0.45, 1.0] {
            let input = LawInput { fluid: &f, control: i };
            for &q in &[-3e-3, -1.2e-3, -1e-5, 0.0, 1e-6, 1.1e-3, 2.2e-3, 4e-3] {
                for &dp in &[-3e6, -1e4, -1.0, 0.0, 1.0, 3e3, 2e5, 1e7] {
                    let e = law.eval(q, dp, &input);
                    let h = 1e-6 * (1.0 + dp.abs());
                    let fd = (law.eval(q, dp + h, &input).residual - law.eval(q, dp - h, &input).residual) / (2.0 * h);
                    assert!((e.d_ddp - fd).abs() <= 1e-5 * fd.abs(), "{i} {q} {dp}: {} {fd}", e.d_ddp);
                    let hq = 1e-7 * (1e-4 + q.abs());
                    let fq =
                        (law.eval(q + hq, dp, &input).residual - law.eval(q - hq, dp, &input).residual) / (2.0 * hq);
                    assert!((e.d_dq - fq).abs() <= 1e-6 * (1.0 + fq.abs()), "{i} {q} {dp}: {} {fq}", e.d_dq);
                }
            }
        }
    }

    #[test]
    fn odd_monotone_and_finite() {
        let law = nc3();
        let f = Fluid::default();
        for &i in &[0.0, 0.4, 0.9] {
            let input = LawInput { fluid: &f, control: i };
            for &(q, dp) in &[(1e-3, 1e6), (2.7e-3, 3e5), (0.0, 1e4)] {
                let a = law.eval(q, dp, &input);
                let b = law.eval(-q, -dp, &input);
                assert!((a.residual + b.residual).abs() < 1e-15);
            }
            let mut prev = f64::NEG_INFINITY;
            for k in -250..=250 {
                let q = k as f64 * LPM;
                let dp = pressure_drop_at(&law, q, &input, 1e9).unwrap();
                assert!(dp > prev, "{i} {k}");
                prev = dp;
            }
            for &q in &[-10.0, 10.0] {
                for &dp in &[-1e9, 0.0, 1e9] {
                    let e = law.eval(q, dp, &input);
                    assert!(e.residual.is_finite() && e.d_dq.is_finite() && e.d_ddp.is_finite());
                }
            }
        }
    }

    /// Table 4.2: the type-2 valve's opening at 400 and 600 mA under slow and fast flow
    /// variation, recovered by eq. 4.3 from the law at the lowest flow (where the flow opens
    /// nothing), with the shipped bench-identified type-2 valve and the fast rates the GINAF
    /// circuit gives it.
    #[test]
    fn table_4_2_fast_and_slow_openings_of_the_type_2_valve() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let c = crate::model::load_component(&root.join("components/nc2.yaml")).unwrap();
        let f = Fluid::default();
        let q = 50.0 * LPM; // the bench's lowest flow: table 4.1 opens nothing there
        let rate = |law: &NcValve, ma: f64| {
            let input = LawInput { fluid: &f, control: ma * 1e-3 };
            let dp = pressure_drop_at(law, q, &input, 1e9).unwrap();
            q * (f.density / (2.0 * dp)).sqrt() / 0.65 / law.max_area
        };
        // the bench file has only steady (slow) tests: it opens as table 4.2's slow column
        let slow = from_params(&c.params).unwrap();
        let (s4, s6) = (rate(&slow, 400.0), rate(&slow, 600.0));
        assert!((s4 - 0.92).abs() < 0.04 && (s6 - 1.0).abs() < 0.02, "slow {s4} {s6}");
        // the GINAF manifold's nc2 member: table 4.2's fast column
        let mut p = c.params.clone();
        let fast_table = Table::new(vec![(0.4, 0.059), (0.6, 0.12)]).unwrap();
        p.set("opening_vs_current_fast", ParamValue::Table(fast_table));
        let fast = from_params(&p).unwrap();
        let (f4, f6) = (rate(&fast, 400.0), rate(&fast, 600.0));
        assert!((f4 - 0.059).abs() < 0.002 && (f6 - 0.12).abs() < 0.003, "fast {f4} {f6}");
        // at 100 L/min the flow opens the rest (table 4.1: 100 %), whichever table
        let input = LawInput { fluid: &f, control: 0.4 };
        let (xf, _) = fast.opening(0.4, 100.0 * LPM);
        let (xs, _) = slow.opening(0.4, 100.0 * LPM);
        assert!(xf > 0.95 && xs > 0.95, "{xf} {xs}");
        // the fast valve is far more restrictive at the bench's lowest flow: (0.947/0.059)^2
        let dpf = pressure_drop_at(&fast, q, &input, 1e9).unwrap();
        let dps = pressure_drop_at(&slow, q, &input, 1e9).unwrap();
        assert!(dpf > 100.0 * dps, "{dpf} {dps}");
        // choosing the slow variation explicitly restores the bench's table
        p.set("fast_flow_opening", ParamValue::Bool(false));
        assert_eq!(from_params(&p).unwrap(), slow);
        // the fast table is checked like the slow one
        p.set("opening_vs_current_fast", ParamValue::Table(Table::new(vec![(0.4, 0.059), (0.6, 1.2)]).unwrap()));
        assert_eq!(from_params(&p).unwrap_err().param, "opening_vs_current_fast");
    }
}
