//! The campaign's tables as text for the terminal: what `despin run` prints
//! at the end and `despin analyze` prints again from runs.arrow.

use std::fmt::Write;

use crate::groups::Names;
use crate::regimes::Regime;
use crate::tables::{CrossCell, PopulationCount, RankCorrelation, RegimeCount, TimeSummary};

/// `x` as printed to three decimals, without the sign of a value that
/// rounds to zero (never `-0.000`).
pub fn three_decimals(x: f64) -> f64 {
    if x.abs() < 5e-4 { 0.0 } else { x }
}

/// A time with the precision that suits it: 1234, 12.3, 0.123.
fn short(x: f64) -> String {
    if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 1.0 {
        format!("{x:.1}")
    } else {
        format!("{:.3}", three_decimals(x))
    }
}

fn days(x: Option<f64>) -> String {
    x.map_or("-".into(), short)
}

fn years(x: Option<f64>) -> String {
    x.map_or("-".into(), |d| short(d / engine::constants::DAYS_PER_YEAR))
}

/// Fewer runs than this behind a quantile or a rank correlation, and the
/// report says the figure is rough (or leaves it out).
pub const FEW_RUNS: u64 = 10;

/// A Wilson interval wider than this is flagged in the report.
pub const WIDE_INTERVAL: f64 = 0.5;

/// The width of the group column: the longest name, at least 12.
fn group_width(names: &Names, groups: impl Iterator<Item = String>) -> usize {
    groups.map(|g| names.of(&g).chars().count()).max().unwrap_or(0).max(12)
}

/// Regime counts per group (one line each) and the probabilities over all
/// runs with their intervals.
pub fn final_regimes(table: &[RegimeCount], names: &Names) -> String {
    let mut s = String::new();
    let horizon = table.first().map_or(0.0, |r| r.t_years);
    let g = group_width(names, table.iter().map(|r| r.group.clone()));
    let _ = writeln!(s, "Final regimes at {} years (counts; failed runs are left out):", short(horizon));
    let _ = write!(s, "  {:<g$} {:>5} {:>6}", "group", "runs", "failed");
    for r in Regime::ALL {
        let _ = write!(s, " {:>8}", r.short());
    }
    s.push('\n');
    for chunk in table.chunks(Regime::ALL.len()) {
        let _ = write!(s, "  {:<g$} {:>5} {:>6}", names.of(&chunk[0].group), chunk[0].runs, chunk[0].failed);
        for c in chunk {
            let _ = write!(s, " {:>8}", c.count);
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "Probabilities per group (95% Wilson intervals; the regimes some run reached; * an interval wider than {WIDE_INTERVAL}):"
    );
    let mut wide = false;
    for chunk in table.chunks(Regime::ALL.len()) {
        if chunk[0].runs == 0 {
            let _ = writeln!(s, "  {:<g$} no finished run", names.of(&chunk[0].group));
            continue;
        }
        let parts: Vec<String> = chunk
            .iter()
            .filter(|c| c.count > 0)
            .map(|c| {
                let flag = if c.ci_high - c.ci_low > WIDE_INTERVAL { "*" } else { "" };
                wide |= !flag.is_empty();
                format!("{} {:.2} [{:.2}, {:.2}]{flag}", c.regime.short(), c.probability, c.ci_low, c.ci_high)
            })
            .collect();
        let _ = writeln!(s, "  {:<g$} {}", names.of(&chunk[0].group), parts.join(", "));
    }
    if wide {
        let _ = writeln!(s, "  (* too few runs in the group to pin that probability down)");
    }
    s
}

/// The share of each regime over time, for every group.
pub fn regimes_over_time(table: &[RegimeCount], names: &Names) -> String {
    let mut s = String::new();
    let g = group_width(names, table.iter().map(|r| r.group.clone()));
    let _ = writeln!(s, "Regimes over time (share of the runs reaching each time, %):");
    let _ = write!(s, "  {:<g$} {:>7} {:>5}", "group", "years", "runs");
    for r in Regime::ALL {
        let _ = write!(s, " {:>8}", r.short());
    }
    s.push('\n');
    for chunk in table.chunks(Regime::ALL.len()) {
        let _ = write!(
            s,
            "  {:<g$} {:>7} {:>5}",
            names.of(&chunk[0].group),
            short(chunk[0].t_years),
            chunk[0].runs
        );
        for c in chunk {
            let p = if c.runs == 0 { "-".to_string() } else { format!("{:.1}", 100.0 * c.probability) };
            let _ = write!(s, " {p:>8}");
        }
        s.push('\n');
    }
    s
}

/// The population summary: at each reported time, the expected number of
/// objects in each regime with its interval, and the census range.
pub fn population(table: &[PopulationCount], objects: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Population ({objects} objects): expected number in each regime [95% interval of the estimate] (2.5-97.5% range of the number itself)"
    );
    for chunk in table.chunks(Regime::ALL.len()) {
        let _ = write!(s, "  {:>5} years:", short(chunk[0].t_years));
        for c in chunk.iter().filter(|c| c.expected > 0.0) {
            let _ = write!(
                s,
                "  {} {:.1} [{:.1}, {:.1}] ({}-{})",
                c.regime.short(),
                c.expected,
                c.expected_low,
                c.expected_high,
                c.count_low,
                c.count_high
            );
        }
        if chunk.iter().all(|c| c.expected == 0.0) {
            s.push_str("  (no classified runs)");
        }
        s.push('\n');
    }
    s
}

