//! A regime map (`despin plot DIR --map X,Y`): the probability of each
//! final regime over a grid of two factors, a panel per regime that some run
//! reached, then the dominant regime of each cell shaded by its
//! probability; axes in the factors' units, each cell's run count written
//! where it is small. The numbers are regime_map.arrow's.

use std::path::{Path, PathBuf};

use analysis::io::{Provenance, TableFormat, table_batch, write_table};
use analysis::regimes::Regime;
use analysis::tables::{MapCell, RUNS_PER_CELL, RegimeMap, map_columns, regime_map};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::*;
use super::{DrawResult, Format, err};
use crate::Failure;

/// Panels per row.
const COLUMNS: usize = 3;

/// Writes DIR/regime_map.arrow (in the campaign's format) and
/// figures/regime_map.png/svg for the factor columns `factors` = "X,Y" of
/// the campaign in `dir`; returns the files written.
pub fn plot_map(
    dir: &Path,
    factors: &str,
    out: Option<&Path>,
    format: Format,
) -> Result<Vec<PathBuf>, Failure> {
    let (x, y) = factors.split_once(',').map(|(a, b)| (a.trim(), b.trim())).ok_or_else(|| {
        Failure::Input(format!("--map {factors}: two factor columns, as FACTOR_X,FACTOR_Y"))
    })?;
    let (rows, _, provenance) = crate::aggregates::read_whole_campaign(dir)?;
    let map = regime_map(&rows, x, y).map_err(|e| {
        let columns = analysis::runs::factor_columns(&rows);
        let factors_named = if columns.is_empty() {
            "this campaign has no factor columns".to_string()
        } else {
            format!("the factor columns of this campaign: {}", columns.join(", "))
        };
        Failure::Input(format!(
            "--map {factors}: {e}; {factors_named}; and every run's own inputs: {}",
            analysis::runs::input_columns().collect::<Vec<_>>().join(", ")
        ))
    })?;
    let table_format: TableFormat = crate::campaign::directory::CampaignDir::at(dir).format(None);
    let table = dir.join("regime_map.arrow");
    let provenance = Provenance { extra: vec![], ..provenance };
    let batch =
        table_batch(map_columns(&map), &provenance).map_err(|e| Failure::Run(format!("regime_map: {e}")))?;
    let mut written = write_table(&table, &[batch], table_format).map_err(|e| Failure::Run(e.to_string()))?;
    super::register_font();
    let figures = out.map(Path::to_path_buf).unwrap_or_else(|| dir.join("figures"));
    crate::failure::make_dir(&figures)?;
    let panels = map.regimes.len() + 1;
    let lines = panels.div_ceil(COLUMNS) as u32;
    let size = (1500, 50 + 420 * lines + LEGEND_ROW);
    written.extend(render!(&figures.join("regime_map"), size, format, draw_map, &map));
    Ok(written)
}

/// A tick's label on `axis`: the number, but on the axis of the cells
/// (whole numbers) none between them.
fn axis_tick(axis: &analysis::tables::Axis, v: f64) -> String {
    if axis.factor == "cell" && v.fract() != 0.0 { String::new() } else { tick(&v) }
}

/// The white-to-`c` shade of probability `p`.
fn shade(c: RGBColor, p: f64) -> RGBColor {
    let mix = |a: u8| (255.0 - p.clamp(0.0, 1.0) * (255.0 - a as f64)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

fn draw_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &RegimeMap) -> DrawResult {
    let (body, key) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_ROW);
    let (title, body) = body.split_vertically(50);
    title
        .titled(
            &format!("final regimes at {} y over {} and {}", tick(&map.t_years), map.x.factor, map.y.factor),
            ("sans-serif", 22),
        )
        .map_err(err)?;
    let panels = map.regimes.len() + 1;
    let lines = panels.div_ceil(COLUMNS);
    let areas = body.split_evenly((lines, COLUMNS));
    for (k, area) in areas.iter().enumerate().take(panels) {
        let regime = map.regimes.get(k).copied();
        let caption = match regime {
            Some(r) => format!("P({})", r.name()),
            None => "the likeliest regime (shade: its probability)".to_string(),
        };
        let (x0, x1) = (map.x.edges[0], map.x.edges[map.x.edges.len() - 1]);
        let (y0, y1) = (map.y.edges[0], map.y.edges[map.y.edges.len() - 1]);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&map.x.factor)
            .y_desc(&map.y.factor)
            .x_label_formatter(&|v| axis_tick(&map.x, *v))
            .y_label_formatter(&|v| axis_tick(&map.y, *v))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        // One cell of each regime's list holds the runs: the first regime's.
        let first = map.regimes[0];
        for cell in map.of(first) {
            let rect = [
                (map.x.edges[cell.i], map.y.edges[cell.j]),
                (map.x.edges[cell.i + 1], map.y.edges[cell.j + 1]),
            ];
            let (fill, p) = if cell.runs == 0 {
                (RGBColor(0xee, 0xee, 0xee), f64::NAN)
            } else {
                let (r, p) = match regime {
                    Some(r) => (r, probability(map, cell, r)),
                    None => dominant(map, cell),
                };
                (shade(colour(r), p), p)
            };
            chart.draw_series(std::iter::once(Rectangle::new(rect, fill.filled()))).map_err(err)?;
            chart.draw_series(std::iter::once(Rectangle::new(rect, WHITE.stroke_width(1)))).map_err(err)?;
            // Each cell's probability, and under it its runs where they
            // are few, in type that fits the cell (a quarter of its width
            // for four characters, 7 to 12 px).
            let ink = if p > 0.6 { WHITE } else { BLACK };
            let (left, right) = (chart.backend_coord(&rect[0]), chart.backend_coord(&rect[1]));
            let (width, height) = ((right.0 - left.0).abs() as f64, (right.1 - left.1).abs() as f64);
            let size = (width / 3.2).min(height / 2.4).clamp(7.0, 12.0);
            let style = |size: f64| {
                ("sans-serif", size).into_font().color(&ink).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ))
            };
            let few = (cell.runs as usize) < RUNS_PER_CELL;
            let centre = (map.x.centres[cell.i], map.y.centres[cell.j]);
            let (mut at, below) = (chart.backend_coord(&centre), chart.backend_coord(&centre));
            if few && p.is_finite() {
                at.1 -= (0.45 * size) as i32;
            }
            if p.is_finite() {
                root.draw(&Text::new(format!("{p:.2}"), at, style(size))).map_err(err)?;
            }
            if few {
                let below = (below.0, below.1 + if p.is_finite() { (0.6 * size) as i32 } else { 0 });
                root.draw(&Text::new(format!("n={}", cell.runs), below, style(0.8 * size))).map_err(err)?;
            }
        }
    }
    legend_row(&key, &map.regimes)
}

/// The probability of `regime` in the cell of `cell`.
fn probability(map: &RegimeMap, cell: &MapCell, regime: Regime) -> f64 {
    map.cell(cell.i, cell.j, regime).map_or(0.0, |c| c.probability)
}

/// The likeliest regime of the cell of `cell` and its probability (the
/// first in [`Regime::ALL`]'s order on a tie).
fn dominant(map: &RegimeMap, cell: &MapCell) -> (Regime, f64) {
    let mut best = (map.regimes[0], -1.0);
    for r in &map.regimes {
        let p = probability(map, cell, *r);
        if p > best.1 {
            best = (*r, p);
        }
    }
    best
}
