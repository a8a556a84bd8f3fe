//! Road breakpoints and slopes (issue 5, the adaptive integrator's stops): where each road's
//! height or slope jumps, and analytic slopes that never difference across a jump.

use hydronet::road::iso8608::Iso8608Spec;
use hydronet::road::{Blocks, Iso8608, Profile, Ramp, Road, RoadClass};

fn all(road: &dyn Road, x0: f64, x1: f64, y: f64) -> Vec<f64> {
    let mut v = Vec::new();
    road.breakpoints(x0, x1, y, &mut v);
    v
}

#[test]
fn ramp_breakpoints_are_foot_crest_and_end_of_fall() {
    let r = Ramp::default();
    assert_eq!(all(&r, 0.0, 200.0, 0.5), vec![30.0, 36.0]);
    assert_eq!(r.next_breakpoint(30.0, 0.0), Some(36.0), "strictly after x");
    assert_eq!(r.next_breakpoint(36.0, 0.0), None);
    let f = Ramp { fall: 2.0, ..Ramp::default() };
    assert_eq!(all(&f, 0.0, 200.0, -0.5), vec![30.0, 36.0, 38.0]);
    // the slope is the piece's: rising to 2H/L at the crest, 0 beyond the drop
    assert!((r.gradient(36.0 - 1e-9, 0.0).0 - 2.0 * 0.25 / 6.0).abs() < 1e-6);
    assert_eq!(r.gradient(36.0 + 1e-9, 0.0).0, 0.0);
    assert!((f.gradient(37.0, 0.0).0 + 0.25 / 2.0).abs() < 1e-12);
    // and equals a difference of the heights inside a piece
    for x in [31.0, 33.3, 35.9] {
        let d = 1e-6;
        let fd = (r.height(x + d, 0.0) - r.height(x - d, 0.0)) / (2.0 * d);
        assert!((r.gradient(x, 0.0).0 - fd).abs() < 1e-8, "x = {x}");
    }
    let wedge = Ramp { exponent: 1.5, ..Ramp::default() };
    let x = 34.0;
    let fd = (wedge.height(x + 1e-6, 0.0) - wedge.height(x - 1e-6, 0.0)) / 2e-6;
    assert!((wedge.gradient(x, 0.0).0 - fd).abs() < 1e-8);
}

#[test]
fn block_faces_per_track() {
    let b = Blocks::default();
    // left track: blocks [10, 11], [20, 21], ...; right: [15, 16], ...
    assert_eq!(all(&b, 0.0, 25.0, 1.05), vec![10.0, 11.0, 20.0, 21.0]);
    assert_eq!(all(&b, 0.0, 25.0, -1.05), vec![15.0, 16.0, 25.0], "(x0, x1] includes x1");
    assert_eq!(b.next_breakpoint(10.5, 1.05), Some(11.0));
    assert_eq!(b.next_breakpoint(11.0, 1.05), Some(20.0));
    // the last block ends the list; off the blocks' width there are none
    let n = b.count(true);
    let last = b.block_start(true, n - 1).unwrap();
    assert_eq!(b.next_breakpoint(last + 0.5, 1.05), Some(last + 1.0));
    assert_eq!(b.next_breakpoint(last + 1.0, 1.05), None);
    assert_eq!(b.next_breakpoint(0.0, 5.0), None);
    // every face is where the height jumps, and nowhere else
    for w in all(&b, 0.0, 60.0, 1.05).windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        assert_eq!(b.height(w[0] + 1e-9, 1.05), b.height(mid, 1.05));
        assert_eq!(b.height(w[1] - 1e-9, 1.05), b.height(mid, 1.05));
    }
    assert_eq!(b.gradient(10.5, 1.05), (0.0, 0.0));
}

#[test]
fn profile_nodes_are_breakpoints_and_slopes_are_the_segments() {
    let p = Profile::new(vec![0.0, 1.0, 3.0, 4.0], vec![0.0, 0.1, 0.1, -0.1], vec![0.0, 0.0, 0.2, 0.2]).unwrap();
    assert_eq!(all(&p, -1.0, 10.0, 1.0), vec![0.0, 1.0, 3.0, 4.0]);
    assert_eq!(p.next_breakpoint(1.0, 0.0), Some(3.0));
    assert_eq!(p.next_breakpoint(4.0, 0.0), None);
    assert!((p.gradient(0.5, 1.0).0 - 0.1).abs() < 1e-12);
    assert!((p.gradient(3.5, 1.0).0 + 0.2).abs() < 1e-12);
    assert!((p.gradient(2.0, -1.0).0 - 0.1).abs() < 1e-12);
    assert_eq!(p.gradient(5.0, 1.0), (0.0, 0.0));
    assert_eq!(p.gradient(-1.0, 1.0), (0.0, 0.0));
}

#[test]
fn iso_road_slopes_match_its_interpolation() {
    let r = Iso8608::new(Iso8608Spec::class(RoadClass::parse("C").unwrap(), 3)).unwrap();
    assert_eq!(r.next_breakpoint(10.0, 1.0), None, "no breakpoints reported (module doc)");
    for x in [10.013, 57.31, 123.456] {
        for y in [1.05, -1.05] {
            let d = 1e-7;
            let fd = (r.height(x + d, y) - r.height(x - d, y)) / (2.0 * d);
            assert!(
                (r.gradient(x, y).0 - fd).abs() < 1e-6 * fd.abs().max(1e-3),
                "x {x} y {y}: {} vs {fd}",
                r.gradient(x, y).0
            );
        }
    }
}
