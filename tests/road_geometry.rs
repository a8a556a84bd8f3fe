//! Road geometry against closed forms: the thesis's ramp (section 5), the blocked road
//! (section 6.8) and the CSV profile road.

use hydronet::road::{Blocks, Profile, Ramp, Road};

#[test]
fn ramp_height_and_slope_follow_the_parabola() {
    let r = Ramp::default();
    assert_eq!((r.start, r.length, r.height), (30.0, 6.0, 0.25));
    // flat before the foot
    assert_eq!(r.height(0.0, 0.0), 0.0);
    assert_eq!(r.height(29.999, 1.0), 0.0);
    assert_eq!(r.slope(29.0), 0.0);
    // h = H (s/L)^2 at known points: a quarter of the way up is 1/16 of the height
    for (s, h) in [(0.0, 0.0), (1.5, 0.25 / 16.0), (3.0, 0.0625), (4.5, 0.25 * 0.5625), (6.0, 0.25)] {
        assert!((r.height(30.0 + s, 0.3) - h).abs() < 1e-15, "s = {s}: {} vs {h}", r.height(30.0 + s, 0.3));
    }
    // progressive: the slope grows linearly from 0 at the foot to 2 H / L at the crest
    assert_eq!(r.slope(30.0), 0.0);
    assert!((r.slope(33.0) - 0.25 / 6.0).abs() < 1e-15);
    assert!((r.slope(36.0) - 2.0 * 0.25 / 6.0).abs() < 1e-15);
    // the slope is the derivative of the height (central difference)
    for s in [0.7, 2.0, 3.3, 5.1] {
        let x = 30.0 + s;
        let fd = (r.height(x + 1e-6, 0.0) - r.height(x - 1e-6, 0.0)) / 2e-6;
        assert!((fd - r.slope(x)).abs() < 1e-8, "s = {s}: {fd} vs {}", r.slope(x));
    }
    // the same across the whole width: both wheel tracks meet it at once
    for y in [-1.05, 0.0, 1.05, 3.0] {
        assert_eq!(r.height(33.0, y), 0.0625);
    }
}

#[test]
fn ramp_crest_is_25_cm_then_drops_to_the_road() {
    let r = Ramp::default();
    assert_eq!(r.crest(), 36.0);
    assert_eq!(r.height(36.0, 0.0), 0.25, "crest at 25 cm");
    // vertical drop: straight after the crest the road is back at 0
    assert_eq!(r.height(36.0 + 1e-9, 0.0), 0.0);
    assert_eq!(r.height(50.0, -1.0), 0.0);
    assert_eq!(r.slope(40.0), 0.0);
    assert_eq!(r.length(), 136.0);
    // the crest is the highest point of the road
    let max = (0..13_600).map(|i| r.height(i as f64 * 0.01, 0.0)).fold(0.0, f64::max);
    assert_eq!(max, 0.25);
    // with a descent: a straight fall over `fall`
    let f = Ramp { fall: 2.0, ..Ramp::default() };
    assert!((f.height(37.0, 0.0) - 0.125).abs() < 1e-15);
    assert!((f.slope(37.0) + 0.125).abs() < 1e-15);
    assert_eq!(f.height(38.0, 0.0), 0.0);
}

