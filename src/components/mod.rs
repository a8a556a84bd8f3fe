//! Branch laws: the pressure-flow relation of every hydraulic part, one file per kind.
//!
//! **Owns:** each component kind's equations, their analytic derivatives, its parameters
//! (name, dimension, default, meaning) and its assumptions, documented in the style of a
//! Simscape or Modelica component page.
//! **Must not:** know the graph. A law sees the flow through it, the pressure drop across it,
//! the fluid, and its control input (a valve current); nothing about its neighbours.
//!
//! # The one trait
//! Every branch is written as an implicit law `r(q, dp) = 0` in flow units (m^3/s), with
//! `q` the volume flow from the branch's `from` node to its `to` node and
//! `dp = p_from - p_to`. The flow form is used because valves close: an orifice whose area
//! goes to zero has `q = 0` as a perfectly regular residual, where a pressure form
//! `dp = f(q)` would blow up. Laws whose area depends on the flow through them (the
//! normally-closed valves, table 4.1 of the thesis) are implicit in `q`, which this form
//! takes without special cases.
//!
//! # Adding a kind
//! Write one file with a struct implementing [`BranchLaw`] and a `pub const KIND: KindSpec`
//! declaring its parameters, and list it in [`KINDS`]. The YAML reader, the validator, the JSON
//! schema and the format documentation all read the declaration, so nothing else changes.

pub mod flow_law;
pub mod table;

pub mod check_valve;
pub mod hose;
pub mod loss;
pub mod nc_valve;
pub mod orifice;
pub mod outfall;
pub mod pump;
pub mod relief_valve;
pub mod smooth;

use crate::units::Dim;
pub use table::Table;

/// Properties of the working fluid, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Density, kg/m^3 (default 860, ISO VG 32 mineral oil at 40 degC).
    pub density: f64,
    /// Kinematic viscosity, m^2/s (default 32 cSt).
    pub kinematic_viscosity: f64,
    /// Bulk modulus, Pa (default 1.5 GPa); used only by compliant nodes.
    pub bulk_modulus: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid { density: 860.0, kinematic_viscosity: 32e-6, bulk_modulus: 1.5e9 }
    }
}

/// What a law may read besides its own flow and pressure drop.
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a> {
    pub fluid: &'a Fluid,
    /// Control input of the branch: a valve's solenoid current in A (0 when it has none).
    pub control: f64,
}

/// A law's residual and its two partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LawEval {
    /// `r(q, dp)` in m^3/s; zero when the law holds.
    pub residual: f64,
    /// `dr/dq`, dimensionless.
    pub d_dq: f64,
    /// `dr/d(dp)`, m^3/(s Pa).
    pub d_ddp: f64,
}

/// A half-plane of (drop, state) where a law with one state is linear
/// ([`BranchLaw::linear_region`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearRegion {
    pub dp_weight: f64,
    pub state_weight: f64,
    /// Pa.
    pub below: f64,
}

impl LinearRegion {
    /// Whether `(dp, x)` lies inside.
    #[inline]
    pub fn contains(&self, dp: f64, x: f64) -> bool {
        self.dp_weight * dp + self.state_weight * x < self.below
    }
}

/// The pressure-flow law of a branch.
pub trait BranchLaw: std::fmt::Debug + Send + Sync {
    /// The kind's name as written in files (`orifice`, `nc_valve`, ...).
    fn kind(&self) -> &'static str;

    /// Residual and partial derivatives at flow `q` (m^3/s) and drop `dp` (Pa).
    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval;

    /// [`BranchLaw::eval`], and for a law in explicit pressure form (`r = 0` exactly at a
    /// drop `dp(q)` given by the flow, as a hose's) that drop and its slope `d dp/dq` (Pa,
    /// Pa s/m^3), from the same pass. The gradient method linearises such a law at its own
    /// drop (EPANET's head loss and its slope at the flow) without a second evaluation.
    /// Default: `None` for the drop.
    fn eval_and_drop(&self, q: f64, dp: f64, input: &LawInput) -> (LawEval, Option<(f64, f64)>) {
        (self.eval(q, dp, input), None)
    }

    /// The control input this law uses when none is set (a valve's current from its file).
    fn default_control(&self) -> f64 {
        0.0
    }

    /// Whether this law reads a solenoid current (so `--set NAME.current=...` applies).
    fn has_current(&self) -> bool {
        false
    }

    // ---- internal states (time simulation); a law without states keeps the defaults ----

    /// Number of internal states of this law (a relief valve's overshoot lag: 1). Static
    /// solves never see them: they use [`BranchLaw::eval`], the law at equilibrium.
    fn states(&self) -> usize {
        0
    }

