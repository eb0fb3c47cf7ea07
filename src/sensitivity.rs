//! Sobol' indices of a Saltelli campaign's outputs, from its rows alone,
//! written to DIR/sensitivity.arrow (`commands::sensitivity` runs the
//! campaign first).
//!
//! Outputs: those of [`analysis::outputs`] (final omega/omega_0, the
//! deceleration time with runs still braking counted at the horizon, its
//! e-folding time, and an indicator for every final regime that some but
//! not all runs reach). A base point with any failed run (A, B or a mix)
//! is left out whole, since the estimators need all d + 2 rows of a point;
//! the number of base points used is the `n` column. The factors are the
//! scenario's Saltelli inputs: each uncertain number, and each isotropic
//! direction as one input.

use std::collections::BTreeMap;
use std::path::Path;

use analysis::io::{DeltaRow, Provenance, SensitivityRow, TableFormat, sensitivity_batch, write_table};
use analysis::regimes::Regime;
use analysis::runs::{CampaignInfo, DesignRow, FactorId, RunRow, factor_columns};
use analysis::sensitivity::{
    SaltelliOutputs, delta_given_data, dummy_direction, dummy_input, first_order_given_data, input_bins,
    sobol_indices,
};

use crate::Failure;
use crate::notes::Notes;

/// Bootstrap resamples for the intervals.
pub const RESAMPLES: usize = 1000;

/// Whether `rows` are the runs of a Saltelli design (each with its base
/// point and row), whose Sobol' indices [`write_sensitivity`] estimates.
pub fn is_saltelli(rows: &[RunRow]) -> bool {
    !rows.is_empty() && rows.iter().all(|r| r.position.saltelli.is_some())
}

/// Estimates the Sobol' indices of the Saltelli campaign `rows` (their
/// factor values and design positions alone), writes them to
/// DIR/sensitivity.arrow (in `format`) with the campaign's scenario text
/// and seed, and returns the table and ranking to print.
pub fn write_sensitivity(
    out: &Path,
    rows: &[RunRow],
    info: &CampaignInfo,
    scenario_text: &str,
    seed: u64,
    format: TableFormat,
    notes: &Notes,
) -> Result<String, Failure> {
    let table = indices(rows, seed, notes)?;
    let deltas = deltas(rows, info, seed)?;
    let censored = analysis::outputs::censored(rows);
    if censored > 0 {
        notes.warn(format!(
            "{censored} runs still braking at the horizon count with the horizon in deceleration_days"
        ));
    }
    let provenance = Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        scenario: scenario_text.to_string(),
        seed,
        extra: vec![
            ("bootstrap_resamples".into(), RESAMPLES.to_string()),
            ("censored_deceleration_runs".into(), censored.to_string()),
        ],
    };
    let batch = sensitivity_batch(&table, &deltas, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
    write_table(&out.join("sensitivity.arrow"), &[batch], format).map_err(|e| Failure::Run(e.to_string()))?;
    let w = table.iter().map(|r| r.output.len()).max().unwrap_or(6).max(6);
    let f = table.iter().map(|r| r.factor.len()).max().unwrap_or(6).max(6);
    let mut text = format!(
        "{:<w$} {:<f$} {:>22} {:>22} {:>22} {:>6}\n",
        "output", "factor", "S1 [95% CI]", "ST [95% CI]", "S1 given data [CI]", "n"
    );
    let t = analysis::report::three_decimals;
    for r in &table {
        let (i, g) = (&r.index, &r.given);
        text += &format!(
            "{:<w$} {:<f$} {:>6.3} [{:>6.3},{:>6.3}] {:>6.3} [{:>6.3},{:>6.3}] {:>6.3} [{:>6.3},{:>6.3}] {:>6}\n",
            r.output,
            r.factor,
            t(i.s1),
            t(i.s1_low),
            t(i.s1_high),
            t(i.st),
            t(i.st_low),
            t(i.st_high),
            t(g.0),
            t(g.1),
            t(g.2),
            r.n
        );
    }
    text += &ranking(&table);
    text += &delta_report(&deltas);
    Ok(text)
}

