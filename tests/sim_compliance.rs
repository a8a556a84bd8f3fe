//! Compliant nodes (oil bulk modulus plus hose compliance, `compliance:` on a junction or a
//! chamber) and the ROS2 integrator their stiffness asks for.
//!
//! - an RC case with a closed form: a compliant volume `C = V / beta` discharging through a
//!   laminar leak `G` into a boundary, `p - p_b = (p0 - p_b) e^{-t/tau}`, `tau = C / G`; and
//!   the same volume fed by a cylinder's sinusoidal flow `q(t)`, `tau u' + u = q / G`;
//! - a cylinder compressing a compliant chamber closed by a check valve:
//!   `p - p0 = (V0 - V) / (V / beta + C_h)` (so `dp = beta dV / V` without hoses);
//! - oil conservation with compressibility in a closed circuit;
//! - the stiff limit: a very stiff compliant chamber gives the incompressible answer;
//! - ROS2's step control: every input interval ended on its sample, a replay on the same steps.

mod common;
use common::alloc::allocations_in_steps;
use hydronet::model::{load_circuit, Circuit, NodeKind};
use hydronet::network::Network;
use hydronet::sim::{simulate, uniform_times, Drive, Method, Signal, SimOptions, SimResult, Simulator};
use std::f64::consts::PI;

#[global_allocator]
static A: common::alloc::Counting = common::alloc::Counting;

fn circuit(tag: &str, text: &str) -> Circuit {
    let d = common::temp_dir(tag);
    let p = common::write(&d, &format!("{tag}.yaml"), text);
    load_circuit(&p).unwrap_or_else(|r| panic!("{r}"))
}

fn channel<'a>(r: &'a SimResult, name: &str) -> &'a [f64] {
    &r.recording.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

const BETA: f64 = 1.5e9;
const V0: f64 = 0.4e-3;
/// Laminar conductance of the RC leak, m^3/s/Pa (16 L/min/bar): `tau = V0 / beta / G`.
const G: f64 = 16.0 / 6e4 / 1e5;

fn tau() -> f64 {
    V0 / BETA / G
}

/// A compliant junction at 100 bar discharging through a laminar leak into 1 bar.
fn rc() -> Circuit {
    circuit(
        "rc",
        "circuit: rc
nodes:
  vol: { kind: junction, compliance: { volume: 0.4 L, bulk_modulus: 1.5 GPa, pressure: 100 bar } }
  out: { kind: boundary, pressure: 1 bar }
branches:
  leak: { kind: leak, from: vol, to: out, conductance: 16 L/min/bar }
",
    )
}

/// The closed forms here are the linear RC's: the driven one swings the junction by 1.9 bar
/// about 1 bar, below zero absolute, where real oil cavitates; the cavitation law (session 9,
/// `SimOptions::cavitation`) is off in these runs.
fn opts(method: Method, auto: bool) -> SimOptions {
    SimOptions { method, auto_implicit: auto, cavitation: None, ..Default::default() }
}

