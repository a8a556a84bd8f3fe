//! No input file may make the program panic (issue 2). The loader is fed arbitrary bytes,
//! arbitrary text, YAML-flavoured character soup and structure-aware mutations of a valid
//! circuit; it must return `Ok` or an `Err` report whose every diagnostic points into the
//! file it names (line >= 1, column >= 1, within the file), says how to fix it, and renders.
//! The unit parser gets arbitrary strings too.
//!
//! The recording reader, the bench reader and the vehicle loader get the same treatment
//! (arbitrary text and bytes, CSV-flavoured soup, mutations of a valid file), and the name
//! escaping of printed names arbitrary strings (issue 16).
//!
//! Case counts are modest so that the suite runs in seconds in release mode (it is the
//! bounded fuzz run of CI); raise `PROPTEST_CASES` to search longer.

mod common;
use hydronet::bench::BenchData;
use hydronet::model::{load_circuit, load_component};
use hydronet::recording::Recording;
use hydronet::spec::Report;
use hydronet::units::{parse_as, parse_quantity, parse_unit, Dim};
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::path::{Path, PathBuf};

/// A valid circuit using every section of the format (with the files it imports).
const BASE: &str = r#"circuit: fuzz_base
description: every section of the format
fluid: { density: 860 kg/m^3, kinematic_viscosity: 32 cSt }
import:
  sub: sub.yaml
  valve: valve.yaml
nodes:
  tank: { kind: tank, area: 0.1 m^2, level: 0.2 m }
  supply: { kind: boundary, pressure: 10 bar }
  acc:
    kind: accumulator
    precharge_pressure: 50 bar
    gas_volume: 2.5 L
    polytropic_exponent: 1.2
    pressure: 60 bar
  piston: chamber
  rod: chamber
  mid: junction
cylinders:
  cyl: { piston: piston, rod: rod, bore: 100 mm, rod_diameter: 50 mm, stroke: 250 mm, velocity: 0.1 m/s }
branches:
  feed: { component: valve, from: supply, to: mid }
  group:
    kind: parallel
    from: mid
    to: piston
    members:
      a: { kind: orifice, area: 10 mm^2 }
      b: { kind: orifice, area: 25 mm^2, discharge_coefficient: 0.7 }
  rod_feed: { kind: orifice, from: acc, to: rod, area: 2000 mm^2 }
  drain: { kind: orifice, from: mid, to: tank, area: 5 mm^2 }
instances:
  m:
    circuit: sub
    connect: { inlet: acc, outlet: tank }
    set: &s
      o.area: 12 mm^2
      x.pressure: 20 bar
"#;

const SUB: &str = r#"circuit: sub
ports: [inlet, outlet]
nodes:
  x: { kind: boundary, pressure: 15 bar }
branches:
  o: { kind: orifice, from: inlet, to: x, area: 10 mm^2 }
  p: { kind: orifice, from: x, to: outlet, area: 10 mm^2 }
"#;

const VALVE: &str = "component: valve\nkind: orifice\narea: 15 mm^2\ndischarge_coefficient: 0.65\n";