/// Classes of the deceleration time: this many of equal count among the
/// runs whose braking ended, and one more for those still braking at the
/// horizon (censored: their time is only known to exceed it).
const DECELERATION_CLASSES: usize = 5;

/// Borgonovo's delta of the final regime at each report time and of the
/// deceleration time's classes, for every input and the dummy: from the
/// rows alone (their factor values, regimes and run ids), for any design
/// but a population (whose factors mix objects of other scales), and only
/// with at least two inputs. A Saltelli campaign's A and B points are the
/// independent sample (bootstrapped by base point); any other design's
/// runs each count once (bootstrapped one by one).
pub fn deltas(rows: &[RunRow], info: &CampaignInfo, seed: u64) -> Result<Vec<DeltaRow>, Failure> {
    if !info.objects.is_empty() {
        return Ok(vec![]);
    }
    // The points and their bootstrap blocks.
    let saltelli = is_saltelli(rows);
    let points: Vec<(usize, usize)> = if saltelli {
        let mut bases: BTreeMap<u64, usize> = BTreeMap::new();
        let mut points = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            if let Some((base, DesignRow::A | DesignRow::B)) = &r.position.saltelli {
                let next = bases.len();
                points.push((i, *bases.entry(*base).or_insert(next)));
            }
        }
        points
    } else {
        (0..rows.len()).map(|i| (i, i)).collect()
    };
    let points: Vec<(usize, usize)> = points.into_iter().filter(|(i, _)| rows[*i].is_ok()).collect();
    let inputs = varied_inputs(rows, &points);
    if inputs.len() < 2 || points.len() < 8 {
        return Ok(vec![]);
    }
    // Bins of every input (and whether it is a direction, binned by two
    // angles) and of the dummies, over the points.
    let (mut bins, mut direction) = (Vec::new(), Vec::new());
    for input in &inputs {
        let (b, is_direction) = bins_over(rows, points.iter().map(|p| p.0), input)?;
        bins.push(b);
        direction.push(is_direction);
    }
    let dummy: Vec<f64> = points.iter().map(|(i, _)| dummy_input(seed, rows[*i].run_id)).collect();
    bins.push(input_bins(&[&dummy]));
    let mut names: Vec<String> = inputs.iter().cloned().chain(["dummy".to_string()]).collect();
    direction.push(false);
    if direction.iter().any(|d| *d) {
        let angles: Vec<(f64, f64)> =
            points.iter().map(|(i, _)| dummy_direction(seed, rows[*i].run_id)).collect();
        let (polar, azimuth): (Vec<f64>, Vec<f64>) = angles.into_iter().unzip();
        bins.push(input_bins(&[&polar, &azimuth]));
        names.push("dummy_direction".into());
        direction.push(true);
    }
    let mut out = Vec::new();
    let mut estimate = |output: &str, years: f64, class: &dyn Fn(&RunRow) -> Option<usize>| {
        let (kept, classes): (Vec<usize>, Vec<usize>) =
            (0..points.len()).filter_map(|p| class(&rows[points[p].0]).map(|c| (p, c))).unzip();
        let distinct = classes.iter().collect::<std::collections::BTreeSet<_>>().len();
        if kept.len() < 8 || distinct < 2 {
            return;
        }
        // Blocks renumbered densely over the points kept (in the order met).
        let mut renumbered = vec![usize::MAX; rows.len()];
        let mut blocks = 0;
        let block: Vec<usize> = kept
            .iter()
            .map(|&p| {
                let b = &mut renumbered[points[p].1];
                if *b == usize::MAX {
                    *b = blocks;
                    blocks += 1;
                }
                *b
            })
            .collect();
        let kept_bins: Vec<Vec<usize>> = bins.iter().map(|b| kept.iter().map(|&p| b[p]).collect()).collect();
        let d = delta_given_data(&classes, &kept_bins, &block, delta_resamples(kept.len()), 0.95, seed);
        for ((factor, delta), &direction) in names.iter().zip(d).zip(&direction) {
            out.push(DeltaRow {
                output: output.into(),
                factor: factor.clone(),
                report_years: years,
                delta,
                n: kept.len() as u64,
                direction,
            });
        }
    };
    let window = info.window_days;
    for t in analysis::tables::report_times(rows, &info.report_years) {
        let class = |r: &RunRow| analysis::tables::regime_at(r, t, window).map(Regime::index);
        estimate("regime", t, &class);
    }
    // The deceleration time in classes of equal count over the runs that
    // ended braking, and a class of its own for those still braking.
    let mut ended: Vec<f64> = points.iter().filter_map(|(i, _)| rows[*i].deceleration_days).collect();
    ended.sort_by(f64::total_cmp);
    if !ended.is_empty() {
        let cuts: Vec<f64> =
            (1..DECELERATION_CLASSES).map(|k| ended[k * ended.len() / DECELERATION_CLASSES]).collect();
        let class = |r: &RunRow| {
            Some(match r.deceleration_days {
                Some(d) => cuts.partition_point(|c| *c <= d),
                None => DECELERATION_CLASSES,
            })
        };
        let horizon =
            rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max) / engine::constants::DAYS_PER_YEAR;
        estimate("deceleration_days", horizon, &class);
    }
    Ok(out)
}

