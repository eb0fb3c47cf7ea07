//! The groups of a campaign's rows, and the columns that define them.

use std::collections::BTreeMap;

use crate::io::Column;
use crate::runs::{FactorId, RunRow};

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
        out.iter().filter(|(n, _)| FactorId::is_column(n)).map(|(_, v)| v).collect();
    let key =
        |g: &String| -> Vec<u64> { factors.iter().map(|v| v.get(g).map_or(0, |x| x.to_bits())).collect() };
    let determined = |values: &BTreeMap<String, f64>| {
        let mut seen: BTreeMap<Vec<u64>, u64> = BTreeMap::new();
        values.iter().all(|(g, v)| *seen.entry(key(g)).or_insert(v.to_bits()) == v.to_bits())
    };
    let keep: Vec<bool> =
        out.iter().map(|(n, v)| FactorId::is_column(n) || factors.is_empty() || !determined(v)).collect();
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

pub(super) fn ok<'a>(rows: &[&'a RunRow]) -> Vec<&'a RunRow> {
    rows.iter().copied().filter(|r| r.is_ok()).collect()
}
