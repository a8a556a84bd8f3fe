//! The full vehicle over the thesis's roads (issue 5): the ramp at 77 km/h (flight and
//! landing, the rear following the front by wheelbase / speed, no roll on a symmetric road)
//! and the blocked road of section 6.8 (the rear cross-link lifts the rear accumulator
//! pressures above the front's).

mod common;
use hydronet::recording::Recording;
use hydronet::road::load_road;
use hydronet::vehicle::load_vehicle;
use hydronet::vehicle::run::{prepare, run, RunOptions};

fn drive(road: &str, duration: f64) -> (Recording, f64, f64) {
    let v = load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let (wheelbase, speed) = (v.wheelbase, v.speed);
    let road = load_road(&common::root().join("roads").join(road)).unwrap();
    let m = prepare(v, road.as_ref()).unwrap();
    let r = run(&m, road.as_ref(), &RunOptions { duration, ..RunOptions::default() }, &mut |_| {}).unwrap();
    (r.recording, wheelbase, speed)
}

fn ch<'a>(r: &'a Recording, n: &str) -> &'a [f64] {
    &r.channel(n).unwrap_or_else(|| panic!("no channel {n}")).values
}

#[test]
fn over_the_ramp_the_truck_flies_lands_and_does_not_roll() {
    let (r, wheelbase, speed) = drive("ramp.yaml", 2.5);
    let t = &r.time;
    // the first instant each axle's tyres lose contact: at the ramp's crest, where the road
    // drops away under the wheel
    let lift = |c: &str| {
        t.iter()
            .zip(ch(&r, &format!("{c}.tyre.F")))
            .find(|(_, f)| **f <= 0.0)
            .map(|(t, _)| *t)
            .unwrap_or_else(|| panic!("{c} never leaves the ground"))
    };
    let (tf, tr) = (lift("FL"), lift("RL"));
    let lag = wheelbase / speed;
    println!("front lift-off {tf:.3} s, rear {tr:.3} s: lag {:.4} s against wheelbase / speed {lag:.4} s", tr - tf);
    assert!(((tr - tf) - lag).abs() < 0.01, "lag {} vs {lag}", tr - tf);
    // each axle flies: with 300 kg corners the front wheels, pushed down by their struts,
    // reach the road again before the rear ones leave the crest (issue 15: no instant with
    // all four in the air), but both tyres of each axle carry nothing for at least 30 ms
    let n = t.len();
    for (a, b) in [("FL", "FR"), ("RL", "RR")] {
        let flying: f64 = (1..n)
            .filter(|&i| ch(&r, &format!("{a}.tyre.F"))[i] <= 0.0 && ch(&r, &format!("{b}.tyre.F"))[i] <= 0.0)
            .map(|i| t[i] - t[i - 1])
            .sum();
        assert!(flying > 0.03, "{a}/{b} fly only {flying} s");
    }
    // and lands: every tyre carries load again after its lift-off, and the front compresses
    for c in ["FL", "RL"] {
        let f = ch(&r, &format!("{c}.tyre.F"));
        let i0 = f.iter().position(|x| *x <= 0.0).unwrap();
        let landed = f[i0..].iter().position(|x| *x > 10e3);
        assert!(landed.is_some(), "{c} never lands");
    }
    // a symmetric road: left and right identical, no roll. The mechanics and the integrator
    // keep a symmetric run exactly symmetric (tests/vehicle_adaptive.rs, springs: 0 rad);
    // with the circuits, the left and right network solves start from rounding-level
    // different points and Newton stops at its tolerance after different iteration counts,
    // which the adaptive default's long steps let grow: FL vs FR 1.3e-6 m at rtol 1e-4,
    // 1.2e-9 m at 1e-6, 3e-16 m at 1e-8 (3 s). Bound: 1e-5 m, 1/25000 of the stroke.
    for (l, rr) in [("FL", "FR"), ("RL", "RR")] {
        let (a, b) = (ch(&r, &format!("{l}.x")), ch(&r, &format!("{rr}.x")));
        let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-5, "{l} vs {rr}: {worst} m");
    }
    let roll = ch(&r, "chassis.roll").iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // the same 10 um over the 2.1 m track
    assert!(roll < 1e-5 / 2.1, "roll {roll} rad");
    // the ramp compresses the front cylinders towards their bump stop (displacement rate 0.6)
    let peak = ch(&r, "FL.x_rate").iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak > 0.45, "front peak displacement rate {peak}");
}

#[test]
fn on_the_blocked_road_the_cross_link_lifts_the_rear_pressures_above_the_front() {
    let (r, _, _) = drive("blocks.yaml", 2.5);
    let max = |n: &str| ch(&r, n).iter().cloned().fold(f64::MIN, f64::max);
    let front = max("FL.accumulator.p").max(max("FR.accumulator.p"));
    let rear = max("RL.accumulator.p").max(max("RR.accumulator.p"));
    let (f0, r0) = (ch(&r, "FL.accumulator.p")[0], ch(&r, "RL.accumulator.p")[0]);
    println!(
        "static {:.1} / {:.1} bar, peak front {:.1} bar, rear {:.1} bar",
        f0 / 1e5,
        r0 / 1e5,
        front / 1e5,
        rear / 1e5
    );
    // static rear pressure is lower, yet the asymmetric road's peaks are higher at the rear
    assert!(r0 < f0);
    assert!(rear > front, "rear {rear} front {front}");
    // the blocks alternate left and right: the truck rolls
    let roll = ch(&r, "chassis.roll").iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(roll > 1e-3, "roll {roll}");
}
