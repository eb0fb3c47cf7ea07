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
//!   their intervals, one panel per output;
//! - two campaigns (`DIR --against OTHER`): the shares of each regime over
//!   time of both in one figure (the first solid, the second dashed);
//! - a regime map (`--map X,Y`): each regime's probability over a grid of
//!   two factors, and the likeliest regime per cell (with regime_map.arrow).
//!
//! Every figure is drawn in memory and written through the one atomic
//! writer (`analysis::io::write_file`).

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
            let path = crate::simulate::added_extension(stem, ext);
            let mut bytes: Vec<u8> = Vec::new();
            let result: DrawResult = if *ext == "png" {
                // Drawn into memory and encoded there, so that the file goes
                // through the one atomic writer.
                let mut rgb = vec![0u8; ($size.0 * $size.1 * 3) as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut rgb, $size).into_drawing_area();
                    root.fill(&WHITE).map_err(err).and_then(|_| $draw(&root, $($arg),*)).and_then(|_| root.present().map_err(err))
                }
                .and_then(|_| crate::figures::png::png_bytes(rgb, $size).map(|png| bytes = png))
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

mod campaign;
mod map;
mod png;
mod population;
mod run;
mod sensitivity;
mod style;

use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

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

pub use campaign::{plot_against, plot_campaign};
pub use map::plot_map;
pub use run::{Trajectory, plot_run};
