//! A cylinder driven by a force against a mass (a load on a rig, `load_mass`): its compression
//! and rate are states, `m x'' = F_drive + m g + F_preload - F_cyl(p, x, x')` (src/sim/drive.rs).
//! Checked against closed forms on a gas-spring strut (the piston chamber is the accumulator's
//! oil port, the rod chamber a 1 bar boundary, as the lossless link of tests/sim_gas_spring.rs):
//! - small oscillations at `f = (1/2 pi) sqrt(k/m)`, `k = n p_s A^2 / V_s` (polytropic gas);
//! - with no damping, `m v^2/2 + E_gas(V) - F_ext x` conserved, `E_gas` the closed-form work
//!   on the gas `int_V^V_s p dV` (and the cylinder's work quadrature agreeing with it);
//! - a step force, with viscous seal friction, settling at the static deflection
//!   `x = (V_s/A) (1 - (A p_s / (F + A_r p_b))^(1/n))`;
//! - bad input (a force on a cylinder with no mass, a load without a mass, a wrong unit)
//!   rejected with file:line:column.

mod common;
use hydronet::model::{load_circuit, Accumulator, Circuit, NodeKind};
use hydronet::recording::{Channel, Recording};
use hydronet::sim::drive::drive_target;
use hydronet::sim::{drive_from_recording, simulate, uniform_times, Drive, Signal, SimOptions};
use hydronet::units::Dim;
use std::f64::consts::PI;

const AP: f64 = 40e-4;
const AR: f64 = 20e-4;
const PB: f64 = 1e5;
const MASS: f64 = 400.0;

/// The strut carrying `MASS` with `extra` fields on the cylinder.
fn strut(tag: &str, extra: &str) -> Circuit {
    let d = common::temp_dir(tag);
    let text = format!(
        "circuit: loaded_gas_spring
nodes:
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }}
cylinders:
  cyl: {{ piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, load_mass: {MASS} kg{extra} }}
branches:
  idle: {{ kind: pump, from: acc, to: air, flow: 0 L/min }}
"
    );
    load_circuit(&common::write(&d, "strut.yaml", &text)).unwrap_or_else(|r| panic!("{r}"))
}

fn acc(c: &Circuit) -> Accumulator {
    match &c.nodes[c.node("acc").unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => unreachable!(),
    }
}

fn ch<'a>(r: &'a Recording, name: &str) -> &'a [f64] {
    &r.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

/// The cylinder's force at the static position, `A_p p_s - A_r p_b`: the preload that holds
/// the mass there.
fn static_force(a: &Accumulator) -> f64 {
    AP * a.initial_pressure - AR * PB
}

/// Work on the gas from the static state to volume `v`, `int_v^V_s p dV`.
fn gas_energy(a: &Accumulator, v: f64) -> f64 {
    let (ps, vs, n) = (a.initial_pressure, a.static_gas_volume(), a.polytropic_exponent);
    ps * vs / (n - 1.0) * ((vs / v).powf(n - 1.0) - 1.0)
}

/// Times of the upward zero crossings of `x`, linearly interpolated.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len())
        .filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]))
        .collect()
}

