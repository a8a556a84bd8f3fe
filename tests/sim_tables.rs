//! Tabulated cluster solutions (`network::tabulated`, `SimOptions::tables`) against the full
//! Newton solve of the same network:
//! - the GINAF circuits split into the clusters the module doc predicts (one per manifold,
//!   fed by one cylinder at the front, two across the rear cross-link);
//! - at random off-grid operating points (velocities up to 2 m/s both ways, relief-valve lags
//!   anywhere in 0-30 bar), the interpolated pressures stay within 0.25 % of the full scale
//!   (the largest drop met, 117-185 bar) and the flows within 0.5 L/min of the Newton
//!   solution: the accuracy the cells' centre check asks for (0.05 bar plus 0.2 % of the
//!   local drop), with the relief-valve lag's linearisation on top;
//! - beyond the tabulated velocity, and for a valve current other than the table's, the
//!   cluster is solved exactly on its own;
//! - in time, the four-corner box under the benchmark's drive follows the untabulated run
//!   within 0.1 bar, and its gas volumes within 1e-12 m^3: the accumulator inflow is the sum
//!   of the cylinder flows, which multilinear interpolation reproduces exactly.

use hydronet::model::{load_circuit, Circuit};
use hydronet::network::tabulated::{TableOptions, Tabulated};
use hydronet::network::{CircuitSolver, Network, Q_REF};
use hydronet::sim::{simulate, simulate_reusing, uniform_times, Drive, Method, Signal, SimOptions};
use std::path::Path;

fn circuit(name: &str) -> Circuit {
    load_circuit(&Path::new(env!("CARGO_MANIFEST_DIR")).join("networks").join(name)).unwrap()
}

/// A small deterministic generator (no dependency on a random crate's stream).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn the_ginaf_circuits_split_into_one_cluster_per_manifold() {
    // and twin manifolds share a table: the two front corners (one file, instanced twice),
    // and the cross-link's two manifolds (one takes RL's piston and RR's rod, the other RR's
    // piston and RL's rod: the same system once its axes are ordered by the chamber they feed)
    for (name, dims, tables) in [
        ("ginaf_front_corner.yaml", vec![1], 1),
        ("ginaf_rear_axle.yaml", vec![2, 2], 1),
        ("ginaf_suspension_box.yaml", vec![1, 1, 2, 2], 2),
    ] {
        let c = circuit(name);
        let net = Network::compliant(&c).unwrap();
        let s = CircuitSolver::new(&c).unwrap();
        let t = Tabulated::new(&c, &net, &s.op.control, TableOptions::default()).unwrap();
        let mut d = t.dimensions();
        d.sort_unstable();
        assert_eq!(d, dims, "{name}");
        let mut shared = t.table_of_each();
        shared.dedup();
        assert_eq!(shared.len(), tables, "{name}: tables {:?}", t.table_of_each());
    }
    // a manifold whose valve current differs is no twin
    let c = circuit("ginaf_suspension_box.yaml");
    let b = c
        .branches
        .iter()
        .position(|b| b.name.starts_with("FR.") && b.law.has_current())
        .expect("a valve with a current in FR");
    let net = Network::compliant(&c).unwrap();
    let s = CircuitSolver::new(&c).unwrap();
    let mut controls = s.op.control.clone();
    controls[b] += 0.05;
    let t = Tabulated::new(&c, &net, &controls, TableOptions::default()).unwrap();
    let mut shared = t.table_of_each();
    shared.dedup();
    assert_eq!(shared.len(), 3, "FR with another current still shares FL's table: {:?}", t.table_of_each());
}

