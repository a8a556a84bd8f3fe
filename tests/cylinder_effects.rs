//! The cylinder's seal, snubber, leakage and data-driven terms (issue 13): each against a
//! closed form or a conservation law, reachable as `CYL.FIELD` parameters, and attached by
//! the catalogue where it belongs.

mod common;
use hydronet::diagnose::calibrate::Data;
use hydronet::diagnose::catalogue::{effect, AppliesIf, Attach, CATALOGUE};
use hydronet::diagnose::model::{circuit_bounds, circuit_parameter, split, CircuitModel, Model, Setting};
use hydronet::diagnose::select::candidates;
use hydronet::model::{load_circuit, velocity_table, Circuit, CylinderForces, CYLINDER_PARAMS, VELOCITY_KNOTS};
use hydronet::network::tabulated::TableOptions;
use hydronet::network::CircuitSolver;
use hydronet::recording::Recording;
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};
use std::f64::consts::PI;

fn load(tag: &str, text: &str) -> Circuit {
    let d = common::temp_dir(tag);
    load_circuit(&common::write(&d, "c.yaml", text)).unwrap_or_else(|r| panic!("{r}"))
}

/// A lossless gas spring (the cylinder's piston side on an accumulator, the rod side on the
/// atmosphere) with the additional forces `forces`: the work the cylinder does over a whole
/// cycle is what the forces dissipate.
fn gas_spring(tag: &str, forces: &str) -> Circuit {
    load(
        tag,
        &format!(
            "circuit: spring
nodes:
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }}
cylinders:
  cyl: {{ piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, static_rate: 0.2, {forces} }}
branches:
  idle: {{ kind: pump, from: acc, to: air, flow: 0 L/min }}
"
        ),
    )
}

/// Work per cycle of a sine `x = X sin(w t)` at 1 Hz, by the simulation.
fn work_per_cycle(c: &Circuit, x0: f64) -> (f64, Recording) {
    let drive = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: 1.0, phase: 0.0 }], controls: vec![] };
    let res = simulate(c, &drive, &uniform_times(1.0, 1e-4), SimOptions::default(), None).unwrap();
    let w = &res.recording.channel("cyl.W").unwrap().values;
    (w[w.len() - 1] - w[0], res.recording)
}

