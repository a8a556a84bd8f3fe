//! The van (issue 7) with its own circuits: static accumulator pressures by eq. 3.1 for its
//! own masses and kinematics, and runs over the ramp and the ISO 8608 class C road.

mod common;
use hydronet::multibody::Vehicle;
use hydronet::recording::Recording;
use hydronet::vehicle::run::{prepare, run, RunOptions, VehicleModel};
use hydronet::vehicle::{load_vehicle, Corner};

fn model() -> VehicleModel {
    let v = load_vehicle(&common::root().join("vehicles/van_ambulance.yaml")).unwrap();
    prepare(v, &hydronet::road::Flat).unwrap()
}

/// Eq. 3.1, `p A_stamp = m_s g / (2 r_i)`: the axle loads by the lever rule from the van's
/// centre of gravity (`VehicleData::cog`), the sprung mass per axle as the axle load less
/// its two unsprung corners, `r_i` from the corner kinematics at the design position,
/// `A_stamp` the cylinder's rod area. The ride-height control's pressures (the multibody
/// statics, then the circuits) match within 2 %.
#[test]
fn static_pressures_follow_eq_3_1() {
    let m = model();
    let g = hydronet::model::GRAVITY;
    let d = &m.data;
    let total = d.total_mass();
    let x = d.cog()[0];
    let rear_share = -x / d.wheelbase;
    let load = [total * (1.0 - rear_share), total * rear_share];
    let tyre: f64 = m.statics.tyre_force.iter().sum();
    assert!((tyre - total * g).abs() < 1e-6 * tyre);
    for c in Corner::ALL {
        let axle = d.axle(c);
        let ax = if c.is_front() { 0 } else { 1 };
        let ms = load[ax] - 2.0 * axle.unsprung_mass;
        let r = m.vehicle.corners[c as usize].evaluate(0.0).unwrap().installation_ratio();
        let (k, i) = m.corner_cylinder[c as usize];
        let area = m.circuits[k].cylinders[i].stamp_area();
        let want = ms * g / (2.0 * r * area);
        let got = m.static_pressures.iter().filter(|s| s.0 == m.circuits[k].name).map(|s| s.2).next().unwrap();
        // the corner's own accumulator: circuits are listed per corner, in suspension order
        let own = m.static_pressures[k].2;
        println!(
            "{}: axle load {:.0} kg, m_s {:.0} kg, r_i {:.4}, A_stamp {:.2} cm^2: eq. 3.1 {:.1} bar, ride-height control {:.1} bar",
            c.name(),
            load[ax],
            ms,
            r,
            area * 1e4,
            want / 1e5,
            own / 1e5
        );
        assert!((own - want).abs() < 0.02 * want, "{}: {own} vs {want}", c.name());
        assert!((got - own).abs() < 1e-6 * own);
    }
    // the van stands with 45 / 55 % on its axles (the chassis file's ASSUMPTION)
    let front = (m.statics.tyre_force[0] + m.statics.tyre_force[1]) / tyre;
    assert!((front - 0.452).abs() < 0.005, "front share {front}");
}

fn drive(road: &str, duration: f64) -> (VehicleModel, Recording) {
    let m = model();
    let road = hydronet::road::load_road(&common::root().join(road)).unwrap();
    let r = run(&m, road.as_ref(), &RunOptions { duration, ..RunOptions::default() }, &mut |_| {}).unwrap();
    (m, r.recording)
}

fn ch<'a>(r: &'a Recording, n: &str) -> &'a [f64] {
    &r.channel(n).unwrap_or_else(|| panic!("no channel {n}")).values
}

fn max(v: &[f64]) -> f64 {
    v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x))
}

