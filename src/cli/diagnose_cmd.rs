//! `hydronet diagnose EXPERIMENT.yaml [--json R.json] [--write-model FIXED.yaml] [--plots DIR]`:
//! a thin wrapper over [`crate::diagnose`].
use crate::diagnose::{self, experiment::Experiment, model::{CircuitModel, Model}};
use std::path::Path;

pub fn run(experiment: &Path, json: Option<&Path>, write_model: Option<&Path>, plots: Option<&Path>) -> Result<(), String> {
    let exp = Experiment::load(experiment).map_err(|r| r.to_string())?;
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone())?;
    let d = diagnose::diagnose(&exp, &model, &diagnose::Options::default())?;
    print!("{}", d.report.words());
    if let Some(p) = json {
        crate::output::write_atomically(p, |tmp| std::fs::write(tmp, d.report.json())).map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = write_model {
        model.write(&d.settings, p)?;
        println!("wrote {} (runs with `hydronet simulate`)", p.display());
    }
    if let Some(dir) = plots {
        let files = diagnose::report::plot_residuals(dir, &d.time, &d.residuals)?;
        println!("wrote {} plot(s) in {}", files.len(), dir.display());
    }
    Ok(())
}
