//! More circuits as data (issue 7), each with a test of its defining behaviour:
//! - `networks/damper_strut.yaml`: the ordinary damper strut of thesis section 2.1 against
//!   eqs. 2.1-2.15 (stamp flow, gas spring, orifice losses, strut force);
//! - `networks/hydractive_axle.yaml`: a Citroen HydrActive axle (section 2.2, figure 2.4):
//!   in heave all three gas volumes act when the regulator is open (lower stiffness than
//!   closed, by the gas-spring closed form), in a single-wheel bump the far side hardly moves,
//!   in roll the oil passes between the struts and the accumulators end where they started;
//! - `networks/pitch_link_side.yaml`: front and rear struts of one side linked by a pipe: in
//!   pitch the oil passes through the link and the gas springs see little, in heave nothing
//!   runs through it; a front bump pressurises the rear strut.
//!
//! Closed forms assume incompressible oil (the gas volume is the static one minus the oil
//! received, exactly) and the quadratic orifice law `dp = rho q|q| / (2 Cd^2 a^2)`, whose
//! laminar core (a few Pa) is negligible at the flows compared.

mod common;
use hydronet::model::{load_circuit, Accumulator, Circuit, NodeKind};
use hydronet::network::{CircuitSolver, Solution};
use hydronet::recording::Recording;
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};

const RHO: f64 = 860.0;
const CD: f64 = 0.65;

fn load(name: &str) -> Circuit {
    load_circuit(&common::root().join("networks").join(name)).unwrap_or_else(|r| panic!("{r}"))
}

