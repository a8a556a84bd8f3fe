//! Replaying a recording through a component law: the recorded flow (and current) in, the
//! predicted drop out, compared with the measured drop.

use serde::Serialize;

use super::data::BenchData;
use crate::components::relief_valve::ReliefValve;
use crate::components::{self, BranchLaw, LawInput};

const LPM: f64 = 1e-3 / 60.0;

/// The drop that satisfies `law` at flow `q` (see [`components::pressure_drop_near`]).
pub fn drop_at(law: &dyn BranchLaw, q: f64, input: &LawInput) -> Option<f64> {
    components::pressure_drop_near(law, q, input, 0.0, 1e9)
}

pub use components::pressure_drop_near as drop_near;

/// What a replay runs: a law, and the overshoot dynamics when the law has them.
#[derive(Clone, Copy, Debug)]
pub struct ReplayLaw<'a> {
    pub law: &'a dyn BranchLaw,
    /// Time-march this relief valve's overshoot states on time series.
    pub relief: Option<&'a ReliefValve>,
}

impl<'a> From<&'a dyn BranchLaw> for ReplayLaw<'a> {
    fn from(law: &'a dyn BranchLaw) -> Self {
        ReplayLaw { law, relief: None }
    }
}

impl<'a> From<&'a Box<dyn BranchLaw>> for ReplayLaw<'a> {
    fn from(law: &'a Box<dyn BranchLaw>) -> Self {
        ReplayLaw { law: law.as_ref(), relief: None }
    }
}

impl<'a> From<&'a ReliefValve> for ReplayLaw<'a> {
    fn from(v: &'a ReliefValve) -> Self {
        ReplayLaw { law: v, relief: Some(v) }
    }
}

/// Where the solenoid current of a replay came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CurrentSource {
    /// The recording's `current_ma` column, row by row.
    Column,
    /// The recording's header: `# current_ma:` or `... 400 mA` in `# test:` (or a current the
    /// caller set in [`BenchData::test_current`], e.g. from `bench replay --current`).
    Header,
    /// Nowhere in the recording: the component's own `current` was used. A caller should
    /// refuse or say so, since a flow-step file replayed at the wrong current looks like a
    /// bad model (nrmse 0.30 instead of 0.006 on prv4).
    ComponentDefault,
}

/// The current a current-controlled law was replayed at.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurrentUsed {
    /// The current, mA (for [`CurrentSource::Column`]: of the first row).
    pub current_ma: f64,
    pub source: CurrentSource,
}

/// One replayed point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplayPoint {
    pub line: usize,
    pub flow_lpm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_ma: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    pub measured_dp_bar: f64,
    /// `None` where the law has no drop for the flow within +-10 kbar.
    pub predicted_dp_bar: Option<f64>,
}

/// The result of a replay: every point and the summary figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplayReport {
    /// The part, from the file.
    pub component: String,
    /// The law's kind.
    pub kind: String,
    /// The recording, as `bench/FILE.csv`.
    pub file: String,
    pub test: String,
    /// For a law that reads a solenoid current: the current replayed and where it came from
    /// (absent for laws without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current: Option<CurrentUsed>,
    /// Number of points compared.
    pub points: usize,
    /// Points where the law gave no drop (not in the figures below).
    pub unsolved: usize,
    /// RMS(predicted - measured) / RMS(measured).
    pub nrmse: f64,
    pub max_abs_error_bar: f64,
    /// Flow-step runs: the peak of the drop (moving average over 9 samples), bar.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_peak_dp_bar: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_peak_dp_bar: Option<f64>,
    /// Flow-step runs: time from the peak until the excess of the drop over its final value
    /// (mean of the last 10 % of the record) has fallen to 1/e of the excess at the peak, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_decay_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_decay_time_s: Option<f64>,
    /// Flow-step runs: the final drop, bar (measured and predicted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_final_dp_bar: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predicted_final_dp_bar: Option<f64>,
    /// Whether the overshoot dynamics were time-marched.
    pub dynamic: bool,
    pub rows: Vec<ReplayPoint>,
}

