//! Figures rendered from small real results: a simulated run, a campaign,
//! a sensitivity study; the files checked (valid PNG of the expected size
//! and not blank, SVG with the expected text).

mod common;

use std::path::Path;

use common::{despin, temp_dir};

const KNOWN: &str = include_str!("fixtures/known_regimes.toml");

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// Checks a PNG: decodes, has the size, and enough of it is drawn (not
/// white) to be a figure rather than an empty frame.
fn check_png(path: &Path, size: (u32, u32), min_ink: f64) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    assert_eq!(img.dimensions(), size, "{}", path.display());
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count() as f64 / (size.0 * size.1) as f64;
    assert!(ink > min_ink, "{}: only {:.2}% drawn", path.display(), 100.0 * ink);
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 8, "{}: {} colours", path.display(), colours.len());
}

fn check_svg(path: &Path, texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(svg.trim_start().starts_with("<svg"), "{}", path.display());
    assert!(svg.trim_end().ends_with("</svg>"), "{}", path.display());
    for t in texts {
        assert!(svg.contains(t), "{}: no {t:?}", path.display());
    }
}

#[test]
fn a_run_and_its_campaign_are_drawn() {
    let dir = temp_dir("plot-campaign");
    std::fs::write(dir.join("known.toml"), KNOWN).unwrap();
    ok(&despin(&["run", "known.toml", "-o", "out", "--plots"], &dir));
    let figures = dir.join("out/figures");
    check_png(&figures.join("regimes.png"), (1400, 600), 0.01);
    check_svg(
        &figures.join("regimes.svg"),
        &["eddy_current_rotation", "magnetic_rotation", "probability", "all"],
    );
    check_png(&figures.join("regimes_over_time.png"), (1200, 700), 0.01);
    check_svg(
        &figures.join("regimes_over_time.svg"),
        &["share of runs", "t (years)", "chaos", "magnetic_rotation"],
    );
    check_png(&figures.join("deceleration.png"), (1200, 700), 0.01);
    check_svg(
        &figures.join("deceleration.svg"),
        &["deceleration time (years)", "eddy only", "magnetic lock"],
    );
    check_png(&figures.join("final_omega.png"), (1200, 650), 0.01);
    check_svg(&figures.join("final_omega.svg"), &["omega/omega_0", "run"]);
    // No sensitivity study, no sensitivity figure; no temporary files left.
    assert!(!figures.join("sensitivity.png").exists());
    let names: Vec<String> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 8, "{names:?}");

    // One run's trajectory, with its regime and deceleration in the title.
    ok(&despin(&["simulate", "known.toml", "--run", "1", "-o", "run1.arrow", "--plots"], &dir));
    check_png(&dir.join("run1.png"), (1200, 1300), 0.03);
    check_svg(
        &dir.join("run1.svg"),
        &[
            "magnetic_rotation",
            "deceleration ended at",
            "omega/omega_0",
            "rho (deg)",
            "delta_m (deg)",
            "t (days)",
        ],
    );
    // And plot again from the files alone, into another directory.
    ok(&despin(&["plot", "run1.arrow", "-o", "again", "--format", "svg"], &dir));
    assert!(dir.join("again/run1.svg").is_file() && !dir.join("again/run1.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plot_refuses_what_it_cannot_draw() {
    let dir = temp_dir("plot-bad");
    let out = despin(&["plot", "missing.arrow"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.arrow: no such file or directory"));
    std::fs::write(dir.join("not-arrow.arrow"), "hello").unwrap();
    let out = despin(&["plot", "not-arrow.arrow"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not-arrow.arrow"));
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let out = despin(&["plot", "empty"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no runs.arrow"));
    std::fs::remove_dir_all(&dir).unwrap();
}
