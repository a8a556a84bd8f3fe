//! `docs/format.md` cannot rot: its complete example is extracted and validated, every YAML
//! snippet in it parses, it documents every branch kind and every parameter the code declares
//! (and no parameter the code does not have), its unit table agrees with the unit parser, and
//! its sample `hydronet validate` output is what the validator prints.

mod common;
use hydronet::components::{ParamSpec, KINDS};
use hydronet::model::{
    load_circuit, load_component, ACCUMULATOR_PARAMS, BOUNDARY_PARAMS, CYLINDER_PARAMS, FLUID_PARAMS, TANK_PARAMS,
};
use hydronet::units::parse_quantity;
use std::collections::BTreeSet;
use std::sync::Arc;

fn doc() -> String {
    std::fs::read_to_string(common::root().join("docs/format.md")).expect("docs/format.md")
}

/// The lines of the section under `heading` (a whole heading line), up to the next heading of
/// the same or a higher level.
fn section<'a>(doc: &'a str, heading: &str) -> Vec<&'a str> {
    let level = heading.chars().take_while(|&c| c == '#').count();
    let mut lines = doc.lines().skip_while(|l| l.trim_end() != heading);
    assert!(lines.next().is_some(), "docs/format.md has no heading `{heading}`");
    let mut in_code = false;
    lines
        .take_while(|l| {
            if l.starts_with("```") {
                in_code = !in_code;
            }
            let h = l.chars().take_while(|&c| c == '#').count();
            in_code || !(h > 0 && h <= level && l.chars().nth(h) == Some(' '))
        })
        .collect()
}

/// Fenced code blocks of a language in some lines: (the line before the fence, the body).
fn blocks<'a>(lines: &[&'a str], lang: &str) -> Vec<(&'a str, String)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_end() == format!("```{lang}") {
            let before = if i > 0 { lines[i - 1] } else { "" };
            let mut body = String::new();
            i += 1;
            while i < lines.len() && lines[i].trim_end() != "```" {
                body.push_str(lines[i]);
                body.push('\n');
                i += 1;
            }
            out.push((before, body));
        }
        i += 1;
    }
    out
}

