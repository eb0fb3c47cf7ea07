//! `despin plot`: figures from the Arrow files, as PNG and SVG, in pure Rust
//! (plotters, text through ab_glyph with the bundled DejaVu Sans, so nothing
//! is needed from the system).
//!
//! - a run (a trajectory file): omega/omega_0, rho, sigma, delta_m and
//!   theta against time on shared axes, the end of the deceleration and the
//!   final regime marked;
//! - a campaign (a directory with runs.arrow): regime probabilities per
//!   group with their intervals, the regimes' shares over the years, the
//!   deceleration-time distribution per group (Kaplan-Meier, which is the
//!   empirical CDF when no run is censored), and the final omega/omega_0 of
//!   every run against the regimes' levels;
//! - a sensitivity study (DIR/sensitivity.arrow): S1 and ST per factor with
//!   their intervals, one panel per output.
//!
//! Every figure is drawn in memory and written through the one atomic
//! writer (`analysis::io::write_file`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use analysis::regimes::Regime;
use analysis::runs::RunRow;
use analysis::stats::kaplan_meier;
use analysis::tables::{self, groups};
use arrow::array::{Array, Float32Array, Float64Array, RecordBatch, StringArray};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::Failure;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Which files to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// PNG only.
    Png,
    /// SVG only.
    Svg,
    /// Both.
    Both,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            crate::errln!("despin: the bundled font could not be read; figures will have no text");
        }
    });
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

// The Okabe-Ito palette (Okabe and Ito 2008), which stays distinct under
// the common colour-vision deficiencies; its yellow is left out (too pale
// on white).
const ORANGE: RGBColor = RGBColor(0xe6, 0x9f, 0x00);
const SKY_BLUE: RGBColor = RGBColor(0x56, 0xb4, 0xe9);
const GREEN: RGBColor = RGBColor(0x00, 0x9e, 0x73);
const BLUE: RGBColor = RGBColor(0x00, 0x72, 0xb2);
const VERMILLION: RGBColor = RGBColor(0xd5, 0x5e, 0x00);
const PURPLE: RGBColor = RGBColor(0xcc, 0x79, 0xa7);
const GREY: RGBColor = RGBColor(0x59, 0x59, 0x59);

