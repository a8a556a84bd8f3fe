//! Step-size study of the full-vehicle ramp run: accuracy of the cylinder displacement
//! against a fine reference, and the cost.
use hydronet::vehicle::run::{prepare, run, RunOptions};
fn main() {
    let v = hydronet::vehicle::load_vehicle(std::path::Path::new("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let road = hydronet::road::load_road(std::path::Path::new("roads/ramp.yaml")).unwrap();
    let m = prepare(v, road.as_ref()).unwrap();
    let go = |h: f64| {
        let t = std::time::Instant::now();
        let r = run(
            &m,
            road.as_ref(),
            &RunOptions { duration: 3.0, step: h, output_interval: 4e-3, ..RunOptions::default() },
            &mut |_| {},
        )
        .unwrap();
        (r, t.elapsed())
    };
    let (reference, _) = go(2.5e-4);
    for h in [1e-3, 2e-3, 4e-3] {
        let (r, el) = go(h);
        let mut worst = 0.0f64;
        for c in ["FL.x", "RL.x", "FL.accumulator.p"] {
            let a = &r.recording.channel(c).unwrap().values;
            let b = &reference.recording.channel(c).unwrap().values;
            let scale = if c.ends_with(".p") { 1e5 } else { 1e-3 };
            worst = worst.max(a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max));
        }
        println!("h {h:e}: {el:?}, {} solves, {} retries, worst error {worst:.3} (mm or bar)", r.solves, r.retries);
    }
}
