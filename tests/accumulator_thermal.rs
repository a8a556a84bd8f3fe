//! The accumulator gas with a thermal time constant (`thermal_time_constant`, sim::gas)
//! against its closed forms, and the accumulator's oil fill (`oil_volume`).
//!
//! Circuit: a cylinder whose piston chamber feeds an accumulator through an orifice; its rod
//! chamber breathes from a 1 bar boundary. With incompressible oil the gas volume is
//! `V = V_s - A_p x` exactly, so the gas law alone sets the accumulator pressure:
//! - `tau -> 0`: isothermal, `p = p_s V_s / V`;
//! - `tau -> infinity`: adiabatic, `p = p_s (V_s / V)^gamma`;
//! - small sinusoidal strokes: the p-V loop's area `pi (p_s / V_s) dV^2 (gamma - 1) w tau /
//!   (1 + (w tau)^2)` (the linearised energy equation, sim::gas::loop_area).

mod common;
use hydronet::model::{load_circuit, Accumulator, Circuit, NodeKind};
use hydronet::sim::{gas, simulate, uniform_times, Drive, Signal, SimOptions};
use std::f64::consts::PI;

const AP: f64 = 40e-4;

fn circuit(acc_fields: &str) -> Circuit {
    let d = common::temp_dir("acc-thermal");
    let text = format!(
        "circuit: thermal_gas_spring
nodes:
  piston: chamber
  rod: chamber
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, {acc_fields} }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  valve: {{ kind: orifice, from: piston, to: acc, area: 20 mm^2 }}
  breather: {{ kind: orifice, from: rod, to: air, area: 40 mm^2 }}
"
    );
    let p = common::write(&d, "thermal.yaml", &text);
    load_circuit(&p).unwrap_or_else(|r| panic!("{r}"))
}

fn acc(c: &Circuit) -> Accumulator {
    match &c.nodes[c.node("acc").unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => unreachable!(),
    }
}

fn ch<'a>(r: &'a hydronet::recording::Recording, name: &str) -> &'a [f64] {
    &r.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

/// Worst relative deviation of `acc.p` from `law(V)` over a 1 Hz, 30 mm stroke.
fn worst_against(c: &Circuit, law: &dyn Fn(f64) -> f64) -> f64 {
    let drive =
        Drive { cylinders: vec![Signal::Sine { amplitude: 0.03, frequency: 1.0, phase: 0.0 }], controls: vec![] };
    let res = simulate(c, &drive, &uniform_times(1.0, 1e-3), SimOptions::default(), None).unwrap();
    let (p, v) = (ch(&res.recording, "acc.p"), ch(&res.recording, "acc.V"));
    p.iter().zip(v).map(|(p, v)| (p / law(*v) - 1.0).abs()).fold(0.0, f64::max)
}

#[test]
fn a_fast_heat_exchange_is_isothermal() {
    let c = circuit("pressure: 125 bar, thermal_time_constant: 0.1 ms");
    let a = acc(&c);
    let (ps, vs) = (a.initial_pressure, a.static_gas_volume());
    let worst = worst_against(&c, &|v| ps * vs / v);
    // theta - 1 ~ (gamma - 1) tau |V'|/V = 0.4 x 1e-4 x 0.75/s = 3e-5
    assert!(worst < 1e-4, "isothermal closed form: worst relative deviation {worst:e}");
    // and it is not the adiabatic spring (12 % volume change)
    assert!(worst_against(&c, &|v| ps * (vs / v).powf(1.4)) > 0.03);
    eprintln!("tau = 0.1 ms: {worst:.2e} from p V = const");
}

#[test]
fn no_heat_exchange_is_adiabatic_with_the_heat_capacity_ratio() {
    for gamma in [1.4, 1.3] {
        let c = circuit(&format!("pressure: 125 bar, thermal_time_constant: 1e9 s, heat_capacity_ratio: {gamma}"));
        let a = acc(&c);
        let (ps, vs) = (a.initial_pressure, a.static_gas_volume());
        let worst = worst_against(&c, &|v| ps * (vs / v).powf(gamma));
        assert!(worst < 1e-6, "adiabatic closed form, gamma {gamma}: worst relative deviation {worst:e}");
        eprintln!("tau = 1e9 s, gamma {gamma}: {worst:.2e} from p V^gamma = const");
    }
}

