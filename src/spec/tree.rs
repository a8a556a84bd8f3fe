//! A YAML document as a tree in which every key and every value knows where it was written.
//!
//! serde-saphyr parses the text (rejecting duplicate keys, with line and column) into this
//! tree through its `Spanned` wrapper; hydronet then reads the tree by hand against the
//! parameter declarations of each kind. Reading the tree by hand rather than deriving serde
//! structs lets the validator report *every* problem of a file at once (serde stops at the
//! first) and lets one declaration of each component's parameters drive the reader, the schema
//! and the docs.

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;
use std::fmt;
use std::sync::Arc;

/// Where something was written: file (shared), 1-based line and column.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Loc {
    pub file: Arc<str>,
    pub line: u32,
    pub column: u32,
}

impl Loc {
    pub fn new(file: &Arc<str>, line: u32, column: u32) -> Loc {
        Loc { file: file.clone(), line, column }
    }
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// A value with its location.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub value: Value,
    pub loc: Loc,
}

/// A mapping key with its location.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    pub name: String,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Seq(Vec<Node>),
    Map(Vec<(Key, Node)>),
}

impl Value {
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Null => "nothing",
            Value::Bool(_) => "a true/false flag",
            Value::Number(_) => "a number",
            Value::String(_) => "a text",
            Value::Seq(_) => "a list",
            Value::Map(_) => "a mapping",
        }
    }
}

