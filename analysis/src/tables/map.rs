//! Regime maps: the probability of each final regime over a grid of two
//! inputs, binned from the runs' given data (any design), which is what the
//! paper's tables are for continuous inputs.

use crate::io::Column;
use crate::regimes::Regime;
use crate::runs::RunRow;

/// Most cells along one axis of a drawn factor.
pub const MAX_CELLS_PER_AXIS: usize = 12;

/// Most distinct values of a factor that get a cell each (a design's
/// levels, a grid's).
pub const MAX_LEVELS: usize = 32;

/// Runs a cell should hold on average (so that the grid's side is about
/// sqrt(runs / this)).
pub const RUNS_PER_CELL: usize = 10;

/// One axis of a map: its factor column and the cells' edges (ascending;
/// cell `i` is `[edges[i], edges[i + 1])`, the last closed), and its
/// centres (a level's own value where the factor takes few values).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The factor column of runs.arrow.
    pub factor: String,
    /// The cells' edges.
    pub edges: Vec<f64>,
    /// The cells' centres.
    pub centres: Vec<f64>,
}

impl Axis {
    /// The axis of `values` (the factor over the runs): a cell per distinct
    /// value if there are at most [`MAX_LEVELS`] (a design's levels; edges
    /// midway), else `side` cells of equal width over the values' range.
    fn of(factor: &str, values: &[f64], side: usize) -> Axis {
        let mut distinct = values.to_vec();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        let (lo, hi) = (distinct[0], distinct[distinct.len() - 1]);
        if distinct.len() <= MAX_LEVELS {
            let mut edges = vec![lo - 0.5 * gap(&distinct, 0)];
            for w in distinct.windows(2) {
                edges.push(0.5 * (w[0] + w[1]));
            }
            edges.push(hi + 0.5 * gap(&distinct, distinct.len() - 1));
            return Axis { factor: factor.into(), edges, centres: distinct };
        }
        let width = (hi - lo) / side as f64;
        let edges: Vec<f64> =
            (0..=side).map(|i| if i == side { hi } else { lo + width * i as f64 }).collect();
        let centres = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        Axis { factor: factor.into(), edges, centres }
    }

    /// The cell of `x`.
    fn cell(&self, x: f64) -> usize {
        let n = self.centres.len();
        self.edges[1..n].partition_point(|e| *e <= x)
    }
}

/// The spacing of level `i` from its neighbours (1 for a single level),
/// for the edges of the outer cells.
fn gap(levels: &[f64], i: usize) -> f64 {
    match levels.len() {
        1 => levels[0].abs().max(1.0) * 0.1,
        _ if i == 0 => levels[1] - levels[0],
        _ => levels[i] - levels[i - 1],
    }
}

/// One cell of a map and one regime: its runs, how many ended in the
/// regime, and the probability with its Wilson interval.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCell {
    /// Cell index along x.
    pub i: usize,
    /// Cell index along y.
    pub j: usize,
    /// The regime.
    pub regime: Regime,
    /// Runs of the cell in the regime.
    pub count: u64,
    /// Classified runs in the cell.
    pub runs: u64,
    /// count / runs (NaN for an empty cell).
    pub probability: f64,
    /// 95% Wilson interval.
    pub ci_low: f64,
    /// 95% Wilson interval.
    pub ci_high: f64,
}

/// A regime map: two axes and, per cell, every regime that some run
/// reached.
#[derive(Clone, Debug, PartialEq)]
pub struct RegimeMap {
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// The regimes some run reached, in [`Regime::ALL`]'s order.
    pub regimes: Vec<Regime>,
    /// Per cell (x fastest) and regime.
    pub cells: Vec<MapCell>,
    /// The time of the regimes, years (the horizon).
    pub t_years: f64,
}

impl RegimeMap {
    /// The cells of `regime`, x fastest.
    pub fn of(&self, regime: Regime) -> impl Iterator<Item = &MapCell> {
        self.cells.iter().filter(move |c| c.regime == regime)
    }

    /// Cell (`i`, `j`) of `regime`, None if no run reached the regime (the
    /// cells are stored y, then x, then regime in `regimes`' order).
    pub fn cell(&self, i: usize, j: usize, regime: Regime) -> Option<&MapCell> {
        let r = self.regimes.iter().position(|g| *g == regime)?;
        self.cells.get((j * self.x.centres.len() + i) * self.regimes.len() + r)
    }
}

