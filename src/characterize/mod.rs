//! Quasi-static characteristics of a circuit (thesis section 5.2, figures 5.8-5.10): the
//! damping force of every cylinder against its velocity, and the pressure loss of every
//! parallel valve group against its flow, from a sweep of operating points.
//!
//! **Owns:** the sweep (every cylinder of the circuit moved at the same velocity, heave; or
//! the first two in opposite directions, roll), the damping force `F(v) - F(0)` and the
//! CSV and SVG outputs.
//! **Must not:** integrate in time (accumulator states stay at their static values: this
//! is the damping characteristic at the static position, as figure 5.9 shows it).
//!
//! Each point is one network solve, warm-started from the previous velocity, so a sweep of a
//! few hundred points takes milliseconds.
//!
//! [`section_5_2`] adds the rest of thesis section 5.1-5.2: accumulator pressure against
//! displacement (fig. 5.5b), spring stiffness, pressure loss and damping force per chamber
//! (5.8-5.10), damping coefficient and ratio by eq. 5.1 (5.11).

pub mod modes;
pub mod section_5_2;
pub use section_5_2::{characteristics, Characteristics, Corner};

use crate::model::Circuit;
use crate::network::{CircuitSolver, Solution};
use crate::solver::SolveError;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

/// How the cylinders move in a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Every cylinder at the same velocity.
    Heave,
    /// Cylinders alternately at `+v` and `-v` (left compresses, right extends).
    Roll,
}

/// One point of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Velocity of the first cylinder, m/s (compression positive).
    pub velocity: f64,
    /// Damping force of each cylinder, `F(v) - F(0)`, N (extension positive, so a damper
    /// resisting compression gives a positive force at positive velocity).
    pub damping_force: Vec<f64>,
    /// Flow and pressure loss of each parallel group, m^3/s and Pa.
    pub group_flow: Vec<f64>,
    pub group_loss: Vec<f64>,
    pub newton_iterations: usize,
    /// Nodes held at the cavitation pressure at this point ([`crate::sim::cavitation`]).
    pub cavitating: Vec<String>,
}

/// A whole sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub motion: Motion,
    pub cylinders: Vec<String>,
    pub groups: Vec<String>,
    pub points: Vec<SweepPoint>,
}

fn velocities_for(c: &Circuit, motion: Motion, v: f64) -> Vec<f64> {
    // roll: the left side compresses where the cylinders name their corners (modes), else
    // the cylinders alternate in circuit order
    let sides: Option<Vec<f64>> =
        c.cylinders.iter().map(|cy| modes::Position::of(&cy.name).map(|p| p.side())).collect();
    if let (Motion::Roll, Some(sides)) = (motion, sides) {
        return sides.iter().map(|s| s * v).collect();
    }
    (0..c.cylinders.len()).map(|i| if motion == Motion::Roll && i % 2 == 1 { -v } else { v }).collect()
}

fn point(c: &Circuit, s: &Solution, base: &[f64], v: f64) -> SweepPoint {
    SweepPoint {
        velocity: v,
        damping_force: s.cylinder_force.iter().zip(base).map(|(f, f0)| f - f0).collect(),
        group_flow: c.groups.iter().map(|g| g.members.iter().map(|&m| s.flow[m]).sum()).collect(),
        group_loss: c.groups.iter().map(|g| s.pressure[g.from] - s.pressure[g.to]).collect(),
        newton_iterations: s.stats.iterations,
        cavitating: Vec::new(),
    }
}

/// A sweep point's solution with the cavitation law ([`crate::sim::cavitation`], floor
/// [`crate::sim::cavitation::CAVITATION_PRESSURE`]): unchanged when no junction or chamber
/// falls below the floor.
pub fn with_cavitation(
    c: &Circuit,
    op: &crate::network::OperatingPoint,
    s: Solution,
) -> Result<crate::sim::cavitation::CavitatingSolution, SolveError> {
    crate::sim::cavitation::solve(c, op, crate::sim::cavitation::CAVITATION_PRESSURE, Some(s))
}

