//! The isolated suspension box in time (thesis chapter 5, section 6.8).
//!
//! The rear cross-link: with one rear cylinder compressed and the other still, the
//! accumulator on the compressed cylinder's piston side receives the whole piston flow
//! `A_p v` (a front corner's receives only the stamp flow `(A_p - A_r) v`), so its pressure
//! rises faster than a front corner's for the same motion; the accumulator on its rod side
//! supplies the rod chamber's `A_r v` and falls.

mod common;
use hydronet::model::{load_circuit, Accumulator, Circuit, NodeKind};
use hydronet::network::CircuitSolver;
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};

fn box_circuit() -> Circuit {
    load_circuit(&common::root().join("networks/ginaf_suspension_box.yaml")).unwrap_or_else(|r| panic!("{r}"))
}

fn accumulator(c: &Circuit, name: &str) -> Accumulator {
    match &c.nodes[c.node(name).unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => panic!("{name} is not an accumulator"),
    }
}

#[test]
fn the_box_has_four_corners_and_its_rear_matches_the_rear_axle_file() {
    let b = box_circuit();
    let rear = load_circuit(&common::root().join("networks/ginaf_rear_axle.yaml")).unwrap();
    let front = load_circuit(&common::root().join("networks/ginaf_front_corner.yaml")).unwrap();
    let names: Vec<&str> = b.cylinders.iter().map(|c| c.name.as_str()).collect();
    for n in ["FL.cylinder", "FR.cylinder", "RL.cylinder", "RR.cylinder"] {
        assert!(names.contains(&n), "{names:?}");
    }
    for side in ["RL", "RR"] {
        let (x, y) = (
            &b.cylinders[b.cylinder(&format!("{side}.cylinder")).unwrap()],
            &rear.cylinders[rear.cylinder(&format!("{side}.cylinder")).unwrap()],
        );
        assert_eq!((x.piston_area, x.ring_area, x.stroke), (y.piston_area, y.ring_area, y.stroke));
        assert_eq!(accumulator(&b, &format!("{side}.accumulator")), accumulator(&rear, &format!("{side}.accumulator")));
        // the cross-link: RL's manifold serves RR's rod chamber
        let other = if side == "RL" { "RR" } else { "RL" };
        let port = b.branch(&format!("{side}.manifold.rod_port")).unwrap();
        assert_eq!(b.nodes[b.branches[port].from].name, format!("{other}.rod"));
    }
    for side in ["FL", "FR"] {
        assert_eq!(accumulator(&b, &format!("{side}.accumulator")), accumulator(&front, "accumulator"));
    }
    let kinds = |c: &Circuit, prefix: &str| -> Vec<&str> {
        c.branches.iter().filter(|x| x.name.starts_with(prefix)).map(|x| x.kind).collect()
    };
    assert_eq!(kinds(&b, "RL.manifold."), kinds(&rear, "RL.manifold."));
    assert_eq!(kinds(&b, "FL.manifold."), kinds(&front, "manifold."));
}