    /// The law with its states `x` (length [`BranchLaw::states`]) held as inputs: residual,
    /// `q` and `dp` partials, and `dr/dx_i` written to `d_dstate` (same length as `x`).
    fn eval_with_states(&self, q: f64, dp: f64, input: &LawInput, x: &[f64], d_dstate: &mut [f64]) -> LawEval {
        d_dstate.iter_mut().for_each(|d| *d = 0.0);
        let _ = x;
        self.eval(q, dp, input)
    }

    /// Time derivative of the states, `dx/dt = f(q, dp, x)`, written to `dx`.
    fn state_rhs(&self, q: f64, dp: f64, input: &LawInput, x: &[f64], dx: &mut [f64]) {
        let _ = (q, dp, input, x);
        dx.iter_mut().for_each(|d| *d = 0.0);
    }

    /// Where the law is linear in its drop and its one state together, as a half-plane
    /// `dp_weight dp + state_weight x < below` (a relief valve below its crack pressure passes
    /// only its laminar leakage), for the control in `input`. Where that holds at a table's
    /// corners and at the point looked up, the table's linearisation in the state is exact
    /// ([`crate::network::tabulated`]). The default, `None`, makes the table check the law's
    /// residual instead.
    fn linear_region(&self, input: &LawInput) -> Option<LinearRegion> {
        let _ = input;
        None
    }

    /// States at equilibrium with flow `q` and drop `dp` (so that `state_rhs` is zero and
    /// `eval_with_states` equals `eval`), written to `x`.
    fn state_equilibrium(&self, q: f64, dp: f64, input: &LawInput, x: &mut [f64]) {
        let _ = (q, dp, input);
        x.iter_mut().for_each(|v| *v = 0.0);
    }
}

/// The drop that satisfies `law` at flow `q`: a safeguarded Newton iteration on the
/// residual in `dp`, bracketed in `+-dp_max`, that bisects whenever the bracket has not halved
/// over three steps (so it cannot cycle on laws with an inflection, such as an orifice whose
/// opening depends on the drop). `None` if there is no root in the bracket.
pub fn pressure_drop_at(law: &dyn BranchLaw, q: f64, input: &LawInput, dp_max: f64) -> Option<f64> {
    pressure_drop_near(law, q, input, 0.0, dp_max)
}

/// [`pressure_drop_at`] starting from `guess`.
pub fn pressure_drop_near(law: &dyn BranchLaw, q: f64, input: &LawInput, guess: f64, dp_max: f64) -> Option<f64> {
    let (mut lo, mut hi) = (-dp_max, dp_max);
    let (rlo, rhi) = (law.eval(q, lo, input).residual, law.eval(q, hi, input).residual);
    if !(rlo.is_finite() && rhi.is_finite()) {
        return None;
    }
    if rlo == 0.0 {
        return Some(lo);
    }
    if rhi == 0.0 {
        return Some(hi);
    }
    if rlo.signum() == rhi.signum() {
        return None;
    }
    // orient so that g(lo) > 0 > g(hi)
    let sign = if rlo > 0.0 { 1.0 } else { -1.0 };
    let mut x = if guess.is_finite() { guess.clamp(lo, hi) } else { 0.0 };
    let mut width_mark = hi - lo;
    for it in 0..400 {
        let e = law.eval(q, x, input);
        let g = sign * e.residual;
        let dg = sign * e.d_ddp;
        if g == 0.0 {
            return Some(x);
        }
        if !g.is_finite() {
            x = 0.5 * (lo + hi);
            continue;
        }
        if g > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let width = hi - lo;
        let tol = 1e-7 + 1e-13 * x.abs();
        if width <= tol {
            return Some(x);
        }
        let newton = if dg != 0.0 && dg.is_finite() { x - g / dg } else { f64::NAN };
        let stalled = it % 3 == 2 && width > 0.5 * width_mark;
        if it % 3 == 2 {
            width_mark = width;
        }
        let next = if newton > lo && newton < hi && !stalled { newton } else { 0.5 * (lo + hi) };
        if (next - x).abs() <= 0.25 * tol {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

/// The type of one parameter of a component kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamType {
    /// A number with a unit of this dimension.
    Quantity(Dim),
    /// A lookup table of `[x, y]` pairs with these dimensions, linear interpolation, clamped.
    Table { x: Dim, y: Dim, x_name: &'static str, y_name: &'static str },
    /// `true` or `false`.
    Bool,
}

/// Default of a parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamDefault {
    /// Must be given.
    Required,
    /// SI value used when absent.
    Value(f64),
    Bool(bool),
    /// May be absent, and absence means something (documented in `doc`).
    Optional,
}

/// Declaration of one parameter: what the reader checks, the schema lists and the docs print.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub ty: ParamType,
    pub default: ParamDefault,
    /// Lower and upper physical bounds (SI), inclusive; checked by the validator.
    pub bounds: (f64, f64),
    /// Unit used in documentation and tables (`bar`, `mm^2`).
    pub unit: &'static str,
    pub doc: &'static str,
}