/// `int_0^T f(v(t)) v(t) dt` for `v = X w cos(w t)`, by composite Simpson (an independent
/// quadrature of the dissipated energy).
fn dissipated(x0: f64, f: impl Fn(f64) -> f64) -> f64 {
    let w = 2.0 * PI;
    let n = 20000;
    let h = 1.0 / n as f64;
    let g = |t: f64| {
        let v = x0 * w * (w * t).cos();
        f(v) * v
    };
    let mut s = g(0.0) + g(1.0);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn viscous_friction_is_c_v_and_dissipates_pi_c_x_squared_omega_per_cycle() {
    let f = CylinderForces { viscous_damping: 2500.0, ..CylinderForces::defaults() };
    assert!(f.any());
    for v in [-0.7, -0.01, 0.0, 0.003, 0.4] {
        assert_eq!(f.force(0.25, 0.0, v), 2500.0 * v);
    }
    let c = gas_spring("viscous", "viscous_damping: 2.5 kN*s/m");
    assert_eq!(c.cylinders[0].extra.viscous_damping, 2500.0);
    let x0 = 0.03;
    let (e, rec) = work_per_cycle(&c, x0);
    let ideal = PI * 2500.0 * x0 * x0 * 2.0 * PI;
    eprintln!("viscous: {e:.4} J per cycle, closed form pi c X^2 w = {ideal:.4} J");
    assert!((e / ideal - 1.0).abs() < 1e-3, "{e} vs {ideal}");
    // the extra-force channel is c v sample by sample
    let (fx, v) = (&rec.channel("cyl.F_extra").unwrap().values, &rec.channel("cyl.v").unwrap().values);
    assert!(fx.iter().zip(v).all(|(f, v)| (f - 2500.0 * v).abs() < 1e-9));
}

#[test]
fn stribeck_friction_peaks_at_breakaway_and_dissipates_its_integral() {
    let f = CylinderForces {
        friction_force: 800.0,
        friction_velocity: 1e-3,
        stribeck_force: 400.0,
        stribeck_velocity: 0.02,
        ..CylinderForces::defaults()
    };
    let law = |v: f64| (800.0 + 400.0 * (-(v / 0.02f64).powi(2)).exp()) * (v / 1e-3f64).tanh();
    for v in [-0.3, -0.02, -0.004, 0.0, 0.001, 0.01, 0.02, 0.05, 1.0] {
        assert!((f.force(0.25, 0.0, v) - law(v)).abs() < 1e-9, "{v}");
    }
    // the peak: near 1200 N just after breakaway, down to F_c (1 + 1/e) at v_st and F_c fast
    assert!(
        (f.force(0.25, 0.0, 0.005) - 1200.0 * (-(0.25f64).powi(2)).exp() - 800.0 * (1.0 - (-(0.25f64).powi(2)).exp()))
            .abs()
            < 5.0
    );
    assert!((f.force(0.25, 0.0, 0.02) - (800.0 + 400.0 / std::f64::consts::E)).abs() < 1e-6);
    assert!((f.force(0.25, 0.0, 0.2) - 800.0).abs() < 1e-6);
    // F_s = 0 is the plain Coulomb term, bit for bit
    let plain = CylinderForces { friction_force: 800.0, friction_velocity: 1e-3, ..CylinderForces::defaults() };
    for v in [-0.3, -1e-4, 0.0, 2e-3, 0.4] {
        assert_eq!(plain.force(0.25, 0.0, v), 800.0 * (v / 1e-3f64).tanh());
    }
    // a Stribeck peak without sliding friction
    let only = CylinderForces { stribeck_force: 300.0, ..CylinderForces::defaults() };
    assert!(only.any() && (only.force(0.25, 0.0, 0.02) - 300.0 / std::f64::consts::E * (2.0f64).tanh()).abs() < 1e-9);
    // in time: the cylinder's work over a cycle is the quadrature of the law
    let c = gas_spring(
        "stribeck",
        "friction_force: 800 N, friction_velocity: 1 mm/s, stribeck_force: 400 N, stribeck_velocity: 20 mm/s",
    );
    let x0 = 0.03;
    let (e, _) = work_per_cycle(&c, x0);
    let q = dissipated(x0, law);
    eprintln!("stribeck: {e:.4} J per cycle, quadrature {q:.4} J");
    assert!((e / q - 1.0).abs() < 2e-3, "{e} vs {q}");
}

#[test]
fn the_snubber_window_blends_a_raised_cosine_with_a_linear_rise() {
    let f = |k: f64| CylinderForces {
        snubber_damping: 1e4,
        snubber_width: 0.1,
        snubber_shape: k,
        ..CylinderForces::defaults()
    };
    let (cosine, linear, half) = (f(0.0), f(1.0), f(0.5));
    for (rate, s) in [(0.5, 0.0), (0.525, 0.25), (0.55, 0.5), (0.575, 0.75), (0.6, 1.0), (-0.375, 0.75), (-0.35, 0.5)] {
        let rc = 0.5 * (1.0 - (PI * s).cos());
        assert!((cosine.window(rate) - rc).abs() < 1e-12, "{rate}");
        assert!((linear.window(rate) - s).abs() < 1e-12, "{rate}");
        assert!((half.window(rate) - 0.5 * (rc + s)).abs() < 1e-12, "{rate}");
    }
    // outside the band 0, beyond the stop 1, whatever the shape; monotone inside
    for w in [&cosine, &linear, &half] {
        assert_eq!(w.window(0.2), 0.0);
        assert_eq!(w.window(0.7), 1.0);
        assert_eq!(w.window(-0.6), 1.0);
        let mut last = 0.0;
        for i in 0..=100 {
            let x = w.window(0.5 + 0.001 * i as f64);
            assert!(x >= last);
            last = x;
        }
    }
    // the shape is a file field
    let c = gas_spring("shape", "snubber_damping: 10 kN*s/m, snubber_shape: 1");
    assert_eq!(c.cylinders[0].extra.snubber_shape, 1.0);
}

#[test]
fn the_velocity_force_table_interpolates_monotonically_and_extrapolates_linearly() {
    let s = 0.4;
    let knots = VELOCITY_KNOTS.map(|k| k * s);
    // a line is reproduced exactly, inside and outside
    let line = knots.map(|v| 100.0 + 3000.0 * v);
    for v in [-1.0, -0.4, -0.13, 0.0, 0.01, 0.33, 0.4, 2.0] {
        assert!((velocity_table(&knots, &line, v) - (100.0 + 3000.0 * v)).abs() < 1e-9, "{v}");
    }
    // the knots are met; monotone data give a monotone curve within the data's range
    let vals = [-900.0, -850.0, -700.0, -300.0, 0.0, 300.0, 700.0, 850.0, 900.0];
    for (k, y) in knots.iter().zip(&vals) {
        assert!((velocity_table(&knots, &vals, *k) - y).abs() < 1e-9);
    }
    let mut last = f64::NEG_INFINITY;
    for i in 0..=4000 {
        let v = -s + 2.0 * s * i as f64 / 4000.0;
        let y = velocity_table(&knots, &vals, v);
        assert!(y >= last - 1e-9 && (-900.0..=900.0).contains(&y), "{v} {y}");
        last = y;
    }
    // beyond the ends: the end secants (50 N over 0.2 m/s)
    assert!((velocity_table(&knots, &vals, 0.6) - (900.0 + 250.0 * 0.2)).abs() < 1e-9);
    assert!((velocity_table(&knots, &vals, -0.5) - (-900.0 - 250.0 * 0.1)).abs() < 1e-9);
    // a flat stretch stays flat (no overshoot at a plateau)
    let step = [0.0, 0.0, 0.0, 0.0, 0.0, 500.0, 500.0, 500.0, 500.0];
    for i in 0..=400 {
        let v = 0.05 * s + (s - 0.05 * s) * i as f64 / 400.0;
        assert!((velocity_table(&knots, &step, v) - 500.0).abs() < 1e-9);
    }
    // in the cylinder: added to the force, every value a file field and a parameter
    let c = gas_spring("table", "velocity_force_scale: 0.4 m/s, velocity_force_5: 300 N, velocity_force_6: 700 N, velocity_force_7: 850 N, velocity_force_8: 900 N, velocity_force_3: -300 N, velocity_force_2: -700 N, velocity_force_1: -850 N, velocity_force_0: -900 N");
    let e = &c.cylinders[0].extra;
    assert_eq!(e.velocity_force, vals);
    assert!(e.any() && e.has_table());
    for v in [-0.5, -0.1, 0.0, 0.07, 0.3] {
        assert_eq!(e.force(0.25, 0.0, v), velocity_table(&knots, &vals, v));
    }
    for (j, y) in vals.iter().enumerate() {
        assert_eq!(circuit_parameter(&c, &format!("cyl.velocity_force_{j}")).unwrap(), *y);
    }
    assert_eq!(circuit_parameter(&c, "cyl.velocity_force_scale").unwrap(), 0.4);
    // an odd table dissipates its integral in time, as any resisting force
    let x0 = 0.03;
    let (w, _) = work_per_cycle(&c, x0);
    let q = dissipated(x0, |v| velocity_table(&knots, &vals, v));
    eprintln!("table: {w:.4} J per cycle, quadrature {q:.4} J");
    assert!((w / q - 1.0).abs() < 2e-3, "{w} vs {q}");
}

/// A blocked (or driven) cylinder whose chambers connect through laminar branches `G1`, `G2`
/// to two fixed pressures, leaking `G` past its piston.
fn leaking(tag: &str, leak: &str) -> Circuit {
    load(
        tag,
        &format!(
            "circuit: leaking_cylinder
nodes:
  high: {{ kind: boundary, pressure: 150 bar }}
  low: {{ kind: boundary, pressure: 10 bar }}
  piston: chamber
  rod: chamber
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 50 cm^2, ring_area: 30 cm^2, stroke: 300 mm{leak} }}
branches:
  feed: {{ kind: leak, from: high, to: piston, conductance: 0.2 L/min/bar }}
  drain: {{ kind: leak, from: rod, to: low, conductance: 0.1 L/min/bar }}
"
        ),
    )
}

