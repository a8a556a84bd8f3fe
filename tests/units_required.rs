//! Issue 21, what a first-time author hits: a dimensional field without a unit is an error at
//! its file:line:column with the unit it expects; a misspelt field gets "did you mean" (also
//! for an abbreviation) without the follow-on "missing" error; values far outside a part's
//! usual range are warned about; an accumulator may be given by its static gas volume.

mod common;
use hydronet::model::{load_circuit, params::plausibility, NodeKind};

const STRUT: &str = "circuit: strut
nodes:
  piston: chamber
  rod: chamber
  acc: { kind: accumulator, precharge_pressure: 40 bar, ACC }
cylinders:
  strut: { piston: piston, rod: rod, CYL, stroke: 300 mm }
branches:
  a: { kind: orifice, from: piston, to: acc, area: 80 mm^2 }
  b: { kind: orifice, from: acc, to: rod, area: 40 mm^2 }
";

fn write(tag: &str, cyl: &str, acc: &str) -> std::path::PathBuf {
    let d = common::temp_dir(tag);
    common::write(&d, "strut.yaml", &STRUT.replace("CYL", cyl).replace("ACC", acc))
}

const ACC: &str = "static_gas_volume: 1.2 L, pressure: 9.25 MPa";

#[test]
fn a_bare_dimensional_number_is_an_error_with_the_unit_it_expects() {
    let r = load_circuit(&write("bare", "bore: 110, rod_diameter: 90 mm", ACC)).unwrap_err();
    let text = r.to_string();
    assert_eq!(r.len(), 1, "{text}");
    // line 7, column of the value `110`
    assert!(r.has("`bore` of cylinder `strut` is `110` without a unit", 7, 44), "{text}");
    assert!(text.contains("would be read as 110 m"), "{text}");
    assert!(text.contains("`bore: 110 mm`"), "{text}");
    // a quoted bare number too, and a pressure
    let r = load_circuit(&write(
        "bare_p",
        "bore: 110 mm, rod_diameter: 90 mm",
        "static_gas_volume: 1.2 L, pressure: \"92.5\"",
    ))
    .unwrap_err();
    assert!(r.to_string().contains("`pressure: 92.5 bar`"), "{r}");
    // zero is zero in every unit, and a dimensionless field takes a bare number
    load_circuit(&write("zero", "bore: 110 mm, rod_diameter: 90 mm, position: 0, static_rate: 0.2", ACC))
        .unwrap_or_else(|r| panic!("{r}"));
}

#[test]
fn a_misspelt_or_abbreviated_field_gets_did_you_mean_and_no_follow_on_error() {
    let r = load_circuit(&write("typo", "bore: 110 mm, rod_dia: 90 mm", ACC)).unwrap_err();
    let text = r.to_string();
    assert_eq!(r.len(), 1, "one error, not four: {text}");
    assert!(r.has("unknown field `rod_dia` for cylinder `strut`", 7, 52), "{text}");
    assert!(text.contains("did you mean `rod_diameter`?"), "{text}");
    let r = load_circuit(&write("typo2", "bore: 110 mm, rod_diamter: 90 mm", ACC)).unwrap_err();
    assert!(r.to_string().contains("did you mean `rod_diameter`?"), "{r}");
    let r =
        load_circuit(&write("typo3", "bore: 110 mm, rod_diameter: 90 mm", "static_gas_vol: 1.2 L, pressure: 9.25 MPa"))
            .unwrap_err();
    assert!(r.to_string().contains("did you mean `static_gas_volume`?"), "{r}");
    assert_eq!(r.len(), 1, "{r}");
}

