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

pub mod orifice;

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
    /// Control input of the branch: a valve's solenoid current in A (0 when it has none),
    /// or a pump's commanded flow in m^3/s.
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

/// The pressure-flow law of a branch.
pub trait BranchLaw: std::fmt::Debug + Send + Sync {
    /// The kind's name as written in files (`orifice`, `nc_valve`, ...).
    fn kind(&self) -> &'static str;

    /// Residual and partial derivatives at flow `q` (m^3/s) and drop `dp` (Pa).
    fn eval(&self, q: f64, dp: f64, input: &LawInput) -> LawEval;

    /// The control input this law uses when none is set (a valve's current from its file).
    fn default_control(&self) -> f64 {
        0.0
    }

    /// Whether this law reads a solenoid current (so `--set NAME.current=...` applies).
    fn has_current(&self) -> bool {
        false
    }
}

/// Pressure drop `dp` that satisfies `law` at flow `q`, by a safeguarded scalar Newton
/// (bisection fallback) on `r(q, dp) = 0`. Used by bench replay and characteristics; `None`
/// if no root is found within +-`dp_max`.
pub fn pressure_drop_at(law: &dyn BranchLaw, q: f64, input: &LawInput, dp_max: f64) -> Option<f64> {
    let f = |dp: f64| law.eval(q, dp, input);
    let (mut lo, mut hi) = (-dp_max, dp_max);
    let (flo, fhi) = (f(lo).residual, f(hi).residual);
    if !(flo.is_finite() && fhi.is_finite()) || flo.signum() == fhi.signum() {
        return None;
    }
    let increasing_in_dp = fhi < flo; // r = q - Q(dp): r falls as dp rises
    let mut dp = 0.0;
    for _ in 0..200 {
        let e = f(dp);
        if e.residual == 0.0 {
            return Some(dp);
        }
        // keep the bracket
        let r_pos = (e.residual > 0.0) == increasing_in_dp;
        if r_pos {
            lo = dp;
        } else {
            hi = dp;
        }
        let newton = if e.d_ddp != 0.0 { dp - e.residual / e.d_ddp } else { f64::NAN };
        let next = if newton.is_finite() && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - dp).abs() <= 1e-12 * (1.0 + dp.abs()) || (hi - lo) <= 1e-12 * (1.0 + dp.abs()) {
            return Some(next);
        }
        dp = next;
    }
    Some(dp)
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
    pub const fn quantity(name: &'static str, dim: Dim, unit: &'static str, default: ParamDefault, doc: &'static str) -> Self {
        ParamSpec { name, ty: ParamType::Quantity(dim), default, bounds: (f64::NEG_INFINITY, f64::INFINITY), unit, doc }
    }
    /// A quantity that must be strictly positive (areas, lengths, volumes).
    pub const fn positive(name: &'static str, dim: Dim, unit: &'static str, default: ParamDefault, doc: &'static str) -> Self {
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
        ParamSpec { name, ty: ParamType::Table { x, y, x_name, y_name }, default, bounds: (f64::NEG_INFINITY, f64::INFINITY), unit, doc }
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
pub static KINDS: &[&KindSpec] = &[&orifice::KIND];

/// Find a kind by its file name.
pub fn kind(name: &str) -> Option<&'static KindSpec> {
    KINDS.iter().copied().find(|k| k.name == name)
}
