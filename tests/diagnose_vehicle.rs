//! Diagnosis on the full vehicle (recordings by `examples/make_flagship.rs`; the truth is read
//! from `recordings/truth/` only here):
//! - a "measured" ramp run at 77 km/h with the front cylinders' 2 kN Coulomb friction hidden
//!   (40 dB noise, undisclosed gains and offsets on every channel), diagnosed against the
//!   shipped truck: found alone and fitted;
//! - the flagship (thesis chapter 6): six hidden effects, validated on a second run at
//!   60 km/h. In CI: the recordings are the model with the truth at the noise floor, each
//!   effect visible above it (the generator and the model are the same physics, and each run
//!   is simulated at its own speed). Ignored (minutes): the diagnosis finds all six in the
//!   order of importance.

use hydronet::diagnose::{
    self,
    calibrate::Data,
    experiment::Experiment,
    model::{Model, Setting},
    report::rms,
    select::evaluate,
    Options,
};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_hidden_cylinder_friction_of_a_ramp_run_is_found_and_fitted() {
    single_effect_case("vehicle_friction", true);
}

#[test]
fn each_hidden_vehicle_effect_alone_is_found_first_and_fitted() {
    // the catalogue's vehicle effects, one hidden per recording (examples/make_flagship.rs)
    for case in ["vehicle_inertia", "vehicle_tyre", "vehicle_snubbing"] {
        single_effect_case(case, false);
    }
}

/// Diagnose `case`: the hidden effect is accepted first, on its component, its parameter
/// within 15 %, the validation NRMSE falls threefold or to 1.5 x the noise floor, nothing
/// else is accepted; with `files`, also the plots and the written model.
fn single_effect_case(case: &str, files: bool) {
    let exp = Experiment::load(&root().join(format!("experiments/{case}.yaml"))).unwrap_or_else(|r| panic!("{r}"));
    let road_path = exp.road.clone().expect("a vehicle experiment names its road");
    let v = hydronet::vehicle::load_vehicle(&exp.circuit).unwrap();
    let road = hydronet::road::load_road(&road_path).unwrap();
    let model = VehicleDiagModel::new(v, road, road_path, exp.speed, exp.settings.clone()).unwrap();
    let d = diagnose::diagnose(&exp, &model, &Options::default()).unwrap();
    let r = &d.report;
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join(format!("recordings/truth/{case}.json"))).unwrap())
            .unwrap();
    let t = &truth["effects"][0];
    // the right effect, first, on the right component, its parameter within 15 %
    let e = r.effects.first().unwrap_or_else(|| panic!("nothing found:\n{}", r.words()));
    assert_eq!(e.effect, t["effect"].as_str().unwrap(), "{}", r.words());
    assert_eq!(e.component, t["component"].as_str().unwrap(), "{}", r.words());
    let p = e.parameters.iter().find(|p| p.name == t["parameter"].as_str().unwrap()).unwrap();
    let want = t["value"].as_f64().unwrap();
    assert!((p.value / want - 1.0).abs() < 0.15, "{case}: {} against {want}", p.value);
    println!("{case}: {} {} = {:.4e} (truth {want:.4e}), {} simulations", e.effect, p.name, p.value, r.simulations);
    // validation nrmse falls at least threefold, or to within 1.5 x the noise floor
    for (ch, before) in &e.nrmse_before {
        let after = e.nrmse_after[ch];
        let floor = r.baseline.nrmse.get(ch).map(|c| c.noise_floor).unwrap_or(0.0);
        assert!(after <= before / 3.0 || after <= 1.5 * floor.max(0.01), "{ch}: {before} -> {after} (floor {floor})");
    }
    // nothing else is accepted
    assert_eq!(r.effects.len(), 1, "{case}: {}", r.words());
    if !files {
        return;
    }
    // the fit before and after, like figures 6.1 / 6.11: one plot per channel
    let plots = std::env::temp_dir().join(format!("hydronet-diag-vehicle-plots-{}", std::process::id()));
    let files = diagnose::report::plot_fits(&plots, &d.time, &d.residuals, &|n| {
        exp.recording.channel(n).map(|c| c.values.clone())
    })
    .unwrap();
    assert_eq!(files.len(), r.baseline.nrmse.len());
    assert!(std::fs::read_to_string(&files[0]).unwrap().contains("with the accepted effects"));
    // the fixed model is an ordinary vehicle file that simulates to the fit
    let dir = std::env::temp_dir().join(format!("hydronet-diag-vehicle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fixed = dir.join("fixed.yaml");
    model.write(&d.settings, &fixed).unwrap();
    let v2 = hydronet::vehicle::load_vehicle(&fixed).unwrap();
    let f = v2
        .suspension
        .iter()
        .find(|u| u.cylinders.iter().any(|c| c.1.is_front()))
        .unwrap()
        .forces
        .iter()
        .find(|f| f.0 == "friction_force")
        .unwrap()
        .1;
    assert!((f - p.value).abs() < 1e-6 * p.value, "written friction {f} against fitted {}", p.value);
}

/// The flagship experiment, its model and its truth (`recordings/truth/`, read only here).
fn flagship() -> (Experiment, VehicleDiagModel, serde_json::Value) {
    let exp = Experiment::load(&root().join("experiments/flagship_ramp_77kmh.yaml")).unwrap_or_else(|r| panic!("{r}"));
    let road_path = exp.road.clone().expect("a vehicle experiment names its road");
    let v = hydronet::vehicle::load_vehicle(&exp.circuit).unwrap();
    let road = hydronet::road::load_road(&road_path).unwrap();
    let model = VehicleDiagModel::new(v, road, road_path, exp.speed, exp.settings.clone()).unwrap();
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("recordings/truth/flagship_ramp_77kmh.json")).unwrap(),
    )
    .unwrap();
    (exp, model, truth)
}

