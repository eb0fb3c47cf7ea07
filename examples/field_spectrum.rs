//! The spectrum of the field's direction in the orbit frame along a year of
//! paper-sso's orbit (770 km, 98.3 deg, from 2013-06-01), under the paper's
//! aligned dipole and under IGRF-14 of degrees 1, 2, 4 and 13: what the
//! locks (magnetic rotation, the 9:5 resonance) feed on, and what the
//! field's non-dipole part does to it. Prints, for each field, the share of
//! the direction's variance within 0.01 cycles per orbit of the dipole's
//! line at 2 cycles per orbit and the share that lies away from every line
//! of the dipole (even multiples of the orbit rate), and draws docs/figures/field_spectrum.png (or the path
//! given):
//!
//!     cargo run --release --example field_spectrum [-- OUT.png]
//!
//! The field is the engine's own: `engine::field::dipole_field` for the
//! dipole, `IgrfField::sample` (the exact evaluation) for IGRF-14, at the
//! orbit positions of `engine::Orbit::at`; its direction is taken in the
//! semi-orbital frame of docs/model.md (the node N, P = h x N, the orbit
//! normal h: it turns with the node, not with the satellite), sampled 32
//! times an orbit, and the amplitude spectrum is the discrete Fourier
//! transform of its three components under a Hann window, summed in power,
//! on a grid of 0.002 cycles per orbit (a year is about 5,250 orbits).

use engine::field::igrf::IgrfField;
use engine::time::Epoch;
use engine::{Orbit, OrbitElements};
use plotters::prelude::*;

/// The fields compared, by name.
const FIELDS: [(&str, usize); 5] = [
    ("the paper's dipole", 0),
    ("IGRF-14 degree 1", 1),
    ("IGRF-14 degree 2", 2),
    ("IGRF-14 degree 4", 4),
    ("IGRF-14 degree 13", 13),
];

/// Highest frequency shown, cycles per orbit, and the grid's step.
const F_MAX: f64 = 6.0;
const DF: f64 = 0.002;

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "docs/figures/field_spectrum.png".into());
    let epoch = Epoch::parse("2013-06-01T00:00:00Z").expect("a valid epoch");
    let elements = OrbitElements {
        altitude_km: 770.0,
        inclination_deg: 98.3,
        raan0_deg: 0.0,
        u0_deg: 0.0,
        epoch: Some("2013-06-01T00:00:00Z".into()),
    };
    let orbit = Orbit::new(&elements);
    let period = orbit.draconic_period();
    let per_orbit = 32;
    let n = (365.25 * 86_400.0 / period * per_orbit as f64) as usize;
    let dt = period / per_orbit as f64;
    let frequencies: Vec<f64> = (0..=(F_MAX / DF) as usize).map(|k| k as f64 * DF).collect();
    let mut spectra = Vec::new();
    println!("the field's direction in the orbit frame, a year of paper-sso's orbit from 2013-06-01:");
    println!(
        "  {:<20} {:>28} {:>36}",
        "field", "share within 0.01 of 2/orbit", "share away from the dipole's lines"
    );
    for (name, degree) in FIELDS {
        let igrf = (degree > 0).then(|| IgrfField::new(&epoch, degree).expect("IGRF-14 at 2013"));
        // The unit field in (N, P, h), sample by sample.
        let series: Vec<[f64; 3]> = (0..n)
            .map(|j| {
                let t = j as f64 * dt;
                let s = orbit.at(t);
                let b = match &igrf {
                    Some(f) => {
                        let p = [s.position.x, s.position.y, s.position.z];
                        let v = [s.velocity.x, s.velocity.y, s.velocity.z];
                        nalgebra::Vector3::from(f.sample(t, p, v, false).0)
                    }
                    None => {
                        let k = nalgebra::Vector3::new(0.0, 0.0, -1.0);
                        engine::field::dipole_field(&k, &s.position)
                    }
                };
                let b = b.normalize();
                [b.dot(&s.node), b.dot(&s.along), b.dot(&s.normal)]
            })
            .collect();
        let spectrum = amplitude(&series, &frequencies, per_orbit as f64);
        let power = |keep: &dyn Fn(f64) -> bool| -> f64 {
            frequencies
                .iter()
                .zip(&spectrum)
                .filter(|(f, _)| keep(**f) && **f > 0.0)
                .map(|(_, a)| a * a)
                .sum()
        };
        let total = power(&|_| true);
        let line = power(&|f| (f - 2.0).abs() <= 0.01) / total;
        // The dipole's lines: even multiples of the orbit rate (in the
        // semi-orbital frame its direction turns twice an orbit).
        let away = power(&|f| (f / 2.0 - (f / 2.0).round()).abs() > 0.005) / total;
        println!("  {name:<20} {line:>28.3} {away:>36.3}");
        spectra.push((name, spectrum));
    }
    draw(&out, &frequencies, &spectra).expect("the figure");
    println!("wrote {out}");
}

