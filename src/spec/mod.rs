//! Reading circuit and component files: YAML text to a located tree, imports, sub-circuit
//! instances under a prefix, parallel groups, per-instance overrides, and error reports.
//!
//! **Owns:** everything about the *text* of a file: syntax (through serde-saphyr, which
//! rejects duplicate keys and gives line and column), which fields exist where, how names
//! are scoped and resolved, and how problems are reported.
//! **Must not:** compute physics or convert units; the located values it produces are
//! checked and converted to SI by `model`.
//!
//! Why serde-saphyr and not serde_yaml: serde_yaml is archived by its author and silently keeps
//! the last of two duplicate keys, so `area: 10 mm^2` written twice would pass unnoticed;
//! serde-saphyr is maintained, rejects duplicates, and gives spans.

pub mod circuit;
pub mod report;
pub mod tree;

pub use report::{Diagnostic, Report};
pub use tree::Loc;

/// What a file is, from the top-level key naming its kind: `circuit`, `component`, `vehicle`, `road`,
/// `experiment` (None when the file cannot be read or parsed, or has none of these: the
/// loader for the expected kind then reports why).
pub fn file_kind(path: &std::path::Path) -> Option<&'static str> {
    let text = crate::limits::read_text(path).ok()?;
    // the top-level keys of a block mapping start in column 0: read them without parsing the
    // file (the loader parses it once; a 75k-branch network costs seconds per parse)
    let top: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_alphabetic()))
        .filter_map(|l| l.split_once(':').map(|(k, _)| k.trim()))
        .collect();
    if let Some(k) = KINDS.into_iter().find(|k| top.contains(k)) {
        return Some(k);
    }
    let name: std::sync::Arc<str> = std::sync::Arc::from(path.display().to_string());
    let t = tree::parse(&name, &text).ok()?;
    let keys = t.as_map()?;
    KINDS.into_iter().find(|k| keys.iter().any(|(key, _)| key.name == *k))
}

/// The top-level keys that name a file's kind, in the order [`file_kind`] tries them.
const KINDS: [&str; 5] = ["circuit", "component", "vehicle", "road", "experiment"];
