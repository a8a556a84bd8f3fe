//! Measured-versus-modelled plots of a replay, drawn the way thesis figures 4.3-4.18 are:
//! drop against flow (check valve, elbows, fittings, hoses), drop against current with one
//! curve per flow level (NC and relief valves), drop against time (flow steps, figure 4.15).

use std::path::Path;

use plotters::prelude::*;

use super::{BenchError, ReplayReport};

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(0, 0, 0),
];

/// Group by flow level: consecutive sorted flows within 10 % (or 1 L/min) of each other.
pub(crate) fn flow_levels(flows: &[f64]) -> Vec<f64> {
    let mut f: Vec<f64> = flows.to_vec();
    f.sort_by(|a, b| a.total_cmp(b));
    let mut levels: Vec<Vec<f64>> = Vec::new();
    for x in f {
        match levels.last_mut() {
            Some(g) if (x - g[g.len() - 1]).abs() <= (0.1 * x.abs()).max(1.0) => g.push(x),
            _ => levels.push(vec![x]),
        }
    }
    levels.iter().map(|g| g.iter().sum::<f64>() / g.len() as f64).collect()
}

pub(crate) fn level_of(levels: &[f64], x: f64) -> usize {
    levels.iter().enumerate().min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs())).map(|(i, _)| i).unwrap_or(0)
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draw the replay to an SVG file.
pub fn plot_replay(report: &ReplayReport, path: impl AsRef<Path>) -> Result<(), BenchError> {
    let path = path.as_ref();
    draw(report, path).map_err(|e| BenchError::Write { path: path.display().to_string(), message: e })
}

fn draw(rep: &ReplayReport, path: &Path) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let title = format!("{} ({}): {}  nrmse {:.4}", rep.component, rep.kind, rep.file, rep.nrmse);
    let series = rep.rows.iter().all(|r| r.time_s.is_some());
    let currents: Vec<f64> = rep.rows.iter().filter_map(|r| r.current_ma).collect();
    let by_current = !series && currents.len() == rep.rows.len() && {
        let mut c = currents.clone();
        c.sort_by(|a, b| a.total_cmp(b));
        c.dedup();
        c.len() > 2
    };
    let x_of = |r: &super::ReplayPoint| {
        if series {
            r.time_s.unwrap_or(0.0)
        } else if by_current {
            r.current_ma.unwrap_or(0.0)
        } else {
            r.flow_lpm
        }
    };
    let (x0, x1) = range(rep.rows.iter().map(x_of));
    let (y0, y1) = range(rep.rows.iter().flat_map(|r| [Some(r.measured_dp_bar), r.predicted_dp_bar]).flatten());
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let xdesc = if series {
        "time [s]"
    } else if by_current {
        "current [mA]"
    } else {
        "flow [L/min]"
    };
    chart.configure_mesh().x_desc(xdesc).y_desc("pressure drop [bar]").draw().map_err(|e| err(&e))?;

    // groups: one curve per flow level when plotting against current, else one
    let levels =
        if by_current { flow_levels(&rep.rows.iter().map(|r| r.flow_lpm).collect::<Vec<_>>()) } else { vec![0.0] };
    for (gi, level) in levels.iter().enumerate() {
        let color = COLORS[gi % COLORS.len()];
        let mut pts: Vec<&super::ReplayPoint> =
            rep.rows.iter().filter(|r| !by_current || level_of(&levels, r.flow_lpm) == gi).collect();
        pts.sort_by(|a, b| x_of(a).total_cmp(&x_of(b)));
        let name = if by_current { format!("{level:.0} L/min") } else { String::new() };
        let measured: Vec<(f64, f64)> = pts.iter().map(|r| (x_of(r), r.measured_dp_bar)).collect();
        let model: Vec<(f64, f64)> = pts.iter().filter_map(|r| r.predicted_dp_bar.map(|p| (x_of(r), p))).collect();
        if series {
            chart
                .draw_series(LineSeries::new(measured, RGBColor(150, 150, 150).stroke_width(1)))
                .map_err(|e| err(&e))?
                .label("measured")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(150, 150, 150)));
            let c = COLORS[1];
            chart
                .draw_series(LineSeries::new(model, c.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label("model")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        } else {
            chart
                .draw_series(measured.iter().map(|&p| Circle::new(p, 3, color.stroke_width(1))))
                .map_err(|e| err(&e))?
                .label(format!("measured {name}"))
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.stroke_width(1)));
            chart
                .draw_series(LineSeries::new(model, color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(format!("model {name}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