fn settings_of(effects: &[&serde_json::Value]) -> Vec<Setting> {
    effects.iter().map(|e| Setting::num(e["parameter"].as_str().unwrap(), e["value"].as_f64().unwrap())).collect()
}

/// Validation NRMSE (rms over channels) and estimation NRMSE per channel of the model with
/// `settings`, sensors fitted on the estimation part as the diagnosis does.
fn nrmse_with(model: &VehicleDiagModel, data: &Data, settings: &[Setting]) -> (f64, Vec<f64>, Vec<f64>) {
    let (est, val, _) = evaluate(model, data, settings).unwrap();
    let s = data.sensors(&est).unwrap();
    let (ne, nv) = data.nrmse(&est, &val, &s);
    (rms(nv.iter().copied()), ne, nv)
}

/// The hidden effects in their order of importance at the truth: the validation NRMSE of the
/// true truck without each one, largest first.
fn truth_importance(model: &VehicleDiagModel, data: &Data, truth: &serde_json::Value) -> Vec<(String, String, f64)> {
    let all: Vec<&serde_json::Value> = truth["effects"].as_array().unwrap().iter().collect();
    let mut out: Vec<(String, String, f64)> = (0..all.len())
        .map(|k| {
            let rest: Vec<&serde_json::Value> =
                all.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, e)| *e).collect();
            let (v, _, _) = nrmse_with(model, data, &settings_of(&rest));
            (all[k]["effect"].as_str().unwrap().to_string(), all[k]["component"].as_str().unwrap().to_string(), v)
        })
        .collect();
    out.sort_by(|a, b| b.2.total_cmp(&a.2));
    out
}

