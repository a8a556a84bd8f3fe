//! What drives a simulation: cylinder motion, valve currents, pump flows and boundary
//! pressures against time.
//!
//! A [`Signal`] gives a value and its rate at an instant. Cylinder signals are displacements
//! (compression positive, from the static position, m) with their velocity; control signals
//! are valve currents (A) or a pump's set flow (m^3/s), boundary signals pressures (Pa; their
//! rates unused).
//!
//! # Drive anything: recording channels `ITEM.FIELD`
//! A recording channel named `ITEM.FIELD`, with a unit of the field's dimension, drives that
//! field of the flattened circuit in time ([`drive_from_recording`], [`drive_target`]):
//!
//! | channel | drives | unit |
//! |---|---|---|
//! | `CYL.x`, `CYL.v` | a cylinder's compression and its rate (`v` optional) | length, velocity |
//! | `CYL.force` | the force on a cylinder that carries a mass (`load_mass`), compression positive | force |
//! | `VALVE.current`, `GROUP.current` | a valve's (every member's) solenoid current | current |
//! | `PUMP.flow` | a pump's set flow (times its `flow_scale`; held from sample to sample with the pump's `hold: true`) | flow |
//! | `NODE.pressure` | a boundary node's pressure | pressure |
//!
//! # A cylinder driven by a force against a mass
//! A cylinder with a `load_mass` (a mass on a rig) is not moved by the drive: its compression
//! `x` and rate `v` are states of the simulation, integrated with the hydraulic force,
//! ```text
//! m dv/dt = F_drive(t) + m g_load + F_preload - F_cyl(p, x, v),    dx/dt = v
//! ```
//! `F_cyl` the cylinder's total force along its axis (extension positive: `A_piston p_piston
//! - A_ring p_rod` plus the additional forces of section 3.3.2), `F_drive` the recording's
//! `CYL.force` (compression positive; 0 without one), `g_load` = `load_gravity`, `F_preload` =
//! `load_preload`, from `x = position`, `v = velocity` at the start. For such a cylinder the
//! [`Drive::cylinders`] entry is the force `F_drive` (N), and its `CYL.x`/`CYL.v` channels are
//! not inputs (measured outputs). A `CYL.force` channel on a cylinder without `load_mass` is
//! refused, with the cylinder's file:line:column.
//!
//! Every other numeric field a kind declares (a tank's `area`, an orifice's `area`, a
//! cylinder's `stroke`, ...) is a parameter, fixed over a run: a channel naming one is
//! refused with the reason ([`drive_target`] gives the error; an experiment's `drive:` list
//! reports it at its file:line:column), and channels that name no field (`tank.p`, measured
//! outputs) are not inputs.
//!
//! # Synthetic inputs (`--input` of `hydronet simulate`)
//! `[CYLINDER=]SPEC`, without `CYLINDER=` for every cylinder:
//! - `sine:AMPLITUDE:FREQUENCY[:PHASE_DEG]`: `x = A sin(2 pi f t + phase)`;
//! - `sweep:AMPLITUDE:F0:F1`: linear chirp from `f0` to `f1` over the simulated duration;
//! - `step:AMPLITUDE[:TIME[:RISE]]`: a raised-cosine step of `RISE` (default 20 ms) at `TIME`
//!   (default 0.1 s);
//! - `event:AMPLITUDE[:TIME[:DURATION]]`: a ramp-like event, the wheel running over a ramp:
//!   one raised-cosine compression pulse `x = A (1 - cos(2 pi tau/d))/2` of duration `d`
//!   (default 0.3 s, a 6 m ramp at 77 km/h) starting at `TIME` (default 0.1 s).
//!
//! Amplitudes take units (`20 mm`), frequencies `Hz`, times `s`.

use crate::components::pump;
use crate::model::{node_kind_spec, Circuit, NodeId, CYLINDER_PARAMS};
use crate::recording::Recording;
use crate::units::{parse_as, Dim};
use std::f64::consts::PI;

