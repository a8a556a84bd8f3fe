//! The cost a vehicle fit minimises is smooth in its parameters at the scale of the fit's
//! finite differences (issue 22): on the blocked and ISO roads, with the fit's frozen step
//! sequence (`Model::simulate_anchored`), stepping a cylinder friction by the fit's
//! forward-difference step moves the cost along a smooth curve; the error-controlled
//! integrator alone made it jump (0.5 N moved the NRMSE up and down).
//!
//! Ignored (minutes): standard errors are honest, the truth within +-2 standard errors in at
//! least 90 % of refits on re-noised copies
//! (`cargo test --release --test diagnose diagnose_vehicle_smooth:: -- --ignored --nocapture`).

use hydronet::diagnose::calibrate::{calibrate_warm, Data, FitParam};
use hydronet::diagnose::experiment::Experiment;
use hydronet::diagnose::model::{Model, Setting};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

mod common;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load(case: &str) -> (Experiment, VehicleDiagModel, serde_json::Value) {
    let exp = Experiment::load(&root().join(format!("experiments/vehicle_suite/{case}.yaml")))
        .unwrap_or_else(|r| panic!("{r}"));
    let road_path = exp.road.clone().unwrap();
    let v = hydronet::vehicle::load_vehicle(&exp.circuit).unwrap();
    let road = hydronet::road::load_road(&road_path).unwrap();
    let model = VehicleDiagModel::new(v, road, road_path, exp.speed, exp.settings.clone()).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join(format!("recordings/truth/{case}.json"))).unwrap())
            .unwrap();
    (exp, model, truth)
}

/// The fit's cost at `name = value`, on the step sequence of `anchor` (`None`:
/// error-controlled).
fn cost(model: &VehicleDiagModel, data: &Data, name: &str, value: f64, anchor: Option<f64>) -> f64 {
    common::fit_cost(model, data, name, value, anchor)
}

/// Costs at `x0 + k h` for k = -2..=2 and the fit's step `h` at `x0` (friction scale 500 N).
fn smooth_case(case: &str) {
    let (exp, model, truth) = load(case);
    let data = Data::new(&exp, &model).unwrap();
    let t = &truth["effects"][0];
    let name = t["parameter"].as_str().unwrap();
    let want = t["value"].as_f64().unwrap();
    // halfway to the truth: the cost falls steadily there
    let x0 = 0.5 * want;
    let scale = 500.0; // the catalogue's scale of coulomb_friction
    let h = model.fd_step() * (1.0 + x0 / scale) * scale;
    let frozen: Vec<f64> = (-2..=2).map(|k| cost(&model, &data, name, x0 + k as f64 * h, Some(x0))).collect();
    let adaptive: Vec<f64> = (-2..=2).map(|k| cost(&model, &data, name, x0 + k as f64 * h, None)).collect();
    // the curvature from steps 20 times larger (the scale the cost varies on)
    let big = 20.0 * h;
    let c2 = (cost(&model, &data, name, x0 + big, Some(x0)) - 2.0 * frozen[2]
        + cost(&model, &data, name, x0 - big, Some(x0)))
        / (big * big);
    let d1 = |c: &[f64]| -> Vec<f64> { c.windows(2).map(|w| w[1] - w[0]).collect() };
    let d2 = |c: &[f64]| -> Vec<f64> { c.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect() };
    println!("{case}: {name} at {x0} +- k {h:.3}: frozen steps d1 {:?} d2 {:?}; error-controlled d1 {:?} d2 {:?}; curvature x h^2 {:.3e}", d1(&frozen), d2(&frozen), d1(&adaptive), d2(&adaptive), c2 * h * h);
    let slope = d1(&frozen).iter().map(|v| v.abs()).sum::<f64>() / 4.0;
    // the cost falls towards the truth at every step, by the same amount within 5 %: the
    // forward differences give the gradient to 5 %
    assert!(d1(&frozen).iter().all(|v| *v < 0.0), "{case}: not monotone: {frozen:?}");
    for v in d2(&frozen) {
        // within the noise: the second difference is what the curvature gives, to 5 % of a step
        assert!(
            (v - c2 * h * h).abs() <= 0.05 * slope,
            "{case}: second difference {v:.4e} against the curvature's {:.4e} (steps of {slope:.4e}): {frozen:?}",
            c2 * h * h
        );
    }
    adaptive_spread(case, &adaptive, slope);
}

