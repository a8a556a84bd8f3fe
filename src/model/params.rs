//! Reading located fields against parameter declarations: units, bounds, tables, defaults.

use crate::components::{ParamDefault, ParamSpec, ParamType, ParamValue, Params, Table};
use crate::spec::report::{closest, Report};
use crate::spec::tree::{Key, Loc, Node, Value};
use crate::units::{parse_as, Dim, UnitError};

/// Format an SI value in a parameter's display unit for messages.
pub fn show(v: f64, unit: &str) -> String {
    if unit.is_empty() || unit == "-" {
        return format!("{v}");
    }
    format!("{} {unit}", crate::units::to_unit(v, unit))
}

/// Read one quantity node with the expected dimension.
pub fn read_quantity(node: &Node, dim: Dim, what: &str, r: &mut Report) -> Option<f64> {
    let text = match &node.value {
        Value::Number(x) => {
            if !x.is_finite() {
                r.error(&node.loc, format!("{what} is not a finite number"), "give a finite value");
                return None;
            }
            return Some(*x);
        }
        Value::String(s) => s.clone(),
        other => {
            r.error(&node.loc, format!("{what} must be a number with a unit, found {}", other.type_name()), format!("write e.g. `{}`", example(dim)));
            return None;
        }
    };
    match parse_as(&text, dim) {
        // a finite number can overflow in the conversion (`1e308 km`)
        Ok(v) if !v.is_finite() => {
            r.error(&node.loc, format!("{what} `{}` is not a finite number in SI units", text.trim()), "give a finite value");
            None
        }
        Ok(v) => Some(v),
        Err(e) => {
            let (msg, help) = match &e {
                UnitError::WrongDimension { found, .. } => (
                    format!("{what} is `{}`, {}, but must be {}", text.trim(), a_dim(*found), a_dim(dim)),
                    format!("give {}, e.g. in {}", a_dim(dim), dim.example_units()),
                ),
                _ => (format!("{what}: {e}"), e.help()),
            };
            r.error(&node.loc, msg, help);
            None
        }
    }
}

/// "a pressure", "an area": a dimension with its article, for messages.
fn a_dim(d: Dim) -> String {
    if d == Dim::DIMENSIONLESS {
        return "a dimensionless number".into();
    }
    let name = d.to_string();
    let article = if name.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
    format!("{article} {name}")
}

fn example(dim: Dim) -> String {
    let u = dim.example_units().split(',').next().unwrap_or("").trim().to_string();
    if dim == Dim::DIMENSIONLESS {
        "0.65".into()
    } else {
        format!("1 {u}")
    }
}

fn read_table(node: &Node, x: Dim, y: Dim, xn: &str, yn: &str, what: &str, r: &mut Report) -> Option<Table> {
    let Some(rows) = node.as_seq() else {
        r.error(&node.loc, format!("{what} must be a list of [{xn}, {yn}] pairs, found {}", node.value.type_name()), format!("write `- [{}, {}]` lines", example(x), example(y)));
        return None;
    };
    let mut pts = Vec::with_capacity(rows.len());
    let mut ok = true;
    for row in rows {
        match row.as_seq() {
            Some([a, b]) => {
                let xa = read_quantity(a, x, &format!("{what}: {xn}"), r);
                let yb = read_quantity(b, y, &format!("{what}: {yn}"), r);
                match (xa, yb) {
                    (Some(xa), Some(yb)) => pts.push((xa, yb, row.loc.clone())),
                    _ => ok = false,
                }
            }
            _ => {
                r.error(&row.loc, format!("each row of {what} must be a pair [{xn}, {yn}]"), format!("write `- [{}, {}]`", example(x), example(y)));
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let locs: Vec<Loc> = pts.iter().map(|p| p.2.clone()).collect();
    match Table::new(pts.into_iter().map(|p| (p.0, p.1)).collect()) {
        Ok(t) => Some(t),
        Err(e) => {
            let loc = match &e {
                crate::components::table::TableError::NotIncreasing { index, .. } | crate::components::table::TableError::NotFinite { index } => locs.get(*index).cloned().unwrap_or(node.loc.clone()),
                _ => node.loc.clone(),
            };
            r.error(&loc, format!("{what}: {e}"), format!("sort the rows by {xn} and remove repeated {xn} values"));
            None
        }
    }
}

/// Read `fields` against `specs`. `owner` names the item in messages, `owner_loc` is where
/// missing parameters are reported. `extra` are field names the caller handles itself.
/// Returns the parameters (possibly incomplete if there were errors: check the report).
pub fn read_params(specs: &[ParamSpec], fields: &[(Key, Node)], owner: &str, owner_loc: &Loc, extra: &[&str], r: &mut Report) -> Params {
    let mut p = Params::default();
    for (k, v) in fields {
        if extra.contains(&k.name.as_str()) {
            continue;
        }
        let Some(spec) = specs.iter().find(|s| s.name == k.name) else {
            let names: Vec<&str> = specs.iter().map(|s| s.name).chain(extra.iter().copied()).collect();
            let help = match closest(&k.name, names.iter().copied()) {
                Some(c) => format!("did you mean `{c}`? {owner} takes: {}", names.join(", ")),
                None => format!("{owner} takes: {}", names.join(", ")),
            };
            r.error(&k.loc, format!("unknown field `{}` for {owner}", k.name), help);
            continue;
        };
        let what = format!("`{}` of {owner}", k.name);
        match spec.ty {
            ParamType::Quantity(dim) => {
                if let Some(x) = read_quantity(v, dim, &what, r) {
                    let (lo, hi) = spec.bounds;
                    if x < lo || x > hi {
                        let range = if hi.is_infinite() {
                            if lo == f64::MIN_POSITIVE { "greater than zero".to_string() } else { format!("at least {}", show(lo, spec.unit)) }
                        } else if lo.is_infinite() {
                            format!("at most {}", show(hi, spec.unit))
                        } else {
                            format!("between {} and {}", show(lo, spec.unit), show(hi, spec.unit))
                        };
                        r.error(&v.loc, format!("{what} is {}, which is not physical", show(x, spec.unit)), format!("{} must be {range}", spec.name));
                    } else {
                        p.set(spec.name, ParamValue::Number(x));
                    }
                }
            }
            ParamType::Table { x, y, x_name, y_name } => {
                if let Some(t) = read_table(v, x, y, x_name, y_name, &what, r) {
                    p.set(spec.name, ParamValue::Table(t));
                }
            }
            ParamType::Bool => match v.value {
                Value::Bool(b) => p.set(spec.name, ParamValue::Bool(b)),
                _ => r.error(&v.loc, format!("{what} must be true or false, found {}", v.value.type_name()), "write `true` or `false`"),
            },
        }
    }
    for spec in specs {
        if p.get(spec.name).is_some() || fields.iter().any(|(k, _)| k.name == spec.name) {
            continue;
        }
        match spec.default {
            ParamDefault::Required => {
                let hint = match spec.ty {
                    ParamType::Quantity(d) => format!("add `{}: {}` ({})", spec.name, example(d), spec.doc),
                    ParamType::Table { x, y, .. } => format!("add `{}:` with `- [{}, {}]` rows ({})", spec.name, example(x), example(y), spec.doc),
                    ParamType::Bool => format!("add `{}: true`", spec.name),
                };
                r.error(owner_loc, format!("{owner} is missing `{}`", spec.name), hint);
            }
            ParamDefault::Value(v) => p.set(spec.name, ParamValue::Number(v)),
            ParamDefault::Bool(b) => p.set(spec.name, ParamValue::Bool(b)),
            ParamDefault::Optional => {}
        }
    }
    p
}