/// Replay a recording: steady points by solving the law for the drop at each recorded flow
/// and current; time series point by point in time, marching a relief valve's overshoot
/// state (`ReplayLaw::relief`) with the exact exponential step between samples.
pub fn replay<'a>(law: impl Into<ReplayLaw<'a>>, data: &BenchData) -> ReplayReport {
    let law: ReplayLaw = law.into();
    let fallback = law.law.default_control();
    let relief = law.relief.filter(|v| v.overshoot_states() > 0 && data.is_series());
    let mut state = [0.0f64; 1];
    let mut rows = Vec::with_capacity(data.rows.len());
    let mut prev_static = 0.0;
    let mut prev_time: Option<f64> = None;
    let mut started = false;
    for row in &data.rows {
        let control = data.current_at(row, fallback);
        let input = LawInput { fluid: &data.fluid, control };
        let ps = drop_near(law.law, row.flow, &input, prev_static, 1e9);
        let predicted = match (relief, ps) {
            (Some(v), Some(ps)) => {
                if !started {
                    v.overshoot_equilibrium(ps, &mut state);
                    started = true;
                } else if let (Some(t0), Some(t1)) = (prev_time, row.time) {
                    v.overshoot_step(t1 - t0, prev_static, &mut state);
                }
                Some(ps + v.overshoot_pressure(ps, &state))
            }
            _ => ps,
        };
        if let Some(ps) = ps {
            prev_static = ps;
        }
        prev_time = row.time;
        rows.push(ReplayPoint {
            line: row.line,
            flow_lpm: row.flow / LPM,
            current_ma: if data.columns.contains(&super::data::Column::Current) || data.test_current.is_some() {
                Some(control * 1e3)
            } else {
                None
            },
            time_s: row.time,
            measured_dp_bar: row.dp / 1e5,
            predicted_dp_bar: predicted.map(|p| p / 1e5),
        });
    }
    let mut rep = summarize(data, law.law.kind(), relief.is_some(), rows);
    rep.current = current_used(law.law, data);
    rep
}

/// The current `law` is replayed at on `data`, and where it comes from (`None`: the law
/// reads no current).
pub fn current_used(law: &dyn BranchLaw, data: &BenchData) -> Option<CurrentUsed> {
    if !law.has_current() {
        return None;
    }
    let first = data.rows.iter().find_map(|r| r.current);
    Some(match (first, data.test_current) {
        (Some(c), _) => CurrentUsed { current_ma: c * 1e3, source: CurrentSource::Column },
        (None, Some(c)) => CurrentUsed { current_ma: c * 1e3, source: CurrentSource::Header },
        (None, None) => {
            CurrentUsed { current_ma: law.default_control() * 1e3, source: CurrentSource::ComponentDefault }
        }
    })
}

fn summarize(data: &BenchData, kind: &str, dynamic: bool, rows: Vec<ReplayPoint>) -> ReplayReport {
    let (mut se, mut sm, mut n, mut maxe, mut unsolved) = (0.0, 0.0, 0usize, 0.0f64, 0usize);
    for r in &rows {
        match r.predicted_dp_bar {
            Some(p) => {
                let e = p - r.measured_dp_bar;
                se += e * e;
                sm += r.measured_dp_bar * r.measured_dp_bar;
                n += 1;
                maxe = maxe.max(e.abs());
            }
            None => unsolved += 1,
        }
    }
    let nrmse = if n > 0 && sm > 0.0 { (se / sm).sqrt() } else { f64::NAN };
    let mut rep = ReplayReport {
        component: data.component.clone(),
        kind: kind.to_string(),
        file: data.source.clone(),
        test: data.test.clone(),
        current: None,
        points: n,
        unsolved,
        nrmse,
        max_abs_error_bar: maxe,
        measured_peak_dp_bar: None,
        predicted_peak_dp_bar: None,
        measured_decay_time_s: None,
        predicted_decay_time_s: None,
        measured_final_dp_bar: None,
        predicted_final_dp_bar: None,
        dynamic,
        rows,
    };
    if data.is_series() && unsolved == 0 {
        let t: Vec<f64> = rep.rows.iter().map(|r| r.time_s.unwrap_or(0.0)).collect();
        let m: Vec<f64> = rep.rows.iter().map(|r| r.measured_dp_bar).collect();
        let p: Vec<f64> = rep.rows.iter().map(|r| r.predicted_dp_bar.unwrap_or(0.0)).collect();
        if let (Some(sm), Some(sp)) = (step_metrics(&t, &m), step_metrics(&t, &p)) {
            rep.measured_peak_dp_bar = Some(sm.peak);
            rep.predicted_peak_dp_bar = Some(sp.peak);
            rep.measured_decay_time_s = sm.decay;
            rep.predicted_decay_time_s = sp.decay;
            rep.measured_final_dp_bar = Some(sm.final_value);
            rep.predicted_final_dp_bar = Some(sp.final_value);
        }
    }
    rep
}

