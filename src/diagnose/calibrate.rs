//! Calibration: the uncertain model parameters by Levenberg-Marquardt, the sensors' gains and
//! offsets in closed form (variable projection), standard errors from `(J^T J)^-1 s^2`.
//!
//! **Owns:** the measured data of an experiment cut into estimation and validation parts,
//! the sensor step, the weighted residual, the fit ([`crate::bench::lm`] with forward
//! differences) and the parameter uncertainties.
//! **Must not:** choose effects (that is `select`) or know what a parameter means.
//!
//! # Residual
//! For output channel `c` with simulated samples `s_c` and measured `y_c`, the sensor model is
//! `y = g s + o + e` with `g`, `o` free or fixed. For given model parameters the free ones have
//! a closed form (linear least squares on the estimation part), so they are eliminated:
//! the fit only sees `r_c = (y_c - g^(s_c) s_c - o^(s_c)) / sigma_c` (Golub and Pereyra's
//! variable projection). A channel concealed by an undisclosed factor is a channel with a free
//! gain. `sigma_c` is the sensor noise (given, or estimated from the data), so the cost is a
//! chi-square and channels of different units weigh by their noise. The validation part uses
//! the gains and offsets found on the estimation part: the sensor does not change.
//!
//! # Standard errors
//! `cov = (J^T J)^-1 s^2` with `J` the Jacobian of the projected residual (which accounts for
//! the eliminated sensor terms) and `s^2 = RSS / (m - n - n_sensor)`.

use super::experiment::{Experiment, Output, Validation};
use super::model::{Model, Setting};
use super::regimes::{noise_floor, nrmse, std_dev};
use crate::bench::lm::{minimize, LmOptions};
use crate::recording::Recording;
use nalgebra::DMatrix;

/// One compared channel.
#[derive(Clone, Debug)]
pub struct ChannelData {
    pub name: String,
    /// Sensor model (may be changed by a sensor effect).
    pub sensor: Output,
    /// Noise standard deviation used as weight, SI.
    pub sigma: f64,
    /// Measured estimation and validation samples.
    pub y_est: Vec<f64>,
    pub y_val: Vec<f64>,
}

/// The data of an experiment, ready to fit.
#[derive(Clone, Debug)]
pub struct Data {
    pub channels: Vec<ChannelData>,
    /// Drive-only recordings the model simulates for each part.
    pub est_input: Recording,
    pub val_input: Recording,
    /// Indices of the validation samples in the validation simulation.
    pub val_index: Vec<usize>,
}

/// Gains and offsets of every channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensors {
    pub gain: Vec<f64>,
    pub offset: Vec<f64>,
}

/// A recording with only the named channels, cut to `[0, n)` samples.
fn cut(rec: &Recording, names: &[String], n: usize) -> Recording {
    Recording { time: rec.time[..n].to_vec(), channels: rec.channels.iter().filter(|c| names.contains(&c.name)).map(|c| crate::recording::Channel { values: c.values[..n].to_vec(), ..c.clone() }).collect() }
}

impl Data {
    /// Cut the experiment into parts; the noise of each channel from the data unless given.
    pub fn new(exp: &Experiment, model: &dyn Model) -> Result<Data, String> {
        let rec = &exp.recording;
        let drive = exp.drive.clone().unwrap_or_else(|| model.drive_channels(rec));
        for d in &drive {
            if rec.channel(d).is_none() {
                return Err(format!("drive channel `{d}` is not in `{}`", exp.recording_path.display()));
            }
        }
        let (n_est, val_rec, val_index): (usize, &Recording, Vec<usize>) = match &exp.validation {
            Validation::From(t) => {
                let n = rec.time.partition_point(|x| *x < *t);
                if n < 10 || rec.time.len() - n < 10 {
                    return Err(format!("validation_from = {t} s leaves fewer than 10 samples on one side of the split"));
                }
                (n, rec, (n..rec.time.len()).collect())
            }
            Validation::Recording { recording, .. } => (rec.time.len(), recording, (0..recording.time.len()).collect()),
        };
        let mut channels = Vec::new();
        for o in &exp.outputs {
            let m = rec.channel(&o.name).ok_or_else(|| format!("output `{}` is not in the recording", o.name))?;
            let v = val_rec.channel(&o.name).ok_or_else(|| format!("output `{}` is not in the validation recording", o.name))?;
            let y_est = m.values[..n_est].to_vec();
            let y_val: Vec<f64> = val_index.iter().map(|&i| v.values[i]).collect();
            let sigma = o.noise.unwrap_or_else(|| noise_floor(&m.values)).max(1e-9 * std_dev(&m.values)).max(f64::MIN_POSITIVE);
            channels.push(ChannelData { name: o.name.clone(), sensor: o.clone(), sigma, y_est, y_val });
        }
        for d in &drive {
            if val_rec.channel(d).is_none() {
                return Err(format!("drive channel `{d}` is not in the validation recording"));
            }
        }
        Ok(Data { est_input: cut(rec, &drive, n_est), val_input: cut(val_rec, &drive, val_rec.time.len()), val_index, channels })
    }

