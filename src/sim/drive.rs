//! What drives a simulation: cylinder motion and valve currents against time.
//!
//! A [`Signal`] gives a value and its rate at an instant. Cylinder signals are displacements
//! (compression positive, from the static position, m) with their velocity; control signals
//! are valve currents (A, their rate unused).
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

use crate::units::{parse_as, Dim};
use std::f64::consts::PI;

/// A value against time.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    Constant(f64),
    Sine { amplitude: f64, frequency: f64, phase: f64 },
    /// Linear chirp from `f0` to `f1` over `[0, duration]`.
    Sweep { amplitude: f64, f0: f64, f1: f64, duration: f64 },
    Step { amplitude: f64, time: f64, rise: f64 },
    Event { amplitude: f64, time: f64, duration: f64 },
    /// Samples: linear interpolation of `x`; the rate is `v` interpolated when given,
    /// otherwise the slope of the sampling interval (so integrating it gives `x` back).
    Samples { t: Vec<f64>, x: Vec<f64>, v: Option<Vec<f64>> },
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
                let guess = if span > 0.0 { (((t_lo - ts[0]) / span * (n - 1) as f64).max(0.0) as usize).min(n - 2) } else { 0 };
                let i = if ts[guess] <= t_lo && t_lo < ts[guess + 1] { guess } else { ts.partition_point(|&s| s <= t_lo).saturating_sub(1).min(n - 2) };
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

/// The inputs of a simulation: one motion per cylinder, and currents for some branches.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drive {
    /// Displacement (compression positive, m) of every cylinder, in circuit order.
    pub cylinders: Vec<Signal>,
    /// `(branch, current)`: branches whose current follows a signal (others keep theirs).
    pub controls: Vec<(usize, Signal)>,
}

impl Drive {
    /// All cylinders still.
    pub fn still(cylinders: usize) -> Self {
        Drive { cylinders: vec![Signal::Constant(0.0); cylinders], controls: Vec::new() }
    }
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
}