/// A value against time.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    Constant(f64),
    Sine {
        amplitude: f64,
        frequency: f64,
        phase: f64,
    },
    /// Linear chirp from `f0` to `f1` over `[0, duration]`.
    Sweep {
        amplitude: f64,
        f0: f64,
        f1: f64,
        duration: f64,
    },
    Step {
        amplitude: f64,
        time: f64,
        rise: f64,
    },
    Event {
        amplitude: f64,
        time: f64,
        duration: f64,
    },
    /// Samples: linear interpolation of `x`; the rate is `v` interpolated when given,
    /// otherwise the slope of the sampling interval (so integrating it gives `x` back).
    Samples {
        t: Vec<f64>,
        x: Vec<f64>,
        v: Option<Vec<f64>>,
    },
    /// Samples held: `x[i]` from `t[i]` until `t[i+1]` (a DAQ's zero-order hold; a pump with
    /// `hold: true`), rate 0. The interval is the one containing `t_lo`, so a step from a
    /// sample instant sees that sample's value at all its stages, also at its end.
    Held {
        t: Vec<f64>,
        x: Vec<f64>,
    },
}

impl Signal {
    /// Value and rate at `t`. `t_lo` (at most `t`) picks the sampling interval of a
    /// [`Signal::Samples`]: the one containing `t_lo`, so that every stage of an integration
    /// step from `t_lo` sees the same interval's slope, also at its end.
    pub fn eval(&self, t: f64, t_lo: f64) -> (f64, f64) {
        match self {
            Signal::Constant(c) => (*c, 0.0),
            Signal::Sine { amplitude, frequency, phase } => {
                let w = 2.0 * PI * frequency;
                let (s, c) = (w * t + phase).sin_cos();
                (amplitude * s, amplitude * w * c)
            }
            Signal::Sweep { amplitude, f0, f1, duration } => {
                let k = (f1 - f0) / duration.max(1e-12);
                let phase = 2.0 * PI * (f0 * t + 0.5 * k * t * t);
                let w = 2.0 * PI * (f0 + k * t);
                (amplitude * phase.sin(), amplitude * w * phase.cos())
            }
            Signal::Step { amplitude, time, rise } => {
                let tau = t - time;
                if tau <= 0.0 {
                    (0.0, 0.0)
                } else if tau >= *rise {
                    (*amplitude, 0.0)
                } else {
                    let a = PI * tau / rise;
                    (amplitude * 0.5 * (1.0 - a.cos()), amplitude * 0.5 * PI / rise * a.sin())
                }
            }
            Signal::Event { amplitude, time, duration } => {
                let tau = t - time;
                if tau <= 0.0 || tau >= *duration {
                    (0.0, 0.0)
                } else {
                    let a = 2.0 * PI * tau / duration;
                    (amplitude * 0.5 * (1.0 - a.cos()), amplitude * PI / duration * a.sin())
                }
            }
            Signal::Held { t: ts, x } => {
                if ts.is_empty() {
                    return (0.0, 0.0);
                }
                let i = ts.partition_point(|&s| s <= t_lo).saturating_sub(1).min(ts.len() - 1);
                (x[i], 0.0)
            }
            Signal::Samples { t: ts, x, v } => {
                let n = ts.len();
                if n == 0 {
                    return (0.0, 0.0);
                }
                if n == 1 {
                    return (x[0], 0.0);
                }
                // interval i: [ts[i], ts[i+1]] containing t_lo; on a uniform grid (a
                // recording) the proportional guess is right, else a binary search
                let span = ts[n - 1] - ts[0];
                let guess = if span > 0.0 {
                    (((t_lo - ts[0]) / span * (n - 1) as f64).max(0.0) as usize).min(n - 2)
                } else {
                    0
                };
                let i = if ts[guess] <= t_lo && t_lo < ts[guess + 1] {
                    guess
                } else {
                    ts.partition_point(|&s| s <= t_lo).saturating_sub(1).min(n - 2)
                };
                let dt = ts[i + 1] - ts[i];
                let slope = (x[i + 1] - x[i]) / dt;
                let s = ((t - ts[i]) / dt).clamp(0.0, 1.0);
                let xv = x[i] + slope * (t - ts[i]).clamp(0.0, dt);
                let rate = match v {
                    Some(v) => v[i] + s * (v[i + 1] - v[i]),
                    None => {
                        if t_lo < ts[0] || t_lo > ts[n - 1] {
                            0.0
                        } else {
                            slope
                        }
                    }
                };
                (xv, rate)
            }
        }
    }
}