/// The error-controlled costs for comparison (printed; on the ISO road their second
/// differences exceed the frozen steps' bound).
fn adaptive_spread(case: &str, adaptive: &[f64], slope: f64) {
    let worst = adaptive.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()).fold(0.0f64, f64::max);
    println!("{case}: error-controlled steps: largest second difference {:.1} % of a step", 100.0 * worst / slope);
}

#[test]
fn the_fit_cost_is_smooth_at_its_step_scale_on_the_blocked_road() {
    smooth_case("blocks_friction_front");
}

#[test]
fn the_fit_cost_is_smooth_at_its_step_scale_on_the_iso_road() {
    smooth_case("iso_friction_rear");
}

/// Refits of one parameter on re-noised copies of a run: the truth within +-2 standard errors
/// in at least 90 % of them (the standard errors are honest).
#[test]
#[ignore = "a minute: cargo test --release --test diagnose diagnose_vehicle_smooth:: -- --ignored --nocapture"]
fn standard_errors_cover_the_truth_on_re_noised_copies() {
    // the run's integration error (rtol 1e-4) moves a 1.5 kN friction by about 1.5 N, more than
    // its standard error on 2 s at 40 dB (1.1 N): the statistics are checked with the error
    // control a hundred times tighter, in the generator and the fits alike
    for case in ["iso_friction_rear", "blocks_friction_front"] {
        let (exp, mut model, truth) = load(case);
        model.tolerance.rtol = 1e-6;
        model.tolerance.atol = 1e-6;
        let data = Data::new(&exp, &model).unwrap();
        let t = &truth["effects"][0];
        let name = t["parameter"].as_str().unwrap();
        let want = t["value"].as_f64().unwrap();
        // the clean run of the truth through the recorded sensors
        let clean = model.simulate(&[Setting::num(name, want)], &data.est_input).unwrap();
        let sensors = truth["sensors"].as_array().unwrap();
        let runs = 20;
        let mut covered = 0;
        let mut z = Vec::new();
        let mut ses = Vec::new();
        for seed in 0..runs {
            let mut d = data.clone();
            let mut noise = hydronet::recording::noise::Noise(0xc0fe_0000 + seed);
            for c in &mut d.channels {
                let s = sensors.iter().find(|s| s["channel"] == c.name.as_str()).unwrap();
                let (g, o, sd) =
                    (s["gain"].as_f64().unwrap(), s["offset"].as_f64().unwrap(), s["noise"].as_f64().unwrap());
                let x = &clean.channel(&c.name).unwrap().values;
                c.y_est = x.iter().take(c.y_est.len()).map(|v| g * v + o + sd * noise.normal()).collect();
            }
            let p = FitParam { name: name.into(), start: 0.5 * want, min: 0.0, max: 2.0e4, scale: 500.0 };
            let f = calibrate_warm(&model, &d, &[], &[p], 8, None, 2, true).unwrap();
            let (v, se) = (f.values[0], f.std_errors[0]);
            z.push((v - want) / se);
            ses.push(se);
            if (v - want).abs() <= 2.0 * se {
                covered += 1;
            }
        }
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let sd = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (z.len() - 1) as f64).sqrt();
        println!("{case}: {name}: truth within 2 se in {covered} of {runs} refits; (fit - truth) / se = {:?} (mean {mean:.2}, sd {sd:.2}); se {:.2} to {:.2}", z.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>(), ses.iter().cloned().fold(f64::INFINITY, f64::min), ses.iter().cloned().fold(0.0, f64::max));
        assert!(covered * 10 >= runs * 9, "{case}: covered {covered} of {runs}: {z:?}");
    }
}
