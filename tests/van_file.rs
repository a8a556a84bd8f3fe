//! The van's vehicle file: `geometry:` per axle and McPherson hardpoints, with located errors
//! (file, line, column and a fix) for the new mistakes a McPherson axle allows.

mod common;
use hydronet::multibody::Geometry;
use hydronet::vehicle::load_vehicle;

/// The van's files in a temp dir with one replacement in one file.
fn load_with(file: &str, from: &str, to: &str) -> Result<hydronet::vehicle::VehicleData, hydronet::spec::Report> {
    let dir = common::temp_dir("van_bad");
    let src = common::root().join("vehicles");
    std::fs::create_dir_all(dir.join("vehicles/van_ambulance")).unwrap();
    for f in [
        "van_ambulance.yaml",
        "van_ambulance/chassis.yaml",
        "van_ambulance/front_axle.yaml",
        "van_ambulance/rear_axle.yaml",
        "van_ambulance/fuel.yaml",
    ] {
        let mut text = std::fs::read_to_string(src.join(f)).unwrap();
        if f == file {
            assert!(text.contains(from), "{from} not in {f}");
            text = text.replacen(from, to, 1);
        }
        std::fs::write(dir.join("vehicles").join(f), text).unwrap();
    }
    std::fs::create_dir_all(dir.join("networks")).unwrap();
    std::fs::create_dir_all(dir.join("components")).unwrap();
    for f in ["networks/van_front_corner.yaml", "networks/van_rear_corner.yaml", "components/cv1.yaml"] {
        std::fs::copy(common::root().join(f), dir.join(f)).unwrap();
    }
    load_vehicle(&dir.join("vehicles/van_ambulance.yaml"))
}

#[test]
fn the_van_file_reads_its_geometries() {
    let v = load_with("van_ambulance.yaml", "", "").unwrap();
    assert_eq!(
        (v.front.hardpoints.geometry, v.rear.hardpoints.geometry),
        (Geometry::McPherson, Geometry::DoubleWishbone)
    );
    assert!((v.total_mass() - 4500.0).abs() < 1e-9);
    // the strut's ends are the cylinder's; the unused upper-arm slots hold the top mount
    let h = &v.front.hardpoints;
    assert_eq!(h.cylinder_top, [-0.02, 0.62, 0.90]);
    assert_eq!(h.cylinder_bottom, [0.0, 0.70, 0.42]);
    assert_eq!(h.upper_ball_joint, h.cylinder_top);
    let m = v.mechanics();
    assert_eq!(m.front.hardpoints.geometry, Geometry::McPherson);
    assert_eq!(m.rear.hardpoints.geometry, Geometry::DoubleWishbone);
    // without `geometry:` an axle is a double wishbone (the GINAF files have none)
    let g = load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    assert_eq!(
        (g.front.hardpoints.geometry, g.rear.hardpoints.geometry),
        (Geometry::DoubleWishbone, Geometry::DoubleWishbone)
    );
}

#[test]
fn mcpherson_mistakes_are_reported_where_written() {
    // (file, from, to, message fragment, the text in the changed line the report points at)
    let cases: &[(&str, &str, &str, &str, &str)] = &[
        (
            "van_ambulance/front_axle.yaml",
            "geometry: mcpherson",
            "geometry: macpherson",
            "must be `double_wishbone` or `mcpherson`",
            "macpherson",
        ),
        // a McPherson axle has no upper arm
        (
            "van_ambulance/front_axle.yaml",
            "  strut_top:",
            "  upper_ball_joint:",
            "unknown field `upper_ball_joint`",
            "upper_ball_joint",
        ),
        (
            "van_ambulance/front_axle.yaml",
            "[-0.02 m, 0.62 m, 0.90 m]",
            "[-0.02 m, 0.62 m, 0.90 mm/s]",
            "must be a length",
            "0.90 mm/s",
        ),
        // the double wishbone's names on a McPherson axle, and the reverse
        ("van_ambulance/rear_axle.yaml", "  cylinder_top:", "  strut_top:", "unknown field `strut_top`", "strut_top"),
    ];
    for &(file, from, to, msg, at) in cases {
        let r = load_with(file, from, to).err().unwrap_or_else(|| panic!("loaded a bad van ({file}: {from} -> {to})"));
        let text = r.to_string();
        let found = r
            .diagnostics
            .iter()
            .find(|d| d.message.contains(msg))
            .unwrap_or_else(|| panic!("{file}: `{to}`: no `{msg}` in\n{text}"));
        assert!(text.contains("help"), "no fix offered:\n{text}");
        assert!(found.loc.file.to_string().ends_with(file), "{msg}: reported in {}\n{text}", found.loc.file);
        let original = std::fs::read_to_string(common::root().join("vehicles").join(file)).unwrap();
        let (n, line) = original.lines().enumerate().find(|(_, l)| l.contains(from)).unwrap();
        let changed = line.replacen(from, to, 1);
        let col = changed[..changed.find(at).unwrap()].chars().count() as u32 + 1;
        assert_eq!((found.loc.line, found.loc.column), (n as u32 + 1, col), "{msg}\n{text}");
    }
    // a missing McPherson hardpoint is named, with the McPherson names in the help
    let r =
        load_with("van_ambulance/front_axle.yaml", "  strut_bottom:     [ 0.00 m, 0.70 m, 0.42 m]", "").err().unwrap();
    assert!(r.to_string().contains("hardpoint `strut_bottom` is missing"), "{r}");
    // a strut whose lower mount is its top mount: an error from the kinematics, not a panic
    let v =
        load_with("van_ambulance/front_axle.yaml", "[ 0.00 m, 0.70 m, 0.42 m]", "[-0.02 m, 0.62 m, 0.90 m]").unwrap();
    let e = hydronet::multibody::Vehicle::new(&v.mechanics()).unwrap_err();
    assert!(e.contains("corner FL") && e.contains("strut"), "{e}");
}
