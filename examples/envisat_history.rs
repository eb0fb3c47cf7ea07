//! Envisat's modelled spin period against its measured history, 2013-2027.
//!
//! Reads a campaign of the embedded `envisat-history` scenario (the panel's
//! tilt and the eddy-current tensor's scale on a grid, with radiation), runs
//! the same model without radiation beside it (the published tensor and
//! 0.4 of it), and prints for every grid point the period's growth over the
//! first 60 days, the period in March 2017 and whether the spin turns to
//! speeding up after 2018; then the grid point nearest both 2013 and 2017
//! measurements. Draws `envisat_history.png` and `.svg` in the campaign's
//! directory: each run's period against the date, with the measurements.
//!
//!     despin run envisat-history -o envisat-history      # about 4 minutes on two cores
//!     cargo run --release --example envisat_history -- envisat-history
//!
//! The measurements: 134.74 s on 2013-09-25 growing by 36.7 ms/day
//! (Kucharski et al., IEEE TGRS 52(12), 2014); P = 120.674 exp(4.5095e-4 t)
//! s with t in days from 2013.0 (Lin and Zhao, ASR 61:182, 2018), drawn
//! over 2013-2016; 226 s in March 2017 (Sommer et al., JBIS 70:45, 2017).

use std::path::{Path, PathBuf};

use arrow::array::{Array, Float64Array};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The scenario's epoch (2013-09-25) as a decimal year, and the days from
/// it to 15 March 2017.
const EPOCH_YEAR: f64 = 2013.0 + 267.0 / 365.0;
const MARCH_2017_DAYS: f64 = 1267.0;
/// The measurements.
const RATE_2013_MS_DAY: f64 = 36.7;
const PERIOD_2017_S: f64 = 226.0;
const PERIOD_2013_S: f64 = 134.74;

/// One run's period history and what it is.
struct Run {
    label: String,
    tilt: f64,
    scale: f64,
    days: Vec<f64>,
    period: Vec<f64>,
}

impl Run {
    /// The growth of the period over the first `span` days, ms/day (the
    /// slope of a least-squares line).
    fn rate(&self, span: f64) -> f64 {
        let k: Vec<usize> = (0..self.days.len()).filter(|&i| self.days[i] <= span + 1e-9).collect();
        let n = k.len() as f64;
        let md = k.iter().map(|&i| self.days[i]).sum::<f64>() / n;
        let mp = k.iter().map(|&i| self.period[i]).sum::<f64>() / n;
        let sxy: f64 = k.iter().map(|&i| (self.days[i] - md) * (self.period[i] - mp)).sum();
        let sxx: f64 = k.iter().map(|&i| (self.days[i] - md).powi(2)).sum();
        1000.0 * sxy / sxx
    }

    /// The period at `day`, linearly between samples.
    fn at(&self, day: f64) -> f64 {
        let i = self.days.partition_point(|&d| d < day).clamp(1, self.days.len() - 1);
        let (d0, d1) = (self.days[i - 1], self.days[i]);
        self.period[i - 1] + (self.period[i] - self.period[i - 1]) * (day - d0) / (d1 - d0)
    }

    /// The first date after 2018 from which the period falls for a year
    /// (a spin-up, not a wobble), as a decimal year.
    fn spin_up_after_2018(&self) -> Option<f64> {
        let start = (2018.0 - EPOCH_YEAR) * 365.25;
        (0..self.days.len()).filter(|&i| self.days[i] >= start).find_map(|i| {
            let later = self.at((self.days[i] + 365.25).min(*self.days.last()?));
            (self.days[i] + 365.25 <= *self.days.last()? && later < self.period[i] - 1.0)
                .then(|| EPOCH_YEAR + self.days[i] / 365.25)
        })
    }
}

fn f64s(batch: &arrow::array::RecordBatch, name: &str) -> Vec<f64> {
    let c = batch.column_by_name(name).unwrap_or_else(|| panic!("no column {name}"));
    let a = c.as_any().downcast_ref::<Float64Array>().unwrap_or_else(|| panic!("{name} is not Float64"));
    (0..a.len()).map(|i| a.value(i)).collect()
}

/// The period history of a trajectory table (its first sample is 134.74 s).
fn history(t: &arrow::array::RecordBatch) -> (Vec<f64>, Vec<f64>) {
    let days = f64s(t, "t_days");
    let ratio = f64s(t, "omega_ratio");
    let period = ratio.iter().map(|r| PERIOD_2013_S * ratio[0] / r).collect();
    (days, period)
}