#[test]
fn one_rear_cylinder_compressed_the_other_still_in_time() {
    let c = box_circuit();
    // 60 mm compression of RL and of FL (same motion) over a 0.3 s ramp-like event at 0.1 s;
    // RR and FR still
    let ev = Signal::Step { amplitude: 0.06, time: 0.1, rise: 0.3 };
    let mut drive = Drive::still(c.cylinders.len());
    drive.cylinders[c.cylinder("RL.cylinder").unwrap()] = ev.clone();
    drive.cylinders[c.cylinder("FL.cylinder").unwrap()] = ev;
    let times = uniform_times(0.6, 1e-3);
    // the flows are checked to 1e-9 of the piston flow, below what the time steps' network
    // solves promise (STEP_RESIDUAL_TOL, 1e-12 m^3/s per node: near the event's start, at
    // 0.1 L/s, a few nodes' allowance is 3e-8 of the flow): solve the networks to the
    // network's own default tolerance, so that what is checked is where the flow goes
    let mut options = SimOptions::default();
    options.newton.residual_tol = CircuitSolver::default_options().residual_tol;
    let res = simulate(&c, &drive, &times, options, None).unwrap();
    let r = &res.recording;
    let ch = |n: &str| &r.channel(n).unwrap_or_else(|| panic!("{n}")).values;
    let rl = &c.cylinders[c.cylinder("RL.cylinder").unwrap()];
    let fl = &c.cylinders[c.cylinder("FL.cylinder").unwrap()];
    let (acc_rl, acc_rr, acc_fl) =
        (accumulator(&c, "RL.accumulator"), accumulator(&c, "RR.accumulator"), accumulator(&c, "FL.accumulator"));
    let x = ch("RL.cylinder.x");
    for i in 0..times.len() {
        // flows: RL's accumulator takes the whole piston flow, RR's supplies RL's ring flow,
        // FL's takes its stamp flow
        let v = ch("RL.cylinder.v")[i];
        let tol = 1e-9 * (rl.piston_area * v.abs()).max(1e-9);
        assert!(
            (ch("RL.accumulator.q")[i] - rl.piston_area * v).abs() <= tol,
            "t {} RL q {}",
            times[i],
            ch("RL.accumulator.q")[i]
        );
        assert!((ch("RR.accumulator.q")[i] + rl.ring_area * v).abs() <= tol, "t {} RR q", times[i]);
        assert!((ch("FL.accumulator.q")[i] - fl.stamp_area() * v).abs() <= tol, "t {} FL q", times[i]);
        // gas volumes and pressures: the polytrope of the displaced volume, exactly
        let p_rl = acc_rl.pressure(acc_rl.static_gas_volume() - rl.piston_area * x[i]);
        let p_rr = acc_rr.pressure(acc_rr.static_gas_volume() + rl.ring_area * x[i]);
        let p_fl = acc_fl.pressure(acc_fl.static_gas_volume() - fl.stamp_area() * x[i]);
        for (name, p) in [("RL", p_rl), ("RR", p_rr), ("FL", p_fl)] {
            let got = ch(&format!("{name}.accumulator.p"))[i];
            assert!((got / p - 1.0).abs() < 1e-9, "t {} {name}: {got} vs {p}", times[i]);
        }
        // the still corner's accumulator does not move
        assert!((ch("FR.accumulator.p")[i] - acc_fl.initial_pressure).abs() < 1e-3);
    }
    let n = times.len() - 1;
    let rise_rl = ch("RL.accumulator.p")[n] - acc_rl.initial_pressure;
    let rise_fl = ch("FL.accumulator.p")[n] - acc_fl.initial_pressure;
    let fall_rr = ch("RR.accumulator.p")[n] - acc_rr.initial_pressure;
    eprintln!(
        "60 mm compression: RL accumulator {:+.2} bar, front {:+.2} bar, RR accumulator {:+.2} bar",
        rise_rl / 1e5,
        rise_fl / 1e5,
        fall_rr / 1e5
    );
    // the polytropes of the displaced volumes give the ratio of the rises (thesis 6.8: all
    // the oil pressed out of the piston chamber goes to the accumulator, so the rear's
    // pressure rises faster; 1.1 with the shipped sizes: the whole 36.4 cm^2 piston flow into
    // 0.78 L of rear gas at 113 bar against the 43.6 cm^2 stamp flow into 1.14 L of front gas
    // at 125 bar)
    let closed = (acc_rl.pressure(acc_rl.static_gas_volume() - rl.piston_area * x[n]) - acc_rl.initial_pressure)
        / (acc_fl.pressure(acc_fl.static_gas_volume() - fl.stamp_area() * x[n]) - acc_fl.initial_pressure);
    assert!(
        (rise_rl / rise_fl - closed).abs() < 1e-6 * closed && closed > 1.0,
        "rear {rise_rl} front {rise_fl}, closed form {closed}"
    );
    // RR's accumulator gives RL's ring flow: the polytrope of that volume, exactly
    let closed_rr = acc_rr.pressure(acc_rr.static_gas_volume() + rl.ring_area * x[n]) - acc_rr.initial_pressure;
    assert!(fall_rr < 0.0 && (fall_rr - closed_rr).abs() < 1e-6 * closed_rr.abs(), "RR {fall_rr} vs {closed_rr}");
    // during the motion the rate of rise is faster at the rear at every instant
    let prl = ch("RL.accumulator.p");
    let pfl = ch("FL.accumulator.p");
    for i in 150..=350 {
        assert!(prl[i] - prl[i - 1] > pfl[i] - pfl[i - 1], "t {}", times[i]);
    }
}
