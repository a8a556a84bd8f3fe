//! # Pressure-relief valve (`kind: relief_valve`, valve types 4 and 5)
//!
//! The proportional pressure-relief valves of the damper manifold (thesis section 4.3): the
//! current sets a crack pressure and a nominal opening; above the crack pressure the valve
//! opens with the fourth root of the excess pressure (eq. 4.4, figure 4.11); the flow opens
//! it further by a fixed factor (table 4.3); and under a fast rise of flow the drop
//! overshoots and decays back (figure 4.15), modelled as a transfer function superimposed
//! on the quasi-static loss (the lower half of figure 4.12).
//!
//! ## Quasi-static equation
//! ```text
//! u   = (dp - p_crack(I)) / dp_full
//! R   = u^(1/4), 0 below crack, 1 above dp_full            (eq. 4.4, smoothed, below)
//! x   = min(1, rho_I(I) R (1 + e(|q|)))                    (figures 4.10, 4.12; table 4.3)
//! q   = Cd x a_max sqrt(2/rho) dp / (dp^2 + dp_cr^2)^(1/4)  +  G_leak dp        (eq. 4.2)
//! ```
//! `p_crack(I)` is the table `crack_pressure_vs_current` (figure 4.9), `rho_I(I)` the
//! nominal opening rate `opening_vs_current` (figure 4.10), `e(q)` the extra opening by
//! flow `extra_opening_vs_flow` (table 4.3, a fixed factor on the current's area, not a
//! share of the remaining area as in the NC valves). The fourth root is smoothed at the
//! crack point (`u^2/(u^7 + 1e-28)^(1/4)`: zero value and slope at crack, so C1) and blends
//! into full opening over a C1 band ([`super::smooth::quarter_root_opening`]). Below crack
//! only the small laminar leakage `G_leak` passes, which keeps `dr/d(dp)` nonzero so that a
//! closed relief valve is still a regular branch. For a given flow the residual is strictly
//! decreasing in `dp`, so the drop is unique. The valve relieves in its forward direction
//! only: for `dp < 0` it is closed (leakage only), so the law is not odd.
//!
//! ## Dynamic overshoot (figure 4.15)
//! The pressure behind the valve piston lags the pressure in front of it and catches up
//! through the leak passage (section 4.3). With `p_s` the quasi-static drop above and `x`
//! that lagging pressure,
//! ```text
//! tau dx/dt = p_s - x,        dp = p_s + K (p_s - x)
//! ```
//! i.e. the transfer function `dp/p_s = 1 + K tau s / (tau s + 1)`: a fast rise of the
//! quasi-static drop `p_s` (the valve cracking open as flow arrives) adds up to `K p_s` to
//! the drop, which decays with the time constant `tau`. In a static solve the state is at
//! equilibrium (`x = p_s`) and the overshoot is zero: the [`BranchLaw`] implementation is
//! the quasi-static law. A time integrator uses the state API on [`ReliefValve`]
//! ([`ReliefValve::overshoot_states`], [`ReliefValve::eval_dynamic`],
//! [`ReliefValve::overshoot_rhs`], [`ReliefValve::overshoot_step`]). In terms of the branch
//! drop `dp` (the network's unknown), `p_s = (dp + K x)/(1 + K)` and
//! `dx/dt = (dp - x) / ((1 + K) tau)`.
//!
//! ## Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `max_area` | mm^2 | required | largest flow area `a_max` (the cap) |
//! | `crack_pressure_vs_current` | [mA, bar] | required | crack pressure against current (figure 4.9) |
//! | `opening_vs_current` | [mA, -] | required | nominal opening rate against current (figure 4.10) |
//! | `full_opening_pressure` | bar | 5 | pressure above crack at which the nominal opening is reached (eq. 4.4) |
//! | `extra_opening_vs_flow` | [L/min, -] | none | extra opening as a factor on the nominal area (table 4.3) |
//! | `discharge_coefficient` | - | 0.65 | `Cd` |
//! | `critical_reynolds` | - | 12 | laminar core of the opening (on `a_max`) |
//! | `leak_conductance` | L/min/bar | 0.0006 | laminar leakage below crack `G_leak` |
//! | `overshoot` | - | true | superimpose the dynamic overshoot (figure 4.15) |
//! | `overshoot_gain` | - | 0.5 | `K`: peak overshoot as a share of the quasi-static drop |
//! | `overshoot_time_constant` | s | 0.3 | `tau` of the decay |
//! | `current` | mA | 0 | solenoid current used when the circuit sets none |
//!
//! ## Assumptions
//! Quasi-static poppet apart from the one lag state; incompressible; constant `Cd`; the
//! overshoot is linear in the quasi-static drop (identified on one flow step, 0 to
//! 100 L/min in 20 ms at 400 mA).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::flow_law::{orifice_flow, transition_pressure, RE_CRITICAL_ORIFICE};
use super::nc_valve::{CONDUCTANCE, DEFAULT_LEAK_CONDUCTANCE};
use super::smooth::{quarter_root_opening, OPENING_STOP_SMOOTHING};
use super::{BranchLaw, KindSpec, LawEval, LawInput, LinearRegion, ParamDefault, ParamError, ParamSpec, Params, Table};
use crate::units::Dim;