fn solve(c: &Circuit, set: &[String]) -> Solution {
    let mut s = CircuitSolver::new(c).unwrap();
    for a in set {
        s.op.set(c, a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s.solve().unwrap_or_else(|e| panic!("{set:?}: {e}"))
}

fn velocities(pairs: &[(&str, f64)]) -> Vec<String> {
    pairs.iter().map(|(n, v)| format!("{n}.velocity={v} m/s")).collect()
}

fn accumulator(c: &Circuit, name: &str) -> Accumulator {
    match &c.nodes[c.node(name).unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => panic!("{name} is not an accumulator"),
    }
}

fn areas(c: &Circuit, cyl: &str) -> (f64, f64) {
    let cy = &c.cylinders[c.cylinder(cyl).unwrap()];
    (cy.piston_area, cy.ring_area)
}

fn ch<'a>(r: &'a Recording, name: &str) -> &'a [f64] {
    &r.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

fn last(r: &Recording, name: &str) -> f64 {
    *ch(r, name).last().unwrap()
}

fn max_abs_change(r: &Recording, name: &str) -> f64 {
    let v = ch(r, name);
    v.iter().map(|x| (x - v[0]).abs()).fold(0.0, f64::max)
}

/// `p_s (V_s / (V_s - dv))^n`: an accumulator's pressure after receiving `dv` of oil.
fn gas_spring(a: &Accumulator, dv: f64) -> f64 {
    a.initial_pressure * (a.static_gas_volume() / (a.static_gas_volume() - dv)).powf(a.polytropic_exponent)
}

/// Drive with one signal per cylinder (in circuit order) and currents for some branches (A).
fn drive(c: &Circuit, cyl: &[(&str, Signal)], currents: &[(&str, f64)]) -> Drive {
    let mut d = Drive::still(c.cylinders.len());
    for (name, s) in cyl {
        d.cylinders[c.cylinder(name).unwrap()] = s.clone();
    }
    d.controls = currents.iter().map(|(b, i)| (c.branch(b).unwrap(), Signal::Constant(*i))).collect();
    d
}

fn run(c: &Circuit, d: &Drive, duration: f64, dt: f64) -> Recording {
    simulate(c, d, &uniform_times(duration, dt), SimOptions::default(), None)
        .unwrap_or_else(|e| panic!("{e}"))
        .recording
}

/// A slow raised-cosine step of `x` starting at 0.2 s.
fn slow_step(x: f64, rise: f64) -> Signal {
    Signal::Step { amplitude: x, time: 0.2, rise }
}

// ---- the ordinary damper strut (section 2.1) -------------------------------------------------

/// Areas of the strut file and its orifices (eqs. 2.1-2.4, 2.10, 2.11).
struct Strut {
    ap: f64,
    ar: f64,
    a_stamp: f64,
    a_piston: f64,
    a_foot: f64,
}

fn strut(c: &Circuit) -> Strut {
    let (ap, ar) = areas(c, "strut");
    Strut { ap, ar, a_stamp: ap - ar, a_piston: 14e-6, a_foot: 2e-6 }
}

/// Eq. 2.15 with the ring area on the piston orifices' loss: `p3 A_stamp + A_ring rho Q_p^2
/// / (2 Cd^2 a_p^2) + A_stamp rho Q_f^2 / (2 Cd^2 a_f^2)`, with `Q_p` and `Q_f` the flows
/// through the piston and the foot orifices (eqs. 2.10, 2.11). (Eq. 2.12 as printed multiplies
/// `p1 - p2` by `A_piston`; a force balance on the piston, `F = A_piston p1 - A_ring p2`,
/// gives `A_ring`, the area `p2` acts on.)
fn eq_2_15(s: &Strut, p3: f64, qp: f64, qf: f64) -> f64 {
    let k = |a: f64| RHO / (2.0 * CD * CD * a * a);
    p3 * s.a_stamp + s.ar * k(s.a_piston) * qp * qp.abs() + s.a_stamp * k(s.a_foot) * qf * qf.abs()
}

#[test]
fn damper_strut_static_force_is_the_gas_pressure_on_the_stamp_area() {
    let c = load("damper_strut.yaml");
    let s = strut(&c);
    let sol = solve(&c, &[]);
    let p3 = sol.pressure[c.node("oil_chamber").unwrap()];
    assert!((p3 - 6e5).abs() < 1e-6);
    let f = sol.cylinder_force[0];
    // eq. 2.8: F_spring = p3 A_stamp, about 68 N: too small to carry a car (section 2.1)
    assert!((f / (p3 * s.a_stamp) - 1.0).abs() < 1e-9, "{f} vs {}", p3 * s.a_stamp);
    assert!(f > 50.0 && f < 100.0, "{f} N");
}

#[test]
fn damper_strut_compression_follows_eqs_2_1_to_2_15() {
    let c = load("damper_strut.yaml");
    let s = strut(&c);
    let (n1, n2, n3) = (c.node("piston").unwrap(), c.node("rod").unwrap(), c.node("oil_chamber").unwrap());
    let mut fd = Vec::new();
    for v in [0.1, 0.3, 0.6, 1.0] {
        let sol = solve(&c, &velocities(&[("strut", v)]));
        let (p1, p2, p3) = (sol.pressure[n1], sol.pressure[n2], sol.pressure[n3]);
        // eqs. 2.1-2.5: the ring volume goes through the piston, the stamp volume to the gas
        let qp = sol.flow[c.branch("piston_orifices").unwrap()];
        let qf = sol.flow[c.branch("foot_orifices").unwrap()];
        let leak = -sol.flow[c.branch("foot_intake").unwrap()];
        assert!((qp / (s.ar * v) - 1.0).abs() < 1e-9, "Q_piston {qp}");
        assert!(((qf + leak) / (s.a_stamp * v) - 1.0).abs() < 1e-9, "Q_foot {qf} + leak {leak}");
        assert!((sol.node_inflow[n3] / (s.a_stamp * v) - 1.0).abs() < 1e-9);
        // the intake check valve is shut: its seat leakage carries well under 1 % of the stamp
        // flow (cv1's 0.01 mm^2 seat beside the 2 mm^2 foot orifice)
        assert!(leak > 0.0 && leak < 6e-3 * qf, "seat leakage {leak:e} of {qf:e}");
        // eqs. 2.10 and 2.11
        let k = |a: f64| RHO / (2.0 * CD * CD * a * a);
        assert!(((p1 - p2) / (k(s.a_piston) * qp * qp) - 1.0).abs() < 2e-3, "p1 - p2 at {v} m/s");
        assert!(((p1 - p3) / (k(s.a_foot) * qf * qf) - 1.0).abs() < 2e-3, "p1 - p3 at {v} m/s");
        // the strut force: the cylinder's A_piston p1 - A_ring p2 is eq. 2.15
        let f = sol.cylinder_force[0];
        assert!((f - (s.ap * p1 - s.ar * p2)).abs() < 1e-9 * f.abs());
        let closed = eq_2_15(&s, p3, qp, qf);
        assert!((f / closed - 1.0).abs() < 2e-3, "F at {v} m/s: {f} vs eq. 2.15 {closed}");
        // and with the ideal flows A_ring v, A_stamp v the thesis's closed form in v alone,
        // within the seat leakage's share (it lowers the foot loss by under 1.2 %)
        let ideal = eq_2_15(&s, p3, s.ar * v, s.a_stamp * v);
        assert!(f <= ideal && (f / ideal - 1.0).abs() < 1e-2, "F at {v} m/s: {f} vs eq. 2.15 in v {ideal}");
        fd.push((v, f - p3 * s.a_stamp));
    }
    // quadratic in velocity: F_damper(1.0) / F_damper(0.1) = 100 (eq. 2.13)
    let ratio = fd[3].1 / fd[0].1;
    assert!((ratio / 100.0 - 1.0).abs() < 5e-3, "F_d(1 m/s)/F_d(0.1 m/s) = {ratio}");
    // about 2 kN of damping at 1 m/s for this passenger-car strut
    assert!(fd[3].1 > 1.5e3 && fd[3].1 < 3e3, "{} N", fd[3].1);
}

#[test]
fn damper_strut_extension_pulls_and_the_intake_refills_the_piston_chamber() {
    let c = load("damper_strut.yaml");
    let s = strut(&c);
    let f0 = solve(&c, &[]).cylinder_force[0];
    for v in [-0.1, -0.5, -1.0] {
        let sol = solve(&c, &velocities(&[("strut", v)]));
        let p1 = sol.pressure[c.node("piston").unwrap()];
        let p3 = sol.pressure[c.node("oil_chamber").unwrap()];
        // the refill comes through the intake as well as the foot orifice: the piston chamber
        // stays within a bar of the gas pressure instead of cavitating
        assert!(p1 > 0.5 * p3, "p1 = {p1} Pa at {v} m/s");
        let intake = sol.flow[c.branch("foot_intake").unwrap()];
        if v <= -0.5 {
            assert!(intake > 0.5 * s.a_stamp * -v, "intake {intake:e} of {:e}", s.a_stamp * -v);
        }
        // the strut pulls: the force drops below the static gas force by the rebound loss of the
        // piston orifices on the ring (eq. 2.10, Q_p = A_ring v) plus the intake's small drop on
        // the stamp area
        let f = sol.cylinder_force[0];
        let rebound = s.ar * RHO / (2.0 * CD * CD * s.a_piston * s.a_piston) * (s.ar * v).powi(2);
        let intake_drop = s.a_stamp * (p3 - p1);
        assert!(f < f0, "extension force {f} not below static {f0}");
        assert!(
            ((f0 - f) / (rebound + intake_drop) - 1.0).abs() < 5e-3,
            "force drop {} vs {rebound} + {intake_drop}",
            f0 - f
        );
        if v <= -0.5 {
            assert!(intake_drop < 0.15 * rebound, "the intake drop {intake_drop} N is not minor against {rebound} N");
        }
    }
}

#[test]
fn damper_strut_driven_in_time_matches_the_gas_law_and_eq_2_15() {
    let c = load("damper_strut.yaml");
    let s = strut(&c);
    let acc = accumulator(&c, "oil_chamber");
    let (x0, f) = (0.02, 2.0);
    let d = drive(&c, &[("strut", Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 })], &[]);
    let r = run(&c, &d, 1.0 / f, 1e-4);
    let (x, v, p, force) = (ch(&r, "strut.x"), ch(&r, "strut.v"), ch(&r, "oil_chamber.p"), ch(&r, "strut.F"));
    let (qp, qf) = (ch(&r, "piston_orifices.q"), ch(&r, "foot_orifices.q"));
    let mut compared = 0;
    for i in 0..r.time.len() {
        // eq. 2.7: p3 = p0 V0^n / (V0 - A_stamp x)^n, the gas starting at p0, V0
        let p_exact = gas_spring(&acc, s.a_stamp * x[i]);
        assert!((p[i] / p_exact - 1.0).abs() < 1e-6, "t = {}: {} vs {p_exact}", r.time[i], p[i]);
        if v[i] > 0.05 {
            let closed = eq_2_15(&s, p[i], qp[i], qf[i]);
            assert!((force[i] / closed - 1.0).abs() < 2e-3, "t = {}: F {} vs {closed}", r.time[i], force[i]);
            compared += 1;
        }
    }
    assert!(compared > 1000, "{compared}");
}

