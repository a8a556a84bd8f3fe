//! What a fitted velocity force table resembles, in numbers and words; and what a local-state
//! correction of a channel resembles ([`describe_local`]: its terms by their share, a mass, a
//! stiffness or a table's nearest shape).
//!
//! **Owns:** reading the values of a cylinder's velocity force table
//! ([`crate::model::CylinderForces`], `velocity_force_0` .. `velocity_force_8` at the knots
//! `scale * VELOCITY_KNOTS`) as a curve `T(v)` and saying what it looks like: its odd and even
//! parts and the best least-squares fit among four named shapes, each with its coefficient
//! and R^2.
//! **Must not:** fit the table (the engine does, as ordinary parameters), simulate, or know the
//! catalogue. A pure function of the knot values.
//!
//! # Method
//! The curve is taken at its knots `v_j` with quadrature weights `w_j` (half the distance
//! between the neighbouring knots; half a cell at the ends), so that sums approximate
//! integrals over `[-s, s]` although the knots cluster near zero. With `E = sum w T^2`:
//! - odd part `o_j = (T(v_j) - T(-v_j)) / 2`, even part `e_j = (T(v_j) + T(-v_j)) / 2`
//!   (the knots are symmetric); `odd_share = sum w o^2 / E`, `even_share = 1 - odd_share`;
//! - each shape `a b(v)` is fitted by weighted least squares, `a = sum w T b / sum w b^2`,
//!   and scored by `R^2 = 1 - sum w (T - a b)^2 / E` (the share of the curve's energy it
//!   explains, about zero rather than about the mean, so that a constant is scored like the
//!   others):
//!   - `viscous`: `b = v` (viscous friction `c v`);
//!   - `coulomb`: `b = sign(v)` (Coulomb friction `F_c sign(v)`, 0 at `v = 0`);
//!   - `constant`: `b = 1` (an offset);
//!   - `saturating`: `b = tanh(v / v0)` with `v0` searched on a log grid from `s / 1000` to
//!     `10 s` and refined by golden section (a force that saturates, as smoothed friction or
//!     a valve that opens).
//!
//! The best shape is the highest R^2, except that the two-parameter saturating curve must beat
//! the best one-parameter shape by [`OCCAM_MARGIN`] (a saturating curve with a large `v0` is a
//! line, with a small one a step). Below [`GOOD_FIT`] the words say that no shape fits.

use crate::model::VELOCITY_KNOTS;

/// R^2 the saturating curve must gain over the best one-parameter shape to be preferred.
pub const OCCAM_MARGIN: f64 = 0.01;
/// R^2 below which no named shape is said to fit.
pub const GOOD_FIT: f64 = 0.9;

/// One named shape fitted to the curve.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeFit {
    /// `viscous`, `coulomb`, `constant`, `saturating`.
    pub shape: &'static str,
    /// The fitted coefficient, SI: `c` (N s/m), `F_c` (N), the constant (N), `F` (N).
    pub coefficient: f64,
    /// The saturating curve's `v0`, m/s (None for the others).
    pub velocity: Option<f64>,
    /// Share of the curve's energy explained (1: exact; can be negative for a bad fit).
    pub r2: f64,
    /// The shape with its values, in words (`viscous friction c v, c = 3000 N*s/m`).
    pub words: String,
}

/// What a velocity force table resembles.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveShape {
    /// Share of the curve's energy in its odd part (friction-like), 0 to 1.
    pub odd_share: f64,
    /// Share in its even part (an offset, a force that does not reverse with the motion).
    pub even_share: f64,
    /// Whether the odd part pushes against the motion (has the sign of `v`, as a resisting
    /// force does in hydronet's convention).
    pub resists: bool,
    /// The four shapes, best first.
    pub fits: Vec<ShapeFit>,
    /// The shape it resembles: one of `fits`' names, `none` (no shape reaches
    /// [`GOOD_FIT`]) or `zero` (the table is zero).
    pub resembles: &'static str,
    /// One paragraph for the report.
    pub words: String,
}

fn weights(knots: &[f64]) -> Vec<f64> {
    let n = knots.len();
    (0..n)
        .map(|j| {
            let lo = if j == 0 { knots[0] } else { 0.5 * (knots[j - 1] + knots[j]) };
            let hi = if j == n - 1 { knots[n - 1] } else { 0.5 * (knots[j] + knots[j + 1]) };
            hi - lo
        })
        .collect()
}

