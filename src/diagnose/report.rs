//! The diagnosis report: its JSON shape (documented in `docs/diagnose.md`), the words, and
//! the residual plots.
//!
//! **Owns:** the report structs (serialised as the JSON report), the text summary, and the
//! SVG plots of each channel's residual before and after the accepted effects.
//! **Must not:** fit or simulate.

use super::regimes::{RegimeShare, Window};
use crate::recording::Recording;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// A fitted parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamValue {
    pub name: String,
    /// SI.
    pub value: f64,
    /// Standard error, SI (`null` when the fit could not give one).
    pub std_error: Option<f64>,
    /// Value before the fit (the model's, or "absent"), SI.
    pub start: f64,
}

/// NRMSE on both parts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PartNrmse {
    pub estimation: f64,
    pub validation: f64,
    /// What noise alone would give on the validation part.
    pub noise_floor: f64,
}

/// The calibrated baseline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Baseline {
    pub parameters: Vec<ParamValue>,
    /// Per channel.
    pub nrmse: BTreeMap<String, PartNrmse>,
    /// Sensor gains and offsets found (SI), per channel.
    pub sensors: BTreeMap<String, (f64, f64)>,
}

/// Where one channel's residual stands out.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mismatch {
    pub channel: String,
    pub nrmse: f64,
    pub noise_floor: f64,
    pub windows: Vec<Window>,
    /// Regimes with their shares, most enriched first (at most 8).
    pub regimes: Vec<RegimeShare>,
}

/// The acceptance test of an effect.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion {
    pub test: String,
    pub statistic: f64,
    pub critical: f64,
    pub alpha: f64,
    pub parameters: usize,
    pub validation_residuals: usize,
}

/// An accepted effect.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Effect {
    /// Catalogue id.
    pub effect: String,
    pub component: String,
    pub description: String,
    pub parameters: Vec<ParamValue>,
    /// Validation NRMSE per channel before and after adding it.
    pub nrmse_before: BTreeMap<String, f64>,
    pub nrmse_after: BTreeMap<String, f64>,
    /// Root mean square over channels of the above.
    pub overall_before: f64,
    pub overall_after: f64,
    /// Validation NRMSE (root mean square over channels) of the final model with only this
    /// effect taken out (its parameters back at "absent", the others at their final values):
    /// its importance, larger for an effect that explains more.
    pub overall_without: Option<f64>,
    pub criterion: Criterion,
    /// The regimes of its signature where the residual concentrated before.
    pub evidence: Vec<RegimeShare>,
    /// Its score in the round it was accepted (cost reduction of one Gauss-Newton step).
    pub score: f64,
}

/// A scored candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scored {
    pub round: usize,
    pub effect: String,
    pub component: String,
    pub score: f64,
    /// Fully fitted: the F statistic and whether it passed.
    pub f_statistic: Option<f64>,
    pub passed: Option<bool>,
}

/// An effect accepted in an earlier round and dropped later (backward elimination).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dropped {
    pub effect: String,
    pub component: String,
    pub reason: String,
}

/// A candidate that passed the F-test and was still not accepted, and why (a stand-in, a
/// calibrated sensor asked beyond its tolerance, a step that raised the held-out NRMSE).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rejected {
    pub round: usize,
    pub effect: String,
    pub component: String,
    pub reason: String,
}

/// A channel's sensor at the final fit: `reading = clip(gain * model + offset, min, max)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensorValues {
    pub gain: f64,
    pub offset: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// The final word on one channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    pub channel: String,
    /// The final model reaches the channel's noise floor on both parts.
    pub at_noise_floor: bool,
    /// Final NRMSE over the noise floor, estimation and validation parts.
    pub estimation_ratio: f64,
    pub validation_ratio: f64,
    /// Where unexplained structure remains (empty at the noise floor).
    pub windows: Vec<Window>,
    /// Regimes where the remaining residual concentrates.
    pub regimes: Vec<RegimeShare>,
}

