//! The vehicle file (`vehicles/ginaf_dakar_2008.yaml` and its subsystem files): the thesis's
//! figures come out of it in SI, and malformed vehicle files are reported at file, line and
//! column with a fix.

mod common;
use hydronet::vehicle::{load_vehicle, Corner, FuelMode, Inertia};

fn ginaf() -> hydronet::vehicle::VehicleData {
    load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap_or_else(|r| panic!("{r}"))
}

#[test]
fn the_shipped_truck_has_the_thesis_figures() {
    let v = ginaf();
    assert_eq!(v.name, "ginaf_dakar_2008");
    assert!((v.wheelbase - 4.40).abs() < 1e-12);
    assert!((v.speed - 77.0 / 3.6).abs() < 1e-12);
    assert!((v.total_mass() - 11200.0).abs() < 1e-9, "{}", v.total_mass());
    let cog = v.cog();
    // 1.845 m behind the front axle: the cylinder forces split 59/41 (eqs. 3.2-3.3) with the
    // fuel a little behind the rear axle (table 3.1's 1.76 m, 60/40, cannot hold as well:
    // docs/ginaf.md, derivation); chapter 6: 1.25 m high
    assert!((cog[0] + 1.845).abs() < 2e-3, "{cog:?}");
    assert!((cog[2] - 1.25).abs() < 5e-3, "{cog:?}");
    assert!((v.front.track - 2.10).abs() < 1e-12 && (v.rear.track - 2.10).abs() < 1e-12);
    assert!((v.front.tyre.radius - 0.64).abs() < 1e-12 && (v.front.tyre.stiffness - 600e3).abs() < 1e-6);
    assert_eq!(v.fuel.mode, FuelMode::Welded);
    assert!((v.fuel.mass - 700.0).abs() < 1e-12 && (v.fuel.stiffness - 1000.0).abs() < 1e-12);
    // eq. 6.2 box
    let Inertia::Box { mass, length, width, height } = v.chassis.inertia else { panic!("box inertia") };
    let j = v.chassis.inertia.tensor();
    assert!((j[(0, 0)] - mass / 12.0 * (width * width + height * height)).abs() < 1e-9);
    assert!((j[(1, 1)] - mass / 12.0 * (length * length + height * height)).abs() < 1e-9);
    // every corner has one cylinder
    let corners: Vec<Corner> = v.suspension.iter().flat_map(|u| u.cylinders.iter().map(|c| c.1)).collect();
    for c in Corner::ALL {
        assert_eq!(corners.iter().filter(|&&x| x == c).count(), 1);
    }
}

/// The file and the multibody module's built-in truck are the same data (the module's tests
/// use the built-in one; this keeps the two from drifting apart).
#[test]
fn the_file_gives_the_multibody_modules_truck() {
    let mut m = ginaf().mechanics();
    let mut built = hydronet::multibody::VehicleMechanics::ginaf_dakar_2008();
    // the file starts the truck 20 m down the road
    assert!((m.start_position - 20.0).abs() < 1e-12);
    m.start_position = built.start_position;
    // printed figures are rounded to 0.1 mm where the module computes them
    assert!(
        (m.chassis.cog[2] - built.chassis.cog[2]).abs() < 1e-4
            && (m.fuel.position[0] - built.fuel.position[0]).abs() < 1e-3
    );
    m.chassis.cog[2] = built.chassis.cog[2];
    m.fuel.position[0] = built.fuel.position[0];
    built.chassis.cog[0] = m.chassis.cog[0];
    // hydronet's standard gravity against the module's rounded 9.81
    assert!((m.gravity - built.gravity).abs() < 5e-4 * built.gravity);
    built.gravity = m.gravity;
    assert_eq!(m, built);
}

#[test]
fn right_is_left_mirrored_and_rear_is_front_rotated() {
    let v = ginaf();
    // every point of a corner, in one order
    let points = |h: hydronet::vehicle::Hardpoints| {
        vec![
            h.lower_axis[0],
            h.lower_axis[1],
            h.lower_ball_joint,
            h.upper_axis[0],
            h.upper_axis[1],
            h.upper_ball_joint,
            h.tie_rod_inner,
            h.tie_rod_outer,
            h.wheel_centre,
            h.cylinder_top,
            h.cylinder_bottom,
        ]
    };
    let fl = points(v.front.corner_hardpoints(true));
    let fr = points(v.front.corner_hardpoints(false));
    let rl = points(v.rear.corner_hardpoints(true));
    assert_eq!(fl.len(), 11);
    for k in 0..fl.len() {
        assert_eq!([fl[k][0], -fl[k][1], fl[k][2]], fr[k]);
        // 180 degrees about z maps (x, y) to (-x, -y): the rear-left corner is the front-right one turned
        assert!(
            (rl[k][0] - (-fr[k][0] - 4.40)).abs() < 1e-12
                && (rl[k][1] + fr[k][1]).abs() < 1e-12
                && rl[k][2] == fr[k][2]
        );
    }
}

