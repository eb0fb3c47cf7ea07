//! population.arrow: the expected number of a population's objects in
//! each regime, and the objects' name and class columns.

use std::collections::BTreeMap;

use super::*;
use crate::io::Column;
use crate::regimes::Regime;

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
