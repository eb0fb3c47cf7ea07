//! A campaign's figures, from its runs.arrow: regimes per group, over
//! time, the deceleration times and the final omega of every run.

use std::path::{Path, PathBuf};

use analysis::regimes::Regime;
use analysis::runs::RunRow;
use analysis::stats::kaplan_meier;
use analysis::tables::{self, groups};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::Failure;

use super::population::{POPULATION_BOTTOM, POPULATION_ROW, POPULATION_TOP, draw_population};
use super::sensitivity::{draw_sensitivity, read_sensitivity};
use super::style::*;
use super::*;
use super::{DrawResult, err};

pub(super) struct Campaign {
    pub(super) rows: Vec<RunRow>,
    pub(super) window_days: f64,
    pub(super) name: String,
    /// A population's objects (their names label the groups).
    pub(super) objects: Vec<analysis::runs::ObjectName>,
    /// The groups' names.
    pub(super) names: analysis::groups::Names,
}

impl Campaign {
    /// How the figures name `group`: as the printed tables do
    /// ([`analysis::groups::Names`]), typeset.
    fn label(&self, group: &str) -> String {
        self.names.of(group)
    }
}

pub(super) fn present_regimes(rows: &[RunRow]) -> Vec<Regime> {
    Regime::ALL.into_iter().filter(|r| rows.iter().any(|row| row.regime == Some(*r))).collect()
}

pub(super) fn draw_regimes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
    let groups = groups(&c.rows);
    let regimes = present_regimes(&c.rows);
    let n = groups.len();
    let names: Vec<String> = groups.iter().rev().map(|(g, _)| c.label(g)).collect();
    let label_width = names.iter().map(|g| g.chars().count()).max().unwrap_or(4) as u32 * 8 + 20;
    let (plot, key) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_ROW);
    let mut chart = ChartBuilder::on(&plot)
        .caption(format!("{}: final regimes per group (95% Wilson intervals)", c.name), ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(label_width.min(420))
        // The key is under the plot, so the groups fill it; a little past
        // 1, so that a point at p = 1 sits clear of the frame.
        .build_cartesian_2d(0.0..1.03, -0.5..n as f64 - 0.5)
        .map_err(err)?;
    category_axis(&mut chart, &names, "probability", 14)?;
    let width = 0.7 / regimes.len().max(1) as f64;
    // The same counts and intervals as regimes.arrow: every regime of every
    // group, in the groups' order.
    let table = tables::final_regimes(&c.rows);
    for (j, regime) in regimes.iter().enumerate() {
        let style = colour(*regime);
        let mut points = Vec::new();
        let mut bars = Vec::new();
        let mut empty = Vec::new();
        for (i, per_group) in table.chunks(Regime::ALL.len()).enumerate() {
            let row = &per_group[regime.index()];
            if row.runs == 0 {
                continue;
            }
            // The first group on top.
            let y = (n - 1 - i) as f64 + 0.35 - width * (j as f64 + 0.5);
            if row.count == 0 {
                // No run of the group reached it: only its upper bound, muted.
                empty.push([(0.0, y), (row.ci_high, y)]);
                continue;
            }
            points.push((row.probability, y));
            bars.push([(row.ci_low, y), (row.ci_high, y)]);
        }
        chart
            .draw_series(empty.into_iter().map(|b| PathElement::new(b, MUTED.stroke_width(1))))
            .map_err(err)?;
        chart
            .draw_series(bars.into_iter().map(|b| PathElement::new(b, style.stroke_width(2))))
            .map_err(err)?;
        chart.draw_series(points.into_iter().map(|p| Circle::new(p, 4, style.filled()))).map_err(err)?;
    }
    legend_row(&key, &regimes)
}

pub(super) fn draw_over_time<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
    let caption =
        format!("{}: share of each regime over time, all runs (window ending at t; 95% Wilson band)", c.name);
    draw_shares_over_time(root, &caption, &[(c, "")])
}

/// Two campaigns' shares of each regime over time in one figure: the first
/// solid, the second dashed, each regime in its own colour.
pub(super) fn draw_against<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &Campaign,
    b: &Campaign,
    a_label: &str,
    b_label: &str,
) -> DrawResult {
    let caption =
        format!("{a_label} (solid) against {b_label} (dashed): share of each regime over time, all runs");
    draw_shares_over_time(root, &caption, &[(a, a_label), (b, b_label)])
}