/// Smoothing of the fourth root at the crack point, as a share of `full_opening_pressure`.
pub const CRACK_SMOOTHING: f64 = 1e-4;

/// A proportional pressure-relief valve.
#[derive(Clone, Debug, PartialEq)]
pub struct ReliefValve {
    pub max_area: f64,
    pub crack_pressure_vs_current: Table,
    pub opening_vs_current: Table,
    pub full_opening_pressure: f64,
    pub extra_opening_vs_flow: Option<Table>,
    pub discharge_coefficient: f64,
    pub critical_reynolds: f64,
    pub leak_conductance: f64,
    pub overshoot: bool,
    pub overshoot_gain: f64,
    pub overshoot_time_constant: f64,
    pub current: f64,
}

/// The residual of the dynamic law and its derivative with respect to the overshoot state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DynamicEval {
    /// `r(q, dp, x)` with its `q` and `dp` partials.
    pub law: LawEval,
    /// `dr/dx`, m^3/(s Pa).
    pub d_dstate: f64,
}

impl ReliefValve {
    /// Crack pressure at a current, Pa.
    pub fn crack_pressure(&self, current: f64) -> f64 {
        self.crack_pressure_vs_current.value(current)
    }

    /// Opening rate `x(I, q, dp)` and its partials `dx/dq`, `dx/d(dp)`.
    pub fn opening(&self, current: f64, q: f64, dp: f64) -> (f64, f64, f64) {
        let pc = self.crack_pressure(current);
        let nominal = self.opening_vs_current.value(current);
        let (r, dr_du) =
            quarter_root_opening((dp - pc) / self.full_opening_pressure, CRACK_SMOOTHING, OPENING_STOP_SMOOTHING);
        if r == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (e, de) = match &self.extra_opening_vs_flow {
            Some(t) => t.eval(q.abs()),
            None => (0.0, 0.0),
        };
        let x = nominal * r * (1.0 + e);
        if x >= 1.0 {
            return (1.0, 0.0, 0.0);
        }
        (x, nominal * r * de * q.signum(), nominal * (1.0 + e) * dr_du / self.full_opening_pressure)
    }

    /// The quasi-static law (what [`BranchLaw::eval`] returns).
    pub fn eval_static(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        let cd = self.discharge_coefficient;
        let (x, dx_dq, dx_ddp) = self.opening(input.control, q, dp);
        let dp_cr = transition_pressure(self.max_area, cd, input.fluid, self.critical_reynolds);
        let cda_max = cd * self.max_area;
        let (qo, dqo_ddp, dqo_dcda) = orifice_flow(cda_max * x, dp, dp_cr, input.fluid.density);
        LawEval {
            residual: q - qo - self.leak_conductance * dp,
            d_dq: 1.0 - dqo_dcda * cda_max * dx_dq,
            d_ddp: -dqo_ddp - dqo_dcda * cda_max * dx_ddp - self.leak_conductance,
        }
    }

