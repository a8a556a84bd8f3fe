//! ROS2 step control on the independent dyno strut (issue 13's speed target): one
//! simulation of `networks/dyno_strut.yaml` with its piston chamber compliant, driven by an
//! independent recording, error-controlled and then replayed on its own steps; prints the
//! effort (solves, steps, rejected steps) and the largest difference of the replay.
//!
//! `cargo run --release --example ros2_probe -- [BULK_MODULUS_GPA] [THERMAL_TAU_S] [PRESSURE_TOL_BAR]`
//! (a thermal time constant of 0: none); `PROBE_JSTEPS=N`: the Jacobian kept for N steps
//! (`SimOptions::jacobian_steps`); `PROBE_REFERENCE=1`: also the pressures' error against RK4
//! at 10 us (a few seconds).
use hydronet::model::load_circuit;
use hydronet::recording::Recording;
use hydronet::sim::{drive_from_recording, simulate, SimOptions};
use std::path::Path;
use std::sync::Arc;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let beta: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1.5);
    let tau: Option<f64> = a.get(2).and_then(|s| s.parse().ok()).filter(|t: &f64| *t > 0.0);
    let tol: f64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.2);
    let text = std::fs::read_to_string("networks/dyno_strut.yaml").unwrap();
    let mut text = text.replace(
        "piston: { kind: chamber, oil_volume: 0.6 L }",
        &format!("piston: {{ kind: chamber, compliance: {{ volume: 0.6 L, bulk_modulus: {beta} GPa }} }}"),
    );
    if let Some(t) = tau {
        text = text.replace("pressure: 100 bar ", &format!("pressure: 100 bar\n    thermal_time_constant: {t} s\n   "));
    }
    let dir = std::env::temp_dir().join("ros2_probe");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("strut.yaml");
    std::fs::write(&p, text).unwrap();
    let c = load_circuit(&p).unwrap_or_else(|r| panic!("{r}"));
    let rec = Recording::read(Path::new("recordings/independent/strut_compliance_0.6GPa.csv")).unwrap();
    let (drive, _) = drive_from_recording(&c, &rec).unwrap();
    let js: usize = std::env::var("PROBE_JSTEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let opts = SimOptions { pressure_tol: tol * 1e5, jacobian_steps: js, ..Default::default() };
    let t = std::time::Instant::now();
    let r = simulate(&c, &drive, &rec.time, opts.clone(), None).unwrap();
    let el = t.elapsed().as_secs_f64();
    println!(
        "beta {beta} GPa, tau {tau:?}, tol {tol} bar: {:?} {} solves, {} steps over {} intervals, {} rejected, {} retries, {:.3} s",
        r.method,
        r.solves,
        r.steps,
        r.intervals.counts.len(),
        r.rejected,
        r.retries,
        el
    );
    let t = std::time::Instant::now();
    let rr = simulate(&c, &drive, &rec.time, SimOptions { replay: Some(Arc::new(r.intervals.clone())), ..opts }, None)
        .unwrap();
    let el = t.elapsed().as_secs_f64();
    let d = r
        .recording
        .channels
        .iter()
        .zip(&rr.recording.channels)
        .filter(|(x, _)| x.name.ends_with(".p"))
        .map(|(x, y)| x.values.iter().zip(&y.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    println!("replay: {} solves, {:.3} s, largest pressure difference {:.3e} Pa", rr.solves, el, d);
    if std::env::var_os("PROBE_REFERENCE").is_some() {
        // the reference: RK4 at 10 us (the chamber's RC constants are 0.1-1.5 ms)
        let rf = simulate(
            &c,
            &drive,
            &rec.time,
            SimOptions {
                method: hydronet::sim::Method::Rk4,
                auto_implicit: false,
                max_step: Some(1e-5),
                ..Default::default()
            },
            None,
        )
        .unwrap();
        for name in ["piston.p", "rod.p", "accumulator.p"] {
            let (a, b) = (&r.recording.channel(name).unwrap().values, &rf.recording.channel(name).unwrap().values);
            let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            let rms = (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
            println!("{name}: ROS2 against RK4 at 10 us: max {:.3} bar, rms {:.4} bar", e / 1e5, rms / 1e5);
        }
    }
}