/// The share of each regime over time (the same counts and intervals as
/// regimes_over_time.arrow, at every window's end) of each campaign: the
/// first with its 95% Wilson band and solid lines, a second dashed, its
/// legend entries suffixed with its label.
fn draw_shares_over_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    caption: &str,
    campaigns: &[(&Campaign, &str)],
) -> DrawResult {
    let horizon =
        campaigns.iter().flat_map(|(c, _)| c.rows.iter().map(|r| r.horizon_days)).fold(0.0, f64::max);
    let years = horizon / engine::constants::DAYS_PER_YEAR;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..years.max(1e-9), 0.0..1.0)
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("t (years)")
        .y_desc("share of runs")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (k, (c, label)) in campaigns.iter().enumerate() {
        let c_horizon = c.rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max);
        let ends = analysis::regimes::window_ends(c_horizon, c.window_days);
        let regimes: Vec<Regime> = Regime::ALL
            .into_iter()
            .filter(|r| c.rows.iter().any(|row| row.regime_windows.contains(r)))
            .collect();
        let times: Vec<f64> = ends.iter().map(|e| e / engine::constants::DAYS_PER_YEAR).collect();
        let table = tables::regimes_over_time(&c.rows, c.window_days, &times);
        for regime in regimes {
            let style = colour(regime);
            let points = table.iter().filter(|r| r.group == tables::ALL && r.regime == regime && r.runs > 0);
            let line: Vec<(f64, f64)> = points.clone().map(|r| (r.t_years, r.probability)).collect();
            let name = if label.is_empty() {
                regime.name().to_string()
            } else {
                format!("{}, {label}", regime.name())
            };
            if k == 0 {
                let band: Vec<(f64, f64, f64)> = points.map(|r| (r.t_years, r.ci_low, r.ci_high)).collect();
                let polygon: Vec<(f64, f64)> = band
                    .iter()
                    .map(|(t, lo, _)| (*t, *lo))
                    .chain(band.iter().rev().map(|(t, _, hi)| (*t, *hi)))
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(polygon, style.mix(0.15)))).map_err(err)?;
                chart.draw_series(line.iter().map(|p| Circle::new(*p, 3, style.filled()))).map_err(err)?;
                chart
                    .draw_series(LineSeries::new(line, style.stroke_width(2)))
                    .map_err(err)?
                    .label(name)
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style.stroke_width(2)));
            } else {
                chart
                    .draw_series(line.iter().map(|p| Circle::new(*p, 3, style.stroke_width(1))))
                    .map_err(err)?;
                chart
                    .draw_series(DashedLineSeries::new(line, 8, 5, style.stroke_width(2)))
                    .map_err(err)?
                    .label(name)
                    .legend(move |(x, y)| {
                        // Two dashes, as the line is drawn.
                        let dash = |a: i32, b: i32| PathElement::new([(a, 0), (b, 0)], style.stroke_width(2));
                        EmptyElement::at((x, y)) + dash(0, 8) + dash(12, 20)
                    });
            }
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

