//! The relief valves' overshoot states act in time (figure 4.15): when flow arrives
//! suddenly, the compression group's pressure loss overshoots the quasi-static loss of a
//! static solve at the same instant, and the excess decays with the valve's time constant.
//! With `overshoot: false` the simulation's loss is the quasi-static one.

mod common;
use hydronet::model::{load_circuit, Circuit};
use hydronet::network::CircuitSolver;
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};

/// Group loss of a static solve at the simulated instant `i` (accumulator pressure and
/// cylinder velocity taken from the simulation).
fn static_loss(c: &Circuit, r: &hydronet::recording::Recording, i: usize) -> f64 {
    let mut s = CircuitSolver::new(c).unwrap();
    let acc = c.node("accumulator").unwrap();
    s.op.reference_pressure[acc] = r.channel("accumulator.p").unwrap().values[i];
    s.op.cylinder_velocity[0] = r.channel("cylinder.v").unwrap().values[i];
    s.op.control[c.branch("manifold.compression.prv4").unwrap()] = 0.1;
    let sol = s.solve().unwrap();
    let g = &c.groups[c.group("manifold.compression").unwrap()];
    sol.pressure[g.from] - sol.pressure[g.to]
}

/// The shipped front corner with a 100 mm bore and a 70 mm rod (1.65x the piston flow of the
/// shipped 47.6 cm^2 piston: enough for the compression relief valve to open at 0.8 m/s), with
/// `extra` lines added to the manifold instance's settings.
fn wide_bore_corner(tag: &str, extra: &str) -> Circuit {
    let dir = common::temp_dir(tag);
    let text = std::fs::read_to_string(common::root().join("networks/ginaf_front_corner.yaml"))
        .unwrap()
        .replace("ginaf_manifold.yaml", &common::root().join("networks/ginaf_manifold.yaml").display().to_string());
    assert!(text.contains("piston_area: 47.6 cm^2, ring_area: 4 cm^2"));
    let text = text
        .replace("piston_area: 47.6 cm^2, ring_area: 4 cm^2", "bore: 100 mm, rod_diameter: 70 mm")
        .replace("      extension.prv5.current: 400 mA", &format!("      extension.prv5.current: 400 mA{extra}"));
    load_circuit(&common::write(&dir, "fc.yaml", &text)).unwrap_or_else(|r| panic!("{r}"))
}

#[test]
fn the_compression_loss_overshoots_and_decays() {
    let c = wide_bore_corner("overshoot", "");
    // compression at a constant 0.8 m/s from t = 0.05 s (a sudden onset of flow), with the
    // relief valve's current lowered to 100 mA (crack at 15 bar) so that it opens
    let v0 = 0.8;
    let prv = c.branch("manifold.compression.prv4").unwrap();
    let drive = Drive {
        cylinders: vec![Signal::Samples { t: vec![0.0, 0.05, 0.25], x: vec![0.0, 0.0, v0 * 0.2], v: None }],
        controls: vec![(prv, Signal::Constant(0.1))],
    };
    let times = uniform_times(0.25, 1e-3);
    let res = simulate(&c, &drive, &times, SimOptions::default(), None).unwrap();
    let r = &res.recording;
    let dp = &r.channel("manifold.compression.dp").unwrap().values;
    let excess = |i: usize| dp[i] - static_loss(&c, r, i);
    let (e1, e2, e3) = (excess(52), excess(150), excess(249));
    eprintln!(
        "compression loss {:.2} bar at 52 ms; excess over quasi-static {:.3} / {:.3} / {:.3} bar at 52, 150, 249 ms",
        dp[52] / 1e5,
        e1 / 1e5,
        e2 / 1e5,
        e3 / 1e5
    );
    assert!(e1 > 0.01 * dp[52], "overshoot {e1} of {}", dp[52]);
    // (while the accumulator pressure keeps rising the excess holds near K tau dp_s/dt, then decays)
    assert!(e2 <= 1.01 * e1 && e3 < 0.7 * e1 && e3 > 0.0, "{e1} {e2} {e3}");
    // and without the overshoot the simulation is quasi-static
    let c2 = wide_bore_corner(
        "no-overshoot",
        "\n      compression.prv4.overshoot: false\n      extension.prv5.overshoot: false",
    );
    let res2 = simulate(&c2, &drive, &times, SimOptions::default(), None).unwrap();
    let dp2 = &res2.recording.channel("manifold.compression.dp").unwrap().values;
    let e = dp2[52] - static_loss(&c2, &res2.recording, 52);
    assert!(e.abs() < 1e-6 * dp2[52], "{e}");
}