// ---- the HydrActive axle (section 2.2) ---------------------------------------------------------

const CLOSED: [(&str, f64); 2] = [("L.regulator", 0.0), ("R.regulator", 0.0)];

#[test]
fn hydractive_heave_uses_all_three_gas_volumes_when_the_regulator_is_open() {
    let c = load("hydractive_axle.yaml");
    let (ap, ar) = areas(&c, "L.strut");
    let a_s = ap - ar;
    let wheel = accumulator(&c, "L.accumulator");
    let centre = accumulator(&c, "C.accumulator");
    assert_eq!(wheel, centre, "the closed form below assumes three equal spheres");
    let x = 0.03;
    let heave = [("L.strut", slow_step(x, 2.0)), ("R.strut", slow_step(x, 2.0))];
    let open = run(&c, &drive(&c, &heave, &[]), 14.0, 0.01);
    let closed = run(&c, &drive(&c, &heave, &CLOSED), 14.0, 0.01);
    // closed: each wheel sphere takes its strut's stamp volume, the centre nothing
    let p_closed = gas_spring(&wheel, a_s * x);
    for side in ["L", "R"] {
        let p = last(&closed, &format!("{side}.accumulator.p"));
        assert!((p / p_closed - 1.0).abs() < 1e-3, "{side} closed: {p} vs {p_closed}");
    }
    assert!(max_abs_change(&closed, "C.accumulator.p") < 100.0, "the closed regulator leaks into the centre sphere");
    // open: the three gases settle at one pressure with 2 A_stamp x taken from their total
    // volume: p = p_s (3 V_s / (3 V_s - 2 A_stamp x))^n (equal spheres, equal n)
    let vs = wheel.static_gas_volume();
    let p_open = wheel.initial_pressure * (3.0 * vs / (3.0 * vs - 2.0 * a_s * x)).powf(wheel.polytropic_exponent);
    for n in ["L.accumulator.p", "R.accumulator.p", "C.accumulator.p"] {
        let p = last(&open, n);
        assert!((p / p_open - 1.0).abs() < 1e-3, "{n} open: {p} vs {p_open}");
    }
    // heave stiffness of a strut (secant over x): lower with the centre sphere
    let k = |r: &Recording| (last(r, "L.strut.F") - ch(r, "L.strut.F")[0]) / x;
    let (k_open, k_closed) = (k(&open), k(&closed));
    eprintln!(
        "HydrActive heave stiffness per strut: open {k_open:.0} N/m, closed {k_closed:.0} N/m, ratio {:.3}",
        k_open / k_closed
    );
    let k_open_exact = (p_open - wheel.initial_pressure) * a_s / x;
    let k_closed_exact = (p_closed - wheel.initial_pressure) * a_s / x;
    assert!((k_open / k_open_exact - 1.0).abs() < 5e-3, "k open {k_open} vs {k_open_exact}");
    assert!((k_closed / k_closed_exact - 1.0).abs() < 5e-3, "k closed {k_closed} vs {k_closed_exact}");
    // linearised, the ratio is the gas volume per strut: V_s / (3 V_s / 2) = 2/3
    assert!(k_open < 0.75 * k_closed && k_open > 0.6 * k_closed, "k open {k_open}, closed {k_closed}");
}

