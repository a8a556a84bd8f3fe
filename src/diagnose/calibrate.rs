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

/// Cost reduction the undamped Gauss-Newton step of `j` promises at residual `r`
/// (`g^T (J^T J)^-1 g`, `g = J^T r`).
fn gn_promise(j: &DMatrix<f64>, r: &[f64]) -> f64 {
    let g = j.transpose() * nalgebra::DVector::from_column_slice(r);
    let jtj = j.transpose() * j;
    match jtj.cholesky() {
        Some(c) => g.dot(&c.solve(&g)).max(0.0),
        None => f64::INFINITY,
    }
}

/// A known starting point for [`calibrate_warm`]: the Jacobian (SI, `m x n`, columns in the
/// order of the parameters) and the residual at the start values.
#[derive(Clone, Debug)]
pub struct Warm {
    pub jacobian: DMatrix<f64>,
    pub residual: Vec<f64>,
}

/// Forward-difference step of the fits, relative to `1 + |x|` in scaled units (as in
/// [`calibrate`]: a time simulation's residual needs one above the integrator's noise).
const FD_STEP: f64 = 1e-3;

/// Levenberg-Marquardt from a known Jacobian with Broyden updates: a candidate's trial fit.
///
/// Adding an effect to a fitted model, the Jacobian of the parameters already in it is known
/// (the last fit's) and so is the new parameter's column (the score's probe), as is the
/// residual with the effect absent: the first step costs one simulation instead of `n + 1`.
/// Each step's simulation also updates the Jacobian (Broyden's rank-one secant update,
/// `J += (dr - J dx) dx^T / |dx|^2`); a step that fails on an updated Jacobian recomputes it
/// by forward differences (on `threads` workers) before `lambda` grows, and convergence (the
/// undamped Gauss-Newton step promising less than 1e-3 of the cost) is only declared on a
/// recomputed Jacobian. Without `warm` the first Jacobian is a forward difference. With
/// `final_jacobian` the Jacobian at the result is a forward difference even when the
/// iterations ran out, so the standard errors are those of [`calibrate`].
pub fn calibrate_warm(model: &dyn Model, data: &Data, fixed: &[Setting], params: &[FitParam], max_iterations: usize, warm: Option<&Warm>, threads: usize, final_jacobian: bool) -> Result<Fit, String> {
    let m = data.m_est();
    let n = params.len();
    if n == 0 {
        return calibrate(model, data, fixed, params, max_iterations);
    }
    let sims = std::sync::atomic::AtomicUsize::new(0);
    let scale: Vec<f64> = params.iter().map(|p| p.scale).collect();
    let lo: Vec<f64> = params.iter().map(|p| p.min / p.scale).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.max / p.scale).collect();
    let eval = |xs: &[f64]| -> Option<Vec<f64>> {
        sims.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let xv: Vec<f64> = xs.iter().zip(&scale).map(|(x, s)| x * s).collect();
        let sim = model.simulate(&settings(fixed, params, &xv), &data.est_input).ok()?;
        let mut r = Vec::with_capacity(m);
        data.residual_est(&sim, &mut r).ok()?;
        (r.len() == m && r.iter().all(|v| v.is_finite())).then_some(r)
    };
    // forward differences at x (stepping down at an upper bound), columns in parallel
    let fd = |x: &[f64], r: &[f64]| -> DMatrix<f64> {
        let cols: Vec<usize> = (0..n).collect();
        let out = super::par_map(&cols, threads, |&k| {
            let h = FD_STEP * (1.0 + x[k].abs());
            let mut xp = x.to_vec();
            xp[k] = if x[k] + h <= hi[k] { x[k] + h } else { (x[k] - h).max(lo[k]) };
            let d = xp[k] - x[k];
            if d == 0.0 {
                return vec![0.0; m];
            }
            match eval(&xp) {
                Some(rp) => rp.iter().zip(r).map(|(a, b)| (a - b) / d).collect(),
                None => vec![0.0; m],
            }
        });
        let mut j = DMatrix::zeros(m, n);
        for (k, c) in out.iter().enumerate() {
            j.set_column(k, &nalgebra::DVector::from_column_slice(c));
        }
        j
    };
    let mut x: Vec<f64> = params.iter().enumerate().map(|(k, p)| (p.start / p.scale).clamp(lo[k], hi[k])).collect();
    let (mut r, mut j, mut fresh) = match warm {
        Some(w) if w.jacobian.nrows() == m && w.jacobian.ncols() == n && w.residual.len() == m => {
            let mut j = w.jacobian.clone();
            for k in 0..n {
                for i in 0..m {
                    j[(i, k)] *= scale[k];
                }
            }
            (w.residual.clone(), j, false)
        }
        _ => {
            let r = eval(&x).ok_or("the model does not simulate at the start of the fit")?;
            let j = fd(&x, &r);
            (r, j, true)
        }
    };
    let cost_of = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let mut cost = cost_of(&r);
    let mut lambda = 1e-3;
    let mut it = 0;
    while it < max_iterations {
        it += 1;
        let jt = j.transpose();
        let jtj = &jt * &j;
        let g = &jt * nalgebra::DVector::from_column_slice(&r);
        let mut a = jtj.clone();
        for k in 0..n {
            a[(k, k)] = jtj[(k, k)] * (1.0 + lambda) + lambda * 1e-12;
        }
        let Some(step) = a.clone().cholesky().map(|c| c.solve(&(-&g))).or_else(|| a.lu().solve(&(-&g))) else {
            lambda *= 10.0;
            continue;
        };
        let mut xt: Vec<f64> = (0..n).map(|k| (x[k] + step[k]).clamp(lo[k], hi[k])).collect();
        let mut rt = eval(&xt);
        // a step the model cannot simulate (a bound that is not physical for it) is halved
        // back towards the current point before the damping grows
        let mut halvings = 0;
        while rt.is_none() && halvings < 3 {
            halvings += 1;
            xt = (0..n).map(|k| 0.5 * (x[k] + xt[k])).collect();
            rt = eval(&xt);
        }
        let dx = nalgebra::DVector::from_iterator(n, (0..n).map(|k| xt[k] - x[k]));
        if dx.norm() == 0.0 {
            break;
        }
        if let Some(rt) = &rt {
            // Broyden: the secant of this step, accepted or not, is information
            let dr = nalgebra::DVector::from_column_slice(rt) - nalgebra::DVector::from_column_slice(&r);
            let u = dr - &j * &dx;
            j += &u * dx.transpose() / dx.norm_squared();
        }
        match rt.filter(|rt| cost_of(rt) < cost) {
            Some(rt) => {
                x = xt;
                r = rt;
                cost = cost_of(&r);
                fresh = false;
                lambda = (lambda / 3.0).max(1e-12);
                // converged when the undamped Gauss-Newton step of the (updated) Jacobian
                // promises less than the tolerance: a small gain of a heavily damped step
                // is not convergence
                if gn_promise(&j, &r) < 1e-3 * cost {
                    // converged on an updated Jacobian: check on a recomputed one
                    j = fd(&x, &r);
                    fresh = true;
                    if gn_promise(&j, &r) < 1e-3 * cost {
                        break;
                    }
                }
            }
            None if !fresh => {
                // the updated Jacobian misled: recompute it where we are
                j = fd(&x, &r);
                fresh = true;
            }
            None => {
                lambda *= 4.0;
                if lambda > 1e12 {
                    break;
                }
            }
        }
    }
    if final_jacobian && !fresh {
        j = fd(&x, &r);
    }
    let values: Vec<f64> = x.iter().zip(&scale).map(|(x, s)| x * s).collect();
    for k in 0..n {
        for i in 0..m {
            j[(i, k)] /= scale[k];
        }
    }
    let dof = (m as f64 - n as f64 - data.free_sensor_terms() as f64).max(1.0);
    let s2 = cost / dof;
    let std_errors = match (j.transpose() * &j).try_inverse() {
        Some(inv) => (0..n).map(|k| (inv[(k, k)] * s2).max(0.0).sqrt()).collect(),
        None => vec![f64::NAN; n],
    };
    Ok(Fit { values, std_errors, cost, jacobian: j, residual: r, simulations: sims.into_inner() })
}
