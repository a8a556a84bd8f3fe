//! The van's corners (issue 7): McPherson struts at the front, double wishbones at the rear,
//! built from the hardpoints of vehicles/van_ambulance/. Installation ratio against finite
//! differences, the strut's loop closure, left/right mirror images, the table against the
//! closed form, and the vehicle file's McPherson axle against one written in code.

mod common;
use hydronet::multibody::vector::Vec3;
use hydronet::multibody::{Corner, Geometry, Hardpoints, Vehicle};
use hydronet::vehicle::load_vehicle;

fn van() -> Vehicle {
    let v = load_vehicle(&common::root().join("vehicles/van_ambulance.yaml")).expect("the van loads");
    Vehicle::new(&v.mechanics()).expect("the van assembles")
}

fn p(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

/// The file's front axle is McPherson, the rear a double wishbone.
#[test]
fn the_van_has_mcpherson_front_and_double_wishbone_rear() {
    let v = van();
    assert_eq!(v.corners[0].geometry(), Geometry::McPherson);
    assert_eq!(v.corners[1].geometry(), Geometry::McPherson);
    assert_eq!(v.corners[2].geometry(), Geometry::DoubleWishbone);
    assert_eq!(v.corners[3].geometry(), Geometry::DoubleWishbone);
}

/// The AD installation ratio -dl/dz_w and the wheel centre's AD derivatives equal central
/// finite differences over the whole travel, at all four corners.
#[test]
fn installation_ratio_matches_finite_difference() {
    let v = van();
    for c in &v.corners {
        let z0 = c.evaluate(0.0).unwrap().wheel.z;
        for travel in [-0.10, -0.05, 0.0, 0.04, 0.09] {
            let a = c.angle_for_wheel_height(z0 + travel).unwrap();
            let k = c.evaluate(a).unwrap();
            let e = 1e-5;
            let (kp, km) = (c.evaluate(a + e).unwrap(), c.evaluate(a - e).unwrap());
            let fd = -(kp.length - km.length) / (kp.wheel.z - km.wheel.z);
            let r = k.installation_ratio();
            assert!((r - fd).abs() < 1e-8, "{:?} travel {travel}: ratio {r} vs fd {fd}", c.geometry());
            assert!(((kp.length - km.length) / (2.0 * e) - k.length_d).abs() < 1e-8);
            assert!((k.wheel_d - (kp.wheel - km.wheel) / (2.0 * e)).norm() < 1e-8);
            assert!((k.wheel_dd - (kp.wheel_d - km.wheel_d) / (2.0 * e)).norm() < 1e-6, "wheel_dd {:?}", k.wheel_dd);
        }
    }
}

/// A McPherson strut's installation ratio is near 1 (the cylinder is at the wheel), the rear
/// double wishbone's near 0.58 (the cylinder on the lower arm); printed for the report.
#[test]
fn installation_ratios_at_design() {
    let v = van();
    let r: Vec<f64> = v.corners.iter().map(|c| c.evaluate(0.0).unwrap().installation_ratio()).collect();
    println!("installation ratios at design: FL {:.4} FR {:.4} RL {:.4} RR {:.4}", r[0], r[1], r[2], r[3]);
    assert!(r[0] > 0.85 && r[0] < 1.0, "front {}", r[0]);
    assert!((r[2] - 0.58).abs() < 0.05, "rear {}", r[2]);
}

/// The McPherson loop closes over the whole travel: the lower arm and tie rod keep their
/// lengths, the top mount stays on the strut axis (a line fixed in the upright through the
/// lower mount), the lower ball joint keeps its offset from that axis and the wheel centre its
/// distances to the ball joint and the lower mount (the upright is rigid); the strut length
/// is the distance from the top mount to the lower mount.
#[test]
fn mcpherson_loop_closure() {
    let v = van();
    let c = &v.corners[0];
    let hp = &c.hardpoints;
    let top = p(hp.cylinder_top);
    let arm = (p(hp.lower_ball_joint) - p(hp.lower_axis[0])).norm();
    let tie = (p(hp.tie_rod_outer) - p(hp.tie_rod_inner)).norm();
    let axis0 = (top - p(hp.cylinder_bottom)).normalize();
    let offset0 = (p(hp.lower_ball_joint) - p(hp.cylinder_bottom)).cross(&axis0).norm();
    let upright = |q: &hydronet::multibody::kinematics::CornerPoints| {
        [
            (q.wheel_centre - q.lower_ball_joint).norm(),
            (q.wheel_centre - q.cylinder_bottom).norm(),
            (q.tie_rod_outer - q.lower_ball_joint).norm(),
            (q.tie_rod_outer - q.cylinder_bottom).norm(),
            (q.cylinder_bottom - q.lower_ball_joint).norm(),
        ]
    };
    let u0 = upright(&c.points(0.0).unwrap());
    let (lo, hi) = c.angle_range();
    println!(
        "McPherson tabulated travel {lo:.3}..{hi:.3} rad, offset of the ball joint from the strut axis {:.1} mm",
        offset0 * 1e3
    );
    assert!(lo < -0.3 && hi > 0.3, "travel {lo}..{hi}");
    for i in 0..=20 {
        let a = 0.9 * (lo + (hi - lo) * i as f64 / 20.0);
        let q = c.points(a).unwrap();
        assert!(((q.lower_ball_joint - p(hp.lower_axis[0])).norm() - arm).abs() < 1e-12);
        assert!(((q.tie_rod_outer - p(hp.tie_rod_inner)).norm() - tie).abs() < 1e-12, "tie rod at {a}");
        assert!((q.upper_ball_joint - top).norm() < 1e-15, "the top mount is fixed on the body");
        // the strut axis through the lower mount along (top - lower mount): the ball joint's
        // offset from it is the design offset, and the upright is rigid
        let axis = (top - q.cylinder_bottom).normalize();
        let offset = (q.lower_ball_joint - q.cylinder_bottom).cross(&axis).norm();
        assert!((offset - offset0).abs() < 1e-12, "offset {offset} at {a}");
        for (x, y) in upright(&q).iter().zip(&u0) {
            assert!((x - y).abs() < 1e-12, "upright distance {x} vs {y} at {a}");
        }
        let k = c.evaluate(a).unwrap();
        assert!((k.length - (top - q.cylinder_bottom).norm()).abs() < 1e-12);
        // the upright carries the axis: the angle between the axis and the upright's
        // ball-joint-to-lower-mount chord is the design one
        let chord = (q.cylinder_bottom - q.lower_ball_joint).normalize();
        let chord0 = (p(hp.cylinder_bottom) - p(hp.lower_ball_joint)).normalize();
        assert!((chord.dot(&axis) - chord0.dot(&axis0)).abs() < 1e-12);
        assert!((q.wheel_centre - k.wheel).norm() < 1e-15);
    }
    // bump shortens the strut about as much as the wheel rises (ratio near 1)
    let z0 = c.evaluate(0.0).unwrap().wheel.z;
    let ab = c.angle_for_wheel_height(z0 + 0.08).unwrap();
    let dl = c.evaluate(0.0).unwrap().length - c.evaluate(ab).unwrap().length;
    assert!(dl > 0.07 && dl < 0.08, "80 mm bump shortens the strut by {dl} m");
}

/// Right = left mirrored in y (lengths, ratios, points), for the McPherson and the wishbone axle.
#[test]
fn left_and_right_are_mirror_images() {
    let v = van();
    for a in [-0.3, -0.1, 0.0, 0.1, 0.2] {
        for (l, r) in [(0, 1), (2, 3)] {
            let (kl, kr) = (v.corners[l].evaluate(a).unwrap(), v.corners[r].evaluate(a).unwrap());
            assert!((kl.length - kr.length).abs() < 1e-12);
            assert!((kl.installation_ratio() - kr.installation_ratio()).abs() < 1e-12);
            let (pl, pr) = (v.corners[l].points(a).unwrap(), v.corners[r].points(a).unwrap());
            for (x, y) in [
                (pl.wheel_centre, pr.wheel_centre),
                (pl.tie_rod_outer, pr.tie_rod_outer),
                (pl.cylinder_bottom, pr.cylinder_bottom),
            ] {
                assert!((x.x - y.x).abs() < 1e-12 && (x.y + y.y).abs() < 1e-12 && (x.z - y.z).abs() < 1e-12);
            }
        }
    }
}

/// The time loop's table matches the McPherson closed form over the whole travel.
#[test]
fn table_matches_closed_form() {
    let v = van();
    let c = &v.corners[0];
    let (lo, hi) = c.angle_range();
    for i in 0..499 {
        let a = lo + (hi - lo) * (i as f64 + 0.5) / 499.0;
        let (e, f) = (c.evaluate(a).unwrap(), c.evaluate_fast(a).unwrap());
        assert!((e.wheel - f.wheel).norm() < 1e-9 && (e.length - f.length).abs() < 1e-9, "at {a}");
        assert!((e.wheel_d - f.wheel_d).norm() < 1e-7 && (e.length_d - f.length_d).abs() < 1e-7, "at {a}");
        assert!((e.wheel_dd - f.wheel_dd).norm() < 1e-5, "at {a}");
    }
}

/// The file's McPherson axle is the one written here in code (the loader maps `strut_top` /
/// `strut_bottom` to the cylinder's ends), and bad McPherson data is an error, not a panic.
#[test]
fn file_axle_equals_code_and_bad_data_is_refused() {
    let v = van();
    let hp = Hardpoints {
        geometry: Geometry::McPherson,
        lower_axis: [[0.20, 0.38, 0.22], [-0.15, 0.40, 0.23]],
        lower_ball_joint: [0.0, 0.78, 0.20],
        upper_axis: [[-0.02, 0.62, 0.90]; 2],
        upper_ball_joint: [-0.02, 0.62, 0.90],
        tie_rod_inner: [-0.16, 0.36, 0.29],
        tie_rod_outer: [-0.14, 0.74, 0.27],
        wheel_centre: [0.0, 0.86, 0.32],
        cylinder_top: [-0.02, 0.62, 0.90],
        cylinder_bottom: [0.0, 0.70, 0.42],
    };
    assert_eq!(v.data.front.hardpoints, hp);
    let c = Corner::new(&hp).unwrap();
    assert!((c.evaluate(0.3).unwrap().length - v.corners[0].evaluate(0.3).unwrap().length).abs() < 1e-15);
    // the lower ball joint on the strut axis: the frame is undefined
    let mut bad = hp.clone();
    let e0 = p(bad.cylinder_top) - p(bad.cylinder_bottom);
    let on_axis = p(bad.cylinder_bottom) - e0 * (0.22 / e0.z);
    bad.lower_ball_joint = [on_axis.x, on_axis.y, on_axis.z];
    assert!(Corner::new(&bad).unwrap_err().0.contains("strut axis"));
    let mut bad = hp.clone();
    bad.cylinder_bottom = bad.cylinder_top;
    assert!(Corner::new(&bad).is_err());
    let mut bad = hp;
    bad.tie_rod_outer[2] = f64::NAN;
    assert!(Corner::new(&bad).is_err());
}