#[test]
fn the_flagship_recordings_are_the_model_with_the_hidden_effects_at_the_noise_floor() {
    // the generator and the diagnosis model are the same physics: the truck with the truth's
    // settings reproduces both runs (77 km/h estimation, 60 km/h validation, simulated each
    // at its own speed) to the sensor noise; each hidden effect alone is visible above it
    let (exp, model, truth) = flagship();
    let data = Data::new(&exp, &model).unwrap();
    let floor = data.noise_nrmse();
    let all: Vec<&serde_json::Value> = truth["effects"].as_array().unwrap().iter().collect();
    let (_, ne, nv) = nrmse_with(&model, &data, &settings_of(&all));
    // against each run's own sensor noise (the truth's `noise`, SI): the generator sets it at
    // 1 % of that run's signal spread, so the 77 and 60 km/h runs' noise differ, while the
    // diagnosis estimates one sigma per channel from the 77 km/h run (`noise_floor`; for
    // FL.accumulator.p with the session-7 truck 0.2035 bar against the runs' 0.209 / 0.223)
    let sensor_floor = |name: &str, kmh: f64, y: &[f64]| {
        let s = truth["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["channel"] == name && s["speed_kmh"].as_f64() == Some(kmh))
            .unwrap_or_else(|| panic!("no sensor {name} at {kmh} km/h"));
        s["noise"].as_f64().unwrap() / hydronet::diagnose::regimes::std_dev(y)
    };
    for (k, c) in data.channels.iter().enumerate() {
        let (fe, fv) = (sensor_floor(&c.name, 77.0, &c.y_est), sensor_floor(&c.name, 60.0, &c.y_val));
        assert!(
            ne[k] < 1.15 * fe && nv[k] < 1.15 * fv,
            "{}: estimation {} validation {} against the noise {fe} / {fv}",
            c.name,
            ne[k],
            nv[k]
        );
    }
    let noise = rms(floor.iter().copied());
    for (e, c, v) in truth_importance(&model, &data, &truth) {
        assert!(v > 3.0 * noise, "{e} at {c}: without it {v} (noise {noise})");
    }
}

// about 370 simulations of the 6 s truck: 6-10 s on the two cores with the adaptive
// integrator and the manifold tables (minutes before them, when this test was ignored)
#[test]
fn flagship_every_hidden_effect_is_found_and_ranked_by_importance() {
    let (exp, model, truth) = flagship();
    let d = diagnose::diagnose(&exp, &model, &Options::default()).unwrap();
    let r = &d.report;
    let hidden = truth["effects"].as_array().unwrap();
    assert_eq!(r.effects.len(), hidden.len(), "{}", r.words());
    for t in hidden {
        let (id, comp, name, want) = (
            t["effect"].as_str().unwrap(),
            t["component"].as_str().unwrap(),
            t["parameter"].as_str().unwrap(),
            t["value"].as_f64().unwrap(),
        );
        let e = r
            .effects
            .iter()
            .find(|e| e.effect == id && e.component == comp)
            .unwrap_or_else(|| panic!("{id} at {comp} not found:\n{}", r.words()));
        let p = e.parameters.iter().find(|p| p.name == name).unwrap();
        assert!((p.value / want - 1.0).abs() < 0.15, "{name} = {} against the truth {want}\n{}", p.value, r.words());
        assert!(p.std_error.map(|s| s > 0.0 && s.is_finite()).unwrap_or(false), "{name}: {p:?}");
    }
    // validation NRMSE falls threefold or to within 1.5 x the noise floor
    let (before, after) = (r.effects[0].overall_before, r.effects.last().unwrap().overall_after);
    assert!(
        after * 3.0 <= before || after <= 1.5 * r.overall_noise_floor,
        "{before} -> {after} (noise {})",
        r.overall_noise_floor
    );
    // in the order of importance: ranked by how much worse the final model is without each
    // (the report's importance), the effects come in the truth's order. The greedy search need
    // not accept them in that order: with the issue-15 truck it takes rear friction first and
    // the chassis inertia, the most important, third (session 6)
    let mut ranked: Vec<(f64, (String, String))> = r
        .effects
        .iter()
        .map(|e| (e.overall_without.expect("importance"), (e.effect.clone(), e.component.clone())))
        .collect();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
    assert!(ranked.windows(2).all(|w| w[0].0 > w[1].0), "{ranked:?}\n{}", r.words());
    let data = Data::new(&exp, &model).unwrap();
    let order: Vec<(String, String)> =
        truth_importance(&model, &data, &truth).into_iter().map(|x| (x.0, x.1)).collect();
    let found: Vec<(String, String)> = ranked.into_iter().map(|x| x.1).collect();
    assert_eq!(found, order, "{}", r.words());
    assert!(r.dropped.is_empty(), "{}", r.words());
}
