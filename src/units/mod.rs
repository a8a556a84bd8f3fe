//! Physical quantities as they appear in files: `125 bar`, `2.5 L`, `50 L/min`, `12 mm`.
//!
//! **Owns:** the parsing of a number with an optional unit expression into an SI value, and
//! the dimension of every unit it knows.
//! **Must not:** know any component, file format or physics. It turns text into SI numbers and
//! says when a dimension is wrong; what a quantity *means* is decided by the caller.
//!
//! Why a module of its own: a suspension engineer thinks in bar, litres and L/min; the solver
//! thinks in Pa, m^3 and m^3/s. Every conversion happens here, once, at the edge, so no other
//! module ever sees a non-SI number. A bare number is taken as SI by [`parse_as`] (so `0.65`
//! is a dimensionless 0.65 and `0.012` for a length is 12 mm); on the command line
//! ([`value_parser`]) a dimensional quantity must carry its unit.
//!
//! Unit expressions are products and quotients of unit symbols with optional integer powers:
//! `kg/m^3`, `N*s/m`, `m3/s`, `L/min`, `kN/m`, `km/h`. Temperatures with an offset (degC) are
//! not quantities here, on purpose.

use std::fmt;

/// A dimension as integer exponents of mass, length, time, electric current and temperature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub mass: i8,
    pub length: i8,
    pub time: i8,
    pub current: i8,
    pub temperature: i8,
}

impl Dim {
    pub const fn new(mass: i8, length: i8, time: i8, current: i8, temperature: i8) -> Self {
        Dim { mass, length, time, current, temperature }
    }
    pub const DIMENSIONLESS: Dim = Dim::new(0, 0, 0, 0, 0);
    pub const LENGTH: Dim = Dim::new(0, 1, 0, 0, 0);
    pub const AREA: Dim = Dim::new(0, 2, 0, 0, 0);
    pub const VOLUME: Dim = Dim::new(0, 3, 0, 0, 0);
    pub const TIME: Dim = Dim::new(0, 0, 1, 0, 0);
    pub const MASS: Dim = Dim::new(1, 0, 0, 0, 0);
    pub const CURRENT: Dim = Dim::new(0, 0, 0, 1, 0);
    pub const TEMPERATURE: Dim = Dim::new(0, 0, 0, 0, 1);
    pub const PRESSURE: Dim = Dim::new(1, -1, -2, 0, 0);
    pub const FLOW: Dim = Dim::new(0, 3, -1, 0, 0);
    pub const VELOCITY: Dim = Dim::new(0, 1, -1, 0, 0);
    pub const ACCELERATION: Dim = Dim::new(0, 1, -2, 0, 0);
    pub const FORCE: Dim = Dim::new(1, 1, -2, 0, 0);
    pub const DENSITY: Dim = Dim::new(1, -3, 0, 0, 0);
    pub const KINEMATIC_VISCOSITY: Dim = Dim::new(0, 2, -1, 0, 0);
    /// Translational stiffness, N/m.
    pub const STIFFNESS: Dim = Dim::new(1, 0, -2, 0, 0);
    /// Translational damping coefficient, N s/m.
    pub const DAMPING: Dim = Dim::new(1, 0, -1, 0, 0);
    pub const FREQUENCY: Dim = Dim::new(0, 0, -1, 0, 0);
    pub const INERTIA: Dim = Dim::new(1, 2, 0, 0, 0);
    /// Flow per pressure, m^3/(s Pa): a laminar conductance (a leak, `q = G dp`).
    pub const CONDUCTANCE: Dim = Dim::new(-1, 4, 1, 0, 0);

    const fn mul(self, o: Dim) -> Dim {
        Dim::new(
            self.mass + o.mass,
            self.length + o.length,
            self.time + o.time,
            self.current + o.current,
            self.temperature + o.temperature,
        )
    }
    const fn powi(self, p: i8) -> Dim {
        Dim::new(self.mass * p, self.length * p, self.time * p, self.current * p, self.temperature * p)
    }

    /// The word an engineer uses for this dimension, where there is one.
    pub fn name(&self) -> Option<&'static str> {
        NAMED.iter().find(|(d, _, _)| d == self).map(|(_, n, _)| *n)
    }

    /// Units an engineer would write for this dimension, for help messages.
    pub fn example_units(&self) -> &'static str {
        NAMED.iter().find(|(d, _, _)| d == self).map(|(_, _, e)| *e).unwrap_or("SI units")
    }
}

