//! Corner kinematics of the GINAF hardpoints: installation ratio against finite differences,
//! left/right mirror images, rear = rotated front, travel and stroke.

use hydronet::multibody::{Corner, Vehicle, VehicleMechanics};

fn vehicle() -> Vehicle {
    Vehicle::new(&VehicleMechanics::ginaf_dakar_2008()).expect("GINAF data assembles")
}

fn wheel_z(c: &Corner, a: f64) -> f64 {
    c.evaluate(a).unwrap().wheel.z
}
fn len(c: &Corner, a: f64) -> f64 {
    c.evaluate(a).unwrap().length
}

/// The analytic (AD) installation ratio -dl/dz_w equals a central finite difference of the
/// cylinder length over the wheel travel, at several positions from full rebound to bump;
/// and the AD second derivative of the wheel centre equals a finite difference of the first.
#[test]
fn installation_ratio_matches_finite_difference() {
    let v = vehicle();
    for c in &v.corners {
        let z0 = wheel_z(c, 0.0);
        for travel in [-0.26, -0.15, -0.05, 0.0, 0.08, 0.18] {
            let a = c.angle_for_wheel_height(z0 + travel).unwrap();
            let k = c.evaluate(a).unwrap();
            let e = 1e-5;
            let fd = -(len(c, a + e) - len(c, a - e)) / (wheel_z(c, a + e) - wheel_z(c, a - e));
            let r = k.installation_ratio();
            assert!((r - fd).abs() < 1e-8, "travel {travel}: ratio {r} vs fd {fd}");
            let wd_p = c.evaluate(a + e).unwrap().wheel_d;
            let wd_m = c.evaluate(a - e).unwrap().wheel_d;
            let wdd_fd = (wd_p - wd_m) / (2.0 * e);
            assert!((k.wheel_dd - wdd_fd).norm() < 1e-6, "wheel_dd {:?} vs {:?}", k.wheel_dd, wdd_fd);
            let wd_fd = (c.evaluate(a + e).unwrap().wheel - c.evaluate(a - e).unwrap().wheel) / (2.0 * e);
            assert!((k.wheel_d - wd_fd).norm() < 1e-8);
        }
    }
}

/// At the static (design) position the ratio is the hydraulics' r_i ~ 0.53.
#[test]
fn installation_ratio_at_design_is_about_0_53() {
    let v = vehicle();
    for c in &v.corners {
        let r = c.evaluate(0.0).unwrap().installation_ratio();
        assert!((r - 0.53).abs() < 0.01, "ratio {r}");
    }
}

/// Right = left mirrored in y: same lengths and ratios, every point mirrored; rear = front
/// rotated 180 degrees about z and moved back by the wheelbase (x -> -x - L on the same side).
#[test]
fn mirror_and_rear_images() {
    let v = vehicle();
    let l = v.data.wheelbase;
    for a in [-0.4, -0.2, 0.0, 0.1, 0.25] {
        let p: Vec<_> = v.corners.iter().map(|c| c.points(a).unwrap()).collect();
        let k: Vec<_> = v.corners.iter().map(|c| c.evaluate(a).unwrap()).collect();
        for (left, right) in [(0, 1), (2, 3)] {
            assert!((k[left].length - k[right].length).abs() < 1e-12);
            assert!((k[left].installation_ratio() - k[right].installation_ratio()).abs() < 1e-12);
            for (pl, pr) in [
                (p[left].wheel_centre, p[right].wheel_centre),
                (p[left].upper_ball_joint, p[right].upper_ball_joint),
                (p[left].tie_rod_outer, p[right].tie_rod_outer),
                (p[left].cylinder_bottom, p[right].cylinder_bottom),
            ] {
                assert!((pl.x - pr.x).abs() < 1e-12 && (pl.y + pr.y).abs() < 1e-12 && (pl.z - pr.z).abs() < 1e-12);
            }
        }
        // rear-left is the front-left mapped by x -> -x - L
        assert!((k[0].length - k[2].length).abs() < 1e-12);
        for (pf, pr) in [
            (p[0].wheel_centre, p[2].wheel_centre),
            (p[0].upper_ball_joint, p[2].upper_ball_joint),
            (p[0].tie_rod_outer, p[2].tie_rod_outer),
        ] {
            assert!((pr.x + pf.x + l).abs() < 1e-12 && (pr.y - pf.y).abs() < 1e-12 && (pr.z - pf.z).abs() < 1e-12);
        }
        // the front steering arm points forward, the rear one backward (appendix A, c08)
        assert!(p[0].tie_rod_outer.x > p[0].wheel_centre.x && p[2].tie_rod_outer.x < p[2].wheel_centre.x);
    }
}

