//! Smooth building blocks shared by the component laws: a C1 minimum, a C1 smoothstep, the
//! smoothed fourth-root opening of thesis eqs. 4.1 and 4.4, and a pressure-form quadratic
//! loss with a laminar core (and its closed-form inverse).
//!
//! Every function returns its value together with its exact derivative and is finite for
//! every finite argument: the laws built from them can hand Newton an analytic Jacobian
//! without special cases at zero flow or at the end of a valve's stroke.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// C1 minimum of `x` and `cap`: exactly `x` below `cap - w`, exactly `cap` above `cap + w`,
/// a quadratic blend in between (which lies at most `w/4` below the sharp minimum).
/// Returns `(value, d value / d x)`. `w > 0`.
#[inline]
pub fn smooth_min(x: f64, cap: f64, w: f64) -> (f64, f64) {
    let d = x - cap;
    if d <= -w {
        (x, 1.0)
    } else if d >= w {
        (cap, 0.0)
    } else {
        let s = d + w;
        (x - s * s / (4.0 * w), 1.0 - s / (2.0 * w))
    }
}

/// C1 cubic smoothstep from 0 at `x <= a` to 1 at `x >= b` (`a < b`), and its slope.
#[inline]
pub fn smoothstep(x: f64, a: f64, b: f64) -> (f64, f64) {
    if x <= a {
        return (0.0, 0.0);
    }
    if x >= b {
        return (1.0, 0.0);
    }
    let h = b - a;
    let s = (x - a) / h;
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / h)
}

/// Default width of the smoothing at the start of a fourth-root opening, as a fraction of
/// the full-opening argument.
pub const OPENING_START_SMOOTHING: f64 = 1e-4;
/// Default half-width of the C1 blend into the fully open stop.
pub const OPENING_STOP_SMOOTHING: f64 = 0.05;

/// The opening rate of a valve whose stroke follows a fourth-root law (thesis eqs. 4.1 and
/// 4.4): `r = u^(1/4)` for `0 < u <= 1`, closed (`r = 0`) for `u <= 0`, fully open
/// (`r = 1`) beyond. `u` is the driving quantity scaled by the value at which the valve is
/// fully open (a flow for the check valve, a pressure above crack for the relief valves).
///
/// The bare law has an infinite slope at `u = 0` and a kink at `u = 1`. Here the start is
/// written `u^2 / (u^7 + eps^7)^(1/4)`, which is `u^(1/4)` to within 1e-12 relative once
/// `u > 50 eps` and `u^2 / eps^(7/4)` below `eps` (so value and slope vanish at zero, C1),
/// and the stop is a [`smooth_min`] with half-width `w`. The result rises monotonically from
/// 0 to 1. Returns `(r, dr/du)`. `eps > 0`, `0 < w <= 0.1`.
#[inline]
pub fn quarter_root_opening(u: f64, eps: f64, w: f64) -> (f64, f64) {
    if u.is_nan() || u <= 0.0 {
        return (0.0, 0.0);
    }
    // h(u) >= 2^(1/4) (1 + (eps/2)^7)^(-1/4) > 1 + w for u >= 2: fully open, and no overflow.
    if u >= 2.0 {
        return (1.0, 0.0);
    }
    let e7 = eps.powi(7);
    let s = u.powi(7) + e7;
    let s14 = s.sqrt().sqrt();
    let h = u * u / s14;
    let dh = u * (0.25 * u.powi(7) + 2.0 * e7) / (s * s14);
    let (r, dr_dh) = smooth_min(h, 1.0, w);
    (r, dr_dh * dh)
}

/// Pressure-form quadratic with a laminar core: `g(q) = q sqrt(q^2 + q_t^2)`, odd, monotone,
/// slope `q_t` at zero and `2|q|` far from it. A loss `dp = B g(q)` is the turbulent
/// `B q|q|` to within 1 % once `|q| > 7 q_t`. Returns `(g, dg/dq)`. `q_t > 0`.
#[inline]
pub fn smooth_square(q: f64, q_t: f64) -> (f64, f64) {
    // not hypot: same to rounding for flows, a third of the cost on the hot path
    let s = (q * q + q_t * q_t).sqrt();
    (q * s, if s > 0.0 { (2.0 * q * q + q_t * q_t) / s } else { 0.0 })
}

/// Inverse of [`smooth_square`]: the `q` with `q sqrt(q^2 + q_t^2) = y`, in closed form
/// `q = y sqrt(2 / (S + q_t^2))`, `S = sqrt(q_t^4 + 4 y^2)`. Returns `(q, dq/dy)`; the slope
/// is `1/q_t` at zero. `q_t > 0`.
#[inline]
pub fn smooth_square_inverse(y: f64, q_t: f64) -> (f64, f64) {
    let t2 = q_t * q_t;
    let s = t2.hypot(2.0 * y);
    let m = s + t2;
    if !(m > 0.0) {
        return (0.0, 0.0);
    }
    let q = y * (2.0 / m).sqrt();
    let dq = m.sqrt() / (std::f64::consts::SQRT_2 * s.max(f64::MIN_POSITIVE));
    (q, dq)
}

