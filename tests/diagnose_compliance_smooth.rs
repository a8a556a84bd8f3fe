//! The cost an `oil_compliance` fit minimises is smooth in the bulk modulus at the scale of
//! the fit's finite differences (issue 13), on the independent 0.6 GPa strut
//! (`experiments/independent/strut_compliance_0.6GPa.yaml`, recorded by `refgen/`).
//!
//! Inside a fit every simulation replays the step sequence of the fit's anchor
//! (`Model::simulate_anchored`); a compliant circuit runs RK4 there at the anchor's stable
//! step. The error-controlled ROS2 of the plain simulations redoes intervals as the modulus
//! moves, and even on frozen steps its linearly implicit step through an orifice's laminar
//! core (a few pascals wide) makes single samples jump by bars: the fit of session 6 stalled
//! at 1.46 GPa. Printed for comparison (`--nocapture`): the error-controlled costs.

use hydronet::diagnose::calibrate::{calibrate_anchored, Data, FitParam};
use hydronet::diagnose::experiment::Experiment;
use hydronet::diagnose::model::{CircuitModel, Model};

mod common;
use std::path::Path;

const CASE: &str = "strut_compliance_0.6GPa";
const NAME: &str = "piston.bulk_modulus";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load() -> (Data, CircuitModel, f64) {
    let exp = Experiment::load(&root().join(format!("experiments/independent/{CASE}.yaml")))
        .unwrap_or_else(|r| panic!("{r}"));
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let data = Data::new(&exp, &model).unwrap();
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join(format!("recordings/independent/truth/{CASE}.json"))).unwrap(),
    )
    .unwrap();
    let want = truth["effects"][0]["value"].as_f64().unwrap();
    (data, model, want)
}

/// The fit's cost at `beta`, on the steps of the anchor `anchor` (`None`: the plain,
/// error-controlled simulation).
fn cost(model: &CircuitModel, data: &Data, beta: f64, anchor: Option<f64>) -> f64 {
    common::fit_cost(model, data, NAME, beta, anchor)
}

#[test]
fn the_compliance_fit_cost_is_smooth_at_its_step_scale_and_finds_the_modulus() {
    let (data, model, want) = load();
    // the first 2 s of the estimation part (0.5-3.8 Hz of the chirp): enough to fix the
    // modulus, half the cost
    let data = data.first_samples(1000);
    // the catalogue's oil_compliance: scale 0.2 of the fluid's modulus (1.5 GPa), bounds
    // 10 MPa to 2.5 GPa; a start between the truth and the fluid's, where the cost rises
    // steadily away from the truth
    let fluid = model.parameter(NAME).unwrap();
    let scale = 0.2 * fluid;
    let x0 = 1.0e9;
    let h = model.fd_step() * (1.0 + x0 / scale) * scale;
    let t = std::time::Instant::now();
    let frozen: Vec<f64> = (-2..=2).map(|k| cost(&model, &data, x0 + k as f64 * h, Some(x0))).collect();
    let secs = t.elapsed().as_secs_f64();
    let d1: Vec<f64> = frozen.windows(2).map(|w| w[1] - w[0]).collect();
    let d2: Vec<f64> = frozen.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let plain: Vec<f64> = (-2..=2).map(|k| cost(&model, &data, x0 + k as f64 * h, None)).collect();
    let pd2: Vec<f64> = plain.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    println!("{NAME} at {x0:.3e} +- k {h:.3e}: frozen steps {frozen:.1?} d1 {d1:.2?} d2 {d2:.3?} ({secs:.2} s); error-controlled ROS2 {plain:.1?} d2 {pd2:.1?}");
    let slope = d1.iter().map(|v| v.abs()).sum::<f64>() / 4.0;
    // the cost rises away from the truth at every step by the same amount within 5 % (the
    // forward differences give the gradient), and the second differences agree with each
    // other within 5 % of a step (a smooth cost: its curvature does not change over 4 h)
    assert!(d1.iter().all(|v| *v > 0.0), "not monotone: {frozen:?}");
    assert!(d1.iter().all(|v| (v - slope).abs() <= 0.05 * slope), "first differences {d1:?}");
    let mean = d2.iter().sum::<f64>() / 3.0;
    for v in &d2 {
        assert!(
            (v - mean).abs() <= 0.05 * slope,
            "second difference {v:.4e} against their mean {mean:.4e} (steps of {slope:.4e}): {frozen:?}"
        );
    }
    // the fit of the modulus alone (sensors as declared) from there: anchored at its start
    // (the steps above), finished on the steps of its result
    let p = FitParam { name: NAME.into(), start: x0, min: 1.0e7, max: 2.5e9, scale };
    let f = calibrate_anchored(&model, &data, &[], &[p], 8, None, 2, true, None).unwrap();
    println!(
        "fit: {NAME} = {:.4e} +- {:.1e} (truth {want:.4e}) in {} simulations",
        f.values[0], f.std_errors[0], f.simulations
    );
    assert!((f.values[0] / want - 1.0).abs() < 0.10, "{NAME} = {:.4e} against the truth {want:.4e}", f.values[0]);
}