fn read(path: &Path) -> arrow::array::RecordBatch {
    let (schema, batches) = analysis::io::read_table(path).unwrap_or_else(|e| panic!("{e}"));
    arrow::compute::concat_batches(&schema, &batches).unwrap()
}

/// The campaign's scenario without radiation (its shape cut out) and with
/// the tensor scales `scales` only.
fn without_radiation(text: &str, scales: &str) -> String {
    let mut out = String::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with('[') {
            skipping = line.starts_with("[body.shape") || line.starts_with("[[body.shape");
        }
        if skipping {
            continue;
        }
        let line = if line.starts_with("radiation = true") {
            "radiation = false".to_string()
        } else if line.starts_with("scale_factor") {
            format!("scale_factor = {{ levels = {scales} }}")
        } else {
            line.to_string()
        };
        out.push_str(&line);
        out.push('\n');
    }
    out.replace("name = \"envisat-history\"", "name = \"envisat-history-without-radiation\"")
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "envisat-history".into()));
    let runs = read(&dir.join("runs.arrow"));
    let tilts = f64s(&runs, "body.shape.panel_tilt_deg");
    let scales = f64s(&runs, "body.magnetic_tensor.scale_factor");
    let mut grid: Vec<Run> = (0..runs.num_rows())
        .map(|i| {
            let (days, period) = history(&read(&dir.join(format!("trajectories/run-{i:06}.arrow"))));
            let label = format!("tilt {:+.2} deg, tensor x{:.2}", tilts[i], scales[i]);
            Run { label, tilt: tilts[i], scale: scales[i], days, period }
        })
        .collect();
    // The same model without radiation, the published tensor and 0.4 of it.
    let text = std::fs::read_to_string(dir.join("scenario.toml")).expect("the campaign's scenario.toml");
    let plain = despin::load::from_text(&without_radiation(&text, "[0.4, 1.0]"), "without radiation")
        .unwrap_or_else(|e| panic!("{e}"));
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let baselines: Vec<Run> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2u64)
            .map(|k| {
                let (plain, cancel) = (&plain, &cancel);
                s.spawn(move || despin::simulate::simulate_run(plain, k, false, cancel).unwrap())
            })
            .collect();
        handles
            .into_iter()
            .zip([0.4, 1.0])
            .map(|(h, scale)| {
                let (days, period) = history(&h.join().unwrap().trajectory);
                Run { label: format!("no radiation, tensor x{scale}"), tilt: f64::NAN, scale, days, period }
            })
            .collect()
    });
    println!("Envisat from 2013-09-25 (134.74 s): the model's period against the measurements");
    println!(
        "{:<34} {:>16} {:>14} {:>12} {:>18}",
        "run", "ms/day, 60 days", "P 2017-03-15", "P 2027", "speeds up after"
    );
    let print = |r: &Run| {
        let up = r.spin_up_after_2018().map_or("no".to_string(), |y| format!("{y:.1}"));
        println!(
            "{:<34} {:>16.1} {:>12.0} s {:>10.0} s {:>18}",
            r.label,
            r.rate(60.0),
            r.at(MARCH_2017_DAYS),
            r.period.last().unwrap(),
            up
        );
    };
    grid.sort_by(|a, b| (a.scale, a.tilt).partial_cmp(&(b.scale, b.tilt)).unwrap());
    grid.iter().chain(&baselines).for_each(print);
    println!("{:<34} {:>16.1} {:>12.0} s", "measured", RATE_2013_MS_DAY, PERIOD_2017_S);
    // The nearest grid point to both measurements, each misfit relative to
    // what was measured.
    let misfit = |r: &Run| {
        ((r.rate(60.0) - RATE_2013_MS_DAY) / RATE_2013_MS_DAY).powi(2)
            + ((r.at(MARCH_2017_DAYS) - PERIOD_2017_S) / (PERIOD_2017_S - PERIOD_2013_S)).powi(2)
    };
    let best = grid.iter().min_by(|a, b| misfit(a).partial_cmp(&misfit(b)).unwrap()).unwrap();
    println!("nearest both (2013 rate, 2017 period): {}", best.label);
    let out = dir.join("envisat_history");
    draw_files(&out, &grid, &baselines, best);
}