#[test]
fn rc_discharge_matches_the_closed_form_explicit_and_implicit() {
    let c = rc();
    let tau = tau();
    assert!((tau - 1e-4).abs() < 1e-9, "tau {tau}");
    let d = Drive { cylinders: vec![], controls: vec![] };
    let (p0, pb) = (100e5, 1e5);
    // explicit RK4, sub-stepped to its stable step: accurate against the closed form
    let times = uniform_times(1e-3, 2e-5);
    let r = simulate(&c, &d, &times, opts(Method::Rk4, false), None).unwrap();
    assert_eq!(r.method, Method::Rk4);
    // ||J|| = 1/tau: h = 0.5 * 2.785 tau
    assert!((r.stable_step / (0.5 * 2.785 * tau) - 1.0).abs() < 1e-3, "stable step {}", r.stable_step);
    let p = channel(&r, "vol.p");
    let err = times.iter().zip(p).map(|(t, p)| (p - (pb + (p0 - pb) * (-t / tau).exp())).abs()).fold(0.0, f64::max);
    // RK4 at h = tau/5: local error ~ z^5/120 = 2.7e-6 of the value
    assert!(err < 1e-5 * (p0 - pb), "explicit error {err} Pa");

    // at a 1 ms input interval (10 tau) the explicit method must sub-step
    let coarse = uniform_times(5e-3, 1e-3);
    let re = simulate(&c, &d, &coarse, opts(Method::Rk4, false), None).unwrap();
    assert_eq!(re.substeps, 8, "sub-steps of 1 ms at a stable step of 1.39 tau");
    // ROS2 at h = 10 tau: stable, no overshoot, and exactly its L-stable amplification
    // factor R(z) = 1 + 2z/D + (z^2/2 - z)/D^2, D = 1 - gamma z, per step on this linear case
    // (without the step-error check, which would refine the first steps)
    let ri = simulate(&c, &d, &coarse, SimOptions { pressure_tol: f64::INFINITY, ..opts(Method::Ros2, false) }, None)
        .unwrap();
    assert_eq!(ri.substeps, 1);
    let pi = channel(&ri, "vol.p");
    let z = -1e-3 / tau;
    let g = 1.0 + 1.0 / 2f64.sqrt();
    let dd = 1.0 - g * z;
    let rz = 1.0 + 2.0 * z / dd + (0.5 * z * z - z) / (dd * dd);
    assert!(rz > 0.0 && rz < 0.11, "R(z) {rz}");
    for (n, p) in pi.iter().enumerate() {
        let expect = (p0 - pb) * rz.powi(n as i32);
        assert!((p - pb - expect).abs() < 1e-6 * (p0 - pb), "step {n}: {} vs {expect}", p - pb);
        assert!(*p >= pb - 1e-3, "no undershoot below the boundary: {p}");
    }
    // the explicit sub-stepped run: RK4's own amplification factor at h = tau 10/8, and
    // like ROS2 and the closed form (e^-10 per interval) below 1e-4 of the drop after one
    // interval
    let zr = z / 8.0;
    let r4 = 1.0 + zr + zr * zr / 2.0 + zr.powi(3) / 6.0 + zr.powi(4) / 24.0;
    for (n, (t, p)) in coarse.iter().zip(channel(&re, "vol.p")).enumerate() {
        let expect = (p0 - pb) * r4.powi(8 * n as i32);
        assert!((p - pb - expect).abs() < 1e-6 * (p0 - pb), "step {n}: {} vs {expect}", p - pb);
        let exact = (p0 - pb) * (-t / tau).exp();
        // ROS2 damps by R(-10) = 0.107 per step, RK4's eight sub-steps by 7.9e-5, the closed
        // form by e^-10 = 4.5e-5: all below 1e-4 of the drop once ROS2 has taken 5 steps
        if n >= 5 {
            assert!(
                (p - pb - exact).abs() < 1e-4 * (p0 - pb) && (pi[n] - pb - exact).abs() < 1e-4 * (p0 - pb),
                "n {n}"
            );
        }
    }
}

