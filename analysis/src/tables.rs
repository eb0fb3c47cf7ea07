//! The campaign's aggregate tables, computed from the rows of runs.arrow
//! alone (so `despin analyze` reproduces what `despin run` wrote): regime
//! probabilities with Wilson intervals, per group and over all runs, at the
//! horizon and at chosen times; deceleration-time summaries with a
//! Kaplan-Meier estimate that keeps the runs still braking at the horizon;
//! the time to reach the final regime, likewise; and the paper's cross
//! tables of regime counts by residual-moment direction and (|m|, F) cell.
//!
//! Failed runs are left out of every probability and summary (they are
//! counted in the `failed` columns), since their regime is unknown.
//! Groups appear in the order of their first run, then `all`.

use std::collections::BTreeMap;

use crate::io::Column;
use crate::regimes::{Regime, window_ends};
use crate::runs::RunRow;
use crate::stats::{SurvivalStep, Z95, kaplan_meier, quantile_sorted, wilson_interval};

/// The name of the group of every run.
pub const ALL: &str = "all";

/// The groups of `rows` in the order of their first run, then `all`, each
/// with its rows.
pub fn groups(rows: &[RunRow]) -> Vec<(String, Vec<&RunRow>)> {
    let mut order: Vec<String> = Vec::new();
    let mut members: BTreeMap<&str, Vec<&RunRow>> = BTreeMap::new();
    for r in rows {
        if !members.contains_key(r.group.as_str()) {
            order.push(r.group.clone());
        }
        members.entry(&r.group).or_default().push(r);
    }
    let mut out: Vec<(String, Vec<&RunRow>)> =
        order.into_iter().map(|g| (g.clone(), members.remove(g.as_str()).unwrap())).collect();
    out.push((ALL.into(), rows.iter().collect()));
    out
}

/// The columns that define the groups of `rows`: every quantity that is
/// the same in all runs of each group and differs between groups, with its
/// value per group (by name). The factor columns of runs.arrow come first,
/// under their dotted keys (a factorial design's levels); when a group is
/// a `[[cells]]` entry whose values are fixed, the README input columns
/// that tell the cells apart (`altitude_km`, `f_xx`, `moment_x`, ...).
pub fn group_factors(rows: &[RunRow]) -> Vec<(String, BTreeMap<String, f64>)> {
    type Value = Box<dyn Fn(&RunRow) -> Option<f64>>;
    let mut candidates: Vec<(String, Value)> = Vec::new();
    for c in crate::runs::factor_columns(rows) {
        let name = c.clone();
        candidates.push((c, Box::new(move |r: &RunRow| r.factor(&name))));
    }
    for (name, get, _) in crate::runs::INPUTS {
        candidates.push((name.to_string(), Box::new(move |r: &RunRow| Some(get(r)))));
    }
    let groups = groups(rows);
    let mut out: Vec<(String, BTreeMap<String, f64>)> = Vec::new();
    for (name, get) in candidates {
        let mut values = BTreeMap::new();
        let constant = groups.iter().filter(|(g, _)| g != ALL).all(|(g, members)| {
            let first = get(members[0]);
            let same = members.iter().all(|r| get(r).map(f64::to_bits) == first.map(f64::to_bits));
            if let (true, Some(v)) = (same, first) {
                values.insert(g.clone(), v);
            }
            same && first.is_some()
        });
        let distinct: std::collections::BTreeSet<u64> = values.values().map(|v| v.to_bits()).collect();
        if constant && distinct.len() > 1 {
            out.push((name, values));
        }
    }
    // An input column that the factor columns determine adds nothing (a
    // spherical tensor's scale fixes f_xx, f_yy, f_zz); one that tells
    // apart groups of equal factors (cells with different moments) stays.
    let factors: Vec<&BTreeMap<String, f64>> =
        out.iter().filter(|(n, _)| n.contains('.')).map(|(_, v)| v).collect();
    let key =
        |g: &String| -> Vec<u64> { factors.iter().map(|v| v.get(g).map_or(0, |x| x.to_bits())).collect() };
    let determined = |values: &BTreeMap<String, f64>| {
        let mut seen: BTreeMap<Vec<u64>, u64> = BTreeMap::new();
        values.iter().all(|(g, v)| *seen.entry(key(g)).or_insert(v.to_bits()) == v.to_bits())
    };
    let keep: Vec<bool> =
        out.iter().map(|(n, v)| n.contains('.') || factors.is_empty() || !determined(v)).collect();
    out.into_iter().zip(keep).filter(|(_, k)| *k).map(|(c, _)| c).collect()
}