/// Tokens that break YAML or the format in interesting ways.
const POOL: &[&str] = &[
    "bar",
    "-1",
    ": [",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "kind: x",
    "1e999",
    "nan",
    ".nan",
    ".inf",
    "-.inf",
    "\"",
    "'",
    "\t",
    "~",
    "null",
    "-",
    "? ",
    "!!str",
    "!!binary",
    "!custom",
    "&a",
    "*a",
    "*undefined",
    "<<: *a",
    "<<:",
    "0x1F",
    "0o17",
    "1_000",
    "1e308 km^2",
    "-0",
    "1e-320 mm^2",
    "12 bar",
    "12 furlongs",
    "12 mm^99",
    "12 m^-128",
    "parallel",
    "members:",
    "circuit: sub",
    "component: valve",
    "junction",
    "chamber",
    "accumulator",
    "tank",
    "boundary",
    "port",
    "from:",
    "to:",
    "m.x",
    "m.o.area:",
    "...",
    "---",
    "%YAML 1.2",
    "|",
    ">",
    "#",
    "é",
    "🦀",
    "\u{3000}",
    "\u{feff}",
    "\u{2028}",
    "\u{85}",
    "\r",
    "\r\n",
    "\0",
    "[[[[[[[[[[[[[[[[",
    "{a: {b: {c: {d: {e: ",
    "- - - - - - - -",
    "sub.yaml",
    "valve.yaml",
    "fuzz.yaml",
    "../",
    "/",
    "y",
    "on",
    "yes",
    "true",
    "1.8",
    "0",
    "100 mm",
    "2.5 L",
    "400 mA",
    "1 L/min/bar",
];

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// Replace token `t` of line `l` (split at spaces) by a pool token.
    ReplaceToken(usize, usize, usize),
    /// Insert a pool token at character `c` of line `l`.
    InsertToken(usize, usize, usize),
    Indent(usize, usize),
    Dedent(usize),
    /// Cut the text at character `c` (a truncated file).
    Truncate(usize),
    /// Wrap the whole line in `n` levels of flow sequences.
    Nest(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = 1000usize; // indices are taken modulo the actual sizes
    prop_oneof![
        (0..n).prop_map(Mutation::DeleteLine),
        (0..n).prop_map(Mutation::DuplicateLine),
        (0..n, 0..n).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (0..n, 0..n, 0..POOL.len()).prop_map(|(l, t, p)| Mutation::ReplaceToken(l, t, p)),
        (0..n, 0..n, 0..POOL.len()).prop_map(|(l, c, p)| Mutation::InsertToken(l, c, p)),
        (0..n, 1..9usize).prop_map(|(l, k)| Mutation::Indent(l, k)),
        (0..n).prop_map(Mutation::Dedent),
        (0..4000usize).prop_map(Mutation::Truncate),
        (0..n, 1..400usize).prop_map(|(l, k)| Mutation::Nest(l, k)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    let len = lines.len().max(1);
    match *m {
        Mutation::DeleteLine(l) => {
            if !lines.is_empty() {
                lines.remove(l % len);
            }
        }
        Mutation::DuplicateLine(l) => {
            let l = l % len;
            let dup = lines[l].clone();
            lines.insert(l, dup);
        }
        Mutation::SwapLines(a, b) => lines.swap(a % len, b % len),
        Mutation::ReplaceToken(l, t, p) => {
            let l = l % len;
            let mut toks: Vec<String> = lines[l].split(' ').map(str::to_string).collect();
            let tl = toks.len();
            toks[t % tl] = POOL[p].to_string();
            lines[l] = toks.join(" ");
        }
        Mutation::InsertToken(l, c, p) => {
            let l = l % len;
            let chars: Vec<char> = lines[l].chars().collect();
            let c = c % (chars.len() + 1);
            let mut s: String = chars[..c].iter().collect();
            s.push_str(POOL[p]);
            s.extend(&chars[c..]);
            lines[l] = s;
        }
        Mutation::Indent(l, k) => {
            let l = l % len;
            lines[l] = format!("{}{}", " ".repeat(k), lines[l]);
        }
        Mutation::Dedent(l) => {
            let l = l % len;
            lines[l] = lines[l].trim_start().to_string();
        }
        Mutation::Truncate(c) => {
            let joined = lines.join("\n");
            let chars: Vec<char> = joined.chars().collect();
            return chars[..c % (chars.len() + 1)].iter().collect();
        }
        Mutation::Nest(l, k) => {
            let l = l % len;
            let line = lines[l].trim().to_string();
            lines[l] = format!("x{l}: {}{line}{}", "[".repeat(k), "]".repeat(k));
        }
    }
    lines.join("\n")
}

/// The character length of each line of `text`, with YAML 1.2's line breaks: `\n`, `\r\n`
/// and a lone `\r` (not the Unicode NEL, LS and PS, which YAML 1.1 also counted).
fn line_lengths(text: &str) -> Vec<usize> {
    text.replace("\r\n", "\n").split(['\n', '\r']).map(|l| l.chars().count()).collect()
}

/// The properties every result of the loader must have.
fn check_result(
    result: Result<hydronet::model::Circuit, Report>,
    files: &[(PathBuf, String)],
) -> Result<(), TestCaseError> {
    let Err(report) = result else { return Ok(()) };
    prop_assert!(!report.is_empty(), "an Err with no diagnostic");
    for d in &report.diagnostics {
        prop_assert!(d.loc.line >= 1 && d.loc.column >= 1, "{}: {}", d.loc, d.message);
        prop_assert!(!d.message.trim().is_empty(), "empty message at {}", d.loc);
        prop_assert!(!d.help.trim().is_empty(), "no help for `{}` at {}", d.message, d.loc);
        if let Some((_, text)) = files.iter().find(|(p, _)| p.display().to_string() == *d.loc.file) {
            let lens = line_lengths(text);
            // one past the last line: "unexpected end of file"
            prop_assert!(
                d.loc.line as usize <= lens.len() + 1,
                "{}: line beyond the file's {} lines: {}\n--- file:\n{text}",
                d.loc,
                lens.len(),
                d.message
            );
            let width = lens.get(d.loc.line as usize - 1).copied().unwrap_or(0);
            prop_assert!(
                d.loc.column as usize <= width + 1,
                "{}: column beyond the line ({width} characters): {}\n--- file:\n{text}",
                d.loc,
                d.message
            );
        }
    }
    // rendering quotes source lines and underlines columns: must not panic either
    let text = report.to_string();
    prop_assert!(text.contains("error: "));
    Ok(())
}

struct Dir {
    dir: PathBuf,
    main: PathBuf,
    sub: PathBuf,
}

fn setup(tag: &str) -> Dir {
    let dir = common::temp_dir(tag);
    let sub = common::write(&dir, "sub.yaml", SUB);
    common::write(&dir, "valve.yaml", VALVE);
    let main = common::write(&dir, "fuzz.yaml", BASE);
    Dir { dir, main, sub }
}

fn load_text(d: &Dir, text: &str) -> Result<(), TestCaseError> {
    load_texts(d, text, SUB, VALVE)
}

/// Write the circuit, its sub-circuit and its component file, and load the circuit.
fn load_texts(d: &Dir, main: &str, sub: &str, valve: &str) -> Result<(), TestCaseError> {
    std::fs::write(&d.main, main).unwrap();
    std::fs::write(&d.sub, sub).unwrap();
    std::fs::write(d.dir.join("valve.yaml"), valve).unwrap();
    let files = vec![
        (d.main.clone(), main.to_string()),
        (d.sub.clone(), sub.to_string()),
        (d.dir.join("valve.yaml"), valve.to_string()),
    ];
    check_result(load_circuit(&d.main), &files)
}

fn config(cases: u32) -> Config {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    Config { cases, failure_persistence: None, ..Config::default() }
}

#[test]
fn the_base_circuit_is_valid() {
    let d = setup("base");
    let c = load_circuit(&d.main).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(c.groups.len(), 1);
    assert_eq!(c.cylinders.len(), 1);
    assert!(c.node("m.x").is_some());
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let d = setup("bytes");
        std::fs::write(&d.main, &bytes).unwrap();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        check_result(load_circuit(&d.main), &[(d.main.clone(), text)])?;
    }

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        let d = setup("text");
        load_text(&d, &text)?;
    }

    #[test]
    fn yaml_flavoured_soup_never_panics(text in "[a-z_:{}\\[\\],. \\-\n#&*!|>'\"0-9\t?~%@`]{0,300}") {
        let d = setup("soup");
        load_text(&d, &text)?;
        load_text(&d, &format!("circuit: soup\n{text}"))?;
    }

    #[test]
    fn mutated_circuits_never_panic_and_report_inside_the_file(muts in proptest::collection::vec(mutation(), 1..5)) {
        let d = setup("mut");
        let mut text = BASE.to_string();
        for m in &muts {
            text = apply(&text, m);
        }
        load_text(&d, &text)?;
    }

    #[test]
    fn mutated_imports_never_panic_and_report_inside_their_files(
        sub_muts in proptest::collection::vec(mutation(), 0..4),
        valve_muts in proptest::collection::vec(mutation(), 0..3),
    ) {
        let d = setup("mut-imports");
        let (mut sub, mut valve) = (SUB.to_string(), VALVE.to_string());
        for m in &sub_muts {
            sub = apply(&sub, m);
        }
        for m in &valve_muts {
            valve = apply(&valve, m);
        }
        load_texts(&d, BASE, &sub, &valve)?;
    }

    #[test]
    fn arbitrary_component_files_never_panic(body in "[a-z_:{}\\[\\],. \\-\n0-9^/%]{0,200}", kind in prop::sample::select(vec!["orifice", "nc_valve", "check_valve", "relief_valve", "hose", "loss", "elbow", "pump", "leak", "nonsense"])) {
        let d = setup("comp");
        let text = format!("component: c\nkind: {kind}\n{body}");
        let p = common::write(&d.dir, "comp.yaml", &text);
        if let Err(r) = load_component(&p) {
            prop_assert!(!r.is_empty());
            for diag in &r.diagnostics {
                prop_assert!(diag.loc.line >= 1 && diag.loc.column >= 1);
            }
            let _ = r.to_string();
        }
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn parse_quantity_never_panics(text in any::<String>()) {
        let _ = parse_quantity(&text);
        let _ = parse_unit(&text, &text);
        for dim in [Dim::PRESSURE, Dim::AREA, Dim::DIMENSIONLESS, Dim::FLOW] {
            let _ = parse_as(&text, dim);
        }
    }

    #[test]
    fn unit_like_text_never_panics_and_errors_are_explained(
        text in "[-+]?[0-9.eE]{0,12} ?[a-zA-Z%^/*·0-9 -]{0,14}"
    ) {
        match parse_quantity(&text) {
            Ok(q) => prop_assert!(q.value.is_finite() || q.has_unit, "a bare number must be finite: {text:?} -> {q:?}"),
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                prop_assert!(!e.help().is_empty());
            }
        }
    }
}