    /// Number of estimation residuals.
    pub fn m_est(&self) -> usize {
        self.channels.iter().map(|c| c.y_est.len()).sum()
    }

    /// Free sensor terms.
    pub fn free_sensor_terms(&self) -> usize {
        self.channels.iter().map(|c| c.sensor.gain.is_none() as usize + c.sensor.offset.is_none() as usize).sum()
    }

    /// Closed-form gains and offsets on the estimation part for simulation `sim`.
    pub fn sensors(&self, sim: &Recording) -> Result<Sensors, String> {
        let mut s = Sensors { gain: Vec::new(), offset: Vec::new() };
        for c in &self.channels {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            let n = c.y_est.len();
            let (g, o) = fit_sensor(&x[..n], &c.y_est, c.sensor.gain, c.sensor.offset);
            s.gain.push(g);
            s.offset.push(o);
        }
        Ok(s)
    }

    /// Weighted estimation residual of simulation `sim` (sensors eliminated) into `r`.
    pub fn residual_est(&self, sim: &Recording, r: &mut Vec<f64>) -> Result<Sensors, String> {
        let s = self.sensors(sim)?;
        r.clear();
        for (k, c) in self.channels.iter().enumerate() {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            for (i, y) in c.y_est.iter().enumerate() {
                r.push((y - s.gain[k] * x[i] - s.offset[k]) / c.sigma);
            }
        }
        Ok(s)
    }

    /// Weighted validation residual per channel, with the estimation sensors.
    pub fn residual_val(&self, sim: &Recording, s: &Sensors) -> Result<Vec<Vec<f64>>, String> {
        let mut out = Vec::new();
        for (k, c) in self.channels.iter().enumerate() {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            out.push(self.val_index.iter().zip(&c.y_val).map(|(&i, y)| (y - s.gain[k] * x[i] - s.offset[k]) / c.sigma).collect());
        }
        Ok(out)
    }

    /// Per-channel NRMSE on estimation and validation parts.
    pub fn nrmse(&self, est: &Recording, val: &Recording, s: &Sensors) -> (Vec<f64>, Vec<f64>) {
        let mut e = Vec::new();
        let mut v = Vec::new();
        for (k, c) in self.channels.iter().enumerate() {
            let (g, o) = (s.gain[k], s.offset[k]);
            let x = est.channel(&c.name).map(|ch| ch.values.as_slice()).unwrap_or(&[]);
            let fe: Vec<f64> = x.iter().take(c.y_est.len()).map(|x| g * x + o).collect();
            e.push(nrmse(&c.y_est, &fe));
            let x = val.channel(&c.name).map(|ch| ch.values.as_slice()).unwrap_or(&[]);
            let fv: Vec<f64> = self.val_index.iter().map(|&i| g * x.get(i).copied().unwrap_or(f64::NAN) + o).collect();
            v.push(nrmse(&c.y_val, &fv));
        }
        (e, v)
    }

    /// The NRMSE noise alone would give, per channel (validation part).
    pub fn noise_nrmse(&self) -> Vec<f64> {
        self.channels.iter().map(|c| c.sigma / std_dev(&c.y_val).max(f64::MIN_POSITIVE)).collect()
    }
}

