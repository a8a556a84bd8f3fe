//! Problems found in input files, each with file, line, column, what is wrong and how to fix
//! it, rendered with the offending source line the way rustc and miette do.

use super::tree::Loc;
use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

/// One problem in an input file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub loc: Loc,
    /// What is wrong, one sentence.
    pub message: String,
    /// How to fix it, one sentence (may be empty).
    pub help: String,
}

impl Diagnostic {
    pub fn new(loc: &Loc, message: impl Into<String>, help: impl Into<String>) -> Self {
        Diagnostic { loc: loc.clone(), message: message.into(), help: help.into() }
    }
}

/// All problems found, with the source texts needed to show them.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub diagnostics: Vec<Diagnostic>,
    sources: BTreeMap<Arc<str>, Arc<str>>,
}

impl Report {
    pub fn new() -> Self {
        Report::default()
    }

    /// Remember a file's text so that diagnostics in it can quote the line.
    pub fn add_source(&mut self, file: &Arc<str>, text: &str) {
        self.sources.insert(file.clone(), Arc::from(text));
    }

    pub fn push(&mut self, d: Diagnostic) {
        if !self.diagnostics.contains(&d) {
            self.diagnostics.push(d);
        }
    }

    pub fn error(&mut self, loc: &Loc, message: impl Into<String>, help: impl Into<String>) {
        self.push(Diagnostic::new(loc, message, help));
    }

    /// A problem that is not in any file (a missing file given on the command line).
    pub fn error_no_source(&mut self, file: &str, message: impl Into<String>, help: impl Into<String>) {
        let f: Arc<str> = Arc::from(file);
        self.push(Diagnostic::new(&Loc::new(&f, 1, 1), message, help));
    }

    pub fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }

    pub fn len(&self) -> usize {
        self.diagnostics.len()
    }

    pub fn merge(&mut self, other: Report) {
        for (k, v) in other.sources {
            self.sources.entry(k).or_insert(v);
        }
        for d in other.diagnostics {
            self.push(d);
        }
    }

    /// Sort by file, line and column, for stable output.
    pub fn sort(&mut self) {
        self.diagnostics.sort_by(|a, b| {
            (a.loc.file.as_ref(), a.loc.line, a.loc.column).cmp(&(b.loc.file.as_ref(), b.loc.line, b.loc.column))
        });
    }

    /// Whether any diagnostic's message contains `needle` at `line:column`; for tests.
    pub fn has(&self, needle: &str, line: u32, column: u32) -> bool {
        self.diagnostics.iter().any(|d| d.message.contains(needle) && d.loc.line == line && d.loc.column == column)
    }

    /// Line `loc.line` of its file, with YAML's line breaks (`\n`, `\r\n` and a lone `\r`,
    /// which `str::lines` does not split at).
    fn source_line(&self, loc: &Loc) -> Option<String> {
        let text = self.sources.get(&loc.file)?;
        let n = loc.line.checked_sub(1)? as usize;
        text.split('\n').flat_map(|l| l.strip_suffix('\r').unwrap_or(l).split('\r')).nth(n).map(str::to_string)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.diagnostics {
            writeln!(f, "error: {}", d.message)?;
            writeln!(f, "  --> {}", d.loc)?;
            if let Some(line) = self.source_line(&d.loc) {
                let num = d.loc.line.to_string();
                let pad = " ".repeat(num.len());
                writeln!(f, "{pad} |")?;
                writeln!(f, "{num} | {line}")?;
                let col = (d.loc.column as usize).saturating_sub(1);
                // underline the token that starts at the column
                let rest: String = line.chars().skip(col).collect();
                // (counted in chars: slicing `rest` by a byte count could split a character)
                let token: String = rest.chars().take_while(|&c| !matches!(c, ',' | '}' | ']' | '#')).collect();
                let width = token.trim_end().chars().count().max(1);
                let lead: String = line.chars().take(col).map(|c| if c == '\t' { '\t' } else { ' ' }).collect();
                writeln!(f, "{pad} | {lead}{}", "^".repeat(width))?;
            }
            if !d.help.is_empty() {
                writeln!(f, "  = help: {}", d.help)?;
            }
            writeln!(f)?;
        }
        let n = self.diagnostics.len();
        write!(f, "{n} error{}", if n == 1 { "" } else { "s" })
    }
}

impl std::error::Error for Report {}

/// Closest candidate by edit distance, for "did you mean" hints.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(&str, usize)> = None;
    for c in candidates {
        let d = edit_distance(word, c);
        if d <= (word.len().max(c.len()) / 3).max(2) && best.is_none_or(|(_, bd)| d < bd) {
            best = Some((c, d));
        }
    }
    best.map(|(c, _)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_file_line_column_source_and_help() {
        let f: Arc<str> = Arc::from("c.yaml");
        let mut r = Report::new();
        r.add_source(&f, "a: 1\nb: 12 furlongs\n");
        r.error(&Loc::new(&f, 2, 4), "unknown unit `furlongs`", "use mm");
        let s = r.to_string();
        assert!(s.contains("c.yaml:2:4"), "{s}");
        assert!(s.contains("2 | b: 12 furlongs"), "{s}");
        assert!(s.contains("^^^^^^^^^^^"), "{s}");
        assert!(s.contains("help: use mm"), "{s}");
        assert!(s.ends_with("1 error"));
    }

    #[test]
    fn suggests_close_names() {
        assert_eq!(closest("piston_aera", ["piston_area", "ring_area"]), Some("piston_area"));
        assert_eq!(closest("zzz", ["piston_area"]), None);
    }
}
