//! Cavitation as physics (issue 21, src/sim/cavitation.rs): a damper chamber pulled faster
//! than its orifice can fill it floors at the cavitation pressure, its force saturates at
//! `-A (p_a - p_c)` and the void grows at `A v - Cd a sqrt(2 (p_a - p_c) / rho)`, as the closed
//! form says; characterize and simulate name the node (and the velocity or time).

mod common;
use hydronet::characterize::{sweep, Motion};
use hydronet::model::{load_circuit, Circuit};
use hydronet::network::CircuitSolver;
use hydronet::sim::cavitation::{check_recording, solve, CAVITATION_PRESSURE};
use std::f64::consts::PI;

const P_ACC: f64 = 10e5;
const AREA: f64 = 10e-6;
const CD: f64 = 0.65;
const RHO: f64 = 860.0;

fn damper() -> Circuit {
    let text = "circuit: pulled_damper
nodes:
  piston: chamber
  air: { kind: boundary, pressure: 1.01325 bar }
  acc: { kind: accumulator, precharge_pressure: 10 bar, gas_volume: 1 L, pressure: 10 bar }
cylinders:
  damper: { piston: piston, rod: air, bore: 50 mm, rod_diameter: 20 mm, stroke: 200 mm }
branches:
  valve: { kind: orifice, from: piston, to: acc, area: 10 mm^2 }
  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }
";
    let d = common::temp_dir("cavitation");
    load_circuit(&common::write(&d, "pulled.yaml", text)).unwrap_or_else(|r| panic!("{r}"))
}

fn a_piston() -> f64 {
    PI / 4.0 * 0.05f64.powi(2)
}

#[test]
fn a_fast_pulled_damper_floors_at_the_cavitation_pressure_and_its_force_saturates() {
    let c = damper();
    let (a_p, p_c) = (a_piston(), CAVITATION_PRESSURE);
    let q_max = CD * AREA * (2.0 * (P_ACC - p_c) / RHO).sqrt();
    let v_c = q_max / a_p;
    eprintln!("cavitation from {v_c:.4} m/s in extension");
    let mut s = CircuitSolver::new(&c).unwrap();
    let f0 = s.solve().unwrap().cylinder_force[0];
    let piston = c.node("piston").unwrap();
    // below v_c: liquid, the orifice law
    s.op.cylinder_velocity[0] = -0.8 * v_c;
    let plain = s.solve().unwrap();
    let r = solve(&c, &s.op, p_c, Some(plain)).unwrap();
    assert!(r.cavitating.is_empty());
    let q = a_p * 0.8 * v_c;
    let p = P_ACC - RHO / 2.0 * (q / (CD * AREA)).powi(2);
    assert!((r.solution.pressure[piston] - p).abs() < 1e-3 * P_ACC, "{} {p}", r.solution.pressure[piston]);
    // beyond: the plain solve goes below zero absolute, the law floors it
    for v in [2.0 * v_c, 5.0 * v_c] {
        s.op.cylinder_velocity[0] = -v;
        let plain = s.solve().unwrap();
        assert!(plain.pressure[piston] < 0.0, "without the law: {} Pa", plain.pressure[piston]);
        let r = solve(&c, &s.op, p_c, Some(plain)).unwrap();
        assert_eq!(r.cavitating.len(), 1);
        assert_eq!(r.cavitating[0].0, piston);
        assert_eq!(r.solution.pressure[piston], p_c);
        // the damping force saturates at -A (p_a - p_c)
        let df = r.solution.cylinder_force[0] - f0;
        assert!((df / (-a_p * (P_ACC - p_c)) - 1.0).abs() < 1e-9, "{df}");
        // the void grows at A v - q_max (the orifice passes its choked flow)
        let rate = r.cavitating[0].1;
        assert!((rate / (a_p * v - q_max) - 1.0).abs() < 1e-3, "{rate} {}", a_p * v - q_max);
        assert!((r.solution.flow[c.branch("valve").unwrap()] + q_max).abs() < 1e-3 * q_max);
    }
    // compression fills the chamber: no cavitation, whatever the speed
    s.op.cylinder_velocity[0] = 5.0 * v_c;
    let plain = s.solve().unwrap();
    assert!(solve(&c, &s.op, p_c, Some(plain)).unwrap().cavitating.is_empty());
}

#[test]
fn the_characteristic_saturates_and_names_the_cavitating_node() {
    let c = damper();
    let a_p = a_piston();
    let sw = sweep(&c, Motion::Heave, 1.0, 20).unwrap();
    let sat = -a_p * (P_ACC - CAVITATION_PRESSURE);
    let fast: Vec<_> = sw.points.iter().filter(|p| p.velocity <= -0.5).collect();
    assert!(!fast.is_empty());
    for p in fast {
        assert_eq!(p.cavitating, vec!["piston".to_string()]);
        assert!((p.damping_force[0] / sat - 1.0).abs() < 1e-9, "{} {sat}", p.damping_force[0]);
    }
    assert!(sw.points.iter().filter(|p| p.velocity >= 0.0).all(|p| p.cavitating.is_empty()));
}

#[test]
fn a_simulation_names_the_node_and_the_time_below_the_floor() {
    use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};
    let c = damper();
    // 20 mm at 5 Hz: 0.63 m/s peak, extension (x < 0, v < 0) after the first quarter period
    let drive =
        Drive { cylinders: vec![Signal::Sine { amplitude: 0.02, frequency: 5.0, phase: 0.0 }], controls: vec![] };
    let res = simulate(&c, &drive, &uniform_times(0.2, 1e-3), SimOptions::default(), None).unwrap();
    let found = check_recording(&c, &res.recording, CAVITATION_PRESSURE);
    assert_eq!(found.len(), 1, "{found:?}");
    let (node, t0, t1, low) = &found[0];
    assert_eq!(node, "piston");
    // x = X sin(w t): the extension speed -X w cos(w t) exceeds v_c for
    // w t in (pi - acos(r), pi + acos(r)), r = v_c / (X w) (the accumulator's few-% swing moves
    // these by a fraction of a millisecond; the output is sampled every 1 ms)
    let v_c = CD * AREA * (2.0 * (P_ACC - CAVITATION_PRESSURE) / RHO).sqrt() / a_piston();
    let w = 2.0 * PI * 5.0;
    let r = v_c / (0.02 * w);
    let (first, last) = ((PI - r.acos()) / w, (PI + r.acos()) / w);
    eprintln!("below the floor from {t0} s to {t1} s; closed form {first:.4} s to {last:.4} s");
    assert!((t0 - first).abs() < 3e-3, "{t0} {first}");
    assert!((t1 - last).abs() < 3e-3, "{t1} {last}");
    assert!(*low < 0.0);
}
