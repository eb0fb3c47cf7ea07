//! One run's figure: a trajectory file, with its per-orbit statistics
//! drawn as envelopes when they are given.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use arrow::array::{Array, Float32Array, Float64Array, RecordBatch};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::Failure;

use super::style::*;
use super::style::{BLUE, GREEN, ORANGE};
use super::*;
use super::{DrawResult, err};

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
pub(super) struct Columns {
    t: Vec<f64>,
    columns: HashMap<String, Vec<Option<f64>>>,
}

/// The Float64 columns of `batches`, `time` taken out as the time axis
/// (None when there is no such column).
pub(super) fn columns_of(batches: &[RecordBatch], time: &str) -> Option<Columns> {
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
pub(super) const ORBIT_TIME: &str = "t_mid_days";

/// Reads a trajectory file, or a per-orbit statistics file alone (its
/// orbits are then all there is to draw), with `orbits` beside it.
pub(super) fn read_trajectory(path: &Path, orbits: Option<&[RecordBatch]>) -> Result<Trajectory, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::Input(format!("{}: {e}", path.display()));
    let (schema, batches) = analysis::io::read_table(path)?;
    let meta: HashMap<String, String> = schema.metadata().clone().into_iter().collect();
    if let Some(per_orbit) = columns_of(&batches, ORBIT_TIME) {
        let t = per_orbit.t.clone();
        return Ok(Trajectory { t, columns: HashMap::new(), meta, orbits: Some(per_orbit) });
    }
    let Columns { t, columns } =
        columns_of(&batches, "t_days").ok_or_else(|| fail(&"no t_days column: not a trajectory file"))?;
    let orbits = match orbits {
        Some(b) => {
            let per_orbit = columns_of(b, ORBIT_TIME).ok_or_else(|| {
                fail(&format!(
                    "the per-orbit statistics have no {ORBIT_TIME} column (not from simulate --orbits)"
                ))
            })?;
            if let Some(first) = b.first() {
                same_run(&meta, &first.schema().metadata().clone().into_iter().collect())
                    .map_err(|e| fail(&e))?;
            }
            Some(per_orbit)
        }
        None => None,
    };
    Ok(Trajectory { t, columns, meta, orbits })
}

/// Refuses per-orbit statistics written for another run than the
/// trajectory's (by their provenance: the scenario's text, the run's index
/// and seed), which would be drawn over it as if they were its own. Files
/// without provenance are taken as they are.
fn same_run(trajectory: &HashMap<String, String>, orbits: &HashMap<String, String>) -> Result<(), String> {
    let run_of = |meta: &HashMap<String, String>| {
        let name = meta.get("despin.name").map_or("?", String::as_str);
        format!("run {} of {name}", meta.get("despin.run_id").map_or("?", String::as_str))
    };
    for key in ["despin.scenario", "despin.run_id", "despin.run_seed"] {
        if let (Some(a), Some(b)) = (trajectory.get(key), orbits.get(key))
            && a != b
        {
            let other = if key == "despin.scenario" { " (another scenario's text)" } else { "" };
            return Err(format!(
                "the per-orbit statistics given with --orbits are of {}{other}, the trajectory is of {}: \
                 give the --orbits file that simulate wrote with this trajectory",
                run_of(orbits),
                run_of(trajectory)
            ));
        }
    }
    Ok(())
}

/// At most this many bins of orbits across a panel: about a pixel each, so
/// a 40-year run (200,000 orbits) draws what a screen shows and its SVG
/// stays small.
pub(super) const ENVELOPE_BINS: usize = 1000;

/// A quantity's per-orbit envelope, binned: the time of each bin's middle,
/// the least minimum, the mean of the means and the largest maximum.
pub(super) struct Envelope {
    t: Vec<f64>,
    min: Vec<f64>,
    mean: Vec<f64>,
    max: Vec<f64>,
}

