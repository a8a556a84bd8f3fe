//! `hydronet bench fit|replay`: printing over [`crate::bench`].
use super::BenchCommand;
use crate::bench::{self, BenchData};

pub fn run(cmd: BenchCommand) -> Result<(), String> {
    match cmd {
        BenchCommand::Fit { kind, files, output } => {
            let data = files.iter().map(BenchData::read).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
            let fitted = bench::fit(&kind, &data).map_err(|e| e.to_string())?;
            crate::output::write_atomically(&output, |tmp| fitted.write(tmp).map_err(crate::output::other)).map_err(|e| format!("cannot write `{}`: {e}", output.display()))?;
            println!("wrote {} (component `{}`, kind {})", output.display(), fitted.name, fitted.kind.name);
            for d in &data {
                let r = fitted.replay(d).map_err(|e| e.to_string())?;
                println!("  replay {}: {} points, nrmse {:.4}, max |error| {:.3} bar", r.file, r.points, r.nrmse, r.max_abs_error_bar);
            }
            Ok(())
        }
        BenchCommand::Replay { component, file, json, plot } => {
            let comp = crate::model::load_component(&component).map_err(|r| r.to_string())?;
            let data = BenchData::read(&file).map_err(|e| e.to_string())?;
            if !data.component.is_empty() && data.component != comp.name {
                eprintln!(
                    "warning: {} records part `{}`, but {} is component `{}`; the replay compares different parts",
                    file.display(),
                    data.component,
                    component.display(),
                    comp.name
                );
            }
            let report = bench::replay_params(comp.kind.name, &comp.params, &data).map_err(|e| e.to_string())?;
            if let Some(p) = &plot {
                bench::plot_replay(&report, p).map_err(|e| e.to_string())?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?);
            } else {
                println!("{} ({}) replayed on {}: {}", report.component, report.kind, report.file, report.test);
                println!("{:>10} {:>12} {:>14} {:>14}", "current", "flow", "measured dp", "model dp");
                println!("{:>10} {:>12} {:>14} {:>14}", "[mA]", "[L/min]", "[bar]", "[bar]");
                for row in &report.rows {
                    let pred = row.predicted_dp_bar.map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into());
                    let cur = row.current_ma.map(|c| format!("{c:.0}")).unwrap_or_else(|| "-".into());
                    println!("{cur:>10} {:>12.3} {:>14.4} {pred:>14}", row.flow_lpm, row.measured_dp_bar);
                }
                println!("points {}, nrmse {:.4}, max |error| {:.3} bar", report.points, report.nrmse, report.max_abs_error_bar);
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