/// Compare lookups with Newton solves at `n` random operating points; returns the worst
/// pressure (Pa) and flow (m^3/s) differences, the number of refused lookups, and the
/// largest pressure drop from the accumulator met (Pa, the full scale).
fn compare(c: &Circuit, n: usize, seed: u64) -> (f64, f64, usize, f64) {
    let net = Network::compliant(c).unwrap();
    let mut s = CircuitSolver::with_network(c, net.clone(), CircuitSolver::default_options()).unwrap();
    s.solve_in_place().unwrap();
    // law states: equilibrium of the static solve, then perturbed
    let mut tab = Tabulated::new(c, &net, &s.op.control, TableOptions::default()).unwrap();
    let mut rng = Lcg(seed);
    let nst = net.law_states();
    let mut worst = (0.0f64, 0.0f64, 0usize, 0.0f64);
    let mut x_tab = vec![0.0; net.len()];
    for _ in 0..n {
        for v in s.op.cylinder_velocity.iter_mut() {
            let u = 2.0 * rng.next() - 1.0;
            *v = 2.0 * u * u * u; // more points at low speed, where the valves crack
        }
        // relief-valve lags anywhere between 0 and 30 bar
        s.op.law_state = (0..nst).map(|_| 30e5 * rng.next()).collect();
        s.solve_in_place().unwrap();
        let x = s.unknowns().to_vec();
        x_tab.copy_from_slice(&x);
        if !tab.lookup(&s.op, &mut x_tab) {
            worst.2 += 1;
            continue;
        }
        let np = net.pressure_unknowns();
        for i in 0..np {
            // the full scale: the largest drop from the accumulators met (all at the same
            // static pressure here)
            let p_acc = s.op.reference_pressure.iter().copied().filter(|p| p.is_finite()).fold(f64::INFINITY, f64::min);
            let drop = (x[i] * 1e5 - p_acc).abs();
            worst.3 = worst.3.max(drop);
            worst.0 = worst.0.max((x_tab[i] - x[i]).abs() * 1e5);
        }
        for i in np..x.len() {
            worst.1 = worst.1.max((x_tab[i] - x[i]).abs() * Q_REF);
        }
    }
    worst
}

#[test]
fn lookups_match_the_newton_solve_off_the_grid() {
    for name in ["ginaf_front_corner.yaml", "ginaf_rear_axle.yaml"] {
        let c = circuit(name);
        let (dp, dq, refused, full) = compare(&c, 300, 7);
        println!("{name}: worst pressure difference {:.4} bar ({:.3} % of the full scale, {:.1} bar), worst flow difference {:.4} L/min, {refused} of 300 lookups refused", dp / 1e5, 100.0 * dp / full, full / 1e5, dq * 6e4);
        assert!(
            dp < 0.0025 * full,
            "{name}: pressure off by {} bar, {} % of the full scale",
            dp / 1e5,
            100.0 * dp / full
        );
        assert!(dq < 0.5 / 6e4, "{name}: flow off by {} L/min", dq * 6e4);
        assert_eq!(refused, 0, "{name}: {refused} of 300 lookups refused");
    }
}

