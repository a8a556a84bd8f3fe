//! The network's analytic Jacobian against central finite differences, on random networks
//! built from every shipped component law, at random operating points (property test).

mod common;
use hydronet::model::load_component;
use hydronet::network::{synthetic, CircuitSolver, NetworkSystem};
use hydronet::solver::NonlinearSystem;
use proptest::prelude::*;

const PARTS: &[&str] = &["cv1", "nc2", "nc3", "prv4", "prv5", "elbow_B", "fitting_A", "hose_A", "hose_B"];

fn check(branches: usize, seed: u64, spread: f64) -> Result<(), TestCaseError> {
    let mut circuit = synthetic::orifice_network(branches, seed);
    let mut rng = synthetic::Rng::new(seed ^ 0xA5A5);
    // replace a random half of the orifices by shipped components
    for b in circuit.branches.iter_mut() {
        if rng.uniform() < 0.5 {
            let part = PARTS[rng.below(PARTS.len())];
            let comp = load_component(&common::root().join("components").join(format!("{part}.yaml"))).unwrap();
            b.law = comp.law;
            b.kind = comp.kind.name;
        }
    }
    let solver = CircuitSolver::new(&circuit).unwrap();
    let mut op = solver.op.clone();
    for (ctl, c) in op.control.iter_mut().zip(&circuit.branches) {
        if c.law.has_current() {
            *ctl = 0.9 * rng.uniform();
        }
    }
    let mut sys = NetworkSystem { circuit: &circuit, network: &solver.network, op: &op, pseudo: None };
    let n = sys.len();
    let np = solver.network.pressure_unknowns();
    // random point: pressures around 100 bar +- spread, flows up to +-3 L/s
    let x: Vec<f64> = (0..n)
        .map(|i| if i < np { 100.0 + spread * (rng.uniform() - 0.5) } else { 3.0 * (rng.uniform() - 0.5) })
        .collect();
    let pat = sys.pattern().clone();
    let mut r = vec![0.0; n];
    let mut jac = vec![0.0; pat.nnz()];
    sys.eval(&x, &mut r, Some(&mut jac));
    // central differences at two steps: their disagreement estimates the truncation error
    // (large where a law turns sharply, e.g. an orifice within a few dp_cr of zero flow)
    let central = |col: usize, h: f64| -> Vec<f64> {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[col] += h;
        xm[col] -= h;
        let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
        let mut s = NetworkSystem { circuit: &circuit, network: &solver.network, op: &op, pseudo: None };
        s.eval(&xp, &mut rp, None);
        s.eval(&xm, &mut rm, None);
        rp.iter().zip(&rm).map(|(a, b)| (a - b) / (2.0 * h)).collect()
    };
    for col in 0..n {
        let h = 1e-7 * (1.0 + x[col].abs());
        let fd_coarse = central(col, h);
        let fd_fine = central(col, h / 8.0);
        let in_pattern = &pat.row_idx[pat.col_ptr[col]..pat.col_ptr[col + 1]];
        for row in 0..n {
            let fd = fd_fine[row];
            let truncation = (fd_coarse[row] - fd_fine[row]).abs();
            let analytic =
                in_pattern.iter().position(|&rr| rr == row).map(|k| jac[pat.col_ptr[col] + k]).unwrap_or(0.0);
            // rounding of a residual that carries q itself bounds what the difference resolves
            let noise = 1e-16 * (1.0 + r[row].abs()) / (h / 8.0) * 10.0;
            let tol = 1e-4 * analytic.abs().max(fd.abs()) + 2.0 * truncation + noise + 1e-7;
            prop_assert!(
                (fd - analytic).abs() <= tol,
                "d({})/d({}): analytic {analytic:e}, finite difference {fd:e} (truncation estimate {truncation:e})",
                sys.equation_name(row),
                sys.unknown_name(col)
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn jacobian_matches_finite_differences_on_random_networks(branches in 6usize..60, seed in any::<u64>(), spread in 0.5f64..80.0) {
        check(branches, seed, spread)?;
    }
}

/// The case that showed a finite difference with too large a step near an orifice's laminar
/// transition (the analytic derivative was right; the check now estimates truncation).
#[test]
fn jacobian_near_zero_flow_transitions() {
    check(50, 2776770996869378573, 0.5).unwrap();
}
