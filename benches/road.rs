//! Cost of `Road::height` (called for every tyre at every integrator stage: 16 times per
//! step for four wheels and RK4) for each road kind, through `dyn Road` as the multibody
//! model calls it, on a sweep of points along both tracks.
//!
//! `cargo bench --bench road`; each figure is for 1000 calls.

use criterion::{criterion_group, criterion_main, Criterion};
use hydronet::road::iso8608::Iso8608Spec;
use hydronet::road::{load_road, Blocks, Iso8608, Profile, Ramp, Road, RoadClass};
use std::hint::black_box;
use std::path::Path;

fn roads() -> Vec<(&'static str, Box<dyn Road>)> {
    // an unevenly spaced profile (bisection) of 2001 points
    let x: Vec<f64> = (0..2001).map(|i| i as f64 * 0.1 + 0.01 * ((i * 7) % 5) as f64).collect();
    let z: Vec<f64> = x.iter().map(|v| 0.01 * v.sin()).collect();
    vec![
        ("ramp", Box::new(Ramp::default())),
        ("blocks", Box::new(Blocks::default())),
        ("iso8608_c", Box::new(Iso8608::new(Iso8608Spec::class(RoadClass::C, 1)).unwrap())),
        ("profile_example_csv_20_rows", load_road(Path::new("roads/profile.yaml")).unwrap()),
        ("profile_uneven_2001", Box::new(Profile::new(x, z.clone(), z).unwrap())),
    ]
}

fn height(c: &mut Criterion) {
    let mut g = c.benchmark_group("road_height_1000_calls");
    // points spread over the road, alternating tracks, in driving order (as a simulation
    // queries them)
    let pts: Vec<(f64, f64)> =
        (0..1000).map(|i| (0.137 * i as f64 + 25.0, if i % 2 == 0 { 1.05 } else { -1.05 })).collect();
    for (name, road) in roads() {
        let road: &dyn Road = road.as_ref();
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut s = 0.0;
                for &(x, y) in &pts {
                    s += road.height(black_box(x), black_box(y));
                }
                s
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("road_construct");
    g.sample_size(20);
    g.bench_function("iso8608_c_200m", |b| {
        b.iter(|| Iso8608::new(Iso8608Spec::class(RoadClass::C, black_box(1))).unwrap().length())
    });
    g.finish();
}

criterion_group!(benches, height);
criterion_main!(benches);