/// Peak, final value and decay time of a step response.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// Largest value of the 9-sample centred moving average.
    pub peak: f64,
    pub peak_time: f64,
    /// Mean of the last 10 % of the samples.
    pub final_value: f64,
    /// Time from the peak until the moving average has fallen to
    /// `final + (peak - final)/e`, linearly interpolated between samples.
    pub decay: Option<f64>,
}

impl ReplayReport {
    /// Whether a current-controlled law was replayed at the component's own current because
    /// the recording does not say which current it was made at.
    pub fn current_guessed(&self) -> bool {
        matches!(self.current, Some(CurrentUsed { source: CurrentSource::ComponentDefault, .. }))
    }

    /// Which current was replayed and where it came from, for people (`None`: the law reads
    /// no current).
    pub fn current_note(&self) -> Option<String> {
        let c = self.current?;
        Some(match c.source {
            CurrentSource::Column => "current from the recording's `current_ma` column, row by row".to_string(),
            CurrentSource::Header => format!("current {:.0} mA, from the recording's header", c.current_ma),
            CurrentSource::ComponentDefault => format!(
                "current {:.0} mA, the component's own: the recording does not say which current it was made at",
                c.current_ma
            ),
        })
    }
}

/// The overshoot figures of a sampled step response (`t` increasing).
pub fn step_metrics(t: &[f64], y: &[f64]) -> Option<StepMetrics> {
    let n = y.len().min(t.len());
    if n < 20 {
        return None;
    }
    let half = 4usize;
    let smooth: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(n));
            y[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect();
    let tail = (n / 10).max(1);
    let final_value = y[n - tail..n].iter().sum::<f64>() / tail as f64;
    let (ip, peak) =
        smooth
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (i, v)| if v > acc.1 { (i, v) } else { acc });
    let excess = peak - final_value;
    let mut decay = None;
    if excess > 0.0 {
        let level = final_value + excess / std::f64::consts::E;
        for i in ip + 1..n {
            if smooth[i] <= level {
                let (y0, y1) = (smooth[i - 1], smooth[i]);
                let f = if y0 != y1 { (y0 - level) / (y0 - y1) } else { 0.0 };
                decay = Some(t[i - 1] + f * (t[i] - t[i - 1]) - t[ip]);
                break;
            }
        }
    }
    Some(StepMetrics { peak, peak_time: t[ip], final_value, decay })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::{Fluid, LawEval};

    /// A law with an inflection at the root, on which plain Newton cycles.
    #[derive(Debug)]
    struct Shifted;
    impl BranchLaw for Shifted {
        fn kind(&self) -> &'static str {
            "test"
        }
        fn eval(&self, q: f64, dp: f64, _: &LawInput) -> LawEval {
            let x = dp - 3.6e4;
            let s = (x * x + 1.0).sqrt().sqrt();
            LawEval { residual: q - 1e-6 * x / s, d_dq: 1.0, d_ddp: -1e-6 * (0.5 * x * x + 1.0) / (s * s * s * s * s) }
        }
    }

    #[test]
    fn drop_at_does_not_cycle_on_an_inflection() {
        let f = Fluid::default();
        let input = LawInput { fluid: &f, control: 0.0 };
        for q in [1e-9, 1e-6, 2e-5, -3e-6] {
            let dp = drop_at(&Shifted, q, &input).unwrap();
            assert!(Shifted.eval(q, dp, &input).residual.abs() < 1e-12, "{q}: {dp}");
        }
    }

    #[test]
    fn step_metrics_of_an_exponential() {
        let t: Vec<f64> = (0..3000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> =
            t.iter().map(|&t| if t < 0.5 { 0.0 } else { 60.0 + 30.0 * (-(t - 0.5) / 0.3).exp() }).collect();
        let m = step_metrics(&t, &y).unwrap();
        assert!((m.final_value - 60.0).abs() < 0.05);
        assert!((m.peak - 90.0).abs() < 1.0, "{m:?}");
        assert!((m.decay.unwrap() - 0.3).abs() < 0.01, "{m:?}");
    }
}