/// Weighted least squares of `y` on one basis `b`: (coefficient, residual energy).
fn fit1(w: &[f64], y: &[f64], b: &[f64]) -> (f64, f64) {
    let sbb: f64 = w.iter().zip(b).map(|(w, b)| w * b * b).sum();
    let syb: f64 = w.iter().zip(y).zip(b).map(|((w, y), b)| w * y * b).sum();
    let a = if sbb > 0.0 { syb / sbb } else { 0.0 };
    let res = w.iter().zip(y).zip(b).map(|((w, y), b)| w * (y - a * b).powi(2)).sum();
    (a, res)
}

fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (0.01..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32 - 1).clamp(0, 4) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Describe the velocity force table with knot scale `scale` (m/s) and values `values` (N,
/// at `scale * VELOCITY_KNOTS`).
pub fn describe(scale: f64, values: &[f64; 9]) -> CurveShape {
    let v: Vec<f64> = VELOCITY_KNOTS.iter().map(|k| k * scale).collect();
    let w = weights(&v);
    let y = values;
    let n = v.len();
    let energy: f64 = w.iter().zip(y).map(|(w, y)| w * y * y).sum();
    if !(energy > 0.0) || !energy.is_finite() || !(scale > 0.0) {
        return CurveShape {
            odd_share: 0.0,
            even_share: 0.0,
            resists: false,
            fits: vec![],
            resembles: "zero",
            words: "the velocity force table is zero: no correction was needed".into(),
        };
    }
    let odd: Vec<f64> = (0..n).map(|j| 0.5 * (y[j] - y[n - 1 - j])).collect();
    let odd_energy: f64 = w.iter().zip(&odd).map(|(w, o)| w * o * o).sum();
    let odd_share = (odd_energy / energy).clamp(0.0, 1.0);
    let resists = w.iter().zip(&odd).zip(&v).map(|((w, o), v)| w * o * v).sum::<f64>() > 0.0;
    let r2 = |res: f64| 1.0 - res / energy;

    let mut fits = Vec::new();
    let (c, res) = fit1(&w, y, &v);
    fits.push(ShapeFit {
        shape: "viscous",
        coefficient: c,
        velocity: None,
        r2: r2(res),
        words: format!("viscous friction c v, c = {} N*s/m", fmt_num(c)),
    });
    let sign: Vec<f64> = v
        .iter()
        .map(|x| {
            if *x > 0.0 {
                1.0
            } else if *x < 0.0 {
                -1.0
            } else {
                0.0
            }
        })
        .collect();
    let (fc, res) = fit1(&w, y, &sign);
    fits.push(ShapeFit {
        shape: "coulomb",
        coefficient: fc,
        velocity: None,
        r2: r2(res),
        words: format!("Coulomb friction F_c sign(v), F_c = {} N", fmt_num(fc)),
    });
    let ones = vec![1.0; n];
    let (k, res) = fit1(&w, y, &ones);
    fits.push(ShapeFit {
        shape: "constant",
        coefficient: k,
        velocity: None,
        r2: r2(res),
        words: format!("a constant force of {} N", fmt_num(k)),
    });
    // saturating: search log(v0)
    let sat = |lv0: f64| -> (f64, f64) {
        let v0 = lv0.exp();
        let b: Vec<f64> = v.iter().map(|x| (x / v0).tanh()).collect();
        fit1(&w, y, &b)
    };
    let (lo, hi) = ((scale * 1e-3).ln(), (scale * 10.0).ln());
    let grid = 80;
    let mut best = (lo, f64::INFINITY);
    for i in 0..=grid {
        let l = lo + (hi - lo) * i as f64 / grid as f64;
        let r = sat(l).1;
        if r < best.1 {
            best = (l, r);
        }
    }
    let step = (hi - lo) / grid as f64;
    let (mut a, mut b) = ((best.0 - step).max(lo), (best.0 + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if sat(x1).1 <= sat(x2).1 {
            b = x2;
        } else {
            a = x1;
        }
    }
    let lv = 0.5 * (a + b);
    let lv = if sat(lv).1 <= best.1 { lv } else { best.0 };
    let (f, res) = sat(lv);
    let v0 = lv.exp();
    fits.push(ShapeFit {
        shape: "saturating",
        coefficient: f,
        velocity: Some(v0),
        r2: r2(res),
        words: format!("a saturating force F tanh(v / v0), F = {} N, v0 = {} m/s", fmt_num(f), fmt_num(v0)),
    });

    let one_best = fits[..3].iter().map(|f| f.r2).fold(f64::NEG_INFINITY, f64::max);
    let chosen = if fits[3].r2 > one_best + OCCAM_MARGIN {
        3
    } else {
        (0..3).max_by(|&i, &j| fits[i].r2.total_cmp(&fits[j].r2)).unwrap_or(0)
    };
    let chosen_r2 = fits[chosen].r2;
    let resembles = if chosen_r2 >= GOOD_FIT { fits[chosen].shape } else { "none" };
    let chosen_words = fits[chosen].words.clone();
    fits.sort_by(|p, q| q.r2.total_cmp(&p.r2));

    let parity = if odd_share >= 0.8 {
        format!(
            "mostly odd ({:.0} % of its energy): {}",
            100.0 * odd_share,
            if resists {
                "a force against the motion, friction- or damping-like"
            } else {
                "a force along the motion (negative damping: not a seal or a valve)"
            }
        )
    } else if odd_share <= 0.2 {
        format!("mostly even ({:.0} % of its energy): a force that does not reverse with the motion (an offset, a load or a pressure effect rather than friction)", 100.0 * (1.0 - odd_share))
    } else {
        format!("mixed ({:.0} % odd, {:.0} % even)", 100.0 * odd_share, 100.0 * (1.0 - odd_share))
    };
    let verdict = if resembles == "none" {
        format!("no named shape fits it (best: {chosen_words}, R^2 {chosen_r2:.2}): a structure of its own")
    } else {
        format!("it resembles {chosen_words} (R^2 {chosen_r2:.3})")
    };
    let others: Vec<String> =
        fits.iter().filter(|f| f.words != chosen_words).map(|f| format!("{} R^2 {:.2}", f.shape, f.r2)).collect();
    let words =
        format!("the velocity force correction is {parity}; {verdict}; the other shapes: {}", others.join(", "));
    CurveShape { odd_share, even_share: 1.0 - odd_share, resists, fits, resembles, words }
}

/// Shares below which a term of a local-state correction is not named.
pub const TERM_SHARE: f64 = 0.1;

/// What the local-state correction of one channel resembles, in words: its terms by their
/// share of the correction's energy (those above [`TERM_SHARE`]), a proportional term with
/// its coefficient (on a force channel, acceleration gives a mass in kg, compression a
/// stiffness in N/m, the compression rate a damping in N s/m), a table by the nearest of the
/// shapes of [`describe`] (its parity and R^2). `unit` is the channel's unit in the
/// recording (`kN`, `bar`), whose dimension names the channel's quantity.
pub fn describe_local(channel: &str, unit: &str, terms: &[super::select::LocalTerm]) -> String {
    use crate::units::Dim;
    let dim = crate::units::parse_unit(unit, unit).map(|x| x.1).ok();
    let (what, si) = match dim {
        Some(d) if d == Dim::FORCE => ("a force", "N"),
        Some(d) if d == Dim::PRESSURE => ("a pressure", "Pa"),
        _ => ("a term", "SI"),
    };
    let mut ts: Vec<&super::select::LocalTerm> = terms.iter().filter(|t| t.share >= TERM_SHARE).collect();
    ts.sort_by(|a, b| b.share.total_cmp(&a.share));
    let parts: Vec<String> = ts
        .iter()
        .map(|t| {
            let pct = 100.0 * t.share;
            match t.coefficient {
                Some(c) => {
                    let named = match (si, t.unit.as_str()) {
                        ("N", "m/s^2") if c < 0.0 => format!(
                            ", m = {} kg (negative: not a mass the cylinder carries; a force that lags the motion, as a compliance in series with the damping gives to first order)",
                            fmt_num(c)
                        ),
                        ("N", "m/s^2") => format!(", m = {} kg", fmt_num(c)),
                        ("N", "m") => format!(", k = {} N/m", fmt_num(c)),
                        ("N", "m/s") => format!(", c = {} N*s/m", fmt_num(c)),
                        _ => format!(", {} {si} per {}", fmt_num(c), t.unit),
                    };
                    format!("{pct:.0} % {what} proportional to the {} of {}{named}", t.quantity, t.component)
                }
                None => {
                    let scale = t.knots.last().copied().unwrap_or(0.0);
                    let table = <&[f64; 9]>::try_from(t.values.as_slice()).ok();
                    let shape = table.map(|v| describe(scale, v));
                    let words = match &shape {
                        Some(s) if s.resembles == "zero" => "zero".to_string(),
                        Some(s) if s.resembles == "constant" => {
                            let k = s.fits.iter().find(|f| f.shape == "constant").unwrap_or(&s.fits[0]);
                            format!(
                                "a constant {} {si}: an offset, the same at every rate (R^2 {:.2})",
                                fmt_num(k.coefficient),
                                k.r2
                            )
                        }
                        Some(s) => {
                            let best = &s.fits[0];
                            let coef = match (si, best.shape) {
                                ("N", _) => best.words.clone(),
                                (_, "viscous") => format!("c v, c = {} {si}*s/m", fmt_num(best.coefficient)),
                                (_, "coulomb") => format!("sign(v) times {} {si}", fmt_num(best.coefficient)),
                                (_, "constant") => format!("a constant {} {si}", fmt_num(best.coefficient)),
                                _ => format!(
                                    "F tanh(v / v0), F = {} {si}, v0 = {} m/s",
                                    fmt_num(best.coefficient),
                                    fmt_num(best.velocity.unwrap_or(0.0))
                                ),
                            };
                            format!(
                                "{:.0} % odd; nearest {} (R^2 {:.2}{})",
                                100.0 * s.odd_share,
                                coef,
                                best.r2,
                                if best.r2 < GOOD_FIT { ": no named shape fits" } else { "" }
                            )
                        }
                        None => format!("a table of {} values", t.values.len()),
                    };
                    format!("{pct:.0} % {what} of the {} of {} ({words})", t.quantity, t.component)
                }
            }
        })
        .collect();
    if parts.is_empty() {
        format!("{channel}: no term of the local states carries a tenth of the correction")
    } else {
        format!("{channel}: {}", parts.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::super::select::LocalTerm;
    use super::*;

    fn table(scale: f64, f: impl Fn(f64) -> f64) -> [f64; 9] {
        VELOCITY_KNOTS.map(|k| f(k * scale))
    }

    fn fit<'a>(s: &'a CurveShape, shape: &str) -> &'a ShapeFit {
        s.fits.iter().find(|f| f.shape == shape).unwrap()
    }

    #[test]
    fn a_line_is_viscous_friction_with_its_coefficient() {
        let s = describe(0.5, &table(0.5, |v| 3000.0 * v));
        assert_eq!(s.resembles, "viscous", "{}", s.words);
        assert!((fit(&s, "viscous").coefficient - 3000.0).abs() < 1e-9);
        assert!((fit(&s, "viscous").r2 - 1.0).abs() < 1e-12);
        assert!((s.odd_share - 1.0).abs() < 1e-12 && s.resists);
        assert!(fit(&s, "constant").r2.abs() < 1e-12);
        assert!(s.words.contains("viscous friction") && s.words.contains("against the motion"), "{}", s.words);
    }

    #[test]
    fn a_step_is_coulomb_friction() {
        // tanh(v / 0.1 mm/s) is a step at every knot of a 0.5 m/s table
        let s = describe(0.5, &table(0.5, |v| 800.0 * (v / 1e-4).tanh()));
        assert_eq!(s.resembles, "coulomb", "{}", s.words);
        assert!((fit(&s, "coulomb").coefficient - 800.0).abs() < 1e-6);
        assert!(fit(&s, "coulomb").r2 > 1.0 - 1e-12);
        assert!(fit(&s, "viscous").r2 < 0.9);
    }

    #[test]
    fn a_constant_is_an_even_offset() {
        let s = describe(1.0, &[-250.0; 9]);
        assert_eq!(s.resembles, "constant", "{}", s.words);
        assert!((fit(&s, "constant").coefficient + 250.0).abs() < 1e-9);
        assert!(s.odd_share.abs() < 1e-12 && (s.even_share - 1.0).abs() < 1e-12);
        assert!(s.words.contains("mostly even"), "{}", s.words);
    }

    #[test]
    fn a_saturating_curve_is_found_with_its_velocity() {
        let s = describe(0.5, &table(0.5, |v| 1200.0 * (v / 0.08).tanh()));
        assert_eq!(s.resembles, "saturating", "{}", s.words);
        let f = fit(&s, "saturating");
        assert!((f.coefficient - 1200.0).abs() < 1e-3 * 1200.0, "{f:?}");
        assert!((f.velocity.unwrap() / 0.08 - 1.0).abs() < 1e-3, "{f:?}");
        assert!(f.r2 > 1.0 - 1e-9);
        // and it beats the two one-parameter shapes it lies between by the Occam margin
        assert!(f.r2 > fit(&s, "viscous").r2 + OCCAM_MARGIN && f.r2 > fit(&s, "coulomb").r2 + OCCAM_MARGIN);
    }

    #[test]
    fn negative_damping_and_odd_even_mixtures_are_named() {
        let s = describe(0.5, &table(0.5, |v| -2000.0 * v));
        assert!(!s.resists && s.words.contains("along the motion"), "{}", s.words);
        // odd part 1000 v, even part 300: the energy split follows the weighted sums
        let s = describe(0.5, &table(0.5, |v| 1000.0 * v + 300.0));
        let v: Vec<f64> = VELOCITY_KNOTS.iter().map(|k| k * 0.5).collect();
        let w = weights(&v);
        let odd: f64 = w.iter().zip(&v).map(|(w, v)| w * (1000.0 * v).powi(2)).sum();
        let even: f64 = w.iter().map(|w| w * 300.0f64.powi(2)).sum();
        assert!((s.odd_share - odd / (odd + even)).abs() < 1e-12);
        // a quadratic (even, not constant) fits none of the shapes well
        let s = describe(1.0, &table(1.0, |v| 5000.0 * v * v - 1500.0));
        assert_eq!(s.resembles, "none", "{}", s.words);
        assert!(describe(1.0, &[0.0; 9]).resembles == "zero");
    }

    fn term(quantity: &str, unit: &str, coefficient: Option<f64>, values: Vec<f64>, share: f64) -> LocalTerm {
        let knots = if values.is_empty() { vec![] } else { VELOCITY_KNOTS.iter().map(|k| k * 0.5).collect() };
        LocalTerm {
            component: "strut".into(),
            quantity: quantity.into(),
            unit: unit.into(),
            knots,
            values,
            coefficient,
            share,
        }
    }

    #[test]
    fn local_terms_are_named_by_share_with_their_physical_coefficients() {
        // a force channel: acceleration as a mass, compression as a stiffness, a table by its
        // nearest shape; a term under a tenth of the energy is not named
        let terms = [
            term("acceleration", "m/s^2", Some(15.0), vec![], 0.6),
            term("compression rate", "m/s", None, table(0.5, |v| 3000.0 * v).to_vec(), 0.35),
            term("compression", "m", Some(2.0e4), vec![], 0.05),
        ];
        let w = describe_local("strut.F", "kN", &terms);
        assert!(w.starts_with("strut.F: 60 % a force proportional to the acceleration of strut, m = 15.0 kg;"), "{w}");
        assert!(w.contains("35 % a force of the compression rate of strut (100 % odd; nearest viscous friction c v, c = 3000 N*s/m (R^2 1.00))"), "{w}");
        assert!(!w.contains("compression of strut"), "{w}");
        // a negative mass says it is not one; a stiffness in N/m
        let w = describe_local(
            "strut.F",
            "N",
            &[
                term("acceleration", "m/s^2", Some(-34.7), vec![], 0.7),
                term("compression", "m", Some(2.0e4), vec![], 0.3),
            ],
        );
        assert!(w.contains("m = -34.7 kg (negative: not a mass the cylinder carries"), "{w}");
        assert!(w.contains("k = 20000 N/m"), "{w}");
        // a pressure channel: SI per state unit, and a flat table is an offset
        let w = describe_local(
            "rod.p",
            "bar",
            &[
                term("acceleration", "m/s^2", Some(5.0e4), vec![], 0.2),
                term("compression rate", "m/s", None, vec![5.5e5; 9], 0.8),
            ],
        );
        assert!(
            w.contains("80 % a pressure of the compression rate of strut (a constant 5.500e5 Pa: an offset"),
            "{w}"
        );
        assert!(w.contains("20 % a pressure proportional to the acceleration of strut, 50000 Pa per m/s^2"), "{w}");
    }

    #[test]
    fn weights_integrate_over_the_table() {
        let v: Vec<f64> = VELOCITY_KNOTS.iter().map(|k| k * 0.3).collect();
        let w = weights(&v);
        assert!((w.iter().sum::<f64>() - 0.6).abs() < 1e-12);
        assert!(w.iter().all(|w| *w > 0.0));
    }
}