    // ---- overshoot dynamics: the API for the bench replay and the time integrator ----

    /// Number of overshoot states: 1 (the lagging pressure behind the piston, Pa) when
    /// `overshoot` is on, else 0.
    pub fn overshoot_states(&self) -> usize {
        usize::from(self.overshoot)
    }

    /// Set `state` to the equilibrium with a quasi-static drop `p_static` (no overshoot):
    /// `x = p_static`. At rest (no flow) that is the drop across the closed valve.
    pub fn overshoot_equilibrium(&self, p_static: f64, state: &mut [f64]) {
        if let Some(x) = state.first_mut() {
            *x = p_static;
        }
    }

    /// The overshoot `K (p_s - x)` added to a quasi-static drop `p_s`, Pa (0 when off).
    pub fn overshoot_pressure(&self, p_static: f64, state: &[f64]) -> f64 {
        match (self.overshoot, state.first()) {
            (true, Some(x)) => self.overshoot_gain * (p_static - x),
            _ => 0.0,
        }
    }

    /// `dx/dt = (p_s - x) / tau` for a known quasi-static drop `p_s` (the bench, where the
    /// flow is imposed and `p_s` follows from the quasi-static law alone).
    pub fn overshoot_rhs(&self, p_static: f64, state: &[f64], dstate: &mut [f64]) {
        if let (true, Some(x), Some(d)) = (self.overshoot, state.first(), dstate.first_mut()) {
            *d = (p_static - x) / self.overshoot_time_constant;
        }
    }

    /// Advance the state by `dt` with `p_s` held (exact for a piecewise-constant `p_s`):
    /// `x += (1 - exp(-dt/tau)) (p_s - x)`.
    pub fn overshoot_step(&self, dt: f64, p_static: f64, state: &mut [f64]) {
        if let (true, Some(x)) = (self.overshoot, state.first_mut()) {
            let a = -(-dt.max(0.0) / self.overshoot_time_constant).exp_m1();
            *x += a * (p_static - *x);
        }
    }

    /// The branch law with the overshoot state `x`, in terms of the total drop `dp` as a
    /// network sees it: the valve's orifice carries `p_s = (dp + K x)/(1 + K)` and
    /// `r = r_static(q, p_s)`. Returns the residual with its `q`, `dp` and `x` partials.
    /// With `overshoot` off (or no state) this is the quasi-static law.
    pub fn eval_dynamic(&self, q: f64, dp: f64, input: &LawInput, state: &[f64]) -> DynamicEval {
        match (self.overshoot, state.first()) {
            (true, Some(&x)) => {
                let k = self.overshoot_gain;
                let ps = (dp + k * x) / (1.0 + k);
                let e = self.eval_static(q, ps, input);
                DynamicEval {
                    law: LawEval { residual: e.residual, d_dq: e.d_dq, d_ddp: e.d_ddp / (1.0 + k) },
                    d_dstate: e.d_ddp * k / (1.0 + k),
                }
            }
            _ => DynamicEval { law: self.eval_static(q, dp, input), d_dstate: 0.0 },
        }
    }

    /// `dx/dt` in terms of the total drop: `(dp - x) / ((1 + K) tau)`, with its partials
    /// `(d/d(dp), d/dx)` returned. Writes nothing when `overshoot` is off.
    pub fn overshoot_rhs_total(&self, dp: f64, state: &[f64], dstate: &mut [f64]) -> (f64, f64) {
        if let (true, Some(x), Some(d)) = (self.overshoot, state.first(), dstate.first_mut()) {
            let c = 1.0 / ((1.0 + self.overshoot_gain) * self.overshoot_time_constant);
            *d = c * (dp - x);
            return (c, -c);
        }
        (0.0, 0.0)
    }
}

