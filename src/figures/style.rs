//! The figures' look: the regimes' colours, the groups' lines, ticks,
//! legends and the levels of omega drawn across the omega axes.

use analysis::regimes::Regime;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{DrawResult, err};

// on white).
pub(super) const ORANGE: RGBColor = RGBColor(0xe6, 0x9f, 0x00);
pub(super) const SKY_BLUE: RGBColor = RGBColor(0x56, 0xb4, 0xe9);
pub(super) const GREEN: RGBColor = RGBColor(0x00, 0x9e, 0x73);
pub(super) const BLUE: RGBColor = RGBColor(0x00, 0x72, 0xb2);
pub(super) const VERMILLION: RGBColor = RGBColor(0xd5, 0x5e, 0x00);
pub(super) const PURPLE: RGBColor = RGBColor(0xcc, 0x79, 0xa7);
pub(super) const GREY: RGBColor = RGBColor(0x59, 0x59, 0x59);

/// The regimes' colours, fixed so figures compare.
pub(super) fn colour(r: Regime) -> RGBColor {
    match r {
        Regime::GravitationalStabilization => GREEN,
        Regime::MagneticRotation => BLUE,
        Regime::MagneticTumbling => PURPLE,
        Regime::EddyCurrentRotation => VERMILLION,
        Regime::Resonance19To10 => ORANGE,
        Regime::Chaos => GREY,
        Regime::Decelerating => SKY_BLUE,
    }
}

/// The line of group `i`: six colours, solid for the first six groups and
/// dashed for the next six, so that twelve groups stay apart.
#[derive(Clone, Copy)]
pub(super) struct GroupLine {
    pub(super) colour: RGBColor,
    pub(super) dashed: bool,
}

pub(super) fn group_line(i: usize) -> GroupLine {
    const P: [RGBColor; 6] = [BLUE, VERMILLION, GREEN, PURPLE, ORANGE, SKY_BLUE];
    GroupLine { colour: P[i % P.len()], dashed: (i / P.len()) % 2 == 1 }
}

/// A tick label without trailing zeros: 35, 0.25, 1.9, 1e-4.
pub(super) fn tick(x: &f64) -> String {
    analysis::groups::number_text(*x)
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend of the series drawn so far, at `position`.
pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult {
    legend_sized(chart, position, 14)
}

/// [`legend`] with labels of `font` pixels (smaller where there are many).
pub(super) fn legend_sized<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font: u32,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", font))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The height of a [`legend_row`] under a figure, pixels.
pub(super) const LEGEND_ROW: u32 = 36;

/// The regimes' key as one row of points and names, centred in `area` (a
/// strip under the plot), so that no legend box covers what is drawn.
pub(super) fn legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    regimes: &[Regime],
) -> DrawResult {
    let entries: Vec<(&str, RGBColor)> = regimes.iter().map(|r| (r.name(), colour(*r))).collect();
    key_row(area, &entries, false)
}

/// A key of `entries` (name, colour) as one row, centred in `area`: each a
/// short line (`lines`) or a point, then its name.
pub(super) fn key_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(&str, RGBColor)],
    lines: bool,
) -> DrawResult {
    let font: TextStyle = ("sans-serif", 15).into_font().into();
    let mark = if lines { 24 } else { 0 };
    let widths: Vec<i32> = entries
        .iter()
        .map(|(name, _)| area.estimate_text_size(name, &font).map_or(120, |(w, _)| w as i32) + 44 + mark)
        .collect();
    let (w, h) = area.dim_in_pixel();
    let mut x = (w as i32 - widths.iter().sum::<i32>()).max(0) / 2;
    let y = h as i32 / 2;
    for ((name, c), width) in entries.iter().zip(widths) {
        if lines {
            area.draw(&PathElement::new([(x, y), (x + 24, y)], c.stroke_width(2))).map_err(err)?;
        } else {
            area.draw(&Circle::new((x + 8, y), 4, c.filled())).map_err(err)?;
        }
        area.draw(&Text::new(*name, (x + 18 + mark, y - 8), font.clone())).map_err(err)?;
        x += width;
    }
    Ok(())
}

