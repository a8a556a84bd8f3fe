//! The rear axle's hydraulic roll compensator behaves as thesis section 2.3 says, and a
//! front corner as an independent strut: flows from `solve`, checked to 1e-9.

mod common;
use hydronet::model::{load_circuit, Circuit};
use hydronet::network::{CircuitSolver, Solution};

fn load(name: &str) -> Circuit {
    load_circuit(&common::root().join("networks").join(name)).unwrap_or_else(|r| panic!("{r}"))
}

fn solve(c: &Circuit, velocities: &[(&str, f64)]) -> Solution {
    let mut s = CircuitSolver::new(c).unwrap();
    for (name, v) in velocities {
        s.op.set(c, &format!("{name}.velocity={v} m/s")).unwrap();
    }
    s.solve().unwrap_or_else(|e| panic!("{velocities:?}: {e}"))
}

fn inflow(c: &Circuit, s: &Solution, node: &str) -> f64 {
    s.node_inflow[c.node(node).unwrap()]
}

fn areas(c: &Circuit, cyl: &str) -> (f64, f64) {
    let cy = &c.cylinders[c.cylinder(cyl).unwrap()];
    (cy.piston_area, cy.ring_area)
}

fn assert_rel(a: f64, b: f64, what: &str) {
    assert!(((a - b) / b).abs() <= 1e-9, "{what}: {a:.12e} vs {b:.12e}");
}

#[test]
fn in_roll_one_group_takes_piston_plus_ring_flow_and_the_other_supplies_it() {
    let c = load("ginaf_rear_axle.yaml");
    let (ap, ar) = areas(&c, "RL.cylinder");
    for v in [0.02, 0.1, 0.2] {
        // left extends, right compresses at the same speed
        let s = solve(&c, &[("RL.cylinder", -v), ("RR.cylinder", v)]);
        // RR's piston chamber and RL's rod chamber both push oil into RR's group
        assert_rel(inflow(&c, &s, "RR.accumulator"), (ap + ar) * v, "RR accumulator in roll");
        assert_rel(inflow(&c, &s, "RL.accumulator"), -(ap + ar) * v, "RL accumulator in roll");
        // the group with the rising pressure pushes the compressing cylinder back: roll stiffness
        let rl = s.cylinder_force[c.cylinder("RL.cylinder").unwrap()];
        let rr = s.cylinder_force[c.cylinder("RR.cylinder").unwrap()];
        assert!(rr > rl, "the compressed side must carry more force: RR {rr} RL {rl}");
    }
}

#[test]
fn in_heave_each_rear_accumulator_takes_only_the_stamp_flow_like_a_front_corner() {
    let rear = load("ginaf_rear_axle.yaml");
    let front = load("ginaf_front_corner.yaml");
    let (ap, ar) = areas(&rear, "RL.cylinder");
    let (fp, fr) = areas(&front, "cylinder");
    for v in [-0.2, -0.05, 0.05, 0.2] {
        let s = solve(&rear, &[("RL.cylinder", v), ("RR.cylinder", v)]);
        assert_rel(inflow(&rear, &s, "RL.accumulator"), (ap - ar) * v, "RL accumulator in heave");
        assert_rel(inflow(&rear, &s, "RR.accumulator"), (ap - ar) * v, "RR accumulator in heave");
        let f = solve(&front, &[("cylinder", v)]);
        assert_rel(inflow(&front, &f, "accumulator"), (fp - fr) * v, "front accumulator");
    }
}

#[test]
fn front_and_rear_differ_only_in_data() {
    // Both circuits instantiate the same manifold file; the rear's difference is which rod
    // chamber each manifold's `rod` port is connected to.
    let rear = load("ginaf_rear_axle.yaml");
    let front = load("ginaf_front_corner.yaml");
    let kinds = |c: &Circuit, prefix: &str| -> Vec<&str> {
        c.branches.iter().filter(|b| b.name.starts_with(prefix)).map(|b| b.kind).collect()
    };
    assert_eq!(kinds(&rear, "RL.manifold."), kinds(&front, "manifold."));
    assert_eq!(kinds(&rear, "RR.manifold."), kinds(&front, "manifold."));
    let rod_hose = rear.branch("RL.manifold.rod_port").unwrap();
    assert_eq!(rear.nodes[rear.branches[rod_hose].from].name, "RR.rod");
    let f_rod = front.branch("manifold.rod_port").unwrap();
    assert_eq!(front.nodes[front.branches[f_rod].from].name, "rod");
}