const LMB: f64 = 1e-3 / 60.0 / 1e5; // 1 L/min/bar in SI

/// Chamber pressures and leak flow of the leaking cylinder at compression rate `v`: the node
/// balances `G1 (p1 - pp) + A_p v = G (pp - pr)` (piston) and `G (pp - pr) = A_r v + G2 (pr - p2)`
/// (rod), solved by Cramer's rule.
fn closed_form(g: f64, v: f64) -> (f64, f64, f64) {
    closed_form_to(g, v, 10e5)
}

/// [`closed_form`] with the rod side draining to `p2`.
fn closed_form_to(g: f64, v: f64, p2: f64) -> (f64, f64, f64) {
    let (g1, g2, p1, ap, ar) = (0.2 * LMB, 0.1 * LMB, 150e5, 50e-4, 30e-4);
    // piston: g1 (p1 - pp) + ap v - g (pp - pr) = 0 ; rod: g (pp - pr) - ar v - g2 (pr - p2) = 0
    let (a11, a12, b1) = (g1 + g, -g, g1 * p1 + ap * v);
    let (a21, a22, b2) = (-g, g + g2, g2 * p2 - ar * v);
    let det = a11 * a22 - a12 * a21;
    let pp = (b1 * a22 - a12 * b2) / det;
    let pr = (a11 * b2 - a21 * b1) / det;
    (pp, pr, g * (pp - pr))
}