/// The regimes' colours, fixed so figures compare.
fn colour(r: Regime) -> RGBColor {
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
struct GroupLine {
    colour: RGBColor,
    dashed: bool,
}

fn group_line(i: usize) -> GroupLine {
    const P: [RGBColor; 6] = [BLUE, VERMILLION, GREEN, PURPLE, ORANGE, SKY_BLUE];
    GroupLine { colour: P[i % P.len()], dashed: (i / P.len()) % 2 == 1 }
}

/// A tick label without trailing zeros: 35, 0.25, 1.9, 1e-4.
fn tick(x: &f64) -> String {
    analysis::groups::number_text(*x)
}

/// A drawn RGB buffer as the bytes of a PNG file.
fn png_bytes(rgb: Vec<u8>, (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(err)?;
    writer.write_image_data(&rgb).map_err(err)?;
    writer.finish().map_err(err)?;
    Ok(bytes)
}

/// Renders `draw` into `stem.png` and/or `stem.svg` (in memory, then
/// through the one atomic writer); returns the paths written.
macro_rules! render {
    ($stem:expr, $size:expr, $format:expr, $draw:ident, $($arg:expr),*) => {{
        let stem: &Path = $stem;
        let mut written: Vec<PathBuf> = Vec::new();
        let formats: &[&str] = match $format {
            Format::Png => &["png"],
            Format::Svg => &["svg"],
            Format::Both => &["png", "svg"],
        };
        for ext in formats {
            let path = stem.with_extension(ext);
            let mut bytes: Vec<u8> = Vec::new();
            let result: DrawResult = if *ext == "png" {
                // Drawn into memory and encoded there, so that the file goes
                // through the one atomic writer.
                let mut rgb = vec![0u8; ($size.0 * $size.1 * 3) as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut rgb, $size).into_drawing_area();
                    root.fill(&WHITE).map_err(err).and_then(|_| $draw(&root, $($arg),*)).and_then(|_| root.present().map_err(err))
                }
                .and_then(|_| png_bytes(rgb, $size).map(|png| bytes = png))
            } else {
                let mut svg = String::new();
                {
                    let root = SVGBackend::with_string(&mut svg, $size).into_drawing_area();
                    root.fill(&WHITE).map_err(err).and_then(|_| $draw(&root, $($arg),*)).and_then(|_| root.present().map_err(err))
                }
                .map(|_| bytes = svg.into_bytes())
            };
            let result = result.and_then(|_| analysis::io::write_file(&path, &bytes, false).map_err(|e| e.to_string()));
            if let Err(e) = result {
                return Err(Failure::Run(format!("{}: {e}", path.display())));
            }
            written.push(path);
        }
        written
    }};
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend of the series drawn so far, at `position`.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult {
    legend_sized(chart, position, 14)
}

/// [`legend`] with labels of `font` pixels (smaller where there are many).
fn legend_sized<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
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
const LEGEND_ROW: u32 = 36;

/// The regimes' key as one row of points and names, centred in `area` (a
/// strip under the plot), so that no legend box covers what is drawn.
fn legend_row<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, regimes: &[Regime]) -> DrawResult {
    let font: TextStyle = ("sans-serif", 15).into_font().into();
    let widths: Vec<i32> = regimes
        .iter()
        .map(|r| area.estimate_text_size(r.name(), &font).map_or(120, |(w, _)| w as i32) + 44)
        .collect();
    let (w, h) = area.dim_in_pixel();
    let mut x = (w as i32 - widths.iter().sum::<i32>()).max(0) / 2;
    let y = h as i32 / 2;
    for (regime, width) in regimes.iter().zip(widths) {
        area.draw(&Circle::new((x + 8, y), 4, colour(*regime).filled())).map_err(err)?;
        area.draw(&Text::new(regime.name(), (x + 18, y - 8), font.clone())).map_err(err)?;
        x += width;
    }
    Ok(())
}

/// A y axis of categories at 0, 1, ...: the mesh with `names` as labels.
fn category_axis<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    names: &[String],
    x_desc: &str,
    font_size: u32,
) -> DrawResult {
    let label = |y: &f64| {
        let k = y.round();
        if (y - k).abs() < 1e-6 && k >= 0.0 {
            names.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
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

// ---------------------------------------------------------------- one run

/// A trajectory file's columns and what its metadata says of the run,
/// with its per-orbit statistics where they were given.
pub struct Trajectory {
    t: Vec<f64>,
    columns: HashMap<String, Vec<Option<f64>>>,
    meta: HashMap<String, String>,
    /// The per-orbit statistics (`simulate --orbits`): `t_mid_days` and
    /// each quantity's `_mean`, `_min` and `_max`.
    orbits: Option<Columns>,
}

/// A table's Float64 columns by name, with the time column taken out.
struct Columns {
    t: Vec<f64>,
    columns: HashMap<String, Vec<Option<f64>>>,
}

/// The Float64 columns of `batches`, `time` taken out as the time axis
/// (None when there is no such column).
fn columns_of(batches: &[RecordBatch], time: &str) -> Option<Columns> {
    let mut columns: HashMap<String, Vec<Option<f64>>> = HashMap::new();
    for b in batches {
        for (i, f) in b.schema().fields().iter().enumerate() {
            let column = b.column(i).as_any();
            let values: Vec<Option<f64>> = if let Some(a) = column.downcast_ref::<Float64Array>() {
                (0..a.len()).map(|k| (!a.is_null(k)).then(|| a.value(k))).collect()
            } else if let Some(a) = column.downcast_ref::<Float32Array>() {
                // The per-orbit statistics are single precision.
                (0..a.len()).map(|k| (!a.is_null(k)).then(|| f64::from(a.value(k)))).collect()
            } else {
                continue;
            };
            columns.entry(f.name().clone()).or_default().extend(values);
        }
    }
    let t = columns.remove(time)?.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect();
    Some(Columns { t, columns })
}

/// The time column of a per-orbit statistics table.
const ORBIT_TIME: &str = "t_mid_days";

/// Reads a trajectory file, or a per-orbit statistics file alone (its
/// orbits are then all there is to draw), with `orbits` beside it.
fn read_trajectory(path: &Path, orbits: Option<&[RecordBatch]>) -> Result<Trajectory, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::Input(format!("{}: {e}", path.display()));
    let (schema, batches) = analysis::io::read_table(path).map_err(Failure::Input)?;
    let meta: HashMap<String, String> = schema.metadata().clone().into_iter().collect();
    if let Some(per_orbit) = columns_of(&batches, ORBIT_TIME) {
        let t = per_orbit.t.clone();
        return Ok(Trajectory { t, columns: HashMap::new(), meta, orbits: Some(per_orbit) });
    }
    let Columns { t, columns } =
        columns_of(&batches, "t_days").ok_or_else(|| fail(&"no t_days column: not a trajectory file"))?;
    let orbits = match orbits {
        Some(b) => Some(columns_of(b, ORBIT_TIME).ok_or_else(|| {
            fail(&format!(
                "the per-orbit statistics have no {ORBIT_TIME} column (not from simulate --orbits)"
            ))
        })?),
        None => None,
    };
    Ok(Trajectory { t, columns, meta, orbits })
}

/// At most this many bins of orbits across a panel: about a pixel each, so
/// a 40-year run (200,000 orbits) draws what a screen shows and its SVG
/// stays small.
const ENVELOPE_BINS: usize = 1000;

/// A quantity's per-orbit envelope, binned: the time of each bin's middle,
/// the least minimum, the mean of the means and the largest maximum.
struct Envelope {
    t: Vec<f64>,
    min: Vec<f64>,
    mean: Vec<f64>,
    max: Vec<f64>,
}

/// `column`'s envelope over `0..t_max` from the per-orbit statistics, in at
/// most `bins` bins (an orbit each when there are fewer orbits); None when
/// the statistics lack it or never have it.
fn envelope(orbits: &Columns, column: &str, t_max: f64, bins: usize) -> Option<Envelope> {
    let get = |suffix: &str| orbits.columns.get(&format!("{column}_{suffix}"));
    let (mean, min, max) = (get("mean")?, get("min")?, get("max")?);
    let bins = bins.min(orbits.t.len()).max(1);
    let mut acc: Vec<(f64, f64, f64, f64, usize)> =
        vec![(0.0, f64::INFINITY, 0.0, f64::NEG_INFINITY, 0); bins];
    for (k, &t) in orbits.t.iter().enumerate() {
        let (Some(m), Some(lo), Some(hi)) = (mean[k], min[k], max[k]) else { continue };
        let i = ((t / t_max * bins as f64) as usize).min(bins - 1);
        let a = &mut acc[i];
        *a = (a.0 + t, a.1.min(lo), a.2 + m, a.3.max(hi), a.4 + 1);
    }
    let mut e = Envelope { t: vec![], min: vec![], mean: vec![], max: vec![] };
    for (t, lo, m, hi, n) in acc.into_iter().filter(|a| a.4 > 0) {
        e.t.push(t / n as f64);
        e.min.push(lo);
        e.mean.push(m / n as f64);
        e.max.push(hi);
    }
    (!e.t.is_empty()).then_some(e)
}

/// Draws `e` as a band from min to max and a line through the means.
fn draw_envelope<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    e: &Envelope,
    colour: RGBColor,
) -> DrawResult {
    let band: Vec<(f64, f64)> =
        e.t.iter().zip(&e.max).chain(e.t.iter().zip(&e.min).rev()).map(|(t, v)| (*t, *v)).collect();
    chart.draw_series([Polygon::new(band, colour.mix(0.25).filled())]).map_err(err)?;
    chart
        .draw_series(LineSeries::new(e.t.iter().zip(&e.mean).map(|(t, v)| (*t, *v)), colour.stroke_width(1)))
        .map_err(err)?;
    Ok(())
}

/// The steady levels of omega/omega_0 in the final regimes (docs/model.md),
/// each with its regime: drawn across the omega panels.
const LEVELS: [(f64, Regime); 4] = [
    (1.0, Regime::GravitationalStabilization),
    (1.8, Regime::EddyCurrentRotation),
    (1.9, Regime::Resonance19To10),
    (2.0, Regime::MagneticRotation),
];

/// The range of a log omega/omega_0 axis: the levels and every value.
fn omega_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((0.8f64, 2.5f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo / 1.15, hi * 1.15)
}

/// The ticks of a log axis over `lo..hi`: 1, 2 and 5 times the powers of
/// ten, and on an axis of less than a decade 1.5, 3 and 7 too.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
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
fn draw_levels<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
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

/// At most this many samples of a quantity drawn as points.
const SAMPLE_POINTS: usize = 4000;

/// A run spanning more than this many days gets a years axis on top.
const YEARS_AXIS_DAYS: f64 = 180.0;

fn draw_run<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, tr: &Trajectory) -> DrawResult {
    let has = |c: &str| {
        tr.columns.get(c).is_some_and(|v| v.iter().any(Option::is_some))
            || tr.orbits.as_ref().is_some_and(|o| {
                o.columns.get(&format!("{c}_mean")).is_some_and(|v| v.iter().any(Option::is_some))
            })
    };
    let panels: Vec<(&str, &str)> = [
        ("omega_ratio", "\u{3c9}/\u{3c9}\u{2080} (log scale)"),
        ("rho_deg", "\u{3c1} (deg)"),
        ("sigma_deg", "\u{3c3} (deg)"),
        ("delta_m_deg", "\u{3b4}m (deg)"),
        ("theta_deg", "\u{3b8} (deg)"),
    ]
    .into_iter()
    .filter(|(c, _)| has(c))
    .collect();
    let regime = tr.meta.get("despin.regime").cloned().unwrap_or_else(|| "unclassified".into());
    let decel: Option<f64> = tr.meta.get("despin.deceleration_days").and_then(|d| d.parse().ok());
    let title = format!(
        "run {} of {}: final regime {regime}{}",
        tr.meta.get("despin.run_id").map_or("?", String::as_str),
        tr.meta
            .get("despin.scenario")
            .and_then(|s| s.lines().find_map(|l| l.strip_prefix("name = ")))
            .unwrap_or("?")
            .trim_matches('"'),
        decel.map_or(String::new(), |d| {
            let days = format!("{d:.0}");
            format!(", deceleration ended at {days} day{}", if days == "1" { "" } else { "s" })
        })
    );
    let (top, body) = root.split_vertically(if tr.orbits.is_some() { 58 } else { 40 });
    top.titled(&title, ("sans-serif", 22)).map_err(err)?;
    if tr.orbits.is_some() {
        let stride = tr.t.len().div_ceil(SAMPLE_POINTS).max(1);
        let samples = if stride > 1 { format!("one sample in {stride}") } else { "the samples".into() };
        let note = format!(
            "per orbit: the mean (line) and the least to the largest value (band); \u{3c3}, which wraps: {samples}"
        );
        top.draw(&Text::new(note, (90, 34), ("sans-serif", 14))).map_err(err)?;
    }
    let t_max = tr.t.iter().copied().filter(|t| t.is_finite()).fold(0.0, f64::max).max(1e-9);
    let envelope_of = |c: &str| tr.orbits.as_ref().and_then(|o| envelope(o, c, t_max, ENVELOPE_BINS));
    let years_axis = t_max > YEARS_AXIS_DAYS;
    // omega/omega_0 gets twice the height of an angle.
    let (_, height) = body.dim_in_pixel();
    let share = height as f64 / (panels.len() as f64 + 1.0);
    let omega_first = panels.first().is_some_and(|(c, _)| *c == "omega_ratio");
    let (omega_area, rest) = if omega_first {
        let (a, b) = body.split_vertically((2.0 * share) as i32);
        (Some(a), b)
    } else {
        (None, body)
    };
    let angle_panels = &panels[usize::from(omega_first)..];
    let areas = rest.split_evenly((angle_panels.len().max(1), 1));
    let decel_style = BLACK.stroke_width(2);
    let x_desc = "t (days)";
    if let Some(area) = omega_area {
        let last = angle_panels.is_empty();
        let omega_envelope = envelope_of("omega_ratio");
        let (lo, hi) = match &omega_envelope {
            Some(e) => omega_range(e.min.iter().chain(&e.max).copied()),
            None => omega_range(tr.columns["omega_ratio"].iter().flatten().copied()),
        };
        let mut chart = ChartBuilder::on(&area)
            .margin(6)
            .x_label_area_size(if last { 40 } else { 12 })
            .top_x_label_area_size(if years_axis { 36 } else { 0 })
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, (lo..hi).log_scale().with_key_points(log_ticks(lo, hi)))
            .map_err(err)?
            .set_secondary_coord(0.0..t_max / engine::constants::DAYS_PER_YEAR, 0.0..1.0);
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panels[0].1).y_label_formatter(&tick).label_style(("sans-serif", 14));
        mesh.light_line_style(WHITE.mix(0.0));
        if last {
            mesh.x_desc(x_desc).x_label_formatter(&tick);
        } else {
            mesh.x_label_formatter(&|_| String::new());
        }
        mesh.draw().map_err(err)?;
        if years_axis {
            chart
                .configure_secondary_axes()
                .x_desc("years")
                .x_label_formatter(&tick)
                .y_label_formatter(&|_| String::new())
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }
        draw_levels(&mut chart, (0.0, t_max))?;
        match &omega_envelope {
            Some(e) => {
                draw_envelope(&mut chart, e, BLACK)?;
                // The key's entry for the envelope.
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(err)?
                    .label("\u{3c9}/\u{3c9}\u{2080} per orbit")
                    .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 24, y + 5)], BLACK.mix(0.25).filled()));
            }
            None => {
                let values = &tr.columns["omega_ratio"];
                let points =
                    tr.t.iter().zip(values).filter_map(|(t, v)| v.filter(|v| *v > 0.0).map(|v| (*t, v)));
                chart
                    .draw_series(LineSeries::new(points, BLACK.stroke_width(1)))
                    .map_err(err)?
                    .label("\u{3c9}/\u{3c9}\u{2080}")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BLACK.stroke_width(1)));
            }
        }
        if let Some(d) = decel {
            chart
                .draw_series(LineSeries::new([(d, lo), (d, hi)], decel_style))
                .map_err(err)?
                .label("end of the deceleration stage")
                .legend(move |(x, y)| PathElement::new([(x + 12, y - 6), (x + 12, y + 6)], decel_style));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    for (k, ((column, label), area)) in angle_panels.iter().zip(&areas).enumerate() {
        let hi = if *column == "sigma_deg" { 360.0 } else { 180.0 };
        let last = k + 1 == angle_panels.len();
        let mut chart = ChartBuilder::on(area)
            .margin(6)
            .x_label_area_size(if last { 40 } else { 12 })
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, 0.0..hi)
            .map_err(err)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(*label).y_labels(5).y_label_formatter(&tick).label_style(("sans-serif", 14));
        mesh.light_line_style(WHITE.mix(0.0));
        if last {
            mesh.x_desc(x_desc).x_label_formatter(&tick);
        } else {
            mesh.x_label_formatter(&|_| String::new());
        }
        mesh.draw().map_err(err)?;
        match envelope_of(column) {
            Some(e) => draw_envelope(&mut chart, &e, BLUE)?,
            None => {
                // The samples, at most SAMPLE_POINTS of them (every k-th),
                // so that a 40-year run's figure stays small.
                let values = tr.columns.get(*column).map_or(&[][..], Vec::as_slice);
                let stride = tr.t.len().div_ceil(SAMPLE_POINTS).max(1);
                let points = tr.t.iter().zip(values).step_by(stride).filter_map(|(t, v)| v.map(|v| (*t, v)));
                chart.draw_series(points.map(|p| Circle::new(p, 1, BLUE.filled()))).map_err(err)?;
            }
        }
        if let Some(d) = decel {
            chart.draw_series(LineSeries::new([(d, 0.0), (d, hi)], decel_style)).map_err(err)?;
        }
    }
    Ok(())
}