#[test]
fn hydractive_single_wheel_bump_hardly_moves_the_far_side() {
    let c = load("hydractive_axle.yaml");
    // the left wheel over a short bump: 25 mm of strut compression in 0.2 s, the right still
    let bump = [("L.strut", Signal::Event { amplitude: 0.025, time: 0.1, duration: 0.2 })];
    let open = run(&c, &drive(&c, &bump, &[]), 0.6, 1e-3);
    let (dl, dr, dc) = (
        max_abs_change(&open, "L.accumulator.p"),
        max_abs_change(&open, "R.accumulator.p"),
        max_abs_change(&open, "C.accumulator.p"),
    );
    eprintln!(
        "HydrActive single bump: near {:.2} bar, centre {:.3} bar, far {:.3} bar ({:.1} %)",
        dl / 1e5,
        dc / 1e5,
        dr / 1e5,
        100.0 * dr / dl
    );
    // the near side's sphere rises by several bar; the lines let little reach the far side
    assert!(dl > 3e5, "near side {dl} Pa");
    assert!(dr < 0.1 * dl, "far side {dr} Pa against near side {dl} Pa");
    // the centre sphere, nearer on the line, reacts more than the far one (section 2.2)
    assert!(dc > dr, "centre {dc} Pa, far side {dr} Pa");
    let (fl, fr) = (max_abs_change(&open, "L.strut.F"), max_abs_change(&open, "R.strut.F"));
    assert!(fr < 0.1 * fl, "far strut force {fr} N against near {fl} N");
    // with the regulator closed the far side does not move at all
    let closed = run(&c, &drive(&c, &bump, &CLOSED), 0.6, 1e-3);
    assert!(max_abs_change(&closed, "R.accumulator.p") < 10.0);
    assert!(max_abs_change(&closed, "C.accumulator.p") < 10.0);
}