/// The group-defining columns of [`group_factors`] for a table whose rows
/// belong to `groups` (null for the group `all`).
pub fn group_columns(factors: &[(String, BTreeMap<String, f64>)], groups: &[String]) -> Vec<Column> {
    factors
        .iter()
        .map(|(name, values)| {
            Column::Named(name.clone(), groups.iter().map(|g| values.get(g).copied()).collect())
        })
        .collect()
}

/// Inserts the group-defining columns after a table's `group` column.
pub fn with_group_columns(
    mut columns: Vec<Column>,
    factors: &[(String, BTreeMap<String, f64>)],
) -> Vec<Column> {
    let Some(Column::Text("group", groups)) = columns.first() else { return columns };
    let extra = group_columns(factors, &groups.clone());
    columns.splice(1..1, extra);
    columns
}

fn ok<'a>(rows: &[&'a RunRow]) -> Vec<&'a RunRow> {
    rows.iter().copied().filter(|r| r.is_ok()).collect()
}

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

fn counts(group: &str, t_years: f64, regimes: &[Regime], failed: u64) -> Vec<RegimeCount> {
    let runs = regimes.len() as u64;
    Regime::ALL
        .into_iter()
        .map(|regime| {
            let count = regimes.iter().filter(|r| **r == regime).count() as u64;
            let (ci_low, ci_high) = wilson_interval(count, runs, Z95);
            let probability = if runs == 0 { f64::NAN } else { count as f64 / runs as f64 };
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

fn regime_of(r: &RunRow) -> Option<Regime> {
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

const DAYS_PER_YEAR: f64 = engine::constants::DAYS_PER_YEAR;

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
    c.extend([
        Column::Text("regime", rows.iter().map(|r| r.regime.name().into()).collect()),
        Column::Count("count", rows.iter().map(|r| r.count).collect()),
        Column::Count("runs", rows.iter().map(|r| r.runs).collect()),
        Column::Real(
            "probability",
            rows.iter().map(|r| Some(r.probability).filter(|p| p.is_finite())).collect(),
        ),
        Column::Real("ci_low", rows.iter().map(|r| Some(r.ci_low)).collect()),
        Column::Real("ci_high", rows.iter().map(|r| Some(r.ci_high)).collect()),
        Column::Count("failed", rows.iter().map(|r| r.failed).collect()),
    ]);
    c
}

/// One row of population.arrow: at a reported time, the number of the
/// population's objects in a regime.
#[derive(Clone, Debug, PartialEq)]
pub struct PopulationCount {
    /// Years from the start.
    pub t_years: f64,
    /// The regime.
    pub regime: Regime,
    /// Objects with classified runs at `t_years`.
    pub objects: u64,
    /// The expected number of objects in the regime: the sum of their
    /// probabilities.
    pub expected: f64,
    /// 95% interval of that expectation (the runs' sampling error;
    /// [`crate::stats::sum_interval`]).
    pub expected_low: f64,
    /// See `expected_low`.
    pub expected_high: f64,
    /// 2.5% and 97.5% quantiles of the number itself, were each object in
    /// the regime independently with its estimated probability (the
    /// Poisson binomial): the spread a census would see.
    pub count_low: u64,
    /// See `count_low`.
    pub count_high: u64,
}

/// The population summary from regimes_over_time's rows: for every
/// reported time and regime, the objects (every group but `all`) summed.
pub fn population_summary(over_time: &[RegimeCount]) -> Vec<PopulationCount> {
    // The objects' rows (with classified runs) by time and regime, in one
    // pass; every time and regime of the table has its entry, in order
    // (the times are positive, so their bits order as they do).
    let mut cells: BTreeMap<(u64, usize), Vec<&RegimeCount>> = BTreeMap::new();
    for r in over_time {
        let of = cells.entry((r.t_years.to_bits(), r.regime.index())).or_default();
        if r.group != ALL && r.runs > 0 {
            of.push(r);
        }
    }
    cells
        .into_iter()
        .map(|((t, regime), of)| {
            let counts: Vec<(u64, u64)> = of.iter().map(|r| (r.count, r.runs)).collect();
            let (expected, expected_low, expected_high) = crate::stats::sum_interval(&counts);
            let pmf = crate::stats::poisson_binomial(&of.iter().map(|r| r.probability).collect::<Vec<_>>());
            PopulationCount {
                t_years: f64::from_bits(t),
                regime: Regime::ALL[regime],
                objects: of.len() as u64,
                expected,
                expected_low,
                expected_high,
                count_low: crate::stats::count_quantile(&pmf, 0.025) as u64,
                count_high: crate::stats::count_quantile(&pmf, 0.975) as u64,
            }
        })
        .collect()
}

/// The columns of population.arrow.
pub fn population_columns(rows: &[PopulationCount]) -> Vec<Column> {
    vec![
        Column::Real("t_years", rows.iter().map(|r| Some(r.t_years)).collect()),
        Column::Text("regime", rows.iter().map(|r| r.regime.name().into()).collect()),
        Column::Count("objects", rows.iter().map(|r| r.objects).collect()),
        Column::Real("expected_objects", rows.iter().map(|r| Some(r.expected)).collect()),
        Column::Real("expected_low", rows.iter().map(|r| Some(r.expected_low)).collect()),
        Column::Real("expected_high", rows.iter().map(|r| Some(r.expected_high)).collect()),
        Column::Count("count_low", rows.iter().map(|r| r.count_low).collect()),
        Column::Count("count_high", rows.iter().map(|r| r.count_high).collect()),
    ]
}

/// Inserts a population's `name` and `class` columns after a table's
/// `group` column (empty for `all`).
pub fn with_object_columns(mut columns: Vec<Column>, objects: &[crate::runs::ObjectName]) -> Vec<Column> {
    if objects.is_empty() {
        return columns;
    }
    let Some(Column::Text("group", groups)) = columns.first() else { return columns };
    let by_id: std::collections::HashMap<&str, &crate::runs::ObjectName> =
        objects.iter().map(|o| (o.id.as_str(), o)).collect();
    let find = |g: &String| by_id.get(g.as_str());
    let names = groups.iter().map(|g| find(g).map_or(String::new(), |o| o.name.clone())).collect();
    let classes = groups.iter().map(|g| find(g).map_or(String::new(), |o| o.class.clone())).collect();
    columns.splice(1..1, [Column::Text("name", names), Column::Text("class", classes)]);
    columns
}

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

const QUANTILES: [f64; 7] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0];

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

/// The residual moment's direction in body axes as a label: `x`, `y`,
/// `z`, `d` (the diagonal (1, 1, 1)/sqrt 3), with a `-` for the opposite
/// ones, `none` for no moment, and `other`.
pub fn moment_direction(m: [f64; 3]) -> String {
    let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
    if norm == 0.0 {
        return "none".into();
    }
    let u = m.map(|x| x / norm);
    let s = 1.0 / 3f64.sqrt();
    let named = [("x", [1.0, 0.0, 0.0]), ("y", [0.0, 1.0, 0.0]), ("z", [0.0, 0.0, 1.0]), ("d", [s, s, s])];
    for (name, v) in named {
        let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        if (dot - 1.0).abs() < 1e-9 {
            return name.into();
        }
        if (dot + 1.0).abs() < 1e-9 {
            return format!("-{name}");
        }
    }
    "other".into()
}

/// One cell of a cross table.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossCell {
    /// Orbit inclination, deg.
    pub inclination_deg: f64,
    /// Orbit altitude, km.
    pub altitude_km: f64,
    /// See [`moment_direction`].
    pub moment_direction: String,
    /// |m|, A m^2.
    pub moment_a_m2: f64,
    /// The tensor's scale, trace/3, S m^4.
    pub f_scale_s_m4: f64,
    /// Final-regime counts, in [`Regime::ALL`] order.
    pub counts: [u64; 7],
}

/// Regime counts by orbit, moment direction and (|m|, F) cell: the
/// paper's tables. `None` when the campaign is not such a design: more
/// than `max_cells` distinct cells per orbit, a group whose runs have
/// different orbits, |m| or F (drawn, not levels: a Monte Carlo design
/// whose altitude or F is drawn would make a cell of every run), or
/// directions that are not named.
pub fn cross_table(rows: &[RunRow], max_cells: usize) -> Option<Vec<CrossCell>> {
    let round = |x: f64| if x == 0.0 { 0.0 } else { format!("{x:.6e}").parse::<f64>().unwrap() };
    let mut cells: BTreeMap<(u64, u64, String, u64, u64), [u64; 7]> = BTreeMap::new();
    let mut of_group: BTreeMap<&str, [u64; 4]> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.is_ok()) {
        let Some(regime) = regime_of(r) else { continue };
        let dir = moment_direction(r.moment);
        if dir == "other" {
            return None;
        }
        let mag = round((r.moment.iter().map(|x| x * x).sum::<f64>()).sqrt());
        let f = round((r.tensor[0] + r.tensor[1] + r.tensor[2]) / 3.0);
        let key = (
            round(r.inclination_deg).to_bits(),
            round(r.altitude_km).to_bits(),
            dir,
            mag.to_bits(),
            f.to_bits(),
        );
        let without_direction = [key.0, key.1, key.3, key.4];
        if *of_group.entry(r.group.as_str()).or_insert(without_direction) != without_direction {
            return None;
        }
        cells.entry(key).or_default()[regime.index()] += 1;
    }
    let out: Vec<CrossCell> = cells
        .into_iter()
        .map(|((i, a, dir, m, f), counts)| CrossCell {
            inclination_deg: f64::from_bits(i),
            altitude_km: f64::from_bits(a),
            moment_direction: dir,
            moment_a_m2: f64::from_bits(m),
            f_scale_s_m4: f64::from_bits(f),
            counts,
        })
        .collect();
    let mut per_orbit: BTreeMap<(u64, u64), usize> = BTreeMap::new();
    for c in &out {
        *per_orbit.entry((c.inclination_deg.to_bits(), c.altitude_km.to_bits())).or_default() += 1;
    }
    (per_orbit.values().all(|n| *n <= max_cells)).then_some(out)
}