/// A cylinder's piston flow `q = A_p v` (an incompressible chamber) enters a compliant
/// junction through a short, stiff link; the junction leaks into 1 bar through `G`.
fn driven() -> Circuit {
    circuit(
        "rc_driven",
        "circuit: rc_driven
nodes:
  piston: chamber
  rod: chamber
  vol: { kind: junction, compliance: { volume: 0.4 L, bulk_modulus: 1.5 GPa, pressure: 1 bar } }
  out: { kind: boundary, pressure: 1 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  link: { kind: leak, from: piston, to: vol, conductance: 1000 L/min/bar }
  leak: { kind: leak, from: vol, to: out, conductance: 16 L/min/bar }
  breather: { kind: leak, from: rod, to: out, conductance: 1000 L/min/bar }
",
    )
}

/// `u = p - p_b` of `tau u' + u = q0 cos(w t) / G`, `u(0) = 0`.
fn driven_exact(t: f64, q0: f64, w: f64) -> f64 {
    let tau = tau();
    let wt = w * tau;
    let a = q0 / G / (1.0 + wt * wt);
    a * ((w * t).cos() + wt * (w * t).sin()) - a * (-t / tau).exp()
}

#[test]
fn driven_rc_implicit_at_ten_time_constants_matches_the_closed_form_and_the_explicit_run() {
    let c = driven();
    let (x0, f) = (0.01, 2.0);
    let w = 2.0 * PI * f;
    let q0 = 40e-4 * x0 * w;
    let d = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }], controls: vec![] };
    let times = uniform_times(0.5, 1e-3);
    let t0 = std::time::Instant::now();
    let re = simulate(&c, &d, &times, opts(Method::Rk4, false), None).unwrap();
    let te = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let ri = simulate(&c, &d, &times, opts(Method::Ros2, false), None).unwrap();
    let ti = t0.elapsed().as_secs_f64();
    // the default (RK4 with auto_implicit) switches to ROS2 on this stiff circuit
    let ra = simulate(&c, &d, &times, SimOptions { cavitation: None, ..SimOptions::default() }, None).unwrap();
    assert_eq!(ra.method, Method::Ros2);
    assert_eq!(channel(&ra, "vol.p"), channel(&ri, "vol.p"));
    eprintln!(
        "driven RC, 0.5 s at 1 ms, tau = {:.2e} s: RK4 {} sub-steps, {} solves, {:.2} ms; ROS2 {} solves, {:.2} ms",
        tau(),
        re.substeps,
        re.solves,
        te * 1e3,
        ri.solves,
        ti * 1e3
    );
    assert!(re.substeps >= 8);
    assert!(ri.solves * 5 < re.solves, "ROS2 {} solves vs RK4 {}", ri.solves, re.solves);
    let amp = q0 / G;
    let (pe, pi) = (channel(&re, "vol.p"), channel(&ri, "vol.p"));
    let mut err_e: f64 = 0.0;
    let mut err_i: f64 = 0.0;
    for (k, t) in times.iter().enumerate() {
        // the link's own drop is negligible: q / 1000 L/min/bar
        let u = driven_exact(*t, q0, w);
        err_e = err_e.max((pe[k] - 1e5 - u).abs());
        if *t >= 5e-3 {
            err_i = err_i.max((pi[k] - 1e5 - u).abs());
        }
    }
    eprintln!(
        "max error against the closed form (amplitude {:.3} bar): RK4 {:.3e}, ROS2 {:.3e} of the amplitude",
        amp / 1e5,
        err_e / amp,
        err_i / amp
    );
    // the link (1000 L/min/bar) adds a drop q / G_link = 1.6 % of u at most, plus its own
    // lag on the chamber: both below 2 % of the amplitude; the implicit and explicit runs
    // agree much better than that with each other
    assert!(err_e < 0.02 * amp, "explicit {err_e}");
    assert!(err_i < 0.02 * amp, "implicit {err_i}");
    let diff = pe.iter().zip(pi).skip(5).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(diff < 1e-3 * amp, "ROS2 vs RK4 {diff} Pa of {amp}");
}

