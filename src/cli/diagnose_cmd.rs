//! `hydronet diagnose EXPERIMENT.yaml [--json R.json] [--write-model FIXED.yaml] [--plots DIR]
//! [--report R.html]`:
//! a thin wrapper over [`hydronet::diagnose`].
use hydronet::diagnose::{self, experiment::Experiment};
use std::path::Path;

pub fn run(
    experiment: &Path,
    json: Option<&Path>,
    write_model: Option<&Path>,
    plots: Option<&Path>,
    report: Option<&Path>,
) -> Result<(), String> {
    let exp = Experiment::load(experiment).map_err(|r| r.to_string())?;
    let model = exp.model()?;
    let d = diagnose::diagnose(&exp, model.as_ref(), &diagnose::Options::default())?;
    print!("{}", hydronet::spec::report::escape_text(&d.report.words()));
    if let Some(p) = json {
        hydronet::output::write_atomically(p, |tmp| std::fs::write(tmp, d.report.json()))
            .map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = write_model {
        model.write(&d.settings, p)?;
        println!("wrote {} (runs with `hydronet simulate`)", p.display());
    }
    // the recording the validation part comes from (the plots and the report show the fit on it)
    let (held_out, validation_path, split) = match &exp.validation {
        diagnose::experiment::Validation::Recording { recording, path } => {
            (recording, Some(path.as_path()), hydronet::html::HeldOut::Recording(path))
        }
        diagnose::experiment::Validation::From(t) => (&exp.recording, None, hydronet::html::HeldOut::From(*t)),
    };
    if let Some(dir) = plots {
        let mut files = diagnose::report::plot_residuals(dir, &d.time, &d.residuals)?;
        // the fit before and after (figures 6.1 / 6.11) over the validation part
        files.extend(diagnose::report::plot_fits(dir, &d.time, &d.residuals, &|n| {
            held_out.channel(n).map(|c| c.values.clone())
        })?);
        println!("wrote {} plot(s) in {}", files.len(), dir.display());
    }
    if let Some(p) = report {
        let mut inputs = vec![exp.path.as_path(), exp.circuit.as_path(), exp.recording_path.as_path()];
        inputs.extend(validation_path);
        inputs.extend(exp.road.as_deref());
        let doc = hydronet::html::diagnose_report(
            &d.report,
            &d.time,
            &d.residuals,
            &|n| held_out.channel(n).map(|c| c.values.clone()),
            split,
            &inputs,
        )?;
        doc.write(p, &super::command_line())?;
        println!("wrote {}", p.display());
    }
    Ok(())
}
