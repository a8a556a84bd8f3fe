//! Profiling aid for issue 14: the phases of a pipe-grid solve and of loading its YAML file,
//! each timed separately (and repeatable, to run under `perf record`).
//!
//! `cargo run --profile bench --example grid_profile -- NX [solve|load|all] [REPEATS]`
//! (NX = 23, 71, 158 for the 1k / 10k / 50k-pipe grids of `cargo bench --bench solve`).

use hydronet::network::{synthetic, CircuitSolver};
use std::time::Instant;

/// CPU time of this process, s (on a loaded machine the steadier figure; compare with
/// `scripts/epanet_compare.py`'s CPU time of EPANET's solve).
fn cpu_time() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let nx: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(71);
    let what = args.get(2).map(String::as_str).unwrap_or("all");
    let repeats: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let circuit = synthetic::pipe_grid(nx, nx, 3);
    if what == "solve" || what == "all" {
        for _ in 0..repeats {
            let t = Instant::now();
            let c0 = cpu_time();
            let mut s = CircuitSolver::new(&circuit).unwrap();
            let setup = t.elapsed().as_secs_f64();
            let st = s.solve().unwrap().stats;
            let (cold, cold_cpu) = (t.elapsed().as_secs_f64(), cpu_time() - c0);
            // the full system's residual at the solution (scaled: L/s), worst equation named
            {
                use hydronet::network::NetworkSystem;
                use hydronet::solver::NonlinearSystem;
                let x = s.unknowns().to_vec();
                let mut sys = NetworkSystem { circuit: &circuit, network: &s.network, op: &s.op, pseudo: None };
                let mut r = vec![0.0; x.len()];
                sys.eval(&x, &mut r, None);
                let (i, m) = r
                    .iter()
                    .enumerate()
                    .fold((0, 0.0f64), |(im, m), (i, v)| if v.abs() > m { (i, v.abs()) } else { (im, m) });
                println!("  full residual {m:.2e} L/s at {}", sys.equation_name(i));
            }
            // the same solver again from the initial guess (EPANET's `runH` after `openH`)
            s.reset();
            let (t2, c2) = (Instant::now(), cpu_time());
            s.solve_in_place().unwrap();
            let (prepared, prepared_cpu) = (t2.elapsed().as_secs_f64(), cpu_time() - c2);
            println!("{} branches: setup {:.1} ms, setup + solve {:.1} ms (CPU {:.1} ms), {:?} method, {} iterations ({} factorisations, {} evaluations), residual {:.2e}; prepared solve {:.1} ms (CPU {:.1} ms)", circuit.branches.len(), setup * 1e3, cold * 1e3, cold_cpu * 1e3, s.method(), st.iterations, st.factorizations, st.evaluations, st.residual, prepared * 1e3, prepared_cpu * 1e3);
        }
    }
    if what == "load" || what == "all" {
        let file = std::env::temp_dir().join(format!("hydronet-grid-{nx}-{}.yaml", std::process::id()));
        std::fs::write(&file, synthetic::pipe_grid_yaml(nx, nx, 3)).unwrap();
        for _ in 0..repeats {
            let (t, c0) = (Instant::now(), cpu_time());
            let c = hydronet::model::load_circuit(&file).unwrap();
            let (load, load_cpu) = (t.elapsed().as_secs_f64(), cpu_time() - c0);
            let mut s = CircuitSolver::new(&c).unwrap();
            s.solve().unwrap();
            println!(
                "load {} branches: {:.1} ms (CPU {:.1} ms); load + cold solve {:.1} ms (CPU {:.1} ms)",
                c.branches.len(),
                load * 1e3,
                load_cpu * 1e3,
                t.elapsed().as_secs_f64() * 1e3,
                (cpu_time() - c0) * 1e3
            );
        }
        let _ = std::fs::remove_file(&file);
    }
}