#[test]
fn deep_nesting_and_alias_bombs_are_errors_not_crashes() {
    // on a thread of the size test threads (and many callers) get, so that a stack overflow
    // in a debug build shows here: nesting is limited to `tree::MAX_DEPTH` for this reason
    std::thread::Builder::new().stack_size(2 << 20).spawn(deep_inputs).unwrap().join().unwrap();
}

fn deep_inputs() {
    let d = setup("deep");
    let max = hydronet::spec::tree::MAX_DEPTH;
    // just inside and just outside the limit, in flow and in block style
    for n in [max - 2, max + 1] {
        let flow = format!("circuit: deep\nnodes: {}{}\n", "[{a: ".repeat(n / 2), "}]".repeat(n / 2));
        let block: String = std::iter::once("circuit: deep\nnodes:\n".to_string())
            .chain((1..n).map(|i| format!("{}k{i}:\n", "  ".repeat(i))))
            .collect();
        for text in [flow, block] {
            std::fs::write(&d.main, &text).unwrap();
            let r = load_circuit(&d.main).expect_err("not a circuit");
            let _ = r.to_string();
        }
    }
    let deep_flow = format!("circuit: deep\nnodes: {}{}\n", "[".repeat(5000), "]".repeat(5000));
    let deep_block = format!("circuit: deep\nnodes: {}a\n", "- ".repeat(20_000));
    let deep_map: String = std::iter::once("circuit: deep\nnodes:\n".to_string())
        .chain((1..400).map(|i| format!("{}k{i}:\n", "  ".repeat(i))))
        .collect();
    let mut laughs = String::from("circuit: laughs\na: &a [x, x, x, x, x, x, x, x, x]\n");
    for (prev, name) in ["a", "b", "c", "d", "e", "f", "g", "h"].iter().zip(["b", "c", "d", "e", "f", "g", "h", "i"]) {
        let refs = vec![format!("*{prev}"); 9].join(", ");
        laughs.push_str(&format!("{name}: &{name} [{refs}]\n"));
    }
    for text in [deep_flow, deep_block, deep_map, laughs] {
        std::fs::write(&d.main, &text).unwrap();
        let r = load_circuit(&d.main).expect_err("must be rejected");
        assert!(!r.is_empty());
        let _ = r.to_string();
    }
}

