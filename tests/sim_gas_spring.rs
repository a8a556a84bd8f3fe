//! The gas spring with one orifice under sinusoidal motion, against the closed form; and the
//! same spring with a lossless link, which must conserve energy to the integrator's tolerance.
//!
//! Circuit: a cylinder whose piston chamber feeds an accumulator through one orifice; its rod
//! chamber breathes from a 1 bar boundary through a second orifice. Motion
//! `x = X sin(w t)` (compression positive).
//!
//! Closed forms (incompressible oil, so the gas volume is `V = V_s - A_p x` exactly):
//! - accumulator pressure `p = p_s (V_s / (V_s - A_p x))^n` (eq. 3.21): peaks
//!   `p_s (V_s/(V_s -+ A_p X))^n`; for small `X` the amplitude is `n p_s A_p X / V_s`;
//! - a quadratic orifice `dp = k q|q|`, `k = rho / (2 (Cd a)^2)`, under `q = A w X cos(w t)`
//!   dissipates per cycle `int k |q|^3 dt = k (A w X)^3 (2 pi / w) (4 / (3 pi))
//!   = (8/3) k A^3 X^3 w^2` (the mean of |cos|^3 is 4/(3 pi)). The gas spring and the
//!   constant rod-side boundary return their work over a cycle, so the cylinder's work per
//!   cycle is the sum of the two orifices' dissipation.
//!
//! Assumption: the orifice law's laminar core (`dp_cr` of a few Pa against drops of bars)
//! is negligible; the tolerance below (0.2 %) covers it.

mod common;
use hydronet::model::{load_circuit, Circuit, NodeKind};
use hydronet::sim::{simulate, uniform_times, Drive, Method, Signal, SimOptions};
use std::f64::consts::PI;

const RHO: f64 = 860.0;
const CD: f64 = 0.65;

fn circuit(piston_orifice_mm2: f64, rod_orifice_mm2: f64, n: f64) -> Circuit {
    let d = common::temp_dir("gas-spring");
    let text = format!(
        "circuit: gas_spring
nodes:
  piston: chamber
  rod: chamber
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: {n}, pressure: 125 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  valve: {{ kind: orifice, from: piston, to: acc, area: {piston_orifice_mm2} mm^2 }}
  breather: {{ kind: orifice, from: rod, to: air, area: {rod_orifice_mm2} mm^2 }}
"
    );
    let p = common::write(&d, "gas_spring.yaml", &text);
    load_circuit(&p).unwrap_or_else(|r| panic!("{r}"))
}

fn channel<'a>(r: &'a hydronet::recording::Recording, name: &str) -> &'a [f64] {
    &r.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

fn acc(c: &Circuit) -> hydronet::model::Accumulator {
    match &c.nodes[c.node("acc").unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => unreachable!(),
    }
}

#[test]
fn pressure_amplitude_and_dissipation_per_cycle_match_the_closed_form() {
    let (a_v, a_b) = (20.0, 40.0); // mm^2
    let c = circuit(a_v, a_b, 1.2);
    let ac = acc(&c);
    let (ap, ar): (f64, f64) = (40e-4, 20e-4);
    let (x0, f): (f64, f64) = (0.03, 1.5);
    let w = 2.0 * PI * f;
    let period = 1.0 / f;
    let drive = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }], controls: vec![] };
    let times = uniform_times(period, period / 2000.0);
    // the closed forms are the orifice law's without the cavitation floor: the breather's 2 bar
    // drop pulls the rod chamber to -1 bar absolute in compression, where real oil cavitates
    // (session 9, SimOptions::cavitation); the law is off here
    let opts = SimOptions { cavitation: None, ..SimOptions::default() };
    let res = simulate(&c, &drive, &times, opts, None).unwrap();
    let r = &res.recording;
    let p = channel(r, "acc.p");
    let (pmax, pmin) = (p.iter().cloned().fold(f64::MIN, f64::max), p.iter().cloned().fold(f64::MAX, f64::min));
    let (ps, vs, n) = (ac.initial_pressure, ac.static_gas_volume(), ac.polytropic_exponent);
    let pmax_exact = ps * (vs / (vs - ap * x0)).powf(n);
    let pmin_exact = ps * (vs / (vs + ap * x0)).powf(n);
    // sampled at 2000 points per cycle, the peak is found to (pi/2000)^2/2 of the swing
    assert!((pmax / pmax_exact - 1.0).abs() < 2e-6, "p_max {pmax} vs {pmax_exact}");
    assert!((pmin / pmin_exact - 1.0).abs() < 2e-6, "p_min {pmin} vs {pmin_exact}");
    // the gas volume follows the displacement exactly
    let v = channel(r, "acc.V");
    let x = channel(r, "cyl.x");
    for (vi, xi) in v.iter().zip(x) {
        assert!((vi - (vs - ap * xi)).abs() < 1e-12, "{vi} {xi}");
    }
    // energy per cycle: the cylinder's work equals both orifices' dissipation
    let wk = channel(r, "cyl.W");
    let e_cycle = wk[wk.len() - 1] - wk[0];
    let k = |a_mm2: f64| RHO / (2.0 * (CD * a_mm2 * 1e-6).powi(2));
    let e_exact = 8.0 / 3.0 * (k(a_v) * ap.powi(3) + k(a_b) * ar.powi(3)) * x0.powi(3) * w * w;
    assert!((e_cycle / e_exact - 1.0).abs() < 2e-3, "dissipated {e_cycle} J vs closed form {e_exact} J");
    // and the drop over the valve is the quadratic law of the piston flow
    let dq = channel(r, "valve.q");
    let pp = channel(r, "piston.p");
    let i = dq.iter().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())).unwrap().0;
    let dp = pp[i] - p[i];
    assert!((dp / (k(a_v) * dq[i] * dq[i].abs()) - 1.0).abs() < 1e-3, "{dp}");
    eprintln!("p_max {:.4} bar (exact {:.4}), p_min {:.4} bar (exact {:.4}), dissipated {e_cycle:.3} J per cycle (closed form {e_exact:.3} J)", pmax / 1e5, pmax_exact / 1e5, pmin / 1e5, pmin_exact / 1e5);
}