/// Test helper: the analytic partials of a law against central finite differences, with a
/// tolerance that allows for the rounding of the residual (which carries `q` itself).
#[cfg(test)]
pub(crate) fn check_partials(law: &dyn super::BranchLaw, q: f64, dp: f64, input: &super::LawInput, check_q: bool) {
    let e = law.eval(q, dp, input);
    assert!(e.residual.is_finite() && e.d_dq.is_finite() && e.d_ddp.is_finite(), "not finite at q {q} dp {dp}: {e:?}");
    let fd_err = |f: &dyn Fn(f64) -> f64, x: f64, h0: f64, analytic: f64| -> (f64, f64, f64) {
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for h in [h0, h0 * 0.1, h0 * 0.01] {
            let (a, b) = (f(x + h), f(x - h));
            let fd = (a - b) / (2.0 * h);
            let round = 8.0 * f64::EPSILON * (a.abs() + b.abs() + q.abs()) / (2.0 * h);
            let tol = 2e-5 * (fd.abs() + analytic.abs()) + round;
            let err = (fd - analytic).abs() / tol.max(f64::MIN_POSITIVE);
            if err < best.0 {
                best = (err, fd, tol);
            }
        }
        best
    };
    let (err, fd, tol) = fd_err(&|x| law.eval(q, x, input).residual, dp, 1e-6 * (1.0 + dp.abs()), e.d_ddp);
    assert!(err <= 1.0, "d/d(dp) at q {q} dp {dp}: analytic {} vs fd {fd} (tol {tol})", e.d_ddp);
    if check_q {
        let (err, fd, tol) = fd_err(&|x| law.eval(x, dp, input).residual, q, 1e-6 * q.abs().max(1e-12), e.d_dq);
        assert!(err <= 1.0, "d/dq at q {q} dp {dp}: analytic {} vs fd {fd} (tol {tol})", e.d_dq);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn smooth_min_is_c1_and_exact_outside_the_band() {
        assert_eq!(smooth_min(0.5, 1.0, 0.05), (0.5, 1.0));
        assert_eq!(smooth_min(1.5, 1.0, 0.05), (1.0, 0.0));
        for x in [0.951, 0.97, 1.0, 1.03, 1.049] {
            let (_, d) = smooth_min(x, 1.0, 0.05);
            assert!((d - fd(|x| smooth_min(x, 1.0, 0.05).0, x, 1e-7)).abs() < 1e-6);
        }
        // continuity at the band edges
        for x in [0.95, 1.05] {
            let a = smooth_min(x - 1e-12, 1.0, 0.05);
            let b = smooth_min(x + 1e-12, 1.0, 0.05);
            assert!((a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-8);
        }
    }

    #[test]
    fn quarter_root_is_the_fourth_root_away_from_the_ends_and_c1_everywhere() {
        let (eps, w) = (OPENING_START_SMOOTHING, OPENING_STOP_SMOOTHING);
        for u in [0.01, 0.1, 0.5, 0.7] {
            let (r, _) = quarter_root_opening(u, eps, w);
            assert!((r - u.powf(0.25)).abs() < 1e-9, "u {u}: {r}");
        }
        assert_eq!(quarter_root_opening(-1.0, eps, w), (0.0, 0.0));
        assert_eq!(quarter_root_opening(3.0, eps, w), (1.0, 0.0));
        assert_eq!(quarter_root_opening(1e300, eps, w), (1.0, 0.0));
        let mut prev = 0.0;
        for i in 0..4000 {
            let u = -0.01 + i as f64 * 0.0006;
            let (r, d) = quarter_root_opening(u, eps, w);
            assert!(r >= prev && d >= 0.0 && d.is_finite());
            prev = r;
            let h = 1e-9_f64.max(1e-7 * u.abs());
            if u.abs() > 1e-6 {
                let f = fd(|x| quarter_root_opening(x, eps, w).0, u, h);
                assert!((d - f).abs() <= 1e-5 * (1.0 + d.abs()), "u {u}: {d} vs {f}");
            }
        }
        // slope vanishes at zero from the right: C1 with the closed side
        let (_, d) = quarter_root_opening(1e-12, eps, w);
        assert!(d < 1e-3);
    }

    #[test]
    fn smooth_square_and_its_inverse_agree() {
        let qt = 2e-6;
        for q in [-1e-2, -1e-5, -1e-7, 0.0, 3e-7, 2e-6, 1e-3, 5.0] {
            let (y, dy) = smooth_square(q, qt);
            let (back, dq) = smooth_square_inverse(y, qt);
            assert!((back - q).abs() <= 1e-12 * (q.abs() + qt), "{q} -> {back}");
            assert!(((dq * dy) - 1.0).abs() < 1e-9, "{q}: {dq} {dy}");
            let h = 1e-4 * (q.abs() + qt);
            assert!((dy - fd(|x| smooth_square(x, qt).0, q, h)).abs() <= 1e-6 * dy.abs());
        }
        let (q, d) = smooth_square_inverse(0.0, qt);
        assert_eq!(q, 0.0);
        assert!((d - 1.0 / qt).abs() < 1e-6 / qt);
        assert!(smooth_square_inverse(1e300, qt).0.is_finite());
    }

    #[test]
    fn smoothstep_is_c1() {
        assert_eq!(smoothstep(0.0, 1.0, 2.0), (0.0, 0.0));
        assert_eq!(smoothstep(3.0, 1.0, 2.0), (1.0, 0.0));
        let (v, d) = smoothstep(1.5, 1.0, 2.0);
        assert!((v - 0.5).abs() < 1e-12 && (d - 1.5).abs() < 1e-12);
    }
}