/// The label of a category axis at `y`: `names[k]` at a whole `k`, else
/// nothing (the ticks between categories stay blank).
pub(super) fn category_label(names: &[String], y: f64) -> String {
    let k = y.round();
    if (y - k).abs() < 1e-6 && k >= 0.0 {
        names.get(k as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// A y axis of categories at 0, 1, ...: the mesh with `names` as labels.
pub(super) fn category_axis<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    names: &[String],
    x_desc: &str,
    font_size: u32,
) -> DrawResult {
    let label = |y: &f64| category_label(names, *y);
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(x_desc)
        .x_label_formatter(&tick)
        .y_labels(names.len().max(2) * 4 + 1)
        .y_label_formatter(&label)
        .label_style(("sans-serif", font_size))
        .disable_y_mesh()
        .draw()
        .map_err(err)
}

/// The steady levels of omega/omega_0 in the final regimes, each with its
/// regime: drawn across the omega panels (defined with the classifier's
/// bands).
pub(super) use analysis::regimes::LEVELS;

/// The range of a log omega/omega_0 axis: the levels and every value.
pub(super) fn omega_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((0.8f64, 2.5f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo / 1.15, hi * 1.15)
}

/// The ticks of a log axis over `lo..hi`: 1, 2 and 5 times the powers of
/// ten, and on an axis of less than a decade 1.5, 3 and 7 too.
pub(super) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mantissas: &[f64] = if hi / lo < 10.0 { &[1.0, 1.5, 2.0, 3.0, 5.0, 7.0] } else { &[1.0, 2.0, 5.0] };
    for p in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
        for m in mantissas {
            let v = m * 10f64.powi(p);
            if (lo..=hi).contains(&v) {
                ticks.push(v);
            }
        }
    }
    ticks
}

/// The levels as dashed lines across `0..t_max`, in their regimes' colours,
/// labelled in the legend.
pub(super) fn draw_levels<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    (x0, x1): (f64, f64),
) -> DrawResult {
    for (level, regime) in LEVELS {
        let style = colour(regime).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new([(x0, level), (x1, level)], 10, 6, style))
            .map_err(err)?
            .label(format!("{}: {}", tick(&level), regime.name()))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
    }
    Ok(())
}

/// The colour of what is drawn only for reference (a regime's upper bound
/// in a group where no run reached it): a light grey.
pub(super) const MUTED: RGBColor = RGBColor(0xbb, 0xbb, 0xbb);

/// The years axis on top of a chart of days (its secondary x coordinate in
/// years).
pub(super) fn draw_years_axis<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut plotters::chart::DualCoordChartContext<
        'a,
        DB,
        CT,
        Cartesian2d<RangedCoordf64, RangedCoordf64>,
    >,
) -> DrawResult {
    chart
        .configure_secondary_axes()
        .x_desc("years")
        .x_label_formatter(&tick)
        .y_label_formatter(&|_| String::new())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_no_trailing_zeros() {
        let labels: Vec<String> = [35.0, 0.25, 1.9, 2000.0, 0.0, -1.5, 1e-4].iter().map(tick).collect();
        assert_eq!(labels, ["35", "0.25", "1.9", "2000", "0", "-1.5", "1e-4"]);
        let ticks = |lo, hi| log_ticks(lo, hi).iter().map(tick).collect::<Vec<_>>();
        assert_eq!(ticks(0.7, 40.0), ["1", "2", "5", "10", "20"]);
        assert_eq!(ticks(0.65, 2.9), ["0.7", "1", "1.5", "2"]);
    }

    #[test]
    fn twelve_groups_have_twelve_different_lines() {
        let lines: std::collections::BTreeSet<(u8, u8, u8, bool)> = (0..12)
            .map(|i| {
                let l = group_line(i);
                (l.colour.0, l.colour.1, l.colour.2, l.dashed)
            })
            .collect();
        assert_eq!(lines.len(), 12);
        // None is the black of `all`.
        assert!(lines.iter().all(|(r, g, b, _)| (*r, *g, *b) != (0, 0, 0)));
    }
}