/// Write the truck's files into a temp dir with one replacement in one file, and load.
fn load_with(file: &str, from: &str, to: &str) -> hydronet::spec::Report {
    let dir = common::temp_dir("vehicle_bad");
    let src = common::root().join("vehicles");
    std::fs::create_dir_all(dir.join("vehicles/ginaf_dakar_2008")).unwrap();
    for f in [
        "ginaf_dakar_2008.yaml",
        "ginaf_dakar_2008/chassis.yaml",
        "ginaf_dakar_2008/axle.yaml",
        "ginaf_dakar_2008/fuel.yaml",
    ] {
        let mut text = std::fs::read_to_string(src.join(f)).unwrap();
        if f == file {
            assert!(text.contains(from), "{from} not in {f}");
            text = text.replacen(from, to, 1);
        }
        std::fs::write(dir.join("vehicles").join(f), text).unwrap();
    }
    // the circuits the vehicle names
    std::fs::create_dir_all(dir.join("networks")).unwrap();
    for e in std::fs::read_dir(common::root().join("networks")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("networks").join(e.file_name())).unwrap();
    }
    match load_vehicle(&dir.join("vehicles/ginaf_dakar_2008.yaml")) {
        Ok(_) => panic!("loaded a bad vehicle ({file}: {from} -> {to})"),
        Err(r) => r,
    }
}

#[test]
fn bad_vehicle_files_are_reported_where_written() {
    // (file, from, to, message fragment, the text in the changed line the report points at)
    let cases: &[(&str, &str, &str, &str, &str)] = &[
        ("ginaf_dakar_2008.yaml", "wheelbase: 4.40 m", "wheelbase: 4.40 bar", "must be a length", "4.40 bar"),
        ("ginaf_dakar_2008.yaml", "speed: 77 km/h", "sped: 77 km/h", "unknown field `sped`", "sped"),
        (
            "ginaf_dakar_2008/axle.yaml",
            "tyre_stiffness: 600 kN/m",
            "tyre_stiffness: 600 kN",
            "must be a stiffness",
            "600 kN",
        ),
        (
            "ginaf_dakar_2008/axle.yaml",
            "[ 0.00 m, 1.05 m, 0.585 m]",
            "[ 0.00 m, 1.15 m, 0.585 m]",
            "gives a track of 2.3",
            "[ 0.00 m, 1.15",
        ),
        (
            "ginaf_dakar_2008/axle.yaml",
            "[ 0.00 m, 0.523 m, 1.12 m]",
            "[ 0.00 m, -0.523 m, 1.12 m]",
            "written for the left side",
            "[ 0.00 m, -0.523",
        ),
        (
            "ginaf_dakar_2008/axle.yaml",
            "  cylinder_bottom:",
            "  cylinder_bottm:",
            "unknown field `cylinder_bottm`",
            "cylinder_bottm",
        ),
        ("ginaf_dakar_2008/fuel.yaml", "mode: welded", "mode: sloshing", "must be `free` or `welded`", "sloshing"),
        (
            "ginaf_dakar_2008.yaml",
            "cylinders: { cylinder: FR }",
            "cylinders: { cylinder: FL }",
            "second cylinder",
            "cylinder: FL",
        ),
        ("ginaf_dakar_2008.yaml", "x: -4.40 m, rotated", "x: -4.00 m, rotated", "wheelbase is 4.4 m", "-4.00 m"),
        (
            "ginaf_dakar_2008.yaml",
            "chassis: ginaf_dakar_2008/chassis.yaml",
            "chassis: ginaf_dakar_2008/chasis.yaml",
            "cannot read",
            "ginaf_dakar_2008/chasis.yaml",
        ),
    ];
    for &(file, from, to, msg, at) in cases {
        let r = load_with(file, from, to);
        let text = r.to_string();
        let found = r
            .diagnostics
            .iter()
            .find(|d| d.message.contains(msg))
            .unwrap_or_else(|| panic!("{file}: `{to}`: no `{msg}` in\n{text}"));
        assert!(text.contains("help"), "no fix offered:\n{text}");
        let loc_file = found.loc.file.to_string();
        assert!(loc_file.ends_with(file), "{msg}: reported in {loc_file}, expected {file}\n{text}");
        let original = std::fs::read_to_string(common::root().join("vehicles").join(file)).unwrap();
        let (n, line) = original.lines().enumerate().find(|(_, l)| l.contains(from)).unwrap();
        let changed = line.replacen(from, to, 1);
        let col = changed[..changed.find(at).unwrap()].chars().count() as u32 + 1;
        assert_eq!((found.loc.line, found.loc.column), (n as u32 + 1, col), "{msg}\n{text}");
    }
}

/// `hydronet validate` takes every kind of file: the shipped vehicles, roads and experiments
/// pass, a broken road is reported at its line and column with a non-zero exit.
#[test]
fn validate_takes_vehicles_roads_and_experiments() {
    let bin = env!("CARGO_BIN_EXE_hydronet");
    let root = common::root();
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    for dir in ["vehicles", "roads", "experiments"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().map(|x| x == "yaml").unwrap_or(false) {
                files.push(p);
            }
        }
    }
    let out = std::process::Command::new(bin).arg("validate").args(&files).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("(road, 136 m)")
            && text.contains("(vehicle `ginaf_dakar_2008`)")
            && text.contains("experiment `flagship_ramp_77kmh`"),
        "{text}"
    );
    let dir = common::temp_dir("validate_road");
    let bad = common::write(&dir, "bad.yaml", "road:\n  kind: ramp\n  length: 6 bar\n  height: 25 cm\n");
    let out = std::process::Command::new(bin).arg("validate").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("bad.yaml:3:11") && err.contains("length"), "{err}");
}