/// Sweep the cylinder velocity from 0 to `v_max` and from 0 to `-v_max` in `steps` steps
/// each, warm-starting every solve from its neighbour.
pub fn sweep(c: &Circuit, motion: Motion, v_max: f64, steps: usize) -> Result<Sweep, SolveError> {
    let mut solver = CircuitSolver::new(c)?;
    let base = solver.solve()?.cylinder_force;
    let mut points = Vec::with_capacity(2 * steps + 1);
    for sign in [-1.0, 1.0] {
        solver.op.cylinder_velocity.iter_mut().for_each(|v| *v = 0.0);
        solver.reset();
        for k in 1..=steps {
            let v = sign * v_max * k as f64 / steps as f64;
            solver.op.cylinder_velocity = velocities_for(c, motion, v);
            let s = solver.solve()?;
            let s = with_cavitation(c, &solver.op, s)?;
            let mut p = point(c, &s.solution, &base, v);
            p.cavitating = s.cavitating.iter().map(|(n, _)| c.nodes[*n].name.clone()).collect();
            points.push(p);
        }
    }
    points.push(SweepPoint {
        velocity: 0.0,
        damping_force: vec![0.0; c.cylinders.len()],
        group_flow: vec![0.0; c.groups.len()],
        group_loss: vec![0.0; c.groups.len()],
        newton_iterations: 0,
        cavitating: Vec::new(),
    });
    points.sort_by(|a, b| a.velocity.total_cmp(&b.velocity));
    Ok(Sweep {
        motion,
        cylinders: c.cylinders.iter().map(|x| x.name.clone()).collect(),
        groups: c.groups.iter().map(|g| g.name.clone()).collect(),
        points,
    })
}

impl Sweep {
    /// Write the sweep as CSV (units in the column names), atomically.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let mut header = vec!["velocity [m/s]".to_string()];
        header.extend(self.cylinders.iter().map(|c| format!("{c}.damping_force [kN]")));
        for g in &self.groups {
            header.push(format!("{g}.flow [L/min]"));
            header.push(format!("{g}.dp [bar]"));
        }
        let rows: Vec<Vec<f64>> = self
            .points
            .iter()
            .map(|p| {
                let mut row = vec![p.velocity];
                row.extend(p.damping_force.iter().map(|x| x / 1e3));
                for (q, dp) in p.group_flow.iter().zip(&p.group_loss) {
                    row.push(q * 6e4);
                    row.push(dp / 1e5);
                }
                row
            })
            .collect();
        write_csv(path, &header, &rows)
    }

    /// Damping force against velocity per cylinder, as thesis figures 5.9-5.10 draw it.
    pub fn plot_damping(&self, path: &Path, title: &str) -> Result<(), String> {
        let series = self
            .cylinders
            .iter()
            .enumerate()
            .map(|(i, name)| {
                (name.clone(), self.points.iter().map(|p| (p.velocity, p.damping_force[i] / 1e3)).collect())
            })
            .collect();
        let panel = Panel {
            x_desc: "cylinder velocity [m/s] (compression positive)".into(),
            y_desc: "damping force [kN]".into(),
            series,
        };
        plot_panels(path, title, &[panel])
    }
}

/// Write a CSV table: a header row, then rows of numbers with six decimals, atomically.
fn write_csv(path: &Path, header: &[String], rows: &[Vec<f64>]) -> std::io::Result<()> {
    crate::output::write_atomically(path, |tmp| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(tmp)?);
        writeln!(f, "{}", header.join(","))?;
        for r in rows {
            let cells: Vec<String> = r.iter().map(|x| format!("{x:.6}")).collect();
            writeln!(f, "{}", cells.join(","))?;
        }
        f.flush()
    })
}

/// One chart of a figure: axis titles and labelled curves.
struct Panel {
    x_desc: String,
    y_desc: String,
    series: Vec<(String, Vec<(f64, f64)>)>,
}

/// The range of the finite values, padded by 5 %.
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        v.filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0)).max(1e-12);
    (lo - pad, hi + pad)
}

/// Draw `panels` side by side under one title into an SVG file, atomically.
fn plot_panels(path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    use crate::output::other;
    crate::output::write_atomically(path, |tmp| {
        let w = 700 * panels.len() as u32;
        let root = SVGBackend::new(tmp, (w.max(900), 600)).into_drawing_area();
        root.fill(&WHITE).map_err(other)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(other)?;
        let areas = root.split_evenly((1, panels.len()));
        let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        for (area, p) in areas.iter().zip(panels) {
            let (x0, x1) = range(p.series.iter().flat_map(|s| s.1.iter().map(|q| q.0)));
            let (y0, y1) = range(p.series.iter().flat_map(|s| s.1.iter().map(|q| q.1)));
            let mut chart = ChartBuilder::on(area)
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(other)?;
            chart.configure_mesh().x_desc(p.x_desc.as_str()).y_desc(p.y_desc.as_str()).draw().map_err(other)?;
            for (i, (label, pts)) in p.series.iter().enumerate() {
                let color = colors[i % colors.len()];
                let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(other)?
                    .label(label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(other)?;
        }
        root.present().map_err(other)
    })
    .map_err(|e| e.to_string())
}