pub(super) fn draw_deceleration<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &Campaign,
) -> DrawResult {
    // In days, as deceleration.arrow; the years on the top axis.
    let year = engine::constants::DAYS_PER_YEAR;
    let horizon = c.rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max);
    let groups = groups(&c.rows);
    let censored = analysis::outputs::censored(&c.rows);
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{}: end of the deceleration stage, per group (Kaplan-Meier; {censored} runs still braking at the horizon, censored)",
                c.name
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(45)
        .top_x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..horizon.max(1e-9), 0.0..1.0)
        .map_err(err)?
        .set_secondary_coord(0.0..(horizon / year).max(1e-9), 0.0..1.0);
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("deceleration time (days)")
        .y_desc("fraction of runs whose braking ended")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    draw_years_axis(&mut chart)?;
    // Every group is labelled; with many, in a smaller font (the legend sits
    // lower right, under the curves' ends, where they have all risen).
    let font = if groups.len() > 12 { 11 } else { 14 };
    for (i, (group, members)) in groups.iter().enumerate() {
        let data: Vec<(f64, bool)> = members
            .iter()
            .filter(|r| r.is_ok())
            .map(|r| r.deceleration_days.map_or((r.horizon_days, false), |d| (d, true)))
            .collect();
        let curve = kaplan_meier(&data);
        let mut steps = vec![(0.0, 0.0)];
        let mut last = 0.0;
        for s in &curve {
            steps.push((s.t, last));
            last = 1.0 - s.survival;
            steps.push((s.t, last));
        }
        steps.push((horizon, last));
        let all = group == tables::ALL;
        let line = group_line(i);
        let label = c.label(group);
        if all {
            let style = BLACK.stroke_width(3);
            chart
                .draw_series(LineSeries::new(steps, style))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
        } else {
            let style = line.colour.stroke_width(2);
            let series = if line.dashed {
                chart.draw_series(DashedLineSeries::new(steps, 8, 5, style)).map_err(err)?
            } else {
                chart.draw_series(LineSeries::new(steps, style)).map_err(err)?
            };
            // Coordinates relative to the legend entry's anchor.
            series.label(label).legend(move |(x, y)| {
                let (first, second) = if line.dashed {
                    ([(0, 0), (9, 0)], [(15, 0), (24, 0)])
                } else {
                    ([(0, 0), (24, 0)], [(0, 0); 2])
                };
                EmptyElement::at((x, y)) + PathElement::new(first, style) + PathElement::new(second, style)
            });
        }
    }
    legend_sized(&mut chart, SeriesLabelPosition::LowerRight, font)?;
    Ok(())
}

/// The height of final_omega.png: a row per group.
pub(super) fn final_omega_height(groups: usize) -> u32 {
    (150 + 40 * groups as u32).clamp(500, 2400)
}