#[test]
fn piston_leakage_is_a_laminar_branch_between_the_chambers_in_static_solves() {
    let g = 0.05 * LMB;
    let c = leaking("leak_static", ", piston_leakage: 0.05 L/min/bar");
    let b = c.branch("cyl.leakage").expect("the leakage branch");
    assert_eq!(
        (c.branches[b].from, c.branches[b].to, c.branches[b].kind),
        (c.node("piston").unwrap(), c.node("rod").unwrap(), "leak")
    );
    assert!((circuit_parameter(&c, "cyl.piston_leakage").unwrap() / g - 1.0).abs() < 1e-12);
    for v in [0.0, 0.02, -0.05] {
        let mut s = CircuitSolver::new(&c).unwrap();
        s.op.cylinder_velocity[0] = v;
        let sol = s.solve().unwrap();
        let (pp, pr, q) = closed_form(g, v);
        let (sp, sr) = (sol.pressure[c.node("piston").unwrap()], sol.pressure[c.node("rod").unwrap()]);
        eprintln!(
            "v = {v}: piston {:.4} bar (closed form {:.4}), rod {:.4} bar ({:.4}), leak {:.5} L/min ({:.5})",
            sp / 1e5,
            pp / 1e5,
            sr / 1e5,
            pr / 1e5,
            sol.flow[b] * 6e4,
            q * 6e4
        );
        assert!((sp - pp).abs() < 1.0 && (sr - pr).abs() < 1.0, "{sp} {pp} {sr} {pr}");
        assert!((sol.flow[b] - q).abs() < 1e-9 * q.abs().max(1e-6));
    }
    // blocked: the three conductances in series between the two pressures
    let (_, _, q) = closed_form(g, 0.0);
    let series = 140e5 / (1.0 / (0.2 * LMB) + 1.0 / g + 1.0 / (0.1 * LMB));
    assert!((q / series - 1.0).abs() < 1e-12);
    // none without the field, or at zero: the circuit is as before
    for text in ["", ", piston_leakage: 0"] {
        let c0 = leaking("leak_none", text);
        assert!(c0.branch("cyl.leakage").is_none() && c0.branches.len() == 2);
        assert_eq!(circuit_parameter(&c0, "cyl.piston_leakage").unwrap(), 0.0);
    }
}

