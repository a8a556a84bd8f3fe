//! The component file a fit writes: a flat YAML mapping with every parameter of the kind,
//! numbers with units, tables as lists of `[x, y]` pairs.

use super::FittedComponent;
use crate::components::{ParamSpec, ParamValue};
use crate::units::to_unit;

/// A number with at most `sig` significant digits, without trailing zeros; exponent form
/// outside 1e-4..1e7.
pub(crate) fn number(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e7).contains(&a) {
        let s = format!("{:.*e}", sig.saturating_sub(1), v);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
        return format!("{m}e{e}");
    }
    let digits = (sig as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{:.*}", digits, v);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A value in a display unit: `52.31 mm^2`, or a bare number for `-`.
pub(crate) fn quantity(si: f64, unit: &str) -> String {
    let unit = unit.trim();
    if unit.is_empty() || unit == "-" {
        number(si, 6)
    } else {
        format!("{} {unit}", number(to_unit(si, unit), 6))
    }
}

fn table_units(spec: &ParamSpec) -> (&str, &str) {
    match spec.unit.split_once(',') {
        Some((x, y)) => (x.trim(), y.trim()),
        None => (spec.unit.trim(), "-"),
    }
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

pub(crate) fn component_yaml(c: &FittedComponent) -> String {
    let mut out = String::new();
    out.push_str(&format!("component: {}\n", c.name));
    out.push_str(&format!("kind: {}\n", c.kind.name));
    out.push_str(&format!("description: {}\n", quoted(&c.description)));
    out.push_str(&format!("identified_from: [{}]\n", c.identified_from.join(", ")));
    for spec in c.kind.params {
        let Some(v) = c.params.get(spec.name) else { continue };
        match v {
            ParamValue::Number(x) => out.push_str(&format!("{}: {}\n", spec.name, quantity(*x, spec.unit))),
            ParamValue::Bool(b) => out.push_str(&format!("{}: {}\n", spec.name, b)),
            ParamValue::Table(t) => {
                let (xu, yu) = table_units(spec);
                out.push_str(&format!("{}:\n", spec.name));
                for (x, y) in t.points() {
                    out.push_str(&format!("  - [{}, {}]\n", quantity(x, xu), quantity(y, yu)));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_round_trip_through_units() {
        assert_eq!(number(52.3100001, 6), "52.31");
        assert_eq!(number(0.65, 6), "0.65");
        assert_eq!(number(-3.0, 6), "-3");
        assert_eq!(number(123456.7, 6), "123457");
        assert_eq!(number(6e-5, 6), "6e-5");
        assert_eq!(quantity(52.31e-6, "mm^2"), "52.31 mm^2");
        assert_eq!(quantity(0.4, "mA"), "400 mA");
        assert_eq!(quantity(0.65, "-"), "0.65");
        let q = quantity(1e-13, "L/min/bar");
        let back = crate::units::parse_as(&q, crate::components::nc_valve::CONDUCTANCE).unwrap();
        assert!((back - 1e-13).abs() < 1e-19, "{q}");
    }
}
