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
    /// Estimation samples before this index are simulated but not compared (0: all are).
    pub est_start: usize,
}

/// Gains, offsets and clip levels of every channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensors {
    pub gain: Vec<f64>,
    pub offset: Vec<f64>,
    /// Lower and upper clip levels (SI; infinite: the sensor does not saturate).
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

impl Sensors {
    /// What channel `k`'s sensor reads for a simulated value `s`: `clip(g s + o, lo, hi)`.
    #[inline]
    pub fn reading(&self, k: usize, s: f64) -> f64 {
        (self.gain[k] * s + self.offset[k]).clamp(self.lo[k], self.hi[k])
    }
}

/// A recording with only the named channels, cut to `[0, n)` samples.
fn cut(rec: &Recording, names: &[String], n: usize) -> Recording {
    Recording {
        time: rec.time[..n].to_vec(),
        channels: rec
            .channels
            .iter()
            .filter(|c| names.contains(&c.name))
            .map(|c| crate::recording::Channel { values: c.values[..n].to_vec(), ..c.clone() })
            .collect(),
    }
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
                    return Err(format!(
                        "validation_from = {t} s leaves fewer than 10 samples on one side of the split"
                    ));
                }
                (n, rec, (n..rec.time.len()).collect())
            }
            Validation::Recording { recording, .. } => (rec.time.len(), recording, (0..recording.time.len()).collect()),
        };
        let mut channels = Vec::new();
        for o in &exp.outputs {
            let m = rec.channel(&o.name).ok_or_else(|| format!("output `{}` is not in the recording", o.name))?;
            let v = val_rec
                .channel(&o.name)
                .ok_or_else(|| format!("output `{}` is not in the validation recording", o.name))?;
            let y_est = m.values[..n_est].to_vec();
            let y_val: Vec<f64> = val_index.iter().map(|&i| v.values[i]).collect();
            let sigma =
                o.noise.unwrap_or_else(|| noise_floor(&m.values)).max(1e-9 * std_dev(&m.values)).max(f64::MIN_POSITIVE);
            let mut sensor = o.clone();
            if sensor.offset_tolerance.is_none() {
                // default: 1 % of the channel's measured range
                let (lo, hi) =
                    m.values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
                sensor.offset_tolerance = Some(if hi > lo { DEFAULT_OFFSET_TOLERANCE * (hi - lo) } else { 0.0 });
            }
            channels.push(ChannelData { name: o.name.clone(), sensor, sigma, y_est, y_val });
        }
        for d in &drive {
            if val_rec.channel(d).is_none() {
                return Err(format!("drive channel `{d}` is not in the validation recording"));
            }
        }
        Ok(Data {
            est_input: cut(rec, &drive, n_est),
            val_input: cut(val_rec, &drive, val_rec.time.len()),
            val_index,
            channels,
            est_start: 0,
        })
    }

    /// Number of estimation residuals.
    pub fn m_est(&self) -> usize {
        self.channels.iter().map(|c| c.y_est.len().saturating_sub(self.est_start)).sum()
    }

    /// Free sensor terms (a clip level fitted counts two).
    pub fn free_sensor_terms(&self) -> usize {
        self.channels
            .iter()
            .map(|c| {
                c.sensor.gain.is_none() as usize + c.sensor.offset.is_none() as usize + 2 * c.sensor.clip_free as usize
            })
            .sum()
    }

    /// The same data with only the estimation samples from `a` on compared (the model still
    /// simulates from the start): the second half of a split-half check.
    pub fn from_sample(&self, a: usize) -> Data {
        Data { est_start: a, ..self.clone() }
    }

    /// The same data cut to the first `n` estimation samples (the drive too): the first half
    /// of a split-half check.
    pub fn first_samples(&self, n: usize) -> Data {
        let names: Vec<String> = self.est_input.channels.iter().map(|c| c.name.clone()).collect();
        let n = n.min(self.est_input.time.len());
        let mut d = self.clone();
        d.est_input = cut(&self.est_input, &names, n);
        for c in &mut d.channels {
            c.y_est.truncate(n);
        }
        d
    }

    /// Closed-form gains and offsets on the estimation part for simulation `sim`.
    pub fn sensors(&self, sim: &Recording) -> Result<Sensors, String> {
        let mut s = Sensors { gain: Vec::new(), offset: Vec::new(), lo: Vec::new(), hi: Vec::new() };
        for c in &self.channels {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            let n = c.y_est.len();
            if x.len() < n {
                return Err(format!("the model's `{}` has {} samples, the estimation part {n}", c.name, x.len()));
            }
            let a = self.est_start.min(n);
            let f = fit_channel(&c.sensor, &x[a..n], &c.y_est[a..n], c.sigma);
            s.gain.push(f.gain);
            s.offset.push(f.offset);
            s.lo.push(f.lo);
            s.hi.push(f.hi);
        }
        Ok(s)
    }

    /// Weighted estimation residual of simulation `sim` (sensors eliminated) into `r`.
    pub fn residual_est(&self, sim: &Recording, r: &mut Vec<f64>) -> Result<Sensors, String> {
        let s = self.sensors(sim)?;
        r.clear();
        for (k, c) in self.channels.iter().enumerate() {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            for (i, y) in c.y_est.iter().enumerate().skip(self.est_start) {
                r.push((y - s.reading(k, x[i])) / c.sigma);
            }
        }
        Ok(s)
    }

    /// Weighted validation residual per channel, with the estimation sensors.
    pub fn residual_val(&self, sim: &Recording, s: &Sensors) -> Result<Vec<Vec<f64>>, String> {
        let mut out = Vec::new();
        for (k, c) in self.channels.iter().enumerate() {
            let x = &sim.channel(&c.name).ok_or_else(|| format!("the model has no output `{}`", c.name))?.values;
            out.push(self.val_index.iter().zip(&c.y_val).map(|(&i, y)| (y - s.reading(k, x[i])) / c.sigma).collect());
        }
        Ok(out)
    }

    /// Per-channel NRMSE on estimation and validation parts.
    pub fn nrmse(&self, est: &Recording, val: &Recording, s: &Sensors) -> (Vec<f64>, Vec<f64>) {
        let mut e = Vec::new();
        let mut v = Vec::new();
        for (k, c) in self.channels.iter().enumerate() {
            let x = est.channel(&c.name).map(|ch| ch.values.as_slice()).unwrap_or(&[]);
            let fe: Vec<f64> = x.iter().take(c.y_est.len()).map(|x| s.reading(k, *x)).collect();
            e.push(nrmse(&c.y_est, &fe));
            let x = val.channel(&c.name).map(|ch| ch.values.as_slice()).unwrap_or(&[]);
            let fv: Vec<f64> =
                self.val_index.iter().map(|&i| s.reading(k, x.get(i).copied().unwrap_or(f64::NAN))).collect();
            v.push(nrmse(&c.y_val, &fv));
        }
        (e, v)
    }

    /// The NRMSE noise alone would give, per channel (validation part).
    pub fn noise_nrmse(&self) -> Vec<f64> {
        self.channels.iter().map(|c| c.sigma / std_dev(&c.y_val).max(f64::MIN_POSITIVE)).collect()
    }
}

