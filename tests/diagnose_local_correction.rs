//! The stand-in test (issue 13, item 4; docs/diagnose.md, "The stand-in test"): where the
//! accepted effects leave a channel above its noise floor, they are compared on the held-out
//! part with a model-free correction of the baseline in the model's local states (a table of
//! the compression rate, the acceleration, the compression), and withdrawn when they do not
//! beat it.
//!
//! An analytic dyno (milliseconds): the load cell reads `F = d0 v + k_b x + c v + K (n - n0)
//! L(v)`, with `k_b` the catalogue's `bump_stop_stiffness` (a spring, from 0), `c` its
//! `viscous_damping`, and `n` the accumulator's `polytropic_exponent` scaling `L(v)`, the rate
//! through a first-order lag of 50 ms (a term of the history, not of the local state; "absent"
//! at the model's `n0` = 1.3). The drive is the independent suite's: a chirp 0.5-7 Hz for
//! estimation, a multisine (1.1, 2.7, 4.3 Hz) held out.
//!
//! - Data with a force `-M a` (M = 15 kg, as a compliant rig mount's series compliance gives
//!   the real case to first order): a spring `k_b x` takes part of it on each band (`-M a` is
//!   `M w^2 x` at each frequency) and passes the F-test, but leaves the load cell above its
//!   floor; the correction's acceleration term takes it whole. The spring is withdrawn, with
//!   why, and the signature is the acceleration with `m = -15 kg`. (Here the split-half check
//!   alone takes the spring out too: the chirp's halves fit 1.0 and 11.1 kN/m; it is switched
//!   off so that the stand-in test is what is tested, as on the rig mount, whose stand-ins
//!   pass the split-half check.)
//! - Data with the lagged term at `n` = 1.4 and a small `-2 kg` acceleration force left out:
//!   the named effect explains what no local-state correction can (the lag), so it is kept,
//!   within 1 %, and the remainder's signature is the acceleration.

mod common;
use hydronet::diagnose::experiment::{Experiment, Output, Validation};
use hydronet::diagnose::model::{cylinder_local_states, Component, LocalState, Model, Regime, Setting};
use hydronet::diagnose::{self, Options};
use hydronet::recording::{Channel, Recording};
use hydronet::units::Dim;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

const D0: f64 = 2000.0;
const K_LAG: f64 = 2.0e5;
const TAU_LAG: f64 = 0.05;
const N0: f64 = 1.3;
const DT: f64 = 0.002;
const SPLIT: f64 = 3.0;

/// Raised-cosine fade from 0 at `s = 0` to 1 at `s = 1` (C1).
fn fade(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    0.5 * (1.0 - (std::f64::consts::PI * s).cos())
}

/// Drive compression `x(t)`: a linear chirp 0.5-7 Hz over the estimation part (amplitude
/// rolled off above 2.5 Hz), a multisine after the split, each faded in and out over 0.2 s
/// so that the motion is smooth across the split.
fn position(t: f64) -> f64 {
    if t < SPLIT {
        let (f0, f1) = (0.5, 7.0);
        let k = (f1 - f0) / SPLIT;
        let f = f0 + k * t;
        let amp = 0.03 / (1.0 + (f / 2.5f64).powi(2)).sqrt();
        amp * (TAU * (f0 * t + 0.5 * k * t * t)).sin() * fade(t / 0.2) * fade((SPLIT - t) / 0.2)
    } else {
        let s = t - SPLIT;
        let m: f64 = [(1.1, 0.012), (2.7, 0.008), (4.3, 0.005)].iter().map(|(f, a)| a * (TAU * f * s).sin()).sum();
        m * fade(s / 0.2)
    }
}

/// Compression, its rate and its acceleration (central differences of the analytic `x` at a
/// step of 0.1 ms: 1e-7 relative).
fn drive(t: f64) -> (f64, f64, f64) {
    let h = 1e-4;
    let (a, b, c) = (position(t - h), position(t), position(t + h));
    (b, (c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h))
}

/// The analytic dyno of the module doc; the recording's `strut.x`, `strut.v` drive it.
struct Dyno;

const FIELDS: &[(&str, f64)] =
    &[("strut.bump_stop_stiffness", 0.0), ("strut.viscous_damping", 0.0), ("accumulator.polytropic_exponent", N0)];

