use hydronet::network::tabulated::TableOptions;
use hydronet::road::load_road;
use hydronet::sim::SimOptions;
use hydronet::vehicle::load_vehicle;
use hydronet::vehicle::run::{prepare, run, RunOptions};
use std::path::Path;
fn main() {
    let v = load_vehicle(Path::new("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let road = load_road(Path::new("roads/ramp.yaml")).unwrap();
    let m = prepare(v, road.as_ref()).unwrap();
    let mut base = None;
    for tables in [false, true, true, true] {
        let o = RunOptions { sim: SimOptions { tables: tables.then(TableOptions::default), ..Default::default() }, ..Default::default() };
        let t = std::time::Instant::now();
        let r = run(&m, road.as_ref(), &o, &mut |_| {}).unwrap();
        let el = t.elapsed();
        let rec = r.recording;
        if let Some(b) = &base {
            let b: &hydronet::recording::Recording = b;
            let mut worst = (0.0, String::new());
            for ch in &rec.channels {
                let o = b.channel(&ch.name).unwrap();
                let s = o.values.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-12);
                let e = ch.values.iter().zip(&o.values).map(|(a, c)| (a - c).abs()).fold(0.0, f64::max) / s;
                if e > worst.0 && s > 1e-6 { worst = (e, ch.name.clone()); }
            }
            println!("tables: {el:?}, solves {}, worst relative difference {:.4}% at {}", r.solves, 100.0 * worst.0, worst.1);
        } else {
            println!("newton: {el:?}, solves {}", r.solves);
            base = Some(rec);
        }
    }
}