#[test]
fn piston_leakage_acts_in_time_simulation_with_and_without_tables() {
    let g = 0.05 * LMB;
    let c = leaking("leak_time", ", piston_leakage: 0.05 L/min/bar");
    // blocked: the leak flow is the closed form at every sample
    let times = uniform_times(0.2, 1e-3);
    let res = simulate(&c, &Drive::still(1), &times, SimOptions::default(), None).unwrap();
    let (_, _, q) = closed_form(g, 0.0);
    let ql = &res.recording.channel("cyl.leakage.q").unwrap().values;
    assert!(ql.iter().all(|x| (x - q).abs() < 1e-9 * q), "{} vs {q}", ql[0]);
    // driven, with the tabulated network as well (a table needs one pressure reference per
    // cluster: both lines on the same supply, as the GINAF chambers share their accumulator):
    // the leak and the piston pressure follow the closed form at the instantaneous velocity
    let one_ref = load(
        "leak_time_one",
        "circuit: leaking_cylinder_one_supply
nodes:
  high: { kind: boundary, pressure: 150 bar }
  piston: chamber
  rod: chamber
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 50 cm^2, ring_area: 30 cm^2, stroke: 300 mm, piston_leakage: 0.05 L/min/bar }
branches:
  feed: { kind: leak, from: high, to: piston, conductance: 0.2 L/min/bar }
  drain: { kind: leak, from: rod, to: high, conductance: 0.1 L/min/bar }
",
    );
    let drive =
        Drive { cylinders: vec![Signal::Sine { amplitude: 0.01, frequency: 2.0, phase: 0.0 }], controls: vec![] };
    for tables in [None, Some(TableOptions::default())] {
        let opts = SimOptions { tables: tables.clone(), ..SimOptions::default() };
        let res = simulate(&one_ref, &drive, &times, opts, None).unwrap();
        if tables.is_some() {
            let counters = res.tables.as_ref().unwrap_or_else(|e| panic!("the tables were not used: {e}"));
            eprintln!("table counters: {counters:?}");
        }
        let r = &res.recording;
        let (v, ql, pp) = (
            &r.channel("cyl.v").unwrap().values,
            &r.channel("cyl.leakage.q").unwrap().values,
            &r.channel("piston.p").unwrap().values,
        );
        let (mut worst_p, mut worst_q, mut peak_q): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for k in 0..v.len() {
            let (cp, _, cq) = closed_form_to(g, v[k], 150e5);
            worst_p = worst_p.max((pp[k] - cp).abs());
            worst_q = worst_q.max((ql[k] - cq).abs());
            peak_q = peak_q.max(cq.abs());
        }
        eprintln!("driven leak, tables {}: worst piston pressure error {worst_p:.3e} Pa, worst leak error {worst_q:.3e} of peak {peak_q:.3e} m^3/s", tables.is_some());
        // the network is linear, so a table's interpolation in the velocity is exact as well
        assert!(peak_q > 1e-6 && worst_p < 1.0 && worst_q < 1e-9 * peak_q, "tables {}", tables.is_some());
    }
}

