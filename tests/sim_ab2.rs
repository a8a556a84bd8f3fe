//! The one-solve-per-step integrator (AB2) on the four-corner box against RK4 at a ten
//! times smaller step (the reference), over 1.2 s of the benchmark's drive (ramp events on
//! two corners, sines on the other two), at 1 ms steps:
//! - RK4 stays within 0.01 bar and 0.01 mL of the reference: the events' kinks (the
//!   acceleration jumps where a raised-cosine pulse starts and ends) sit on the grid, and
//!   every RK4 stage stays inside one interval.
//! - AB2 extrapolates the derivative from the previous step, so a jump `J` of its slope costs
//!   about `h^2 J / 2` of gas volume once per kink. For the event (amplitude `a`, duration
//!   `d`, piston area `A`) `J = A a 2 pi^2 / d^2`; two kinks per event give the bound
//!   `h^2 A a 2 pi^2 / d^2` = 0.14 mL for the rear cylinders, and through the accumulator's
//!   stiffness `n p / V` about 0.2 bar. AB2 must stay within these, with one network solve
//!   per step. (With sampled inputs whose velocity is the slope of each interval, the same
//!   effect makes AB2 lag the input by half a sample: use RK4 or Heun for recordings.)

use hydronet::model::load_circuit;
use hydronet::sim::{simulate, uniform_times, Drive, Method, Signal, SimOptions};

fn drive(n: usize) -> Drive {
    let mut d = Drive::still(n);
    for (i, s) in d.cylinders.iter_mut().enumerate() {
        *s = if i % 2 == 0 {
            Signal::Event { amplitude: 0.08, time: 0.2 + 0.2 * i as f64, duration: 0.3 }
        } else {
            Signal::Sine { amplitude: 0.02, frequency: 1.5 + 0.3 * i as f64, phase: 0.0 }
        };
    }
    d
}

#[test]
fn ab2_follows_the_reference_with_one_solve_per_step() {
    let c = load_circuit(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("networks/ginaf_suspension_box.yaml"))
        .unwrap();
    let d = drive(c.cylinders.len());
    let times = uniform_times(1.2, 1e-3);
    let reference =
        simulate(&c, &d, &times, SimOptions { method: Method::Rk4, max_step: Some(1e-4), ..Default::default() }, None)
            .unwrap();
    let worst = |r: &hydronet::sim::SimResult, suffix: &str| {
        let mut w = (0.0f64, String::new());
        for ch in &r.recording.channels {
            if !ch.name.ends_with(suffix) {
                continue;
            }
            let rc = reference.recording.channel(&ch.name).unwrap();
            for (a, b) in ch.values.iter().zip(&rc.values) {
                if (a - b).abs() > w.0 {
                    w = ((a - b).abs(), ch.name.clone());
                }
            }
        }
        w
    };
    for m in [Method::Ab2, Method::Rk4] {
        let r = simulate(&c, &d, &times, SimOptions { method: m, ..Default::default() }, None).unwrap();
        let (dp, pn) = worst(&r, ".p");
        let (dv, vn) = worst(&r, ".V");
        eprintln!("{m:?}: {} steps, {} solves; worst pressure difference {:.4} bar ({pn}), worst gas volume difference {:.4} mL ({vn})", r.steps, r.solves, dp / 1e5, dv * 1e6);
        let (h, area, a, dur) = (1e-3, c.cylinders[0].piston_area, 0.08, 0.3);
        let kink_bound = h * h * area * a * 2.0 * std::f64::consts::PI.powi(2) / (dur * dur);
        let (dp_max, dv_max) = if m == Method::Ab2 { (0.2e5, kink_bound) } else { (0.01e5, 1e-8) };
        assert!(dp < dp_max, "{m:?}: pressure off the reference by {} bar in {pn}", dp / 1e5);
        assert!(
            dv < dv_max,
            "{m:?}: gas volume off the reference by {} mL in {vn} (bound {} mL)",
            dv * 1e6,
            dv_max * 1e6
        );
        if m == Method::Ab2 {
            // one solve per step, plus the first step's Heun stage, the last sample and the
            // stable-step estimate's solves
            assert!(r.solves <= r.steps + 40, "{} solves for {} steps", r.solves, r.steps);
        }
    }
}