/// Writes `stem.png` and `stem.svg`.
fn draw_files(stem: &Path, grid: &[Run], baselines: &[Run], best: &Run) {
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/fonts/DejaVuSans.ttf"),
    )
    .map_err(|_| "font")
    .unwrap();
    let size = (1200u32, 750u32);
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        draw(&root, grid, baselines, best);
        root.present().unwrap();
    }
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.write_header().unwrap().write_image_data(&rgb).unwrap();
    }
    analysis::io::write_file(&stem.with_extension("png"), &png, false).unwrap();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        draw(&root, grid, baselines, best);
        root.present().unwrap();
    }
    analysis::io::write_file(&stem.with_extension("svg"), svg.as_bytes(), false).unwrap();
    println!("wrote {} and .svg", stem.with_extension("png").display());
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, grid: &[Run], baselines: &[Run], best: &Run) {
    let year = |r: &Run| -> Vec<(f64, f64)> {
        r.days.iter().zip(&r.period).map(|(d, p)| (EPOCH_YEAR + d / 365.25, *p)).collect()
    };
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Envisat's spin period: the model (with radiation unless said) against the measurements",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(2013.0..2027.0, (100.0..3000.0).log_scale())
        .unwrap();
    chart
        .configure_mesh()
        .x_desc("year")
        .y_desc("spin period (s, log scale)")
        .x_labels(15)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .unwrap();
    let grey = RGBColor(0xbb, 0xbb, 0xbb);
    let range = |f: fn(&Run) -> f64| {
        grid.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let ((t0, t1), (s0, s1)) = (range(|r| r.tilt), range(|r| r.scale));
    let grid_label = format!("the grid: panel tilt {t0}..{t1} deg x tensor {s0}..{s1} of the published");
    for (k, r) in grid.iter().enumerate() {
        let s = chart.draw_series(LineSeries::new(year(r), grey.stroke_width(1))).unwrap();
        if k == 0 {
            s.label(grid_label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], grey.stroke_width(2)));
        }
    }
    let published = grid.iter().find(|r| r.tilt == 4.5 && r.scale == 1.0);
    let dspose = grid.iter().find(|r| r.tilt == 0.0 && r.scale == 1.0);
    let lines: Vec<(Option<&Run>, String, RGBColor, u32)> = vec![
        (
            baselines.iter().find(|r| r.scale == 1.0),
            "no radiation, published tensor".into(),
            RGBColor(0x59, 0x59, 0x59),
            2,
        ),
        (
            baselines.iter().find(|r| r.scale == 0.4),
            "no radiation, tensor x0.4".into(),
            RGBColor(0x59, 0x59, 0x59),
            1,
        ),
        (published, "published: panel at 4.5 deg, tensor x1".into(), RGBColor(0xd5, 0x5e, 0x00), 2),
        (dspose, "panel at 0 (D-SPOSE's fit), tensor x1".into(), RGBColor(0xe6, 0x9f, 0x00), 2),
        (Some(best), format!("nearest both measurements: {}", best.label), RGBColor(0x00, 0x72, 0xb2), 3),
    ];
    for (run, label, colour, width) in lines {
        let Some(run) = run else { continue };
        chart
            .draw_series(LineSeries::new(year(run), colour.stroke_width(width)))
            .unwrap()
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(width)));
    }
    // The measurements.
    let black = BLACK.stroke_width(2);
    let lin_zhao: Vec<(f64, f64)> = (0..=300)
        .map(|k| 2013.0 + 3.0 * k as f64 / 300.0)
        .map(|y| (y, 120.674 * (4.5095e-4 * (y - 2013.0) * 365.25).exp()))
        .collect();
    chart
        .draw_series(DashedLineSeries::new(lin_zhao, 8, 5, black))
        .unwrap()
        .label("Lin and Zhao 2018: 120.674 exp(4.5095e-4 t) s (light curves; drawn 2013-2016)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], black));
    let k0 = (EPOCH_YEAR, PERIOD_2013_S);
    let slope = RATE_2013_MS_DAY / 1000.0 * 365.25;
    chart
        .draw_series([Circle::new(k0, 6, BLACK.filled())])
        .unwrap()
        .label("Kucharski et al. 2014: 134.74 s on 2013-09-25, +36.7 ms/day")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.filled()));
    chart
        .draw_series(LineSeries::new(
            [(k0.0 - 0.3, k0.1 - 0.3 * slope), (k0.0 + 0.3, k0.1 + 0.3 * slope)],
            BLACK.stroke_width(3),
        ))
        .unwrap();
    let sommer = (2017.0 + 73.0 / 365.0, PERIOD_2017_S);
    chart
        .draw_series([TriangleMarker::new(sommer, 9, BLACK.filled())])
        .unwrap()
        .label("Sommer et al. 2017: 226 s in March 2017")
        .legend(|(x, y)| TriangleMarker::new((x + 12, y), 7, BLACK.filled()));
    chart
        .draw_series([Text::new(
            "from 2018: speeding up (Fraunhofer FHR radar)",
            (2018.1, 130.0),
            ("sans-serif", 15),
        )])
        .unwrap();
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .unwrap();
}