#[test]
fn values_far_outside_a_parts_range_are_warned_about() {
    let c = load_circuit(&write("huge", "bore: 110 m, rod_diameter: 90 mm", ACC)).unwrap_or_else(|r| panic!("{r}"));
    let w = plausibility(&c);
    assert_eq!(w.len(), 1, "{w:?}"); // the bore (the rod is 90 mm)
    assert!(w[0].1.contains("the bore of cylinder `strut` is 110000 mm"), "{w:?}");
    assert_eq!((w[0].0.line, w[0].0.column), (7, 3));
    let c = load_circuit(&write("fine", "bore: 110 mm, rod_diameter: 90 mm", ACC)).unwrap();
    assert!(plausibility(&c).is_empty(), "{:?}", plausibility(&c));
    let c = load_circuit(&write(
        "tiny",
        "bore: 110 mm, rod_diameter: 90 mm",
        "static_gas_volume: 1.2 mm^3, pressure: 9.25 MPa",
    ))
    .unwrap();
    assert!(
        plausibility(&c).iter().any(|(_, m)| m.contains("gas volume of accumulator `acc`")),
        "{:?}",
        plausibility(&c)
    );
}

#[test]
fn an_accumulator_by_its_static_gas_volume() {
    let c = load_circuit(&write("vs", "bore: 110 mm, rod_diameter: 90 mm", ACC)).unwrap();
    let NodeKind::Accumulator(a) = &c.nodes[c.node("acc").unwrap()].kind else { panic!() };
    // isothermal charging: V0 p0 = V_s p_s
    assert!((a.gas_volume - 1.2e-3 * 92.5 / 40.0).abs() < 1e-15);
    assert!((a.static_gas_volume() - 1.2e-3).abs() < 1e-15);
    let r = load_circuit(&write(
        "both",
        "bore: 110 mm, rod_diameter: 90 mm",
        "gas_volume: 2 L, static_gas_volume: 1.2 L, pressure: 9.25 MPa",
    ))
    .unwrap_err();
    assert!(r.to_string().contains("both `gas_volume` and `static_gas_volume`"), "{r}");
    let r = load_circuit(&write("neither", "bore: 110 mm, rod_diameter: 90 mm", "pressure: 9.25 MPa")).unwrap_err();
    assert!(r.to_string().contains("missing `gas_volume` (or `static_gas_volume`)"), "{r}");
}

/// `hydronet ARGS`, its exit code and its stderr.
fn hydronet(args: &[&str]) -> (Option<i32>, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .current_dir(common::root())
        .args(args)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn command_line_quantities_are_parsed_by_clap_with_the_unit_help() {
    // a bare number and a pressure for a speed: refused while the arguments are parsed (clap's
    // usage error, exit 2) before any file is read, with the unit the option expects
    let vehicle = ["simulate", "vehicles/ginaf_dakar_2008.yaml", "--road", "roads/ramp.yaml", "-o", "/dev/null"];
    for (speed, says) in [("77", "`77` has no unit"), ("3bar", "`3bar` is a pressure, but a velocity is expected")] {
        let (code, err) = hydronet(&[&vehicle[..], &["--speed", speed]].concat());
        assert_eq!(code, Some(2), "--speed {speed}: {err}");
        assert!(err.contains("'--speed <SPEED>'") && err.contains(says), "--speed {speed}: {err}");
        assert!(err.contains("give a velocity, e.g. in m/s, mm/s, km/h"), "--speed {speed}: {err}");
    }
    // each quantity option has its dimension: a time for --dt, a mass for --corner-mass
    let (code, err) = hydronet(&["simulate", "x.yaml", "--dt", "2mm", "-o", "/dev/null"]);
    assert!(code == Some(2) && err.contains("`2mm` is a length, but a time is expected"), "{err}");
    let (code, err) = hydronet(&["characterize", "x.yaml", "--corner-mass", "2952", "--installation-ratio", "1"]);
    assert!(code == Some(2) && err.contains("`2952` has no unit") && err.contains("give a mass"), "{err}");
    // `simulate --help` says how quantities are written, and that a bare number is refused
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet")).args(["simulate", "--help"]).output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for example in
        ["`125 bar`", "`2.5 L`", "`50 L/min`", "`12 mm`", "A bare number is refused where a unit is required"]
    {
        assert!(help.contains(example), "no {example} in `simulate --help`:\n{help}");
    }
    assert!(!help.contains("(issue"), "{help}");
}