#[test]
fn oil_is_conserved_when_a_leaking_cylinder_moves_between_two_accumulators() {
    // piston side on one accumulator, rod side on another, through laminar lines; the leak
    // moves oil from the high to the low side. Oil in the accumulators plus the oil the
    // cylinder displaced is constant: dV_a + dV_b = -(A_p - A_r) x (gas volumes).
    let c = load(
        "leak_mass",
        "circuit: leak_mass
nodes:
  acc_a: { kind: accumulator, precharge_pressure: 60 bar, gas_volume: 1 L, polytropic_exponent: 1.4, pressure: 120 bar }
  acc_b: { kind: accumulator, precharge_pressure: 20 bar, gas_volume: 1 L, polytropic_exponent: 1.0, pressure: 40 bar }
  piston: chamber
  rod: chamber
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 50 cm^2, ring_area: 30 cm^2, stroke: 300 mm, piston_leakage: 0.5 L/min/bar }
branches:
  line_a: { kind: leak, from: acc_a, to: piston, conductance: 5 L/min/bar }
  line_b: { kind: leak, from: rod, to: acc_b, conductance: 5 L/min/bar }
",
    );
    let (ap, ar) = (50e-4, 30e-4);
    let drive =
        Drive { cylinders: vec![Signal::Sine { amplitude: 0.02, frequency: 1.5, phase: 0.0 }], controls: vec![] };
    let times = uniform_times(2.0, 1e-3);
    let res = simulate(&c, &drive, &times, SimOptions::default(), None).unwrap();
    let r = &res.recording;
    let (va, vb, x, ql) = (
        &r.channel("acc_a.V").unwrap().values,
        &r.channel("acc_b.V").unwrap().values,
        &r.channel("cyl.x").unwrap().values,
        &r.channel("cyl.leakage.q").unwrap().values,
    );
    let mut worst: f64 = 0.0;
    for k in 0..x.len() {
        worst = worst.max((va[k] - va[0] + vb[k] - vb[0] + (ap - ar) * x[k]).abs());
    }
    // the leak carried oil: the low accumulator gained it net of the cylinder's swept volume
    let leaked: f64 = ql.windows(2).map(|w| 0.5 * (w[0] + w[1]) * 1e-3).sum();
    eprintln!("leak: {:.4} L carried over 2 s; worst oil balance error {worst:.3e} m^3", leaked * 1e3);
    assert!(leaked > 0.05e-3, "{leaked}");
    assert!(worst < 1e-12 * 1e3, "{worst}");
    // and the two accumulators moved towards each other: A lost more than the sweep alone
    let n = x.len() - 1;
    assert!(va[n] - va[0] + ap * x[n] > 0.5 * leaked);
}

#[test]
fn every_cylinder_field_is_a_parameter_with_its_bounds() {
    let c = gas_spring("params", "viscous_damping: 1 kN*s/m, stribeck_force: 50 N, piston_leakage: 0.01 L/min/bar, snubber_shape: 0.3, velocity_force_2: -12 N");
    // the leak of a cylinder on a boundary and an accumulator is still a branch between them
    assert!(c.branch("cyl.leakage").is_some());
    for spec in CYLINDER_PARAMS {
        let name = format!("cyl.{}", spec.name);
        let v = circuit_parameter(&c, &name).unwrap_or_else(|e| panic!("{e}"));
        assert!(v.is_finite(), "{name}");
        assert_eq!(circuit_bounds(&c, &name), Some(spec.bounds), "{name}");
    }
    let get = |f: &str| circuit_parameter(&c, &format!("cyl.{f}")).unwrap();
    assert_eq!(
        (
            get("viscous_damping"),
            get("stribeck_force"),
            get("stribeck_velocity"),
            get("snubber_shape"),
            get("velocity_force_2")
        ),
        (1000.0, 50.0, 0.02, 0.3, -12.0)
    );
    assert!((get("piston_leakage") / (0.01 * LMB) - 1.0).abs() < 1e-12);
    assert!((get("bore") - (4.0 * 40e-4 / PI).sqrt()).abs() < 1e-12);
    assert!(circuit_parameter(&c, "cyl.no_such_field").unwrap_err().contains("no parameter"));
    // out of bounds is a located error
    let d = common::temp_dir("bounds");
    let text = "circuit: b\nnodes:\n  air: { kind: boundary, pressure: 1 bar }\n  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L }\ncylinders:\n  cyl: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, snubber_shape: 1.5, piston_leakage: -1 L/min/bar }\nbranches:\n  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }\n";
    let err = load_circuit(&common::write(&d, "b.yaml", text)).unwrap_err().to_string();
    assert!(err.contains("snubber_shape") && err.contains("piston_leakage") && err.contains("b.yaml:6:"), "{err}");
}

fn write(tag: &str, text: &str) -> std::path::PathBuf {
    let d = common::temp_dir(tag);
    common::write(&d, "c.yaml", text)
}

