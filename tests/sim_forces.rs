//! Static equilibrium by eq. 3.1 and the additional cylinder forces of section 3.3.2.

mod common;
use hydronet::model::{load_circuit, Circuit, CylinderForces};
use hydronet::sim::statics::{axle_masses, static_pressure};
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};

#[test]
fn eq_3_1_gives_the_thesis_static_pressures() {
    let front = load_circuit(&common::root().join("networks/ginaf_front_corner.yaml")).unwrap();
    let rear = load_circuit(&common::root().join("networks/ginaf_rear_axle.yaml")).unwrap();
    // issue 15 (docs/ginaf.md, derivation): 300 kg unsprung per corner, the sprung 10000 kg
    // split 59/41 by the cylinder forces (eqs. 3.2-3.3), r_i 0.532 from the hardpoints
    let (unsprung, sprung) = (2.0 * 300.0, 11200.0 - 4.0 * 300.0);
    let (sf, sr) = axle_masses(sprung, 0.59);
    let r_i = 0.532; // one geometry for both axles (docs/ginaf.md)
    let pf = static_pressure(sf + unsprung, unsprung, r_i, front.cylinders[0].stamp_area());
    let pr = static_pressure(sr + unsprung, unsprung, r_i, rear.cylinders[0].stamp_area());
    eprintln!("eq. 3.1: front {:.1} bar, rear {:.1} bar", pf / 1e5, pr / 1e5);
    assert!((pf / 125e5 - 1.0).abs() < 0.02, "{pf}");
    assert!((pr / 113e5 - 1.0).abs() < 0.02, "{pr}");
}

#[test]
fn bump_stops_window_and_friction() {
    let f = CylinderForces {
        static_rate: 0.2,
        bump_stop_stiffness: 10e6,
        snubber_damping: 50e3,
        snubber_width: 0.1,
        friction_force: 1000.0,
        friction_velocity: 0.01,
        ..Default::default()
    };
    let stroke = 0.25;
    // inside the working range: no bump, no snubber; friction only
    assert_eq!(f.window(0.2), 0.0);
    assert!((f.force(stroke, 0.0, 0.5) - 1000.0 * (50.0f64).tanh()).abs() < 1e-9);
    // the window: 0 at the inner edge of the band, 1/2 in its middle, 1 at and beyond the stops
    assert_eq!(f.window(0.5), 0.0);
    assert!((f.window(0.55) - 0.5).abs() < 1e-12);
    assert_eq!(f.window(0.6), 1.0);
    assert_eq!(f.window(0.8), 1.0);
    assert!((f.window(-0.35) - 0.5).abs() < 1e-12);
    assert_eq!(f.window(-0.5), 1.0);
    // compression stop: rate 0.64 is 0.04 stroke = 10 mm into it, pushing in extension
    let x = (0.64 - 0.2) * stroke;
    assert!((f.force(stroke, x, 0.0) - 10e6 * 0.01).abs() < 1e-6);
    // extension stop: rate -0.5, 25 mm beyond, pushing in compression (negative force)
    let x = (-0.5 - 0.2) * stroke;
    assert!((f.force(stroke, x, 0.0) + 10e6 * 0.025).abs() < 1e-6);
    // snubber at the stop resists the motion: +d v in compression
    let x = (0.6 - 0.2) * stroke;
    assert!((f.force(stroke, x, 0.2) - (50e3 * 0.2 + 1000.0 * (20.0f64).tanh())).abs() < 1e-6);
    // friction is smooth and odd
    assert_eq!(f.force(stroke, 0.0, 0.0), 0.0);
    assert!((f.force(stroke, 0.0, -0.005) + f.force(stroke, 0.0, 0.005)).abs() < 1e-12);
    assert!(!CylinderForces::default().any());
}

fn lossless_with_friction() -> Circuit {
    let d = common::temp_dir("friction");
    let text = "circuit: friction_spring
nodes:
  air: { kind: boundary, pressure: 1 bar }
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }
cylinders:
  cyl: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, friction_force: 1 kN, friction_velocity: 1 mm/s, static_rate: 0.2 }
branches:
  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }
";
    load_circuit(&common::write(&d, "friction.yaml", text)).unwrap_or_else(|r| panic!("{r}"))
}

#[test]
fn coulomb_friction_dissipates_four_amplitudes_times_the_force_per_cycle() {
    let c = lossless_with_friction();
    let x0 = 0.03;
    let drive = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: 1.0, phase: 0.0 }], controls: vec![] };
    let res = simulate(&c, &drive, &uniform_times(1.0, 1e-4), SimOptions::default(), None).unwrap();
    let w = &res.recording.channel("cyl.W").unwrap().values;
    let fx = &res.recording.channel("cyl.F_extra").unwrap().values;
    let e = w[w.len() - 1] - w[0];
    // the gas spring returns its work over the cycle; the smoothing (v_s = 1 mm/s against
    // 190 mm/s peak) removes about v_s/v_peak of the ideal 4 F_c X
    eprintln!("friction: {e:.3} J per cycle, ideal {:.3} J", 4.0 * 1000.0 * x0);
    assert!((e / (4.0 * 1000.0 * x0) - 1.0).abs() < 0.01, "{e}");
    assert!(fx.iter().all(|f| f.abs() <= 1000.0 + 1e-9));
}

#[test]
fn a_tank_level_integrates_its_inflow() {
    // a 50 L/min pump from a boundary into a 0.1 m^2 tank: the level rises by Q/A t and the
    // outlet pressure by rho g h
    let d = common::temp_dir("tank");
    let text = "circuit: tank_fill
nodes:
  supply: { kind: boundary, pressure: 2 bar }
  tank: { kind: tank, area: 0.1 m^2, level: 0.1 m }
branches:
  pump: { kind: pump, from: supply, to: tank, flow: 50 L/min }
";
    let c = load_circuit(&common::write(&d, "tank.yaml", text)).unwrap_or_else(|r| panic!("{r}"));
    let res = simulate(&c, &Drive::still(0), &uniform_times(2.0, 0.01), SimOptions::default(), None).unwrap();
    let p = &res.recording.channel("tank.p").unwrap().values;
    let q = 50e-3 / 60.0;
    let h_end = 0.1 + q / 0.1 * 2.0;
    let p_end = hydronet::model::ATMOSPHERE + c.fluid.density * hydronet::model::GRAVITY * h_end;
    assert!((p[p.len() - 1] - p_end).abs() < 1e-6, "{} {p_end}", p[p.len() - 1]);
}