#[test]
fn blocks_are_one_metre_ten_cm_every_ten_metres_alternating() {
    let b = Blocks::default();
    let (left, right) = (1.05, -1.05); // the wheel tracks of a 2.10 m track
    assert_eq!(b.count(true), 19);
    assert_eq!(b.count(false), 19);
    // left blocks at 10, 20, ..., 190 m; right ones halfway between
    for i in 0..19 {
        let l = b.block_start(true, i).unwrap();
        let r = b.block_start(false, i).unwrap();
        assert!((l - (10.0 + 10.0 * i as f64)).abs() < 1e-12);
        assert!((r - l - 5.0).abs() < 1e-12);
    }
    assert_eq!(b.block_start(true, 19), None);
    // scan the road in 1 cm steps and find the rising edges of each track
    let edges = |y: f64| -> Vec<f64> {
        let mut out = Vec::new();
        let mut prev = 0.0;
        for i in 0..=20_500 {
            let x = i as f64 * 0.01;
            let h = b.height(x, y);
            assert!(h == 0.0 || h == 0.10, "a block is 10 cm high, found {h} at x = {x}");
            if h > prev {
                out.push(x);
            }
            prev = h;
        }
        out
    };
    let el = edges(left);
    let er = edges(right);
    assert_eq!(el.len(), 19);
    assert_eq!(er.len(), 19);
    for w in el.windows(2).chain(er.windows(2)) {
        assert!((w[1] - w[0] - 10.0).abs() < 0.011, "spacing {}", w[1] - w[0]);
    }
    // alternating: every right block lies between two left ones
    for (i, r) in er.iter().enumerate() {
        assert!(*r > el[i] && (i + 1 >= el.len() || *r < el[i + 1]));
    }
    // 1 m long: up at 10.00, still up at 10.99, down at 11.00
    assert_eq!(b.height(10.0, left), 0.10);
    assert_eq!(b.height(10.99, left), 0.10);
    assert_eq!(b.height(11.0, left), 0.0);
    // a left block is not in the right track and vice versa
    assert_eq!(b.height(10.5, right), 0.0);
    assert_eq!(b.height(15.5, left), 0.0);
    assert_eq!(b.height(15.5, right), 0.10);
    // nothing beyond the 200 m road, nothing outside the tracks
    assert_eq!(b.height(200.5, left), 0.0);
    assert_eq!(b.height(10.5, 2.5), 0.0);
}

#[test]
fn profile_interpolates_linearly_and_is_flat_beyond_the_ends() {
    // uneven spacing (bisection) and even spacing (direct lookup) give the same answers
    let uneven = Profile::new(vec![0.0, 1.0, 3.0, 4.0], vec![0.0, 0.1, -0.1, 0.0], vec![0.0, 0.0, 0.2, 0.2]).unwrap();
    let even =
        Profile::new(vec![0.0, 1.0, 2.0, 3.0, 4.0], vec![0.0, 0.1, 0.0, -0.1, 0.0], vec![0.0, 0.0, 0.1, 0.2, 0.2])
            .unwrap();
    for p in [&uneven, &even] {
        assert!((p.height(0.5, 1.0) - 0.05).abs() < 1e-15);
        assert!((p.height(2.0, 1.0) - 0.0).abs() < 1e-15);
        assert!((p.height(2.5, 1.0) + 0.05).abs() < 1e-15);
        assert!((p.height(2.5, -1.0) - 0.15).abs() < 1e-15);
        assert_eq!(p.height(-5.0, 1.0), 0.0);
        assert_eq!(p.height(10.0, -1.0), 0.2);
        assert_eq!(p.length(), 4.0);
    }
    // y >= 0 is the left track, y < 0 the right one
    assert_eq!(uneven.height(3.0, 0.0), -0.1);
    assert_eq!(uneven.height(3.0, -1e-9), 0.2);
    // bad samples are errors, not panics
    assert!(Profile::new(vec![0.0], vec![0.0], vec![0.0]).is_err());
    assert!(Profile::new(vec![0.0, 0.0], vec![0.0; 2], vec![0.0; 2]).is_err());
    assert!(Profile::new(vec![0.0, 1.0], vec![0.0, f64::NAN], vec![0.0; 2]).is_err());
    assert!(Profile::new(vec![0.0, 1.0], vec![0.0], vec![0.0; 2]).is_err());
}

#[test]
fn no_road_panics_or_returns_nan_on_odd_points() {
    let roads: Vec<Box<dyn Road>> = vec![
        Box::new(Ramp::default()),
        Box::new(Blocks::default()),
        Box::new(Profile::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![1.0, 0.0]).unwrap()),
    ];
    for r in &roads {
        for x in [f64::NEG_INFINITY, -1e300, -1.0, 0.0, 1e300, f64::INFINITY] {
            for y in [-1e300, -1.0, 0.0, 1.0, 1e300] {
                assert!(r.height(x, y).is_finite(), "h({x}, {y})");
            }
        }
        // NaN in, no panic (the value itself is unspecified)
        let _ = r.height(f64::NAN, f64::NAN);
    }
}