#[test]
fn hydractive_roll_passes_oil_between_the_struts_not_into_the_accumulators() {
    let c = load("hydractive_axle.yaml");
    let (ap, ar) = areas(&c, "L.strut");
    let moved = (ap - ar) * 0.025;
    // a curve: the left strut extends and the right compresses by 25 mm over 3 s, then held
    let roll = [("L.strut", slow_step(-0.025, 3.0)), ("R.strut", slow_step(0.025, 3.0))];
    let open = run(&c, &drive(&c, &roll, &[]), 15.0, 0.01);
    for n in ["L.accumulator.V", "R.accumulator.V", "C.accumulator.V"] {
        let dv = last(&open, n) - ch(&open, n)[0];
        assert!(dv.abs() < 0.02 * moved, "{n}: {dv:e} m^3 of {moved:e}");
    }
    // the right strut's stamp volume went through the regulator to the left strut
    let q = ch(&open, "R.regulator.q");
    let through: f64 = open.time.windows(2).zip(q.windows(2)).map(|(t, q)| 0.5 * (q[0] + q[1]) * (t[1] - t[0])).sum();
    eprintln!("HydrActive roll: {:.1} cm^3 through the regulator of {:.1} cm^3 moved; gas volume changes L {:.3}, R {:.3}, C {:.3} cm^3", through * 1e6, moved * 1e6, (last(&open, "L.accumulator.V") - ch(&open, "L.accumulator.V")[0]) * 1e6, (last(&open, "R.accumulator.V") - ch(&open, "R.accumulator.V")[0]) * 1e6, (last(&open, "C.accumulator.V") - ch(&open, "C.accumulator.V")[0]) * 1e6);
    assert!((through / moved - 1.0).abs() < 0.02, "{through:e} m^3 through the regulator, {moved:e} moved");
    // so the hydraulics resist the held roll with no force: both struts back to the static force
    for s in ["L.strut.F", "R.strut.F"] {
        let f = ch(&open, s);
        assert!((f[f.len() - 1] - f[0]).abs() < 0.01 * f[0], "{s}: {} -> {}", f[0], f[f.len() - 1]);
    }
    // closed, each sphere keeps what its strut pushed or drew: roll stiffness from the gas
    let closed = run(&c, &drive(&c, &roll, &CLOSED), 15.0, 0.01);
    let dvl = last(&closed, "L.accumulator.V") - ch(&closed, "L.accumulator.V")[0];
    let dvr = last(&closed, "R.accumulator.V") - ch(&closed, "R.accumulator.V")[0];
    assert!((dvl / moved - 1.0).abs() < 1e-3, "L gas grows by the stamp volume: {dvl:e}");
    assert!((dvr / moved + 1.0).abs() < 1e-3, "R gas shrinks by the stamp volume: {dvr:e}");
}

// ---- a front-rear pitch link ---------------------------------------------------------------------

#[test]
fn pitch_link_carries_pitch_flow_past_the_gas_springs_and_none_in_heave() {
    let c = load("pitch_link_side.yaml");
    let (ap, _) = areas(&c, "F.strut");
    let (nf, nr, link) =
        (c.node("F.accumulator").unwrap(), c.node("R.accumulator").unwrap(), c.branch("link").unwrap());
    for v in [0.05, 0.1, 0.3] {
        // pitch: front compresses, rear extends at the same rate
        let s = solve(&c, &velocities(&[("F.strut", v), ("R.strut", -v)]));
        let q = ap * v;
        eprintln!(
            "pitch link at {v} m/s: springs take {:.1} %, link {:.1} %",
            100.0 * s.node_inflow[nf] / q,
            100.0 * s.flow[link] / q
        );
        assert!(s.node_inflow[nf].abs() < 0.1 * q, "front spring takes {} of {q}", s.node_inflow[nf]);
        assert!(s.node_inflow[nr].abs() < 0.1 * q, "rear spring gives {} of {q}", s.node_inflow[nr]);
        assert!(s.flow[link] > 0.9 * q, "link carries {} of {q}", s.flow[link]);
        // heave: each spring takes its strut's whole piston flow, nothing runs through the link
        let h = solve(&c, &velocities(&[("F.strut", v), ("R.strut", v)]));
        assert!((h.node_inflow[nf] / q - 1.0).abs() < 1e-9);
        assert!((h.node_inflow[nr] / q - 1.0).abs() < 1e-9);
        assert!(h.flow[link].abs() < 1e-9 * q);
    }
}