/// cross_table.arrow: one row per cell and regime.
pub fn cross_columns(cells: &[CrossCell]) -> Vec<Column> {
    let rows: Vec<(&CrossCell, usize)> = cells.iter().flat_map(|c| (0..7).map(move |k| (c, k))).collect();
    vec![
        Column::Real("altitude_km", rows.iter().map(|(c, _)| Some(c.altitude_km)).collect()),
        Column::Real("inclination_deg", rows.iter().map(|(c, _)| Some(c.inclination_deg)).collect()),
        Column::Text("moment_direction", rows.iter().map(|(c, _)| c.moment_direction.clone()).collect()),
        Column::Real("moment_a_m2", rows.iter().map(|(c, _)| Some(c.moment_a_m2)).collect()),
        Column::Real("f_scale_s_m4", rows.iter().map(|(c, _)| Some(c.f_scale_s_m4)).collect()),
        Column::Text("regime", rows.iter().map(|(_, k)| Regime::ALL[*k].name().into()).collect()),
        Column::Count("count", rows.iter().map(|(c, k)| c.counts[*k]).collect()),
        Column::Count("runs", rows.iter().map(|(c, _)| c.counts.iter().sum()).collect()),
    ]
}

/// One row of rank_correlations.arrow.
#[derive(Clone, Debug, PartialEq)]
pub struct RankCorrelation {
    /// The output (see [`crate::outputs`]).
    pub output: String,
    /// The factor.
    pub factor: String,
    /// Spearman's rank correlation.
    pub spearman: f64,
    /// The partial rank correlation (the other factors' ranks removed).
    pub prcc: f64,
    /// Runs used.
    pub n: u64,
}

