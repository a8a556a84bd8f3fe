//! The gradient method on pipe and orifice networks (issue 14): picked automatically for
//! networks of monotone laws, converging in EPANET's iteration counts, with a solution that
//! satisfies every law and every balance (checked here independently of the solver).

use hydronet::components::LawInput;
use hydronet::model::Circuit;
use hydronet::network::{synthetic, CircuitSolver, Method, Solution};

/// Largest flow imbalance at a free node (m^3/s) and largest law flow error relative to the
/// largest flow, recomputed from the solution.
fn check(c: &Circuit, s: &Solution) -> (f64, f64) {
    let mut imbalance = 0.0f64;
    for (n, node) in c.nodes.iter().enumerate() {
        if !node.kind.is_reference() {
            imbalance = imbalance.max(s.node_inflow[n].abs());
        }
    }
    let mut law = 0.0f64;
    for (b, br) in c.branches.iter().enumerate() {
        let input = LawInput { fluid: &c.fluid, control: br.law.default_control() };
        let e = br.law.eval(s.flow[b], s.pressure[br.from] - s.pressure[br.to], &input);
        law = law.max((e.residual / e.d_dq).abs());
    }
    // the law's flow error relative to the network's flow scale (its largest flow)
    let scale = s.flow.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    (imbalance, law / scale)
}

#[test]
fn a_darcy_weisbach_grid_is_solved_by_the_gradient_method_in_few_iterations() {
    for (nx, ny) in [(8, 8), (23, 23)] {
        let c = synthetic::pipe_grid(nx, ny, 3);
        let mut s = CircuitSolver::new(&c).unwrap();
        assert!(s.is_monotone());
        let sol = s.solve().unwrap();
        assert_eq!(s.method(), Method::Gradient);
        println!("pipe grid {nx}x{ny}: {} iterations", sol.stats.iterations);
        assert!(sol.stats.iterations <= 12, "{:?}", sol.stats);
        let (imbalance, law) = check(&c, &sol);
        assert!(imbalance < 1e-12 && law < 1e-9, "imbalance {imbalance:e} m^3/s, relative law error {law:e}");
        // the total demand (the junctions' `demand`) comes from the reservoir: conservation
        let reservoir = c.nodes.iter().position(|n| n.name == format!("j{}", (ny / 2) * nx + nx / 2)).unwrap();
        let demand: f64 = c.nodes.iter().map(|n| n.demand).sum();
        assert!(demand > 0.02e-3 * (nx * ny - 1) as f64);
        assert!((sol.node_inflow[reservoir] + demand).abs() < 1e-12 * demand.max(1.0));
        // and every junction's own demand leaves it: its branch flows sum to it
        for (n, node) in c.nodes.iter().enumerate().filter(|(n, _)| *n != reservoir) {
            let through: f64 = c
                .branches
                .iter()
                .enumerate()
                .map(|(b, br)| {
                    if br.to == n {
                        sol.flow[b]
                    } else if br.from == n {
                        -sol.flow[b]
                    } else {
                        0.0
                    }
                })
                .sum();
            assert!((through - node.demand).abs() < 1e-12, "{}: {through:e} against {:e}", node.name, node.demand);
        }
    }
}

#[test]
fn an_orifice_network_is_solved_by_the_nodal_method_first() {
    let c = synthetic::orifice_network(2_000, 7);
    let mut s = CircuitSolver::new(&c).unwrap();
    let sol = s.solve().unwrap();
    assert_eq!(s.method(), Method::Nodal);
    assert!(sol.stats.iterations <= 20, "{:?}", sol.stats);
    println!("orifice network 2000 branches: {} iterations", sol.stats.iterations);
    let (imbalance, law) = check(&c, &sol);
    assert!(imbalance < 1e-12 && law < 1e-9, "imbalance {imbalance:e}, relative law error {law:e}");
}

/// Timing of cold solves of the larger grids (not a test of speed; `cargo test --release
/// --test physics solver_gradient:: -- --ignored --nocapture`).
#[test]
#[ignore]
fn large_grids_timing() {
    for (nx, ny) in [(71, 71), (158, 158)] {
        let c = synthetic::pipe_grid(nx, ny, 3);
        let t = std::time::Instant::now();
        let mut s = CircuitSolver::new(&c).unwrap();
        let sol = s.solve().unwrap();
        println!(
            "pipe grid {} branches: {:?} {} iterations in {:.3} s",
            c.branches.len(),
            s.method(),
            sol.stats.iterations,
            t.elapsed().as_secs_f64()
        );
    }
    for n in [10_000usize, 100_000] {
        let c = synthetic::orifice_network(n, 7);
        let t = std::time::Instant::now();
        let mut s = CircuitSolver::new(&c).unwrap();
        let sol = s.solve().unwrap();
        println!(
            "orifice network {n}: {:?} {} iterations in {:.3} s",
            s.method(),
            sol.stats.iterations,
            t.elapsed().as_secs_f64()
        );
    }
}