/// Least squares `y = g x + o` with `g`/`o` free (`None`) or fixed.
pub fn fit_sensor(x: &[f64], y: &[f64], gain: Option<f64>, offset: Option<f64>) -> (f64, f64) {
    let n = x.len().min(y.len()).max(1) as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    match (gain, offset) {
        (Some(g), Some(o)) => (g, o),
        (Some(g), None) => (g, my - g * mx),
        (None, Some(o)) => {
            let sxx: f64 = x.iter().map(|v| v * v).sum();
            let sxy: f64 = x.iter().zip(y).map(|(a, b)| a * (b - o)).sum();
            (if sxx > 0.0 { sxy / sxx } else { 1.0 }, o)
        }
        (None, None) => {
            let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
            let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
            let g = if sxx > 1e-300 { sxy / sxx } else { 0.0 };
            (g, my - g * mx)
        }
    }
}

/// A parameter being fitted: name, bounds and scale (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct FitParam {
    pub name: String,
    pub start: f64,
    pub min: f64,
    pub max: f64,
    pub scale: f64,
}

/// A finished fit.
#[derive(Clone, Debug)]
pub struct Fit {
    /// Fitted values, SI, in the order of the parameters.
    pub values: Vec<f64>,
    pub std_errors: Vec<f64>,
    /// Estimation cost (weighted RSS).
    pub cost: f64,
    /// Jacobian of the weighted estimation residual with respect to the parameters in SI.
    pub jacobian: DMatrix<f64>,
    pub residual: Vec<f64>,
    pub simulations: usize,
}

/// Settings for parameter values `x` (SI) on top of `fixed`.
pub fn settings(fixed: &[Setting], params: &[FitParam], x: &[f64]) -> Vec<Setting> {
    let mut s: Vec<Setting> = fixed.iter().filter(|f| !params.iter().any(|p| p.name == f.name)).cloned().collect();
    for (p, v) in params.iter().zip(x) {
        s.push(Setting::num(p.name.clone(), *v));
    }
    s
}

/// Fit `params` (with `fixed` settings) on the estimation part.
pub fn calibrate(model: &dyn Model, data: &Data, fixed: &[Setting], params: &[FitParam], max_iterations: usize) -> Result<Fit, String> {
    let m = data.m_est();
    let n = params.len();
    let mut sims = 0usize;
    if n == 0 {
        let sim = model.simulate(fixed, &data.est_input)?;
        let mut r = Vec::new();
        data.residual_est(&sim, &mut r)?;
        let cost = r.iter().map(|v| v * v).sum();
        return Ok(Fit { values: vec![], std_errors: vec![], cost, jacobian: DMatrix::zeros(m, 0), residual: r, simulations: 1 });
    }
    let x0: Vec<f64> = params.iter().map(|p| p.start / p.scale).collect();
    let lo: Vec<f64> = params.iter().map(|p| p.min / p.scale).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.max / p.scale).collect();
    let mut buf = Vec::with_capacity(m);
    let opts = LmOptions { max_iterations, rel_tolerance: 1e-3, fd_step: 1e-3, central: false };
    let res = minimize(&x0, &lo, &hi, m, opts, |xs, r| {
        sims += 1;
        let xv: Vec<f64> = xs.iter().zip(params).map(|(x, p)| x * p.scale).collect();
        let Ok(sim) = model.simulate(&settings(fixed, params, &xv), &data.est_input) else { return false };
        if data.residual_est(&sim, &mut buf).is_err() || buf.len() != r.len() {
            return false;
        }
        r.copy_from_slice(&buf);
        r.iter().all(|v| v.is_finite())
    });
    if !res.cost.is_finite() {
        return Err("the model does not simulate at the start of the fit".into());
    }
    let values: Vec<f64> = res.x.iter().zip(params).map(|(x, p)| x * p.scale).collect();
    let mut j = res.jacobian.clone();
    for (k, p) in params.iter().enumerate() {
        if j.ncols() > k {
            for i in 0..j.nrows() {
                j[(i, k)] /= p.scale;
            }
        }
    }
    let dof = (m as f64 - n as f64 - data.free_sensor_terms() as f64).max(1.0);
    let s2 = res.cost / dof;
    let std_errors = if j.ncols() == n && j.nrows() == m {
        let jtj = j.transpose() * &j;
        match jtj.clone().try_inverse() {
            Some(inv) => (0..n).map(|k| (inv[(k, k)] * s2).max(0.0).sqrt()).collect(),
            None => vec![f64::NAN; n],
        }
    } else {
        vec![f64::NAN; n]
    };
    Ok(Fit { values, std_errors, cost: res.cost, jacobian: j, residual: res.residuals, simulations: sims })
}
