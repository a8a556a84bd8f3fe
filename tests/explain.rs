//! `hydronet explain`: parts of the hydraulic graph, design-load figures and warnings.

mod common;
use hydronet::explain::explain_circuit;
use hydronet::model::load_circuit;
use std::path::Path;

fn shipped(name: &str) -> hydronet::model::Circuit {
    load_circuit(&common::root().join("networks").join(name)).unwrap()
}

#[test]
fn independent_and_interconnected_parts() {
    let e = explain_circuit(&shipped("ginaf_front_corner.yaml"));
    assert_eq!(e.parts.len(), 1);
    assert!(!e.parts[0].interconnected() && e.parts[0].cylinders == ["cylinder"]);
    let e = explain_circuit(&shipped("ginaf_rear_axle.yaml"));
    assert_eq!(e.parts.len(), 1);
    assert!(e.parts[0].interconnected());
    assert_eq!(e.parts[0].accumulators, ["RL.accumulator", "RR.accumulator"]);
    let e = explain_circuit(&shipped("ginaf_suspension_box.yaml"));
    let inter: Vec<bool> = e.parts.iter().map(|p| p.interconnected()).collect();
    assert_eq!(e.parts.len(), 3, "{:?}", e.parts);
    assert_eq!(inter.iter().filter(|&&x| x).count(), 1);
    // design load: eq. 3.1's pressures and the gas-spring stiffness n p A^2 / V
    let front = explain_circuit(&shipped("ginaf_front_corner.yaml"));
    let s = &front.springs[0];
    assert!((s.static_pressure - 125e5).abs() < 1.0);
    assert!(
        (s.stiffness - 1.2 * s.static_pressure * s.stamp_area.powi(2) / s.static_gas_volume).abs() < 1e-6 * s.stiffness
    );
    let text = front.to_string();
    assert!(text.contains("independent") && text.contains("125.0 bar"), "{text}");
}

/// A copy of the shipped front corner with one replacement, loaded from a temp folder.
fn front_with(from: &str, to: &str) -> hydronet::model::Circuit {
    let dir = common::temp_dir("explain");
    for sub in ["networks", "components"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
        for e in std::fs::read_dir(common::root().join(sub)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), dir.join(sub).join(e.file_name())).unwrap();
        }
    }
    let p = dir.join("networks/ginaf_front_corner.yaml");
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains(from));
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    load_circuit(Path::new(&p)).unwrap_or_else(|r| panic!("{r}"))
}

#[test]
fn a_small_accumulator_is_reported_as_bottoming_out() {
    let e = explain_circuit(&shipped("ginaf_front_corner.yaml"));
    assert!(!e.warnings.iter().any(|w| w.contains("bottoms out") || w.contains("empties")), "{:?}", e.warnings);
    // 1.2 L at 50 bar: 0.48 L of gas at 125 bar, against 0.385 L pushed in at the bump stop
    let e = explain_circuit(&front_with("gas_volume: 2.5 L", "gas_volume: 1.2 L"));
    assert!(e.warnings.iter().any(|w| w.contains("nearly bottoms out")), "{:?}", e.warnings);
    // 0.9 L: 0.36 L of gas, less than the 0.385 L pushed in
    let e = explain_circuit(&front_with("gas_volume: 2.5 L", "gas_volume: 0.9 L"));
    assert!(e.warnings.iter().any(|w| w.contains("accumulator `accumulator` bottoms out")), "{:?}", e.warnings);
}

#[test]
fn a_precharge_near_the_static_pressure_empties_the_accumulator() {
    // 120 bar precharge: 2.4 L of gas at 125 bar, +0.65 L at the extension stop > 2.5 L
    let e = explain_circuit(&front_with("precharge_pressure: 56.8 bar", "precharge_pressure: 120 bar"));
    assert!(e.warnings.iter().any(|w| w.contains("empties before the extension bump stop")), "{:?}", e.warnings);
}

#[test]
fn relief_valves_that_never_open_are_named_and_ones_that_do_are_not() {
    let e = explain_circuit(&shipped("ginaf_front_corner.yaml"));
    let prv: Vec<&String> = e.warnings.iter().filter(|w| w.contains("relief valve")).collect();
    // the type-2 valve at its fast-flow opening (table 4.2) puts the extension relief valve to
    // work; only the compression one is named
    assert_eq!(prv.len(), 1, "{:?}", e.warnings);
    assert!(prv[0].contains("compression.prv4"), "{:?}", e.warnings);
    // with the slow-flow opening (1.0 at the shipped 600 mA) the type-2 valve passes the rod
    // flow below the type-5 crack pressure, so that one is named too
    let e = explain_circuit(&front_with(
        "      extension.nc2.current: 600 mA",
        "      extension.nc2.current: 600 mA\n      extension.nc2.fast_flow_opening: false",
    ));
    assert!(e.warnings.iter().any(|w| w.contains("extension.prv5")), "{:?}", e.warnings);
    assert!(e.warnings.iter().any(|w| w.contains("compression.prv4")), "{:?}", e.warnings);
}

/// A vehicle explained: its axle loads and the design-load pressures the ride-height control
/// charges (eq. 3.1 from the masses and the kinematic installation ratio).
#[test]
fn a_vehicle_is_explained_with_its_design_load() {
    let v = hydronet::vehicle::load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let text = hydronet::explain::explain_vehicle(&v).unwrap();
    // the tyre loads split 58/42 where the cylinder forces split 59/41 (eqs. 3.2-3.3, docs/ginaf.md)
    assert!(text.contains("axle loads 58.1 / 41.9 %"), "{text}");
    assert!(text.contains("FL: installation ratio 0.532"), "{text}");
    assert!(
        text.contains("ginaf_front_corner `accumulator`: 125.0 bar") && text.contains("`RL.accumulator`: 113.0 bar"),
        "{text}"
    );
    assert!(text.contains("interconnected") && text.contains("independent"), "{text}");
}
