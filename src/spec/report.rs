//! Problems found in input files, each with file, line, column, what is wrong and how to fix
//! it, rendered with the offending source line the way rustc and miette do.

use super::tree::Loc;
use std::borrow::Cow;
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
            writeln!(f, "error: {}", escape(&d.message))?;
            writeln!(f, "  --> {}", escape(&d.loc.to_string()))?;
            if let Some(line) = self.source_line(&d.loc) {
                let num = d.loc.line.to_string();
                let pad = " ".repeat(num.len());
                writeln!(f, "{pad} |")?;
                // a tab stays a tab (the caret line below keeps it, to stay aligned); any other
                // control character is shown escaped
                writeln!(f, "{num} | {}", escape_text(&line))?;
                let col = (d.loc.column as usize).saturating_sub(1);
                // underline the token that starts at the column
                // (columns count the characters as written; an escaped character shows wider,
                // which can only shift the caret on a line that holds one)
                let rest: String = line.chars().skip(col).collect();
                // (counted in chars: slicing `rest` by a byte count could split a character)
                let token: String = rest.chars().take_while(|&c| !matches!(c, ',' | '}' | ']' | '#')).collect();
                let width = token.trim_end().chars().count().max(1);
                let lead: String = line.chars().take(col).map(|c| if c == '\t' { '\t' } else { ' ' }).collect();
                writeln!(f, "{pad} | {lead}{}", "^".repeat(width))?;
            }
            if !d.help.is_empty() {
                writeln!(f, "  = help: {}", escape(&d.help))?;
            }
            writeln!(f)?;
        }
        let n = self.diagnostics.len();
        write!(f, "{n} error{}", if n == 1 { "" } else { "s" })
    }
}

impl std::error::Error for Report {}

/// Whether `c` must not reach a terminal raw: C0 and C1 control characters (escape sequences,
/// line breaks, backspace, bell), DEL, and the bidirectional overrides and isolates that
/// reorder the text around them (U+202A..U+202E, U+2066..U+2069), and the line and paragraph
/// separators.
fn unsafe_char(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{2028}' | '\u{2029}')
}

fn push_escaped(out: &mut String, c: char) {
    match c {
        '\n' => out.push_str("\\n"),
        '\r' => out.push_str("\\r"),
        '\t' => out.push_str("\\t"),
        c if (c as u32) < 0x100 => out.push_str(&format!("\\x{:02x}", c as u32)),
        c => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
    }
}

/// A name from a file as it may be printed: every control character (an ANSI escape
/// sequence's ESC, a line break, a tab) and every bidirectional override written as a Rust
/// escape (`\x1b`, `\n`, `\u{202e}`), so that a name cannot colour, move or rewrite the
/// terminal or pass for two lines. Borrowed when there is nothing to escape. Every printing
/// path of names goes through this (the command line's tables and messages, the error
/// reports).
pub fn escape(name: &str) -> Cow<'_, str> {
    if !name.chars().any(unsafe_char) {
        return Cow::Borrowed(name);
    }
    let mut out = String::with_capacity(name.len() + 8);
    for c in name.chars() {
        if unsafe_char(c) {
            push_escaped(&mut out, c);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// A whole message (several lines) as it may be printed: as [`escape`], but line breaks and
/// tabs kept, so that the layout of a report stays while an escape sequence in it is shown
/// as text. For messages that were put together from names (the errors the command line
/// prints).
pub fn escape_text(text: &str) -> Cow<'_, str> {
    if !text.chars().any(|c| unsafe_char(c) && c != '\n' && c != '\t') {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) && c != '\n' && c != '\t' {
            push_escaped(&mut out, c);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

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
    fn escapes_what_would_drive_the_terminal() {
        assert!(matches!(escape("FL.cylinder"), Cow::Borrowed(_)));
        assert_eq!(escape("a\x1b[31mred\nb\u{202e}"), "a\\x1b[31mred\\nb\\u{202e}");
        assert_eq!(escape("\u{9b}2J"), "\\x9b2J");
        assert_eq!(escape_text("line one\n\tline \x1b[2J two"), "line one\n\tline \\x1b[2J two");
        let f: Arc<str> = Arc::from("c.yaml");
        let mut r = Report::new();
        r.add_source(&f, "nodes:\n  \"\\e[31mX\": junction\n");
        r.error(&Loc::new(&f, 2, 3), "node `\x1b[31mX` has no branch", "connect `\x1b[31mX`");
        let s = r.to_string();
        assert!(!s.contains('\x1b'), "{s:?}");
        assert!(s.contains("node `\\x1b[31mX` has no branch"), "{s}");
    }

    #[test]
    fn suggests_close_names() {
        assert_eq!(closest("piston_aera", ["piston_area", "ring_area"]), Some("piston_area"));
        assert_eq!(closest("zzz", ["piston_area"]), None);
    }
}
