//! The JSON Schema of circuit and component files, generated from the same parameter
//! declarations the reader checks against, so it cannot drift from the code.

use super::{
    ACCUMULATOR_PARAMS, BOUNDARY_PARAMS, COMPLIANCE_PARAMS, CYLINDER_PARAMS, FLUID_PARAMS, JUNCTION_PARAMS, TANK_PARAMS,
};
use crate::components::{ParamDefault, ParamSpec, ParamType, KINDS};
use serde_json::{json, Map, Value};

fn quantity_schema(p: &ParamSpec) -> Value {
    let mut desc = p.doc.to_string();
    match p.ty {
        ParamType::Quantity(d) => {
            desc.push_str(&format!(" [{}; e.g. {}]", d, d.example_units()));
        }
        ParamType::Table { x_name, y_name, .. } => desc.push_str(&format!(" [table of [{x_name}, {y_name}] pairs]")),
        ParamType::Bool => {}
    }
    if let ParamDefault::Value(v) = p.default {
        desc.push_str(&format!(" (default {} {})", crate::units::to_unit(v, p.unit), p.unit));
    }
    match p.ty {
        ParamType::Quantity(_) => {
            json!({"description": desc, "anyOf": [{"type": "number"}, {"type": "string", "pattern": "^\\s*[-+]?[0-9.]+([eE][-+]?[0-9]+)?\\s*\\S*.*$"}]})
        }
        ParamType::Table { .. } => {
            json!({"description": desc, "type": "array", "items": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"anyOf": [{"type": "number"}, {"type": "string"}]}}})
        }
        ParamType::Bool => json!({"description": desc, "type": "boolean"}),
    }
}

fn params_object(params: &[ParamSpec], extra: &[(&str, Value)], required_extra: &[&str]) -> Value {
    let mut props = Map::new();
    for (k, v) in extra {
        props.insert(k.to_string(), v.clone());
    }
    let mut required: Vec<String> = required_extra.iter().map(|s| s.to_string()).collect();
    for p in params {
        props.insert(p.name.to_string(), quantity_schema(p));
        if p.default == ParamDefault::Required {
            required.push(p.name.to_string());
        }
    }
    json!({"type": "object", "additionalProperties": false, "properties": props, "required": required})
}

/// The schema as a JSON value (draft 2020-12).
pub fn schema() -> Value {
    let name = json!({"type": "string"});
    let mut branch_variants = Vec::new();
    for k in KINDS {
        let mut obj = params_object(
            k.params,
            &[
                ("kind", json!({"const": k.name})),
                ("from", name.clone()),
                ("to", name.clone()),
                ("component", name.clone()),
                ("description", name.clone()),
            ],
            &["from", "to"],
        );
        obj["description"] = json!(format!("{}: {} ({})", k.name, k.summary, k.reference));
        branch_variants.push(obj);
    }
    branch_variants.push(json!({"description": "parallel: valves sharing both end nodes (eqs. 2.19-2.22)", "type": "object", "additionalProperties": false, "required": ["kind", "from", "to", "members"],
        "properties": {"kind": {"const": "parallel"}, "from": name, "to": name, "description": name, "members": {"type": "object", "additionalProperties": {"type": "object"}}}}));
    let node_variants = vec![
        json!({"enum": ["junction", "chamber"]}),
        params_object(
            JUNCTION_PARAMS,
            &[
                ("kind", json!({"enum": ["junction", "chamber"]})),
                ("description", name.clone()),
                ("compliance", params_object(COMPLIANCE_PARAMS, &[], &[])),
            ],
            &["kind"],
        ),
        params_object(
            BOUNDARY_PARAMS,
            &[("kind", json!({"const": "boundary"})), ("description", name.clone())],
            &["kind"],
        ),
        params_object(
            ACCUMULATOR_PARAMS,
            &[("kind", json!({"const": "accumulator"})), ("description", name.clone())],
            &["kind"],
        ),
        params_object(
            TANK_PARAMS,
            &[("kind", json!({"const": "tank"})), ("description", name.clone()), ("overflow_to", name.clone())],
            &["kind"],
        ),
    ];
    let cylinder = params_object(
        CYLINDER_PARAMS,
        &[("piston", name.clone()), ("rod", name.clone()), ("description", name.clone())],
        &["piston", "rod"],
    );
    let mut component_variants = Vec::new();
    for k in KINDS {
        component_variants.push(params_object(
            k.params,
            &[
                ("component", name.clone()),
                ("kind", json!({"const": k.name})),
                ("description", name.clone()),
                ("identified_from", json!({"type": "array", "items": {"type": "string"}})),
            ],
            &["component", "kind"],
        ));
    }
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "hydronet circuit or component file",
        "oneOf": [
            {"$ref": "#/$defs/circuit"},
            {"$ref": "#/$defs/component"}
        ],
        "$defs": {
            "circuit": {
                "type": "object",
                "additionalProperties": false,
                "required": ["circuit"],
                "properties": {
                    "circuit": {"type": "string", "description": "name of the circuit"},
                    "description": {"type": "string"},
                    "fluid": params_object(FLUID_PARAMS, &[], &[]),
                    "import": {"type": "object", "description": "name -> path of a component or circuit file, relative to this file", "additionalProperties": {"type": "string"}},
                    "ports": {"type": "array", "items": {"type": "string"}, "description": "nodes a parent circuit connects (sub-circuits only)"},
                    "nodes": {"type": "object", "additionalProperties": {"oneOf": node_variants}},
                    "cylinders": {"type": "object", "additionalProperties": cylinder},
                    "branches": {"type": "object", "additionalProperties": {"anyOf": branch_variants}},
                    "instances": {"type": "object", "additionalProperties": {"type": "object", "additionalProperties": false, "required": ["circuit"],
                        "properties": {"circuit": {"type": "string"}, "description": {"type": "string"}, "connect": {"type": "object", "description": "PORT -> node of this circuit, for every port of the sub-circuit (none when it has no ports)", "additionalProperties": {"type": "string"}}, "set": {"type": "object", "description": "ITEM.PARAMETER -> value, overriding the sub-circuit's parameters"}}}}
                }
            },
            "component": {"oneOf": component_variants}
        }
    })
}
