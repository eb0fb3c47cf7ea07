//! rank_correlations.arrow: Spearman and partial rank correlations of
//! the outputs with the sampled factors.

use crate::io::Column;
use crate::runs::RunRow;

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