/// Bootstrap resamples for the delta rows of `n` points: [`RESAMPLES`] up
/// to 10,000 points, then fewer, `RESAMPLES * 10,000 / n` (at least 100),
/// so that a campaign of a million runs is not held up minutes by its
/// intervals (which are narrow there anyway).
pub fn delta_resamples(n: usize) -> usize {
    if n <= 10_000 { RESAMPLES } else { (RESAMPLES * 10_000 / n).max(100) }
}

/// The inputs that vary over `points`: every factor column that every
/// point's run has, a direction's three components as one input (its key),
/// left out where all its values are the same.
fn varied_inputs(rows: &[RunRow], points: &[(usize, usize)]) -> Vec<String> {
    let mut inputs: Vec<String> = Vec::new();
    for column in factor_columns(rows) {
        let name = match FactorId::of_column(&column).and_then(FactorId::direction) {
            Some((key, _)) => key.to_string(),
            None => column.clone(),
        };
        if inputs.contains(&name) {
            continue;
        }
        let values: Option<Vec<Vec<f64>>> =
            points.iter().map(|(i, _)| coordinates(&rows[*i], &name)).collect();
        let Some(values) = values else { continue };
        if values.iter().any(|v| v != &values[0]) {
            inputs.push(name);
        }
    }
    inputs
}

/// The delta rows as a printed table: per output and time, the inputs by
/// delta, the dummy's row marking the noise floor.
pub fn delta_report(deltas: &[DeltaRow]) -> String {
    if deltas.is_empty() {
        return String::new();
    }
    let mut text = String::from(
        "\nWhat decides the regime (Borgonovo's delta: the mean total-variation distance between the regime's distribution given the input and over all runs, 95% bootstrap interval; `dummy` is a number no run sees, the noise floor of the numbers, and `dummy_direction` a direction, that of the directions):\n",
    );
    let mut keys: Vec<(&str, f64)> = Vec::new();
    for r in deltas {
        if !keys.iter().any(|(o, t)| *o == r.output && *t == r.report_years) {
            keys.push((&r.output, r.report_years));
        }
    }
    let w = deltas.iter().map(|r| r.factor.len()).max().unwrap_or(6);
    for (output, t) in keys {
        let mut group: Vec<&DeltaRow> =
            deltas.iter().filter(|r| r.output == output && r.report_years == t).collect();
        group.sort_by(|a, b| b.delta.0.total_cmp(&a.delta.0));
        // Each input against the dummy of its kind: a number's bins hold
        // more runs than a direction's cells, so their floors differ.
        let floor = |direction: bool| {
            let dummy = if direction { "dummy_direction" } else { "dummy" };
            group.iter().find(|r| r.factor == dummy).map_or(f64::NAN, |r| r.delta.2)
        };
        let label = if output == "regime" {
            format!("regime at {t} y")
        } else {
            format!(
                "{output} (five classes of equal count, and one of the runs still braking at the horizon)"
            )
        };
        text += &format!("  {label} ({} runs):\n", group[0].n);
        for r in &group {
            let (d, lo, hi) = r.delta;
            let dummy = r.factor.starts_with("dummy");
            let mark = if !dummy && lo > floor(r.direction) { "  above the floor" } else { "" };
            text += &format!("    {:<w$} {d:>6.3} [{lo:>6.3}, {hi:>6.3}]{mark}\n", r.factor);
        }
    }
    text
}