#[test]
fn a_directory_or_a_binary_file_is_an_error() {
    let d = setup("dir");
    assert!(load_circuit(&d.dir).is_err());
    assert!(load_circuit(Path::new("/dev/null")).is_err());
    let bin = common::write(&d.dir, "bin.yaml", "circuit: x\n");
    std::fs::write(&bin, [0xff, 0xfe, 0x00, 0x01, 0x80]).unwrap();
    assert!(load_circuit(&bin).is_err());
}

// ---- the recording reader, the bench reader and the vehicle loader (issue 16) ----------------

/// A valid recording: a time column, a unit-suffixed channel, a bare channel, a comment.
const RECORDING: &str = "# a drive\ntime [s],FL.cylinder.x [mm],RL.accumulator.p [bar],FL.manifold.compression.current\n0,0,113,0.4\n0.001,0.12,113.2,0.4\n0.002,0.31,113.5,0.4\n0.003,0.52,113.1,0.4\n";

/// Cells and lines that break a recording in interesting ways.
const CSV_POOL: &[&str] = &[
    "",
    ",",
    ",,",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "-0",
    "0x10",
    "1_000",
    "１",
    "1,5",
    "\"1\"",
    "time [s]",
    "t [ms]",
    "x [mm",
    "x mm]",
    "x [furlong]",
    "x [mm] y",
    "[bar]",
    "x [m^99]",
    "x [1/s^-128]",
    "#",
    "\r",
    "\t",
    "\0",
    "é",
    "🦀",
    "\u{feff}",
    "1e-320",
    "2e308",
    "0.0005",
    "0.001",
    "-1",
    "FL.cylinder.x [mm]",
];

