//! cross_table.arrow: the paper's regime counts by moment direction and
//! (|m|, F) cell, per orbit.

use std::collections::BTreeMap;

use super::*;
use crate::io::Column;
use crate::regimes::Regime;
use crate::runs::RunRow;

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