/// The bins of `input` over the runs `runs` (indices into `rows`), as
/// [`input_bins`] cuts its coordinates, and whether it is a direction (two
/// coordinates, its polar angle and azimuth); an error names a run that
/// lacks the input's columns.
fn bins_over(
    rows: &[RunRow],
    runs: impl Iterator<Item = usize>,
    input: &str,
) -> Result<(Vec<usize>, bool), Failure> {
    let per_run: Vec<Vec<f64>> = runs
        .map(|i| {
            coordinates(&rows[i], input).ok_or_else(|| {
                Failure::Input(format!(
                    "run {}: no factor column for the input {input} (runs.arrow lacks its values)",
                    rows[i].run_id
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let width = per_run.first().map_or(0, Vec::len);
    let columns: Vec<Vec<f64>> = (0..width).map(|c| per_run.iter().map(|x| x[c]).collect()).collect();
    Ok((input_bins(&columns.iter().map(Vec::as_slice).collect::<Vec<_>>()), width == 2))
}

/// The coordinates of an input in a run, for binning: a number's value,
/// or a direction's polar angle and azimuth (from its unit vector, the
/// order of the angles the design drew).
fn coordinates(row: &RunRow, input: &str) -> Option<Vec<f64>> {
    if let Some(x) = row.factor(input) {
        return Some(vec![x]);
    }
    // A direction: its three components, in their columns' order.
    let v: Vec<f64> = row
        .factors
        .iter()
        .filter(|(c, _)| {
            FactorId::of_column(c).and_then(FactorId::direction).is_some_and(|(key, _)| key == input)
        })
        .map(|(_, x)| *x)
        .collect();
    (v.len() == 3).then(|| {
        let polar = v[0].hypot(v[1]).atan2(v[2]).to_degrees();
        let azimuth = v[1].atan2(v[0]).to_degrees().rem_euclid(360.0);
        vec![polar, azimuth]
    })
}

/// The Sobol' indices of every output, from the rows of a Saltelli
/// campaign alone: their base points, rows (A, B, A_B^i) and factor values.
/// An output without indices (too few complete base points, or no
/// variance) is left out, and `notes` says why.
pub fn indices(rows: &[RunRow], seed: u64, notes: &Notes) -> Result<Vec<SensitivityRow>, Failure> {
    // The inputs, in the order of the A_B rows of the first base point.
    let mut inputs: Vec<String> = Vec::new();
    let mut blocks: BTreeMap<u64, Vec<(DesignRow, usize)>> = BTreeMap::new();
    for (i, r) in rows.iter().enumerate() {
        let Some((base, which)) = &r.position.saltelli else {
            return Err(Failure::Input(format!(
                "run {}: not a row of a Saltelli design (no saltelli_base): Sobol' indices need one",
                r.run_id
            )));
        };
        if let DesignRow::AB(input) = which
            && !inputs.contains(input)
        {
            inputs.push(input.clone());
        }
        blocks.entry(*base).or_default().push((which.clone(), i));
    }
    let d = inputs.len();
    let mut table = Vec::new();
    for (name, values) in analysis::outputs::outputs(rows) {
        let mut o = SaltelliOutputs { a: vec![], b: vec![], ab: vec![vec![]; d] };
        // The A and B points of the complete base points, for the
        // given-data estimate: their output, base point and run.
        let mut points: Vec<(f64, usize, usize)> = Vec::new();
        for block in blocks.values() {
            let mut a = None;
            let mut b = None;
            let mut ab = vec![None; d];
            for (which, i) in block {
                let value = values[*i];
                match which {
                    DesignRow::A => a = value.map(|v| (v, *i)),
                    DesignRow::B => b = value.map(|v| (v, *i)),
                    DesignRow::AB(input) => {
                        ab[inputs.iter().position(|x| x == input).expect("collected above")] = value
                    }
                }
            }
            if let (Some(a), Some(b), true) = (a, b, ab.iter().all(Option::is_some)) {
                let base = o.a.len();
                points.extend([(a.0, base, a.1), (b.0, base, b.1)]);
                o.a.push(a.0);
                o.b.push(b.0);
                for (i, v) in ab.into_iter().enumerate() {
                    o.ab[i].push(v.expect("checked"));
                }
            }
        }
        let n = o.a.len() as u64;
        if n < 2 {
            notes.warn(format!("{name}: fewer than two complete base points, no indices"));
            continue;
        }
        let all = o.a.iter().chain(&o.b).chain(o.ab.iter().flatten());
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(*x), h.max(*x)));
        if lo == hi {
            notes.warn(format!("{name}: the same ({lo}) in every run, no variance to share"));
            continue;
        }
        let y: Vec<f64> = points.iter().map(|p| p.0).collect();
        let block: Vec<usize> = points.iter().map(|p| p.1).collect();
        let mut bins = Vec::with_capacity(d);
        for input in &inputs {
            bins.push(bins_over(rows, points.iter().map(|p| p.2), input)?.0);
        }
        let given = first_order_given_data(&y, &bins, &block, RESAMPLES, 0.95, seed);
        let indices = sobol_indices(&o, RESAMPLES, 0.95, seed);
        for ((input, index), given) in inputs.iter().zip(indices).zip(given) {
            table.push(SensitivityRow { output: name.clone(), factor: input.clone(), index, given, n });
        }
    }
    Ok(table)
}

/// One first-order estimate of a row: (S1, low, high).
type Estimate = fn(&SensitivityRow) -> (f64, f64, f64);

/// Per output, the inputs whose first-order interval lies above zero,
/// largest S1 first, and the sum of the S1: what single inputs decide, and
/// (1 - sum) the share left to interactions, which for a regime indicator
/// is mostly the chaotic stage's sensitivity to everything at once (every
/// input's ST is then large, so ST does not rank them; S1 does). The S1 of
/// a regime indicator is the given-data one (pick-freeze is swamped by the
/// 0/1 noise); of a continuous output, pick-freeze (the given-data
/// correction for the noise of the bin means assumes independent points,
/// and on the balanced Sobol' points of a smooth output it over-subtracts:
/// -0.1 for the moment's direction on the braking time of the embedded
/// study).
fn ranking(table: &[SensitivityRow]) -> String {
    let mut text = String::from(
        "\nWhat decides each output (inputs whose S1 interval lies above 0, largest first; the sum of S1, 1 - sum being left to interactions; S1 from given data for the regime indicators, pick-freeze for the others):\n",
    );
    let mut outputs: Vec<&str> = table.iter().map(|r| r.output.as_str()).collect();
    outputs.dedup();
    let w = outputs.iter().map(|o| o.len()).max().unwrap_or(6);
    for output in outputs {
        let rows: Vec<&SensitivityRow> = table.iter().filter(|r| r.output == output).collect();
        let pick_freeze = |r: &SensitivityRow| (r.index.s1, r.index.s1_low, r.index.s1_high);
        let given_data = |r: &SensitivityRow| r.given;
        let (estimator, s1): (&str, Estimate) = if output.starts_with(analysis::outputs::REGIME_PREFIX) {
            ("given data", given_data)
        } else {
            ("pick-freeze", pick_freeze)
        };
        let sum: f64 = rows.iter().map(|r| s1(r).0).sum();
        let mut decisive: Vec<&&SensitivityRow> = rows.iter().filter(|r| s1(r).1 > 0.0).collect();
        decisive.sort_by(|a, b| s1(b).0.total_cmp(&s1(a).0));
        let list = if decisive.is_empty() {
            "no single input".to_string()
        } else {
            decisive
                .iter()
                .map(|r| {
                    let (v, lo, hi) = s1(r);
                    format!("{} {v:.2} [{lo:.2}, {hi:.2}]", r.factor)
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        text += &format!("  {output:<w$}  {estimator:<11}  sum S1 {sum:>5.2}  {list}\n");
    }
    text
}
