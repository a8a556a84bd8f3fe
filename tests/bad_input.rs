//! The bad-input suite: one malformed circuit per class of error in `tests/fixtures/bad/`,
//! each checked for its message, the file, line and column it is reported at, that the
//! rendered report quotes the file and says how to fix it, and (for the single-problem files)
//! that nothing else is reported. `hydronet validate` is run on every fixture too.
//!
//! Columns are 1-based and count characters. Where a problem is a *value* (a wrong unit, a
//! non-physical number, a missing node) it is reported at the value; where it is a *key*
//! (an unknown or duplicate field, a node without a branch) at the key; a missing parameter
//! at the name of the item that lacks it.

mod common;
use hydronet::model::load_circuit;
use hydronet::spec::Report;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One expected diagnostic: message fragment, line, column, and the file it is in (a path
/// relative to `tests/fixtures/bad/`; `None` means the fixture itself).
struct Expect {
    needle: &'static str,
    line: u32,
    column: u32,
    file: Option<&'static str>,
}

const fn at(needle: &'static str, line: u32, column: u32) -> Expect {
    Expect { needle, line, column, file: None }
}

const fn at_in(file: &'static str, needle: &'static str, line: u32, column: u32) -> Expect {
    Expect { needle, line, column, file: Some(file) }
}

struct Case {
    fixture: &'static str,
    expect: &'static [Expect],
    /// Exactly this many diagnostics (None: at least the expected ones).
    count: Option<usize>,
}

const CASES: &[Case] = &[
    // --- YAML syntax --------------------------------------------------------------------
    Case { fixture: "syntax_error.yaml", expect: &[at("did not find expected key", 4, 4)], count: Some(1) },
    Case { fixture: "syntax_unclosed_quote.yaml", expect: &[at("unclosed quote", 3, 39)], count: Some(1) },
    Case { fixture: "duplicate_key.yaml", expect: &[at("duplicate mapping key `area`", 11, 5)], count: Some(1) },
    // --- unknown kinds and fields -----------------------------------------------------------
    Case { fixture: "unknown_kind.yaml", expect: &[at("unknown component kind `orifise`", 6, 14)], count: Some(1) },
    Case { fixture: "unknown_node_kind.yaml", expect: &[at("unknown node kind `junktion`", 4, 8)], count: Some(1) },
    Case {
        fixture: "unknown_field_branch.yaml",
        // the misspelt field, and the required one it was meant to be
        expect: &[
            at("unknown field `aera` for branch `a` (orifice)", 6, 46),
            at("branch `a` (orifice) is missing `area`", 6, 3),
        ],
        count: Some(2),
    },
    Case {
        fixture: "unknown_field_node.yaml",
        expect: &[
            at("unknown field `precharge` for node `acc` (accumulator)", 6, 5),
            at("is missing `precharge_pressure`", 4, 3),
        ],
        count: Some(2),
    },
    Case {
        fixture: "unknown_field_cylinder.yaml",
        expect: &[at("unknown field `strok` for cylinder `cyl`", 7, 87)],
        count: Some(1),
    },
    Case {
        fixture: "unknown_field_top.yaml",
        // `branch:` instead of `branches:`: the nodes really have no branch then
        expect: &[
            at("unknown field `branch` in a circuit", 5, 1),
            at("node `supply` has no branch", 3, 3),
            at("node `mid` has no branch", 4, 3),
        ],
        count: Some(3),
    },
    Case {
        fixture: "component_unknown_field.yaml",
        expect: &[
            at_in("parts/valve_unknown_field.yaml", "unknown field `aera`", 3, 1),
            at("branch `a` (orifice) is missing `area`", 8, 3),
        ],
        count: Some(2),
    },
    // --- duplicate names -----------------------------------------------------------------
    Case {
        fixture: "duplicate_name_instance.yaml",
        expect: &[at("node `m.x` is inside the namespace of instance `m`", 7, 3)],
        count: Some(1),
    },
    Case {
        fixture: "duplicate_branch_instance.yaml",
        expect: &[at("branch `m.o` is inside the namespace of instance `m`", 8, 3)],
        count: Some(1),
    },
    Case {
        fixture: "duplicate_branch_group.yaml",
        expect: &[at("duplicate branch name `g.a`", 13, 3)],
        count: Some(1),
    },
    Case {
        fixture: "instance_namespace.yaml",
        // `m.inlet` would shadow the instance's port; `m.cyl` is in its namespace too
        expect: &[
            at("node `m.inlet` is inside the namespace of instance `m`", 7, 3),
            at("cylinder `m.cyl` is inside the namespace of instance `m`", 11, 3),
        ],
        count: Some(2),
    },
    Case {
        fixture: "instance_namespace_leak.yaml",
        // without the namespace check the sub-circuit's undeclared `y2` silently became the
        // parent's `m.y2`
        expect: &[
            at("node `m.y2` is inside the namespace of instance `m`", 7, 3),
            at_in("parts/sub_undeclared.yaml", "node `m.y2` does not exist", 8, 29),
        ],
        count: None,
    },
    // --- units and values ------------------------------------------------------------------
    Case {
        fixture: "missing_parameter.yaml",
        expect: &[at("branch `a` (orifice) is missing `area`", 6, 3)],
        count: Some(1),
    },
    Case {
        fixture: "wrong_dimension.yaml",
        expect: &[at("`area` of branch `a` (orifice) is `12 bar`, a pressure, but must be an area", 6, 52)],
        count: Some(1),
    },
    Case {
        fixture: "unknown_unit.yaml",
        expect: &[at("unknown unit `furlongs` in `12 furlongs`", 6, 52)],
        count: Some(1),
    },
    Case {
        fixture: "non_finite.yaml",
        expect: &[at("`1e308 km^2` is not a finite number", 6, 52), at("`1e999 mm^2` is not a finite number", 7, 52)],
        count: Some(2),
    },
    Case {
        fixture: "negative_area.yaml",
        expect: &[at("`area` of branch `a` (orifice) is -5 mm^2, which is not physical", 6, 52)],
        count: Some(1),
    },
    Case {
        fixture: "polytropic_exponent.yaml",
        expect: &[at("`polytropic_exponent` of node `acc` (accumulator) is 1.8, which is not physical", 8, 26)],
        count: Some(1),
    },
    Case {
        fixture: "accumulator_below_precharge.yaml",
        expect: &[at("starts at 40.0 bar, below its precharge of 50.0 bar", 4, 86)],
        count: Some(1),
    },
    Case {
        fixture: "ring_area_too_large.yaml",
        expect: &[at("ring area 80.00 cm^2 is not smaller than the piston area 78.50 cm^2", 11, 16)],
        count: Some(1),
    },
    Case {
        fixture: "rod_not_thinner_than_bore.yaml",
        expect: &[at(
            "the rod is not thinner than the piston, so the ring area (0.00 cm^2) is not smaller than the piston area",
            7,
            64,
        )],
        count: Some(1),
    },
    Case {
        fixture: "table_not_increasing.yaml",
        expect: &[at("`opening_vs_current` of branch `v` (nc_valve): x values must increase strictly", 14, 9)],
        count: Some(1),
    },
    // --- the graph -----------------------------------------------------------------------
    Case { fixture: "missing_node.yaml", expect: &[at("node `nowhere` does not exist", 7, 38)], count: Some(1) },
    Case { fixture: "node_without_branch.yaml", expect: &[at("node `lonely` has no branch", 5, 3)], count: Some(1) },
    Case {
        fixture: "no_pressure_reference.yaml",
        expect: &[at("nodes `left`, `right` form a part of the circuit with no pressure reference", 5, 3)],
        count: Some(1),
    },
    Case {
        fixture: "branch_to_itself.yaml",
        expect: &[at("branch `b` connects node `mid` to itself", 7, 38)],
        count: Some(1),
    },
    // --- imports, instances, overrides ----------------------------------------------------
    Case { fixture: "missing_import.yaml", expect: &[at("cannot read", 3, 10)], count: Some(1) },
    Case {
        fixture: "circular_import.yaml",
        expect: &[at_in("parts/circular_other.yaml", "imports itself", 5, 9)],
        count: None,
    },
    Case {
        fixture: "unconnected_port.yaml",
        expect: &[at("instance `m` leaves port `outlet` of `sub` unconnected", 10, 3)],
        count: Some(1),
    },
    Case { fixture: "connect_missing_node.yaml", expect: &[at("node `drian` does not exist", 7, 56)], count: Some(1) },
    Case {
        fixture: "override_names_nothing.yaml",
        expect: &[at("override names `q`, which is not in this instance", 12, 7)],
        count: Some(1),
    },
    Case {
        fixture: "override_wrong_dimension.yaml",
        expect: &[at("`area` of branch `m.o` (orifice) is `5 bar`, a pressure, but must be an area", 12, 15)],
        count: Some(1),
    },
    // --- everything at once ------------------------------------------------------------------
    Case {
        fixture: "several_errors.yaml",
        expect: &[
            at("node `lonely` has no branch", 7, 3),
            at("`polytropic_exponent` of node `acc` (accumulator) is 1.8", 8, 97),
            at("is `12 bar`, a pressure, but must be an area", 10, 52),
            at("unknown component kind `orifise`", 11, 14),
            at("node `nowhere` does not exist", 12, 38),
            at("`area` of branch `c` (orifice) is -5 mm^2", 12, 53),
            at("instance `m` leaves port `outlet` of `sub` unconnected", 14, 3),
        ],
        count: Some(7),
    },
];

fn bad_dir() -> PathBuf {
    common::root().join("tests/fixtures/bad")
}

fn good_dir() -> PathBuf {
    common::root().join("tests/fixtures/good")
}

fn describe(r: &Report) -> String {
    r.diagnostics.iter().map(|d| format!("  {}: {}\n", d.loc, d.message)).collect()
}

fn check_case(case: &Case) {
    let path = bad_dir().join(case.fixture);
    let report = match load_circuit(&path) {
        Ok(_) => panic!("{}: expected errors, but it loaded", case.fixture),
        Err(r) => r,
    };
    assert!(!report.is_empty(), "{}: an error with no diagnostic", case.fixture);
    for e in case.expect {
        let file = match e.file {
            Some(f) => bad_dir().join(f),
            None => path.clone(),
        };
        let file = file.display().to_string();
        let hit = report.diagnostics.iter().any(|d| {
            d.message.contains(e.needle) && d.loc.line == e.line && d.loc.column == e.column && *d.loc.file == *file
        });
        assert!(
            hit,
            "{}: no `{}` at {file}:{}:{}; got:\n{}",
            case.fixture,
            e.needle,
            e.line,
            e.column,
            describe(&report)
        );
        // the crate's own test helper agrees
        assert!(report.has(e.needle, e.line, e.column));
    }
    if let Some(n) = case.count {
        assert_eq!(report.len(), n, "{}: expected {n} diagnostics, got:\n{}", case.fixture, describe(&report));
    }
    // every diagnostic says how to fix it, and the rendering names file:line:column, quotes
    // the line and has a help line
    for d in &report.diagnostics {
        assert!(!d.help.trim().is_empty(), "{}: no help for `{}`", case.fixture, d.message);
        assert!(d.loc.line >= 1 && d.loc.column >= 1);
    }
    let text = report.to_string();
    let first = &case.expect[0];
    let first_file = first.file.map(|f| bad_dir().join(f)).unwrap_or(path.clone());
    let loc = format!("{}:{}:{}", first_file.display(), first.line, first.column);
    assert!(text.contains(&loc), "{}: rendering lacks {loc}:\n{text}", case.fixture);
    assert!(text.contains("= help: "), "{}: rendering lacks a help line:\n{text}", case.fixture);
    assert!(
        text.contains(&format!("{} | ", first.line)),
        "{}: rendering does not quote line {}:\n{text}",
        case.fixture,
        first.line
    );
    let n = report.len();
    assert!(text.ends_with(&format!("{n} error{}", if n == 1 { "" } else { "s" })), "{text}");
}

#[test]
fn every_fixture_reports_its_error_at_its_line_and_column() {
    let mut failures = Vec::new();
    for case in CASES {
        if let Err(e) = std::panic::catch_unwind(|| check_case(case)) {
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            failures.push(msg);
        }
    }
    assert!(failures.is_empty(), "{} of {} fixtures failed:\n\n{}", failures.len(), CASES.len(), failures.join("\n\n"));
}

#[test]
fn every_fixture_file_has_a_case() {
    let mut files: Vec<String> = std::fs::read_dir(bad_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    files.sort();
    for f in &files {
        assert!(CASES.iter().any(|c| c.fixture == f), "tests/fixtures/bad/{f} has no case in tests/bad_input.rs");
    }
    for c in CASES {
        assert!(files.iter().any(|f| f == c.fixture), "case {} has no fixture file", c.fixture);
    }
}

#[test]
fn the_file_with_several_errors_reports_them_all_in_one_run_sorted() {
    let report = load_circuit(&bad_dir().join("several_errors.yaml")).unwrap_err();
    let locs: Vec<(u32, u32)> = report.diagnostics.iter().map(|d| (d.loc.line, d.loc.column)).collect();
    let mut sorted = locs.clone();
    sorted.sort();
    assert_eq!(locs, sorted, "diagnostics are reported in file order");
    assert!(report.to_string().ends_with("7 errors"));
}

#[test]
fn good_fixtures_load() {
    for entry in std::fs::read_dir(good_dir()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "yaml") {
            if let Err(r) = load_circuit(&p) {
                panic!("{} should load:\n{r}", p.display());
            }
        }
    }
    // the sub-circuit the fixtures instantiate is valid on its own (its ports are open ends)
    load_circuit(&bad_dir().join("parts/sub.yaml")).unwrap_or_else(|r| panic!("{r}"));
}

#[test]
fn yaml_1_1_booleans_are_names_not_flags() {
    // `y`, `n`, `on`, `off` are true/false in YAML 1.1; hydronet reads YAML 1.2 booleans only,
    // so they can name nodes and branches
    let dir = common::temp_dir("bools");
    let p = common::write(
        &dir,
        "c.yaml",
        "circuit: bools\nnodes:\n  y: { kind: boundary, pressure: 10 bar }\n  on: junction\n  off: junction\nbranches:\n  n: { kind: orifice, from: y, to: on, area: 1 mm^2 }\n  no: { kind: orifice, from: on, to: off, area: 1 mm^2 }\n",
    );
    let c = load_circuit(&p).unwrap_or_else(|r| panic!("{r}"));
    assert!(c.node("y").is_some() && c.node("on").is_some() && c.node("off").is_some());
    assert_eq!(c.branches[c.branch("n").unwrap()].from, c.node("y").unwrap());
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let r = load_circuit(Path::new("/nonexistent/hydronet/circuit.yaml")).unwrap_err();
    assert!(r.diagnostics[0].message.contains("cannot read"), "{r}");
    assert!(r.to_string().contains("/nonexistent/hydronet/circuit.yaml:1:1"));
}

// ---- the command line ------------------------------------------------------------------

fn hydronet(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hydronet")).args(args).current_dir(common::root()).output().expect("run hydronet")
}

#[test]
fn validate_exits_nonzero_and_prints_file_line_column_for_every_fixture() {
    for case in CASES {
        let rel = format!("tests/fixtures/bad/{}", case.fixture);
        let out = hydronet(&["validate", &rel]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "validate {rel} succeeded");
        let e = &case.expect[0];
        let file = match e.file {
            Some(f) => format!("tests/fixtures/bad/{f}"),
            None => rel.clone(),
        };
        let loc = format!("{file}:{}:{}", e.line, e.column);
        assert!(stderr.contains(&loc), "validate {rel}: stderr lacks {loc}:\n{stderr}");
        assert!(stderr.contains(e.needle), "validate {rel}: stderr lacks `{}`:\n{stderr}", e.needle);
        assert!(stderr.contains("help: "), "{stderr}");
    }
}

#[test]
fn validate_accepts_a_good_file_and_checks_all_files_given() {
    let good = "tests/fixtures/good/two_orifices.yaml";
    let out = hydronet(&["validate", good]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ok: tests/fixtures/good/two_orifices.yaml"));

    // several files: every one is checked, the run fails if any does
    let out =
        hydronet(&["validate", "tests/fixtures/bad/missing_node.yaml", good, "tests/fixtures/bad/negative_area.yaml"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("tests/fixtures/bad/missing_node.yaml:7:38"), "{stderr}");
    assert!(stderr.contains("tests/fixtures/bad/negative_area.yaml:6:52"), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("ok: tests/fixtures/good/two_orifices.yaml"));
}

// ---- scoping rules the fixtures rely on ----------------------------------------------------

#[test]
fn a_parents_set_wins_over_its_sub_circuits_own() {
    let dir = common::temp_dir("override-order");
    common::write(
        &dir,
        "inner.yaml",
        "circuit: inner\nports: [a, b]\nbranches:\n  o: { kind: orifice, from: a, to: b, area: 10 mm^2 }\n",
    );
    common::write(&dir, "middle.yaml", "circuit: middle\nports: [a, b]\nimport: { inner: inner.yaml }\ninstances:\n  i: { circuit: inner, connect: { a: a, b: b }, set: { o.area: 20 mm^2 } }\n");
    let top = common::write(
        &dir,
        "top.yaml",
        "circuit: top\nimport: { middle: middle.yaml }\nnodes:\n  s: { kind: boundary, pressure: 10 bar }\n  t: { kind: boundary, pressure: 1 bar }\ninstances:\n  m: { circuit: middle, connect: { a: s, b: t }, set: { i.o.area: 30 mm^2 } }\n",
    );
    let c = load_circuit(&top).unwrap_or_else(|r| panic!("{r}"));
    let b = &c.branches[c.branch("m.i.o").unwrap()];
    let area = b.params.opt_num("area").unwrap();
    assert!((area - 30e-6).abs() < 1e-15, "the outermost `set` decides: {area}");
    // and without the parent's override the sub-circuit's own applies
    let top2 = common::write(
        &dir,
        "top2.yaml",
        &std::fs::read_to_string(&top).unwrap().replace(", set: { i.o.area: 30 mm^2 }", ""),
    );
    let c = load_circuit(&top2).unwrap_or_else(|r| panic!("{r}"));
    let area = c.branches[c.branch("m.i.o").unwrap()].params.opt_num("area").unwrap();
    assert!((area - 20e-6).abs() < 1e-15, "{area}");
}

#[test]
fn the_help_says_how_to_fix_it() {
    for (fixture, help) in [
        ("syntax_error.yaml", "check the indentation"),
        ("syntax_unclosed_quote.yaml", "end the quoted text"),
        ("duplicate_key.yaml", "every key may appear once in a mapping"),
        ("unknown_kind.yaml", "did you mean `orifice`?"),
        ("unknown_node_kind.yaml", "did you mean `junction`?"),
        ("unknown_field_branch.yaml", "did you mean `area`?"),
        ("unknown_field_cylinder.yaml", "did you mean `stroke`?"),
        ("unknown_field_top.yaml", "did you mean `branches`?"),
        ("duplicate_name_instance.yaml", "rename this node (e.g. `m_x`)"),
        ("missing_parameter.yaml", "add `area: 1 mm^2`"),
        ("wrong_dimension.yaml", "give an area, e.g. in mm^2"),
        ("unknown_unit.yaml", "known units include"),
        ("negative_area.yaml", "area must be greater than zero"),
        ("polytropic_exponent.yaml", "polytropic_exponent must be between 1 and 1.67"),
        ("ring_area_too_large.yaml", "it must lie between zero and the piston area"),
        ("missing_node.yaml", "declare `nowhere` under `nodes:`"),
        ("node_without_branch.yaml", "connect it with a branch, or remove it"),
        ("no_pressure_reference.yaml", "connect this part to an accumulator, a tank or a boundary node"),
        ("missing_import.yaml", "it is relative to the file that names it"),
        ("unconnected_port.yaml", "add `outlet: NODE` under `connect:`"),
        ("override_names_nothing.yaml", "did you mean `o`?"),
        ("table_not_increasing.yaml", "sort the rows by current"),
    ] {
        let r = load_circuit(&bad_dir().join(fixture)).unwrap_err();
        assert!(r.diagnostics.iter().any(|d| d.help.contains(help)), "{fixture}: no help containing `{help}`:\n{r}");
    }
}
