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
    (0..c.cylinders.len()).map(|i| if motion == Motion::Roll && i % 2 == 1 { -v } else { v }).collect()
}

fn point(c: &Circuit, s: &Solution, base: &[f64], v: f64) -> SweepPoint {
    SweepPoint {
        velocity: v,
        damping_force: s.cylinder_force.iter().zip(base).map(|(f, f0)| f - f0).collect(),
        group_flow: c.groups.iter().map(|g| g.members.iter().map(|&m| s.flow[m]).sum()).collect(),
        group_loss: c.groups.iter().map(|g| s.pressure[g.from] - s.pressure[g.to]).collect(),
        newton_iterations: s.stats.iterations,
    }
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
            points.push(point(c, &s, &base, v));
        }
    }
    points.push(SweepPoint { velocity: 0.0, damping_force: vec![0.0; c.cylinders.len()], group_flow: vec![0.0; c.groups.len()], group_loss: vec![0.0; c.groups.len()], newton_iterations: 0 });
    points.sort_by(|a, b| a.velocity.total_cmp(&b.velocity));
    Ok(Sweep { motion, cylinders: c.cylinders.iter().map(|x| x.name.clone()).collect(), groups: c.groups.iter().map(|g| g.name.clone()).collect(), points })
}

impl Sweep {
    /// Write the sweep as CSV (units in the column names). Written to a temporary file and
    /// renamed, so a failure never leaves half a file.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let tmp = path.with_extension("csv.tmp");
        {
            let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
            let mut header = vec!["velocity [m/s]".to_string()];
            header.extend(self.cylinders.iter().map(|c| format!("{c}.damping_force [kN]")));
            for g in &self.groups {
                header.push(format!("{g}.flow [L/min]"));
                header.push(format!("{g}.dp [bar]"));
            }
            writeln!(f, "{}", header.join(","))?;
            for p in &self.points {
                let mut row = vec![format!("{:.6}", p.velocity)];
                row.extend(p.damping_force.iter().map(|x| format!("{:.6}", x / 1e3)));
                for (q, dp) in p.group_flow.iter().zip(&p.group_loss) {
                    row.push(format!("{:.6}", q * 6e4));
                    row.push(format!("{:.6}", dp / 1e5));
                }
                writeln!(f, "{}", row.join(","))?;
            }
            f.flush()?;
        }
        std::fs::rename(&tmp, path)
    }

    /// Damping force against velocity per cylinder, as thesis figures 5.9-5.10 draw it.
    pub fn plot_damping(&self, path: &Path, title: &str) -> Result<(), String> {
        let tmp = path.with_extension("svg.tmp");
        {
            let root = SVGBackend::new(&tmp, (900, 600)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let vmax = self.points.iter().map(|p| p.velocity.abs()).fold(0.0, f64::max).max(1e-3);
            let fmax = self.points.iter().flat_map(|p| p.damping_force.iter()).map(|f| f.abs() / 1e3).fold(0.0, f64::max).max(1e-3);
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 22))
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(65)
                .build_cartesian_2d(-vmax..vmax, -1.05 * fmax..1.05 * fmax)
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().x_desc("cylinder velocity [m/s] (compression positive)").y_desc("damping force [kN]").draw().map_err(|e| e.to_string())?;
            let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
            for (i, name) in self.cylinders.iter().enumerate() {
                let color = colors[i % colors.len()];
                let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.velocity, p.damping_force[i] / 1e3)).collect();
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        std::fs::rename(&tmp, path).map_err(|e| e.to_string())
    }
}
