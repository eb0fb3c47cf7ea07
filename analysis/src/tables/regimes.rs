//! regimes.arrow and regimes_over_time.arrow: each regime's count and
//! probability with its Wilson interval, per group and over time.

use super::*;
use crate::io::Column;
use crate::regimes::{Regime, window_ends};
use crate::runs::RunRow;
use crate::stats::{Z95, wilson_interval};

/// One row of regimes.arrow (and, with a time, of regimes_over_time.arrow).
#[derive(Clone, Debug, PartialEq)]
pub struct RegimeCount {
    /// The group, or `all`.
    pub group: String,
    /// Years from the start (the horizon for the final regime).
    pub t_years: f64,
    /// The regime.
    pub regime: Regime,
    /// Runs in it.
    pub count: u64,
    /// Runs classified (completed, and reaching `t_years`).
    pub runs: u64,
    /// Failed runs of the group, not in `runs`.
    pub failed: u64,
    /// count / runs.
    pub probability: f64,
    /// 95% Wilson interval.
    pub ci_low: f64,
    /// See `ci_low`.
    pub ci_high: f64,
}

/// `count / runs` (NaN without runs) and its 95% Wilson interval: a
/// regime's probability as every table gives it.
pub(super) fn probability(count: u64, runs: u64) -> (f64, f64, f64) {
    let (ci_low, ci_high) = wilson_interval(count, runs, Z95);
    (if runs == 0 { f64::NAN } else { count as f64 / runs as f64 }, ci_low, ci_high)
}

/// The columns `count`, `runs`, `probability` (null where undefined),
/// `ci_low` and `ci_high` of `rows`, from each row's `(count, runs,
/// probability, ci_low, ci_high)`.
pub(super) fn probability_columns<T>(
    rows: &[T],
    get: impl Fn(&T) -> (u64, u64, f64, f64, f64),
) -> [Column; 5] {
    let values: Vec<_> = rows.iter().map(get).collect();
    [
        Column::Count("count", values.iter().map(|v| v.0).collect()),
        Column::Count("runs", values.iter().map(|v| v.1).collect()),
        Column::Real("probability", values.iter().map(|v| Some(v.2).filter(|p| p.is_finite())).collect()),
        Column::Real("ci_low", values.iter().map(|v| Some(v.3)).collect()),
        Column::Real("ci_high", values.iter().map(|v| Some(v.4)).collect()),
    ]
}

pub(super) fn counts(group: &str, t_years: f64, regimes: &[Regime], failed: u64) -> Vec<RegimeCount> {
    let runs = regimes.len() as u64;
    Regime::ALL
        .into_iter()
        .map(|regime| {
            let count = regimes.iter().filter(|r| **r == regime).count() as u64;
            let (probability, ci_low, ci_high) = self::probability(count, runs);
            RegimeCount {
                group: group.into(),
                t_years,
                regime,
                count,
                runs,
                failed,
                probability,
                ci_low,
                ci_high,
            }
        })
        .collect()
}

pub(super) fn regime_of(r: &RunRow) -> Option<Regime> {
    r.regime
}

/// The final regimes: every regime of every group, then `all`.
pub fn final_regimes(rows: &[RunRow]) -> Vec<RegimeCount> {
    let mut out = Vec::new();
    for (group, members) in groups(rows) {
        let completed = ok(&members);
        let done: Vec<Regime> = completed.iter().filter_map(|r| regime_of(r)).collect();
        let failed = (members.len() - completed.len()) as u64;
        let horizon = members.iter().map(|r| r.horizon_days).fold(0.0, f64::max) / DAYS_PER_YEAR;
        out.extend(counts(&group, horizon, &done, failed));
    }
    out
}

pub(super) const DAYS_PER_YEAR: f64 = engine::constants::DAYS_PER_YEAR;

/// The reported times, years: `report_years` up to the longest horizon,
/// then the horizon itself, sorted and without repeats.
pub fn report_times(rows: &[RunRow], report_years: &[f64]) -> Vec<f64> {
    let horizon = rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max) / DAYS_PER_YEAR;
    let mut t: Vec<f64> = report_years.iter().copied().filter(|t| *t < horizon - 1e-9).collect();
    t.push(horizon);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    t
}

/// The regime of run `r` in the window ending at (or last before) `t_years`;
/// `None` if the run did not reach `t_years` or was not classified.
pub fn regime_at(r: &RunRow, t_years: f64, window_days: f64) -> Option<Regime> {
    let t = t_years * DAYS_PER_YEAR;
    if !r.is_ok() || t > r.horizon_days + 1e-6 {
        return None;
    }
    let ends = window_ends(r.horizon_days, window_days);
    let k = ends.iter().rposition(|e| *e <= t + 1e-6)?;
    r.regime_windows.get(k).copied()
}

/// regimes_over_time: for every group and reported time, every regime.
pub fn regimes_over_time(rows: &[RunRow], window_days: f64, report_years: &[f64]) -> Vec<RegimeCount> {
    let mut out = Vec::new();
    let times = report_times(rows, report_years);
    for (group, members) in groups(rows) {
        let failed = (members.len() - ok(&members).len()) as u64;
        for &t in &times {
            let at: Vec<Regime> = members.iter().filter_map(|r| regime_at(r, t, window_days)).collect();
            out.extend(counts(&group, t, &at, failed));
        }
    }
    out
}

/// The columns of regimes.arrow (`with_time`: regimes_over_time.arrow).
pub fn regime_columns(rows: &[RegimeCount], with_time: bool) -> Vec<Column> {
    let mut c = vec![Column::Text("group", rows.iter().map(|r| r.group.clone()).collect())];
    if with_time {
        c.push(Column::Real("t_years", rows.iter().map(|r| Some(r.t_years)).collect()));
    }
    c.extend([Column::Text("regime", rows.iter().map(|r| r.regime.name().into()).collect())]);
    c.extend(probability_columns(rows, |r| (r.count, r.runs, r.probability, r.ci_low, r.ci_high)));
    c.push(Column::Count("failed", rows.iter().map(|r| r.failed).collect()));
    c
}
