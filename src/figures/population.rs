//! A population's figure: one row per object, its regimes over time.

use std::collections::HashMap;

use analysis::regimes::Regime;
use analysis::tables::{self};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::campaign::Campaign;
use super::style::*;
use super::{DrawResult, err};

// The population figure's layout, pixels: the caption, one row per
// object, the time axis and the legend.
pub(super) const POPULATION_TOP: u32 = 50;
pub(super) const POPULATION_ROW: u32 = 64;
pub(super) const POPULATION_BOTTOM: u32 = 110;

/// One row per object: its regime probabilities over time, stacked (the
/// window ending at each time, as regimes_over_time.arrow has them at its
/// reported times), decelerating at the bottom.
pub(super) fn draw_population<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
    let horizon = c.rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max);
    let years = horizon / engine::constants::DAYS_PER_YEAR;
    let ends = analysis::regimes::window_ends(horizon, c.window_days);
    let times: Vec<f64> = ends.iter().map(|e| e / engine::constants::DAYS_PER_YEAR).collect();
    let table = tables::regimes_over_time(&c.rows, c.window_days, &times);
    // Each group and time's rows (every regime, in order), found at once.
    let at: HashMap<(&str, u64), &[tables::RegimeCount]> = table
        .chunks(Regime::ALL.len())
        .map(|chunk| ((chunk[0].group.as_str(), chunk[0].t_years.to_bits()), chunk))
        .collect();
    let stack: Vec<Regime> = Regime::ALL.into_iter().rev().collect();
    let present: Vec<Regime> =
        stack.iter().copied().filter(|r| c.rows.iter().any(|row| row.regime_windows.contains(r))).collect();
    let (width, _) = root.dim_in_pixel();
    let title = format!(
        "{}: regime probabilities of each of its {} objects over time (each row the share of its runs, 0 to 1)",
        c.name,
        c.objects.len()
    );
    root.draw(&Text::new(title, (15, 15), ("sans-serif", 20))).map_err(err)?;
    let label_width = c.objects.iter().map(|o| o.name.chars().count()).max().unwrap_or(4) as u32 * 8 + 20;
    let label_width = label_width.clamp(120, 380);
    let n = c.objects.len() as u32;
    let body = root.margin(POPULATION_TOP, POPULATION_BOTTOM, 0, 0);
    let rows = body.split_evenly((n as usize, 1));
    for (object, area) in c.objects.iter().zip(&rows) {
        let mut chart = ChartBuilder::on(area)
            .margin_left(15)
            .margin_right(25)
            .margin_top(3)
            .margin_bottom(3)
            .y_label_area_size(label_width)
            .build_cartesian_2d(0.0..years.max(1e-9), 0.0..1.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .y_labels(2)
            .y_label_formatter(&|_| String::new())
            .x_labels(0)
            .draw()
            .map_err(err)?;
        let of = |t: f64, r: Regime| {
            at.get(&(object.id.as_str(), t.to_bits()))
                .map(|chunk| &chunk[r.index()])
                .filter(|row| row.runs > 0)
                .map_or(0.0, |row| row.probability)
        };
        let mut below: Vec<f64> = vec![0.0; times.len()];
        for regime in &stack {
            let above: Vec<f64> = times.iter().zip(&below).map(|(t, b)| b + of(*t, *regime)).collect();
            if above.iter().zip(&below).any(|(a, b)| a > b) {
                // Each window's share as a step over the window.
                let mut polygon: Vec<(f64, f64)> = Vec::new();
                for (k, t) in times.iter().enumerate() {
                    let start = if k == 0 { 0.0 } else { times[k - 1] };
                    polygon.push((start, above[k]));
                    polygon.push((*t, above[k]));
                }
                for (k, t) in times.iter().enumerate().rev() {
                    let start = if k == 0 { 0.0 } else { times[k - 1] };
                    polygon.push((*t, below[k]));
                    polygon.push((start, below[k]));
                }
                chart
                    .draw_series(std::iter::once(Polygon::new(polygon, colour(*regime).filled())))
                    .map_err(err)?;
            }
            below = above;
        }
        let (_, y) = chart.backend_coord(&(0.0, 0.5));
        let y = y - area.get_base_pixel().1;
        area.draw(&Text::new(object.name.clone(), (15, y - 7), ("sans-serif", 14))).map_err(err)?;
    }
    // The time axis and the legend, under the rows.
    let axis_y = (POPULATION_TOP + POPULATION_ROW * n) as i32;
    let left = 15 + label_width as i32;
    let right = width as i32 - 25;
    let x_of = |t: f64| left + ((right - left) as f64 * t / years.max(1e-9)).round() as i32;
    root.draw(&PathElement::new([(left, axis_y), (right, axis_y)], BLACK)).map_err(err)?;
    let step = if years > 20.0 {
        5.0
    } else if years > 8.0 {
        2.0
    } else {
        1.0
    };
    let mut t = 0.0;
    while t <= years + 1e-9 {
        let x = x_of(t);
        root.draw(&PathElement::new([(x, axis_y), (x, axis_y + 5)], BLACK)).map_err(err)?;
        root.draw(&Text::new(tick(&t), (x - 6, axis_y + 8), ("sans-serif", 14))).map_err(err)?;
        t += step;
    }
    root.draw(&Text::new("t (years)", ((left + right) / 2 - 30, axis_y + 28), ("sans-serif", 14)))
        .map_err(err)?;
    // The legend, wrapped onto a second line when the first is full.
    let (mut x, mut legend_y) = (left, axis_y + 52);
    for regime in &present {
        let step = 36 + 8 * regime.name().len() as i32;
        if x + step > right && x > left {
            (x, legend_y) = (left, legend_y + 22);
        }
        root.draw(&Rectangle::new([(x, legend_y), (x + 16, legend_y + 12)], colour(*regime).filled()))
            .map_err(err)?;
        root.draw(&Text::new(regime.name(), (x + 22, legend_y - 1), ("sans-serif", 14))).map_err(err)?;
        x += step;
    }
    Ok(())
}