const NAMED: &[(Dim, &str, &str)] = &[
    (Dim::DIMENSIONLESS, "dimensionless", "no unit, e.g. 0.65, or %"),
    (Dim::LENGTH, "length", "mm, cm, m"),
    (Dim::AREA, "area", "mm^2, cm^2, m^2"),
    (Dim::VOLUME, "volume", "L, mL, cm^3, m^3"),
    (Dim::TIME, "time", "ms, s, min"),
    (Dim::MASS, "mass", "g, kg, t"),
    (Dim::CURRENT, "electric current", "mA, A"),
    (Dim::TEMPERATURE, "temperature", "K"),
    (Dim::PRESSURE, "pressure", "bar, kPa, MPa, Pa, psi"),
    (Dim::FLOW, "volume flow", "L/min, m^3/s, cm^3/s"),
    (Dim::VELOCITY, "velocity", "m/s, mm/s, km/h"),
    (Dim::ACCELERATION, "acceleration", "m/s^2, g0"),
    (Dim::FORCE, "force", "N, kN"),
    (Dim::DENSITY, "density", "kg/m^3"),
    (Dim::KINEMATIC_VISCOSITY, "kinematic viscosity", "cSt, mm^2/s, m^2/s"),
    (Dim::STIFFNESS, "stiffness", "N/m, kN/m, N/mm"),
    (Dim::DAMPING, "damping coefficient", "N*s/m, kN*s/m"),
    (Dim::FREQUENCY, "frequency", "Hz, 1/s"),
    (Dim::INERTIA, "moment of inertia", "kg*m^2"),
    (Dim::CONDUCTANCE, "flow per pressure", "L/min/bar, m^3/s/Pa"),
];

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(n) = self.name() {
            return f.write_str(n);
        }
        let mut parts = Vec::new();
        for (e, s) in
            [(self.mass, "kg"), (self.length, "m"), (self.time, "s"), (self.current, "A"), (self.temperature, "K")]
        {
            match e {
                0 => {}
                1 => parts.push(s.to_string()),
                _ => parts.push(format!("{s}^{e}")),
            }
        }
        write!(f, "[{}]", parts.join(" "))
    }
}

/// A parsed value: SI magnitude and its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub dim: Dim,
    /// False for a bare number, which is SI in whatever dimension the field expects.
    pub has_unit: bool,
}

/// What went wrong while reading a quantity; the caller adds the location.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    #[error("`{0}` is not a number with a unit")]
    NotANumber(String),
    #[error("unknown unit `{unit}` in `{text}`")]
    UnknownUnit { unit: String, text: String },
    #[error("`{text}` is a {found}, but a {expected} is expected here")]
    WrongDimension { text: String, found: Dim, expected: Dim },
    #[error("`{0}` is not a finite number")]
    NotFinite(String),
}

impl UnitError {
    /// A sentence telling the user how to fix the value.
    pub fn help(&self) -> String {
        match self {
            UnitError::NotANumber(_) => {
                "write a number followed by an optional unit, e.g. `125 bar` or `2.5 L`".into()
            }
            UnitError::UnknownUnit { .. } => format!(
                "known units include: {}",
                "mm cm m km, mm^2 cm^2 m^2, mL L cm^3 m^3, ms s min h, g kg t, N kN, Pa kPa MPa bar psi, L/min, cSt, mA A, Hz, %, deg"
            ),
            UnitError::WrongDimension { expected, .. } => {
                format!("give a {expected}, e.g. in {}", expected.example_units())
            }
            UnitError::NotFinite(_) => "give a finite number".into(),
        }
    }
}

struct UnitDef {
    sym: &'static str,
    factor: f64,
    dim: Dim,
}

const fn u(sym: &'static str, factor: f64, dim: Dim) -> UnitDef {
    UnitDef { sym, factor, dim }
}