/// Default tolerance of a calibrated sensor's gain (relative) when a sensor effect frees it.
pub const DEFAULT_GAIN_TOLERANCE: f64 = 0.02;
/// Default tolerance of a calibrated sensor's offset, as a share of the channel's range.
pub const DEFAULT_OFFSET_TOLERANCE: f64 = 0.01;

/// Fewest samples a fitted clip level must hold to be a saturation.
pub const MIN_CLIPPED: usize = 5;
/// Largest spread of the clipped samples about a fitted clip level, in noise standard
/// deviations (a plateau is flat to the noise).
pub const PLATEAU_SIGMAS: f64 = 2.0;

/// A channel's fitted sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorFit {
    pub gain: f64,
    pub offset: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Sums of a least-squares problem `y ~ g x + o` over some samples.
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    n: f64,
    x: f64,
    y: f64,
    xx: f64,
    xy: f64,
    yy: f64,
}

impl Sums {
    /// The sums over every sample.
    fn of(x: &[f64], y: &[f64]) -> Sums {
        let mut s = Sums::default();
        for (a, b) in x.iter().zip(y) {
            s.add(*a, *b);
        }
        s
    }
    fn add(&mut self, x: f64, y: f64) {
        self.n += 1.0;
        self.x += x;
        self.y += y;
        self.xx += x * x;
        self.xy += x * y;
        self.yy += y * y;
    }
    /// Residual sum of squares at `(g, o)`.
    fn rss(&self, g: f64, o: f64) -> f64 {
        self.yy - 2.0 * g * self.xy - 2.0 * o * self.y + g * g * self.xx + 2.0 * g * o * self.x + self.n * o * o
    }
    /// Best `g` for a fixed `o`.
    fn gain_at(&self, o: f64) -> f64 {
        if self.xx > 0.0 {
            (self.xy - o * self.x) / self.xx
        } else {
            1.0
        }
    }
    /// Best `o` for a fixed `g`.
    fn offset_at(&self, g: f64) -> f64 {
        if self.n > 0.0 {
            (self.y - g * self.x) / self.n
        } else {
            0.0
        }
    }
}