/// The first-column names (`| \`name\` | ...`) of the table rows in some lines.
fn table_names(lines: &[&str]) -> BTreeSet<String> {
    lines
        .iter()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`'))
        .filter(|(_, rest)| rest.trim_start().starts_with('|'))
        .map(|(name, _)| name.to_string())
        .collect()
}

fn names(params: &[ParamSpec]) -> BTreeSet<String> {
    params.iter().map(|p| p.name.to_string()).collect()
}

#[test]
fn the_complete_example_validates() {
    let doc = doc();
    let sec = section(&doc, "## A complete example");
    let files: Vec<(String, String)> = blocks(&sec, "yaml")
        .into_iter()
        .filter_map(|(before, body)| {
            let name = before.trim().strip_prefix("<!-- file: ")?.strip_suffix(" -->")?;
            Some((name.to_string(), body))
        })
        .collect();
    assert!(files.len() >= 2, "the complete example has `<!-- file: NAME -->` yaml blocks");
    let dir = common::temp_dir("docs-example");
    for (name, body) in &files {
        common::write(&dir, name, body);
    }
    let main = dir.join(&files[0].0);
    let c = load_circuit(&main)
        .unwrap_or_else(|r| panic!("the complete example in docs/format.md does not validate:\n{r}"));

    // what the page says it uses and what it flattens to
    assert!(!c.groups.is_empty(), "a parallel group");
    assert!(!c.cylinders.is_empty(), "a cylinder");
    assert!(c.nodes.iter().any(|n| n.kind.name() == "accumulator"), "an accumulator");
    assert!(c.branches.iter().any(|b| b.component.is_some()), "a component file");
    assert!(c.branches.iter().any(|b| b.name.contains('.')), "a sub-circuit instance");
    let text: String = section(&doc, "## A complete example").join("\n");
    for n in &c.nodes {
        assert!(text.contains(&format!("`{}`", n.name)), "the example's text does not name node `{}`", n.name);
    }
    for b in &c.branches {
        assert!(text.contains(&format!("`{}`", b.name)), "the example's text does not name branch `{}`", b.name);
    }
    for g in &c.groups {
        assert!(text.contains(&format!("`{}`", g.name)), "the example's text does not name group `{}`", g.name);
    }

    // the other files are valid on their own: circuits as sub-circuits, components as specs
    for (name, body) in &files[1..] {
        let p = dir.join(name);
        if body.contains("\ncircuit:") || body.starts_with("circuit:") || body.contains("\ncircuit: ") {
            load_circuit(&p).unwrap_or_else(|r| panic!("{name}:\n{r}"));
        } else {
            load_component(&p).unwrap_or_else(|r| panic!("{name}:\n{r}"));
        }
    }
}

#[test]
fn every_yaml_snippet_parses() {
    let doc = doc();
    let lines: Vec<&str> = doc.lines().collect();
    let all = blocks(&lines, "yaml");
    assert!(all.len() >= 6);
    let f: Arc<str> = Arc::from("docs/format.md");
    for (_, body) in all {
        if let Err(e) = hydronet::spec::tree::parse(&f, &body) {
            panic!("a yaml block of docs/format.md does not parse ({}:{}: {}):\n{body}", e.line, e.column, e.message);
        }
    }
}

#[test]
fn every_branch_kind_and_parameter_is_documented() {
    let doc = doc();
    for k in KINDS {
        let sec = section(&doc, &format!("#### `kind: {}`", k.name));
        let documented = table_names(&sec);
        let declared = names(k.params);
        assert_eq!(
            documented, declared,
            "docs/format.md, `kind: {}`: documented parameters differ from the declaration",
            k.name
        );
    }
}

#[test]
fn every_node_cylinder_and_fluid_parameter_is_documented() {
    let doc = doc();
    for (heading, params) in [
        ("#### `kind: boundary`", BOUNDARY_PARAMS),
        ("#### `kind: accumulator`", ACCUMULATOR_PARAMS),
        ("#### `kind: tank`", TANK_PARAMS),
        ("### Fluid", FLUID_PARAMS),
    ] {
        assert_eq!(table_names(&section(&doc, heading)), names(params), "docs/format.md, {heading}");
    }
    let mut cyl = names(CYLINDER_PARAMS);
    cyl.insert("piston".into());
    cyl.insert("rod".into());
    assert_eq!(table_names(&section(&doc, "### Cylinders")), cyl, "docs/format.md, ### Cylinders");
}

#[test]
fn the_unit_table_agrees_with_the_parser() {
    let doc = doc();
    let sec = section(&doc, "## Units");
    let mut rows = 0;
    for line in sec.iter().filter(|l| l.starts_with("| ") && !l.starts_with("| dimension") && !l.starts_with("|---")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let (dim_name, units) = (cells[1], cells[2]);
        let symbols: Vec<&str> = units.split('`').skip(1).step_by(2).collect();
        assert!(!symbols.is_empty(), "{line}");
        for sym in symbols {
            let q =
                parse_quantity(&format!("1 {sym}")).unwrap_or_else(|e| panic!("unit `{sym}` of docs/format.md: {e}"));
            assert_eq!(q.dim.name(), Some(dim_name), "unit `{sym}` is documented as a {dim_name}, but is a {}", q.dim);
        }
        rows += 1;
    }
    assert!(rows >= 15, "the unit table has {rows} rows");
}

#[test]
fn the_sample_validate_output_is_what_the_validator_prints() {
    let doc = doc();
    let sec = section(&doc, "### `hydronet validate`");
    let sample =
        blocks(&sec, "text").into_iter().map(|(_, b)| b).find(|b| b.starts_with("error:")).expect("a sample error");
    let fixture = common::root().join("tests/fixtures/bad/wrong_dimension.yaml");
    let report = load_circuit(&fixture).unwrap_err();
    let rendered = report.to_string().replace(&fixture.display().to_string(), "circuit.yaml");
    assert!(rendered.starts_with(&sample), "docs/format.md's sample:\n{sample}\nthe validator:\n{rendered}");
}