const UNITS: &[UnitDef] = &[
    // length
    u("m", 1.0, Dim::LENGTH),
    u("mm", 1e-3, Dim::LENGTH),
    u("cm", 1e-2, Dim::LENGTH),
    u("dm", 1e-1, Dim::LENGTH),
    u("km", 1e3, Dim::LENGTH),
    u("um", 1e-6, Dim::LENGTH),
    u("in", 0.0254, Dim::LENGTH),
    // volume
    u("L", 1e-3, Dim::VOLUME),
    u("l", 1e-3, Dim::VOLUME),
    u("mL", 1e-6, Dim::VOLUME),
    u("ml", 1e-6, Dim::VOLUME),
    u("cc", 1e-6, Dim::VOLUME),
    // time
    u("s", 1.0, Dim::TIME),
    u("ms", 1e-3, Dim::TIME),
    u("us", 1e-6, Dim::TIME),
    u("min", 60.0, Dim::TIME),
    u("h", 3600.0, Dim::TIME),
    // mass
    u("kg", 1.0, Dim::MASS),
    u("g", 1e-3, Dim::MASS),
    u("t", 1e3, Dim::MASS),
    // force
    u("N", 1.0, Dim::FORCE),
    u("kN", 1e3, Dim::FORCE),
    u("MN", 1e6, Dim::FORCE),
    // pressure
    u("Pa", 1.0, Dim::PRESSURE),
    u("kPa", 1e3, Dim::PRESSURE),
    u("MPa", 1e6, Dim::PRESSURE),
    u("GPa", 1e9, Dim::PRESSURE),
    u("bar", 1e5, Dim::PRESSURE),
    u("mbar", 1e2, Dim::PRESSURE),
    u("psi", 6894.757293168361, Dim::PRESSURE),
    // current
    u("A", 1.0, Dim::CURRENT),
    u("mA", 1e-3, Dim::CURRENT),
    // temperature (absolute only)
    u("K", 1.0, Dim::TEMPERATURE),
    // viscosity
    u("cSt", 1e-6, Dim::KINEMATIC_VISCOSITY),
    u("St", 1e-4, Dim::KINEMATIC_VISCOSITY),
    // frequency
    u("Hz", 1.0, Dim::FREQUENCY),
    // standard gravity as an acceleration unit
    u("g0", 9.80665, Dim::ACCELERATION),
    // dimensionless
    u("%", 1e-2, Dim::DIMENSIONLESS),
    u("rad", 1.0, Dim::DIMENSIONLESS),
    u("deg", std::f64::consts::PI / 180.0, Dim::DIMENSIONLESS),
];

fn lookup(sym: &str) -> Option<(f64, Dim)> {
    UNITS.iter().find(|d| d.sym == sym).map(|d| (d.factor, d.dim))
}

/// Split a symbol with a trailing power (`m3`, `cm^2`, `s^-1`) into symbol and power.
fn symbol_power(term: &str) -> Option<(&str, i8)> {
    if let Some((s, p)) = term.split_once('^') {
        let p: i8 = p.trim().parse().ok()?;
        return Some((s.trim(), p));
    }
    // trailing digits as power, only when the stem is a known unit: m2, m3, cm3, mm2
    let digits = term.chars().rev().take_while(|c| c.is_ascii_digit()).count();
    if digits > 0 && digits < term.len() {
        let (s, p) = term.split_at(term.len() - digits);
        if lookup(s).is_some() {
            return Some((s, p.parse().ok()?));
        }
    }
    Some((term, 1))
}

/// Parse a unit expression such as `kg/m^3`, `N*s/m` or `L/min` into (factor to SI, dim).
pub fn parse_unit(expr: &str, whole: &str) -> Result<(f64, Dim), UnitError> {
    let expr = expr.trim();
    if expr.is_empty() {
        return Ok((1.0, Dim::DIMENSIONLESS));
    }
    let mut factor = 1.0;
    let mut dim = Dim::DIMENSIONLESS;
    let mut sign: i8 = 1;
    let mut rest = expr;
    loop {
        let end = rest.find(['*', '/', '·', ' ']).unwrap_or(rest.len());
        let term = rest[..end].trim();
        if !term.is_empty() {
            if term == "1" {
                // `1/s`
            } else {
                let (sym, p) = symbol_power(term)
                    .ok_or_else(|| UnitError::UnknownUnit { unit: term.to_string(), text: whole.to_string() })?;
                let (f, d) = lookup(sym)
                    .ok_or_else(|| UnitError::UnknownUnit { unit: sym.to_string(), text: whole.to_string() })?;
                let p = p * sign;
                factor *= f.powi(p as i32);
                dim = dim.mul(d.powi(p));
            }
        }
        if end >= rest.len() {
            break;
        }
        let op = rest[end..].chars().next().unwrap_or(' ');
        match op {
            '/' => sign = -1,
            '*' | '·' => {}
            _ => {}
        }
        rest = &rest[end + op.len_utf8()..];
    }
    Ok((factor, dim))
}

