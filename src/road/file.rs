//! Road files (`roads/*.yaml`): which road kind, with which parameters, read through the
//! located YAML tree of [`crate::spec::tree`] and reported through [`crate::spec::Report`]
//! (file:line:column, the offending line, and a help line), exactly like circuit files.
//!
//! **Owns:** the road file format. **Must not:** know the vehicle; road geometry is in the
//! kind modules.
//!
//! # Format
//! ```yaml
//! description: the thesis's ramp (section 5)   # optional
//! road:
//!   kind: ramp        # ramp | blocks | iso8608 | profile
//!   start: 30 m       # parameters of the kind, values with units
//!   length: 6 m
//!   height: 25 cm
//! ```
//! The parameters of each kind and their defaults are those of its `PARAMS` declaration
//! ([`super::ramp::PARAMS`], [`super::blocks::PARAMS`], [`super::iso8608::PARAMS`]); in
//! addition `iso8608` takes `class: C` (A to H) or `gd_n0`, and `seed: 7` (a non-negative
//! integer, default 1), and `profile` takes `file: NAME.csv` (relative to the road file, format
//! in [`super::profile`]). Every problem of a file is reported at once: unknown keys (with a
//! "did you mean"), a value of the wrong dimension, values out of their physical bounds, an
//! unknown kind or class, a CSV file that is missing or malformed (located in the CSV).

use super::{Blocks, Iso8608, Profile, Ramp, Road, RoadClass};
use crate::components::{ParamError, ParamSpec};
use crate::model::params::read_params;
use crate::spec::circuit::Loader;
use crate::spec::report::closest;
use crate::spec::tree::{Key, Node, Value};
use crate::spec::{Loc, Report};
use std::path::Path;

/// The road kinds a file may name, with their parameter declarations and a one-line summary.
pub static KINDS: &[(&str, &[ParamSpec], &str)] = &[
    ("ramp", super::ramp::PARAMS, "the thesis's ramp (section 5): a progressive rise to a crest, then a drop"),
    ("blocks", super::blocks::PARAMS, "rectangular blocks alternating in the left and right tracks (section 6.8)"),
    ("iso8608", super::iso8608::PARAMS, "an ISO 8608 random road of class A-H with correlated tracks"),
    ("profile", &[], "a profile read from a CSV file (x, then left and right, or z)"),
];

const TOP_KEYS: &[&str] = &["road", "description"];

/// Read a road file (`roads/ramp.yaml`) and build the road. Every problem is reported at once.
pub fn load_road(path: &Path) -> Result<Box<dyn Road>, Report> {
    let mut loader = Loader::new();
    let loaded = loader.load(path, None);
    let mut r = loader.report;
    let Some((_, top)) = loaded else { return Err(r) };
    let base = path.parent().unwrap_or(Path::new("."));
    let road = match top.as_map() {
        Some(map) => {
            for (k, _) in map {
                if !TOP_KEYS.contains(&k.name.as_str()) {
                    let help = match closest(&k.name, TOP_KEYS.iter().copied()) {
                        Some(c) => format!("did you mean `{c}`? a road file takes: road, description"),
                        None => "a road file takes: road, description".into(),
                    };
                    r.error(&k.loc, format!("unknown field `{}` in a road file", k.name), help);
                }
            }
            match top.get("road") {
                Some(node) => read_road(node, base, &mut r),
                None => {
                    r.error(
                        &top.loc,
                        "not a road file: no `road:` section",
                        "write `road:` with `kind: ramp` (or blocks, iso8608, profile) and its parameters",
                    );
                    None
                }
            }
        }
        None => {
            r.error(
                &top.loc,
                format!("a road file must be a mapping, found {}", top.value.type_name()),
                "write `road:` with `kind: ramp` (or blocks, iso8608, profile) and its parameters",
            );
            None
        }
    };
    r.sort();
    match road {
        Some(road) if r.is_empty() => Ok(road),
        _ => Err(r),
    }
}