impl Model for Dyno {
    fn name(&self) -> &str {
        "analytic_dyno"
    }
    fn parameter(&self, name: &str) -> Result<f64, String> {
        FIELDS.iter().find(|f| f.0 == name).map(|f| f.1).ok_or_else(|| format!("no parameter `{name}`"))
    }
    fn simulate(&self, settings: &[Setting], rec: &Recording) -> Result<Recording, String> {
        let get = |n: &str| {
            settings.iter().rev().find(|s| s.name == n).map(|s| s.value).unwrap_or_else(|| self.parameter(n).unwrap())
        };
        let (kb, c, n) =
            (get("strut.bump_stop_stiffness"), get("strut.viscous_damping"), get("accumulator.polytropic_exponent"));
        let x = &rec.channel("strut.x").ok_or("no strut.x")?.values;
        let v = &rec.channel("strut.v").ok_or("no strut.v")?.values;
        let lag = lagged(&rec.time, v);
        let f = (0..x.len()).map(|i| D0 * v[i] + kb * x[i] + c * v[i] + K_LAG * (n - N0) * lag[i]).collect();
        let ch = |name: &str, unit: &str, dim, values| Channel { name: name.into(), unit: unit.into(), dim, values };
        Ok(Recording {
            time: rec.time.clone(),
            channels: vec![
                ch("strut.F", "kN", Dim::FORCE, f),
                ch("strut.x", "mm", Dim::LENGTH, x.clone()),
                ch("strut.v", "m/s", Dim::VELOCITY, v.clone()),
            ],
        })
    }
    fn components(&self) -> Vec<Component> {
        vec![
            Component { name: "strut".into(), kind: "cylinder".into() },
            Component { name: "accumulator".into(), kind: "accumulator".into() },
        ]
    }
    fn regimes(&self, _sim: &Recording) -> Vec<Regime> {
        Vec::new()
    }
    fn drive_channels(&self, _rec: &Recording) -> Vec<String> {
        vec!["strut.x".into(), "strut.v".into()]
    }
    fn local_states(&self, sim: &Recording) -> Vec<LocalState> {
        cylinder_local_states("strut", sim)
    }
    fn write(&self, _settings: &[Setting], _path: &Path) -> Result<(), String> {
        Err("an analytic test model".into())
    }
}

/// The rate through a first-order lag of `TAU_LAG` (exact for a rate linear over a sample).
fn lagged(time: &[f64], v: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; v.len()];
    for i in 1..v.len() {
        let h = time[i] - time[i - 1];
        let e = (-h / TAU_LAG).exp();
        let slope = (v[i] - v[i - 1]) / h;
        // y' = (v - y) / tau with v = v0 + s t over the step
        y[i] = v[i] - TAU_LAG * slope + (y[i - 1] - v[i - 1] + TAU_LAG * slope) * e;
    }
    y
}

fn noise(n: usize, seed: u64) -> Vec<f64> {
    common::normal_sequence(n, seed)
}

const SIGMA: f64 = 5.0;

/// The experiment of a measured force `F = d0 v + extra(i, x, v, a, lag)` with noise.
fn experiment(extra: impl Fn(f64, f64, f64, f64) -> f64, seed: u64) -> Experiment {
    let time: Vec<f64> = (0..2000).map(|i| i as f64 * DT).collect();
    let d: Vec<(f64, f64, f64)> = time.iter().map(|&t| drive(t)).collect();
    let v: Vec<f64> = d.iter().map(|x| x.1).collect();
    let lag = lagged(&time, &v);
    let e = noise(time.len(), seed);
    let f: Vec<f64> =
        (0..time.len()).map(|i| D0 * d[i].1 + extra(d[i].0, d[i].1, d[i].2, lag[i]) + SIGMA * e[i]).collect();
    let ch = |name: &str, unit: &str, dim, values| Channel { name: name.into(), unit: unit.into(), dim, values };
    let rec = Recording {
        time: time.clone(),
        channels: vec![
            ch("strut.x", "mm", Dim::LENGTH, d.iter().map(|x| x.0).collect()),
            ch("strut.v", "m/s", Dim::VELOCITY, v),
            ch("strut.F", "kN", Dim::FORCE, f),
        ],
    };
    Experiment {
        name: "analytic_dyno".into(),
        description: "the stand-in test on an analytic dyno".into(),
        path: PathBuf::from("analytic_dyno.yaml"),
        circuit: PathBuf::from("analytic_dyno"),
        road: None,
        speed: None,
        settings: vec![],
        recording_path: PathBuf::from("analytic_dyno.csv"),
        recording: rec,
        drive: Some(vec!["strut.x".into(), "strut.v".into()]),
        outputs: vec![Output { noise: Some(SIGMA), ..Output::calibrated("strut.F") }],
        parameters: vec![],
        validation: Validation::From(SPLIT),
        effects: Some(vec!["bump_stop".into(), "viscous_friction".into(), "polytropic_exponent".into()]),
    }
}

fn opts() -> Options {
    Options { threads: 1, corrections: false, ..Options::default() }
}

/// The acceleration term of the load cell's local-state correction, kg.
fn mass(r: &hydronet::diagnose::report::Report) -> Option<f64> {
    let lc = r.local_correction.as_ref()?;
    let ch = lc.channels.iter().find(|c| c.channel == "strut.F")?;
    ch.terms.iter().find(|t| t.quantity == "acceleration").and_then(|t| t.coefficient)
}