#[test]
fn a_mass_on_a_gas_spring_oscillates_at_the_polytropic_natural_frequency() {
    // held at the static position by the preload, started at 5 mm/s: 0.2 mm of amplitude
    let probe = strut("force-freq-probe", "");
    let a = acc(&probe);
    let c = strut("force-freq", &format!(", load_preload: {} N, velocity: 0.005 m/s", static_force(&a)));
    let k = a.polytropic_exponent * a.initial_pressure * AP * AP / a.static_gas_volume();
    let f_exact = (k / MASS).sqrt() / (2.0 * PI);
    let times = uniform_times(3.0, 1e-3);
    let res = simulate(&c, &Drive::still(1), &times, SimOptions::default(), None).unwrap();
    let x = ch(&res.recording, "cyl.x");
    let up = upward_crossings(&times, x);
    assert!(up.len() >= 8, "{} crossings", up.len());
    let f = (up.len() - 1) as f64 / (up[up.len() - 1] - up[0]);
    assert!((f / f_exact - 1.0).abs() < 1e-4, "natural frequency {f} Hz against sqrt(k/m)/(2 pi) = {f_exact} Hz");
    // amplitude v0 / omega
    let amp = x.iter().cloned().fold(0.0, f64::max);
    let amp_exact = 0.005 / (2.0 * PI * f_exact);
    assert!((amp / amp_exact - 1.0).abs() < 3e-3, "amplitude {amp} against {amp_exact}");
    // the velocity channel is the state's, and the gas volume follows the compression exactly
    let (v, vg) = (ch(&res.recording, "cyl.v"), ch(&res.recording, "acc.V"));
    assert!((v[0] - 0.005).abs() < 1e-15);
    for (vi, xi) in vg.iter().zip(x) {
        assert!((vi - (a.static_gas_volume() - AP * xi)).abs() < 1e-12);
    }
    eprintln!(
        "natural frequency {f:.6} Hz (closed form {f_exact:.6} Hz, k = {:.4e} N/m), amplitude {:.4} mm ({:.4})",
        k,
        amp * 1e3,
        amp_exact * 1e3
    );
}

#[test]
fn with_no_damping_the_energy_is_conserved() {
    // a large swing (30 mm) under gravity: the preload makes up the rest of the static force
    let a = acc(&strut("force-energy-probe", ""));
    let g = 9.80665;
    let f_ext = static_force(&a);
    let v0 = 0.6;
    let c = strut(
        "force-energy",
        &format!(", load_gravity: {g} m/s^2, load_preload: {} N, velocity: {v0} m/s", f_ext - MASS * g),
    );
    let times = uniform_times(2.0, 1e-3);
    let res = simulate(&c, &Drive::still(1), &times, SimOptions::default(), None).unwrap();
    let r = &res.recording;
    let (x, v, w) = (ch(r, "cyl.x"), ch(r, "cyl.v"), ch(r, "cyl.W"));
    let e0 = 0.5 * MASS * v0 * v0;
    let mut worst: f64 = 0.0;
    let mut worst_w: f64 = 0.0;
    for i in 0..x.len() {
        let e_gas = gas_energy(&a, a.static_gas_volume() - AP * x[i]);
        let e = 0.5 * MASS * v[i] * v[i] + e_gas - AP * a.initial_pressure * x[i];
        worst = worst.max((e - e0).abs());
        // the cylinder's work quadrature is the gas's energy less the rod side's
        worst_w = worst_w.max((w[i] - (e_gas - AR * PB * x[i])).abs());
    }
    let swing = x.iter().cloned().fold(0.0, |m: f64, y| m.max(y.abs()));
    assert!(swing > 0.02, "swing {swing}");
    assert!(worst < 1e-7 * e0, "energy off by {worst:e} J of {e0} J");
    assert!(worst_w < 1e-7 * e0, "work quadrature off by {worst_w:e} J");
    eprintln!(
        "swing {:.1} mm, energy {e0:.2} J conserved within {worst:.2e} J, work within {worst_w:.2e} J",
        swing * 1e3
    );
}

