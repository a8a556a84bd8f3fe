//! `hydronet new` (issue 7): the scaffolds validate and simulate as written, carry a comment
//! on every field, equal the shipped example van, and never overwrite a file.

mod common;
use hydronet::templates::{check_name, circuit_files, render, vehicle_files, write_new};
use hydronet::vehicle::run::prepare;
use std::process::Command;

fn hydronet(dir: &std::path::Path, args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_hydronet")).args(args).current_dir(dir).output().unwrap();
    (o.status.success(), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

/// Every line that sets a field (`key: value`, `key:` opening a block, a list entry) has a
/// comment, in every template file.
#[test]
fn every_field_has_a_comment() {
    let mut files = vehicle_files("my_van").unwrap();
    files.extend(circuit_files("my_corner").unwrap());
    for f in &files {
        for (i, line) in f.text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            assert!(t.contains(':') && line.contains(" #"), "{}:{}: `{line}` has no comment", f.path.display(), i + 1);
        }
    }
}

/// The scaffolded vehicle is the shipped example van: the same mechanics (masses,
/// hardpoints, geometry per axle, tyres) and, after the ride-height control, the same static
/// pressures; its files load and its circuits validate.
#[test]
fn the_vehicle_scaffold_is_the_example_van() {
    let dir = common::temp_dir("new-vehicle");
    write_new(&dir, &vehicle_files("my_van").unwrap()).unwrap();
    let mine = hydronet::vehicle::load_vehicle(&dir.join("my_van.yaml")).unwrap_or_else(|r| panic!("{r}"));
    let van = hydronet::vehicle::load_vehicle(&common::root().join("vehicles/van_ambulance.yaml")).unwrap();
    assert_eq!(mine.mechanics(), van.mechanics());
    let (a, b) = (prepare(mine, &hydronet::road::Flat).unwrap(), prepare(van, &hydronet::road::Flat).unwrap());
    assert_eq!(a.static_pressures.len(), 4);
    for (x, y) in a.static_pressures.iter().zip(&b.static_pressures) {
        assert!((x.2 - y.2).abs() < 1e-6 * y.2, "{x:?} vs {y:?}");
    }
    for (x, y) in a.circuits.iter().zip(&b.circuits) {
        assert_eq!(x.branches.len(), y.branches.len());
        assert_eq!(x.cylinders[0].piston_area, y.cylinders[0].piston_area);
        assert_eq!(x.cylinders[0].ring_area, y.cylinders[0].ring_area);
        assert_eq!(x.cylinders[0].stroke, y.cylinders[0].stroke);
    }
}

/// Out of the box: `hydronet validate` accepts both scaffolds, the circuit simulates under a
/// sine input and the vehicle drives over the ramp.
#[test]
fn scaffolds_validate_and_simulate() {
    let dir = common::temp_dir("new-cli");
    std::fs::copy(common::root().join("roads/ramp.yaml"), dir.join("ramp.yaml")).unwrap();
    for args in [
        vec!["new", "vehicle", "my_van"],
        vec!["new", "circuit", "my_corner", "-o", "circuits"],
        vec!["validate", "my_van.yaml", "circuits/my_corner.yaml"],
        vec![
            "simulate",
            "circuits/my_corner.yaml",
            "--input",
            "sine:20mm:1.5Hz",
            "--duration",
            "1 s",
            "-o",
            "corner.csv",
        ],
        vec!["simulate", "my_van.yaml", "--road", "ramp.yaml", "--duration", "2 s", "-o", "ramp.csv"],
    ] {
        let (ok, out) = hydronet(&dir, &args);
        assert!(ok, "hydronet {}: {out}", args.join(" "));
    }
    assert!(dir.join("ramp.csv").exists() && dir.join("corner.csv").exists());
}

/// An existing file is never overwritten: the error names it, and nothing else is written.
#[test]
fn never_overwrites() {
    let dir = common::temp_dir("new-exists");
    std::fs::create_dir_all(dir.join("my_van")).unwrap();
    std::fs::write(dir.join("my_van/fuel.yaml"), "mine").unwrap();
    let e = write_new(&dir, &vehicle_files("my_van").unwrap()).unwrap_err();
    assert!(e.contains("will not overwrite") && e.contains("fuel.yaml"), "{e}");
    assert_eq!(std::fs::read_to_string(dir.join("my_van/fuel.yaml")).unwrap(), "mine");
    assert!(!dir.join("my_van.yaml").exists() && !dir.join("my_van/chassis.yaml").exists());
    let (ok, out) = hydronet(&dir, &["new", "vehicle", "my_van"]);
    assert!(!ok && out.contains("will not overwrite"), "{out}");
}

/// Names must be file names; placeholders must all be filled.
#[test]
fn bad_names_and_placeholders_are_errors() {
    for bad in ["", "../x", "a/b", "1van", "my van"] {
        assert!(check_name(bad).is_err() && vehicle_files(bad).is_err() && circuit_files(bad).is_err(), "{bad}");
    }
    assert!(check_name("my_van-2").is_ok());
    assert!(render("a: {{x}}", &[]).is_err());
    assert!(render("a: {{x", &[("x", "1")]).is_err());
    // a placeholder followed by spaces keeps the comment's column
    assert_eq!(render("a: {{x}}     # c", &[("x", "12")]).unwrap(), "a: 12        # c");
    assert_eq!(render("a: {{x}} # c", &[("x", "a long value")]).unwrap(), "a: a long value # c");
}

/// `hydronet new vehicle NAME -o DIR` writes into DIR, not into DIR/NAME/ (issue 19: `-o
/// my_van` nested `my_van/my_van/`): DIR is the vehicle's folder, its top file and subsystem
/// files side by side; the vehicle loads and is the same as the default layout's.
#[test]
fn new_vehicle_with_an_output_folder_writes_into_it() {
    let dir = common::temp_dir("new-vehicle-o");
    let (ok, out) = hydronet(&dir, &["new", "vehicle", "my_van", "-o", "my_van"]);
    assert!(ok, "{out}");
    for f in [
        "my_van.yaml",
        "chassis.yaml",
        "front_axle.yaml",
        "rear_axle.yaml",
        "fuel.yaml",
        "front_corner.yaml",
        "rear_corner.yaml",
    ] {
        assert!(dir.join("my_van").join(f).is_file(), "my_van/{f} missing: {out}");
    }
    assert!(!dir.join("my_van/my_van").exists(), "nested: {out}");
    let (ok, out) = hydronet(&dir, &["validate", "my_van/my_van.yaml"]);
    assert!(ok, "{out}");
    let flat = hydronet::vehicle::load_vehicle(&dir.join("my_van/my_van.yaml")).unwrap_or_else(|r| panic!("{r}"));
    let nested_dir = common::temp_dir("new-vehicle-nested");
    write_new(&nested_dir, &vehicle_files("my_van").unwrap()).unwrap();
    let nested = hydronet::vehicle::load_vehicle(&nested_dir.join("my_van.yaml")).unwrap();
    assert_eq!(flat.mechanics(), nested.mechanics());
}