#[test]
fn a_spring_standing_in_for_an_acceleration_force_is_withdrawn_and_the_signature_is_the_mass() {
    let exp = experiment(|_x, _v, a, _lag| -15.0 * a, 0x5eed);
    // the split-half check alone already takes this spring out (on the chirp's halves it
    // fits 1.0 and 11.1 kN/m); off, the stand-in test is what withdraws it, as on the rig
    // mount, whose stand-ins pass the split-half check
    let r = diagnose::diagnose(&exp, &Dyno, &Options { split_half: false, ..opts() }).unwrap().report;
    let words = r.words();
    println!("{words}");
    // a named effect was accepted (the spring takes part of -M a), then withdrawn
    assert!(!r.withdrawn.is_empty(), "nothing was accepted, the test proves nothing\n{words}");
    assert!(r.withdrawn.iter().any(|w| w.effect == "bump_stop"), "{words}");
    assert!(r.effects.is_empty(), "stand-ins kept\n{words}");
    let t = r.stand_in_test.as_ref().expect("the stand-in test was made");
    assert!(t.withdrawn && t.correction_val_rss < t.named_val_rss, "{t:?}");
    // the correction takes the force to the noise: about one per held-out residual
    let n_val = 500.0;
    assert!(t.correction_val_rss < 1.2 * n_val, "{t:?}");
    // the load cell is left above its floor, and the signature is the mass
    assert!(r.verdicts.iter().any(|v| v.channel == "strut.F" && !v.at_noise_floor), "{words}");
    let m = mass(&r).expect("an acceleration term");
    assert!((m / -15.0 - 1.0).abs() < 0.01, "m = {m} kg");
    assert!(words.contains("unexplained structure remains; resembles strut.F:"), "{words}");
    assert!(words.contains("proportional to the acceleration of strut, m = -15"), "{words}");
    assert!(words.contains("withdrawn: bump_stop at strut"), "{words}");
}

#[test]
fn a_named_effect_that_explains_what_no_local_state_can_is_kept() {
    // the lag at n = 1.4, and a 2 kg acceleration force the catalogue has no effect for
    let exp = experiment(|_x, _v, a, lag| K_LAG * (1.4 - N0) * lag - 2.0 * a, 0xbeef);
    let r = diagnose::diagnose(&exp, &Dyno, &opts()).unwrap().report;
    let words = r.words();
    println!("{words}");
    let e = r.effects.iter().find(|e| e.effect == "polytropic_exponent").expect("the lagged term kept");
    let n = e.parameters[0].value;
    assert!((n / 1.4 - 1.0).abs() < 0.01, "n = {n}");
    assert!(r.withdrawn.is_empty(), "{words}");
    // the test was made (the acceleration force keeps the load cell above its floor) and the
    // named effect beat the correction
    let t = r.stand_in_test.as_ref().expect("the stand-in test was made");
    assert!(!t.withdrawn && t.named_val_rss < t.correction_val_rss, "{t:?}");
}

/// A disturbance no model state carries: a 13 Hz hum (outside the drive's 0.5-7 Hz, so no
/// term of the rate, the acceleration or the compression takes it).
fn hum(t: f64, amplitude: f64) -> f64 {
    amplitude * (TAU * 13.0 * t).sin()
}

/// The experiment of `experiment` with a force of time added (a disturbance of the test).
fn experiment_with(extra: impl Fn(f64, f64, f64, f64) -> f64, of_time: impl Fn(f64) -> f64, seed: u64) -> Experiment {
    let mut exp = experiment(extra, seed);
    let time = exp.recording.time.clone();
    let f = exp.recording.channels.iter_mut().find(|c| c.name == "strut.F").unwrap();
    for (v, t) in f.values.iter_mut().zip(&time) {
        *v += of_time(*t);
    }
    exp
}