/// A nonparametric correction fitted where named effects left structure: what the missing
/// physics looks like. It is not part of the final model (`--write-model` leaves it out).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Correction {
    pub component: String,
    pub description: String,
    /// Knots (SI) and fitted values (SI) of the table.
    pub knots: Vec<f64>,
    pub values: Vec<f64>,
    /// Validation NRMSE per channel with the correction, and overall (before: `final_nrmse`).
    pub nrmse_with: BTreeMap<String, f64>,
    pub overall_with: f64,
    /// The F-test of the correction on the held-out part.
    pub f_statistic: f64,
    pub f_critical: f64,
    pub significant: bool,
    /// What the curve resembles, in words (odd/even parts, the best named shape and its R^2).
    pub resembles: String,
}

/// The stand-in test (docs/diagnose.md, "The stand-in test"): where the accepted effects left
/// a channel above its noise floor, they are compared on the held-out part with a model-free
/// correction of the baseline in the model's local states.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StandInTest {
    /// Weighted validation RSS: the baseline, the baseline with the local-state correction
    /// (fitted on the estimation part), the model with the accepted effects.
    pub baseline_val_rss: f64,
    pub correction_val_rss: f64,
    pub named_val_rss: f64,
    /// The model with the accepted effects and the same correction fitted on top of it.
    pub named_correction_val_rss: f64,
    /// Coefficients of the correction (over all channels) and parameters of the effects.
    pub correction_parameters: usize,
    pub named_parameters: usize,
    /// The accepted effects did not beat the correction and were withdrawn.
    pub withdrawn: bool,
    /// They beat it but left some channel with more of its mismatch than they explain (the
    /// explanation rule): listed as partial, the model is the baseline again.
    pub partial: bool,
    pub words: String,
}

/// An accepted effect a verdict rule took out of the found effects (docs/diagnose.md,
/// "Honest verdicts"): the stand-in test (`rule` "stand_in_test"), the explanation rule
/// ("partial_explanation": listed under `partial`, with what the effect may stand for) or the
/// calibration rule ("calibration").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Withdrawn {
    pub effect: String,
    pub component: String,
    pub parameters: Vec<ParamValue>,
    pub reason: String,
    pub rule: String,
    /// The physics the effect is equivalent to on such data (partial effects).
    pub may_stand_for: Option<String>,
}

/// One channel of the explanation rule: its held-out excess over the noise floor (NRMSE^2
/// minus floor^2) with the baseline and with the accepted effects, and the share left.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelExplanation {
    pub channel: String,
    pub baseline_excess: f64,
    pub final_excess: f64,
    /// `final_excess / baseline_excess` (NaN where the baseline had no excess).
    pub share_left: f64,
    /// Above its floor at the end and mismatched at the baseline: the rule counts it.
    pub counted: bool,
    /// Counted, and more of its excess left than explained.
    pub partial: bool,
}

/// What a catalogue effect is equivalent to, to first order, on data where it explains only
/// part of a channel's mismatch (the words of a partial effect).
pub fn may_stand_for(effect: &str) -> Option<&'static str> {
    Some(match effect {
        "oil_compliance" => "any compliance in the load path: a stiffness k in series with the strut (a compliant mount, the structure, a hose's expansion) makes the motion lag the force as a chamber compliance A^2/k does, to first order",
        "internal_leakage" => "any flow or relief between the chambers at low rates, or the lag of the motion at reversals that a compliance in series gives",
        "gas_heat_transfer" => "any lag of the gas pressure behind its volume (a compliance or a delay elsewhere in the line)",
        "polytropic_exponent" | "gas_precharge" | "oil_fill" => "another stiffness of the spring: the compression term of the local-state correction",
        "coulomb_friction" | "viscous_friction" | "stribeck_friction" | "friction_shape" => "a force local in the rate: the rate table of the local-state correction contains it",
        "tubing_loss" => "a loss local in the flow: the rate table of the local-state correction contains it",
        _ => return None,
    })
}