#[test]
fn pitch_link_is_soft_in_pitch_stiff_in_heave_and_a_front_bump_lifts_the_rear() {
    let c = load("pitch_link_side.yaml");
    let (ap, _) = areas(&c, "F.strut");
    let spring = accumulator(&c, "F.accumulator");
    let x = 0.03;
    let heave = run(&c, &drive(&c, &[("F.strut", slow_step(x, 1.0)), ("R.strut", slow_step(x, 1.0))], &[]), 4.0, 0.01);
    let pitch = run(&c, &drive(&c, &[("F.strut", slow_step(x, 1.0)), ("R.strut", slow_step(-x, 1.0))], &[]), 4.0, 0.01);
    let p_heave = gas_spring(&spring, ap * x);
    for n in ["F.accumulator.p", "R.accumulator.p"] {
        assert!((last(&heave, n) / p_heave - 1.0).abs() < 1e-3, "{n} in heave: {} vs {p_heave}", last(&heave, n));
    }
    // pitch: the oil ends in the other strut, the springs where they started
    let dp_heave = p_heave - spring.initial_pressure;
    for n in ["F.accumulator.p", "R.accumulator.p"] {
        let dp = (last(&pitch, n) - ch(&pitch, n)[0]).abs();
        assert!(dp < 0.01 * dp_heave, "{n} in pitch: {dp} Pa against {dp_heave} Pa in heave");
    }
    // a bump under the front wheel alone pressurises the rear strut about as much
    let bump = run(
        &c,
        &drive(&c, &[("F.strut", Signal::Event { amplitude: 0.025, time: 0.1, duration: 0.2 })], &[]),
        0.5,
        1e-3,
    );
    let (df, dr) = (max_abs_change(&bump, "F.accumulator.p"), max_abs_change(&bump, "R.accumulator.p"));
    eprintln!("pitch link front bump: front {:.2} bar, rear {:.2} bar", df / 1e5, dr / 1e5);
    assert!(df > 1e5, "front {df} Pa");
    assert!(dr > 0.8 * df && dr <= df * 1.001, "rear {dr} Pa against front {df} Pa");
    let (ff, fr) = (max_abs_change(&bump, "F.strut.F"), max_abs_change(&bump, "R.strut.F"));
    assert!(fr > 0.7 * ff, "rear strut force {fr} N against front {ff} N");
}

#[test]
fn the_new_circuits_solve_from_a_cold_start_over_the_working_range() {
    // every circuit, every cylinder alone and the pairs in phase and in opposition, from
    // -1.5 to 1.5 m/s, each solve from the static state (no warm start)
    let cases: [(&str, &[&str]); 3] = [
        ("damper_strut.yaml", &["strut"]),
        ("hydractive_axle.yaml", &["L.strut", "R.strut"]),
        ("pitch_link_side.yaml", &["F.strut", "R.strut"]),
    ];
    for (file, cyls) in cases {
        let c = load(file);
        for i in -6..=6 {
            let v = 0.25 * i as f64;
            let mut modes: Vec<Vec<(&str, f64)>> = vec![vec![(cyls[0], v)]];
            if cyls.len() == 2 {
                modes.push(vec![(cyls[0], v), (cyls[1], v)]);
                modes.push(vec![(cyls[0], v), (cyls[1], -v)]);
            }
            for mode in modes {
                let s = solve(&c, &velocities(&mode));
                assert!(s.cylinder_force.iter().all(|f| f.is_finite()), "{file} {mode:?}");
                // the oil is conserved: the stamp volumes the cylinders push out reach the
                // accumulators (and, for the breathing rod sides, the atmosphere supplies the rings)
                let pushed: f64 = mode
                    .iter()
                    .map(|(n, vk)| {
                        let (ap, ar) = areas(&c, n);
                        (ap - ar) * vk
                    })
                    .sum();
                let received: f64 = c
                    .nodes
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| matches!(n.kind, NodeKind::Accumulator(_) | NodeKind::Boundary { .. }))
                    .map(|(k, _)| s.node_inflow[k])
                    .sum();
                assert!(
                    (received - pushed).abs() <= 1e-9 * pushed.abs().max(1e-6),
                    "{file} {mode:?}: pushed {pushed:e}, received {received:e}"
                );
            }
        }
    }
}