#[test]
fn a_sinusoidal_stroke_draws_the_linearised_hysteresis_loop() {
    let f = 1.0;
    let w = 2.0 * PI * f;
    for wt in [1.0, 3.0] {
        let tau = wt / w;
        let c = circuit(&format!("pressure: 125 bar, thermal_time_constant: {tau} s"));
        let a = acc(&c);
        let x0 = 0.5e-3;
        let drive =
            Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }], controls: vec![] };
        let n_cycle = 2000;
        let cycles = 6;
        let res = simulate(
            &c,
            &drive,
            &uniform_times(cycles as f64 / f, 1.0 / (f * n_cycle as f64)),
            SimOptions::default(),
            None,
        )
        .unwrap();
        let (p, v) = (ch(&res.recording, "acc.p"), ch(&res.recording, "acc.V"));
        // the last cycle (the start-up transient decays as exp(-t / tau)): the loop's area
        let s = (cycles - 1) * n_cycle;
        let mut area = 0.0;
        for i in s..s + n_cycle {
            area += 0.5 * ((p[i] - a.initial_pressure) + (p[i + 1] - a.initial_pressure)) * (v[i + 1] - v[i]);
        }
        let exact = gas::loop_area(&a, tau, w, AP * x0);
        // compressing (V falling) at higher pressure than expanding: the gas takes work
        assert!(area < 0.0, "the loop runs the wrong way: {area}");
        assert!((-area / exact - 1.0).abs() < 0.03, "w tau {wt}: loop area {} J vs linearised {exact} J", -area);
        // the temperature rises and falls about the wall's
        let th = ch(&res.recording, "acc.T_ratio");
        let (lo, hi) = th[s..].iter().fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
        assert!(lo < 1.0 && hi > 1.0, "{lo} {hi}");
        eprintln!(
            "w tau {wt}: loop area {:.5} J, linearised {exact:.5} J ({:+.2} %)",
            -area,
            100.0 * (-area / exact - 1.0)
        );
    }
}

#[test]
fn without_a_time_constant_the_gas_is_polytropic_as_before() {
    let c = circuit("pressure: 125 bar, polytropic_exponent: 1.2");
    let a = acc(&c);
    assert!(!a.is_thermal());
    let (ps, vs) = (a.initial_pressure, a.static_gas_volume());
    assert!(worst_against(&c, &|v| ps * (vs / v).powf(1.2)) < 1e-9);
}

#[test]
fn the_oil_fill_sets_the_static_pressure() {
    // 1.5 L of oil in a 2.5 L accumulator precharged to 50 bar: p_s = 50 x 2.5 / 1.0 = 125 bar
    let c = circuit("oil_volume: 1.5 L");
    let a = acc(&c);
    assert!((a.initial_pressure - 125e5).abs() < 1e-6, "{}", a.initial_pressure);
    assert!((a.oil_volume() - 1.5e-3).abs() < 1e-15);
    assert!((a.static_gas_volume() - 1.0e-3).abs() < 1e-15);
    let res = simulate(&c, &Drive::still(1), &uniform_times(0.01, 1e-3), SimOptions::default(), None).unwrap();
    assert!((ch(&res.recording, "acc.p")[0] - 125e5).abs() < 1e-3);

    let d = common::temp_dir("acc-oil-bad");
    let base = "circuit: bad\nnodes:\n  air: { kind: boundary, pressure: 1 bar }\n";
    let both = common::write(&d, "both.yaml", &format!("{base}  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, pressure: 125 bar, oil_volume: 1 L }}\nbranches:\n  o: {{ kind: orifice, from: acc, to: air, area: 1 mm^2 }}\n"));
    let e = load_circuit(&both).unwrap_err().to_string();
    assert!(e.contains("both `pressure` and `oil_volume`") && e.contains("both.yaml:4:"), "{e}");
    let full = common::write(&d, "full.yaml", &format!("{base}  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, oil_volume: 2.5 L }}\nbranches:\n  o: {{ kind: orifice, from: acc, to: air, area: 1 mm^2 }}\n"));
    let e = load_circuit(&full).unwrap_err().to_string();
    assert!(e.contains("no gas would be left") && e.contains("full.yaml:4:"), "{e}");
}