#[test]
fn a_step_force_settles_at_the_static_deflection() {
    let a = acc(&strut("force-step-probe", ""));
    let g = 9.80665;
    // seal friction c v: damping ratio c / (2 sqrt(k m)) = 0.28
    let c = strut(
        "force-step",
        &format!(
            ", load_gravity: {g} m/s^2, load_preload: {} N, viscous_damping: 5000 N*s/m",
            static_force(&a) - MASS * g
        ),
    );
    let df = 3000.0;
    let drive = Drive { cylinders: vec![Signal::Step { amplitude: df, time: 0.05, rise: 0.02 }], controls: vec![] };
    let times = uniform_times(3.0, 2e-3);
    let res = simulate(&c, &drive, &times, SimOptions::default(), None).unwrap();
    let x = ch(&res.recording, "cyl.x");
    let (ps, vs, n) = (a.initial_pressure, a.static_gas_volume(), a.polytropic_exponent);
    let x_exact = vs / AP * (1.0 - (AP * ps / (static_force(&a) + df + AR * PB)).powf(1.0 / n));
    let last = x[x.len() - 1];
    assert!((last / x_exact - 1.0).abs() < 1e-6, "settled at {last} m against the static deflection {x_exact} m");
    // it overshoots first (under-damped), so the settling is dynamics, not a static solve
    let peak = x.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 1.2 * x_exact, "peak {peak} against {x_exact}");
    // and the recorded force drives it the same way as the synthetic step
    let rec = Recording {
        time: times.clone(),
        channels: vec![Channel {
            name: "cyl.force".into(),
            unit: "kN".into(),
            dim: Dim::FORCE,
            values: times.iter().map(|&t| drive.cylinders[0].eval(t, t).0).collect(),
        }],
    };
    let (d2, unused) = drive_from_recording(&c, &rec).unwrap();
    assert!(unused.is_empty(), "{unused:?}");
    let x2 = simulate(&c, &d2, &times, SimOptions::default(), None).unwrap().recording;
    let last2 = ch(&x2, "cyl.x")[x.len() - 1];
    assert!((last2 / x_exact - 1.0).abs() < 1e-6, "from the recording: {last2} against {x_exact}");
    eprintln!(
        "step of {df} N: static deflection {:.4} mm (closed form {:.4} mm), peak {:.4} mm",
        last * 1e3,
        x_exact * 1e3,
        peak * 1e3
    );
}

#[test]
fn bad_force_drives_are_rejected_with_their_location() {
    let d = common::temp_dir("force-bad");
    // a load without a mass, and a mass in the wrong unit
    let text = "circuit: bad
nodes:
  air: { kind: boundary, pressure: 1 bar }
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, pressure: 125 bar }
cylinders:
  a: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, load_gravity: 9.81 m/s^2 }
  b: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, load_mass: 400 N }
branches:
  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }
";
    let e = load_circuit(&common::write(&d, "bad.yaml", text)).unwrap_err().to_string();
    assert!(e.contains("bad.yaml:6:") && e.contains("gives `load_gravity` but no `load_mass`"), "{e}");
    assert!(e.contains("bad.yaml:7:") && e.contains("load_mass"), "{e}");

    // a force on a cylinder that carries no mass: refused, naming where the cylinder is
    let plain = "circuit: plain
nodes:
  air: { kind: boundary, pressure: 1 bar }
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, pressure: 125 bar }
cylinders:
  cyl: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }
";
    let path = common::write(&d, "plain.yaml", plain);
    let c = load_circuit(&path).unwrap();
    let why = drive_target(&c, "cyl.force").unwrap_err();
    assert!(why.contains("carries no mass") && why.contains("plain.yaml:6:"), "{why}");
    // in an experiment's `drive:` list, at its own file:line:column
    let rec = Recording {
        time: vec![0.0, 0.1, 0.2],
        channels: vec![
            Channel { name: "cyl.force".into(), unit: "kN".into(), dim: Dim::FORCE, values: vec![0.0; 3] },
            Channel { name: "acc.p".into(), unit: "bar".into(), dim: Dim::PRESSURE, values: vec![125.0; 3] },
        ],
    };
    rec.write(&d.join("rec.csv")).unwrap();
    let exp = "experiment: bad_force\nmodel:\n  circuit: plain.yaml\nrecording: rec.csv\ndrive: [cyl.force]\noutputs:\n  acc.p: { gain: 1, offset: 0 }\nsplit: { validation_from: 0.1 s }\n";
    let e =
        hydronet::diagnose::experiment::Experiment::load(&common::write(&d, "exp.yaml", exp)).unwrap_err().to_string();
    assert!(e.contains("exp.yaml:5:") && e.contains("carries no mass"), "{e}");

    // a force channel in a unit that is not a force, on a loaded cylinder
    let loaded = strut("force-bad-unit", "");
    let rec = Recording {
        time: vec![0.0, 0.1],
        channels: vec![Channel { name: "cyl.force".into(), unit: "mm".into(), dim: Dim::LENGTH, values: vec![0.0; 2] }],
    };
    let e = drive_from_recording(&loaded, &rec).unwrap_err();
    assert!(e.contains("cyl.force") && e.contains("not a force"), "{e}");
    // and a motion spec aimed at it
    let e = hydronet::sim::drive_from_specs(&loaded, &["cyl=sine:10mm:1Hz".to_string()], 1.0).unwrap_err();
    assert!(e.contains("carries a mass"), "{e}");
}