#[test]
fn an_effect_that_explains_less_of_its_channel_than_it_leaves_is_partial_not_found() {
    // the lag at n = 1.31 (what no local-state correction can take: the stand-in test keeps
    // it) beside a hum of twice its held-out rms (four times its energy) that nothing explains: the
    // effect passes the F-test and beats the correction, but the load cell keeps more of its
    // held-out mismatch than the effect explains, so it is reported as partial, not found
    let n_true = 1.31;
    let time: Vec<f64> = (0..2000).map(|i| i as f64 * DT).collect();
    let v: Vec<f64> = time.iter().map(|&t| drive(t).1).collect();
    let lag = lagged(&time, &v);
    // the lagged term's rms on the held-out part
    let held: Vec<f64> =
        lag.iter().zip(&time).filter(|(_, t)| **t >= SPLIT).map(|(l, _)| K_LAG * (n_true - N0) * l).collect();
    let lag_rms = (held.iter().map(|f| f * f).sum::<f64>() / held.len() as f64).sqrt();
    let amp = 2.0 * lag_rms * std::f64::consts::SQRT_2;
    let exp = experiment_with(|_x, _v, _a, lag| K_LAG * (n_true - N0) * lag, |t| hum(t, amp), 0xfeed);
    // without the explanation rule the lag is reported as found
    let r = diagnose::diagnose(&exp, &Dyno, &Options { explanation: false, ..opts() }).unwrap().report;
    assert!(r.effects.iter().any(|e| e.effect == "polytropic_exponent") && r.partial.is_empty(), "{}", r.words());
    let r = diagnose::diagnose(&exp, &Dyno, &opts()).unwrap().report;
    let words = r.words();
    println!("{words}");
    assert!(r.effects.is_empty(), "a partial explanation reported as found\n{words}");
    let p = r.partial.iter().find(|p| p.effect == "polytropic_exponent").expect("the lag listed as partial");
    assert_eq!(p.rule, "partial_explanation");
    // its value is still reported (the lag is there; it is not the whole story)
    assert!((p.parameters[0].value / n_true - 1.0).abs() < 0.01, "{p:?}");
    assert!(p.may_stand_for.is_some(), "{p:?}");
    // the stand-in test kept it: the explanation rule is what made it partial
    let t = r.stand_in_test.as_ref().expect("the stand-in test was made");
    assert!(!t.withdrawn && t.partial && t.named_val_rss < t.correction_val_rss, "{t:?}");
    let e = r.explanation.iter().find(|e| e.channel == "strut.F").unwrap();
    assert!(e.partial && e.share_left > 0.5, "{e:?}");
    assert!(words.contains("partial: polytropic_exponent at accumulator"), "{words}");
    assert!(r.verdicts.iter().any(|v| v.channel == "strut.F" && !v.at_noise_floor), "{words}");
}

#[test]
fn a_calibrated_offset_smaller_than_the_structure_left_on_its_channel_is_withdrawn() {
    // as on the independent 0.3 GPa strut: a physical effect (the lag at n = 1.4) explains
    // nearly all of the load cell's mismatch, so the effects as a set pass the explanation
    // rule; beside it a hum of 2 sigma rms that nothing explains, and a 5 N zero error (one
    // noise sigma; the calibration allows 1 % of the range, about 13 N) on the calibrated
    // load cell. The offset passes the F-test, but the structure left on its channel carries
    // four times the energy the offset changes in the reading: it may be that structure's
    // projection, so the calibration stands (the calibration rule)
    let offset = SIGMA;
    let amp = 2.0 * SIGMA * std::f64::consts::SQRT_2;
    let lagged_force = |_x: f64, _v: f64, _a: f64, lag: f64| K_LAG * (1.4 - N0) * lag;
    let mut exp = experiment_with(lagged_force, |t| offset + hum(t, amp), 0xcafe);
    exp.effects = Some(vec!["polytropic_exponent".into(), "sensor_offset".into()]);
    // without the calibration rule the offset is reported as a sensor fault
    let r = diagnose::diagnose(&exp, &Dyno, &Options { calibration: false, ..opts() }).unwrap().report;
    assert!(r.effects.iter().any(|e| e.effect == "sensor_offset"), "{}", r.words());
    let r = diagnose::diagnose(&exp, &Dyno, &opts()).unwrap().report;
    let words = r.words();
    println!("{words}");
    assert_eq!(r.effects.iter().map(|e| e.effect.as_str()).collect::<Vec<_>>(), ["polytropic_exponent"], "{words}");
    assert!(r.partial.is_empty(), "{words}");
    let w = r.withdrawn.iter().find(|w| w.effect == "sensor_offset").expect("accepted, then withdrawn");
    assert_eq!(w.rule, "calibration");
    assert!((w.parameters[0].value / offset - 1.0).abs() < 0.3, "{w:?}");
    assert!(r.final_sensors["strut.F"].offset == 0.0, "{:?}", r.final_sensors);
    assert!(words.contains("withdrawn: sensor_offset at strut.F"), "{words}");
    // the same zero error without the hum: the offset is what the lag leaves, found
    let mut exp = experiment(|x, v, a, lag| lagged_force(x, v, a, lag) + offset, 0xcafe);
    exp.effects = Some(vec!["polytropic_exponent".into(), "sensor_offset".into()]);
    let r = diagnose::diagnose(&exp, &Dyno, &opts()).unwrap().report;
    assert!(r.effects.iter().any(|e| e.effect == "sensor_offset"), "{}", r.words());
    assert!(r.withdrawn.is_empty(), "{}", r.words());
}
