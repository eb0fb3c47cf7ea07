//! deceleration.arrow and final_regime_times.arrow: summaries of event
//! times with Kaplan-Meier estimates that keep the censored runs.

use super::*;
use crate::io::Column;
use crate::runs::RunRow;
use crate::stats::{SurvivalStep, kaplan_meier, quantile_sorted};

/// The time at which a Kaplan-Meier curve first falls to `1 - p` or below:
/// the p-quantile of the event time, censored runs included. `None` when
/// the curve stays above (too many runs censored before it gets there).
pub fn km_quantile(steps: &[SurvivalStep], p: f64) -> Option<f64> {
    steps.iter().find(|s| s.survival <= 1.0 - p + 1e-12).map(|s| s.t)
}

/// A summary of event times over a group: the plain statistics over the
/// runs whose event happened, and Kaplan-Meier quantiles over all runs with
/// the others censored at their horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSummary {
    /// The group, or `all`.
    pub group: String,
    /// Completed runs.
    pub runs: u64,
    /// Runs whose event happened (deceleration ended, final regime reached).
    pub ended: u64,
    /// Mean over `ended`, days.
    pub mean: Option<f64>,
    /// Standard deviation over `ended` (n - 1), days.
    pub std: Option<f64>,
    /// Minimum, 5, 25, 50, 75, 95% quantiles and maximum over `ended`, days.
    pub quantiles: [Option<f64>; 7],
    /// Kaplan-Meier 25, 50, 75% quantiles over all `runs`, days.
    pub km: [Option<f64>; 3],
    /// Mean and median of a second quantity over `ended` (the e-folding
    /// time for deceleration), days.
    pub extra: [Option<f64>; 2],
}

pub(super) const QUANTILES: [f64; 7] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0];

/// Summaries of the event time `time` (None: not happened by the horizon)
/// per group, with an optional second quantity `extra` averaged over the
/// runs where it is known.
pub fn time_summaries(
    rows: &[RunRow],
    time: fn(&RunRow) -> Option<f64>,
    extra: fn(&RunRow) -> Option<f64>,
) -> Vec<TimeSummary> {
    groups(rows)
        .into_iter()
        .map(|(group, members)| {
            let done = ok(&members);
            let mut times: Vec<f64> = done.iter().filter_map(|r| time(r)).collect();
            times.sort_by(f64::total_cmp);
            let n = times.len();
            let mean = (n > 0).then(|| times.iter().sum::<f64>() / n as f64);
            let std = mean
                .filter(|_| n > 1)
                .map(|m| (times.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
            let data: Vec<(f64, bool)> =
                done.iter().map(|r| time(r).map_or((r.horizon_days, false), |t| (t, true))).collect();
            let curve = kaplan_meier(&data);
            let mut second: Vec<f64> = done.iter().filter_map(|r| extra(r)).collect();
            second.sort_by(f64::total_cmp);
            let second_mean = (!second.is_empty()).then(|| second.iter().sum::<f64>() / second.len() as f64);
            TimeSummary {
                group,
                runs: done.len() as u64,
                ended: n as u64,
                mean,
                std,
                quantiles: QUANTILES.map(|p| quantile_sorted(&times, p)),
                km: [0.25, 0.5, 0.75].map(|p| km_quantile(&curve, p)),
                extra: [second_mean, quantile_sorted(&second, 0.5)],
            }
        })
        .collect()
}

/// deceleration.arrow: README's columns (over the runs whose deceleration
/// ended), then the Kaplan-Meier quantiles (all runs, the others censored
/// at the horizon) and the e-folding time.
pub fn deceleration_columns(s: &[TimeSummary]) -> Vec<Column> {
    let q = |k: usize| s.iter().map(|r| r.quantiles[k]).collect();
    vec![
        Column::Text("group", s.iter().map(|r| r.group.clone()).collect()),
        Column::Count("runs", s.iter().map(|r| r.runs).collect()),
        Column::Count("ended", s.iter().map(|r| r.ended).collect()),
        Column::Real("mean_days", s.iter().map(|r| r.mean).collect()),
        Column::Real("std_days", s.iter().map(|r| r.std).collect()),
        Column::Real("min_days", q(0)),
        Column::Real("p05_days", q(1)),
        Column::Real("p25_days", q(2)),
        Column::Real("p50_days", q(3)),
        Column::Real("p75_days", q(4)),
        Column::Real("p95_days", q(5)),
        Column::Real("max_days", q(6)),
        Column::Real("km_p25_days", s.iter().map(|r| r.km[0]).collect()),
        Column::Real("km_p50_days", s.iter().map(|r| r.km[1]).collect()),
        Column::Real("km_p75_days", s.iter().map(|r| r.km[2]).collect()),
        Column::Real("efold_mean_days", s.iter().map(|r| r.extra[0]).collect()),
        Column::Real("efold_p50_days", s.iter().map(|r| r.extra[1]).collect()),
    ]
}

/// final_regime_times.arrow: when the final regime set in, over the runs
/// that reached a settled one, and Kaplan-Meier quantiles over all runs
/// with those still chaotic or decelerating censored at the horizon.
pub fn settling_columns(s: &[TimeSummary]) -> Vec<Column> {
    let q = |k: usize| s.iter().map(|r| r.quantiles[k]).collect();
    vec![
        Column::Text("group", s.iter().map(|r| r.group.clone()).collect()),
        Column::Count("runs", s.iter().map(|r| r.runs).collect()),
        Column::Count("settled", s.iter().map(|r| r.ended).collect()),
        Column::Real("mean_days", s.iter().map(|r| r.mean).collect()),
        Column::Real("std_days", s.iter().map(|r| r.std).collect()),
        Column::Real("min_days", q(0)),
        Column::Real("p25_days", q(2)),
        Column::Real("p50_days", q(3)),
        Column::Real("p75_days", q(4)),
        Column::Real("max_days", q(6)),
        Column::Real("km_p25_days", s.iter().map(|r| r.km[0]).collect()),
        Column::Real("km_p50_days", s.iter().map(|r| r.km[1]).collect()),
        Column::Real("km_p75_days", s.iter().map(|r| r.km[2]).collect()),
    ]
}