/// The local-state correction of the final model where structure remains: what the
/// residual looks like, channel by channel (not part of the written model).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalCorrection {
    pub channels: Vec<super::select::LocalChannel>,
    /// Validation NRMSE per channel with it.
    pub nrmse_with: BTreeMap<String, f64>,
    /// What it resembles, in words.
    pub resembles: String,
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub experiment: String,
    pub model: String,
    pub baseline: Baseline,
    pub mismatch: Vec<Mismatch>,
    pub effects: Vec<Effect>,
    /// Mismatch left after the accepted effects.
    pub remaining: Vec<Mismatch>,
    /// Final validation NRMSE per channel, and overall.
    pub final_nrmse: BTreeMap<String, f64>,
    pub overall_noise_floor: f64,
    /// The best candidates of every round (at most 8 a round).
    pub candidates: Vec<Scored>,
    pub not_applicable: Vec<super::select::NotApplicable>,
    /// Effects accepted and later dropped, with the reason.
    pub dropped: Vec<Dropped>,
    /// Candidates that passed the F-test but were not accepted, with the reason.
    pub rejected: Vec<Rejected>,
    /// Each channel's sensor at the final fit (the values that reproduce `final_nrmse`).
    pub final_sensors: BTreeMap<String, SensorValues>,
    /// Per channel: at the noise floor, or unexplained structure remains, and where.
    pub verdicts: Vec<Verdict>,
    /// Nonparametric corrections fitted where structure remained (what it looks like).
    pub corrections: Vec<Correction>,
    /// The stand-in test, when it was made.
    pub stand_in_test: Option<StandInTest>,
    /// Effects accepted and then withdrawn by the stand-in test or the calibration rule, with
    /// why.
    pub withdrawn: Vec<Withdrawn>,
    /// Effects accepted that explain less of a channel's mismatch than they leave (the
    /// explanation rule): not found effects, listed with their values and what they may stand
    /// for.
    pub partial: Vec<Withdrawn>,
    /// The explanation rule's channels, when the stand-in test was made.
    pub explanation: Vec<ChannelExplanation>,
    /// The local-state correction of the final model where structure remains.
    pub local_correction: Option<LocalCorrection>,
    pub criterion: String,
    pub simulations: usize,
    pub seconds: f64,
}