fn empty_data() -> Data {
    let r = Recording { time: vec![0.0, 1.0], channels: vec![] };
    Data { channels: vec![], est_input: r.clone(), val_input: r, val_index: vec![], est_start: 0 }
}

#[test]
fn the_catalogue_attaches_the_cylinder_effects_where_they_belong() {
    for id in ["viscous_friction", "stribeck_friction", "friction_shape", "snubber_band", "internal_leakage"] {
        let e = effect(id).unwrap_or_else(|| panic!("{id}"));
        let Attach::Components(targets) = e.attach else { panic!("{id} is not attached") };
        assert_eq!(targets.len(), 1);
        assert_eq!(targets[0].kind, "cylinder");
        for p in targets[0].params {
            assert!(CYLINDER_PARAMS.iter().any(|s| s.name == p.field), "{id}: {}", p.field);
        }
    }
    // the conditions: equality as before, positivity for the refinements
    assert!(AppliesIf::Equals("overshoot", 0.0).holds(0.0) && !AppliesIf::Equals("overshoot", 0.0).holds(1.0));
    assert!(AppliesIf::Positive("friction_force").holds(1.0) && !AppliesIf::Positive("friction_force").holds(0.0));
    assert!(CATALOGUE.iter().all(|e| e.id != "viscous_friction" || !matches!(e.attach, Attach::NotApplicable(_))));

    let base = |extra: &str| {
        format!(
            "circuit: two_parts
nodes:
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, pressure: 125 bar }}
  p2: chamber
  r2: chamber
  acc2: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, pressure: 100 bar }}
cylinders:
  cyl: {{ piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm{extra} }}
  other: {{ piston: p2, rod: r2, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  idle: {{ kind: pump, from: acc, to: air, flow: 0 L/min }}
  o2: {{ kind: leak, from: p2, to: acc2, conductance: 2 L/min/bar }}
  o3: {{ kind: leak, from: r2, to: acc2, conductance: 2 L/min/bar }}
"
        )
    };
    let ids = |m: &CircuitModel| -> Vec<(String, String)> {
        let (c, _) = candidates(m, &empty_data(), None, &[], &[]);
        c.iter()
            .filter(|c| c.effect.id != "bump_stop")
            .map(|c| (c.effect.id.to_string(), c.component.clone()))
            .collect()
    };
    let has = |v: &[(String, String)], id: &str, comp: &str| v.iter().any(|(i, c)| i == id && c == comp);
    let plain = CircuitModel::load(&write("cat_plain", &base("")), vec![]).unwrap();
    let v = ids(&plain);
    for comp in ["cyl", "other"] {
        for id in ["viscous_friction", "stribeck_friction", "internal_leakage", "coulomb_friction"] {
            assert!(has(&v, id, comp), "{id} on {comp}: {v:?}");
        }
        assert!(!has(&v, "friction_shape", comp) && !has(&v, "snubber_band", comp), "{v:?}");
    }
    // with friction and a snubber in the model, their shapes are candidates on that cylinder only
    let shaped =
        CircuitModel::load(&write("cat_shaped", &base(", friction_force: 300 N, snubber_damping: 20 kN*s/m")), vec![])
            .unwrap();
    let v = ids(&shaped);
    assert!(has(&v, "friction_shape", "cyl") && has(&v, "snubber_band", "cyl"), "{v:?}");
    assert!(!has(&v, "friction_shape", "other") && !has(&v, "snubber_band", "other"), "{v:?}");
    let (cands, _) = candidates(&shaped, &empty_data(), Some(&["snubber_band".to_string()]), &[], &[]);
    let names: Vec<&str> = cands[0].params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["cyl.snubber_width", "cyl.snubber_shape"]);
    // a baseline setting switches a refinement on, as a fitted effect would
    let on =
        CircuitModel::load(&write("cat_on", &base("")), vec![Setting::num("other.friction_force", 100.0)]).unwrap();
    assert!(has(&ids(&on), "friction_shape", "other"));
}