/// The amplitude (|DFT| / n, Hann-windowed) of the three components'
/// series, summed in power, at each frequency (cycles per orbit; `per_orbit` samples an
/// orbit), by rotating phasors (one complex product per sample).
fn amplitude(series: &[[f64; 3]], frequencies: &[f64], per_orbit: f64) -> Vec<f64> {
    let n = series.len() as f64;
    // The mean of each component, removed so that the line at 0 does not
    // leak into its neighbours.
    let mean: Vec<f64> = (0..3).map(|c| series.iter().map(|s| s[c]).sum::<f64>() / n).collect();
    // A Hann window, against the leakage of the strong lines between the
    // grid's frequencies (its mean is 1/2: the amplitudes are doubled back).
    let window: Vec<f64> =
        (0..series.len()).map(|j| 1.0 - (std::f64::consts::TAU * j as f64 / n).cos()).collect();
    frequencies
        .iter()
        .map(|f| {
            let w = std::f64::consts::TAU * f / per_orbit;
            let (step_s, step_c) = w.sin_cos();
            let (mut c, mut s) = (1.0f64, 0.0f64);
            let mut sums = [(0.0f64, 0.0f64); 3];
            for (j, x) in series.iter().enumerate() {
                for k in 0..3 {
                    let y = (x[k] - mean[k]) * window[j];
                    sums[k].0 += y * c;
                    sums[k].1 -= y * s;
                }
                (c, s) = (c * step_c - s * step_s, s * step_c + c * step_s);
                // Renormalise now and then against the phasor's drift.
                if j % 4096 == 4095 {
                    let r = (c * c + s * s).sqrt();
                    (c, s) = (c / r, s / r);
                }
            }
            sums.iter().map(|(re, im)| (re * re + im * im) / (n * n)).sum::<f64>().sqrt()
        })
        .collect()
}

/// One panel per field: log10 of the amplitude against the frequency, the
/// dipole's line at 2 cycles per orbit marked.
fn draw(
    out: &str,
    frequencies: &[f64],
    spectra: &[(&str, Vec<f64>)],
) -> Result<(), Box<dyn std::error::Error>> {
    static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| "the bundled font")?;
    let size = (1200u32, 220 * spectra.len() as u32 + 60);
    let mut rgb = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, body) = root.split_vertically(40);
        title.titled(
        "The field's direction in the orbit frame: amplitude spectrum over a year (770 km, 98.3 deg, 2013-06-01)",
        ("sans-serif", 20),
    )?;
        for ((name, spectrum), panel) in spectra.iter().zip(body.split_evenly((spectra.len(), 1))) {
            let mut chart = ChartBuilder::on(&panel)
                .caption(*name, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..F_MAX, -7.0..0.0)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .x_desc("frequency (cycles per orbit)")
                .y_desc("log10 amplitude")
                .label_style(("sans-serif", 12))
                .draw()?;
            chart.draw_series(std::iter::once(PathElement::new(
                [(2.0, -7.0), (2.0, 0.0)],
                RGBColor(0xd5, 0x5e, 0x00).mix(0.5).stroke_width(1),
            )))?;
            chart.draw_series(LineSeries::new(
                frequencies.iter().zip(spectrum).map(|(f, a)| (*f, a.max(1e-7).log10())),
                RGBColor(0x00, 0x72, 0xb2).stroke_width(1),
            ))?;
        }
        root.present()?;
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&rgb)?;
    writer.finish()?;
    std::fs::write(out, bytes)?;
    Ok(())
}
