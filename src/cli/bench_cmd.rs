//! `hydronet bench fit|replay`: printing over [`hydronet::bench`].
use super::{esc, BenchCommand};
use hydronet::bench::{self, BenchData, BenchError};
use std::path::Path;

/// A bench file, read through the bounded reader ([`hydronet::limits::read_text`]).
fn read_data(path: &Path) -> Result<BenchData, BenchError> {
    let text = hydronet::limits::read_text(path)
        .map_err(|e| BenchError::Io { path: path.display().to_string(), message: e.to_string() })?;
    BenchData::parse(path, &text)
}

pub fn run(cmd: BenchCommand) -> Result<(), String> {
    match cmd {
        BenchCommand::Fit { kind, files, output, mkdir } => {
            hydronet::output::prepare_file(&output, "-o", mkdir)?;
            let data = files.iter().map(|f| read_data(f)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
            let fitted = bench::fit(&kind, &data).map_err(|e| e.to_string())?;
            hydronet::output::write_atomically(&output, |tmp| fitted.write(tmp).map_err(hydronet::output::other))
                .map_err(|e| format!("cannot write `{}`: {e}", output.display()))?;
            println!("wrote {} (component `{}`, kind {})", output.display(), esc(&fitted.name), fitted.kind.name);
            for d in &data {
                let r = fitted.replay(d).map_err(|e| e.to_string())?;
                println!(
                    "  replay {}: {} points, nrmse {:.4}, max |error| {:.3} bar",
                    esc(&r.file),
                    r.points,
                    r.nrmse,
                    r.max_abs_error_bar
                );
            }
            Ok(())
        }
        BenchCommand::Replay { component, file, json, plot, current } => {
            if let Some(p) = &plot {
                hydronet::output::prepare_file(p, "--plot", true)?;
            }
            let comp = hydronet::model::load_component(&component).map_err(|r| r.to_string())?;
            let mut data = read_data(&file).map_err(|e| e.to_string())?;
            if let Some(c) = &current {
                let a = c.si;
                if data.rows.iter().any(|r| r.current.is_some()) {
                    return Err(format!("--current: {} records the current in its `current_ma` column; the column is used, drop --current", file.display()));
                }
                if let Some(h) = data.test_current {
                    if (h - a).abs() > 1e-9 {
                        eprintln!(
                            "note: --current {:.0} mA replaces the {:.0} mA of {}'s header",
                            a * 1e3,
                            h * 1e3,
                            file.display()
                        );
                    }
                }
                data.test_current = Some(a);
            }
            if !data.component.is_empty() && data.component != comp.name {
                eprintln!(
                    "warning: {} records part `{}`, but {} is component `{}`; the replay compares different parts",
                    file.display(),
                    esc(&data.component),
                    component.display(),
                    esc(&comp.name)
                );
            }
            let report = bench::replay_params(comp.kind.name, &comp.params, &data).map_err(|e| e.to_string())?;
            if report.current_guessed() {
                let c = report.current.map(|c| c.current_ma).unwrap_or(f64::NAN);
                return Err(format!(
                    "{}: the recording does not say which solenoid current it was made at (no `current_ma` column, no `# current_ma:` line, no `... 400 mA` in `# test:`), and `{}` is current-controlled; hydronet does not replay it at the component's own {c:.0} mA by guess: give the test's current with `--current 400mA`, or add `# current_ma: 400` to the recording's header",
                    file.display(),
                    esc(&comp.name)
                ));
            }
            if let Some(p) = &plot {
                bench::plot_replay(&report, p).map_err(|e| e.to_string())?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?);
            } else {
                println!(
                    "{} ({}) replayed on {}: {}",
                    esc(&report.component),
                    report.kind,
                    esc(&report.file),
                    esc(&report.test)
                );
                if let Some(note) = report.current_note() {
                    println!("{note}");
                }
                println!("{:>10} {:>12} {:>14} {:>14}", "current", "flow", "measured dp", "model dp");
                println!("{:>10} {:>12} {:>14} {:>14}", "[mA]", "[L/min]", "[bar]", "[bar]");
                for row in &report.rows {
                    let pred = row.predicted_dp_bar.map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into());
                    let cur = row.current_ma.map(|c| format!("{c:.0}")).unwrap_or_else(|| "-".into());
                    println!("{cur:>10} {:>12.3} {:>14.4} {pred:>14}", row.flow_lpm, row.measured_dp_bar);
                }
                println!(
                    "points {}, nrmse {:.4}, max |error| {:.3} bar",
                    report.points, report.nrmse, report.max_abs_error_bar
                );
                if let (Some(m), Some(p)) = (report.measured_peak_dp_bar, report.predicted_peak_dp_bar) {
                    println!("peak dp: measured {m:.2} bar, model {p:.2} bar");
                }
                if let (Some(m), Some(p)) = (report.measured_decay_time_s, report.predicted_decay_time_s) {
                    println!("decay time: measured {m:.3} s, model {p:.3} s");
                }
            }
            Ok(())
        }
    }
}