impl Node {
    pub fn as_map(&self) -> Option<&[(Key, Node)]> {
        match &self.value {
            Value::Map(m) => Some(m),
            _ => None,
        }
    }
    pub fn as_seq(&self) -> Option<&[Node]> {
        match &self.value {
            Value::Seq(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match &self.value {
            Value::String(s) => Some(s),
            _ => None,
        }
    }
    /// The text of a scalar as written (numbers rendered back), for unit parsing.
    pub fn scalar_text(&self) -> Option<String> {
        match &self.value {
            Value::String(s) => Some(s.clone()),
            Value::Number(n) => Some(format!("{n:e}")),
            _ => None,
        }
    }
    /// Look a key up in a mapping.
    pub fn get(&self, key: &str) -> Option<&Node> {
        self.as_map()?.iter().find(|(k, _)| k.name == key).map(|(_, v)| v)
    }
}

// ---- deserialization through serde-saphyr's Spanned ----------------------------------------

/// Raw value as it comes out of serde, with serde-saphyr locations (file unknown yet).
#[derive(Debug)]
enum RawValue {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Seq(Vec<Spanned<RawValue>>),
    Map(Vec<(Spanned<String>, Spanned<RawValue>)>),
}

impl<'de> Deserialize<'de> for RawValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML value")
            }
            fn visit_unit<E: de::Error>(self) -> Result<RawValue, E> {
                Ok(RawValue::Null)
            }
            fn visit_none<E: de::Error>(self) -> Result<RawValue, E> {
                Ok(RawValue::Null)
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<RawValue, D::Error> {
                RawValue::deserialize(d)
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<RawValue, E> {
                Ok(RawValue::Bool(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawValue, E> {
                Ok(RawValue::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawValue, E> {
                Ok(RawValue::Number(v as f64))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<RawValue, E> {
                Ok(RawValue::Number(v as f64))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<RawValue, E> {
                Ok(RawValue::Number(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawValue, E> {
                Ok(RawValue::Number(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawValue, E> {
                Ok(RawValue::String(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<RawValue, E> {
                Ok(RawValue::String(v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<RawValue, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = a.next_element::<Spanned<RawValue>>()? {
                    out.push(v);
                }
                Ok(RawValue::Seq(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<RawValue, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = a.next_entry::<Spanned<String>, Spanned<RawValue>>()? {
                    out.push((k, v));
                }
                Ok(RawValue::Map(out))
            }
        }
        d.deserialize_any(V)
    }
}

fn convert(file: &Arc<str>, s: Spanned<RawValue>) -> Node {
    let loc = Loc::new(file, (s.referenced.line() as u32).max(1), (s.referenced.column() as u32).max(1));
    let value = match s.value {
        RawValue::Null => Value::Null,
        RawValue::Bool(b) => Value::Bool(b),
        RawValue::Number(n) => Value::Number(n),
        RawValue::String(t) => Value::String(t),
        RawValue::Seq(v) => Value::Seq(v.into_iter().map(|x| convert(file, x)).collect()),
        RawValue::Map(m) => Value::Map(
            m.into_iter()
                .map(|(k, v)| {
                    let kl = Loc::new(file, (k.referenced.line() as u32).max(1), (k.referenced.column() as u32).max(1));
                    (Key { name: k.value, loc: kl }, convert(file, v))
                })
                .collect(),
        ),
    };
    Node { value, loc }
}

/// A YAML syntax error (or duplicate key) with its location.
#[derive(Debug, Clone)]
pub struct SyntaxError {
    pub line: u32,
    pub column: u32,
    pub message: String,
}

/// How deeply mappings and lists may nest in a file.
pub const MAX_DEPTH: usize = 32;

/// Parse YAML text into a located tree. `file` names the source in locations.
pub fn parse(file: &Arc<str>, text: &str) -> Result<Node, SyntaxError> {
    let mut options = serde_saphyr::options::Options::default();
    // YAML 1.2 booleans only: with YAML 1.1's `y`, `n`, `on`, `off`, `yes`, `no` a node
    // named `y` or `on` would silently become a true/false flag.
    options.strict_booleans = true;
    // a circuit nests about eight levels deep (branches, group, members, a table, its rows);
    // serde-saphyr's defaults (64 levels, 255 of `[` and `{`) let a deeply nested file
    // overflow a 2 MiB thread stack in the recursive deserialization of a debug build
    if let Some(budget) = options.budget.as_mut() {
        budget.max_depth = MAX_DEPTH;
        budget.flow_nesting_limit = MAX_DEPTH;
        // no node cap a real network meets (serde-saphyr's default of 250,000 nodes is about
        // 14,000 branches): written text needs at least two bytes per node (`1,`), so a cap
        // of one node per byte only refuses what aliases expand, and the alias, anchor and
        // retained-event limits stay serde-saphyr's (the bomb protection); sub-circuit
        // instances are counted after expansion by `limits::admit_instances`
        budget.max_nodes = budget.max_nodes.max(text.len());
        budget.max_events = budget.max_events.max(4 * text.len());
    }
    match serde_saphyr::from_str_with_options::<Spanned<RawValue>>(text, options) {
        Ok(v) => Ok(convert(file, v)),
        Err(e) => {
            let (line, column) = e.location().map(|l| (l.line().max(1) as u32, l.column().max(1) as u32)).unwrap_or((1, 1));
            // the user-facing wording, without serde-saphyr's snippet, location prefix and
            // hints about its own options (the location is reported separately)
            use serde_saphyr::MessageFormatter;
            let full = serde_saphyr::UserMessageFormatter.format_message(&e).into_owned();
            let first = full.lines().next().unwrap_or("").trim();
            let message = if first.is_empty() {
                "invalid YAML".to_string()
            } else if first.contains("recursion limit") || first.contains("Depth {") {
                format!("mappings and lists are nested more than {MAX_DEPTH} levels deep")
            } else {
                first.to_string()
            };
            Err(SyntaxError { line, column, message })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_values_carry_lines_and_columns() {
        let f: Arc<str> = Arc::from("t.yaml");
        let n = parse(&f, "a: 1\nb:\n  c: 125 bar\n  d: [1, 2]\n").unwrap();
        let m = n.as_map().unwrap();
        assert_eq!(m[0].0.name, "a");
        assert_eq!((m[0].0.loc.line, m[0].0.loc.column), (1, 1));
        let c = n.get("b").unwrap().get("c").unwrap();
        assert_eq!(c.as_str(), Some("125 bar"));
        assert_eq!((c.loc.line, c.loc.column), (3, 6));
        let d = n.get("b").unwrap().get("d").unwrap().as_seq().unwrap();
        assert_eq!(d[1].value, Value::Number(2.0));
    }

    #[test]
    fn duplicate_keys_are_rejected_with_a_location() {
        let f: Arc<str> = Arc::from("t.yaml");
        let e = parse(&f, "a: 1\nb: 2\na: 3\n").unwrap_err();
        assert_eq!(e.line, 3, "{e:?}");
        assert!(e.message.to_lowercase().contains("duplicate"), "{e:?}");
    }
}