impl BranchLaw for ReliefValve {
    fn kind(&self) -> &'static str {
        "relief_valve"
    }

    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval {
        self.eval_static(q, dp, input)
    }

    fn default_control(&self) -> f64 {
        self.current
    }

    fn has_current(&self) -> bool {
        true
    }

    fn states(&self) -> usize {
        self.overshoot_states()
    }

    fn eval_with_states(&self, q: f64, dp: f64, input: &LawInput, x: &[f64], d_dstate: &mut [f64]) -> LawEval {
        let e = self.eval_dynamic(q, dp, input, x);
        if let Some(d) = d_dstate.first_mut() {
            *d = e.d_dstate;
        }
        e.law
    }

    fn state_rhs(&self, _q: f64, dp: f64, _input: &LawInput, x: &[f64], dx: &mut [f64]) {
        self.overshoot_rhs_total(dp, x, dx);
    }

    fn linear_region(&self, input: &LawInput) -> Option<LinearRegion> {
        // closed (p_s below crack): q = G_leak p_s, linear in dp and x
        let k = if self.overshoot { self.overshoot_gain } else { 0.0 };
        Some(LinearRegion {
            dp_weight: 1.0 / (1.0 + k),
            state_weight: k / (1.0 + k),
            below: self.crack_pressure(input.control),
        })
    }

    fn state_equilibrium(&self, _q: f64, dp: f64, _input: &LawInput, x: &mut [f64]) {
        // at equilibrium x = p_s = dp (no overshoot)
        self.overshoot_equilibrium(dp, x);
    }
}

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::positive(
        "max_area",
        Dim::AREA,
        "mm^2",
        ParamDefault::Required,
        "largest flow area (the cap of the opening)",
    ),
    ParamSpec::table(
        "crack_pressure_vs_current",
        Dim::CURRENT,
        "current",
        Dim::PRESSURE,
        "crack pressure",
        "mA, bar",
        ParamDefault::Required,
        "pressure drop at which the valve starts to open, against current (figure 4.9)",
    ),
    ParamSpec::table(
        "opening_vs_current",
        Dim::CURRENT,
        "current",
        Dim::DIMENSIONLESS,
        "opening rate",
        "mA, -",
        ParamDefault::Required,
        "nominal opening rate a/a_max against current (figure 4.10)",
    ),
    ParamSpec::positive(
        "full_opening_pressure",
        Dim::PRESSURE,
        "bar",
        ParamDefault::Value(5e5),
        "pressure above crack at which the nominal opening is reached (eq. 4.4, figure 4.11)",
    ),
    ParamSpec::table(
        "extra_opening_vs_flow",
        Dim::FLOW,
        "flow",
        Dim::DIMENSIONLESS,
        "extra opening",
        "L/min, -",
        ParamDefault::Optional,
        "extra opening by flow as a factor on the nominal area (table 4.3); absent: none",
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
        "laminar leakage below crack",
    )
    .bounded(0.0, 1e-6),
    ParamSpec::flag("overshoot", true, "superimpose the dynamic overshoot of figure 4.15 (time simulation only)"),
    ParamSpec::quantity(
        "overshoot_gain",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(0.5),
        "peak overshoot as a share of the quasi-static drop",
    )
    .bounded(0.0, 10.0),
    ParamSpec::positive(
        "overshoot_time_constant",
        Dim::TIME,
        "s",
        ParamDefault::Value(0.3),
        "time constant of the overshoot decay",
    ),
    ParamSpec::quantity(
        "current",
        Dim::CURRENT,
        "mA",
        ParamDefault::Value(0.0),
        "solenoid current used when the circuit sets none",
    )
    .bounded(0.0, 10.0),
];