/// Deceleration times per group.
pub fn deceleration(table: &[TimeSummary], names: &Names) -> String {
    let mut s = String::new();
    let g = group_width(names, table.iter().map(|r| r.group.clone()));
    let _ = writeln!(
        s,
        "Deceleration stage (days; mean..p95 over the runs whose stage ended; KM: Kaplan-Meier over all runs, the others censored at the horizon):"
    );
    let _ = writeln!(
        s,
        "  {:<g$} {:>5} {:>5} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}",
        "group", "runs", "ended", "mean", "std", "p05", "p50", "p95", "KM p50", "KM p75", "e-fold"
    );
    let few = table.iter().any(|r| r.ended > 0 && r.ended < FEW_RUNS);
    for r in table {
        let _ = writeln!(
            s,
            "  {:<g$} {:>5} {:>5} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}{}",
            names.of(&r.group),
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
            if r.ended > 0 && r.ended < FEW_RUNS { "  (few)" } else { "" },
        );
    }
    if few {
        let _ = writeln!(s, "  (few: quantiles from fewer than {FEW_RUNS} runs, rough)");
    }
    s
}

/// When the final regime set in, per group.
pub fn settling(table: &[TimeSummary], names: &Names) -> String {
    let mut s = String::new();
    let g = group_width(names, table.iter().map(|r| r.group.clone()));
    let _ = writeln!(
        s,
        "Time to the final regime (years; over the runs that settled; KM: all runs, chaos and decelerating censored at the horizon):"
    );
    let _ = writeln!(
        s,
        "  {:<g$} {:>5} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7}",
        "group", "runs", "settled", "p25", "p50", "p75", "KM p50", "KM p75"
    );
    let few = table.iter().any(|r| r.ended > 0 && r.ended < FEW_RUNS);
    for r in table {
        let _ = writeln!(
            s,
            "  {:<g$} {:>5} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7}{}",
            names.of(&r.group),
            r.runs,
            r.ended,
            years(r.quantiles[2]),
            years(r.quantiles[3]),
            years(r.quantiles[4]),
            years(r.km[1]),
            years(r.km[2]),
            if r.ended > 0 && r.ended < FEW_RUNS { "  (few)" } else { "" },
        );
    }
    if few {
        let _ = writeln!(s, "  (few: quantiles from fewer than {FEW_RUNS} runs, rough)");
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
    let n = rows.iter().map(|r| r.n).max().unwrap_or(0);
    if n < FEW_RUNS {
        let _ =
            writeln!(s, "  too few finished runs ({n}) for rank correlations: they need at least {FEW_RUNS}");
        return s;
    }
    let _ = writeln!(s, "  {:<w$} {:<f$} {:>9} {:>9} {:>6}", "output", "factor", "spearman", "prcc", "n");
    let number = |x: f64| if x.is_finite() { format!("{:.3}", three_decimals(x)) } else { "-".into() };
    let mut undefined = false;
    for r in rows {
        undefined |= !r.prcc.is_finite() || !r.spearman.is_finite();
        let _ = writeln!(
            s,
            "  {:<w$} {:<f$} {:>9} {:>9} {:>6}",
            r.output,
            r.factor,
            number(r.spearman),
            number(r.prcc),
            r.n
        );
    }
    if undefined {
        let _ = writeln!(s, "  (-: undefined, e.g. PRCC with no more runs than factors + 2)");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_that_rounds_to_zero_prints_without_a_sign() {
        for x in [-0.0004, -0.0, -1e-12, 0.0004] {
            assert_eq!(format!("{:.3}", three_decimals(x)), "0.000", "{x}");
        }
        assert_eq!(format!("{:.3}", three_decimals(-0.0006)), "-0.001");
        assert_eq!(format!("{:.3}", three_decimals(-0.313)), "-0.313");
        assert_eq!(short(-0.0001), "0.000");
    }
    use crate::runs::{RunRow, RunStatus};
    use crate::tables;

    fn rows(n: usize) -> Vec<RunRow> {
        (0..n)
            .map(|i| RunRow {
                run_id: i as u64,
                group: "g".into(),
                status: RunStatus::Ok,
                horizon_days: 1000.0,
                regime: Some(if i % 2 == 0 { Regime::Chaos } else { Regime::MagneticRotation }),
                deceleration_days: Some(100.0 + i as f64),
                ..RunRow::default()
            })
            .collect()
    }

    #[test]
    fn few_runs_are_said_so_never_printed_as_bare_nan() {
        let few = rows(4);
        let text = final_regimes(&tables::final_regimes(&few), &Names::keys());
        assert!(
            text.contains("  g            mag-rot 0.50 [0.15, 0.85]*, chaos 0.50 [0.15, 0.85]*"),
            "{text}"
        );
        assert!(text.contains("too few runs in the group"), "{text}");
        let decel =
            deceleration(&tables::time_summaries(&few, |r| r.deceleration_days, |_| None), &Names::keys());
        assert!(decel.contains("(few)") && decel.contains("fewer than 10 runs"), "{decel}");
        let names = ["f".to_string()];
        let factors: Vec<Vec<f64>> = (0..4).map(|i| vec![i as f64]).collect();
        let ranks = rank_correlations(&tables::rank_correlations(&few, &names, &factors));
        assert!(ranks.contains("too few finished runs (4) for rank correlations"), "{ranks}");
        assert!(!ranks.contains("NaN"), "{ranks}");

        // Enough runs: nothing flagged.
        let many = rows(200);
        let text = final_regimes(&tables::final_regimes(&many), &Names::keys());
        assert!(!text.contains("]*") && text.contains("chaos 0.50 [0.43, 0.57]"), "{text}");
        let decel =
            deceleration(&tables::time_summaries(&many, |r| r.deceleration_days, |_| None), &Names::keys());
        assert!(!decel.contains("(few)"), "{decel}");
    }
}