/// Over the ramp at 60 km/h: the struts compress on the ramp, the wheels leave the road at
/// the crest and the landing compresses the front further than the ramp did, the
/// rear wheels leave the crest wheelbase / speed after the front, the
/// symmetric ramp gives no roll, and the oscillation after the landing decays.
#[test]
fn over_the_ramp() {
    let (m, r) = drive("roads/ramp.yaml", 4.0);
    let t = &r.time;
    let speed = m.data.speed;
    let (fl, fr, rl) = (ch(&r, "FL.x"), ch(&r, "FR.x"), ch(&r, "RL.x"));
    let peak = |x: &[f64]| {
        let i = (0..x.len()).max_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
        (t[i], x[i])
    };
    let (tp, xf) = peak(fl);
    let (_, xr) = peak(rl);
    // the first instant each axle's tyres lose contact: at the crest, where the road drops away
    let lift = |c: &str| {
        t[ch(&r, &format!("{c}.tyre.F"))
            .iter()
            .position(|f| *f <= 0.0)
            .unwrap_or_else(|| panic!("{c} never leaves the road"))]
    };
    let (tf, tr) = (lift("FL"), lift("RL"));
    println!(
        "ramp: front peak compression {:.1} mm at {tp:.3} s, rear {:.1} mm; lift-off at {tf:.3} s / {tr:.3} s (lag {:.3} s, wheelbase/speed {:.3} s)",
        xf * 1e3,
        xr * 1e3,
        tr - tf,
        m.data.wheelbase / speed
    );
    assert!(xf > 0.02 && xr > 0.01, "the ramp compresses the struts: {xf} {xr}");
    assert!(((tr - tf) - m.data.wheelbase / speed).abs() < 0.01, "rear lag {}", tr - tf);
    // the landing compresses the front further than the ramp did, short of the compression
    // stop at (0.6 - 0.1) of the 220 mm stroke (110 mm)
    let on_ramp = t.iter().zip(fl).filter(|(t, _)| **t < tf).fold(0.0f64, |m, (_, v)| m.max(*v));
    assert!(tp > tf && xf > on_ramp && xf < 0.11, "landing {xf} after the ramp's {on_ramp}");
    for (a, b) in fl.iter().zip(fr) {
        assert!((a - b).abs() < 1e-6, "no roll on a symmetric ramp");
    }
    assert!(max(&ch(&r, "chassis.roll").iter().map(|v| v.abs()).collect::<Vec<_>>()) < 1e-9);
    // the oscillation after the landing decays: over 3..4 s the front moves less than a third
    // as far as over the second after the landing (the orifice damper is quadratic, so it
    // damps small motions little: a ratio near 0.1-0.2 per cycle, not a dead-beat settle)
    let window = |x: &[f64], a: f64, b: f64| {
        t.iter().zip(x).filter(|(t, _)| **t >= a && **t <= b).fold(0.0f64, |m, (_, v)| m.max(v.abs()))
    };
    let (early, late) = (window(fl, 1.4, 2.4), window(fl, 3.0, 4.0));
    println!("ramp: front amplitude {:.1} mm after the landing, {:.1} mm 2 s later", early * 1e3, late * 1e3);
    assert!(late < early / 3.0, "decays: {early} -> {late}");
    let p = ch(&r, "FL.accumulator.p");
    println!(
        "ramp: FL accumulator {:.1} .. {:.1} bar",
        p.iter().cloned().fold(f64::INFINITY, f64::min) / 1e5,
        max(p) / 1e5
    );
}

/// Over the ISO 8608 class C road for 6 s (100 m at 60 km/h): the run completes, the
/// different left and right tracks roll the body, the wheels stay on the road, and the
/// struts stay inside their stroke.
#[test]
fn over_the_iso_c_road() {
    let (m, r) = drive("roads/iso_c.yaml", 6.0);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let roll = ch(&r, "chassis.roll");
    println!(
        "ISO C: roll rms {:.3} deg, FL strut rms {:.1} mm, RL {:.1} mm",
        rms(roll).to_degrees(),
        rms(ch(&r, "FL.x")) * 1e3,
        rms(ch(&r, "RL.x")) * 1e3
    );
    assert!(rms(roll) > 1e-4, "different tracks roll the body");
    for c in Corner::ALL {
        let x = ch(&r, &format!("{}.x", c.name()));
        let (k, i) = m.corner_cylinder[c as usize];
        let stroke = m.circuits[k].cylinders[i].stroke;
        assert!(max(&x.iter().map(|v| v.abs()).collect::<Vec<_>>()) < 0.5 * stroke, "{}", c.name());
        assert!(rms(x) > 1e-3, "{} moves", c.name());
        let f = ch(&r, &format!("{}.tyre.F", c.name()));
        assert!(f.iter().all(|f| *f > 0.0), "{}: the tyres stay on an average road at 60 km/h", c.name());
    }
    let _ = Vehicle::new(&m.data.mechanics()).unwrap();
}