/// The inputs of a simulation: one motion per cylinder, and controls for some branches and
/// pressures for some boundary nodes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drive {
    /// Displacement (compression positive, m) of every cylinder, in circuit order; for a
    /// cylinder with a load (`load_mass`) the force driving it (N, compression positive).
    pub cylinders: Vec<Signal>,
    /// `(target, signal)`: a target below the circuit's branch count is a branch whose control
    /// (a valve's current, a pump's set flow) follows the signal; `branches.len() + node`
    /// ([`Drive::boundary`]) a boundary node whose pressure does. Others keep theirs.
    pub controls: Vec<(usize, Signal)>,
}

impl Drive {
    /// All cylinders still.
    pub fn still(cylinders: usize) -> Self {
        Drive { cylinders: vec![Signal::Constant(0.0); cylinders], controls: Vec::new() }
    }

    /// The target index of boundary node `node`'s pressure in [`Drive::controls`].
    pub fn boundary(c: &Circuit, node: NodeId) -> usize {
        c.branches.len() + node
    }
}

/// What a recording channel drives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriveTarget {
    /// Cylinder `i`'s compression (`CYL.x`).
    CylinderPosition(usize),
    /// Cylinder `i`'s compression rate (`CYL.v`).
    CylinderVelocity(usize),
    /// The force on cylinder `i`, which carries a mass (`CYL.force`).
    CylinderForce(usize),
    /// Branch `b`'s control: a valve's current, a pump's set flow.
    Control(usize),
    /// Every member of a parallel group with a current (`GROUP.current`).
    GroupCurrent(usize),
    /// A boundary node's pressure.
    Boundary(NodeId),
}

/// What channel `name` (`ITEM.FIELD`) drives in circuit `c`, with the field's dimension.
/// `Ok(None)`: it names no field of the circuit (a measured output such as `tank.p`);
/// `Err`: it names a field that cannot be driven (why, and which can).
pub fn drive_target(c: &Circuit, name: &str) -> Result<Option<(DriveTarget, Dim)>, String> {
    let Some((item, field)) = name.rsplit_once('.') else { return Ok(None) };
    let fixed = |what: String, can: &str| {
        Err(format!("`{name}`: {what} is a parameter, fixed over a run, and cannot be driven ({can})"))
    };
    if let Some(i) = c.cylinder(item) {
        let cy = &c.cylinders[i];
        return match field {
            // a loaded cylinder's motion is its own (states): its x and v are outputs
            "x" | "v" if cy.load.is_some() => Ok(None),
            "x" => Ok(Some((DriveTarget::CylinderPosition(i), Dim::LENGTH))),
            "v" => Ok(Some((DriveTarget::CylinderVelocity(i), Dim::VELOCITY))),
            "force" if cy.load.is_some() => Ok(Some((DriveTarget::CylinderForce(i), Dim::FORCE))),
            "force" => Err(format!("`{name}`: cylinder `{item}` ({}) carries no mass, so a force cannot drive it (add `load_mass: 500 kg` to it, or drive its motion by `{item}.x`)", cy.loc)),
            f if CYLINDER_PARAMS.iter().any(|p| p.name == f) => fixed(format!("the `{f}` of cylinder `{item}`"), &format!("a cylinder is driven by `{item}.x` and `{item}.v`")),
            _ => Ok(None),
        };
    }
    if let Some(b) = c.branch(item) {
        let br = &c.branches[b];
        if field == "current" && br.law.has_current() {
            return Ok(Some((DriveTarget::Control(b), Dim::CURRENT)));
        }
        if br.kind == "pump" && pump::DRIVABLE.contains(&field) {
            return Ok(Some((DriveTarget::Control(b), Dim::FLOW)));
        }
        let declared = crate::components::kind(br.kind).is_some_and(|k| k.params.iter().any(|p| p.name == field));
        if declared {
            let can = match (br.law.has_current(), br.kind) {
                (true, _) => format!("`{item}.current` can"),
                (_, "pump") => format!("`{item}.flow` can"),
                _ => format!("a `{}` has no field that can", br.kind),
            };
            return fixed(format!("the `{field}` of branch `{item}` ({})", br.kind), &can);
        }
        return Ok(None);
    }
    if let Some(g) = c.group(item) {
        return Ok((field == "current" && c.groups[g].members.iter().any(|&m| c.branches[m].law.has_current()))
            .then_some((DriveTarget::GroupCurrent(g), Dim::CURRENT)));
    }
    if let Some(n) = c.node(item) {
        let node = &c.nodes[n];
        let Some(spec) = node_kind_spec(node.kind.name()) else { return Ok(None) };
        if spec.drivable.contains(&field) {
            return Ok(Some((DriveTarget::Boundary(n), Dim::PRESSURE)));
        }
        if crate::model::node_field_spec(node, field).is_some() {
            let can = if spec.drivable.is_empty() {
                format!("a {} has no field that can", spec.name)
            } else {
                format!("`{item}.{}` can", spec.drivable.join("`, `"))
            };
            return fixed(format!("the `{field}` of node `{item}` ({})", spec.name), &can);
        }
    }
    Ok(None)
}