/// The cylinder's own chamber compliant (piston side, or rod side), leaking into 1 bar through
/// `G`; the other side breathes. Its volume `V0 -+ A x` follows the cylinder, with no link
/// between: the swept volume enters through `V(x)` alone.
fn chamber_driven(side: &str) -> Circuit {
    let (piston, rod) = if side == "piston" {
        ("{ kind: chamber, compliance: { volume: 0.4 L, bulk_modulus: 1.5 GPa, pressure: 1 bar } }", "chamber")
    } else {
        ("chamber", "{ kind: chamber, compliance: { volume: 0.4 L, bulk_modulus: 1.5 GPa, pressure: 1 bar } }")
    };
    let (leaky, other) = if side == "piston" { ("piston", "rod") } else { ("rod", "piston") };
    circuit(
        &format!("chamber_{side}"),
        &format!(
            "circuit: chamber_{side}
nodes:
  piston: {piston}
  rod: {rod}
  out: {{ kind: boundary, pressure: 1 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  leak: {{ kind: leak, from: {leaky}, to: out, conductance: 16 L/min/bar }}
  breather: {{ kind: leak, from: {other}, to: out, conductance: 1000 L/min/bar }}
"
        ),
    )
}

#[test]
fn a_compliant_cylinder_chamber_is_charged_by_its_own_swept_volume() {
    // compression (x > 0) pushes A_p v out of the piston chamber's volume and draws A_r v into
    // the rod chamber's: with the chamber leaking through G, tau u' + u = +-A v / G (the
    // driven RC's closed form with q0 = A x0 w, the sign the side's). A swept volume missing,
    // with the wrong sign or the wrong area fails this by the whole amplitude.
    let (x0, f) = (1e-3, 2.0);
    let w = 2.0 * PI * f;
    let d = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }], controls: vec![] };
    let times = uniform_times(0.5, 1e-3);
    for (side, area, sign) in [("piston", 40e-4, 1.0), ("rod", 20e-4, -1.0)] {
        let c = chamber_driven(side);
        let q0 = area * x0 * w;
        let amp = q0 / G;
        for m in [Method::Rk4, Method::Ros2] {
            let r = simulate(&c, &d, &times, opts(m, false), None).unwrap();
            let p = channel(&r, &format!("{side}.p"));
            let mut err: f64 = 0.0;
            for (k, t) in times.iter().enumerate().skip(5) {
                err = err.max((p[k] - 1e5 - sign * driven_exact(*t, q0, w)).abs());
            }
            eprintln!("{side} chamber, {m:?}: max error {:.2e} of the amplitude {:.3} bar", err / amp, amp / 1e5);
            // the volume moves by A x0 = 1 % (piston) or 0.5 % (rod) of V0; the linear closed
            // form holds far better than that here (RK4 measured 7e-5 of the amplitude). ROS2,
            // its step at ten time constants, lags the directly driven volume by 3.7 % of the
            // amplitude (0.007 bar, far inside its 0.2 bar step check): one reason the
            // diagnosis runs compliant circuits explicitly (diagnose/model.rs)
            let tol = if m == Method::Rk4 { 1e-3 } else { 0.05 };
            assert!(err < tol * amp, "{side} {m:?}: {err} Pa of {amp}");
        }
    }
}

