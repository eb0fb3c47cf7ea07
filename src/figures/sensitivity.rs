//! A sensitivity study's figure: S1 and ST per factor, a panel per output.

use std::path::Path;

use arrow::array::{Array, Float64Array, StringArray};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::Failure;

use super::style::*;
use super::style::{BLUE, GREEN, VERMILLION};
use super::{DrawResult, err};

pub(super) struct Index {
    pub(super) output: String,
    pub(super) factor: String,
    /// s1, s1_low, s1_high, st, st_low, st_high, then the given-data S1
    /// and its interval (NaN in files written before it existed).
    pub(super) values: [f64; 9],
}

pub(super) fn read_sensitivity(path: &Path) -> Result<Vec<Index>, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::Input(format!("{}: {e}", path.display()));
    let (_, batches) = analysis::io::read_table(path)?;
    let mut out = Vec::new();
    for b in batches {
        let s = |n: &str| b.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<StringArray>().cloned());
        let f =
            |n: &str| b.column_by_name(n).and_then(|c| c.as_any().downcast_ref::<Float64Array>().cloned());
        let (Some(output), Some(factor)) = (s("output"), s("factor")) else {
            return Err(fail(&"no output/factor columns: not a sensitivity file"));
        };
        let cols: Vec<Float64Array> = ["s1", "s1_low", "s1_high", "st", "st_low", "st_high"]
            .iter()
            .map(|n| f(n).ok_or_else(|| fail(&format!("no column {n}"))))
            .collect::<Result<_, _>>()?;
        let given: Vec<Option<Float64Array>> =
            ["s1_given", "s1_given_low", "s1_given_high"].iter().map(|n| f(n)).collect();
        for i in 0..b.num_rows() {
            if cols[0].is_null(i) {
                // A row of Borgonovo's delta, not of the Sobol' indices.
                continue;
            }
            out.push(Index {
                output: output.value(i).into(),
                factor: factor.value(i).into(),
                values: std::array::from_fn(|k| match k {
                    0..6 => cols[k].value(i),
                    _ => given[k - 6].as_ref().map_or(f64::NAN, |c| c.value(i)),
                }),
            });
        }
    }
    Ok(out)
}

pub(super) fn draw_sensitivity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[Index],
) -> DrawResult {
    let mut outputs: Vec<&str> = rows.iter().map(|r| r.output.as_str()).collect();
    outputs.dedup();
    let columns = outputs.len().min(3);
    let lines = outputs.len().div_ceil(columns.max(1));
    let (top, body) = root.split_vertically(40);
    top.titled(
        "Sobol' indices, 95% bootstrap intervals: S1 (blue: pick-freeze; green: from given data), ST (vermillion)",
        ("sans-serif", 20),
    )
    .map_err(err)?;
    let areas = body.split_evenly((lines, columns));
    for (output, area) in outputs.iter().zip(&areas) {
        let here: Vec<&Index> = rows.iter().filter(|r| r.output == *output).collect();
        let n = here.len();
        let label_width = here.iter().map(|r| r.factor.len()).max().unwrap_or(4) as u32 * 7 + 10;
        let mut chart = ChartBuilder::on(area)
            .caption(*output, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(35)
            .y_label_area_size(label_width.min(300))
            .build_cartesian_2d(-0.2..1.2, -0.5..(n as f64 - 0.5))
            .map_err(err)?;
        let names: Vec<String> = here.iter().map(|r| r.factor.clone()).collect();
        category_axis(&mut chart, &names, "index", 12)?;
        chart
            .draw_series(LineSeries::new([(0.0, -0.5), (0.0, n as f64 - 0.5)], BLACK.mix(0.4)))
            .map_err(err)?;
        for (k, style, offset) in [(0, BLUE, -0.2), (2, GREEN, 0.0), (1, VERMILLION, 0.2)] {
            let clamp = |x: f64| x.clamp(-0.2, 1.2);
            for (i, r) in here.iter().enumerate() {
                let y = i as f64 + offset;
                let [v, lo, hi] = [r.values[3 * k], r.values[3 * k + 1], r.values[3 * k + 2]];
                if !(v.is_finite() && lo.is_finite() && hi.is_finite()) {
                    continue;
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        [(clamp(lo), y), (clamp(hi), y)],
                        style.stroke_width(2),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Circle::new((clamp(v), y), 4, style.filled())))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}