/// The drive a recording gives: `CYL.x` (displacement, compression positive) with `CYL.v`
/// if present (else differentiated), `BRANCH.current` or `GROUP.current` for valve currents,
/// `PUMP.flow` for pump flows and `NODE.pressure` for boundary pressures ([`drive_target`]).
/// Returns the drive and the channels it did not use (those naming a field that cannot be
/// driven with the reason in parentheses). A cylinder without an `x` channel is an error, as
/// is a driving channel whose unit is not of its field's dimension.
pub fn drive_from_recording(c: &Circuit, rec: &Recording) -> Result<(Drive, Vec<String>), String> {
    let mut used = vec![false; rec.channels.len()];
    let mut refused: Vec<(usize, String)> = Vec::new();
    let mut targets: Vec<(usize, DriveTarget)> = Vec::new();
    for (k, ch) in rec.channels.iter().enumerate() {
        match drive_target(c, &ch.name) {
            Ok(Some((t, dim))) => {
                if ch.dim != dim && ch.dim != Dim::DIMENSIONLESS {
                    return Err(format!(
                        "channel `{}` has unit `{}`, which is not a {}",
                        ch.name,
                        ch.unit,
                        dim.name().unwrap_or("quantity of the expected dimension")
                    ));
                }
                targets.push((k, t));
            }
            Ok(None) => {}
            Err(why) => refused.push((k, why)),
        }
    }
    let find = |t: DriveTarget| targets.iter().find(|(_, x)| *x == t).map(|&(k, _)| k);
    let mut drive = Drive::default();
    let mut missing = Vec::new();
    for (i, cy) in c.cylinders.iter().enumerate() {
        if cy.load.is_some() {
            // a force against its mass (none recorded: no force beyond its load)
            let f = find(DriveTarget::CylinderForce(i)).map(|k| {
                used[k] = true;
                Signal::Samples { t: rec.time.clone(), x: rec.channels[k].values.clone(), v: None }
            });
            drive.cylinders.push(f.unwrap_or(Signal::Constant(0.0)));
            continue;
        }
        let Some(kx) = find(DriveTarget::CylinderPosition(i)) else {
            missing.push(format!("`{}.x [mm]`", cy.name));
            continue;
        };
        used[kx] = true;
        let v = find(DriveTarget::CylinderVelocity(i)).map(|kv| {
            used[kv] = true;
            rec.channels[kv].values.clone()
        });
        drive.cylinders.push(Signal::Samples { t: rec.time.clone(), x: rec.channels[kx].values.clone(), v });
    }
    if !missing.is_empty() {
        return Err(format!(
            "the recording has no cylinder displacement {} (channels present: {})",
            missing.join(", "),
            rec.channels.iter().map(|ch| ch.name.as_str()).collect::<Vec<_>>().join(", ")
        ));
    }
    let samples = |k: usize| Signal::Samples { t: rec.time.clone(), x: rec.channels[k].values.clone(), v: None };
    for (b, br) in c.branches.iter().enumerate() {
        // a valve's own channel first, else its group's
        let own = find(DriveTarget::Control(b));
        let group = if br.law.has_current() { br.group.and_then(|g| find(DriveTarget::GroupCurrent(g))) } else { None };
        if let Some(k) = own.or(group) {
            used[k] = true;
            // a pump with `hold: true` holds each recorded sample (zero-order hold)
            let sig = if br.kind == "pump" && br.params.flag("hold") {
                Signal::Held { t: rec.time.clone(), x: rec.channels[k].values.clone() }
            } else {
                samples(k)
            };
            drive.controls.push((b, sig));
        }
    }
    for (n, _) in c.nodes.iter().enumerate() {
        if let Some(k) = find(DriveTarget::Boundary(n)) {
            used[k] = true;
            drive.controls.push((Drive::boundary(c, n), samples(k)));
        }
    }
    let unused = rec
        .channels
        .iter()
        .enumerate()
        .filter(|(k, _)| !used[*k])
        .map(|(k, ch)| match refused.iter().find(|(r, _)| *r == k) {
            Some((_, why)) => format!("{} ({why})", ch.name),
            None => ch.name.clone(),
        })
        .collect();
    Ok((drive, unused))
}

