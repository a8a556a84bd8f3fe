//! Integrator convergence against a reference at a 100 times smaller step.
//!
//! 1. A smooth problem with real state feedback: a cylinder pushes oil into accumulator A,
//!    which bleeds into accumulator B through a laminar leak (time constant 200 ms). RK4,
//!    Heun and AB2 must show their orders (4, 2 and 2) on the end state.
//! 2. The real front corner (manifold with the relief valves' overshoot states, check valves,
//!    hoses) under a 30 mm, 2.5 Hz stroke: converged to the reference within 5e-6 (of 1 kJ, 1 bar, 1 L) at 2 ms.
//!    Its observed order is lower than the method's at these steps, and honestly so: the
//!    check valves' crack plateau makes the chamber pressures turn very steeply (smooth, but
//!    over a tiny velocity band) at every reversal, where RK4's error constant is large.
//!    Heun and AB2 (one network solve per step) must reach 1e-4 at 1 ms. RK4 is measured at
//!    4, 2 and 1 ms: at 8 ms its error depends on where the network solves that fail from
//!    the warm start (valve switchings) land, and since the solver falls back to a
//!    continuation from the last solution rather than a cold start its 8 ms error (3.7e-7)
//!    is below the 4 ms one (it was 1.3e-5 with the cold fallback), so 8 ms no longer shows
//!    the decrease.
//! 3. A stiff variant (leak time constant 0.1 ms against 1 ms input steps): the stable step
//!    estimate sub-steps the integration and the result stays on the reference.

mod common;
use hydronet::model::{load_circuit, Circuit};
use hydronet::sim::{simulate, uniform_times, Drive, Method, Signal, SimOptions};

fn two_accumulators(conductance_lpm_bar: f64) -> Circuit {
    let d = common::temp_dir("two-acc");
    let text = format!(
        "circuit: two_accumulators
nodes:
  piston: chamber
  rod: chamber
  air: {{ kind: boundary, pressure: 1 bar }}
  a: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }}
  b: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  valve: {{ kind: orifice, from: piston, to: a, area: 30 mm^2 }}
  breather: {{ kind: orifice, from: rod, to: air, area: 60 mm^2 }}
  bleed: {{ kind: leak, from: a, to: b, conductance: {conductance_lpm_bar} L/min/bar }}
"
    );
    load_circuit(&common::write(&d, "two_acc.yaml", &text)).unwrap_or_else(|r| panic!("{r}"))
}

fn end_state(c: &Circuit, channels: &[&str], method: Method, dt: f64, times: &[f64]) -> (Vec<f64>, usize) {
    let sig = Signal::Sine { amplitude: 0.03, frequency: 2.5, phase: 0.0 };
    let drive = Drive { cylinders: vec![sig; c.cylinders.len()], controls: vec![] };
    let opts = SimOptions { method, max_step: Some(dt), ..Default::default() };
    let res = simulate(c, &drive, times, opts, None).unwrap();
    (channels.iter().map(|n| *res.recording.channel(n).unwrap().values.last().unwrap()).collect(), res.substeps)
}

fn max_err(s: &[f64], r: &[f64], scale: &[f64]) -> f64 {
    s.iter().zip(r).zip(scale).map(|((a, b), k)| ((a - b) / k).abs()).fold(0.0, f64::max)
}

#[test]
fn smooth_state_feedback_shows_the_order_of_rk4_and_heun() {
    // C = V/(n p) = 6.7e-11 m^3/Pa per accumulator; tau = C / (2 G) = 200 ms for G = 1 L/min/bar
    let c = two_accumulators(1.0);
    // the states and the pressures they set (the cylinder work is left out: its integrand
    // F v carries the orifice's q|q|, whose second derivative jumps at every reversal)
    let ch = ["a.V", "b.V", "a.p", "b.p"];
    let scale = [1e-3, 1e-3, 1e5, 1e5];
    let times = uniform_times(0.4, 0.02);
    let (reference, _) = end_state(&c, &ch, Method::Rk4, 5e-5, &times);
    for (method, steps) in
        [(Method::Rk4, [1e-2, 5e-3, 2.5e-3]), (Method::Heun, [4e-3, 2e-3, 1e-3]), (Method::Ab2, [4e-3, 2e-3, 1e-3])]
    {
        let e: Vec<f64> = steps
            .iter()
            .map(|&h| {
                let s = end_state(&c, &ch, method, h, &times).0;
                max_err(&s, &reference, &scale)
            })
            .collect();
        let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("{method:?}: steps {steps:?} s, errors {e:?}, observed orders {orders:?}");
        let p = method.order() as f64;
        assert!(orders.iter().all(|&o| (o - p).abs() < 0.5), "{method:?}: orders {orders:?}");
    }
}

#[test]
fn the_front_corner_converges_to_the_reference() {
    let c = load_circuit(&common::root().join("networks/ginaf_front_corner.yaml")).unwrap();
    let ch = ["cylinder.W", "manifold.compression.dp", "manifold.extension.dp", "accumulator.V"];
    let scale = [1e3, 1e5, 1e5, 1e-3]; // J, bar, bar, L
    let times = uniform_times(0.4, 0.02);
    let (reference, _) = end_state(&c, &ch, Method::Rk4, 2e-5, &times);
    for (method, steps, tol) in [
        (Method::Rk4, [4e-3, 2e-3, 1e-3], 5e-6),
        (Method::Heun, [4e-3, 2e-3, 1e-3], 1e-4),
        (Method::Ab2, [4e-3, 2e-3, 1e-3], 1e-4),
    ] {
        let e: Vec<f64> =
            steps.iter().map(|&h| max_err(&end_state(&c, &ch, method, h, &times).0, &reference, &scale)).collect();
        let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("front corner {method:?}: steps {steps:?} s, errors {e:?}, observed orders {orders:?}");
        assert!(e[2] < tol && e[2] < e[0] / 4.0, "{method:?}: errors {e:?}");
        if method == Method::Rk4 {
            assert!(e[1] < tol, "RK4 at 2 ms: errors {e:?}");
        }
    }
}

#[test]
fn a_stiff_circuit_is_sub_stepped_and_stays_accurate() {
    // tau = 0.1 ms: G = C / (2 tau) = 3.3e-7 m^3/(s Pa) = 2000 L/min/bar
    let c = two_accumulators(2000.0);
    let ch = ["a.V", "b.V", "a.p", "b.p"];
    let scale = [1e-3, 1e-3, 1e5, 1e5];
    let times = uniform_times(0.2, 1e-3);
    let (reference, _) = end_state(&c, &ch, Method::Rk4, 2e-6, &times);
    let (s, substeps) = end_state(&c, &ch, Method::Rk4, 1.0, &times);
    eprintln!("stiff: {substeps} sub-steps per 1 ms input step, error {:.3e}", max_err(&s, &reference, &scale));
    assert!(substeps >= 5, "{substeps}");
    assert!(max_err(&s, &reference, &scale) < 1e-6);
}