/// Parse `125 bar` (or a bare `0.65`) into an SI quantity with its dimension.
pub fn parse_quantity(text: &str) -> Result<Quantity, UnitError> {
    let t = text.trim();
    // longest prefix that parses as a number
    let num_end = t
        .char_indices()
        .take_while(|(_, c)| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
        .map(|(i, c)| i + c.len_utf8())
        .last()
        .unwrap_or(0);
    // back off so that `2e` in `2em` or a trailing exponent marker does not swallow a unit
    let mut end = num_end;
    let value = loop {
        if end == 0 {
            return Err(UnitError::NotANumber(text.to_string()));
        }
        if let Ok(v) = t[..end].parse::<f64>() {
            break v;
        }
        end -= 1;
    };
    if !value.is_finite() {
        return Err(UnitError::NotFinite(text.to_string()));
    }
    let unit = t[end..].trim();
    let (factor, dim) = parse_unit(unit, text)?;
    Ok(Quantity { value: value * factor, dim, has_unit: !unit.is_empty() })
}

/// Parse and check the dimension in one go. A bare number is SI in the expected dimension.
pub fn parse_as(text: &str, expected: Dim) -> Result<f64, UnitError> {
    let q = parse_quantity(text)?;
    if q.has_unit && q.dim != expected {
        return Err(UnitError::WrongDimension { text: text.trim().to_string(), found: q.dim, expected });
    }
    Ok(q.value)
}

/// A quantity given on the command line: its SI value and the text as written (for the
/// messages that quote it, e.g. `--duration 1e6s at --dt 1ms`).
#[derive(Clone, Debug, PartialEq)]
pub struct Given {
    /// The value in SI units.
    pub si: f64,
    /// The text as given, trimmed.
    pub text: String,
}

impl Given {
    /// A value with the text it is shown as (a default: `Given::new(2e-3, "2 ms")`).
    pub fn new(si: f64, text: &str) -> Self {
        Given { si, text: text.to_string() }
    }
}

/// Read a command-line quantity of dimension `expected`: [`parse_as`], except that a bare
/// number is refused unless the quantity is dimensionless (on the command line a unit is
/// required, as in circuit files: `--speed 77` is neither 77 m/s nor 77 km/h by guess). The
/// error is the message with its [`UnitError::help`], `"{error}; {help}"`.
pub fn parse_given(text: &str, expected: Dim) -> Result<Given, String> {
    let q = parse_quantity(text).map_err(|e| format!("{e}; {}", e.help()))?;
    if !q.has_unit && expected != Dim::DIMENSIONLESS {
        return Err(format!(
            "`{}` has no unit (a bare number is refused here); give a {expected}, e.g. in {}",
            text.trim(),
            expected.example_units()
        ));
    }
    let si = parse_as(text, expected).map_err(|e| format!("{e}; {}", e.help()))?;
    Ok(Given { si, text: text.trim().to_string() })
}

/// A clap value parser for quantities of dimension `dim` ([`parse_given`]):
/// `#[arg(long, value_parser = units::value_parser(Dim::VELOCITY))] speed: Option<Given>`.
/// clap prints the error as `invalid value '3bar' for '--speed <SPEED>': {error}; {help}`.
pub fn value_parser(dim: Dim) -> impl Fn(&str) -> Result<Given, String> + Clone + Send + Sync + 'static {
    move |text: &str| parse_given(text, dim)
}

/// How quantities are written on the command line, for `--help`.
pub const COMMAND_LINE_HELP: &str = "Quantities take their unit, with or without a space: `125 bar` (or `125bar`), `2.5 L`, `50 L/min`, `12 mm`, `77 km/h`, `6 s`, `2 ms`, `400 mA`, `2952 kg`, `20 kN*s/m`; SI inside. A bare number is refused where a unit is required (`--speed 77`: write `77km/h` or `21.4m/s`), and so is a value of the wrong dimension (`--speed 3bar`).";

