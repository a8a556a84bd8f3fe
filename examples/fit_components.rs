//! Regenerate `components/PART.yaml` for every part recorded in `bench/`, by `hydronet::bench::fit`,
//! and print the replay figures of each recording. With `--plot`, also draw
//! `out/bench/PART__FILE.svg`.
//!
//! ```text
//! cargo run --release --example fit_components [-- --plot]
//! ```

use std::path::Path;

use hydronet::bench::{fit, plot_replay, BenchData, SHIPPED_PARTS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let plot = std::env::args().any(|a| a == "--plot");
    std::fs::create_dir_all(root.join("components"))?;
    if plot {
        std::fs::create_dir_all(root.join("out/bench"))?;
    }
    for (part, kind, files) in SHIPPED_PARTS {
        let data = files.iter().map(|f| BenchData::read(root.join("bench").join(f))).collect::<Result<Vec<_>, _>>()?;
        let fitted = fit(kind, &data)?;
        fitted.write(root.join("components").join(format!("{part}.yaml")))?;
        for d in &data {
            let rep = fitted.replay(d)?;
            print!("{part:10} {:42} nrmse {:.4}  max err {:7.3} bar", rep.file, rep.nrmse, rep.max_abs_error_bar);
            if let (Some(mp), Some(pp)) = (rep.measured_peak_dp_bar, rep.predicted_peak_dp_bar) {
                print!(
                    "  peak {mp:.2}/{pp:.2} bar  decay {:.3}/{:.3} s",
                    rep.measured_decay_time_s.unwrap_or(f64::NAN),
                    rep.predicted_decay_time_s.unwrap_or(f64::NAN)
                );
            }
            println!();
            if plot {
                let stem = Path::new(&rep.file).file_stem().and_then(|s| s.to_str()).unwrap_or("replay").to_string();
                plot_replay(&rep, root.join("out/bench").join(format!("{part}__{stem}.svg")))?;
            }
        }
    }
    Ok(())
}
