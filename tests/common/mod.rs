//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod alloc;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A fresh directory under the system temp dir for one test. Several test modules share a
/// process (tests/physics.rs and the other crates each include many files, each with its own
/// copy of this module and its counter), so the directory is claimed with `create_dir`, which
/// fails if it exists: two tests never get the same one.
pub fn temp_dir(tag: &str) -> PathBuf {
    let base = std::env::temp_dir();
    loop {
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let d = base.join(format!("hydronet-test-{}-{tag}-{n}", std::process::id()));
        match std::fs::create_dir(&d) {
            Ok(()) => return d,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => panic!("cannot create {}: {e}", d.display()),
        }
    }
}

/// Write `text` to `dir/name` and return the path.
pub fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The project root (for shipped networks and components).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fit's cost (weighted estimation RSS, sensors eliminated) with `name = value`, on the
/// step sequence of the model at `name = anchor` in a fit of `name` (`None`: the plain
/// simulation).
pub fn fit_cost(
    model: &dyn hydronet::diagnose::model::Model,
    data: &hydronet::diagnose::calibrate::Data,
    name: &str,
    value: f64,
    anchor: Option<f64>,
) -> f64 {
    use hydronet::diagnose::model::Setting;
    let s = vec![Setting::num(name, value)];
    let sim = match anchor {
        Some(a) => model.simulate_fit(&s, &[Setting::num(name, a)], &[name.to_string()], &data.est_input).unwrap(),
        None => model.simulate(&s, &data.est_input).unwrap(),
    };
    let mut r = Vec::new();
    data.residual_est(&sim, &mut r).unwrap();
    r.iter().map(|v| v * v).sum()
}

/// A deterministic standard normal sequence (sums of 12 uniforms of an LCG from `seed`).
pub fn normal_sequence(n: usize, seed: u64) -> Vec<f64> {
    let mut x: u64 = seed;
    (0..n)
        .map(|_| {
            let mut s = 0.0;
            for _ in 0..12 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                s += (x >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        })
        .collect()
}