/// Parse a synthetic signal spec (see the module doc); `duration` is the simulated time
/// (for sweeps).
pub fn parse_signal(spec: &str, duration: f64) -> Result<Signal, String> {
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    let num = |k: usize, dim: Dim, default: Option<f64>, what: &str| -> Result<f64, String> {
        match parts.get(k) {
            Some(s) if !s.is_empty() => parse_as(s, dim).map_err(|e| format!("`{spec}`: {what}: {e}; {}", e.help())),
            _ => default.ok_or_else(|| format!("`{spec}`: missing {what}")),
        }
    };
    let sig = match parts[0] {
        "sine" => Signal::Sine {
            amplitude: num(1, Dim::LENGTH, None, "amplitude")?,
            frequency: num(2, Dim::FREQUENCY, None, "frequency")?,
            phase: num(3, Dim::DIMENSIONLESS, Some(0.0), "phase in degrees")?.to_radians(),
        },
        "sweep" => Signal::Sweep {
            amplitude: num(1, Dim::LENGTH, None, "amplitude")?,
            f0: num(2, Dim::FREQUENCY, None, "start frequency")?,
            f1: num(3, Dim::FREQUENCY, None, "end frequency")?,
            duration,
        },
        "step" => Signal::Step { amplitude: num(1, Dim::LENGTH, None, "amplitude")?, time: num(2, Dim::TIME, Some(0.1), "time")?, rise: num(3, Dim::TIME, Some(0.02), "rise time")?.max(1e-6) },
        "event" => Signal::Event { amplitude: num(1, Dim::LENGTH, None, "amplitude")?, time: num(2, Dim::TIME, Some(0.1), "time")?, duration: num(3, Dim::TIME, Some(0.3), "duration")?.max(1e-6) },
        "still" => Signal::Constant(0.0),
        other => return Err(format!("`{spec}`: unknown signal `{other}`; use sine:A:F, sweep:A:F0:F1, step:A[:T[:RISE]], event:A[:T[:DURATION]] or still")),
    };
    Ok(sig)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_derivatives() {
        let sigs = [
            parse_signal("sine:20mm:1.5Hz:30", 2.0).unwrap(),
            parse_signal("sweep:10mm:0.5Hz:5Hz", 2.0).unwrap(),
            parse_signal("step:30mm:0.1s:0.05s", 2.0).unwrap(),
            parse_signal("event:50mm:0.2:0.3", 2.0).unwrap(),
        ];
        for s in &sigs {
            for k in 1..200 {
                let t = k as f64 * 0.0031;
                let h = 1e-6;
                let fd = (s.eval(t + h, t + h).0 - s.eval(t - h, t - h).0) / (2.0 * h);
                assert!((fd - s.eval(t, t).1).abs() < 1e-5, "{s:?} {t}");
            }
        }
        assert!(parse_signal("sine:20mm", 1.0).is_err());
        assert!(parse_signal("wobble:1", 1.0).is_err());
    }

    #[test]
    fn sampled_slope_belongs_to_the_interval_of_the_step() {
        let s = Signal::Samples { t: vec![0.0, 1.0, 2.0], x: vec![0.0, 1.0, 3.0], v: None };
        assert_eq!(s.eval(1.0, 0.0), (1.0, 1.0));
        assert_eq!(s.eval(1.0, 1.0), (1.0, 2.0));
        assert_eq!(s.eval(1.5, 1.0), (2.0, 2.0));
    }

    #[test]
    fn a_held_sample_lasts_until_the_next() {
        let s = Signal::Held { t: vec![0.0, 4.0, 8.0], x: vec![1.0, 3.0, 2.0] };
        assert_eq!(s.eval(0.0, 0.0), (1.0, 0.0));
        // a step from 0 to 4 s sees the first sample at its end
        assert_eq!(s.eval(4.0, 0.0), (1.0, 0.0));
        assert_eq!(s.eval(4.0, 4.0), (3.0, 0.0));
        assert_eq!(s.eval(7.9, 6.0), (3.0, 0.0));
        assert_eq!(s.eval(20.0, 20.0), (2.0, 0.0));
    }
}