/// One coefficient of a sensor in the least-squares step: its range (`(v, v)` fixed,
/// infinite free, a tolerance band otherwise).
fn range(fixed: Option<f64>, band: Option<(f64, f64)>) -> (f64, f64) {
    match (fixed, band) {
        (Some(v), _) => (v, v),
        (None, Some(b)) => b,
        (None, None) => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// Least squares `y = g x + o` with `g` in `gr`, `o` in `or` (a closed interval; equal ends:
/// fixed). A box-constrained quadratic in two unknowns: its minimum is the unconstrained one
/// when that lies in the box, otherwise on an edge, so every candidate is evaluated.
fn fit_box(s: &Sums, gr: (f64, f64), or: (f64, f64)) -> (f64, f64) {
    let (gfix, ofix) = (gr.0 == gr.1, or.0 == or.1);
    let clamp_g = |g: f64| if g.is_finite() { g.clamp(gr.0, gr.1) } else { 1.0f64.clamp(gr.0, gr.1) };
    let clamp_o = |o: f64| if o.is_finite() { o.clamp(or.0, or.1) } else { 0.0f64.clamp(or.0, or.1) };
    let mut cands: Vec<(f64, f64)> = Vec::with_capacity(6);
    if !gfix && !ofix {
        let sxx = s.xx - s.x * s.x / s.n.max(1.0);
        let sxy = s.xy - s.x * s.y / s.n.max(1.0);
        let g = if sxx > 1e-300 { sxy / sxx } else { 0.0 };
        cands.push((g, s.offset_at(g)));
    }
    // edges and fixed coefficients: one fixed at a bound (or its value), the other best
    for g in [gr.0, gr.1].into_iter().filter(|g| g.is_finite()) {
        cands.push((g, clamp_o(s.offset_at(g))));
    }
    for o in [or.0, or.1].into_iter().filter(|o| o.is_finite()) {
        cands.push((clamp_g(s.gain_at(o)), o));
    }
    if cands.is_empty() {
        // both free but degenerate
        return (1.0, s.offset_at(1.0));
    }
    let feasible =
        |(g, o): &(f64, f64)| *g >= gr.0 && *g <= gr.1 && *o >= or.0 && *o <= or.1 && g.is_finite() && o.is_finite();
    cands
        .into_iter()
        .filter(feasible)
        .min_by(|a, b| s.rss(a.0, a.1).total_cmp(&s.rss(b.0, b.1)))
        .unwrap_or((clamp_g(1.0), clamp_o(0.0)))
}

/// Least squares `y = g x + o` with `g`/`o` free (`None`) or fixed.
pub fn fit_sensor(x: &[f64], y: &[f64], gain: Option<f64>, offset: Option<f64>) -> (f64, f64) {
    fit_box(&Sums::of(x, y), range(gain, None), range(offset, None))
}

/// The sensor of one channel fitted to simulated `x` and measured `y`: gain and offset (free,
/// fixed, or free within the tolerance band a sensor effect gives a calibrated sensor), and
/// the clip levels `y = clip(g x + o, lo, hi)` (given, fitted, or none).
///
/// Clip levels are fitted by alternation: the samples the current sensor would clip have the
/// level as their best reading (its least-squares value is their mean), the others give the
/// gain and offset; started from the extremes of the measured series, a level that clips no
/// sample is none. Each pass lowers the residual sum of squares, so it ends (at most 30 passes).
/// A fitted level is a saturation only where the measurements show a plateau: at least
/// [`MIN_CLIPPED`] samples (and 0.5 % of them), whose spread about the level is that of the
/// noise `sigma` (at most [`PLATEAU_SIGMAS`] times it); otherwise the sensor does not clip
/// there, so a clip cannot stand in for a model that misses its peaks.
pub fn fit_channel(o: &Output, x: &[f64], y: &[f64], sigma: f64) -> SensorFit {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let gr = range(o.gain, o.gain_bounds);
    let or = range(o.offset, o.offset_bounds);
    let (mut lo, mut hi) = o.clip.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let fit_inside = |lo: f64, hi: f64, prev: Option<(f64, f64)>| -> (f64, f64) {
        let mut s = Sums::default();
        for (a, b) in x.iter().zip(y) {
            let inside = match prev {
                Some((g, o)) => {
                    let r = g * a + o;
                    r > lo && r < hi
                }
                None => *b > lo && *b < hi,
            };
            if inside {
                s.add(*a, *b);
            }
        }
        if s.n < 2.0 {
            return fit_box(&Sums::of(x, y), gr, or);
        }
        fit_box(&s, gr, or)
    };
    if !o.clip_free && o.clip.is_none() {
        let (g, o) = fit_box(&Sums::of(x, y), gr, or);
        return SensorFit { gain: g, offset: o, lo, hi };
    }
    let rss = |g: f64, off: f64, lo: f64, hi: f64| -> f64 {
        x.iter().zip(y).map(|(a, b)| (b - (g * a + off).clamp(lo, hi)).powi(2)).sum()
    };
    // start: a given clip as it is, a fitted one from no clip at all
    let (mut g, mut off) = fit_inside(lo, hi, None);
    let mut best = (g, off, lo, hi);
    if o.clip_free {
        let (ymin, ymax) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        (lo, hi) = (ymin, ymax);
    }
    let mut best_rss = rss(g, off, best.2, best.3);
    for _ in 0..30 {
        // gain and offset from the samples the sensor does not clip
        (g, off) = fit_inside(lo, hi, Some((g, off)));
        if o.clip_free {
            // each level: the mean of the samples it clips (none clipped: no level)
            let (mut sl, mut nl, mut sh, mut nh) = (0.0, 0usize, 0.0, 0usize);
            for (a, b) in x.iter().zip(y) {
                let r = g * a + off;
                if r <= lo {
                    sl += b;
                    nl += 1;
                } else if r >= hi {
                    sh += b;
                    nh += 1;
                }
            }
            let need = MIN_CLIPPED.max(n / 200);
            lo = if nl >= need { sl / nl as f64 } else { f64::NEG_INFINITY };
            hi = if nh >= need { sh / nh as f64 } else { f64::INFINITY };
            // a plateau: the clipped samples spread as the noise does about the level
            let spread = |level: f64, below: bool| -> f64 {
                let (mut s2, mut k) = (0.0, 0usize);
                for (a, b) in x.iter().zip(y) {
                    let r = g * a + off;
                    if (below && r <= level) || (!below && r >= level) {
                        s2 += (b - level).powi(2);
                        k += 1;
                    }
                }
                (s2 / k.max(1) as f64).sqrt()
            };
            if lo.is_finite() && spread(lo, true) > PLATEAU_SIGMAS * sigma {
                lo = f64::NEG_INFINITY;
            }
            if hi.is_finite() && spread(hi, false) > PLATEAU_SIGMAS * sigma {
                hi = f64::INFINITY;
            }
            if !lo.is_finite() && !hi.is_finite() {
                break;
            }
        }
        let r = rss(g, off, lo, hi);
        if r < best_rss * (1.0 - 1e-12) {
            best_rss = r;
            best = (g, off, lo, hi);
        } else {
            break;
        }
    }
    SensorFit { gain: best.0, offset: best.1, lo: best.2, hi: best.3 }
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
pub fn calibrate(
    model: &dyn Model,
    data: &Data,
    fixed: &[Setting],
    params: &[FitParam],
    max_iterations: usize,
) -> Result<Fit, String> {
    let m = data.m_est();
    let n = params.len();
    let mut sims = 0usize;
    if n == 0 {
        let sim = model.simulate(fixed, &data.est_input)?;
        let mut r = Vec::new();
        data.residual_est(&sim, &mut r)?;
        let cost = r.iter().map(|v| v * v).sum();
        return Ok(Fit {
            values: vec![],
            std_errors: vec![],
            cost,
            jacobian: DMatrix::zeros(m, 0),
            residual: r,
            simulations: 1,
        });
    }
    let x0: Vec<f64> = params.iter().map(|p| p.start / p.scale).collect();
    let lo: Vec<f64> = params.iter().map(|p| p.min / p.scale).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.max / p.scale).collect();
    let mut buf = Vec::with_capacity(m);
    let opts = LmOptions { max_iterations, rel_tolerance: 1e-3, fd_step: model.fd_step(), central: false };
    // every simulation of the fit on the time steps of its start (`Model::simulate_anchored`)
    let starts: Vec<f64> = params.iter().map(|p| p.start).collect();
    let anchor = settings(fixed, params, &starts);
    let free: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
    let res = minimize(&x0, &lo, &hi, m, opts, |xs, r| {
        sims += 1;
        let xv: Vec<f64> = xs.iter().zip(params).map(|(x, p)| x * p.scale).collect();
        let Ok(sim) = model.simulate_fit(&settings(fixed, params, &xv), &anchor, &free, &data.est_input) else {
            return false;
        };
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
pub const FD_STEP: f64 = 1e-3;

/// Levenberg-Marquardt from a known Jacobian with Broyden updates: a candidate's trial fit.
///
/// Adding an effect to a fitted model, the Jacobian of the parameters already in it is known
/// (the last fit's) and so is the new parameter's column (the score's probe), as is the
/// residual with the effect absent: the first step costs one simulation instead of `n + 1`.
/// Each step's simulation also updates the Jacobian (Broyden's rank-one secant update,
/// `J += (dr - J dx) dx^T / |dx|^2`); a step that fails on an updated Jacobian recomputes it
/// by forward differences (on `threads` workers) before `lambda` grows. Convergence is the
/// undamped Gauss-Newton step promising less than 1e-3 of the cost: from `warm` it is
/// declared on the updated Jacobian (a trial's fit; the engine recomputes the Jacobian of the
/// one it accepts, `diagnose()`'s polish, and the next round's trials fit every parameter
/// again from there), otherwise only on a recomputed one. Checking each trial on a
/// recomputed Jacobian cost `n` simulations per trial (78 of the flagship's 489) and moved
/// its fitted values by no more than the tolerance allows (a promise of 1e-3 of chi-square,
/// about 9 units on the flagship: steps of up to 3 standard errors; BENCHMARKS.md, "Session
/// 8: flagship speed"). Without `warm` the first Jacobian is a forward difference. With
/// `final_jacobian` the Jacobian at the result is a forward difference even when the
/// iterations ran out, so the standard errors are those of [`calibrate`].
pub fn calibrate_warm(
    model: &dyn Model,
    data: &Data,
    fixed: &[Setting],
    params: &[FitParam],
    max_iterations: usize,
    warm: Option<&Warm>,
    threads: usize,
    final_jacobian: bool,
) -> Result<Fit, String> {
    calibrate_anchored(model, data, fixed, params, max_iterations, warm, threads, final_jacobian, None)
}

/// [`calibrate_warm`] with every simulation on the time steps of the model at `anchor`
/// ([`Model::simulate_anchored`]; `None`: at the start values). A fit then minimises one
/// smooth function of its parameters: the integrator's step choices, which move with every
/// parameter, would otherwise make the cost jump at the scale of the finite differences
/// (issue 22). The anchor is a pure function of the fit's inputs, so the fit is too.
#[allow(clippy::too_many_arguments)]
///
/// With no anchor given, a fit that moved is finished on the step sequence of its result: the
/// Jacobian recomputed there and up to [`REANCHORED_ITERATIONS`] more steps (the sequence of
/// the start, adapted to other parameters, biases the minimum by about a standard error:
/// `tests/diagnose_vehicle_smooth.rs`).
#[allow(clippy::too_many_arguments)]
pub fn calibrate_anchored(
    model: &dyn Model,
    data: &Data,
    fixed: &[Setting],
    params: &[FitParam],
    max_iterations: usize,
    warm: Option<&Warm>,
    threads: usize,
    final_jacobian: bool,
    anchor: Option<&[Setting]>,
) -> Result<Fit, String> {
    let f =
        calibrate_on(model, data, fixed, params, max_iterations, warm, threads, final_jacobian, anchor, &|c| 1e-3 * c)?;
    let moved = params.iter().zip(&f.values).any(|(p, v)| *v != p.start);
    if anchor.is_some() || max_iterations == 0 || !moved {
        return Ok(f);
    }
    let again: Vec<FitParam> = params.iter().zip(&f.values).map(|(p, v)| FitParam { start: *v, ..p.clone() }).collect();
    // finished to a tenth of a standard error: a Gauss-Newton step promising less than 0.01
    // of chi-square (the first phase stops at 1e-3 of the cost, which on a long recording is
    // a step of a standard error or two)
    let mut g = calibrate_on(
        model,
        data,
        fixed,
        &again,
        REANCHORED_ITERATIONS.min(max_iterations),
        None,
        threads,
        final_jacobian,
        None,
        &|c| (1e-3 * c).min(0.01),
    )?;
    g.simulations += f.simulations;
    Ok(g)
}

/// Iterations of a fit after it moved its anchor to its result ([`calibrate_anchored`]).
pub const REANCHORED_ITERATIONS: usize = 3;

#[allow(clippy::too_many_arguments)]
/// The fit of [`calibrate_anchored`] on one anchor; converged when the undamped Gauss-Newton
/// step promises less than `converged(cost)`.
fn calibrate_on(
    model: &dyn Model,
    data: &Data,
    fixed: &[Setting],
    params: &[FitParam],
    max_iterations: usize,
    warm: Option<&Warm>,
    threads: usize,
    final_jacobian: bool,
    anchor: Option<&[Setting]>,
    converged: &dyn Fn(f64) -> f64,
) -> Result<Fit, String> {
    let m = data.m_est();
    let n = params.len();
    if n == 0 {
        return calibrate(model, data, fixed, params, max_iterations);
    }
    let anchor: Vec<Setting> = match anchor {
        Some(a) => a.to_vec(),
        None => settings(fixed, params, &params.iter().map(|p| p.start).collect::<Vec<f64>>()),
    };
    let sims = std::sync::atomic::AtomicUsize::new(0);
    let free: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
    let fd_step = model.fd_step();
    let scale: Vec<f64> = params.iter().map(|p| p.scale).collect();
    let lo: Vec<f64> = params.iter().map(|p| p.min / p.scale).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.max / p.scale).collect();
    let eval = |xs: &[f64]| -> Option<Vec<f64>> {
        sims.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let xv: Vec<f64> = xs.iter().zip(&scale).map(|(x, s)| x * s).collect();
        let sim = model.simulate_fit(&settings(fixed, params, &xv), &anchor, &free, &data.est_input).ok()?;
        let mut r = Vec::with_capacity(m);
        data.residual_est(&sim, &mut r).ok()?;
        (r.len() == m && r.iter().all(|v| v.is_finite())).then_some(r)
    };
    // forward differences at x (stepping down at an upper bound), columns in parallel
    let fd = |x: &[f64], r: &[f64]| -> DMatrix<f64> {
        let cols: Vec<usize> = (0..n).collect();
        let out = super::par_map(&cols, threads, |&k| {
            let h = fd_step * (1.0 + x[k].abs());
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
                if gn_promise(&j, &r) < converged(cost) {
                    // converged on an updated Jacobian: a warm fit (a candidate's trial)
                    // stops there; any other fit checks on a recomputed one
                    if warm.is_some() {
                        break;
                    }
                    j = fd(&x, &r);
                    fresh = true;
                    if gn_promise(&j, &r) < converged(cost) {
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

#[cfg(test)]
mod sensor_tests {
    use super::*;

    fn series(n: usize) -> Vec<f64> {
        (0..n).map(|i| (i as f64 * 0.013).sin() * 3.0 + 0.4 * (i as f64 * 0.071).cos()).collect()
    }

    /// A small deterministic noise (a linear congruential sequence, zero mean).
    fn noise(n: usize, sd: f64) -> Vec<f64> {
        let mut x: u64 = 12345;
        (0..n)
            .map(|_| {
                let mut s = 0.0;
                for _ in 0..12 {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    s += (x >> 11) as f64 / (1u64 << 53) as f64;
                }
                (s - 6.0) * sd
            })
            .collect()
    }

    #[test]
    fn a_free_sensor_is_the_least_squares_line() {
        let x = series(500);
        let y: Vec<f64> = x.iter().map(|v| 1.7 * v - 0.3).collect();
        let f = fit_channel(&Output { gain: None, offset: None, ..Output::calibrated("c") }, &x, &y, 0.01);
        assert!((f.gain - 1.7).abs() < 1e-12 && (f.offset + 0.3).abs() < 1e-12, "{f:?}");
        assert!(f.lo.is_infinite() && f.hi.is_infinite());
    }

    #[test]
    fn a_calibrated_gain_moves_only_within_its_tolerance() {
        let x = series(500);
        // the data say 1.15: a 2 % band around 1 stops at 1.02, the offset is then the best for it
        let y: Vec<f64> = x.iter().map(|v| 1.15 * v + 0.2).collect();
        let o = Output { gain: None, gain_bounds: Some((0.98, 1.02)), offset: None, ..Output::calibrated("c") };
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!((f.gain - 1.02).abs() < 1e-12, "{f:?}");
        let mean_x = x.iter().sum::<f64>() / x.len() as f64;
        let mean_y = y.iter().sum::<f64>() / y.len() as f64;
        assert!((f.offset - (mean_y - 1.02 * mean_x)).abs() < 1e-9, "{f:?}");
        // inside the band it is the free least-squares value
        let y: Vec<f64> = x.iter().map(|v| 1.01 * v + 0.2).collect();
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!((f.gain - 1.01).abs() < 1e-12 && (f.offset - 0.2).abs() < 1e-12, "{f:?}");
    }

    #[test]
    fn both_terms_bounded_pick_the_best_corner_or_edge() {
        let x = series(400);
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v + 5.0).collect();
        let o = Output {
            gain: None,
            gain_bounds: Some((0.9, 1.1)),
            offset: None,
            offset_bounds: Some((-1.0, 1.0)),
            ..Output::calibrated("c")
        };
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!(f.gain >= 0.9 && f.gain <= 1.1 && f.offset >= -1.0 && f.offset <= 1.0, "{f:?}");
        // no point of the box does better (a grid over it)
        let rss = |g: f64, o: f64| x.iter().zip(&y).map(|(a, b)| (b - g * a - o).powi(2)).sum::<f64>();
        let best = rss(f.gain, f.offset);
        for i in 0..=20 {
            for j in 0..=20 {
                let (g, o) = (0.9 + 0.01 * i as f64, -1.0 + 0.1 * j as f64);
                assert!(rss(g, o) >= best - 1e-9 * best, "({g}, {o}) beats {f:?}");
            }
        }
    }

    #[test]
    fn clip_levels_are_found_where_the_sensor_saturates() {
        let x = series(2000);
        let e = noise(2000, 0.01);
        let y: Vec<f64> = x.iter().zip(&e).map(|(v, n)| (0.8 * v + 0.1).clamp(-1.5, 2.0) + n).collect();
        let o = Output { gain: None, offset: None, clip_free: true, ..Output::calibrated("c") };
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!((f.hi - 2.0).abs() < 0.005 && (f.lo + 1.5).abs() < 0.005, "{f:?}");
        assert!((f.gain - 0.8).abs() < 0.002 && (f.offset - 0.1).abs() < 0.002, "{f:?}");
        // a sensor that does not saturate gets no level that clips a meaningful share
        let y: Vec<f64> = x.iter().zip(&e).map(|(v, n)| 0.8 * v + 0.1 + n).collect();
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!(f.hi.is_infinite() && f.lo.is_infinite(), "{f:?}");
        // nor one that misses its peaks: the peaks are no plateau
        let y: Vec<f64> = x.iter().zip(&e).map(|(v, n)| 0.8 * v + 0.1 + 0.3 * (v / 3.0).powi(8) + n).collect();
        let f = fit_channel(&o, &x, &y, 0.01);
        assert!(f.hi.is_infinite() && f.lo.is_infinite(), "{f:?}");
    }
}