/// The properties every result of the recording reader must have: a recording whose time
/// strictly increases with a finite value per channel and sample, or an error on a line of
/// the file (0 only for "empty file") that names the file and says what is wrong.
fn check_recording(text: &str) -> Result<(), TestCaseError> {
    let lines = text.lines().count();
    match Recording::parse(text, Path::new("rec.csv")) {
        Ok(r) => {
            prop_assert!(r.time.len() >= 2);
            prop_assert!(r.time.windows(2).all(|w| w[0] < w[1]), "time does not increase: {:?}", r.time);
            for c in &r.channels {
                prop_assert_eq!(c.values.len(), r.time.len(), "channel `{}`", c.name);
                prop_assert!(c.values.iter().all(|v| v.is_finite()), "channel `{}`: {:?}", c.name, c.values);
            }
        }
        Err(e) => {
            prop_assert!(e.line <= lines, "line {} of a {lines}-line file: {}", e.line, e.message);
            prop_assert!(!e.message.trim().is_empty());
            prop_assert!(e.to_string().starts_with("rec.csv"), "{e}");
        }
    }
    Ok(())
}

fn csv_mutation() -> impl Strategy<Value = (usize, usize, usize, bool)> {
    (0..50usize, 0..50usize, 0..CSV_POOL.len(), any::<bool>())
}

