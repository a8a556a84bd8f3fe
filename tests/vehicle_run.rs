//! The GINAF truck with its hydraulic circuits as strut force elements: static set-up (eq. 3.1
//! pressures from the masses and the kinematic installation ratio), rest on a flat road, and
//! the run's channels.

mod common;
use hydronet::road::Flat;
use hydronet::vehicle::run::{prepare, run, RunOptions};
use hydronet::vehicle::{load_vehicle, Corner};

fn model() -> hydronet::vehicle::run::VehicleModel {
    let v = load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    prepare(v, &Flat).unwrap()
}

/// Issue 15: cylinder forces split 59/41 (eqs. 3.2-3.3) within 0.5 %, static accumulator
/// pressures 125 bar front and 113 bar rear within 0.5 % (eq. 3.1, thesis 3.1.3.2), from the
/// truck's masses, its hardpoints and the cylinder areas derived in docs/ginaf.md.
#[test]
fn static_pressures_follow_from_the_masses_and_the_kinematics() {
    let m = model();
    let tyre: f64 = m.statics.tyre_force.iter().sum();
    let front = (m.statics.tyre_force[0] + m.statics.tyre_force[1]) / tyre;
    assert!((tyre - 11200.0 * hydronet::model::GRAVITY).abs() < 1e-6 * tyre, "{tyre}");
    assert!(front > 0.575 && front < 0.59, "tyre front share {front}");
    let f = &m.statics.strut_force;
    let cyl = (f[0] + f[1]) / f.iter().sum::<f64>();
    assert!((cyl - 0.59).abs() < 0.005, "cylinder-force front share {cyl}");
    for (c, a, p) in &m.static_pressures {
        let want = if c.contains("rear") { 113e5 } else { 125e5 };
        println!("{c} {a}: {:.1} bar (thesis {:.0})", p / 1e5, want / 1e5);
        assert!((p - want).abs() < 0.005 * want, "{c} {a}: {:.1} bar", p / 1e5);
    }
    for (i, r) in m.statics.installation_ratio.iter().enumerate() {
        println!(
            "{}: installation ratio {r:.3}, strut force {:.1} kN",
            Corner::ALL[i].name(),
            m.statics.strut_force[i] / 1e3
        );
    }
}

/// At rest the truck stays where the ride-height control put it. It may creep by the check
/// valves' leakage (below their crack pressure a check valve passes only its leak
/// conductance, so a tiny force imbalance moves the cylinder by micrometres per second): the
/// bound is 10 micrometres over the second, 1/25000 of the stroke.
#[test]
fn at_rest_on_a_flat_road_the_truck_stays_still() {
    let m = model();
    // the subject is the model's creep, not the integrator's error: a tolerance (1e-6, 0.1 um
    // of position per step) well below the 10 um bound (at the default 1e-4 the adaptive
    // method's own error, up to 10 um of position, would be measured with it)
    let tol = hydronet::multibody::Tolerance { rtol: 1e-6, atol: 1e-6, ..Default::default() };
    let r = run(
        &m,
        &Flat,
        &RunOptions {
            duration: 1.0,
            integrator: hydronet::vehicle::run::Integrator::Adaptive(tol),
            ..RunOptions::default()
        },
        &mut |_| {},
    )
    .unwrap();
    let rec = &r.recording;
    for c in ["FL", "FR", "RL", "RR"] {
        let x = &rec.channel(&format!("{c}.x")).unwrap().values;
        let worst = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-5, "{c}: drifts {worst} m");
    }
    let z = &rec.channel("chassis.z").unwrap().values;
    assert!((z[z.len() - 1] - z[0]).abs() < 1e-5);
}

/// A vehicle run without `--duration` lasts 6 s; when that stops before the front axle reaches
/// the road's end it says so and gives the duration that drives all of it (issue 19: a 200 m
/// road at 30 km/h was cut at 50 m without a word). The shipped ramp (136 m, truck at 20 m,
/// 77 km/h: 128 m in 6 s) is driven to its end, so its main job prints no warning.
#[test]
fn a_default_run_that_stops_short_of_the_road_says_so() {
    use hydronet::road::short_of_the_end;
    let (covered, ahead) = short_of_the_end(200.0, 20.0, 30.0 / 3.6, 6.0).expect("180 m ahead, 50 m driven");
    assert!((covered - 50.0).abs() < 1e-9 && (ahead - 180.0).abs() < 1e-12);
    assert_eq!(short_of_the_end(136.0, 20.0, 77.0 / 3.6, 6.0), None);
    let d = common::temp_dir("road_cut");
    let run = |road: &str, speed: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
            .current_dir(common::root())
            .args(["simulate", "vehicles/van_ambulance.yaml", "--road", road, "--speed", speed, "--dt", "50ms", "-o"])
            .arg(d.join("van.csv"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = run("roads/iso_c.yaml", "30km/h");
    assert!(
        e.contains("warning: the default 6 s run covers 50 m of the 180 m") && e.contains("--duration 21.6s"),
        "{e}"
    );
    assert!(!run("roads/ramp.yaml", "77km/h").contains("warning: the default"));
}