/// The map of the final regimes of `rows` over the columns `x` and `y`,
/// each a factor column or one of the inputs every run has
/// ([`RunRow::input`]: `cell`, `moment_x`, ...): the classified runs that
/// have both, binned per axis into a cell per level (at most
/// [`MAX_LEVELS`] distinct values) or into cells of equal width, about
/// sqrt(runs / [`RUNS_PER_CELL`]) of them (2 to [`MAX_CELLS_PER_AXIS`]).
/// An error names what is missing: a column no run has, or no classified
/// run.
pub fn regime_map(rows: &[RunRow], x: &str, y: &str) -> Result<RegimeMap, String> {
    for f in [x, y] {
        if !rows.iter().any(|r| r.input(f).is_some()) {
            return Err(format!("no factor column {f} in runs.arrow"));
        }
    }
    if x == y {
        return Err(format!("the two factors are the same ({x})"));
    }
    let points: Vec<(f64, f64, Regime)> = rows
        .iter()
        .filter(|r| r.is_ok())
        .filter_map(|r| Some((r.input(x)?, r.input(y)?, r.regime?)))
        .collect();
    if points.is_empty() {
        return Err(format!("no classified run has both {x} and {y}"));
    }
    let side = ((points.len() / RUNS_PER_CELL) as f64).sqrt().floor() as usize;
    let side = side.clamp(2, MAX_CELLS_PER_AXIS);
    let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    // A factor of few levels gets a cell per level; a drawn one `side`.
    let (ax, ay) = (Axis::of(x, &xs, side), Axis::of(y, &ys, side));
    let regimes: Vec<Regime> = Regime::ALL.into_iter().filter(|g| points.iter().any(|p| p.2 == *g)).collect();
    let (nx, ny) = (ax.centres.len(), ay.centres.len());
    let mut tally = vec![vec![0u64; Regime::ALL.len()]; nx * ny];
    for (px, py, g) in &points {
        tally[ay.cell(*py) * nx + ax.cell(*px)][g.index()] += 1;
    }
    let mut cells = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let counts = &tally[j * nx + i];
            let runs: u64 = counts.iter().sum();
            for regime in &regimes {
                let count = counts[regime.index()];
                let (probability, ci_low, ci_high) = super::regimes::probability(count, runs);
                cells.push(MapCell { i, j, regime: *regime, count, runs, probability, ci_low, ci_high });
            }
        }
    }
    let horizon = rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max);
    Ok(RegimeMap { x: ax, y: ay, regimes, cells, t_years: horizon / super::regimes::DAYS_PER_YEAR })
}