/// Spearman and partial rank correlations of every output with every
/// factor, over the completed runs. `factors[k]` are the factor values of
/// row k (names in `names`); a factor constant over the runs is left out,
/// as is an output constant over them, and PRCC needs more runs than
/// factors plus two (NaN otherwise).
pub fn rank_correlations(rows: &[RunRow], names: &[String], factors: &[Vec<f64>]) -> Vec<RankCorrelation> {
    let mut out = Vec::new();
    for (output, values) in crate::outputs::outputs(rows) {
        let used: Vec<usize> = (0..rows.len()).filter(|&i| values[i].is_some()).collect();
        let y: Vec<f64> = used.iter().map(|&i| values[i].unwrap()).collect();
        if y.iter().all(|v| *v == y[0]) || used.len() < 3 {
            continue;
        }
        let columns: Vec<(usize, Vec<f64>)> = (0..names.len())
            .map(|j| (j, used.iter().map(|&i| factors[i][j]).collect::<Vec<f64>>()))
            .filter(|(_, x)| x.iter().any(|v| *v != x[0]))
            .collect();
        let x: Vec<Vec<f64>> = columns.iter().map(|(_, x)| x.clone()).collect();
        let partial =
            if used.len() > x.len() + 2 { crate::sensitivity::prcc(&x, &y) } else { vec![f64::NAN; x.len()] };
        for ((j, xj), p) in columns.iter().zip(partial) {
            out.push(RankCorrelation {
                output: output.clone(),
                factor: names[*j].clone(),
                spearman: crate::sensitivity::spearman(xj, &y),
                prcc: p,
                n: used.len() as u64,
            });
        }
    }
    out
}

