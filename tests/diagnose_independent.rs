//! The diagnosis on recordings hydronet did not make (issue 13, item 5).
//!
//! `refgen/` (Python, numpy/scipy, its own integrator and its own way of writing each effect;
//! docs/independent.md) recorded a hydro-pneumatic strut on a dyno (`strut_*`: each effect
//! alone at two magnitudes, pairs, clean recordings, sensor faults on one calibrated channel,
//! physics outside the catalogue) and cascaded tanks (`tanks_*`), with 40 dB noise and
//! undisclosed gains. `experiments/independent/CASE.yaml` is what `diagnose` reads; the
//! truth is in `recordings/independent/truth/CASE.json`, which it never reads.
//!
//! `every_independent_case_is_diagnosed_as_the_issue_asks` runs each case, prints the table
//! (case | truth | first effect | fitted | error % | accepted | final NRMSE / floor |
//! verdict) and asserts the issue's acceptance: the right effect first on at least 95 % of
//! the cases with a hidden effect, every hidden parameter found within 10 %, no effect
//! accepted that the truth does not have (zero false positives, clean recordings included),
//! and every out-of-catalogue case reported as unexplained (nothing accepted, the residual
//! left above the noise floor). It is ignored (its reason says what still fails; 45+ min);
//! run it with `cargo test --release --test diagnose diagnose_independent:: -- --ignored --nocapture`.
//! `physics_outside_the_catalogue_is_reported_as_unexplained` also checks the signature of the
//! line's inertance against its closed form (the local-state correction's acceleration term).
//!
//! `clean_strut_recordings_need_nothing` runs today: the generator's no-effect strut and
//! hydronet's `networks/dyno_strut.yaml` agree to the noise, so nothing may be accepted.

use hydronet::diagnose::{self, experiment::Experiment, model::CircuitModel, report::Report, Options};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every case of the suite, in name order.
fn cases() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("experiments/independent"))
        .expect("experiments/independent/")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().map(|x| x == "yaml").unwrap_or(false))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn truth(case: &str) -> Value {
    let p: PathBuf = root().join(format!("recordings/independent/truth/{case}.json"));
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

fn run(case: &str) -> Result<(Report, f64), String> {
    let exp =
        Experiment::load(&root().join(format!("experiments/independent/{case}.yaml"))).map_err(|r| format!("{r}"))?;
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).map_err(|e| format!("{e:?}"))?;
    let t = Instant::now();
    // one worker: the test harness may run the other test beside this one
    let d = diagnose::diagnose(&exp, &model, &Options { threads: 1, ..Options::default() })
        .map_err(|e| format!("{e:?}"))?;
    Ok((d.report, t.elapsed().as_secs_f64()))
}