/// The columns of regime_map.arrow: `factor_x`, `x`, `x_low`, `x_high`,
/// `factor_y`, `y`, `y_low`, `y_high` (each cell's centre and edges),
/// `t_years`, `regime`, `count`, `runs`, `probability` (null for an empty
/// cell), `ci_low`, `ci_high`; a row per cell and regime reached.
pub fn map_columns(map: &RegimeMap) -> Vec<Column> {
    let c = &map.cells;
    // An edge of each cell: along x (`along_x`) or y, low (0) or high (1).
    let at = |along_x: bool, shift: usize| -> Vec<Option<f64>> {
        let axis = if along_x { &map.x } else { &map.y };
        c.iter().map(|m| Some(axis.edges[if along_x { m.i } else { m.j } + shift])).collect()
    };
    let mut columns = vec![
        Column::Text("factor_x", c.iter().map(|_| map.x.factor.clone()).collect()),
        Column::Real("x", c.iter().map(|m| Some(map.x.centres[m.i])).collect()),
        Column::Real("x_low", at(true, 0)),
        Column::Real("x_high", at(true, 1)),
        Column::Text("factor_y", c.iter().map(|_| map.y.factor.clone()).collect()),
        Column::Real("y", c.iter().map(|m| Some(map.y.centres[m.j])).collect()),
        Column::Real("y_low", at(false, 0)),
        Column::Real("y_high", at(false, 1)),
        Column::Real("t_years", c.iter().map(|_| Some(map.t_years)).collect()),
        Column::Text("regime", c.iter().map(|m| m.regime.name().into()).collect()),
    ];
    columns.extend(super::regimes::probability_columns(c, |m| {
        (m.count, m.runs, m.probability, m.ci_low, m.ci_high)
    }));
    columns
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::RunStatus;

    fn run(x: f64, y: f64, regime: Regime) -> RunRow {
        RunRow {
            status: RunStatus::Ok,
            horizon_days: 365.25 * 2.0,
            regime: Some(regime),
            factors: vec![("a".into(), x), ("b".into(), y)],
            ..Default::default()
        }
    }

    #[test]
    fn a_map_counts_each_cell_and_its_levels_are_the_designs() {
        // b takes two levels; a is drawn over [0, 1): chaos where a > 0.5,
        // magnetic rotation below, whatever b.
        let mut rows = Vec::new();
        for k in 0..400 {
            let a = (k as f64 + 0.5) / 400.0;
            let b = if k % 2 == 0 { 10.0 } else { 20.0 };
            rows.push(run(a, b, if a > 0.5 { Regime::Chaos } else { Regime::MagneticRotation }));
        }
        let map = regime_map(&rows, "a", "b").unwrap();
        // 400 runs: 6 cells of a (sqrt(40) = 6.3), the two levels of b.
        assert_eq!(map.x.centres.len(), 6);
        assert_eq!(map.y.centres, vec![10.0, 20.0]);
        assert_eq!(map.y.edges, vec![5.0, 15.0, 25.0]);
        assert_eq!(map.regimes, vec![Regime::MagneticRotation, Regime::Chaos]);
        assert_eq!(map.cell(0, 0, Regime::Decelerating), None);
        assert!((map.t_years - 2.0).abs() < 1e-12);
        let runs: u64 = map.of(Regime::Chaos).map(|c| c.runs).sum();
        assert_eq!(runs, 400);
        for c in map.of(Regime::Chaos) {
            assert_eq!(map.cell(c.i, c.j, Regime::Chaos), Some(c));
            let (lo, hi) = (map.x.edges[c.i], map.x.edges[c.i + 1]);
            if lo >= 0.5 {
                assert_eq!(c.probability, 1.0, "{c:?}");
            } else if hi <= 0.5 {
                assert_eq!(c.probability, 0.0, "{c:?}");
            } else {
                assert!(c.probability > 0.0 && c.probability < 1.0 && c.ci_low < c.probability, "{c:?}");
            }
        }
        // The columns: a row per cell and regime.
        let columns = map_columns(&map);
        assert!(columns.iter().all(|c| match c {
            Column::Text(_, v) => v.len() == 24,
            Column::Count(_, v) => v.len() == 24,
            Column::Real(_, v) | Column::Named(_, v) => v.len() == 24,
        }));
    }

    #[test]
    fn the_runs_own_inputs_are_axes_too() {
        // A design of cells: cell 1 has a moment along z, cell 0 none.
        let rows: Vec<RunRow> = (0..20)
            .map(|k| {
                let cell = (k % 2) as u32;
                let regime = if cell == 1 { Regime::MagneticRotation } else { Regime::Chaos };
                RunRow {
                    position: crate::runs::Position { cell, ..Default::default() },
                    moment: [0.0, 0.0, 20.0 * f64::from(cell)],
                    ..run(k as f64, 0.0, regime)
                }
            })
            .collect();
        let map = regime_map(&rows, "cell", "moment_z").unwrap();
        assert_eq!((map.x.centres.clone(), map.y.centres.clone()), (vec![0.0, 1.0], vec![0.0, 20.0]));
        assert_eq!(map.cell(0, 0, Regime::Chaos).map(|c| (c.count, c.runs)), Some((10, 10)));
        assert_eq!(map.cell(1, 1, Regime::MagneticRotation).map(|c| (c.count, c.runs)), Some((10, 10)));
        assert_eq!(map.cell(1, 0, Regime::Chaos).map(|c| c.runs), Some(0));
        // A factor column and an input together.
        let map = regime_map(&rows, "a", "cell").unwrap();
        assert_eq!(map.y.centres, vec![0.0, 1.0]);
        // Every input column names a value of every run.
        assert_eq!(crate::runs::input_columns().count(), 18);
        assert!(crate::runs::input_columns().all(|c| rows[1].input(c).is_some()));
        assert_eq!(rows[1].input("horizon_days"), None);
        assert_eq!(rows[1].input("moment_z"), Some(20.0));
        assert_eq!(rows[1].input("nope"), None);
    }

    #[test]
    fn a_missing_factor_is_named() {
        let rows = vec![run(0.1, 1.0, Regime::Chaos)];
        assert_eq!(regime_map(&rows, "a", "c").unwrap_err(), "no factor column c in runs.arrow");
        assert!(regime_map(&rows, "a", "a").unwrap_err().contains("the same"));
    }
}