#[test]
fn a_leak_fitted_through_the_circuit_model_acts_and_keeps_the_parts_apart() {
    // two independent corners; the leak on one cylinder joins nothing new (a cylinder's two
    // chambers are one part already), so the split is unchanged and the other corner's
    // simulation is untouched
    let text = "circuit: two_corners
nodes:
  hi: { kind: boundary, pressure: 150 bar }
  lo: { kind: boundary, pressure: 10 bar }
  pa: chamber
  ra: chamber
  hi2: { kind: boundary, pressure: 150 bar }
  lo2: { kind: boundary, pressure: 10 bar }
  pb: chamber
  rb: chamber
cylinders:
  a: { piston: pa, rod: ra, piston_area: 50 cm^2, ring_area: 30 cm^2, stroke: 300 mm }
  b: { piston: pb, rod: rb, piston_area: 50 cm^2, ring_area: 30 cm^2, stroke: 300 mm }
branches:
  fa: { kind: leak, from: hi, to: pa, conductance: 0.2 L/min/bar }
  da: { kind: leak, from: ra, to: lo, conductance: 0.1 L/min/bar }
  fb: { kind: leak, from: hi2, to: pb, conductance: 0.2 L/min/bar }
  db: { kind: leak, from: rb, to: lo2, conductance: 0.1 L/min/bar }
";
    let path = write("leak_parts", text);
    let (raw, rep) = hydronet::spec::circuit::load_circuit(&path);
    assert!(rep.is_empty());
    assert_eq!(split(&raw).len(), 2);
    let m = CircuitModel::load(&path, vec![]).unwrap();
    assert_eq!(m.parameter("a.piston_leakage").unwrap(), 0.0);
    let t = uniform_times(0.05, 1e-3);
    let mut rec = Recording { time: t.clone(), channels: vec![] };
    for name in ["a.x", "b.x"] {
        rec.channels.push(hydronet::recording::Channel {
            name: name.into(),
            unit: "m".into(),
            dim: hydronet::units::Dim::LENGTH,
            values: vec![0.0; t.len()],
        });
    }
    let g = 0.05 * LMB;
    let base = m.simulate(&[], &rec).unwrap();
    let leaky = m.simulate(&[Setting::num("a.piston_leakage", g)], &rec).unwrap();
    let (_, _, q) = closed_form(g, 0.0);
    let ql = &leaky.channel("a.leakage.q").unwrap().values;
    assert!(ql.iter().all(|x| (x - q).abs() < 1e-9 * q));
    assert!(base.channel("a.leakage.q").is_none());
    // the other corner is bit for bit the same; the leaking one's piston pressure is the closed form
    assert_eq!(base.channel("pb.p").unwrap().values, leaky.channel("pb.p").unwrap().values);
    let (pp, _, _) = closed_form(g, 0.0);
    assert!((leaky.channel("pa.p").unwrap().values[3] - pp).abs() < 1.0);
    assert!((base.channel("pa.p").unwrap().values[3] - 150e5).abs() < 1.0);
}

#[test]
fn the_shape_of_a_table_made_of_viscous_friction_is_named() {
    // the model side of the fallback end to end: a table written as c v reads back as
    // viscous friction with its coefficient
    let s = 0.5;
    let vals = VELOCITY_KNOTS.map(|k| 1800.0 * k * s);
    let fields: Vec<String> = vals.iter().enumerate().map(|(j, y)| format!("velocity_force_{j}: {y} N")).collect();
    let c = gas_spring("shape_words", &format!("velocity_force_scale: 0.5 m/s, {}", fields.join(", ")));
    let values: [f64; 9] = std::array::from_fn(|j| circuit_parameter(&c, &format!("cyl.velocity_force_{j}")).unwrap());
    let shape =
        hydronet::diagnose::shape::describe(circuit_parameter(&c, "cyl.velocity_force_scale").unwrap(), &values);
    eprintln!("{}", shape.words);
    assert_eq!(shape.resembles, "viscous");
    assert!((shape.fits[0].coefficient - 1800.0).abs() < 1e-6);
}
