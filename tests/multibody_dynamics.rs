//! Dynamics of the vehicle mechanics (issue 5): energy conservation with lossless springs on
//! a rough road and its RK4 convergence, flight and landing, no roll on a symmetric road,
//! the rear axle's lag of wheelbase / speed.

use hydronet::multibody::vehicle::{NQ, ROLL};
use hydronet::multibody::{equilibrium_at_lengths, FuelMount, Simulation, SpringDamper, Vehicle, VehicleMechanics};
use hydronet::road::Road;

/// A rough road: a sum of sines, with different left and right tracks.
struct Sines {
    lateral: bool,
}
impl Road for Sines {
    fn height(&self, x: f64, y: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let yy = if self.lateral { y } else { 0.0 };
        0.008 * (tau * x / 11.0).sin()
            + 0.004 * (tau * x / 4.3 + 0.8 * yy + 1.0).sin()
            + 0.002 * (tau * x / 2.3 + 2.0 * yy).sin()
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}

/// Flat, then falling smoothly by `depth` over `run` metres from `x0` (the truck flies).
struct Drop {
    x0: f64,
    run: f64,
    depth: f64,
}
impl Road for Drop {
    fn height(&self, x: f64, _y: f64) -> f64 {
        let s = ((x - self.x0) / self.run).clamp(0.0, 1.0);
        -self.depth * 0.5 * (1.0 - (std::f64::consts::PI * s).cos())
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}

/// The GINAF truck on springs preloaded to stand at the design strut lengths.
fn setup(mech: &VehicleMechanics, road: &dyn Road, damping: f64) -> (SpringDamper, [f64; NQ]) {
    let v = Vehicle::new(mech).unwrap();
    let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
    let s = equilibrium_at_lengths(&v, road, 0.0, &lengths).unwrap();
    (SpringDamper::with_preload(&[8e5; 4], &[damping; 4], &s.strut_length, &s.strut_force), s.q)
}

fn lossless() -> VehicleMechanics {
    let mut mech = VehicleMechanics::ginaf_dakar_2008();
    mech.front.tyre.damping = 0.0;
    mech.rear.tyre.damping = 0.0;
    mech.fuel.mount = FuelMount::Free { stiffness: 1000.0, damping: 0.0 };
    mech.speed = 10.0;
    mech
}

/// Max |balance(t) - balance(0)| over 5 s, and the min tyre force.
fn energy_drift(h: f64) -> (f64, f64, f64) {
    let mech = lossless();
    let road = Sines { lateral: true };
    let (springs, q0) = setup(&mech, &road, 0.0);
    let reference = springs.clone();
    let mut sim = Simulation::new(&mech, &road, springs).unwrap();
    sim.set_q(&q0, &[0.0; NQ]).unwrap();
    let e0 = sim.energy().unwrap();
    let l0 = sim.outputs().unwrap().strut_length;
    let (mut drift, mut fmin, mut roadwork) = (0.0f64, f64::INFINITY, 0.0f64);
    let steps = (5.0 / h).round() as usize;
    for _ in 0..steps {
        sim.step(h).unwrap();
        let e = sim.energy().unwrap();
        let o = *sim.outputs().unwrap();
        drift = drift.max((e.balance() - e0.balance()).abs());
        fmin = o.tyre_force.iter().fold(fmin, |m, &f| m.min(f));
        roadwork = roadwork.max(e.road_work.abs());
        // the strut work quadrature equals the springs' potential energy change
        let de = reference.potential_energy(&o.strut_length) - reference.potential_energy(&l0);
        assert!((e.strut_work + de).abs() < 1e-3, "strut work {} vs -dE {}", e.strut_work, -de);
    }
    (drift, fmin, roadwork)
}

/// E_kin + E_grav + E_springs - W_road is conserved over 5 s on a rough road to the
/// integrator's tolerance, and the error falls ~16x when h halves (RK4).
#[test]
fn energy_is_conserved_and_converges_fourth_order() {
    let (d1, fmin, w) = energy_drift(2e-3);
    let (d2, _, _) = energy_drift(1e-3);
    println!("energy drift: h=2ms {d1:.3e} J, h=1ms {d2:.3e} J, ratio {:.1}, road work up to {w:.1} J, min tyre force {fmin:.0} N", d1 / d2);
    assert!(fmin > 0.0, "the tyres must stay in contact for a smooth test");
    assert!(w > 100.0, "the road must do real work ({w} J)");
    assert!(d2 < 1e-3, "drift {d2} J");
    let ratio = d1 / d2;
    // RK4's energy error per step on an oscillation is O(h^6) (amplitude error (w h)^6/144),
    // so over a fixed time the drift is fifth order: 32x per halving; at least 16x (fourth
    // order) is what RK4 guarantees.
    assert!(ratio > 14.0 && ratio < 40.0, "ratio {ratio}");
}

/// The same balance with the adaptive method (default pair, Bogacki-Shampine 3(2)) at its
/// default tolerance (`rtol = atol = 1e-4`) and at 1e-6: the drift stays within the sum of
/// the per-step tolerances of the work quadratures (`steps x atol x 1000 J`), falls at least
/// 10x for 100x tighter tolerances, in far fewer evaluations than RK4 at 1 ms (20,000 over
/// 5 s).
#[test]
fn energy_is_conserved_by_the_adaptive_method_to_its_tolerance() {
    use hydronet::multibody::Tolerance;
    let drift = |tol: f64| {
        let mech = lossless();
        let road = Sines { lateral: true };
        let (springs, q0) = setup(&mech, &road, 0.0);
        let mut sim = Simulation::new(&mech, &road, springs).unwrap();
        sim.set_q(&q0, &[0.0; NQ]).unwrap();
        sim.set_tolerance(Tolerance { rtol: tol, atol: tol, ..Tolerance::default() }).unwrap();
        let e0 = sim.energy().unwrap().balance();
        let (mut d, mut work) = (0.0f64, 0.0f64);
        while sim.time() < 5.0 - 1e-12 {
            sim.adaptive_step(5.0).unwrap();
            let e = sim.energy().unwrap();
            d = d.max((e.balance() - e0).abs());
            work = work.max(e.road_work.abs());
        }
        (d, work, sim.stats().evaluations, sim.stats().accepted)
    };
    let (d4, w, n4, s4) = drift(1e-4);
    let (d6, _, n6, _) = drift(1e-6);
    println!("adaptive energy drift: tol 1e-4 {d4:.3e} J ({n4} evaluations, {s4} steps), 1e-6 {d6:.3e} J ({n6}); road work up to {w:.0} J");
    assert!(w > 100.0, "the road must do real work ({w} J)");
    assert!(d4 < s4 as f64 * 1e-4 * 1e3, "drift {d4} J at the default tolerance over {s4} steps");
    assert!(d6 < d4 / 10.0, "drift {d6} J at 1e-6 vs {d4} J at 1e-4");
    assert!(n4 < 20_000 / 4, "{n4} evaluations (RK4 at 1 ms: 20,000)");
}

/// A road that drops away at speed: the wheels leave the ground (zero tyre force) and land
/// again; the rear follows the front after wheelbase / speed.
#[test]
fn flight_landing_and_rear_lag() {
    let mut mech = VehicleMechanics::ginaf_dakar_2008();
    mech.speed = 20.0;
    mech.start_position = 0.0;
    // 0.5 m deep: with 300 kg corners (issue 15) the front wheels follow a 0.4 m drop and
    // land 2.5 ms before the rear ones lift off
    let road = Drop { x0: 10.0, run: 1.0, depth: 0.5 };
    let (springs, q0) = setup(&mech, &road, 6e4);
    let mut sim = Simulation::new(&mech, &road, springs).unwrap();
    sim.set_q(&q0, &[0.0; NQ]).unwrap();
    let h = 5e-4;
    let mut off = [f64::NAN; 4];
    let mut land = [f64::NAN; 4];
    let mut all_airborne = false;
    let (mut late_load, mut late_n) = (0.0, 0usize);
    while sim.time() < 4.0 {
        sim.step(h).unwrap();
        let t = sim.time();
        let o = sim.outputs().unwrap();
        for i in 0..4 {
            if off[i].is_nan() && o.tyre_force[i] == 0.0 {
                off[i] = t;
            }
            if !off[i].is_nan() && land[i].is_nan() && o.tyre_force[i] > 0.0 {
                land[i] = t;
            }
        }
        all_airborne |= o.tyre_force.iter().all(|&f| f == 0.0);
        if t > 3.0 {
            late_load += o.tyre_force.iter().sum::<f64>();
            late_n += 1;
        }
    }
    println!("lift-off {off:?}, landing {land:?}");
    let t_drop = 10.0 / 20.0;
    for i in 0..4 {
        assert!(!off[i].is_nan() && !land[i].is_nan(), "corner {i} must lift off and land");
        assert!(land[i] - off[i] > 0.05, "corner {i} flies only {} s", land[i] - off[i]);
    }
    assert!(all_airborne, "the whole truck is airborne at some instant");
    assert!((off[0] - t_drop).abs() < 0.01 && (off[1] - off[0]).abs() < 1e-9);
    let lag = 4.40 / 20.0;
    for (f, r) in [(0, 2), (1, 3)] {
        assert!((off[r] - off[f] - lag).abs() < 0.005, "rear lag {} vs {lag}", off[r] - off[f]);
    }
    // back on the road after landing: over the last second the tyres carry the weight on average
    let mean = late_load / late_n as f64;
    assert!((mean - 11200.0 * 9.81).abs() < 0.01 * mean, "mean load after landing {mean}");
}

/// A road without lateral variation gives no roll at all; a road with it does.
#[test]
fn symmetric_road_gives_no_roll() {
    for lateral in [false, true] {
        let mut mech = VehicleMechanics::ginaf_dakar_2008();
        mech.speed = 15.0;
        let road = Sines { lateral };
        let (springs, q0) = setup(&mech, &road, 2e4);
        let mut sim = Simulation::new(&mech, &road, springs).unwrap();
        sim.set_q(&q0, &[0.0; NQ]).unwrap();
        let mut roll = 0.0f64;
        while sim.time() < 3.0 {
            sim.step(1e-3).unwrap();
            roll = roll.max(sim.q()[ROLL].abs());
        }
        if lateral {
            assert!(roll > 1e-4, "an asymmetric road must roll the truck ({roll})");
        } else {
            assert!(roll < 1e-9, "roll {roll}");
        }
    }
}