/// `column`'s envelope over `0..t_max` from the per-orbit statistics, in at
/// most `bins` bins (an orbit each when there are fewer orbits); None when
/// the statistics lack it or never have it.
pub(super) fn envelope(orbits: &Columns, column: &str, t_max: f64, bins: usize) -> Option<Envelope> {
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
pub(super) fn draw_envelope<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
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

/// At most this many samples of a quantity drawn as points.
pub(super) const SAMPLE_POINTS: usize = 4000;

/// The positive samples of `values` as a line of at most `2 * buckets`
/// points: every sample where there are at most `buckets`, else the least
/// and the largest of each run of samples, in their order, so that the
/// line keeps its envelope (a run sampled 7 million times drew a 53 MB
/// SVG of every sample).
pub(super) fn min_max_path(t: &[f64], values: &[Option<f64>], buckets: usize) -> Vec<(f64, f64)> {
    let points = t.iter().zip(values).filter_map(|(t, v)| v.filter(|v| *v > 0.0).map(|v| (*t, v)));
    if t.len() <= buckets {
        return points.collect();
    }
    let points: Vec<(f64, f64)> = points.collect();
    let size = points.len().div_ceil(buckets).max(1);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(size) {
        let by_value = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let (lo, hi) = (chunk.iter().min_by(by_value), chunk.iter().max_by(by_value));
        if let (Some(lo), Some(hi)) = (lo, hi) {
            let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(*first);
            if second != first {
                out.push(*second);
            }
        }
    }
    out
}

/// A run spanning more than this many days gets a years axis on top.
pub(super) const YEARS_AXIS_DAYS: f64 = 180.0;

pub(super) fn draw_run<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, tr: &Trajectory) -> DrawResult {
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
            draw_years_axis(&mut chart)?;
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
                let points = min_max_path(&tr.t, &tr.columns["omega_ratio"], SAMPLE_POINTS);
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
    crate::failure::make_dir(&dir)?;
    let mut written = render!(&dir.join(&stem), (1200, 1300), format, draw_run, &tr);
    let torques = torque_series(&tr);
    if !torques.is_empty() {
        let stem = dir.join(format!("{stem}-torques"));
        written.extend(render!(&stem, (1200, 700), format, draw_torques, &tr, &torques));
    }
    Ok(written)
}

/// One torque's magnitude over a run, for the torques' figure: its label,
/// colour and points (time in days, N m).
pub(super) struct TorqueSeries {
    label: &'static str,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
    /// Per-orbit RMS (a line) rather than samples (points).
    per_orbit: bool,
}

/// The torques a trajectory (from `simulate --torques`) holds, each as its
/// per-orbit RMS binned to at most [`ENVELOPE_BINS`] points when the
/// per-orbit statistics have it, else as the magnitude at every k-th
/// sample; a torque that is zero throughout (switched off) is left out.
pub(super) fn torque_series(tr: &Trajectory) -> Vec<TorqueSeries> {
    let labels = ["gravity gradient", "residual dipole", "eddy currents", "radiation"];
    let colours = [BLUE, VERMILLION, GREEN, ORANGE];
    let t_max = tr.t.iter().copied().filter(|t| t.is_finite()).fold(0.0, f64::max).max(1e-9);
    let mut series = Vec::new();
    for (k, name) in engine::diagnostics::TORQUE_NAMES.iter().enumerate() {
        let rms = tr.orbits.as_ref().and_then(|o| Some((o, o.columns.get(&format!("torque_{name}_rms"))?)));
        let (points, per_orbit) = if let Some((orbits, rms)) = rms {
            let bins = ENVELOPE_BINS.min(orbits.t.len()).max(1);
            let mut acc = vec![(0.0, 0.0, 0usize); bins];
            for (t, v) in orbits.t.iter().zip(rms) {
                let Some(v) = v.filter(|v| *v > 0.0) else { continue };
                let i = ((t / t_max * bins as f64) as usize).min(bins - 1);
                acc[i] = (acc[i].0 + t, acc[i].1 + v * v, acc[i].2 + 1);
            }
            let points = acc
                .into_iter()
                .filter(|a| a.2 > 0)
                .map(|(t, sq, n)| (t / n as f64, (sq / n as f64).sqrt()))
                .collect();
            (points, true)
        } else {
            let c = |axis: &str| tr.columns.get(&format!("torque_{name}_{axis}"));
            let (Some(x), Some(y), Some(z)) = (c("x"), c("y"), c("z")) else { continue };
            let stride = tr.t.len().div_ceil(SAMPLE_POINTS).max(1);
            let points = (0..tr.t.len())
                .step_by(stride)
                .filter_map(|i| {
                    let m = (x[i]?.powi(2) + y[i]?.powi(2) + z[i]?.powi(2)).sqrt();
                    (m > 0.0).then_some((tr.t[i], m))
                })
                .collect();
            (points, false)
        };
        let points: Vec<(f64, f64)> = points;
        if !points.is_empty() {
            series.push(TorqueSeries { label: labels[k], colour: colours[k], points, per_orbit });
        }
    }
    series
}

