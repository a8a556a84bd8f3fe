//! A small bounded Levenberg-Marquardt least-squares solver for bench identification.
//!
//! Minimises `sum r_i(x)^2` over a box `lo <= x <= hi`, with a central-difference Jacobian
//! (the residuals are replays of component laws, which have no parameter derivatives) and
//! Marquardt's diagonal scaling. Steps are projected onto the box. The caller scales the
//! parameters to order one (bar, mm^2, L/min), which the finite-difference step assumes.
//! `diagnose` reuses it for calibrating simulations (forward differences, a larger step, and
//! the last Jacobian returned for standard errors).

use nalgebra::{DMatrix, DVector};

/// Options of a fit.
#[derive(Clone, Copy, Debug)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Stop when the cost falls by less than this share in an accepted step.
    pub rel_tolerance: f64,
    /// Finite-difference step, relative: `h = fd_step (1 + |x|)` (default 1e-6; residuals
    /// from a time simulation need a larger one, e.g. 1e-3, above the solver's tolerance).
    pub fd_step: f64,
    /// Central differences (default); `false`: forward differences, half the evaluations.
    pub central: bool,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions { max_iterations: 200, rel_tolerance: 1e-10, fd_step: 1e-6, central: true }
    }
}

/// Result of a fit.
#[derive(Clone, Debug)]
pub struct LmResult {
    pub x: Vec<f64>,
    /// Final `sum r^2`.
    pub cost: f64,
    pub iterations: usize,
    /// The last Jacobian computed (at the start of the last iteration, `m x n`; empty when
    /// no iteration ran): the caller's standard errors come from `(J^T J)^-1 s^2`.
    pub jacobian: DMatrix<f64>,
    /// Residuals at `x`.
    pub residuals: Vec<f64>,
}

/// Minimise `sum r^2`; `f(x, r)` fills the `m` residuals and returns false when it cannot
/// (the step is then rejected).
pub fn minimize(
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    m: usize,
    opts: LmOptions,
    mut f: impl FnMut(&[f64], &mut [f64]) -> bool,
) -> LmResult {
    let n = x0.len();
    let clamp = |x: &mut [f64]| {
        for i in 0..n {
            x[i] = x[i].clamp(lo[i], hi[i]);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut r = vec![0.0; m];
    let cost_of = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    if !f(&x, &mut r) {
        return LmResult { x, cost: f64::INFINITY, iterations: 0, jacobian: DMatrix::zeros(0, 0), residuals: r };
    }
    let mut cost = cost_of(&r);
    let mut lambda = 1e-3;
    let mut j = DMatrix::<f64>::zeros(m, n);
    let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
    let mut trial = vec![0.0; n];
    let mut rt = vec![0.0; m];
    let mut it = 0;
    while it < opts.max_iterations {
        it += 1;
        // Jacobian, central differences (one-sided at a bound)
        for k in 0..n {
            let h = opts.fd_step * (1.0 + x[k].abs());
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] = (x[k] + h).min(hi[k]);
            if opts.central {
                xm[k] = (x[k] - h).max(lo[k]);
            } else if xp[k] == x[k] {
                // at the upper bound: step down
                xm[k] = (x[k] - h).max(lo[k]);
            }
            let d = xp[k] - xm[k];
            let minus_ok = if xm[k] == x[k] {
                rm.copy_from_slice(&r);
                true
            } else {
                f(&xm, &mut rm)
            };
            let plus_ok = if xp[k] == x[k] {
                rp.copy_from_slice(&r);
                true
            } else {
                f(&xp, &mut rp)
            };
            if d <= 0.0 || !plus_ok || !minus_ok {
                for i in 0..m {
                    j[(i, k)] = 0.0;
                }
                continue;
            }
            for i in 0..m {
                j[(i, k)] = (rp[i] - rm[i]) / d;
            }
        }
        let jt = j.transpose();
        let jtj = &jt * &j;
        let g = &jt * DVector::from_column_slice(&r);
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for k in 0..n {
                let d = jtj[(k, k)];
                a[(k, k)] = d + lambda * d.max(1e-12);
            }
            let Some(step) = a.clone().cholesky().map(|c| c.solve(&(-&g))).or_else(|| a.lu().solve(&(-&g))) else {
                lambda *= 10.0;
                continue;
            };
            for k in 0..n {
                trial[k] = x[k] + step[k];
            }
            clamp(&mut trial);
            if f(&trial, &mut rt) {
                let c = cost_of(&rt);
                if c.is_finite() && c < cost {
                    let rel = (cost - c) / cost.max(f64::MIN_POSITIVE);
                    x.copy_from_slice(&trial);
                    r.copy_from_slice(&rt);
                    cost = c;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if rel < opts.rel_tolerance {
                        return LmResult { x, cost, iterations: it, jacobian: j, residuals: r };
                    }
                    break;
                }
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
        if !improved {
            break;
        }
    }
    LmResult { x, cost, iterations: it, jacobian: if it > 0 { j } else { DMatrix::zeros(0, 0) }, residuals: r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_within_bounds() {
        let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let ys: Vec<f64> = ts.iter().map(|t| 3.0 * (-t / 0.7).exp()).collect();
        let res = minimize(&[1.0, 2.0], &[0.0, 0.01], &[10.0, 10.0], ts.len(), LmOptions::default(), |x, r| {
            for (i, t) in ts.iter().enumerate() {
                r[i] = x[0] * (-t / x[1]).exp() - ys[i];
            }
            true
        });
        assert!((res.x[0] - 3.0).abs() < 1e-6 && (res.x[1] - 0.7).abs() < 1e-6, "{:?}", res);
        // a bound holds
        let res = minimize(&[1.0, 2.0], &[0.0, 1.0], &[10.0, 10.0], ts.len(), LmOptions::default(), |x, r| {
            for (i, t) in ts.iter().enumerate() {
                r[i] = x[0] * (-t / x[1]).exp() - ys[i];
            }
            true
        });
        assert_eq!(res.x[1], 1.0);
    }
}
