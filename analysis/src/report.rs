//! The campaign's tables as text for the terminal: what `despin run` prints
//! at the end and `despin analyze` prints again from runs.arrow.

use std::fmt::Write;

use crate::regimes::Regime;
use crate::tables::{ALL, CrossCell, RankCorrelation, RegimeCount, TimeSummary};

/// A time with the precision that suits it: 1234, 12.3, 0.123.
fn short(x: f64) -> String {
    if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 1.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

fn days(x: Option<f64>) -> String {
    x.map_or("-".into(), short)
}

fn years(x: Option<f64>) -> String {
    x.map_or("-".into(), |d| short(d / engine::constants::DAYS_PER_YEAR))
}

/// The width of the group column: the longest name, at least 12.
fn group_width<'a>(groups: impl Iterator<Item = &'a str>) -> usize {
    groups.map(str::len).max().unwrap_or(0).max(12)
}

/// Regime counts per group (one line each) and the probabilities over all
/// runs with their intervals.
pub fn final_regimes(table: &[RegimeCount]) -> String {
    let mut s = String::new();
    let horizon = table.first().map_or(0.0, |r| r.t_years);
    let g = group_width(table.iter().map(|r| r.group.as_str()));
    let _ = writeln!(s, "Final regimes at {} years (counts; failed runs are left out):", short(horizon));
    let _ = write!(s, "  {:<g$} {:>5} {:>6}", "group", "runs", "failed");
    for r in Regime::ALL {
        let _ = write!(s, " {:>8}", r.short());
    }
    s.push('\n');
    for chunk in table.chunks(Regime::ALL.len()) {
        let _ = write!(s, "  {:<g$} {:>5} {:>6}", chunk[0].group, chunk[0].runs, chunk[0].failed);
        for c in chunk {
            let _ = write!(s, " {:>8}", c.count);
        }
        s.push('\n');
    }
    if let Some(all) = table.chunks(Regime::ALL.len()).find(|c| c[0].group == ALL) {
        let _ = writeln!(s, "Over all {} runs (95% Wilson intervals):", all[0].runs);
        for c in all {
            let _ = writeln!(
                s,
                "  {:<28} {:>5}  {:>6.3} [{:.3}, {:.3}]",
                c.regime.name(),
                c.count,
                c.probability,
                c.ci_low,
                c.ci_high
            );
        }
    }
    s
}

/// The share of each regime over time, for every group.
pub fn regimes_over_time(table: &[RegimeCount]) -> String {
    let mut s = String::new();
    let g = group_width(table.iter().map(|r| r.group.as_str()));
    let _ = writeln!(s, "Regimes over time (share of the runs reaching each time, %):");
    let _ = write!(s, "  {:<g$} {:>7} {:>5}", "group", "years", "runs");
    for r in Regime::ALL {
        let _ = write!(s, " {:>8}", r.short());
    }
    s.push('\n');
    for chunk in table.chunks(Regime::ALL.len()) {
        let _ = write!(s, "  {:<g$} {:>7} {:>5}", chunk[0].group, short(chunk[0].t_years), chunk[0].runs);
        for c in chunk {
            let p = if c.runs == 0 { "-".to_string() } else { format!("{:.1}", 100.0 * c.probability) };
            let _ = write!(s, " {p:>8}");
        }
        s.push('\n');
    }
    s
}

/// Deceleration times per group.
pub fn deceleration(table: &[TimeSummary]) -> String {
    let mut s = String::new();
    let g = group_width(table.iter().map(|r| r.group.as_str()));
    let _ = writeln!(
        s,
        "Deceleration stage (days; mean..p95 over the runs whose stage ended; KM: Kaplan-Meier over all runs, the others censored at the horizon):"
    );
    let _ = writeln!(
        s,
        "  {:<g$} {:>5} {:>5} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}",
        "group", "runs", "ended", "mean", "std", "p05", "p50", "p95", "KM p50", "KM p75", "e-fold"
    );
    for r in table {
        let _ = writeln!(
            s,
            "  {:<g$} {:>5} {:>5} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}",
            r.group,
            r.runs,
            r.ended,
            days(r.mean),
            days(r.std),
            days(r.quantiles[1]),
            days(r.quantiles[3]),
            days(r.quantiles[5]),
            days(r.km[1]),
            days(r.km[2]),
            days(r.extra[1]),
        );
    }
    s
}