/// Replace (or insert before) cell `c` of line `l` by a pool token.
fn apply_csv(text: &str, (l, c, p, insert): (usize, usize, usize, bool)) -> String {
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    let l = l % lines.len();
    let mut cells: Vec<String> = lines[l].split(',').map(str::to_string).collect();
    let c = c % cells.len();
    if insert {
        cells.insert(c, CSV_POOL[p].to_string());
    } else {
        cells[c] = CSV_POOL[p].to_string();
    }
    lines[l] = cells.join(",");
    lines.join("\n")
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn arbitrary_text_as_a_recording_never_panics(text in any::<String>()) {
        check_recording(&text)?;
    }

    #[test]
    fn csv_flavoured_soup_as_a_recording_never_panics(body in "[-0-9a-z_.,\\[\\] /^*#e+\n\t]{0,300}") {
        check_recording(&format!("time [s],x [mm]\n{body}"))?;
    }

    #[test]
    fn mutated_recordings_never_panic_and_report_their_line(muts in proptest::collection::vec(csv_mutation(), 1..5)) {
        let mut text = RECORDING.to_string();
        for m in &muts {
            text = apply_csv(&text, *m);
        }
        check_recording(&text)?;
    }

    #[test]
    fn arbitrary_bytes_as_a_recording_file_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let d = common::temp_dir("rec-bytes");
        let p = d.join("rec.csv");
        std::fs::write(&p, &bytes).unwrap();
        match Recording::read(&p) {
            Ok(r) => prop_assert!(r.time.len() >= 2),
            Err(e) => prop_assert!(e.to_string().contains("rec.csv"), "{e}"),
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn bench_files_never_panic(body in "[-0-9a-z_.,: #\n]{0,300}") {
        for head in ["", "# test: flow ramp, current 400 mA\n", "flow_lpm,dp_bar\n", "time_s,flow_lpm,dp_bar,current_ma\n"] {
            let text = format!("{head}{body}");
            if let Err(e) = BenchData::parse(Path::new("bench/x_steady.csv"), &text) {
                prop_assert!(!e.to_string().trim().is_empty());
            }
        }
    }

}

proptest! {
    // each case copies the van and builds its four corners' kinematics: fewer cases
    #![proptest_config(config(48))]

    #[test]
    fn mutated_vehicle_files_never_panic_and_report_inside_their_files(muts in proptest::collection::vec(mutation(), 1..4), which in 0..3usize) {
        // the van's top file, its front axle or its chassis, mutated in a scratch copy
        let d = common::temp_dir("vehicle");
        let root = common::root();
        let files = ["van_ambulance.yaml", "van_ambulance/front_axle.yaml", "van_ambulance/chassis.yaml"];
        std::fs::create_dir_all(d.join("vehicles/van_ambulance")).unwrap();
        for f in ["van_ambulance.yaml", "van_ambulance/front_axle.yaml", "van_ambulance/rear_axle.yaml", "van_ambulance/chassis.yaml", "van_ambulance/fuel.yaml"] {
            std::fs::copy(root.join("vehicles").join(f), d.join("vehicles").join(f)).unwrap();
        }
        // the circuits it names, unchanged
        std::fs::create_dir_all(d.join("networks")).unwrap();
        std::fs::create_dir_all(d.join("components")).unwrap();
        for e in std::fs::read_dir(root.join("networks")).unwrap().chain(std::fs::read_dir(root.join("components")).unwrap()) {
            let p = e.unwrap().path();
            let sub = p.parent().unwrap().file_name().unwrap().to_owned();
            std::fs::copy(&p, d.join(sub).join(p.file_name().unwrap())).unwrap();
        }
        let target = d.join("vehicles").join(files[which]);
        let mut text = std::fs::read_to_string(&target).unwrap();
        for m in &muts {
            text = apply(&text, m);
        }
        std::fs::write(&target, &text).unwrap();
        if let Err(r) = hydronet::vehicle::load_vehicle(&d.join("vehicles/van_ambulance.yaml")) {
            prop_assert!(!r.is_empty());
            for diag in &r.diagnostics {
                prop_assert!(diag.loc.line >= 1 && diag.loc.column >= 1, "{}: {}", diag.loc, diag.message);
                if *diag.loc.file == *target.display().to_string() {
                    let lens = line_lengths(&text);
                    prop_assert!(diag.loc.line as usize <= lens.len() + 1, "{}: {}", diag.loc, diag.message);
                }
            }
            prop_assert!(r.to_string().contains("error: "));
        }
        let _ = std::fs::remove_dir_all(&d);
    }

}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn printed_names_carry_no_control_characters(name in any::<String>()) {
        let e = hydronet::spec::report::escape(&name);
        prop_assert!(!e.chars().any(|c| c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')), "{e:?}");
        // nothing is lost: a name without escapes prints as it is
        if !name.chars().any(|c| c.is_control() || c == '\\' || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' | '\u{2028}' | '\u{2029}')) {
            prop_assert_eq!(e.as_ref(), name.as_str());
        }
    }
}