#[test]
fn a_diagnosis_of_a_force_driven_strut_finds_the_seal_friction() {
    // a 400 kg mass on a strut with a damper valve, driven by a multisine force; the
    // recording's displacement and accumulator pressure (1 % noise) are outputs, the force
    // the only input; the model lacks the seal's viscous friction (3 kN s/m)
    let d = common::temp_dir("force-diagnose");
    let circuit = "circuit: loaded_strut
nodes:
  air: { kind: boundary, pressure: 1 bar }
  piston: chamber
  rod: chamber
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm, load_mass: 400 kg, load_gravity: 9.80665 m/s^2, load_preload: 45877.3 N, viscous_damping: 3000 N*s/m }
branches:
  valve: { kind: orifice, from: piston, to: acc, area: 30 mm^2 }
  breather: { kind: orifice, from: rod, to: air, area: 40 mm^2 }
";
    let path = common::write(&d, "strut.yaml", circuit);
    let c = load_circuit(&path).unwrap_or_else(|r| panic!("{r}"));
    let time = uniform_times(6.0, 2e-3);
    let force: Vec<f64> = time
        .iter()
        .map(|&t| {
            2000.0 * (2.0 * PI * t).sin()
                + 1500.0 * (2.0 * PI * 3.3 * t + 1.0).sin()
                + 1000.0 * (2.0 * PI * 6.1 * t + 2.0).sin()
        })
        .collect();
    let input = Recording {
        time: time.clone(),
        channels: vec![Channel { name: "cyl.force".into(), unit: "kN".into(), dim: Dim::FORCE, values: force }],
    };
    let (drive, _) = drive_from_recording(&c, &input).unwrap();
    let truth = simulate(&c, &drive, &time, SimOptions::default(), None).unwrap().recording;
    let mut state: u64 = 0x9E3779B97F4A7C15;
    let mut noise = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 12f64.sqrt()
    };
    let mut rec = input.clone();
    for (name, unit, dim) in [("cyl.x", "mm", Dim::LENGTH), ("acc.p", "bar", Dim::PRESSURE)] {
        let v = &truth.channel(name).unwrap().values;
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        rec.channels.push(Channel {
            name: name.into(),
            unit: unit.into(),
            dim,
            values: v.iter().map(|x| x + 0.01 * sd * noise()).collect(),
        });
    }
    rec.write(&d.join("rec.csv")).unwrap();
    let exp = "experiment: loaded_strut_viscous\nmodel:\n  circuit: strut.yaml\n  set:\n    cyl.viscous_damping: 0\nrecording: rec.csv\ndrive: [cyl.force]\noutputs:\n  cyl.x: { gain: 1, offset: 0 }\n  acc.p: { gain: 1, offset: 0 }\nsplit: { validation_from: 4 s }\neffects: all\n";
    use hydronet::diagnose::{self, experiment::Experiment, model::CircuitModel, Options};
    let exp = Experiment::load(&common::write(&d, "exp.yaml", exp)).unwrap_or_else(|r| panic!("{r}"));
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let r = diagnose::diagnose(&exp, &model, &Options { threads: 1, ..Options::default() }).unwrap().report;
    let words = r.words();
    let ids: Vec<(&str, &str)> = r.effects.iter().map(|e| (e.effect.as_str(), e.component.as_str())).collect();
    assert_eq!(ids, [("viscous_friction", "cyl")], "{words}");
    let c_fit = r.effects[0].parameters[0].value;
    assert!((c_fit / 3000.0 - 1.0).abs() < 0.02, "viscous damping {c_fit} N s/m against 3000\n{words}");
    for (ch, n) in &r.final_nrmse {
        assert!(*n < 1.3 * r.baseline.nrmse[ch].noise_floor, "{ch}: {n}\n{words}");
    }
    eprintln!(
        "force-driven strut: viscous_friction c = {c_fit:.1} N s/m (truth 3000), final NRMSE {:?}",
        r.final_nrmse
    );
}