/// Convert an SI value to a display unit (`bar`, `L/min`); panics never: unknown units give SI.
pub fn to_unit(si: f64, unit: &str) -> f64 {
    match parse_unit(unit, unit) {
        Ok((f, _)) => si / f,
        Err(_) => si,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-30)
    }

    #[test]
    fn engineering_values_convert_to_si() {
        assert!(close(parse_as("125 bar", Dim::PRESSURE).unwrap(), 125e5));
        assert!(close(parse_as("2.5 L", Dim::VOLUME).unwrap(), 2.5e-3));
        assert!(close(parse_as("50 L/min", Dim::FLOW).unwrap(), 50e-3 / 60.0));
        assert!(close(parse_as("12 mm", Dim::LENGTH).unwrap(), 0.012));
        assert!(close(parse_as("0.65", Dim::DIMENSIONLESS).unwrap(), 0.65));
        assert!(close(parse_as("860 kg/m^3", Dim::DENSITY).unwrap(), 860.0));
        assert!(close(parse_as("32 cSt", Dim::KINEMATIC_VISCOSITY).unwrap(), 32e-6));
        assert!(close(parse_as("78.5 cm^2", Dim::AREA).unwrap(), 78.5e-4));
        assert!(close(parse_as("78.5 cm2", Dim::AREA).unwrap(), 78.5e-4));
        assert!(close(parse_as("600 kN/m", Dim::STIFFNESS).unwrap(), 600e3));
        assert!(close(parse_as("77 km/h", Dim::VELOCITY).unwrap(), 77.0 / 3.6));
        assert!(close(parse_as("400 mA", Dim::CURRENT).unwrap(), 0.4));
        assert!(close(parse_as("3 kN*s/m", Dim::DAMPING).unwrap(), 3e3));
        assert!(close(parse_as("1.5e-3 m^3/s", Dim::FLOW).unwrap(), 1.5e-3));
        assert!(close(parse_as("-0.4", Dim::DIMENSIONLESS).unwrap(), -0.4));
        assert!(close(parse_as("90 %", Dim::DIMENSIONLESS).unwrap(), 0.9));
        assert!(close(parse_as("1e5", Dim::PRESSURE).unwrap(), 1e5));
    }

    #[test]
    fn flow_per_pressure_converts_to_si() {
        // 1 L/min/bar = 1e-3 m^3 / 60 s / 1e5 Pa
        let g = 1e-3 / 60.0 / 1e5;
        assert!(close(parse_as("1 L/min/bar", Dim::CONDUCTANCE).unwrap(), g));
        assert!(close(parse_as("0.05 L/min/bar", Dim::CONDUCTANCE).unwrap(), 0.05 * g));
        assert!(close(parse_as("2e-12 m^3/s/Pa", Dim::CONDUCTANCE).unwrap(), 2e-12));
        assert!(close(parse_as("3 cm^3/s/bar", Dim::CONDUCTANCE).unwrap(), 3e-6 / 1e5));
        assert_eq!(parse_quantity("1 L/min/bar").unwrap().dim.name(), Some("flow per pressure"));
        // a flow is not a flow per pressure, and the help names the unit to write
        let e = parse_as("1 L/min", Dim::CONDUCTANCE).unwrap_err();
        assert!(e.help().contains("L/min/bar"), "{}", e.help());
    }

    #[test]
    fn wrong_dimension_is_rejected_with_both_dimensions_named() {
        let e = parse_as("125 L", Dim::PRESSURE).unwrap_err();
        match &e {
            UnitError::WrongDimension { found, expected, .. } => {
                assert_eq!(*found, Dim::VOLUME);
                assert_eq!(*expected, Dim::PRESSURE);
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(e.to_string().contains("volume"));
        assert!(e.help().contains("bar"));
    }

    #[test]
    fn bare_number_is_si_of_the_expected_dimension() {
        let q = parse_quantity("0.012").unwrap();
        assert!(!q.has_unit);
        assert!(close(parse_as("0.012", Dim::LENGTH).unwrap(), 0.012));
        // but a written unit must match
        assert!(parse_as("12 mm", Dim::PRESSURE).is_err());
        assert!(parse_as("5 %", Dim::LENGTH).is_err());
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        for t in ["", "bar", "12 furlongs", "1..2 bar", "nan", "inf bar", "5 m^x", "--", "e5"] {
            assert!(parse_quantity(t).is_err(), "{t} should fail");
        }
    }

    #[test]
    fn command_line_quantities_need_their_unit() {
        let g = parse_given(" 77km/h ", Dim::VELOCITY).unwrap();
        assert!(close(g.si, 77.0 / 3.6) && g.text == "77km/h", "{g:?}");
        assert!(close(parse_given("2 ms", Dim::TIME).unwrap().si, 2e-3));
        // dimensionless: the number itself
        assert!(close(parse_given("0.65", Dim::DIMENSIONLESS).unwrap().si, 0.65));
        let e = parse_given("77", Dim::VELOCITY).unwrap_err();
        assert!(e.contains("has no unit") && e.contains("km/h"), "{e}");
        let e = parse_given("3bar", Dim::VELOCITY).unwrap_err();
        assert!(e.contains("is a pressure") && e.contains("give a velocity"), "{e}");
        let e = parse_given("fast", Dim::VELOCITY).unwrap_err();
        assert!(e.contains("not a number with a unit") && e.contains("e.g. `125 bar`"), "{e}");
    }
}
