//! Where the mismatch is: per-channel NRMSE, the time windows where the residual stands
//! above the noise floor, and the operating regimes the residual concentrates in.
//!
//! **Owns:** the noise-floor estimate, NRMSE, residual windows, the circuit regimes (computed
//! from the simulated states) and their residual-energy shares.
//! **Must not:** simulate or fit (it reads a simulation and residuals it is given).
//!
//! # Noise floor
//! For white noise of standard deviation `s` on a signal that is smooth at the sampling
//! rate, the second difference `y[i+1] - 2 y[i] + y[i-1]` has standard deviation `s sqrt(6)`.
//! The estimate is `median(|d2|) / 0.6745 / sqrt(6)` (the median makes it robust to the
//! kinks where valves switch). It assumes the signal's own second difference is small against
//! the noise (true at 40 dB and 500 Hz-1 kHz for these suspensions; it over-estimates the
//! noise of a signal sampled too slowly).
//!
//! # Regimes (the list is open: a model returns any `Regime`s it knows)
//! | kind | component | samples where |
//! |---|---|---|
//! | `end_of_stroke` | cylinder | displacement rate within 0.15 of a bump stop (-0.4, +0.6) |
//! | `velocity_reversal` | cylinder | `|v|` below 10 % of its largest value |
//! | `high_flow` | valve group | `|q|` above 50 % of its largest value |
//! | `relief_open` | relief valve | its flow above 2 % of the group's largest flow |
//! | `check_open` | check valve | forward flow above 2 % of its largest flow |
//! | `fast_pressure_change` | chamber | `|dp/dt|` in its top 10 % |
//!
//! Each regime's evidence is its share of the residual energy against its share of the time
//! (an enrichment above 1 means the residual concentrates there).

use super::model::Regime;
use crate::model::{BUMP_COMPRESSION, BUMP_EXTENSION};
use crate::recording::Recording;

/// Noise standard deviation of a sampled signal, from its second differences (module doc).
pub fn noise_floor(y: &[f64]) -> f64 {
    if y.len() < 5 {
        return 0.0;
    }
    let mut d: Vec<f64> = y.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()).collect();
    let mid = d.len() / 2;
    d.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    d[mid] / 0.6745 / 6f64.sqrt()
}

/// Standard deviation.
pub fn std_dev(y: &[f64]) -> f64 {
    if y.is_empty() {
        return 0.0;
    }
    let m = y.iter().sum::<f64>() / y.len() as f64;
    (y.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / y.len() as f64).sqrt()
}

/// Root-mean-square residual over the measured signal's standard deviation.
pub fn nrmse(measured: &[f64], fitted: &[f64]) -> f64 {
    let n = measured.len().min(fitted.len());
    if n == 0 {
        return f64::NAN;
    }
    let rms = (measured.iter().zip(fitted).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / n as f64).sqrt();
    rms / std_dev(&measured[..n]).max(f64::MIN_POSITIVE)
}

/// A window of time where the residual stands above the noise.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Window {
    pub start: f64,
    pub end: f64,
    /// Root-mean-square residual in the window over the noise standard deviation.
    pub level: f64,
}

/// Windows where the moving RMS (over `span` samples) of the residual `r` exceeds
/// `threshold` times the noise `sigma`; at most `max` windows, largest level first.
pub fn windows(time: &[f64], r: &[f64], sigma: f64, span: usize, threshold: f64, max: usize) -> Vec<Window> {
    let n = r.len().min(time.len());
    if n == 0 || sigma <= 0.0 {
        return Vec::new();
    }
    let span = span.max(1).min(n);
    let mut c = vec![0.0; n + 1];
    for i in 0..n {
        c[i + 1] = c[i] + r[i] * r[i];
    }
    let half = span / 2;
    let mut out: Vec<Window> = Vec::new();
    let mut cur: Option<(usize, f64)> = None;
    for i in 0..n {
        let a = i.saturating_sub(half);
        let b = (i + half + 1).min(n);
        let level = ((c[b] - c[a]) / (b - a) as f64).sqrt() / sigma;
        let above = level > threshold;
        match (&mut cur, above) {
            (None, true) => cur = Some((i, level)),
            (Some((_, l)), true) => *l = l.max(level),
            (Some((s, l)), false) => {
                out.push(Window { start: time[*s], end: time[i - 1], level: *l });
                cur = None;
            }
            (None, false) => {}
        }
    }
    if let Some((s, l)) = cur {
        out.push(Window { start: time[s], end: time[n - 1], level: l });
    }
    out.sort_by(|a, b| b.level.total_cmp(&a.level));
    out.truncate(max);
    out
}

/// A regime's evidence.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RegimeShare {
    pub regime: String,
    pub component: String,
    /// Share of the samples in the regime.
    pub time_share: f64,
    /// Share of the residual energy in the regime.
    pub residual_share: f64,
}

impl RegimeShare {
    /// Residual share over time share.
    pub fn enrichment(&self) -> f64 {
        self.residual_share / self.time_share.max(1e-12)
    }
}

