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

mod cross;
mod groups;
mod map;
mod population;
mod ranks;
mod regimes;
mod times;

pub use cross::*;
pub use groups::*;
pub use map::*;
pub use population::*;
pub use ranks::*;
pub use regimes::*;
pub use times::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Column;
    use crate::regimes::Regime;
    use crate::runs::RunRow;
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