/// Read a `road:` section (a mapping with `kind` and parameters) from a located tree; files
/// it names are relative to `base`. Problems go to `r` (whose sources should already hold the
/// YAML text); `None` when the road cannot be built. For vehicle or scenario files that embed
/// a road section.
pub fn read_road(node: &Node, base: &Path, r: &mut Report) -> Option<Box<dyn Road>> {
    let Some(fields) = node.as_map() else {
        r.error(
            &node.loc,
            format!("`road` must be a mapping, found {}", node.value.type_name()),
            "write `road:` with `kind: ramp` (or blocks, iso8608, profile) and its parameters, one per line",
        );
        return None;
    };
    let kinds: Vec<&str> = KINDS.iter().map(|k| k.0).collect();
    let Some((_, kind_node)) = fields.iter().find(|(k, _)| k.name == "kind") else {
        r.error(&node.loc, "the road has no `kind`", format!("add `kind: ramp` (one of: {})", kinds.join(", ")));
        return None;
    };
    let Some(kind) = kind_node.as_str().map(str::trim) else {
        r.error(
            &kind_node.loc,
            format!("the road's `kind` must be a name, found {}", kind_node.value.type_name()),
            format!("one of: {}", kinds.join(", ")),
        );
        return None;
    };
    let Some(&(kind, specs, _)) = KINDS.iter().find(|k| k.0 == kind) else {
        let help = match closest(kind, kinds.iter().copied()) {
            Some(c) => format!("did you mean `{c}`? road kinds: {}", kinds.join(", ")),
            None => format!("road kinds: {}", kinds.join(", ")),
        };
        r.error(&kind_node.loc, format!("unknown road kind `{kind}`"), help);
        return None;
    };
    let owner = format!("road `{kind}`");
    let extra: &[&str] = match kind {
        "iso8608" => &["kind", "description", "class", "seed"],
        "profile" => &["kind", "description", "file"],
        _ => &["kind", "description"],
    };
    let errors_before = r.len();
    let params = read_params(specs, fields, &owner, &kind_node.loc, extra, r);
    let field = |name: &str| fields.iter().find(|(k, _)| k.name == name);
    let located = |e: ParamError, r: &mut Report| {
        let loc = field(e.param).map(|(_, v)| v.loc.clone()).unwrap_or(kind_node.loc.clone());
        r.error(&loc, e.message, e.help);
    };
    match kind {
        "ramp" => {
            if r.len() > errors_before {
                return None;
            }
            Ramp::from_params(&params).map_err(|e| located(e, r)).ok().map(|x| Box::new(x) as Box<dyn Road>)
        }
        "blocks" => {
            if r.len() > errors_before {
                return None;
            }
            Blocks::from_params(&params).map_err(|e| located(e, r)).ok().map(|x| Box::new(x) as Box<dyn Road>)
        }
        "iso8608" => {
            let gd =
                read_class(field("class"), params.opt_num("gd_n0"), field("gd_n0").map(|f| &f.0), &kind_node.loc, r);
            let seed = match field("seed") {
                None => Some(1),
                Some((_, v)) => read_seed(v, r),
            };
            if r.len() > errors_before {
                return None;
            }
            let (gd, seed) = (gd?, seed?);
            Iso8608::from_params(&params, gd, seed)
                .map_err(|e| located(e, r))
                .ok()
                .map(|x| Box::new(x) as Box<dyn Road>)
        }
        "profile" => {
            let Some((_, file)) = field("file") else {
                r.error(
                    &kind_node.loc,
                    "road `profile` is missing `file`",
                    "add `file: NAME.csv` (a CSV file with `x [m],left [mm],right [mm]`, relative to this file)",
                );
                return None;
            };
            let Some(name) = file.as_str().map(str::trim).filter(|s| !s.is_empty()) else {
                r.error(
                    &file.loc,
                    format!("`file` of road `profile` must be a file name, found {}", file.value.type_name()),
                    "write `file: NAME.csv`",
                );
                return None;
            };
            if r.len() > errors_before {
                return None;
            }
            match Profile::read_csv(&base.join(name), Some(&file.loc)) {
                Ok(p) => Some(Box::new(p)),
                Err(rep) => {
                    r.merge(rep);
                    None
                }
            }
        }
        _ => None,
    }
}

/// `Gd(n0)` from `class: C`, or from `gd_n0` (exactly one of the two).
fn read_class(
    class: Option<&(Key, Node)>,
    gd_n0: Option<f64>,
    gd_key: Option<&Key>,
    kind_loc: &Loc,
    r: &mut Report,
) -> Option<f64> {
    match (class, gd_n0) {
        (Some((_, v)), gd) => {
            if let (Some(_), Some(k)) = (gd, gd_key) {
                r.error(
                    &k.loc,
                    "road `iso8608` has both `class` and `gd_n0`",
                    "give either the class (`class: C`) or `gd_n0`, not both",
                );
                return None;
            }
            let text = match &v.value {
                Value::String(s) => s.clone(),
                other => {
                    r.error(
                        &v.loc,
                        format!("`class` of road `iso8608` must be a letter A to H, found {}", other.type_name()),
                        "write e.g. `class: C`",
                    );
                    return None;
                }
            };
            match RoadClass::parse(&text) {
                Some(c) => Some(c.gd_n0()),
                None => {
                    r.error(
                        &v.loc,
                        format!("unknown road class `{}`", text.trim()),
                        "ISO 8608 classes are A (smoothest) to H (roughest), e.g. `class: C`",
                    );
                    None
                }
            }
        }
        (None, Some(gd)) => Some(gd),
        (None, None) => {
            // a gd_n0 that was given but invalid is already reported
            if gd_key.is_none() {
                r.error(
                    kind_loc,
                    "road `iso8608` is missing `class`",
                    "add `class: C` (ISO 8608 classes A to H), or `gd_n0: 256 cm^3`",
                );
            }
            None
        }
    }
}

fn read_seed(v: &Node, r: &mut Report) -> Option<u64> {
    match v.value {
        Value::Number(x) if x >= 0.0 && x.fract() == 0.0 && x < 9.007_199_254_740_992e15 => Some(x as u64),
        _ => {
            let shown = v.scalar_text().unwrap_or_else(|| v.value.type_name().to_string());
            r.error(
                &v.loc,
                format!("`seed` of road `iso8608` must be a non-negative whole number, found `{shown}`"),
                "write e.g. `seed: 7`",
            );
            None
        }
    }
}