#[test]
fn beyond_the_table_a_cluster_is_solved_exactly() {
    // beyond the tabulated velocity, and with a valve current other than the one the table
    // was built for, the cluster is solved on its own: the answer is the Newton solution
    let c = circuit("ginaf_front_corner.yaml");
    let net = Network::compliant(&c).unwrap();
    let mut s = CircuitSolver::with_network(&c, net.clone(), CircuitSolver::default_options()).unwrap();
    s.solve_in_place().unwrap();
    s.op.law_state = vec![0.0; net.law_states()];
    let mut tab =
        Tabulated::new(&c, &net, &s.op.control, TableOptions { max_velocity: 1.0, ..TableOptions::default() }).unwrap();
    let b = (0..c.branches.len()).find(|&b| c.branches[b].law.has_current()).unwrap();
    let mut x = s.unknowns().to_vec();
    for (v, dc, exact) in [(0.3, 0.0, 0), (1.2, 0.0, 1), (0.3, 0.1, 2)] {
        s.op.cylinder_velocity[0] = v;
        s.op.control[b] += dc;
        s.solve_in_place().unwrap();
        assert!(tab.lookup(&s.op, &mut x), "v {v}");
        assert_eq!(tab.counters.exact_solves, exact, "v {v}, current change {dc}");
        let worst = x.iter().zip(s.unknowns()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let tol = if exact == 0 { 0.01 } else { 1e-6 };
        assert!(worst < tol, "v {v}: off by {worst} (bar or L/s)");
        s.op.control[b] -= dc;
    }
}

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
fn the_box_in_time_follows_the_newton_run() {
    let c = circuit("ginaf_suspension_box.yaml");
    let d = drive(c.cylinders.len());
    let times = uniform_times(2.0, 1e-3);
    for method in [Method::Rk4, Method::Ab2] {
        let plain = simulate(&c, &d, &times, SimOptions { method, ..Default::default() }, None).unwrap();
        let tabled = simulate(
            &c,
            &d,
            &times,
            SimOptions { method, tables: Some(TableOptions::default()), ..Default::default() },
            None,
        )
        .unwrap();
        let counters = tabled.tables.clone().unwrap();
        let mut worst_p = (0.0f64, String::new());
        let mut worst_v = 0.0f64;
        for ch in &plain.recording.channels {
            let other = tabled.recording.channel(&ch.name).unwrap();
            let e = ch.values.iter().zip(&other.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if ch.name.ends_with(".p") && e > worst_p.0 {
                worst_p = (e, ch.name.clone());
            }
            if ch.name.ends_with("accumulator.V") {
                worst_v = worst_v.max(e);
            }
        }
        println!("{method:?}: worst pressure difference {:.4} bar at {}, gas volume {:.3e} m^3; tables {:?}; {} Newton solves against {} without tables", worst_p.0 / 1e5, worst_p.1, worst_v, counters, tabled.solves, plain.solves);
        assert!(worst_p.0 < 0.1e5, "{method:?}: {} off by {} bar", worst_p.1, worst_p.0 / 1e5);
        assert!(worst_v < 1e-12, "{method:?}: gas volume off by {worst_v} m^3");
        assert_eq!(counters.refused, 0, "{method:?}: {} lookups fell back to the network solve", counters.refused);
        // since the type-5 relief valves engage on this drive (issue 15: the thesis's fast-flow
        // nc2 opening), the cells that straddle a crack pressure are answered by exact cluster
        // solves: 736 in 8015 lookups (9.2 %) in session 6, against under 5 % before. Bound at
        // one in ten; tabulating across the crack (dividing a cell there) is open work.
        assert!(
            counters.exact_solves * 10 < counters.hits,
            "{method:?}: {} exact cluster solves in {} lookups",
            counters.exact_solves,
            counters.hits
        );
    }
}

/// `simulate_reusing` (the loop API: an earlier run's channel buffers) writes what `simulate`
/// writes, into those buffers; buffers of another circuit are not taken for its channels.
#[test]
fn a_run_into_earlier_buffers_writes_the_same_recording_into_them() {
    let c = circuit("ginaf_suspension_box.yaml");
    let d = drive(c.cylinders.len());
    let times = uniform_times(1.0, 1e-3);
    let o = SimOptions { method: Method::Ab2, tables: Some(TableOptions::default()), ..Default::default() };
    let first = simulate(&c, &d, &times, o.clone(), None).unwrap().recording;
    let expected = first.clone();
    let addresses: Vec<*const f64> = first.channels.iter().map(|ch| ch.values.as_ptr()).collect();
    let again = simulate_reusing(&c, &d, &times, o.clone(), None, Some(first)).unwrap().recording;
    assert_eq!(again.channels.len(), expected.channels.len());
    for ((ch, want), addr) in again.channels.iter().zip(&expected.channels).zip(&addresses) {
        assert_eq!(ch.name, want.name);
        assert_eq!(ch.values.len(), times.len(), "{}", ch.name);
        assert_eq!(ch.values.as_ptr(), *addr, "{}: not written into the buffer it was given", ch.name);
        // the same tables answer both runs; only an exact cluster solve (warm-started from
        // where the run before left it) may differ, within its Newton tolerance
        let range = want.values.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-30);
        let e = ch.values.iter().zip(&want.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(e <= 1e-9 * range, "{}: differs by {e:e} (range {range:e})", ch.name);
    }
    // another circuit's buffers: its own channels, the same values as a plain run
    let front = circuit("ginaf_front_corner.yaml");
    let df =
        Drive { cylinders: vec![Signal::Sine { amplitude: 0.02, frequency: 2.0, phase: 0.0 }], controls: Vec::new() };
    let plain = simulate(&front, &df, &times, o.clone(), None).unwrap().recording;
    let other = simulate_reusing(&front, &df, &times, o, None, Some(again)).unwrap().recording;
    assert_eq!(
        other.channels.iter().map(|c| &c.name).collect::<Vec<_>>(),
        plain.channels.iter().map(|c| &c.name).collect::<Vec<_>>()
    );
    for (a, b) in other.channels.iter().zip(&plain.channels) {
        let range = b.values.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-30);
        assert!(a.values.iter().zip(&b.values).all(|(x, y)| (x - y).abs() <= 1e-9 * range), "{}", a.name);
    }
}