/// Root mean square of values.
pub fn rms(v: impl IntoIterator<Item = f64>) -> f64 {
    let (s, n) = v.into_iter().fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

pub(crate) fn show(v: f64, unit: &str) -> String {
    if unit.is_empty() || unit == "-" {
        format!("{v:.4}")
    } else {
        format!("{:.4} {unit}", crate::units::to_unit(v, unit))
    }
}

impl Report {
    /// JSON text.
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// The report in words.
    pub fn words(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "diagnosis of `{}` against model `{}`", self.experiment, self.model);
        let _ = writeln!(s, "\nbaseline (calibrated on the estimation part):");
        for p in &self.baseline.parameters {
            let _ = writeln!(
                s,
                "  {} = {:.6e} +- {:.2e} (SI; was {:.6e})",
                p.name,
                p.value,
                p.std_error.unwrap_or(f64::NAN),
                p.start
            );
        }
        let _ = writeln!(s, "  {:<32} {:>10} {:>10} {:>10}", "channel", "nrmse est", "nrmse val", "noise");
        for (c, n) in &self.baseline.nrmse {
            let _ = writeln!(s, "  {:<32} {:>10.4} {:>10.4} {:>10.4}", c, n.estimation, n.validation, n.noise_floor);
        }
        let _ = writeln!(s, "\nwhere the mismatch is:");
        for m in &self.mismatch {
            let w: Vec<String> = m
                .windows
                .iter()
                .take(3)
                .map(|w| format!("{:.2}-{:.2} s ({:.1}x noise)", w.start, w.end, w.level))
                .collect();
            let _ = writeln!(
                s,
                "  {}: nrmse {:.4} (noise {:.4}); above noise in {}",
                m.channel,
                m.nrmse,
                m.noise_floor,
                if w.is_empty() { "no window".into() } else { w.join(", ") }
            );
            for r in m.regimes.iter().take(3) {
                let _ = writeln!(
                    s,
                    "    {} of {}: {:.0} % of the residual energy in {:.0} % of the time",
                    r.regime,
                    r.component,
                    100.0 * r.residual_share,
                    100.0 * r.time_share
                );
            }
        }
        let _ = writeln!(s, "\neffects found ({}):", self.criterion);
        if self.effects.is_empty() && !self.partial.is_empty() {
            let _ = writeln!(
                s,
                "  none found: the effects accepted explain only part of the mismatch (partial explanation, below); unexplained structure remains"
            );
        } else if self.effects.is_empty() && !self.withdrawn.is_empty() {
            let _ = writeln!(
                s,
                "  none kept: the effects accepted were withdrawn (below: the stand-in test, the calibration rule); unexplained structure remains"
            );
        } else if self.effects.is_empty() {
            let _ = writeln!(s, "  none: no candidate improves the held-out part beyond what noise explains");
        }
        for (i, e) in self.effects.iter().enumerate() {
            let _ = writeln!(s, "  {}. {} at {}: {}", i + 1, e.effect, e.component, e.description);
            for p in &e.parameters {
                let unit = super::catalogue::effect(&e.effect).and_then(|spec| match spec.attach {
                    super::catalogue::Attach::Components(ts) => ts
                        .iter()
                        .flat_map(|t| t.params.iter())
                        .find(|q| p.name.ends_with(&format!(".{}", q.field)))
                        .map(|q| q.unit),
                    _ => None,
                });
                let u = unit.unwrap_or("");
                let _ = writeln!(
                    s,
                    "     {} = {} +- {} (was {})",
                    p.name,
                    show(p.value, u),
                    show(p.std_error.unwrap_or(f64::NAN), u),
                    show(p.start, u)
                );
            }
            let _ = writeln!(
                s,
                "     validation nrmse {:.4} -> {:.4} (F = {:.1} > {:.1}){}",
                e.overall_before,
                e.overall_after,
                e.criterion.statistic,
                e.criterion.critical,
                e.overall_without
                    .map(|w| format!("; without it the final model's would be {w:.4}"))
                    .unwrap_or_default()
            );
            for r in e.evidence.iter().take(2) {
                let _ = writeln!(
                    s,
                    "     why: before it, {} of {} held {:.0} % of the residual energy in {:.0} % of the time",
                    r.regime,
                    r.component,
                    100.0 * r.residual_share,
                    100.0 * r.time_share
                );
            }
        }
        for d in &self.dropped {
            let _ = writeln!(s, "  (dropped {} at {}: {})", d.effect, d.component, d.reason);
        }
        for x in &self.rejected {
            let _ =
                writeln!(s, "  (not accepted in round {}: {} at {}: {})", x.round + 1, x.effect, x.component, x.reason);
        }
        let _ = writeln!(s, "\nverdict per channel (final model):");
        for v in &self.verdicts {
            let sensor = self.final_sensors.get(&v.channel).map(|x| {
                let clip = match (x.min, x.max) {
                    (None, None) => String::new(),
                    (a, b) => format!(
                        ", clipped to [{}, {}]",
                        a.map(|v| format!("{v:.4e}")).unwrap_or("-inf".into()),
                        b.map(|v| format!("{v:.4e}")).unwrap_or("inf".into())
                    ),
                };
                format!("; sensor gain {:.5}, offset {:.5e}{clip}", x.gain, x.offset)
            });
            let nv = self.final_nrmse.get(&v.channel).copied().unwrap_or(f64::NAN);
            if v.at_noise_floor {
                let _ = writeln!(
                    s,
                    "  {}: at its noise floor (validation nrmse {nv:.4}, {:.2}x the floor){}",
                    v.channel,
                    v.validation_ratio,
                    sensor.unwrap_or_default()
                );
            } else {
                let _ = writeln!(s, "  {}: UNEXPLAINED STRUCTURE REMAINS: validation nrmse {nv:.4} is {:.2}x its noise floor (estimation {:.2}x){}", v.channel, v.validation_ratio, v.estimation_ratio, sensor.unwrap_or_default());
                let w: Vec<String> = v
                    .windows
                    .iter()
                    .take(4)
                    .map(|w| format!("{:.2}-{:.2} s ({:.1}x noise)", w.start, w.end, w.level))
                    .collect();
                if !w.is_empty() {
                    let _ = writeln!(s, "    where: {}", w.join(", "));
                }
                for r in &v.regimes {
                    let _ = writeln!(
                        s,
                        "    in {} of {}: {:.0} % of the remaining residual energy in {:.0} % of the time",
                        r.regime,
                        r.component,
                        100.0 * r.residual_share,
                        100.0 * r.time_share
                    );
                }
            }
        }
        if let Some(t) = &self.stand_in_test {
            let _ = writeln!(s, "\nstand-in test: {}", t.words);
        }
        for w in &self.withdrawn {
            let p: Vec<String> = w.parameters.iter().map(|p| format!("{} = {:.4e}", p.name, p.value)).collect();
            let _ = writeln!(s, "  withdrawn: {} at {} ({}): {}", w.effect, w.component, p.join(", "), w.reason);
        }
        if !self.partial.is_empty() {
            let _ = writeln!(s, "\npartial explanation (not found effects; the model is the baseline again):");
            for e in self.explanation.iter().filter(|e| e.partial) {
                let _ = writeln!(
                    s,
                    "  {}: {:.0} % of its held-out mismatch beyond the noise is left, more than the effects explain",
                    e.channel,
                    100.0 * e.share_left
                );
            }
            for w in &self.partial {
                let p: Vec<String> = w.parameters.iter().map(|p| format!("{} = {:.4e}", p.name, p.value)).collect();
                let _ = writeln!(s, "  partial: {} at {} ({}): {}", w.effect, w.component, p.join(", "), w.reason);
                if let Some(m) = &w.may_stand_for {
                    let _ = writeln!(s, "    may stand for {m}");
                }
            }
        }
        if let Some(l) = &self.local_correction {
            let _ = writeln!(s, "\nunexplained structure remains; resembles {}", l.resembles);
            let _ = writeln!(
                s,
                "  (a local-state correction fitted on the estimation part; not part of the written model)"
            );
        }
        for c in &self.corrections {
            let _ = writeln!(s, "\nwhat the unexplained structure looks like: {}", c.description);
            let _ = writeln!(
                s,
                "  fitted as a correction, it takes the validation nrmse from {:.4} to {:.4} (F = {:.1} {} {:.1}: {})",
                rms(self.final_nrmse.values().copied()),
                c.overall_with,
                c.f_statistic,
                if c.significant { ">" } else { "<=" },
                c.f_critical,
                if c.significant { "significant" } else { "not significant" }
            );
            let _ = writeln!(s, "  it resembles: {}", c.resembles);
            let _ = writeln!(
                s,
                "  (a data-driven stand-in for physics the catalogue lacks, not part of the written model)"
            );
        }
        if !self.not_applicable.is_empty() {
            let _ = writeln!(s, "\ncatalogue entries not tried on this model:");
            for n in &self.not_applicable {
                let _ = writeln!(s, "  {}: {}", n.effect, n.reason);
            }
        }
        let _ = writeln!(s, "\n{} simulations in {:.2} s", self.simulations, self.seconds);
        s
    }
}