/// The figure of one trajectory file: FILE's stem + `.png` / `.svg`, in
/// `out` or beside it. With the run's per-orbit statistics (`orbits`, or
/// FILE itself a `simulate --orbits` file) the angles and omega are drawn
/// as per-orbit envelopes, else as the trajectory's samples.
pub fn plot_run(
    path: &Path,
    orbits: Option<&[RecordBatch]>,
    out: Option<&Path>,
    format: Format,
) -> Result<Vec<PathBuf>, Failure> {
    register_font();
    let tr = read_trajectory(path, orbits)?;
    if tr.t.is_empty() {
        return Err(Failure::Input(format!("{}: an empty trajectory", path.display())));
    }
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or("run".into());
    let dir =
        out.map(Path::to_path_buf).unwrap_or_else(|| path.parent().unwrap_or(Path::new(".")).to_path_buf());
    std::fs::create_dir_all(&dir).map_err(|e| Failure::Input(format!("{}: {e}", dir.display())))?;
    Ok(render!(&dir.join(stem), (1200, 1300), format, draw_run, &tr))
}

// ----------------------------------------------------------- a campaign

struct Campaign {
    rows: Vec<RunRow>,
    window_days: f64,
    name: String,
    /// A population's objects (their names label the groups).
    objects: Vec<analysis::runs::ObjectName>,
    /// The groups' names.
    names: analysis::groups::Names,
}