/// The linkage keeps its link lengths over the travel, and closes over 200 mm bump and
/// 280 mm rebound with a cylinder stroke of about 250 mm.
#[test]
fn travel_and_stroke() {
    let v = vehicle();
    let c = &v.corners[0];
    let hp = &c.hardpoints;
    let z0 = wheel_z(c, 0.0);
    let ab = c.angle_for_wheel_height(z0 + 0.20).unwrap();
    let ar = c.angle_for_wheel_height(z0 - 0.28).unwrap();
    let stroke = len(c, ar) - len(c, ab);
    assert!((stroke - 0.25).abs() < 0.02, "stroke {stroke}");
    let p0 = |v: [f64; 3]| nalgebra::Vector3::new(v[0], v[1], v[2]);
    let upright = (p0(hp.upper_ball_joint) - p0(hp.lower_ball_joint)).norm();
    let tie = (p0(hp.tie_rod_outer) - p0(hp.tie_rod_inner)).norm();
    let uarm = (p0(hp.upper_ball_joint) - p0(hp.upper_axis[0])).norm();
    for i in 0..=20 {
        let a = ar + (ab - ar) * i as f64 / 20.0;
        let p = c.points(a).unwrap();
        assert!(((p.upper_ball_joint - p.lower_ball_joint).norm() - upright).abs() < 1e-12);
        assert!(((p.tie_rod_outer - p0(hp.tie_rod_inner)).norm() - tie).abs() < 1e-12);
        assert!(((p.upper_ball_joint - p0(hp.upper_axis[0])).norm() - uarm).abs() < 1e-12);
        let r = c.evaluate(a).unwrap().installation_ratio();
        assert!(r > 0.4 && r < 0.7, "ratio {r} at angle {a}");
    }
}

/// The interpolation table used in the time loop matches the closed form over the whole
/// travel: positions to 1e-9 m, first derivatives to 1e-7, second to 1e-5.
#[test]
fn table_matches_closed_form() {
    let v = vehicle();
    for c in &v.corners {
        let (lo, hi) = c.angle_range();
        println!("tabulated travel {lo:.3}..{hi:.3} rad");
        assert!(lo < -0.5 && hi > 0.4, "travel {lo}..{hi}");
        for i in 0..997 {
            let a = lo + (hi - lo) * (i as f64 + 0.5) / 997.0;
            let e = c.evaluate(a).unwrap();
            let f = c.evaluate_fast(a).unwrap();
            assert!((e.wheel - f.wheel).norm() < 1e-9 && (e.length - f.length).abs() < 1e-9, "at {a}");
            assert!((e.wheel_d - f.wheel_d).norm() < 1e-7 && (e.length_d - f.length_d).abs() < 1e-7, "at {a}");
            assert!((e.wheel_dd - f.wheel_dd).norm() < 1e-5, "at {a}: {:?} vs {:?}", e.wheel_dd, f.wheel_dd);
        }
        assert!(c.evaluate_fast(hi + 0.01).is_err() && c.evaluate_fast(lo - 0.01).is_err());
    }
}