/// Build from checked parameters.
pub fn from_params(p: &Params) -> Result<ReliefValve, ParamError> {
    let num = |n: &str, d: f64| p.opt_num(n).filter(|v| v.is_finite()).unwrap_or(d);
    let max_area = p.num("max_area");
    if !(max_area > 0.0 && max_area.is_finite()) {
        return Err(ParamError {
            param: "max_area",
            message: "`max_area` must be positive".into(),
            help: "give e.g. `max_area: 300 mm^2`".into(),
        });
    }
    let table = |n: &'static str| {
        p.table(n).cloned().ok_or_else(|| ParamError {
            param: n,
            message: format!("`{n}` is missing"),
            help: format!("add `{n}:` with `- [0 mA, ...]` rows"),
        })
    };
    let crack = table("crack_pressure_vs_current")?;
    if crack.min_y() < 0.0 {
        return Err(ParamError {
            param: "crack_pressure_vs_current",
            message: "a crack pressure is negative".into(),
            help: "crack pressures are at least 0 bar".into(),
        });
    }
    let opening = table("opening_vs_current")?;
    if opening.min_y() < 0.0 || opening.max_y() > 1.0 {
        return Err(ParamError {
            param: "opening_vs_current",
            message: "opening rates must lie between 0 and 1".into(),
            help: "the values are the nominal area as a share of max_area".into(),
        });
    }
    let extra = p.table("extra_opening_vs_flow").cloned();
    if extra.as_ref().is_some_and(|t| t.min_y() < 0.0) {
        return Err(ParamError {
            param: "extra_opening_vs_flow",
            message: "an extra opening is negative".into(),
            help: "use 0 for no extra opening".into(),
        });
    }
    let v = ReliefValve {
        max_area,
        crack_pressure_vs_current: crack,
        opening_vs_current: opening,
        full_opening_pressure: num("full_opening_pressure", 5e5),
        extra_opening_vs_flow: extra,
        discharge_coefficient: num("discharge_coefficient", 0.65),
        critical_reynolds: num("critical_reynolds", RE_CRITICAL_ORIFICE),
        leak_conductance: num("leak_conductance", DEFAULT_LEAK_CONDUCTANCE).max(0.0),
        overshoot: match p.get("overshoot") {
            Some(super::ParamValue::Bool(b)) => *b,
            _ => true,
        },
        overshoot_gain: num("overshoot_gain", 0.5).max(0.0),
        overshoot_time_constant: num("overshoot_time_constant", 0.3),
        current: num("current", 0.0),
    };
    if !(v.full_opening_pressure > 0.0) || !(v.overshoot_time_constant > 0.0) {
        return Err(ParamError {
            param: if v.full_opening_pressure > 0.0 { "overshoot_time_constant" } else { "full_opening_pressure" },
            message: "must be positive".into(),
            help: "give a positive value".into(),
        });
    }
    Ok(v)
}

fn build(p: &Params) -> Result<Box<dyn BranchLaw>, ParamError> {
    Ok(Box::new(from_params(p)?))
}