/// When the final regime set in, per group.
pub fn settling(table: &[TimeSummary]) -> String {
    let mut s = String::new();
    let g = group_width(table.iter().map(|r| r.group.as_str()));
    let _ = writeln!(
        s,
        "Time to the final regime (years; over the runs that settled; KM: all runs, chaos and decelerating censored at the horizon):"
    );
    let _ = writeln!(
        s,
        "  {:<g$} {:>5} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7}",
        "group", "runs", "settled", "p25", "p50", "p75", "KM p50", "KM p75"
    );
    for r in table {
        let _ = writeln!(
            s,
            "  {:<g$} {:>5} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7}",
            r.group,
            r.runs,
            r.ended,
            years(r.quantiles[2]),
            years(r.quantiles[3]),
            years(r.quantiles[4]),
            years(r.km[1]),
            years(r.km[2]),
        );
    }
    s
}

/// A cell's counts as `C12 E8`: the regimes' letters (legend printed
/// with the table) and their counts.
fn cell_text(counts: &[u64; 7]) -> String {
    let parts: Vec<String> = Regime::ALL
        .iter()
        .zip(counts)
        .filter(|(_, n)| **n > 0)
        .map(|(r, n)| format!("{}{n}", r.letter()))
        .collect();
    if parts.is_empty() { "-".into() } else { parts.join(" ") }
}

/// The cross tables, one per orbit: moment directions down, (|m|, F)
/// across.
pub fn cross_tables(cells: &[CrossCell]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Final regimes by residual moment direction (rows) and (|m| A m^2, F S m^4) (columns):\n  G gravitational_stabilization, M magnetic_rotation, T magnetic_tumbling, E eddy_current_rotation (9:5), R resonance_19_10, C chaos, D decelerating"
    );
    let mut orbits: Vec<(f64, f64)> = cells.iter().map(|c| (c.altitude_km, c.inclination_deg)).collect();
    orbits.dedup();
    for (alt, inc) in orbits {
        let here: Vec<&CrossCell> =
            cells.iter().filter(|c| c.altitude_km == alt && c.inclination_deg == inc).collect();
        let mut columns: Vec<(f64, f64)> = here.iter().map(|c| (c.moment_a_m2, c.f_scale_s_m4)).collect();
        columns.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        columns.dedup();
        let mut rows: Vec<&str> = here.iter().map(|c| c.moment_direction.as_str()).collect();
        rows.sort();
        rows.dedup();
        let width = here.iter().map(|c| cell_text(&c.counts).len()).max().unwrap_or(1).max(14);
        let _ = writeln!(s, "  orbit {alt} km, {inc} deg:");
        let _ = write!(s, "    {:<6}", "m dir");
        for (m, f) in &columns {
            let _ = write!(s, " {:>width$}", format!("{m}, {f:.3e}"));
        }
        s.push('\n');
        for row in rows {
            let _ = write!(s, "    {row:<6}");
            for (m, f) in &columns {
                let cell = here
                    .iter()
                    .find(|c| c.moment_direction == row && c.moment_a_m2 == *m && c.f_scale_s_m4 == *f);
                let _ = write!(s, " {:>width$}", cell.map_or("".into(), |c| cell_text(&c.counts)));
            }
            s.push('\n');
        }
    }
    s
}

/// Spearman and partial rank correlations, output by output.
pub fn rank_correlations(rows: &[RankCorrelation]) -> String {
    let mut s = String::new();
    let w = rows.iter().map(|r| r.output.len()).max().unwrap_or(6).max(6);
    let f = rows.iter().map(|r| r.factor.len()).max().unwrap_or(6).max(6);
    let _ = writeln!(
        s,
        "Rank correlations of the outputs with the sampled factors (Spearman; PRCC with the other factors removed):"
    );
    let _ = writeln!(s, "  {:<w$} {:<f$} {:>9} {:>9} {:>6}", "output", "factor", "spearman", "prcc", "n");
    for r in rows {
        let _ =
            writeln!(s, "  {:<w$} {:<f$} {:>9.3} {:>9.3} {:>6}", r.output, r.factor, r.spearman, r.prcc, r.n);
    }
    s
}