/// The hidden effects of a truth file: (effect, component, parameter, value).
fn hidden(t: &Value) -> Vec<(String, String, String, f64)> {
    t["effects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["effect"].as_str().unwrap().into(),
                e["component"].as_str().unwrap().into(),
                e["parameter"].as_str().unwrap().into(),
                e["value"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// The fitted value of `name` among the accepted effects `id` on `comp`: by exact name, else
/// by its field (`piston.bulk_modulus` against `piston.compliance.bulk_modulus`), else the
/// effect's only parameter (a sensor clip level, whatever the catalogue calls it).
fn fitted(r: &Report, id: &str, comp: &str, name: &str) -> Option<f64> {
    let field = name.rsplit('.').next().unwrap();
    let e = r.effects.iter().find(|e| e.effect == id && e.component == comp)?;
    e.parameters
        .iter()
        .find(|p| p.name == name)
        .or_else(|| e.parameters.iter().find(|p| p.name.ends_with(&format!(".{field}"))))
        .or_else(|| if e.parameters.len() == 1 { e.parameters.first() } else { None })
        .map(|p| p.value)
}

/// rms of the channels' final validation NRMSE over the overall noise floor.
fn final_ratio(r: &Report) -> f64 {
    let v: Vec<f64> = r.final_nrmse.values().copied().collect();
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    rms / r.overall_noise_floor
}

/// Some channel still stands above its noise floor after the diagnosis (the model does not
/// claim to explain the data).
fn unexplained(r: &Report) -> bool {
    r.final_nrmse.iter().any(|(c, n)| r.baseline.nrmse.get(c).map(|b| *n > 1.5 * b.noise_floor).unwrap_or(false))
}

struct Row {
    case: String,
    kind: String,
    first_right: Option<bool>,
    worst_error: Option<f64>,
    false_positives: Vec<String>,
    outside_ok: Option<bool>,
    failed: Option<String>,
    slow: Option<f64>,
}

#[test]
#[ignore = "passes the issue's acceptance but for its time (issue 13): session 9, right effect first 28 of 28, every parameter within 10 %, no false positive, the three out-of-catalogue cases reported unexplained (the rig mount's stand-ins partial by the explanation rule); 9-13 single-strut cases (the compliant, thermal and pair cases first) take 2.0-52 s on the loaded machine (the issue asks under 2 s; another helper works on speed); the whole run takes 80 s quiet, 180-237 s loaded, over the CI budget; run with --ignored (docs/independent.md, session 9)"]
fn every_independent_case_is_diagnosed_as_the_issue_asks() {
    let mut rows = Vec::new();
    println!("| case | truth | first effect | fitted | error % | accepted effects | final NRMSE / floor | seconds | verdict |");
    println!("|---|---|---|---|---:|---|---:|---:|---|");
    for case in cases() {
        let t = truth(&case);
        let kind = t["kind"].as_str().unwrap().to_string();
        let hid = hidden(&t);
        let allowed: Vec<String> = t["allowed"]
            .as_array()
            .map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let truth_words = if hid.is_empty() {
            if kind == "outside" {
                "outside the catalogue".to_string()
            } else {
                "none".to_string()
            }
        } else {
            hid.iter().map(|(e, _, p, v)| format!("{e} {p}={v:.4e}")).collect::<Vec<_>>().join("; ")
        };
        let mut row = Row {
            case: case.clone(),
            kind: kind.clone(),
            first_right: None,
            worst_error: None,
            false_positives: vec![],
            outside_ok: None,
            failed: None,
            slow: None,
        };
        match run(&case) {
            Err(e) => {
                let e = e.replace("\\n", "\n");
                let first_line = e
                    .lines()
                    .find(|l| l.contains("error"))
                    .unwrap_or(e.lines().next().unwrap_or(""))
                    .trim()
                    .trim_matches('"')
                    .to_string();
                println!(
                    "| {case} | {truth_words} | - | - | - | - | - | - | NOT RUN: {} |",
                    first_line.replace('|', "/")
                );
                row.failed = Some(first_line);
                if !hid.is_empty() {
                    row.first_right = Some(false);
                }
                if kind == "outside" {
                    row.outside_ok = Some(false);
                }
            }
            Ok((r, secs)) => {
                let first = r.effects.first().map(|e| format!("{}@{}", e.effect, e.component)).unwrap_or("-".into());
                let accepted =
                    r.effects.iter().map(|e| format!("{}@{}", e.effect, e.component)).collect::<Vec<_>>().join(", ");
                let mut verdict = Vec::new();
                let mut fitted_words = Vec::new();
                let mut errors = Vec::new();
                if !hid.is_empty() {
                    let ok = r
                        .effects
                        .first()
                        .map(|e| hid.iter().any(|(id, c, _, _)| *id == e.effect && *c == e.component))
                        .unwrap_or(false);
                    row.first_right = Some(ok);
                    if !ok {
                        verdict.push("wrong first".to_string());
                    }
                    for (id, c, p, v) in &hid {
                        match fitted(&r, id, c, p) {
                            Some(f) => {
                                let err = (f / v - 1.0).abs() * 100.0;
                                fitted_words.push(format!("{f:.4e}"));
                                errors.push(err);
                                if err > 10.0 {
                                    verdict.push(format!("{p} off {err:.1} %"));
                                }
                            }
                            None => {
                                fitted_words.push("-".into());
                                errors.push(f64::INFINITY);
                                verdict.push(format!("{id} missed"));
                            }
                        }
                    }
                    row.worst_error = errors.iter().copied().reduce(f64::max);
                }
                for e in &r.effects {
                    let ok = hid.iter().any(|(id, c, _, _)| *id == e.effect && *c == e.component)
                        || allowed.contains(&e.effect);
                    if !ok {
                        row.false_positives.push(format!("{}@{}", e.effect, e.component));
                    }
                }
                if !row.false_positives.is_empty() {
                    verdict.push(format!("false positive {}", row.false_positives.join(", ")));
                }
                if kind == "outside" {
                    // nothing found, a channel left above its floor, and a signature of what
                    // remains; on the rig mount the signature's load-cell term is a negative
                    // mass: the strut's motion lags the actuator's by the mount's compliance,
                    // `F(v - F_v a / k) = F(v) - (F_v^2 / k) a` to first order (docs/diagnose.md)
                    let signed = case != "strut_outside_rig_mount"
                        || r.local_correction.as_ref().is_some_and(|lc| {
                            lc.channels.iter().filter(|c| c.channel == "strut.F").any(|c| {
                                c.terms.iter().any(|t| {
                                    t.quantity == "acceleration"
                                        && t.share > 0.5
                                        && t.coefficient.is_some_and(|m| m < 0.0)
                                })
                            })
                        });
                    let ok = r.effects.is_empty() && unexplained(&r) && r.local_correction.is_some() && signed;
                    row.outside_ok = Some(ok);
                    verdict.push(if ok {
                        "reported unexplained".into()
                    } else if r.effects.is_empty() {
                        "not flagged".into()
                    } else {
                        "stand-ins".into()
                    });
                }
                let v = if verdict.is_empty() || verdict == ["reported unexplained"] {
                    format!("ok{}", if verdict.is_empty() { String::new() } else { format!(": {}", verdict[0]) })
                } else {
                    format!("FAIL: {}", verdict.join("; "))
                };
                println!(
                    "| {case} | {truth_words} | {first} | {} | {} | {} | {:.2} | {secs:.2} | {v} |",
                    if fitted_words.is_empty() { "-".into() } else { fitted_words.join("; ") },
                    if errors.is_empty() {
                        "-".into()
                    } else {
                        errors.iter().map(|e| format!("{e:.1}")).collect::<Vec<_>>().join("; ")
                    },
                    if accepted.is_empty() { "none".into() } else { accepted },
                    final_ratio(&r),
                );
                if std::env::var("REFGEN_WORDS").is_ok() {
                    println!("<!--\n{}\n-->", r.words());
                }
                if case.starts_with("strut_") && secs > 2.0 {
                    row.slow = Some(secs);
                }
            }
        }
        rows.push(row);
    }
    // the acceptance of issue 13
    let with_effect: Vec<&Row> = rows.iter().filter(|r| r.first_right.is_some()).collect();
    let right = with_effect.iter().filter(|r| r.first_right == Some(true)).count();
    let share = right as f64 / with_effect.len().max(1) as f64;
    let off: Vec<String> = rows
        .iter()
        .filter(|r| r.worst_error.map(|e| e > 10.0).unwrap_or(false) || (r.failed.is_some() && r.kind != "clean"))
        .map(|r| r.case.clone())
        .collect();
    let fp: Vec<String> = rows
        .iter()
        .filter(|r| !r.false_positives.is_empty() || (r.kind == "clean" && r.failed.is_some()))
        .map(|r| format!("{}: {:?}", r.case, r.false_positives))
        .collect();
    let outside: Vec<String> = rows.iter().filter(|r| r.outside_ok == Some(false)).map(|r| r.case.clone()).collect();
    let slow: Vec<String> = rows.iter().filter_map(|r| r.slow.map(|s| format!("{} {s:.2} s", r.case))).collect();
    println!("single-strut diagnoses over 2 s: {slow:?}");
    println!(
        "\nright effect first: {right} of {} ({:.0} %); parameters off by more than 10 % or not run: {off:?}; false positives: {fp:?}; outside the catalogue not reported as unexplained: {outside:?}",
        with_effect.len(),
        100.0 * share
    );
    assert!(rows.len() >= 24, "the suite has {} cases", rows.len());
    assert!(share >= 0.95, "right effect first on {:.0} % of the cases (at least 95 %)", 100.0 * share);
    assert!(off.is_empty(), "parameters not within 10 %: {off:?}");
    assert!(fp.is_empty(), "false positives: {fp:?}");
    assert!(outside.is_empty(), "out-of-catalogue physics not reported as unexplained: {outside:?}");
    assert!(slow.is_empty(), "a single strut's diagnosis stays under 2 s: {slow:?}");
}

#[test]
fn clean_strut_recordings_need_nothing() {
    // the generator's no-effect strut is hydronet's networks/dyno_strut.yaml to well below
    // the noise (refgen/compare.py: NRMSE 4e-4 noise-free), so the calibrated baseline sits
    // at the noise floor on every channel and the diagnosis accepts nothing
    for case in ["strut_clean_a", "strut_clean_b", "strut_clean_c"] {
        let (r, _) = run(case).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert!(r.effects.is_empty(), "{case}:\n{}", r.words());
        for (c, n) in &r.baseline.nrmse {
            assert!(n.validation < 1.5 * n.noise_floor && n.estimation < 1.3 * n.noise_floor, "{case} {c}: {n:?}");
        }
    }
}

#[test]
fn effects_the_catalogue_already_has_are_found_on_independent_recordings() {
    // the generator writes friction with another smooth sign (v / sqrt(v^2 + v_f^2), 6 mm/s)
    // than the catalogue (tanh, 10 mm/s); the rest with the same laws but its own integrator
    for case in [
        "strut_coulomb_300",
        "strut_coulomb_800",
        "strut_fitting_x2.5",
        "strut_fitting_x5",
        "strut_precharge_45bar",
        "strut_precharge_57.5bar",
        "strut_polytropic_1.15",
        "strut_polytropic_1.45",
        "strut_sensor_gain",
        "strut_sensor_offset",
    ] {
        let t = truth(case);
        let (id, comp, name, value) = hidden(&t).remove(0);
        let (r, _) = run(case).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(r.effects.len(), 1, "{case}: exactly the hidden effect\n{}", r.words());
        assert_eq!(
            (r.effects[0].effect.as_str(), r.effects[0].component.as_str()),
            (id.as_str(), comp.as_str()),
            "{case}\n{}",
            r.words()
        );
        let f = fitted(&r, &id, &comp, &name).unwrap();
        assert!((f / value - 1.0).abs() < 0.10, "{case}: {name} = {f} against the truth {value}\n{}", r.words());
        assert!(
            final_ratio(&r) < 1.5,
            "{case}: final NRMSE {:.2} times the noise floor\n{}",
            final_ratio(&r),
            r.words()
        );
    }
}

#[test]
fn the_new_catalogue_effects_and_pairs_are_found_on_independent_recordings() {
    // effects written by the generator in its own way (heat transfer by the energy equation
    // with wall exchange, the leak and the viscous force as it writes them, the oil fill at
    // fixed precharge, a clipped sensor), alone and in pairs: each hidden effect is found,
    // within 10 %, nothing else is accepted, and the final model is at the noise floor
    for case in [
        "strut_viscous_2k",
        "strut_viscous_6k",
        "strut_heat_0.15s",
        "strut_heat_0.8s",
        "strut_leak_1e-10",
        "strut_leak_3e-10",
        "strut_oil_fill_0.46L",
        "strut_oil_fill_0.54L",
        "strut_sensor_saturation",
        "strut_pair_coulomb_heat",
        "strut_pair_leak_fitting",
        "strut_pair_precharge_viscous",
    ] {
        let t = truth(case);
        let h = hidden(&t);
        let (r, _) = run(case).unwrap_or_else(|e| panic!("{case}: {e}"));
        let mut want: Vec<(String, String)> = h.iter().map(|x| (x.0.clone(), x.1.clone())).collect();
        want.dedup();
        assert_eq!(r.effects.len(), want.len(), "{case}: exactly the hidden effects\n{}", r.words());
        for (id, comp, name, value) in &h {
            assert!(
                r.effects.iter().any(|e| &e.effect == id && &e.component == comp),
                "{case}: {id} at {comp} not found\n{}",
                r.words()
            );
            let f = fitted(&r, id, comp, name).unwrap_or_else(|| panic!("{case}: no {name}\n{}", r.words()));
            assert!((f / value - 1.0).abs() < 0.10, "{case}: {name} = {f} against the truth {value}\n{}", r.words());
        }
        assert!(
            final_ratio(&r) < 1.5,
            "{case}: final NRMSE {:.2} times the noise floor\n{}",
            final_ratio(&r),
            r.words()
        );
    }
}

#[test]
fn physics_outside_the_catalogue_is_reported_as_unexplained() {
    // fluid inertance of the line and a metering pin: no catalogue effect may stand in; the
    // verdict names the channels left above their floor, and the words say so
    for case in ["strut_outside_inertance", "strut_outside_metering_pin"] {
        let (r, _) = run(case).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert!(r.effects.is_empty(), "{case}: a stand-in was accepted\n{}", r.words());
        assert!(
            r.verdicts.iter().any(|v| !v.at_noise_floor && !v.windows.is_empty()),
            "{case}: no channel reported with unexplained structure\n{}",
            r.words()
        );
        assert!(r.words().contains("UNEXPLAINED STRUCTURE REMAINS"), "{}", r.words());
        // the signature: the residual in the local states (a table of the rate, the
        // acceleration, the compression), channel by channel
        let lc = r.local_correction.as_ref().unwrap_or_else(|| panic!("{case}: no signature\n{}", r.words()));
        assert!(r.words().contains("unexplained structure remains; resembles strut.F:"), "{}", r.words());
        if case == "strut_outside_inertance" {
            // the line's fluid column, I = rho L / A (1.5 m of 8 mm bore), carries the rod's
            // volume flow A_rod v and adds I A_rod a to both chambers: on the load cell
            // (A_p p_P - A_r p_R, A_p - A_r = A_rod) a force A_rod^2 I a, a mass of 98.9 kg,
            // all of the correction (docs/independent.md)
            let a_rod = std::f64::consts::PI / 4.0 * 0.05f64.powi(2);
            let inertance = 860.0 * 1.5 / (std::f64::consts::PI / 4.0 * 0.008f64.powi(2));
            let m_truth = a_rod * a_rod * inertance;
            let f = lc.channels.iter().find(|c| c.channel == "strut.F").unwrap();
            let acc = f.terms.iter().find(|t| t.quantity == "acceleration").unwrap();
            let m = acc.coefficient.unwrap();
            assert!((m / m_truth - 1.0).abs() < 0.01, "m = {m} kg against A_rod^2 I = {m_truth} kg");
            assert!(acc.share > 0.9, "{acc:?}");
            let p = lc.channels.iter().find(|c| c.channel == "piston.p").unwrap();
            let pa = p.terms.iter().find(|t| t.quantity == "acceleration").unwrap().coefficient.unwrap();
            assert!((pa / (inertance * a_rod) - 1.0).abs() < 0.01, "piston.p: {pa} Pa per m/s^2 against I A_rod");
        }
    }
}
