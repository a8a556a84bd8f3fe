use hydronet::road::Flat;
use hydronet::vehicle::run::{prepare, run, RunOptions};
fn main() {
    let v = hydronet::vehicle::load_vehicle(std::path::Path::new("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let m = prepare(v, &Flat).unwrap();
    println!("static residual {:e}", m.statics.residual);
    let t = std::time::Instant::now();
    let r = run(&m, &Flat, &RunOptions { duration: 1.0, ..RunOptions::default() }, &mut |_| {}).unwrap();
    println!("{:?} steps {} retries {} solves {}", t.elapsed(), r.steps, r.retries, r.solves);
    let x = &r.recording.channel("FL.x").unwrap().values;
    for k in (0..x.len()).step_by(50) { print!("{:.2e} ", x[k]); } println!();
    let z = &r.recording.channel("chassis.z").unwrap().values; for k in (0..z.len()).step_by(50) { print!("{:.2e} ", z[k]-z[0]); } println!();
    let p = &r.recording.channel("FL.accumulator.p").unwrap().values; for k in (0..p.len()).step_by(50) { print!("{:.4e} ", p[k]-p[0]); } println!();
}