/// rank_correlations.arrow.
pub fn rank_columns(rows: &[RankCorrelation]) -> Vec<Column> {
    let finite = |x: f64| x.is_finite().then_some(x);
    vec![
        Column::Text("output", rows.iter().map(|r| r.output.clone()).collect()),
        Column::Text("factor", rows.iter().map(|r| r.factor.clone()).collect()),
        Column::Real("spearman", rows.iter().map(|r| finite(r.spearman)).collect()),
        Column::Real("prcc", rows.iter().map(|r| finite(r.prcc)).collect()),
        Column::Count("n", rows.iter().map(|r| r.n).collect()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regimes::Regime;
    use crate::runs::RunStatus;

    fn row(group: &str, decel: Option<f64>, status: &str) -> RunRow {
        RunRow {
            group: group.into(),
            status: if status == "ok" { RunStatus::Ok } else { RunStatus::Failed },
            horizon_days: 100.0,
            deceleration_days: decel,
            regime: Some(if decel.is_some() { Regime::Chaos } else { Regime::Decelerating }),
            ..RunRow::default()
        }
    }

    #[test]
    fn a_cross_table_needs_each_group_on_one_orbit_moment_and_tensor() {
        let run = |k: usize, altitude: f64| RunRow {
            altitude_km: altitude,
            inclination_deg: 97.8,
            moment: if k.is_multiple_of(2) { [10.0, 0.0, 0.0] } else { [0.0, 0.0, 10.0] },
            tensor: [62.5e3, 62.5e3, 62.5e3, 0.0, 0.0, 0.0],
            regime: Some(if k.is_multiple_of(2) {
                Regime::MagneticRotation
            } else {
                Regime::EddyCurrentRotation
            }),
            ..row("g", Some(1.0), "ok")
        };
        // Two cells (x and z) of four runs each, in one group (directions
        // drawn from levels).
        let levels: Vec<RunRow> = (0..8).map(|k| run(k, 770.0)).collect();
        let cells = cross_table(&levels, 64).expect("a cross table");
        assert_eq!(cells.len(), 2);
        assert_eq!(cells.iter().map(|c| c.moment_direction.as_str()).collect::<Vec<_>>(), ["x", "z"]);
        assert_eq!(cells[0].counts[Regime::MagneticRotation.index()], 4);
        // A drawn altitude: an orbit, so a cell, per run: no table.
        // (The same altitudes as levels, a group each, make one.)
        let drawn: Vec<RunRow> = (0..8).map(|k| run(k, 700.0 + k as f64)).collect();
        assert!(cross_table(&drawn, 64).is_none());
        let levels: Vec<RunRow> =
            drawn.into_iter().map(|r| RunRow { group: format!("h={}", r.altitude_km), ..r }).collect();
        assert_eq!(cross_table(&levels, 64).map(|c| c.len()), Some(8));
    }

    #[test]
    fn time_summaries_keep_censored_runs_in_the_kaplan_meier_quantiles_only() {
        // Hand computation: times 10, 20, 30, then two runs censored at 100
        // and a failed run (left out). S = 4/5, 3/5, 2/5 after 10, 20, 30:
        // KM p25 is the first time S <= 0.75 (20), p50 the first S <= 0.5
        // (30), p75 never (S stays 0.4).
        let rows = vec![
            row("a", Some(30.0), "ok"),
            row("a", Some(10.0), "ok"),
            row("a", None, "ok"),
            row("a", Some(20.0), "ok"),
            row("a", None, "ok"),
            row("a", Some(1.0), "failed"),
        ];
        let s = time_summaries(&rows, |r| r.deceleration_days, |_| None);
        assert_eq!(s.len(), 2);
        let a = &s[0];
        assert_eq!((a.group.as_str(), a.runs, a.ended), ("a", 5, 3));
        assert_eq!(a.mean, Some(20.0));
        assert_eq!(a.std, Some(10.0));
        assert_eq!(a.quantiles[0], Some(10.0));
        assert_eq!(a.quantiles[3], Some(20.0));
        assert_eq!(a.quantiles[6], Some(30.0));
        assert_eq!(a.km, [Some(20.0), Some(30.0), None]);
        assert_eq!(s[1].group, ALL);
    }

    #[test]
    fn regime_counts_cover_every_regime_and_leave_failed_runs_out() {
        let rows = vec![row("a", Some(1.0), "ok"), row("b", None, "ok"), row("b", None, "failed")];
        let t = final_regimes(&rows);
        assert_eq!(t.len(), 3 * 7);
        let b_decel = t.iter().find(|c| c.group == "b" && c.regime == Regime::Decelerating).unwrap();
        assert_eq!((b_decel.count, b_decel.runs, b_decel.failed, b_decel.probability), (1, 1, 1, 1.0));
        let all_chaos = t.iter().find(|c| c.group == ALL && c.regime == Regime::Chaos).unwrap();
        assert_eq!((all_chaos.count, all_chaos.runs), (1, 2));
    }

    #[test]
    fn rank_correlations_see_a_monotone_factor_and_skip_constants() {
        // deceleration grows with factor a, not with b (a scramble), c is constant.
        let n = 40;
        let rows: Vec<RunRow> = (0..n)
            .map(|i| RunRow {
                status: RunStatus::Ok,
                horizon_days: 1e6,
                deceleration_days: Some(100.0 + (i as f64).powi(3)),
                final_omega_mean: Some(1.8),
                regime: Some(Regime::Chaos),
                ..RunRow::default()
            })
            .collect();
        let factors: Vec<Vec<f64>> = (0..n).map(|i| vec![i as f64, ((i * 17) % n) as f64, 5.0]).collect();
        let names = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let t = rank_correlations(&rows, &names, &factors);
        // final_omega_mean and the indicator are constant: only deceleration_days.
        assert!(t.iter().all(|r| r.output == "deceleration_days"), "{t:?}");
        assert_eq!(t.iter().map(|r| r.factor.as_str()).collect::<Vec<_>>(), ["a", "b"]);
        assert!((t[0].spearman - 1.0).abs() < 1e-12 && (t[0].prcc - 1.0).abs() < 1e-9, "{t:?}");
        assert!(t[1].spearman.abs() < 0.35 && t[1].prcc.abs() < 0.35, "{t:?}");
        assert_eq!(t[0].n, 40);
    }

    #[test]
    fn moment_directions_are_named() {
        let s = 10.0 / 3f64.sqrt();
        assert_eq!(moment_direction([10.0, 0.0, 0.0]), "x");
        assert_eq!(moment_direction([0.0, -20.0, 0.0]), "-y");
        assert_eq!(moment_direction([0.0, 0.0, 5.0]), "z");
        assert_eq!(moment_direction([s, s, s]), "d");
        assert_eq!(moment_direction([0.0; 3]), "none");
        assert_eq!(moment_direction([1.0, 2.0, 0.0]), "other");
    }

    #[test]
    fn reported_times_stop_at_the_horizon_and_include_it() {
        let rows = vec![RunRow { horizon_days: 12.0 * DAYS_PER_YEAR, ..RunRow::default() }];
        assert_eq!(report_times(&rows, &[5.0, 10.0, 25.0]), vec![5.0, 10.0, 12.0]);
        assert_eq!(report_times(&rows, &[12.0, 1.0]), vec![1.0, 12.0]);
    }

    #[test]
    fn the_columns_that_define_the_groups_are_found_and_implied_ones_left_out() {
        // Four groups: a factor `body.x` at two levels (which also sets
        // f_xx), crossed with two cells told apart by moment_x only; the
        // altitude varies within groups and defines none.
        let mut rows = Vec::new();
        for (g, (level, moment)) in [(1.0, 0.0), (2.0, 0.0), (1.0, 5.0), (2.0, 5.0)].into_iter().enumerate() {
            for k in 0..3 {
                rows.push(RunRow {
                    group: format!("g{g}"),
                    altitude_km: 700.0 + k as f64,
                    tensor: [level * 10.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    moment: [moment, 0.0, 0.0],
                    factors: vec![("body.x".into(), level)],
                    ..RunRow::default()
                });
            }
        }
        let found = group_factors(&rows);
        let names: Vec<&str> = found.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["body.x", "moment_x"]);
        let columns = group_columns(&found, &["g2".into(), ALL.into()]);
        assert_eq!(columns[0], Column::Named("body.x".into(), vec![Some(1.0), None]));
        assert_eq!(columns[1], Column::Named("moment_x".into(), vec![Some(5.0), None]));
        // One group: nothing defines it.
        assert!(group_factors(&rows[..3]).is_empty());
    }
}
