//! Never a step that raises the held-out NRMSE (issues 13 and 22), where the split-half check
//! takes a stand-in out again. A model of two terms, `y = F_A u(t) + c_B w(t)`, against data
//! whose `u` term changes its size in time (half, 1.5 times, then once its validation size):
//! a constant `F_A` stands in for it (accepted first: it explains the validation part
//! exactly), then the real `c_B` comes in. Fitted on each half of the estimation part `F_A`
//! takes 1000 and 3000: the split-half check doubts it. Taken out, the model with `c_B` alone
//! is worse on the held-out part than it was before `c_B` came in, so the report would print
//! `c_B` as a step that raised the validation NRMSE (what the check did before): the removal
//! is refused and the effect's description says why. `u` (2 Hz) and `w` (1 Hz) are orthogonal
//! on every whole second, so each half fits `c_B` alone to its true 500. An analytic model:
//! milliseconds.

mod common;
use hydronet::diagnose::experiment::{Experiment, Output, Validation};
use hydronet::diagnose::model::{Component, Model, Regime, Setting};
use hydronet::diagnose::report::rms;
use hydronet::diagnose::{self, Options};
use hydronet::recording::{Channel, Recording};
use hydronet::units::Dim;
use std::path::{Path, PathBuf};

/// `y = F_A u(t) + c_B w(t)`: the catalogue's cylinder friction on `A` and viscous damping on
/// `B` (both start at 0, "absent"); every other cylinder field does nothing.
struct TwoTerms;

const FIELDS: &[&str] = &["A.friction_force", "A.viscous_damping", "B.friction_force", "B.viscous_damping"];

fn u(t: f64) -> f64 {
    (std::f64::consts::TAU * 2.0 * t).sin()
}
fn w(t: f64) -> f64 {
    (std::f64::consts::TAU * t + 0.3).cos()
}

impl Model for TwoTerms {
    fn name(&self) -> &str {
        "two_terms"
    }
    fn parameter(&self, name: &str) -> Result<f64, String> {
        FIELDS.contains(&name).then_some(0.0).ok_or_else(|| format!("no parameter `{name}`"))
    }
    fn simulate(&self, settings: &[Setting], rec: &Recording) -> Result<Recording, String> {
        let get = |n: &str| settings.iter().rev().find(|s| s.name == n).map(|s| s.value).unwrap_or(0.0);
        let (fa, cb) = (get("A.friction_force"), get("B.viscous_damping"));
        let values = rec.time.iter().map(|&t| fa * u(t) + cb * w(t)).collect();
        Ok(Recording {
            time: rec.time.clone(),
            channels: vec![Channel { name: "y".into(), unit: "N".into(), dim: Dim::FORCE, values }],
        })
    }
    fn components(&self) -> Vec<Component> {
        ["A", "B"].iter().map(|n| Component { name: n.to_string(), kind: "cylinder".into() }).collect()
    }
    fn regimes(&self, _sim: &Recording) -> Vec<Regime> {
        Vec::new()
    }
    fn drive_channels(&self, _rec: &Recording) -> Vec<String> {
        Vec::new()
    }
    fn write(&self, _settings: &[Setting], _path: &Path) -> Result<(), String> {
        Err("an analytic test model".into())
    }
}

fn noise(n: usize) -> Vec<f64> {
    common::normal_sequence(n, 0x5eed)
}

#[test]
fn a_stand_in_the_split_half_check_doubts_is_not_taken_out_into_a_rise() {
    // 3 s at 5 ms, estimation 0-2 s; the u term at 0.5, 1.5 and then 1 times 2000 N
    let time: Vec<f64> = (0..600).map(|i| i as f64 * 0.005).collect();
    let e = noise(time.len());
    let sigma = 5.0;
    let g = |t: f64| {
        if t < 1.0 {
            0.5
        } else if t < 2.0 {
            1.5
        } else {
            1.0
        }
    };
    let y: Vec<f64> = time.iter().zip(&e).map(|(&t, n)| 2000.0 * g(t) * u(t) + 500.0 * w(t) + sigma * n).collect();
    let rec = Recording {
        time: time.clone(),
        channels: vec![Channel { name: "y".into(), unit: "N".into(), dim: Dim::FORCE, values: y }],
    };
    let exp = Experiment {
        name: "stand_in".into(),
        description: "a constant stands in for a term whose size changes".into(),
        path: PathBuf::from("stand_in.yaml"),
        circuit: PathBuf::from("two_terms"),
        road: None,
        speed: None,
        settings: vec![],
        recording_path: PathBuf::from("stand_in.csv"),
        recording: rec,
        drive: Some(vec![]),
        outputs: vec![Output { noise: Some(sigma), ..Output::calibrated("y") }],
        parameters: vec![],
        validation: Validation::From(2.0),
        effects: Some(vec!["coulomb_friction".into(), "viscous_friction".into()]),
    };
    let d =
        diagnose::diagnose(&exp, &TwoTerms, &Options { threads: 1, corrections: false, ..Options::default() }).unwrap();
    let r = &d.report;
    let found: Vec<(&str, &str)> = r.effects.iter().map(|e| (e.effect.as_str(), e.component.as_str())).collect();
    // both terms came in, the stand-in first (it explains the held-out part exactly)
    assert_eq!(found, [("coulomb_friction", "A"), ("viscous_friction", "B")], "{}", r.words());
    // every printed step lowers the held-out NRMSE, and the final model beats the baseline
    for e in &r.effects {
        assert!(
            e.overall_after < e.overall_before,
            "{} at {} printed as {} -> {}\n{}",
            e.effect,
            e.component,
            e.overall_before,
            e.overall_after,
            r.words()
        );
    }
    let base = rms(r.baseline.nrmse.values().map(|n| n.validation));
    let fin = rms(r.final_nrmse.values().copied());
    assert!(fin < base, "final {fin} against the baseline's {base}\n{}", r.words());
    assert!(
        (fin - r.effects[1].overall_after).abs() <= 1e-12 * fin,
        "the last printed step ends at {} but the final model at {fin}",
        r.effects[1].overall_after
    );
    // the check did find the halves disagreeing, and the report says the stand-in was kept
    let stand_in = &r.effects[0];
    println!("{}", stand_in.description);
    assert!(stand_in.description.contains("split-half check doubts it"), "{}", stand_in.description);
    assert!(r.rejected.iter().all(|x| x.component != "A"), "{}", r.words());
    // the stand-in's value is the validation part's size of the changing term
    let fa = stand_in.parameters[0].value;
    assert!((fa / 2000.0 - 1.0).abs() < 0.05, "F_A = {fa}");
}
