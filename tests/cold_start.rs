//! Every operating point of the shipped circuits solves from a cold start (no warm start:
//! all flows zero, every check valve at its seat), which is where plain Newton fails and the
//! pseudo-transient continuation of `network` takes over; and the answer is the same as a
//! warm-started one.

mod common;
use hydronet::model::load_circuit;
use hydronet::network::CircuitSolver;

#[test]
fn shipped_circuits_solve_cold_over_the_working_range() {
    let front = load_circuit(&common::root().join("networks/ginaf_front_corner.yaml")).unwrap();
    let rear = load_circuit(&common::root().join("networks/ginaf_rear_axle.yaml")).unwrap();
    let speeds = [0.001, 0.01, 0.05, 0.15, 0.3, 0.6, 1.0, 1.5];
    for &v in &speeds {
        for sign in [1.0, -1.0] {
            let v = sign * v;
            let mut s = CircuitSolver::new(&front).unwrap();
            s.op.cylinder_velocity[0] = v;
            let cold = s.solve().unwrap_or_else(|e| panic!("front at {v} m/s: {e}"));
            // warm-started from a neighbouring point, the same solution
            let mut w = CircuitSolver::new(&front).unwrap();
            w.op.cylinder_velocity[0] = 0.9 * v;
            w.solve().unwrap();
            w.op.cylinder_velocity[0] = v;
            let warm = w.solve().unwrap();
            for (a, b) in cold.pressure.iter().zip(&warm.pressure) {
                assert!((a - b).abs() <= 1e-6 * a.abs(), "front at {v}: cold {a} warm {b}");
            }
            for (l, r) in [(v, v), (v, -v), (v, 0.0), (0.0, v)] {
                let mut s = CircuitSolver::new(&rear).unwrap();
                s.op.cylinder_velocity = vec![l, r];
                s.solve().unwrap_or_else(|e| panic!("rear at ({l}, {r}) m/s: {e}"));
            }
        }
    }
}