impl ParamSpec {
    pub const fn quantity(
        name: &'static str,
        dim: Dim,
        unit: &'static str,
        default: ParamDefault,
        doc: &'static str,
    ) -> Self {
        ParamSpec { name, ty: ParamType::Quantity(dim), default, bounds: (f64::NEG_INFINITY, f64::INFINITY), unit, doc }
    }
    /// A quantity that must be strictly positive (areas, lengths, volumes).
    pub const fn positive(
        name: &'static str,
        dim: Dim,
        unit: &'static str,
        default: ParamDefault,
        doc: &'static str,
    ) -> Self {
        ParamSpec { name, ty: ParamType::Quantity(dim), default, bounds: (f64::MIN_POSITIVE, f64::INFINITY), unit, doc }
    }
    pub const fn bounded(mut self, lo: f64, hi: f64) -> Self {
        self.bounds = (lo, hi);
        self
    }
    pub const fn table(
        name: &'static str,
        x: Dim,
        x_name: &'static str,
        y: Dim,
        y_name: &'static str,
        unit: &'static str,
        default: ParamDefault,
        doc: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            ty: ParamType::Table { x, y, x_name, y_name },
            default,
            bounds: (f64::NEG_INFINITY, f64::INFINITY),
            unit,
            doc,
        }
    }
    pub const fn flag(name: &'static str, default: bool, doc: &'static str) -> Self {
        ParamSpec { name, ty: ParamType::Bool, default: ParamDefault::Bool(default), bounds: (0.0, 1.0), unit: "", doc }
    }
}

/// A parameter value after reading and unit conversion.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Number(f64),
    Table(Table),
    Bool(bool),
}

/// The checked parameters handed to a kind's constructor: every `Required` one is present,
/// every `Value` default filled in, every number in SI and within its bounds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub values: Vec<(&'static str, ParamValue)>,
}

impl Params {
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
    /// A number; `NaN` if absent (only possible for `Optional` parameters).
    pub fn num(&self, name: &str) -> f64 {
        match self.get(name) {
            Some(ParamValue::Number(v)) => *v,
            _ => f64::NAN,
        }
    }
    pub fn opt_num(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            Some(ParamValue::Number(v)) => Some(*v),
            _ => None,
        }
    }
    pub fn table(&self, name: &str) -> Option<&Table> {
        match self.get(name) {
            Some(ParamValue::Table(t)) => Some(t),
            _ => None,
        }
    }
    pub fn flag(&self, name: &str) -> bool {
        matches!(self.get(name), Some(ParamValue::Bool(true)))
    }
    pub fn set(&mut self, name: &'static str, v: ParamValue) {
        if let Some(slot) = self.values.iter_mut().find(|(n, _)| *n == name) {
            slot.1 = v;
        } else {
            self.values.push((name, v));
        }
    }
}

/// A constructor's complaint about a combination of parameters (each one alone was valid).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter to point at.
    pub param: &'static str,
    pub message: String,
    pub help: String,
}

/// The declaration of a component kind.
pub struct KindSpec {
    pub name: &'static str,
    /// One line for listings and the schema.
    pub summary: &'static str,
    /// Thesis section or equation the law comes from.
    pub reference: &'static str,
    pub params: &'static [ParamSpec],
    pub build: fn(&Params) -> Result<Box<dyn BranchLaw>, ParamError>,
}

impl std::fmt::Debug for KindSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KindSpec").field("name", &self.name).finish()
    }
}

/// Every branch kind the file format offers.
pub static KINDS: &[&KindSpec] = &[
    &orifice::KIND,
    &loss::KIND,
    &loss::ELBOW,
    &loss::FITTING,
    &loss::CONNECTOR,
    &hose::KIND,
    &check_valve::KIND,
    &nc_valve::KIND,
    &relief_valve::KIND,
    &pump::KIND,
    &pump::LEAK,
    &outfall::KIND,
];

/// Find a kind by its file name.
pub fn kind(name: &str) -> Option<&'static KindSpec> {
    KINDS.iter().copied().find(|k| k.name == name)
}