/// Plot each channel's residual (measured minus model, in the channel's unit) before and
/// after the accepted effects: `DIR/residual_CHANNEL.svg`.
pub fn plot_residuals(
    dir: &Path,
    time: &[f64],
    channels: &[(String, String, Vec<f64>, Vec<f64>)],
) -> Result<Vec<std::path::PathBuf>, String> {
    use plotters::prelude::*;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let mut out = Vec::new();
    for (name, unit, before, after) in channels {
        let f = crate::recording::unit_factor(unit);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in before.iter().chain(after) {
            lo = lo.min(v / f);
            hi = hi.max(v / f);
        }
        if !(lo.is_finite() && hi.is_finite()) || time.len() < 2 {
            continue;
        }
        let pad = 0.05 * (hi - lo).max(1e-12);
        let path = dir.join(format!("residual_{}.svg", name.replace(['/', ' '], "_")));
        let (t0, t1) = (time[0], time[time.len() - 1]);
        use crate::output::other;
        crate::output::write_atomically(&path, |tmp| {
            let root = SVGBackend::new(tmp, (1000, 500)).into_drawing_area();
            root.fill(&WHITE).map_err(other)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(format!("{name}: residual before and after the effects"), ("sans-serif", 20))
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(65)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
                .map_err(other)?;
            chart
                .configure_mesh()
                .x_desc("time [s]")
                .y_desc(format!("measured - model [{unit}]"))
                .draw()
                .map_err(other)?;
            for (i, (label, v)) in [("baseline", before), ("with the accepted effects", after)].into_iter().enumerate()
            {
                let color = if i == 0 { RED.to_rgba() } else { BLUE.to_rgba() };
                let pts: Vec<(f64, f64)> = time.iter().zip(v).map(|(t, y)| (*t, y / f)).collect();
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                    .map_err(other)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(other)?;
            root.present().map_err(other)?;
            Ok(())
        })
        .map_err(|e| e.to_string())?;
        out.push(path);
    }
    Ok(out)
}

/// The fit before and after, like the thesis's figures 6.1 and 6.11: per channel the
/// measured series (in its own, possibly concealed, scale) and the model's prediction
/// through the calibrated sensor (`measured - residual`) with the baseline and with the
/// accepted effects, over the validation simulation's time. `measured(name)` gives the
/// measured series on that time. Files `fit_CHANNEL.svg`.
pub fn plot_fits(
    dir: &Path,
    time: &[f64],
    channels: &[(String, String, Vec<f64>, Vec<f64>)],
    measured: &dyn Fn(&str) -> Option<Vec<f64>>,
) -> Result<Vec<std::path::PathBuf>, String> {
    use crate::recording::{plot_stack, TimePanel};
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let mut out = Vec::new();
    for (name, unit, rec) in fit_recordings(time, channels, measured, "with the accepted effects") {
        let names: Vec<String> = rec.channels.iter().map(|c| c.name.clone()).collect();
        let path = dir.join(format!("fit_{}.svg", name.replace(['/', ' '], "_")));
        plot_stack(
            &rec,
            &[TimePanel { y_label: format!("{name} [{unit}] (sensor scale)"), channels: names }],
            &path,
            &format!("{name}: measured, the baseline and with the accepted effects"),
        )?;
        out.push(path);
    }
    Ok(out)
}

/// Per channel with a measured series on `time` (`measured(name)`), a recording of three
/// channels in the channel's unit: `NAME measured`, `NAME baseline` and `NAME {final_label}`,
/// the model's predictions through the calibrated sensor (`measured - residual`). What the fit
/// plots and the HTML report draw.
pub fn fit_recordings(
    time: &[f64],
    channels: &[(String, String, Vec<f64>, Vec<f64>)],
    measured: &dyn Fn(&str) -> Option<Vec<f64>>,
    final_label: &str,
) -> Vec<(String, String, Recording)> {
    use crate::recording::Channel;
    let mut out = Vec::new();
    for (name, unit, before, after) in channels {
        let Some(y) = measured(name) else { continue };
        if y.len() != time.len() || before.len() != time.len() || after.len() != time.len() {
            continue;
        }
        let dim = crate::recording::parse_header(&format!("x [{unit}]"))
            .map(|h| h.2)
            .unwrap_or(crate::units::Dim::DIMENSIONLESS);
        let ch =
            |label: &str, v: Vec<f64>| Channel { name: format!("{name} {label}"), unit: unit.clone(), dim, values: v };
        let baseline = y.iter().zip(before).map(|(a, r)| a - r).collect();
        let model = y.iter().zip(after).map(|(a, r)| a - r).collect();
        // the measurement first: drawn under the model
        let rec = Recording {
            time: time.to_vec(),
            channels: vec![ch("measured", y), ch("baseline", baseline), ch(final_label, model)],
        };
        out.push((name.clone(), unit.clone(), rec));
    }
    out
}

/// Measured and fitted channels of a recording, for plotting (unit of each channel).
pub fn unit_of(rec: &Recording, name: &str) -> String {
    rec.channel(name).map(|c| c.unit.clone()).unwrap_or_default()
}