/// Each group's runs as one row of points (the first group on top, its
/// runs spread across the row in their order), the final omega on a log
/// axis across, the regimes' levels as vertical dashed lines.
pub(super) fn draw_final_omega<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &Campaign,
) -> DrawResult {
    let mut groups = groups(&c.rows);
    groups.retain(|(g, _)| g != tables::ALL);
    let n = groups.len();
    let names: Vec<String> = groups.iter().rev().map(|(g, _)| c.label(g)).collect();
    let label_width = names.iter().map(|g| g.chars().count()).max().unwrap_or(4) as u32 * 8 + 20;
    let settled = |r: &&RunRow| r.final_omega_mean.is_some_and(|w| w > 0.0);
    let (lo, hi) = omega_range(c.rows.iter().filter(settled).filter_map(|r| r.final_omega_mean));
    let (plot, key) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_ROW);
    let mut chart = ChartBuilder::on(&plot)
        .caption(
            format!(
                "{}: final \u{3c9}/\u{3c9}\u{2080} of every run by group (mean over the last window; dashed: the regimes' levels)",
                c.name
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(label_width.min(420))
        .build_cartesian_2d((lo..hi).log_scale().with_key_points(log_ticks(lo, hi)), -0.5..n as f64 - 0.5)
        .map_err(err)?;
    let label = |y: &f64| category_label(&names, *y);
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_label_formatter(&tick)
        .y_labels(n.max(2) * 4 + 1)
        .y_label_formatter(&label)
        .disable_y_mesh()
        .x_desc("\u{3c9}/\u{3c9}\u{2080} (log scale)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    // The rows' boundaries.
    for k in 1..n {
        let y = k as f64 - 0.5;
        chart.draw_series([PathElement::new([(lo, y), (hi, y)], MUTED.stroke_width(1))]).map_err(err)?;
    }
    for (level, regime) in LEVELS {
        let style = colour(regime).mix(0.6).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new([(level, -0.5), (level, n as f64 - 0.5)], 10, 6, style))
            .map_err(err)?;
    }
    // Where each run sits: its group's row, spread by its place in the group.
    let mut at: std::collections::HashMap<u64, f64> = std::collections::HashMap::new();
    for (i, (_, members)) in groups.iter().enumerate() {
        let row = (n - 1 - i) as f64;
        let k = members.len().max(1) as f64;
        for (j, r) in members.iter().enumerate() {
            at.insert(r.run_id, row + 0.35 - 0.7 * (j as f64 + 0.5) / k);
        }
    }
    let regimes = present_regimes(&c.rows);
    for regime in &regimes {
        let style = colour(*regime);
        let points: Vec<(f64, f64)> = c
            .rows
            .iter()
            .filter(settled)
            .filter(|r| r.regime == Some(*regime))
            .map(|r| (r.final_omega_mean.unwrap(), at[&r.run_id]))
            .collect();
        chart.draw_series(points.into_iter().map(|p| Circle::new(p, 3, style.filled()))).map_err(err)?;
    }
    legend_row(&key, &regimes)
}

/// The campaign in `dir`, for its figures.
fn read(dir: &Path) -> Result<Campaign, Failure> {
    let (rows, info, _) = crate::aggregates::read_whole_campaign(dir)?;
    let names = analysis::groups::Names::new(&info.name, &info.objects, analysis::groups::Face::Typeset);
    Ok(Campaign {
        window_days: info.window_days,
        name: info.name.clone(),
        rows,
        objects: info.objects,
        names,
    })
}

/// The campaign in `dir` against the one in `other` (`despin plot DIR
/// --against OTHER`): the shares of each regime over time of both in one
/// figure, `regimes_against` in `out` (default DIR/figures), each campaign
/// labelled by its directory's name.
pub fn plot_against(
    dir: &Path,
    other: &Path,
    out: Option<&Path>,
    format: Format,
) -> Result<Vec<PathBuf>, Failure> {
    register_font();
    let label = |d: &Path| {
        let d = std::path::absolute(d).unwrap_or_else(|_| d.to_path_buf());
        d.file_name().map_or_else(|| d.display().to_string(), |n| n.to_string_lossy().into_owned())
    };
    let (a, b) = (read(dir)?, read(other)?);
    let figures = figures_dir(dir, out)?;
    Ok(render!(
        &figures.join("regimes_against"),
        (1200, 700),
        format,
        draw_against,
        &a,
        &b,
        &label(dir),
        &label(other)
    ))
}

/// Where a campaign's figures go (`out`, default DIR/figures), made.
fn figures_dir(dir: &Path, out: Option<&Path>) -> Result<PathBuf, Failure> {
    let figures = out.map(Path::to_path_buf).unwrap_or_else(|| dir.join("figures"));
    crate::failure::make_dir(&figures)?;
    Ok(figures)
}

/// The figures of the campaign in `dir` (and of its sensitivity study, if
/// any), into `out` (default DIR/figures).
pub fn plot_campaign(dir: &Path, out: Option<&Path>, format: Format) -> Result<Vec<PathBuf>, Failure> {
    register_font();
    let c = read(dir)?;
    let figures = figures_dir(dir, out)?;
    let n_groups = groups(&c.rows).len();
    let mut written = Vec::new();
    written.extend(render!(
        &figures.join("regimes"),
        (1400, (160 + 28 * n_groups as u32 * 2).max(600)),
        format,
        draw_regimes,
        &c
    ));
    written.extend(render!(&figures.join("regimes_over_time"), (1200, 700), format, draw_over_time, &c));
    written.extend(render!(&figures.join("deceleration"), (1200, 700), format, draw_deceleration, &c));
    let size = (1200, final_omega_height(n_groups - 1));
    written.extend(render!(&figures.join("final_omega"), size, format, draw_final_omega, &c));
    if !c.objects.is_empty() {
        let size = (1200, POPULATION_TOP + POPULATION_ROW * c.objects.len() as u32 + POPULATION_BOTTOM);
        written.extend(render!(&figures.join("population"), size, format, draw_population, &c));
    }
    let sens = analysis::io::table_files(&dir.join("sensitivity.arrow"));
    if let Some(sens) = sens.iter().find(|p| p.is_file()) {
        let rows = read_sensitivity(sens)?;
        // Only the Sobol' indices are drawn (a campaign of another design
        // has only rows of Borgonovo's delta).
        if rows.is_empty() {
            return Ok(written);
        }
        let outputs = {
            let mut o: Vec<&str> = rows.iter().map(|r| r.output.as_str()).collect();
            o.dedup();
            o.len()
        };
        let lines = outputs.div_ceil(3).max(1) as u32;
        written.extend(render!(
            &figures.join("sensitivity"),
            (1500, 60 + 330 * lines),
            format,
            draw_sensitivity,
            &rows
        ));
    }
    Ok(written)
}