impl Campaign {
    /// How the figures name `group`: as the printed tables do
    /// ([`analysis::groups::Names`]), typeset.
    fn label(&self, group: &str) -> String {
        self.names.of(group)
    }
}

/// The colour of what is drawn only for reference (a regime's upper bound
/// in a group where no run reached it): a light grey.
const MUTED: RGBColor = RGBColor(0xbb, 0xbb, 0xbb);

fn present_regimes(rows: &[RunRow]) -> Vec<Regime> {
    Regime::ALL.into_iter().filter(|r| rows.iter().any(|row| row.regime == Some(*r))).collect()
}

fn draw_regimes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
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

fn draw_over_time<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
    let horizon = c.rows.iter().map(|r| r.horizon_days).fold(0.0, f64::max);
    let ends = analysis::regimes::window_ends(horizon, c.window_days);
    let regimes: Vec<Regime> =
        Regime::ALL.into_iter().filter(|r| c.rows.iter().any(|row| row.regime_windows.contains(r))).collect();
    let years = horizon / engine::constants::DAYS_PER_YEAR;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{}: share of each regime over time, all runs (window ending at t; 95% Wilson band)",
                c.name
            ),
            ("sans-serif", 20),
        )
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
    // The same counts and intervals as regimes_over_time.arrow, at every
    // window's end.
    let times: Vec<f64> = ends.iter().map(|e| e / engine::constants::DAYS_PER_YEAR).collect();
    let table = tables::regimes_over_time(&c.rows, c.window_days, &times);
    for regime in regimes {
        let style = colour(regime);
        let points = table.iter().filter(|r| r.group == tables::ALL && r.regime == regime && r.runs > 0);
        let line: Vec<(f64, f64)> = points.clone().map(|r| (r.t_years, r.probability)).collect();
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
            .label(regime.name())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

// The population figure's layout, pixels: the caption, one row per
// object, the time axis and the legend.
const POPULATION_TOP: u32 = 50;
const POPULATION_ROW: u32 = 64;
const POPULATION_BOTTOM: u32 = 110;

/// One row per object: its regime probabilities over time, stacked (the
/// window ending at each time, as regimes_over_time.arrow has them at its
/// reported times), decelerating at the bottom.
fn draw_population<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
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

fn draw_deceleration<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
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
    chart
        .configure_secondary_axes()
        .x_desc("years")
        .x_label_formatter(&tick)
        .y_label_formatter(&|_| String::new())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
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
fn final_omega_height(groups: usize) -> u32 {
    (150 + 40 * groups as u32).clamp(500, 2400)
}

/// Each group's runs as one row of points (the first group on top, its
/// runs spread across the row in their order), the final omega on a log
/// axis across, the regimes' levels as vertical dashed lines.
fn draw_final_omega<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Campaign) -> DrawResult {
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
    let label = |y: &f64| {
        let k = y.round();
        if (y - k).abs() < 1e-6 && k >= 0.0 {
            names.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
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

// ------------------------------------------------------------ sensitivity

struct Index {
    output: String,
    factor: String,
    /// s1, s1_low, s1_high, st, st_low, st_high, then the given-data S1
    /// and its interval (NaN in files written before it existed).
    values: [f64; 9],
}

fn read_sensitivity(path: &Path) -> Result<Vec<Index>, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::Input(format!("{}: {e}", path.display()));
    let (_, batches) = analysis::io::read_table(path).map_err(Failure::Input)?;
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

fn draw_sensitivity<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[Index]) -> DrawResult {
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

/// The figures of the campaign in `dir` (and of its sensitivity study, if
/// any), into `out` (default DIR/figures).
pub fn plot_campaign(dir: &Path, out: Option<&Path>, format: Format) -> Result<Vec<PathBuf>, Failure> {
    register_font();
    let (rows, info, _) = crate::aggregates::read_campaign(dir)?;
    let names = analysis::groups::Names::new(&info.name, &info.objects, analysis::groups::Face::Typeset);
    let c = Campaign {
        window_days: info.window_days,
        name: info.name.clone(),
        rows,
        objects: info.objects,
        names,
    };
    let figures = out.map(Path::to_path_buf).unwrap_or_else(|| dir.join("figures"));
    std::fs::create_dir_all(&figures).map_err(|e| Failure::Input(format!("{}: {e}", figures.display())))?;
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

/// `despin plot INPUT [--orbits FILE]`: a trajectory file (with its
/// per-orbit statistics) or a campaign directory.
pub fn plot_command(
    input: &Path,
    orbits: Option<&Path>,
    out: Option<&Path>,
    format: Format,
) -> Result<(), Failure> {
    if orbits.is_some() && input.is_dir() {
        return Err(Failure::Input(format!(
            "--orbits: {} is a campaign; --orbits goes with a trajectory file",
            input.display()
        )));
    }
    let per_orbit = match orbits {
        Some(path) => Some(analysis::io::read_table(path).map_err(Failure::Input)?.1),
        None => None,
    };
    let written = if input.is_dir() {
        plot_campaign(input, out, format)?
    } else if input.is_file() && input.file_name().is_some_and(|n| n == "runs.arrow" || n == "runs.parquet") {
        // Not a trajectory: the campaign it belongs to.
        let dir = input.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        return Err(Failure::Input(format!(
            "{}: a campaign's runs, not a trajectory: `despin plot {}` draws the campaign",
            input.display(),
            dir.display()
        )));
    } else if input.is_file() {
        plot_run(input, per_orbit.as_deref(), out, format)?
    } else {
        return Err(Failure::Input(format!("{}: no such file or directory", input.display())));
    };
    say_written(&written);
    Ok(())
}

/// One line on stderr per figure file written.
pub fn say_written(written: &[PathBuf]) {
    for p in written {
        crate::errln!("despin: wrote {}", p.display());
    }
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