#[test]
fn ros2_converges_at_second_order_on_the_driven_rc() {
    let c = driven();
    let (x0, f) = (0.01, 50.0);
    let d = Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }], controls: vec![] };
    let end = 0.02;
    let reference = simulate(
        &c,
        &d,
        &[0.0, end],
        SimOptions {
            method: Method::Rk4,
            auto_implicit: false,
            max_step: Some(tau() / 20.0),
            cavitation: None,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let pref = *channel(&reference, "vol.p").last().unwrap();
    let err = |h: f64| {
        let r = simulate(
            &c,
            &d,
            &[0.0, end],
            SimOptions {
                method: Method::Ros2,
                max_step: Some(h),
                pressure_tol: f64::INFINITY,
                cavitation: None,
                ..Default::default()
            },
            None,
        )
        .unwrap();
        (channel(&r, "vol.p").last().unwrap() - pref).abs()
    };
    let (e1, e2, e3) = (err(tau() / 8.0), err(tau() / 16.0), err(tau() / 32.0));
    eprintln!(
        "ROS2 errors at tau/8, tau/16, tau/32: {e1:.3e}, {e2:.3e}, {e3:.3e} Pa (ratios {:.2}, {:.2})",
        e1 / e2,
        e2 / e3
    );
    // second order: the ratio of successive halvings tends to 4 (3.3 and 3.6 measured: the
    // h^3 term is still visible at h = tau/8)
    assert!(e1 / e2 > 3.0 && e2 / e3 > e1 / e2 && e2 / e3 < 4.2, "order: ratios {} {}", e1 / e2, e2 / e3);
}

fn closed_chamber(hose: &str) -> Circuit {
    circuit(
        "closed",
        &format!(
            "circuit: closed
nodes:
  piston: {{ kind: chamber, compliance: {{ volume: 0.4 L, bulk_modulus: 1.5 GPa, pressure: 50 bar{hose} }} }}
  rod: chamber
  supply: {{ kind: boundary, pressure: 50 bar }}
  air: {{ kind: boundary, pressure: 1 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  refill: {{ kind: check_valve, from: supply, to: piston, max_area: 20 mm^2, full_open_flow: 20 L/min, crack_pressure: 0.5 bar, leak_area: 0.01 mm^2 }}
  breather: {{ kind: orifice, from: rod, to: air, area: 40 mm^2 }}
"
        ),
    )
}

#[test]
fn compressing_a_closed_compliant_chamber_raises_it_by_beta_dv_over_v() {
    // 1 mm of compression in 10 ms, held for 10 ms, then 2 mm of extension: 1 % of the
    // chamber's volume in, then out past the start so the check valve refills it
    let t = vec![0.0, 0.01, 0.02, 0.04, 0.06];
    let x = vec![0.0, 1e-3, 1e-3, -1e-3, -1e-3];
    let d = Drive { cylinders: vec![Signal::Samples { t: t.clone(), x, v: None }], controls: vec![] };
    let times = uniform_times(0.06, 1e-3);
    for (hose, ch) in [("", 0.0), (", hose_compliance: 0.5 cm^3/bar", 0.5e-6 / 1e5)] {
        let c = closed_chamber(hose);
        let r = simulate(&c, &d, &times, SimOptions::default(), None).unwrap();
        assert_eq!(r.method, Method::Ros2);
        let p = channel(&r, "piston.p");
        let xs = channel(&r, "cyl.x");
        let m = channel(&r, "piston.V_stored");
        let ap = 40e-4;
        let dv = ap * 1e-3;
        for k in 0..=20 {
            // the equation of state with the oil the seat leakage lets out (m < 0)
            let v = V0 - ap * xs[k];
            let expect = 50e5 + (V0 - v + m[k]) / (v / BETA + ch);
            assert!(
                (p[k] - expect).abs() < 1e-6 * (expect - 50e5).abs().max(1e5),
                "{hose} t {}: {} vs {expect}",
                times[k],
                p[k]
            );
            // the seat leakage (0.01 mm^2, turbulent: sqrt(dp rho / 2) Cd a = 1.2e-6 m^3/s at
            // 150 bar) is small: 1.8e-8 m^3 over the 15 ms at pressure, below 1 % of dV
            assert!(m[k] <= 1e-15 && -m[k] < 1e-2 * dv, "leakage {}", m[k]);
        }
        if ch == 0.0 {
            // dp = beta dV / V at the end of the stroke: 151.5 bar, less the leakage's share
            let ideal = BETA * dv / (V0 - dv);
            assert!((p[10] - 50e5 - ideal).abs() < 5e-3 * ideal, "{} vs {ideal}", p[10] - 50e5);
        } else {
            // the hose takes up part of the volume: a softer rise
            assert!(p[10] - 50e5 < 0.9 * BETA * ap * 1e-3 / V0);
        }
        // held: the check valve keeps the oil in but for its seat leakage
        assert!(p[20] < p[10] && p[10] - p[20] < 1e-2 * (p[10] - 50e5));
        // extended past the start: the check valve refills the chamber, its pressure sits
        // just below the supply (the crack pressure and the flow's drop), oil stored > 0
        assert!(m[0] == 0.0 && m[60] > 0.9 * ap * 1e-3, "refilled {} m^3", m[60]);
        assert!(p[60] < 50e5 && p[60] > 49e5, "refilled at {} bar", p[60] / 1e5);
    }
}

fn closed_loop() -> Circuit {
    circuit(
        "loop",
        "circuit: closed_loop
nodes:
  piston: { kind: chamber, compliance: { volume: 0.5 L } }
  mid: { kind: junction, compliance: { volume: 0.1 L, bulk_modulus: 1.2 GPa, hose_compliance: 0.02 cm^3/bar } }
  rod: chamber
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }
  air: { kind: boundary, pressure: 1 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  valve: { kind: orifice, from: piston, to: mid, area: 5 mm^2 }
  hose: { kind: orifice, from: mid, to: acc, area: 20 mm^2 }
  breather: { kind: orifice, from: rod, to: air, area: 40 mm^2 }
",
    )
}

#[test]
fn oil_is_conserved_with_compressibility() {
    let c = closed_loop();
    let acc = match &c.nodes[c.node("acc").unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => unreachable!(),
    };
    let d = Drive { cylinders: vec![Signal::Sine { amplitude: 0.02, frequency: 1.5, phase: 0.0 }], controls: vec![] };
    let times = uniform_times(1.0, 1e-3);
    for (m, auto) in [(Method::Rk4, false), (Method::Ros2, false), (Method::Heun, true)] {
        let r = simulate(&c, &d, &times, opts(m, auto), None).unwrap();
        let (mp, mm, vg) = (channel(&r, "piston.V_stored"), channel(&r, "mid.V_stored"), channel(&r, "acc.V"));
        let p = channel(&r, "piston.p");
        // the start pressure is the static solve's: the accumulator's
        assert!((p[0] - 125e5).abs() < 1.0, "p0 {}", p[0]);
        assert!((vg[0] - acc.static_gas_volume()).abs() < 1e-15);
        let swing = p.iter().cloned().fold(f64::MIN, f64::max) - p.iter().cloned().fold(f64::MAX, f64::min);
        assert!(swing > 20e5, "the chamber's pressure moves: {swing}");
        let stored_max = mp.iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!(stored_max > 1e-7, "compressibility stores oil: {stored_max}");
        // oil in the two compliant nodes plus the oil in the accumulator is constant; the
        // network solves leave 1e-12 m^3/s of imbalance, over 1 s
        let worst = (0..times.len()).map(|k| (mp[k] + mm[k] + (vg[0] - vg[k])).abs()).fold(0.0, f64::max);
        eprintln!(
            "{m:?} (used {:?}): oil balance {worst:.3e} m^3, stored up to {stored_max:.3e} m^3, {} solves",
            r.method, r.solves
        );
        assert!(worst < 1e-11, "{m:?}: oil balance off by {worst} m^3");
    }
}

#[test]
fn gas_spring_with_a_compliant_chamber_ros2_matches_the_sub_stepped_explicit_run() {
    // the gas spring of tests/sim_gas_spring.rs, its piston chamber compliant (0.5 L of oil at
    // 1.5 GPa), driven by a chirp from rest (0 to 3 Hz, 30 mm): the orifice flow reverses
    // several times, where the node is stiffest (the orifice's laminar core) and most
    // nonlinear; ROS2's step-error check refines those intervals
    let text = |comp: &str| {
        format!(
            "circuit: gas_spring
nodes:
  piston: {{ kind: chamber{comp} }}
  rod: chamber
  air: {{ kind: boundary, pressure: 1 bar }}
  acc: {{ kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }}
branches:
  valve: {{ kind: orifice, from: piston, to: acc, area: 20 mm^2 }}
  breather: {{ kind: orifice, from: rod, to: air, area: 40 mm^2 }}
"
        )
    };
    let inc = circuit("gs_inc", &text(""));
    let comp = circuit("gs_comp", &text(", compliance: { volume: 0.5 L, bulk_modulus: 1.5 GPa }"));
    let d =
        Drive { cylinders: vec![Signal::Sweep { amplitude: 0.03, f0: 0.0, f1: 3.0, duration: 0.7 }], controls: vec![] };
    let times = uniform_times(0.7, 1e-3);
    let a = simulate(&inc, &d, &times, SimOptions::default(), None).unwrap();
    // without compliance nothing changes: the same numbering, RK4 as asked
    assert_eq!(a.method, Method::Rk4);
    assert_eq!(Network::compliant(&inc).unwrap().len(), Network::new(&inc).unwrap().len());
    assert_eq!(Network::compliant(&comp).unwrap().len() + 1, Network::new(&comp).unwrap().len());
    let t0 = std::time::Instant::now();
    let e = simulate(&comp, &d, &times, opts(Method::Rk4, false), None).unwrap();
    let te = t0.elapsed().as_secs_f64();
    // the reference: RK4 at 10 us
    let reference =
        simulate(&comp, &d, &times, SimOptions { max_step: Some(1e-5), ..opts(Method::Rk4, false) }, None).unwrap();
    let t0 = std::time::Instant::now();
    let i = simulate(&comp, &d, &times, opts(Method::Ros2, false), None).unwrap();
    let ti = t0.elapsed().as_secs_f64();
    let fine =
        simulate(&comp, &d, &times, SimOptions { pressure_tol: 0.02e5, ..opts(Method::Ros2, false) }, None).unwrap();
    let pr = channel(&reference, "piston.p");
    let err = |r: &SimResult| channel(r, "piston.p").iter().zip(pr).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let (ee, ei, ef) = (err(&e), err(&i), err(&fine));
    eprintln!("against RK4 at 10 us: RK4 sub-stepped {:.3e} bar, ROS2 (0.2 bar) {:.3e} bar, ROS2 (0.02 bar, {} solves) {:.3e} bar", ee / 1e5, ei / 1e5, fine.solves, ef / 1e5);
    assert!(ee < 0.05e5, "explicit at its stable step {ee}");
    assert!(ei < 1e5, "ROS2 {ei}");
    assert!(ef < ei / 3.0, "a tighter tolerance is more accurate: {ef} vs {ei}");
    let (pa, pe, pi) = (channel(&a, "piston.p"), channel(&e, "piston.p"), channel(&i, "piston.p"));
    let swing = pa.iter().cloned().fold(f64::MIN, f64::max) - pa.iter().cloned().fold(f64::MAX, f64::min);
    let dei = pe.iter().zip(pi).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let dea = pe.iter().zip(pa).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    eprintln!(
        "gas spring, compliant chamber: RK4 {} sub-steps, {} solves, {:.1} ms; ROS2 {} solves, {} retried intervals, {:.1} ms; |ROS2 - RK4| {:.3e} bar, |compliant - incompressible| {:.3e} bar of a {:.1} bar swing",
        e.substeps, e.solves, te * 1e3, i.solves, i.retries, ti * 1e3, dei / 1e5, dea / 1e5, swing / 1e5
    );
    // compressibility is visible (the chamber lags the incompressible one) but small
    assert!(dea > 10.0 * dei.max(1e3) || dea > 1e5, "compliance effect {dea}");
    assert!(dea < 0.2 * swing, "compliance effect {dea} of {swing}");
    // the gas volumes agree to the oil stored in the chamber (C dp: 0.5 L / 1.5 GPa * swing)
    let (ga, gi) = (channel(&a, "acc.V"), channel(&i, "acc.V"));
    let gd = ga.iter().zip(gi).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(gd < 1.1 * 0.5e-3 / 1.5e9 * swing, "gas volume {gd}");
}

#[test]
fn ros2_steps_do_not_allocate() {
    let c = closed_loop();
    // from rest (a chirp), so that no step trips the error check (whose message allocates)
    let d =
        Drive { cylinders: vec![Signal::Sweep { amplitude: 0.02, f0: 0.0, f1: 3.0, duration: 1.0 }], controls: vec![] };
    let mut sim = Simulator::new(&c, SimOptions { method: Method::Ros2, ..Default::default() }).unwrap();
    let h = 1e-4;
    for _ in 0..20 {
        let t0 = sim.t;
        sim.step(h, t0, &d, false).unwrap();
    }
    let n = allocations_in_steps(&mut sim, &d, h, 200);
    assert_eq!(n, 0, "{n} allocations in 200 ROS2 steps");
}

#[test]
fn compliance_is_validated() {
    let d = common::temp_dir("comp_bad");
    let p = common::write(
        &d,
        "bad.yaml",
        "circuit: bad
nodes:
  a: { kind: junction, compliance: { volum: 0.4 L } }
  b: { kind: chamber, compliance: { volume: -1 L } }
  c: { kind: boundary, pressure: 1 bar }
branches:
  x: { kind: leak, from: a, to: c, conductance: 1 L/min/bar }
  y: { kind: leak, from: b, to: c, conductance: 1 L/min/bar }
",
    );
    let r = load_circuit(&p).unwrap_err().to_string();
    assert!(r.contains("unknown field `volum`"), "{r}");
    assert!(r.contains("did you mean `volume`"), "{r}");
    assert!(r.contains("is missing `volume`") || r.contains("volume"), "{r}");
    assert!(r.contains("not physical"), "{r}");
}

#[test]
fn ros2_step_control_ends_each_interval_on_its_sample_and_a_replay_takes_the_same_steps() {
    // the compliant gas spring's chirp: the orifice flow reverses, the step control refines
    // there (rejecting steps) and takes whole intervals elsewhere
    let c = circuit(
        "gs_steps",
        "circuit: gas_spring
nodes:
  piston: { kind: chamber, compliance: { volume: 0.5 L, bulk_modulus: 1.5 GPa } }
  rod: chamber
  air: { kind: boundary, pressure: 1 bar }
  acc: { kind: accumulator, precharge_pressure: 50 bar, gas_volume: 2.5 L, polytropic_exponent: 1.2, pressure: 125 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  valve: { kind: orifice, from: piston, to: acc, area: 20 mm^2 }
  breather: { kind: orifice, from: rod, to: air, area: 40 mm^2 }
",
    );
    let d =
        Drive { cylinders: vec![Signal::Sweep { amplitude: 0.03, f0: 0.0, f1: 3.0, duration: 0.7 }], controls: vec![] };
    let times = uniform_times(0.7, 1e-3);
    let r = simulate(&c, &d, &times, SimOptions::default(), None).unwrap();
    assert_eq!(r.method, Method::Ros2);
    let seq = &r.intervals;
    assert_eq!(seq.method, Some(Method::Ros2));
    assert_eq!(seq.counts.len(), times.len() - 1);
    assert_eq!(seq.steps(), r.steps);
    assert_eq!(seq.counts.iter().map(|&k| k as usize).sum::<usize>(), seq.sizes.len());
    // every interval's steps add up to the interval: no input sample is stepped over
    let mut at = 0;
    for (w, &k) in seq.counts.iter().enumerate() {
        let sum: f64 = seq.sizes[at..at + k as usize].iter().sum();
        assert!((sum - (times[w + 1] - times[w])).abs() < 1e-15, "interval {w}: steps sum to {sum}");
        assert!(seq.sizes[at..at + k as usize].iter().all(|&h| h > 0.0));
        at += k as usize;
    }
    // refined somewhere (rejections), whole intervals elsewhere
    assert!(r.rejected > 0, "no step rejected");
    assert!(seq.counts.iter().any(|&k| k > 2) && seq.counts.iter().filter(|&&k| k == 1).count() > 100);
    eprintln!(
        "step control: {} steps over {} intervals, {} rejected, {} solves",
        r.steps,
        seq.counts.len(),
        r.rejected,
        r.solves
    );
    // the replay takes exactly these steps, without rejections, and gives the same pressures
    // up to the network solves' warm starts after a rejected attempt (measured 0.003 Pa; a
    // replay on other steps, uniform ones, is off by tenths of a bar)
    let rr = simulate(
        &c,
        &d,
        &times,
        SimOptions { replay: Some(std::sync::Arc::new(seq.clone())), ..Default::default() },
        None,
    )
    .unwrap();
    assert_eq!(&rr.intervals, seq);
    assert_eq!(rr.rejected, 0);
    assert!(rr.solves < r.solves);
    let (p, q) = (channel(&r, "piston.p"), channel(&rr, "piston.p"));
    let diff = p.iter().zip(q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("replay: {} solves, largest piston pressure difference {:.3e} bar", rr.solves, diff / 1e5);
    assert!(diff < 100.0, "replay differs by {diff} Pa");
}