/// Shares of each regime over the samples `idx` (indices into the regimes' masks) with
/// residual `r` (one value per index); regimes covering under 1 % or over 95 % of the time
/// are left out. Sorted by enrichment.
pub fn shares(regimes: &[Regime], idx: &[usize], r: &[f64]) -> Vec<RegimeShare> {
    let total: f64 = r.iter().map(|v| v * v).sum();
    let n = idx.len().max(1) as f64;
    let mut out = Vec::new();
    for g in regimes {
        let mut t = 0usize;
        let mut e = 0.0;
        for (k, &i) in idx.iter().enumerate() {
            if g.mask.get(i).copied().unwrap_or(false) {
                t += 1;
                e += r[k] * r[k];
            }
        }
        let ts = t as f64 / n;
        if !(0.01..=0.95).contains(&ts) {
            continue;
        }
        out.push(RegimeShare {
            regime: g.kind.clone(),
            component: g.component.clone(),
            time_share: ts,
            residual_share: if total > 0.0 { e / total } else { 0.0 },
        });
    }
    out.sort_by(|a, b| b.enrichment().total_cmp(&a.enrichment()));
    out
}

fn ch<'a>(rec: &'a Recording, name: &str) -> Option<&'a [f64]> {
    rec.channel(name).map(|c| c.values.as_slice())
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The regimes of a circuit simulation (module doc). `cylinders`: (name, stroke, static
/// rate); `branches`: (name, kind, group).
pub fn circuit_regimes(
    cylinders: &[(String, f64, f64)],
    branches: &[(String, String, Option<String>)],
    groups: &[String],
    chambers: &[String],
    sim: &Recording,
) -> Vec<Regime> {
    let mut out = Vec::new();
    for (name, stroke, rate0) in cylinders {
        if let Some(x) = ch(sim, &format!("{name}.x")) {
            let mask = x.iter().map(|xi| {
                let rho = rate0 + xi / stroke;
                rho > BUMP_COMPRESSION - 0.15 || rho < BUMP_EXTENSION + 0.15
            });
            out.push(Regime { kind: "end_of_stroke".into(), component: name.clone(), mask: mask.collect() });
        }
        if let Some(v) = ch(sim, &format!("{name}.v")) {
            let m = max_abs(v);
            out.push(Regime {
                kind: "velocity_reversal".into(),
                component: name.clone(),
                mask: v.iter().map(|vi| vi.abs() < 0.1 * m).collect(),
            });
        }
    }
    for g in groups {
        if let Some(q) = ch(sim, &format!("{g}.q")) {
            let m = max_abs(q);
            out.push(Regime {
                kind: "high_flow".into(),
                component: g.clone(),
                mask: q.iter().map(|qi| qi.abs() > 0.5 * m).collect(),
            });
        }
    }
    for (b, kind, group) in branches {
        let Some(q) = ch(sim, &format!("{b}.q")) else { continue };
        match kind.as_str() {
            "relief_valve" => {
                let m =
                    group.as_ref().and_then(|g| ch(sim, &format!("{g}.q"))).map(max_abs).unwrap_or_else(|| max_abs(q));
                out.push(Regime {
                    kind: "relief_open".into(),
                    component: b.clone(),
                    mask: q.iter().map(|qi| qi.abs() > 0.02 * m).collect(),
                });
            }
            "check_valve" => {
                let m = q.iter().fold(0.0f64, |a, x| a.max(*x));
                out.push(Regime {
                    kind: "check_open".into(),
                    component: b.clone(),
                    mask: q.iter().map(|qi| *qi > 0.02 * m && m > 0.0).collect(),
                });
            }
            _ => {}
        }
    }
    for c in chambers {
        if let Some(p) = ch(sim, &format!("{c}.p")) {
            if p.len() < 3 {
                continue;
            }
            let mut rate: Vec<f64> = (0..p.len())
                .map(|i| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(p.len() - 1));
                    let dt = (sim.time[b] - sim.time[a]).max(1e-12);
                    ((p[b] - p[a]) / dt).abs()
                })
                .collect();
            let mut sorted = rate.clone();
            let k = (0.9 * (sorted.len() - 1) as f64) as usize;
            sorted.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
            let thr = sorted[k];
            for r in rate.iter_mut() {
                *r = if *r > thr { 1.0 } else { 0.0 };
            }
            out.push(Regime {
                kind: "fast_pressure_change".into(),
                component: c.clone(),
                mask: rate.iter().map(|r| *r > 0.5).collect(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_floor_of_a_smooth_signal_with_white_noise() {
        // deterministic pseudo-noise, uniform in [-a, a]: s = a / sqrt(3)
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let y: Vec<f64> = (0..4000).map(|i| (i as f64 * 0.002).sin() * 10.0 + 0.1 * rnd()).collect();
        let s = noise_floor(&y);
        let truth = 0.1 / 3f64.sqrt();
        // the median of |d2| of uniform noise is not exactly the Gaussian's: within 15 %
        assert!((s / truth - 1.0).abs() < 0.15, "{s} vs {truth}");
    }

    #[test]
    fn windows_find_a_burst() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.001).collect();
        let r: Vec<f64> = (0..1000)
            .map(|i| if (400..500).contains(&i) { 5.0 } else { 0.5 * if i % 2 == 0 { 1.0 } else { -1.0 } })
            .collect();
        let w = windows(&t, &r, 0.5, 21, 3.0, 5);
        assert_eq!(w.len(), 1);
        assert!((w[0].start - 0.39).abs() < 0.015 && (w[0].end - 0.51).abs() < 0.015, "{w:?}");
    }
}