/// The torques' magnitudes over a run on a log axis: which torque matters
/// when.
pub(super) fn draw_torques<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    tr: &Trajectory,
    series: &[TorqueSeries],
) -> DrawResult {
    let run = tr.meta.get("despin.run_id").map_or("?", String::as_str);
    let name = tr
        .meta
        .get("despin.scenario")
        .and_then(|s| s.lines().find_map(|l| l.strip_prefix("name = ")))
        .unwrap_or("?")
        .trim_matches('"');
    let how =
        if series.iter().all(|s| s.per_orbit) { "RMS over each orbit" } else { "magnitude at each sample" };
    let (top, body) = root.split_vertically(40);
    top.titled(&format!("run {run} of {name}: the torques, {how}"), ("sans-serif", 22)).map_err(err)?;
    // The key in a row under the plot: a box over it hid the largest
    // torque's line, which runs along the top.
    let (body, key) = body.split_vertically(body.dim_in_pixel().1 as i32 - LEGEND_ROW as i32);
    let t_max = tr.t.iter().copied().filter(|t| t.is_finite()).fold(0.0, f64::max).max(1e-9);
    let values = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (lo, hi) = (lo / 2.0, hi * 2.0);
    let years_axis = t_max > YEARS_AXIS_DAYS;
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .x_label_area_size(40)
        .top_x_label_area_size(if years_axis { 36 } else { 0 })
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_max, (lo..hi).log_scale().with_key_points(log_ticks(lo, hi)))
        .map_err(err)?
        .set_secondary_coord(0.0..t_max / engine::constants::DAYS_PER_YEAR, 0.0..1.0);
    chart
        .configure_mesh()
        .x_desc("t (days)")
        .y_desc("torque (N m, log scale)")
        .x_label_formatter(&tick)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    if years_axis {
        draw_years_axis(&mut chart)?;
    }
    for s in series {
        if s.per_orbit {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), s.colour.stroke_width(2)))
                .map_err(err)?;
        } else {
            let colour = s.colour;
            chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 2, colour.filled()))).map_err(err)?;
        }
    }
    let entries: Vec<(&str, RGBColor)> = series.iter().map(|s| (s.label, s.colour)).collect();
    key_row(&key, &entries, series.iter().all(|s| s.per_orbit))
}

#[cfg(test)]
mod tests {
    use super::min_max_path;

    #[test]
    fn a_long_line_keeps_each_buckets_least_and_largest_in_time_order() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let v: Vec<Option<f64>> =
            [3.0, 1.0, 2.0, 5.0, 4.0, 9.0, 8.0, 7.0, 6.0, 0.0].into_iter().map(Some).collect();
        // Few samples: all of them (the non-positive left out, on a log axis).
        assert_eq!(min_max_path(&t, &v, 10).len(), 9);
        // Three buckets of three: (3, 1, 2) (5, 4, 9) (8, 7, 6).
        assert_eq!(
            min_max_path(&t, &v, 3),
            vec![(0.0, 3.0), (1.0, 1.0), (4.0, 4.0), (5.0, 9.0), (6.0, 8.0), (8.0, 6.0)]
        );
    }
}