pub const KIND: KindSpec = KindSpec {
    name: "relief_valve",
    summary: "proportional pressure-relief valve: crack pressure and opening from current, fourth-root opening, flow overshoot",
    reference: "thesis section 4.3, eqs. 4.2 and 4.4, figures 4.9-4.15, table 4.3",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::drop_at;
    use crate::components::smooth::check_partials;
    use crate::components::{Fluid, ParamValue};

    const LPM: f64 = 1e-3 / 60.0;

    fn prv() -> ReliefValve {
        let mut p = Params::default();
        p.set("max_area", ParamValue::Number(300e-6));
        p.set(
            "crack_pressure_vs_current",
            ParamValue::Table(Table::new(vec![(0.0, 0.0), (0.3, 45e5), (0.9, 124e5)]).unwrap()),
        );
        p.set("opening_vs_current", ParamValue::Table(Table::new(vec![(0.0, 0.03), (0.3, 0.3), (0.9, 0.5)]).unwrap()));
        p.set(
            "extra_opening_vs_flow",
            ParamValue::Table(Table::new(vec![(50.0 * LPM, 0.0), (100.0 * LPM, 0.9), (200.0 * LPM, 2.4)]).unwrap()),
        );
        p.set("full_opening_pressure", ParamValue::Number(3e5));
        p.set("overshoot_gain", ParamValue::Number(0.55));
        p.set("overshoot_time_constant", ParamValue::Number(0.3));
        p.set("overshoot", ParamValue::Bool(true));
        from_params(&p).unwrap()
    }

    #[test]
    fn holds_crack_pressure_and_relieves_above_it() {
        let law = prv();
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.4 };
        let pc = law.crack_pressure(0.4);
        let dp = drop_at(&law, 100.0 * LPM, &input).unwrap();
        assert!(dp > pc && dp < pc + 10e5, "{dp} {pc}");
        // no flow: no drop (the leakage is linear through zero)
        assert!(drop_at(&law, 0.0, &input).unwrap().abs() < 1e-3);
        // blocked in reverse
        let r = drop_at(&law, -1e-7, &input).unwrap();
        assert!(r < -0.5e5, "{r}");
    }

    #[test]
    fn derivatives_match_finite_differences_on_a_grid() {
        let law = prv();
        let f = Fluid::default();
        for &i in &[0.0, 0.15, 0.45, 0.9] {
            let input = LawInput { fluid: &f, control: i };
            let pc = law.crack_pressure(i);
            for &q in &[-2e-3, -1e-5, 0.0, 1e-6, 1.2e-3, 2.5e-3, 5e-3] {
                for &dp in &[-3e6, -1.0, 0.0, 1.0, pc - 1e3, pc + 10.0, pc + 1e4, pc + 1e5, pc + 2.9e5, pc + 3.5e5, 2e7]
                {
                    let e = law.eval(q, dp, &input);
                    assert!(e.d_ddp < 0.0);
                    check_partials(&law, q, dp, &input, true);
                }
            }
        }
    }

    #[test]
    fn monotone_in_flow_and_finite() {
        let law = prv();
        let f = Fluid::default();
        for &i in &[0.0, 0.4, 0.9] {
            let input = LawInput { fluid: &f, control: i };
            let mut prev = f64::NEG_INFINITY;
            for k in -20..=250 {
                let q = if k < 0 { k as f64 * 1e-8 } else { k as f64 * LPM };
                let dp = drop_at(&law, q, &input).unwrap();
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

    #[test]
    fn overshoot_is_a_first_order_high_pass_on_the_static_drop() {
        let law = prv();
        let mut x = [0.0];
        assert_eq!(law.overshoot_states(), 1);
        let ps = 60e5;
        // a step of p_s: the overshoot jumps to K p_s and decays with tau
        assert!((law.overshoot_pressure(ps, &x) - 0.55 * ps).abs() < 1e-6);
        let dt = 1e-3;
        for _ in 0..300 {
            law.overshoot_step(dt, ps, &mut x);
        }
        let y = law.overshoot_pressure(ps, &x);
        assert!((y / (0.55 * ps) - (-1.0f64).exp()).abs() < 1e-9, "{}", y / (0.55 * ps));
        let mut d = [0.0];
        law.overshoot_rhs(ps, &x, &mut d);
        assert!((d[0] - (ps - x[0]) / 0.3).abs() < 1e-9);
        // the dynamic law in total-drop form agrees with p_s + K (p_s - x)
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.4 };
        let q = 100.0 * LPM;
        let ps = drop_at(&law, q, &input).unwrap();
        let total = ps + law.overshoot_pressure(ps, &x);
        let e = law.eval_dynamic(q, total, &input, &x);
        assert!((e.law.residual / e.law.d_ddp).abs() < 1e-5, "{:?}", e);
        let h = 0.01;
        let fd = (law.eval_dynamic(q, total, &input, &[x[0] + h]).law.residual
            - law.eval_dynamic(q, total, &input, &[x[0] - h]).law.residual)
            / (2.0 * h);
        assert!((e.d_dstate - fd).abs() <= 1e-4 * fd.abs(), "{} {fd}", e.d_dstate);
        let fdp = (law.eval_dynamic(q, total + h, &input, &x).law.residual
            - law.eval_dynamic(q, total - h, &input, &x).law.residual)
            / (2.0 * h);
        assert!((e.law.d_ddp - fdp).abs() <= 1e-4 * fdp.abs(), "{} {fdp}", e.law.d_ddp);
        // off: no states, static law
        let mut off = law.clone();
        off.overshoot = false;
        assert_eq!(off.overshoot_states(), 0);
        assert_eq!(off.eval_dynamic(q, ps, &input, &[]).law, off.eval(q, ps, &input));
    }
}
