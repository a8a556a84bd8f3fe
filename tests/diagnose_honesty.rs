//! Honest verdicts (issue 13, item 4): the printed numbers are those of the final joint fit
//! (a re-simulation of `--write-model` reproduces them), no accepted step raises the held-out
//! NRMSE, and a calibrated sensor cannot soak up what its stated tolerance does not allow.

use hydronet::diagnose::calibrate::{Data, Sensors, DEFAULT_GAIN_TOLERANCE};
use hydronet::diagnose::experiment::Experiment;
use hydronet::diagnose::model::{CircuitModel, Model};
use hydronet::diagnose::report::{rms, Report};
use hydronet::diagnose::{self, select, Options};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load(case: &str) -> Experiment {
    Experiment::load(&root().join(format!("experiments/{case}.yaml"))).unwrap_or_else(|r| panic!("{r}"))
}

fn opts() -> Options {
    Options { threads: 1, ..Options::default() }
}

/// Re-simulate the written model and recompute every channel's validation NRMSE with the
/// report's final sensors: they must be the printed ones.
fn reproduce(case: &str, exp: &Experiment, d: &diagnose::Diagnosis) {
    let r = &d.report;
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let dir = std::env::temp_dir().join(format!("hydronet_honesty_{case}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{case}_fixed.yaml"));
    model.write(&d.settings, &path).unwrap();
    // the written file is written next to the original's imports: load it from there
    let written = CircuitModel::load(&path, vec![]).unwrap_or_else(|e| panic!("the written model does not load: {e}"));
    let data = Data::new(exp, &written).unwrap();
    let (est, val, _) = select::evaluate(&written, &data, &[]).unwrap();
    let names: Vec<String> = data.channels.iter().map(|c| c.name.clone()).collect();
    let s = Sensors {
        gain: names.iter().map(|n| r.final_sensors[n].gain).collect(),
        offset: names.iter().map(|n| r.final_sensors[n].offset).collect(),
        lo: names.iter().map(|n| r.final_sensors[n].min.unwrap_or(f64::NEG_INFINITY)).collect(),
        hi: names.iter().map(|n| r.final_sensors[n].max.unwrap_or(f64::INFINITY)).collect(),
    };
    let (_, nv) = data.nrmse(&est, &val, &s);
    for (k, n) in names.iter().enumerate() {
        let printed = r.final_nrmse[n];
        assert!(
            (nv[k] - printed).abs() <= 1e-9 * printed.max(1e-12),
            "{case}: {n}: the written model with the printed sensors gives {} against the printed {printed}\n{}",
            nv[k],
            r.words()
        );
    }
    // a sensor effect's printed values are the final sensors
    for e in &r.effects {
        for p in &e.parameters {
            for suffix in [".gain", ".offset", ".saturation_max"] {
                if let Some(ch) = p.name.strip_suffix(suffix) {
                    if let Some(f) = r.final_sensors.get(ch) {
                        let want = match suffix {
                            ".gain" => f.gain,
                            ".offset" => f.offset,
                            _ => f.max.unwrap_or(f64::NAN),
                        };
                        assert!(
                            (p.value - want).abs() <= 1e-12 * want.abs().max(1.0),
                            "{case}: printed {} = {} but the final fit has {want}",
                            p.name,
                            p.value
                        );
                    }
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Every accepted effect lowers the held-out NRMSE, and the final model is no worse than the
/// baseline.
fn never_worse(r: &Report) {
    for e in &r.effects {
        assert!(
            e.overall_after < e.overall_before,
            "{} at {} was accepted while the validation NRMSE went {} -> {}\n{}",
            e.effect,
            e.component,
            e.overall_before,
            e.overall_after,
            r.words()
        );
    }
    let base = rms(r.baseline.nrmse.values().map(|n| n.validation));
    let fin = rms(r.final_nrmse.values().copied());
    assert!(fin <= base, "final {fin} above the baseline's {base}\n{}", r.words());
}

#[test]
fn the_printed_values_reproduce_the_printed_nrmse() {
    for case in ["corner_gain", "corner_two"] {
        let exp = load(case);
        let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
        let d = diagnose::diagnose(&exp, &model, &opts()).unwrap();
        assert!(!d.report.effects.is_empty(), "{case}: {}", d.report.words());
        reproduce(case, &exp, &d);
        never_worse(&d.report);
        // the words carry a verdict for every channel
        let w = d.report.words();
        for c in d.report.final_nrmse.keys() {
            assert!(w.contains(&format!("  {c}: ")), "{case}: no verdict for {c}\n{w}");
        }
    }
}

#[test]
fn a_calibrated_sensor_does_not_soak_up_a_gain_beyond_its_tolerance() {
    // the load cell reads 8 % high, but the experiment states the default 2 % tolerance: the
    // diagnosis must not call it an 8 % sensor fault, nor accept physics that stands in for it
    let mut exp = load("corner_gain");
    for o in &mut exp.outputs {
        o.gain_tolerance = DEFAULT_GAIN_TOLERANCE;
    }
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let d = diagnose::diagnose(&exp, &model, &opts()).unwrap();
    let r = &d.report;
    for e in &r.effects {
        if let Some(p) = e.parameters.iter().find(|p| p.name == "cylinder.F.gain") {
            assert!(
                (p.value - 1.0).abs() <= DEFAULT_GAIN_TOLERANCE + 1e-12,
                "the calibrated gain went to {} beyond its 2 % tolerance\n{}",
                p.value,
                r.words()
            );
        }
    }
    // a sensor gain on the load cell that passed the F-test is listed as rejected, with the
    // gain the data ask for
    let passed_gain = r.candidates.iter().any(|c| {
        c.effect == "sensor_gain"
            && c.component == "cylinder.F"
            && c.f_statistic.map(|f| f > 0.0).unwrap_or(false)
            && c.passed == Some(false)
    });
    if passed_gain {
        assert!(
            r.rejected.iter().any(|x| x.component == "cylinder.F" && x.reason.contains("tolerance")),
            "the report does not say the data ask for more than the tolerance\n{}",
            r.words()
        );
    }
    assert!(
        !r.effects.iter().any(|e| e.effect == "sensor_gain"
            && e.component == "cylinder.F"
            && e.parameters.iter().any(|p| (p.value - 1.0).abs() > DEFAULT_GAIN_TOLERANCE + 1e-12)),
        "{}",
        r.words()
    );
    // (with both pressure sensors concealed, a load cell 8 % high is also reproduced to the
    // noise by a stiffer gas spring and more damping: the data cannot tell them apart, so
    // the report names those and the sensor gain beside them, rejected with the figure)
    never_worse(r);
    // with the tolerance the user states in the shipped experiment (10 %), the fault is found
    let exp = load("corner_gain");
    let d = diagnose::diagnose(&exp, &model, &opts()).unwrap();
    let e =
        d.report.effects.iter().find(|e| e.effect == "sensor_gain").unwrap_or_else(|| panic!("{}", d.report.words()));
    let g = e.parameters[0].value;
    assert!((g / 1.08 - 1.0).abs() < 0.01, "gain {g}\n{}", d.report.words());
}