#[test]
fn small_amplitude_matches_the_linearised_spring() {
    let c = circuit(20.0, 40.0, 1.4);
    let ac = acc(&c);
    let x0 = 1e-4;
    let drive = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: 1.0, phase: 0.0 }], controls: vec![] };
    let res = simulate(&c, &drive, &uniform_times(1.0, 1e-3), SimOptions::default(), None).unwrap();
    let p = channel(&res.recording, "acc.p");
    let amp = 0.5 * (p.iter().cloned().fold(f64::MIN, f64::max) - p.iter().cloned().fold(f64::MAX, f64::min));
    let lin = ac.polytropic_exponent * ac.initial_pressure * 40e-4 * x0 / ac.static_gas_volume();
    // relative nonlinearity ~ (n+1) A X / (2 V_s) = 1e-3
    assert!((amp / lin - 1.0).abs() < 2e-3, "{amp} vs {lin}");
}

/// Work on the gas from the static state to volume `v`: `int_v^V_s p dV`.
fn gas_energy(a: &hydronet::model::Accumulator, v: f64) -> f64 {
    let (ps, vs, n) = (a.initial_pressure, a.static_gas_volume(), a.polytropic_exponent);
    if (n - 1.0).abs() < 1e-12 {
        ps * vs * (vs / v).ln()
    } else {
        ps * vs / (n - 1.0) * ((vs / v).powf(n - 1.0) - 1.0)
    }
}

/// The lossless link: the cylinder's piston chamber is the accumulator's oil port itself and
/// its rod chamber the 1 bar boundary, so no branch carries the cylinder flow (the one branch,
/// an idle pump, only keeps the graph connected). A "very large orifice" is not used: at
/// 1 m^2 its conductance turns the rounding of a 125 bar pressure (3e-9 Pa) into a flow
/// residual of 1e-5 L/s, far above the solver's 1e-11 L/s tolerance.
fn lossless() -> Circuit {
    let d = common::temp_dir("lossless");
    let text = "circuit: lossless_gas_spring
nodes:
  air: { kind: boundary, pressure: 1 bar }
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }
cylinders:
  cyl: { piston: acc, rod: air, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  idle: { kind: pump, from: acc, to: air, flow: 0 L/min }
";
    load_circuit(&common::write(&d, "lossless.yaml", text)).unwrap_or_else(|r| panic!("{r}"))
}

#[test]
fn a_lossless_link_conserves_energy_to_the_integrator_tolerance() {
    let c = lossless();
    let ac = acc(&c);
    let (ar, pb) = (20e-4, 1e5);
    let drive =
        Drive { cylinders: vec![Signal::Sweep { amplitude: 0.04, f0: 0.5, f1: 4.0, duration: 2.0 }], controls: vec![] };
    let mut errs = Vec::new();
    for (method, dt) in [(Method::Rk4, 2e-3), (Method::Rk4, 1e-3), (Method::Heun, 2e-3), (Method::Heun, 1e-3)] {
        let opts = SimOptions { method, ..Default::default() };
        let res = simulate(&c, &drive, &uniform_times(2.0, dt), opts, None).unwrap();
        let r = &res.recording;
        let (wk, v, x) = (channel(r, "cyl.W"), channel(r, "acc.V"), channel(r, "cyl.x"));
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in 0..wk.len() {
            // work in = gas energy stored - work of the 1 bar boundary refilling the rod side
            let e = gas_energy(&ac, v[i]) - pb * ar * x[i];
            worst = worst.max((wk[i] - e).abs());
            scale = scale.max(e.abs());
        }
        eprintln!("{method:?} dt {dt}: energy balance error {worst:.3e} J of {scale:.1} J");
        errs.push(worst / scale);
    }
    assert!(errs[1] < 1e-10, "RK4 energy error {:.3e}", errs[1]);
    assert!(errs[3] < 1e-5, "Heun energy error {:.3e}", errs[3]);
    // the error is the integrator's: it falls with the step at the method's order
    let (o4, o2) = ((errs[0] / errs[1]).log2(), (errs[2] / errs[3]).log2());
    eprintln!("observed order of the energy error: RK4 {o4:.2}, Heun {o2:.2}");
    assert!(o4 > 3.5 && o2 > 1.7, "orders {o4} {o2}");
}
