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

/// A PNG's size and RGB pixels (despin writes 8-bit RGB).
fn read_png(path: &Path) -> ((u32, u32), Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader =
        png::Decoder::new(file).read_info().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Rgb, png::BitDepth::Eight));
    let pixels = buf[..info.buffer_size()].chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    ((info.width, info.height), pixels)
}

/// Checks a PNG: decodes, has the size, and enough of it is drawn (not
/// white) to be a figure rather than an empty frame.
fn check_png(path: &Path, size: (u32, u32), min_ink: f64) {
    let (dimensions, pixels) = read_png(path);
    assert_eq!(dimensions, size, "{}", path.display());
    let ink = pixels.iter().filter(|p| **p != [255, 255, 255]).count() as f64 / (size.0 * size.1) as f64;
    assert!(ink > min_ink, "{}: only {:.2}% drawn", path.display(), 100.0 * ink);
    let colours: std::collections::HashSet<[u8; 3]> = pixels.into_iter().collect();
    assert!(colours.len() > 8, "{}: {} colours", path.display(), colours.len());
}

/// The circles of an SVG: (cx, cy, fill), in document order.
fn circles(svg: &str) -> Vec<(f64, f64, String)> {
    let attr = |tag: &str, name: &str| -> String {
        let start =
            tag.find(&format!(" {name}=\"")).unwrap_or_else(|| panic!("no {name} in {tag}")) + name.len() + 3;
        tag[start..].split('"').next().unwrap().to_string()
    };
    svg.split("<circle")
        .skip(1)
        .map(|t| t.split('>').next().unwrap())
        .map(|t| (attr(t, "cx").parse().unwrap(), attr(t, "cy").parse().unwrap(), attr(t, "fill")))
        .collect()
}

/// The regime colours of the figures (src/figures/style.rs), as SVG fills (all
/// but chaos, whose grey the text shares).
const COLOURS: [(&str, &str, [u8; 3]); 6] = [
    ("gravitational_stabilization", "#009E73", [0x00, 0x9e, 0x73]),
    ("magnetic_rotation", "#0072B2", [0x00, 0x72, 0xb2]),
    ("magnetic_tumbling", "#CC79A7", [0xcc, 0x79, 0xa7]),
    ("eddy_current_rotation", "#D55E00", [0xd5, 0x5e, 0x00]),
    ("resonance_19_10", "#E69F00", [0xe6, 0x9f, 0x00]),
    ("decelerating", "#56B4E9", [0x56, 0xb4, 0xe9]),
];

/// Checks that the regimes figure draws regimes.arrow: one point per group
/// and regime that some run of the group reached, at its probability (the
/// x axis linear in it, to a pixel; none for a regime no run reached),
/// the groups top to bottom in the table's order, then one legend entry
/// per regime; and that the PNG has the colours of the regimes drawn and
/// not of the others.
fn check_regimes_figure(dir: &Path) {
    let file = std::fs::File::open(dir.join("regimes.arrow")).unwrap();
    let batch = arrow::ipc::reader::FileReader::try_new(file, None).unwrap().next().unwrap().unwrap();
    fn column<T: Clone + 'static>(batch: &arrow::array::RecordBatch, name: &str) -> T {
        batch.column_by_name(name).unwrap().as_any().downcast_ref::<T>().unwrap().clone()
    }
    let regime: arrow::array::StringArray = column(&batch, "regime");
    let runs: arrow::array::UInt64Array = column(&batch, "runs");
    let count: arrow::array::UInt64Array = column(&batch, "count");
    let p: arrow::array::Float64Array = column(&batch, "probability");
    let svg = std::fs::read_to_string(dir.join("figures/regimes.svg")).unwrap();
    let all = circles(&svg);
    let colours_in_png: std::collections::HashSet<[u8; 3]> =
        read_png(&dir.join("figures/regimes.png")).1.into_iter().collect();
    let mut fit = Vec::new();
    for (name, fill, rgb) in COLOURS {
        let present = (0..batch.num_rows()).any(|i| regime.value(i) == name && count.value(i) > 0);
        let drawn: Vec<&(f64, f64, String)> = all.iter().filter(|c| c.2 == fill).collect();
        assert_eq!(colours_in_png.contains(&rgb), present, "{name}: colour in the PNG");
        if !present {
            assert!(drawn.is_empty(), "{name} is drawn but no run is in it");
            continue;
        }
        // A point for every group that some run of it reached (the others
        // show only their upper bound, muted), and a legend entry.
        let expected: Vec<f64> = (0..batch.num_rows())
            .filter(|&i| regime.value(i) == name && runs.value(i) > 0 && count.value(i) > 0)
            .map(|i| p.value(i))
            .collect();
        assert_eq!(drawn.len(), expected.len() + 1, "{name}: a point per group reached and a legend entry");
        for pair in drawn[..expected.len()].windows(2) {
            assert!(pair[0].1 < pair[1].1, "{name}: groups top to bottom in the table's order");
        }
        fit.extend(drawn.iter().zip(&expected).map(|(c, p)| (*p, c.0)));
    }
    // A regime some run reached, in a group where none did: its upper bound
    // alone, muted (one grey line each), never a coloured bar.
    let present = |name: &str| (0..batch.num_rows()).any(|i| regime.value(i) == name && count.value(i) > 0);
    let muted = (0..batch.num_rows())
        .filter(|&i| {
            regime.value(i) != "all" && present(regime.value(i)) && runs.value(i) > 0 && count.value(i) == 0
        })
        .count();
    assert!(muted > 0, "the case has regimes that some groups never reach");
    assert_eq!(svg.matches("stroke=\"#BBBBBB\"").count(), muted, "the muted upper bounds");
    // cx = a + b p through the points.
    let n = fit.len() as f64;
    let (mp, mx) = (fit.iter().map(|f| f.0).sum::<f64>() / n, fit.iter().map(|f| f.1).sum::<f64>() / n);
    let b = fit.iter().map(|f| (f.0 - mp) * (f.1 - mx)).sum::<f64>()
        / fit.iter().map(|f| (f.0 - mp).powi(2)).sum::<f64>();
    let a = mx - b * mp;
    assert!(b > 1000.0, "the probability axis spans the figure: {b} px");
    for (prob, cx) in &fit {
        assert!(
            (a + b * prob - cx).abs() <= 1.0,
            "a point at {cx} px for probability {prob} (axis {a} + {b} p)"
        );
    }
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
    check_regimes_figure(&dir.join("out"));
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
        &["deceleration time (days)", "years", "eddy only", "magnetic lock", "all runs"],
    );
    check_png(&figures.join("final_omega.png"), (1200, 500), 0.01);
    check_svg(
        &figures.join("final_omega.svg"),
        &["\u{3c9}/\u{3c9}\u{2080} (log scale)", "eddy only", "magnetic lock"],
    );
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
            "\u{3c9}/\u{3c9}\u{2080} (log scale)",
            "\u{3c1} (deg)",
            "\u{3b4}m (deg)",
            "t (days)",
            "1.9: resonance_19_10",
            "end of the deceleration stage",
        ],
    );
    // And plot again from the files alone, into another directory.
    ok(&despin(&["plot", "run1.arrow", "-o", "again", "--format", "svg"], &dir));
    assert!(dir.join("again/run1.svg").is_file() && !dir.join("again/run1.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two campaigns' regimes over time in one figure: the first with its band
/// and filled points, the second dashed with open points, each labelled by
/// its directory; refused unless both are campaign directories.
#[test]
fn two_campaigns_are_drawn_against_each_other() {
    let dir = temp_dir("plot-against");
    std::fs::write(dir.join("known.toml"), KNOWN).unwrap();
    ok(&despin(&["run", "known.toml", "-o", "whole"], &dir));
    // The other campaign: the first cell alone (the runs of shard 1/2,
    // which plot refuses: a shard's figures would describe a part).
    let (first_cell, _) = KNOWN.split_once("[[cells]]\nlabel = \"magnetic lock\"").unwrap();
    std::fs::write(dir.join("half.toml"), first_cell).unwrap();
    ok(&despin(&["run", "half.toml", "-o", "half"], &dir));
    ok(&despin(&["plot", "whole", "--against", "half", "-o", "figs"], &dir));
    check_png(&dir.join("figs/regimes_against.png"), (1200, 700), 0.01);
    let svg_path = dir.join("figs/regimes_against.svg");
    check_svg(
        &svg_path,
        &["whole (solid) against half (dashed)", "magnetic_rotation, whole", "chaos, half", "t (years)"],
    );
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let points = circles(&svg);
    let filled = points.iter().filter(|(_, _, fill)| fill.starts_with('#')).count();
    let open = points.iter().filter(|(_, _, fill)| fill == "none").count();
    assert!(filled > 0 && open > 0, "{filled} filled and {open} open points");
    // The campaign's own figures are not written by --against.
    assert!(!dir.join("whole/figures").exists());
    let out = despin(&["plot", "whole", "--against", "nowhere"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--against: nowhere is not a campaign directory"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A map over a design of cells: the cell and a run's own inputs
/// (`moment_x`) are axes as factor columns are, and the cells land where
/// their runs' regimes are known.
#[test]
fn a_map_is_drawn_over_the_cells_and_the_runs_own_inputs() {
    let dir = temp_dir("plot-map-cells");
    std::fs::write(dir.join("known.toml"), KNOWN).unwrap();
    ok(&despin(&["run", "known.toml", "-o", "whole"], &dir));
    ok(&despin(&["plot", "whole", "--map", "cell,moment_x"], &dir));
    check_png(&dir.join("whole/figures/regime_map.png"), (1500, 50 + 420 + 36), 0.01);
    let (map, _) = common::read_table(&dir.join("whole/regime_map.arrow"));
    let (x, y) = (common::reals(&map, "x"), common::reals(&map, "y"));
    let (regime, probability) = (common::strings(&map, "regime"), common::reals(&map, "probability"));
    let p = |cell: f64, moment: f64, r: &str| {
        let row = (0..map.num_rows())
            .find(|&i| x[i] == Some(cell) && y[i] == Some(moment) && regime[i] == r)
            .unwrap_or_else(|| {
                panic!("no row for cell {cell}, moment {moment}, {r}: {x:?} {y:?} {regime:?}")
            });
        probability[row]
    };
    // Cell 0 (eddy braking alone) settles at 9:5, cell 1 (its moment of
    // 0.05 A m^2 along x) locks to the field; the other two cells hold no run.
    assert_eq!(p(0.0, 0.0, "eddy_current_rotation"), Some(1.0));
    assert_eq!(p(1.0, 0.05, "magnetic_rotation"), Some(1.0));
    assert_eq!(p(0.0, 0.05, "eddy_current_rotation"), None);
    assert_eq!(p(1.0, 0.0, "magnetic_rotation"), None);
    // A column that is neither is named, with what there is.
    let out = despin(&["plot", "whole", "--map", "cell,moment_w"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        message.contains("no factor column moment_w")
            && message.contains("this campaign has no factor columns")
            && message.contains("every run's own inputs: cell, altitude_km"),
        "{message}"
    );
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

#[test]
fn the_deceleration_figure_labels_every_group_even_when_there_are_many() {
    // 16 cells and the aggregate: 0.6.0 dropped the legend past 12 curves.
    let dir = temp_dir("plot-many-groups");
    let cells: String = (1..=16).map(|k| format!("[[cells]]\nlabel = \"cell{k:02}\"\n")).collect();
    let text = format!(
        "name = \"many\"\nseed = 1\nhorizon_years = 0.01\n{}[initial]\nomega_deg_s = 2.0\n\
         direction = {{ rho_deg = 30, sigma_deg = 120 }}\n{cells}",
        common::TYPICAL
    );
    std::fs::write(dir.join("many.toml"), text).unwrap();
    ok(&despin(&["run", "many.toml", "-o", "out", "--plots"], &dir));
    let labels: Vec<String> = (1..=16).map(|k| format!("cell{k:02}")).collect();
    let mut wanted: Vec<&str> = labels.iter().map(String::as_str).collect();
    wanted.push("all runs");
    check_svg(&dir.join("out/figures/deceleration.svg"), &wanted);
}

/// final_omega.png draws each group's runs as a row (0.7.0 put every run
/// on one axis of run indices, with no groups): a point per settled run at
/// its final omega on a log axis, the rows in the table's order with each
/// group's runs in its own band, the group named at its row.
#[test]
fn the_final_omega_figure_shows_each_group_as_a_row() {
    let dir = temp_dir("plot-final-omega");
    // Each cell its own spin, so that the rows spread across the axis.
    let cells: String = [("none", 0.5), ("x", 1.0), ("z", 2.0)]
        .iter()
        .map(|(d, omega)| {
            let m = if *d == "none" { 0 } else { 20 };
            let axis = if *d == "none" { "x" } else { d };
            format!(
                "[[cells]]\nlabel = \"m {d}\"\nbody.residual_moment.magnitude_a_m2 = {m}\n\
                 body.residual_moment.direction = \"{axis}\"\ninitial.omega_deg_s = {omega}\n"
            )
        })
        .collect();
    let text = format!(
        "name = \"rows\"\nseed = 2\nhorizon_years = 0.01\n{}[analysis]\nwindow_years = 0.002\n\
         [initial]\nomega_deg_s = 2.0\ndirection = {{ fibonacci = 5 }}\n{cells}",
        common::TYPICAL
    );
    std::fs::write(dir.join("rows.toml"), text).unwrap();
    ok(&despin(&["run", "rows.toml", "-o", "out", "--plots"], &dir));
    let svg = std::fs::read_to_string(dir.join("out/figures/final_omega.svg")).unwrap();
    for name in ["m none", "m x", "m z"] {
        assert!(svg.lines().any(|l| l.trim() == name), "no row label {name}");
    }
    assert!(!svg.lines().any(|l| l.trim() == "run"), "the axis of run indices is gone");
    let (rows, _) = analysis::runs::read_runs(&dir.join("out/runs.arrow")).unwrap();
    let settled: Vec<&analysis::runs::RunRow> =
        rows.iter().filter(|r| r.final_omega_mean.is_some_and(|w| w > 0.0)).collect();
    assert_eq!(settled.len(), 15);
    // The runs' points (radius 3; the key's are 4): one per settled run.
    let points: Vec<(f64, f64)> = svg
        .split("<circle")
        .skip(1)
        .filter(|t| t.contains(" r=\"3\""))
        .map(|t| {
            let get = |name: &str| -> f64 {
                let at = t.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                t[at..].split('"').next().unwrap().parse().unwrap()
            };
            (get("cx"), get("cy"))
        })
        .collect();
    assert_eq!(points.len(), settled.len());
    // Rows: top to bottom in the runs' group order, five points each, every
    // band clear of the next.
    let mut ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    ys.sort_by(f64::total_cmp);
    let bands: Vec<&[f64]> = ys.chunks(5).collect();
    for pair in bands.windows(2) {
        assert!(pair[0][4] < pair[1][0], "rows overlap: {ys:?}");
    }
    // Across: log omega, to a pixel (cx = a + b ln omega through the points,
    // matched by rank).
    let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    let mut ln: Vec<f64> = settled.iter().map(|r| r.final_omega_mean.unwrap().ln()).collect();
    ln.sort_by(f64::total_cmp);
    let n = ln.len() as f64;
    let (ml, mx) = (ln.iter().sum::<f64>() / n, xs.iter().sum::<f64>() / n);
    let b = ln.iter().zip(&xs).map(|(l, x)| (l - ml) * (x - mx)).sum::<f64>()
        / ln.iter().map(|l| (l - ml).powi(2)).sum::<f64>();
    for (l, x) in ln.iter().zip(&xs) {
        assert!((mx + b * (l - ml) - x).abs() <= 1.5, "a point at {x} px for ln omega {l}");
    }
    assert!(b > 100.0, "the axis is logarithmic in omega and spans the figure: {b} px per e-fold");
}

/// A run's figure draws omega and the angles as per-orbit envelopes when it
/// has the per-orbit statistics (a band and a mean line each: 0.7.0 drew
/// daily samples, which alias into clouds), puts years on top of a long
/// run, keeps sigma's samples to at most 4000 points, and without the
/// statistics draws the samples as before.
#[test]
fn a_runs_figure_draws_per_orbit_envelopes() {
    let dir = temp_dir("plot-envelopes");
    let text = format!(
        "name = \"env\"\nseed = 4\nhorizon_years = 1\nsample_interval_days = 0.05\n{}\
         [initial]\nomega_deg_s = 2.0\ndirection = {{ rho_deg = 30, sigma_deg = 120 }}\n",
        common::TYPICAL
    );
    std::fs::write(dir.join("env.toml"), text).unwrap();
    ok(&despin(&["simulate", "env.toml", "-o", "run.arrow", "--orbits", "orbits.arrow", "--plots"], &dir));
    let svg = std::fs::read_to_string(dir.join("run.svg")).unwrap();
    // omega, rho, delta_m and theta: a band each; sigma: samples.
    assert_eq!(svg.matches("<polygon").count(), 4, "one band per enveloped panel");
    let circles = svg.matches("<circle").count();
    assert!(circles > 3000 && circles <= 4000, "sigma's samples, thinned to at most 4000: {circles}");
    assert!(svg.contains("per orbit: the mean (line)"), "the caption says what is drawn");
    assert!(svg.lines().any(|l| l.trim() == "years"), "a years axis on a year-long run");
    assert!(svg.len() < 1_000_000, "{} bytes", svg.len());
    // The same from the files, and from the per-orbit file alone.
    ok(&despin(&["plot", "run.arrow", "--orbits", "orbits.arrow", "-o", "again", "--format", "svg"], &dir));
    assert_eq!(std::fs::read_to_string(dir.join("again/run.svg")).unwrap(), svg);
    ok(&despin(&["plot", "orbits.arrow", "-o", "alone", "--format", "svg"], &dir));
    let alone = std::fs::read_to_string(dir.join("alone/orbits.svg")).unwrap();
    assert_eq!(alone.matches("<polygon").count(), 4, "the per-orbit file alone: its four envelopes");
    assert_eq!(alone.matches("<circle").count(), 0, "no samples to draw");
    // Without the statistics: the samples, no bands.
    ok(&despin(&["plot", "run.arrow", "-o", "samples", "--format", "svg"], &dir));
    let samples = std::fs::read_to_string(dir.join("samples/run.svg")).unwrap();
    assert_eq!(samples.matches("<polygon").count(), 0);
    assert!(samples.matches("<circle").count() > 3 * 3000, "rho, delta_m, theta and sigma as samples");
    // --orbits with a campaign is refused, by its name.
    let out = despin(&["plot", ".", "--orbits", "orbits.arrow"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--orbits goes with a trajectory file"));
}

/// `plot TRAJECTORY --orbits FILE` refuses the per-orbit statistics of
/// another run, or of another scenario's run, by their provenance: they
/// were drawn over the trajectory as if they were its own.
#[test]
fn a_runs_figure_refuses_another_runs_orbits() {
    let dir = temp_dir("plot-other-orbits");
    let text = |seed: u32| {
        format!(
            "name = \"pair\"\nseed = {seed}\nhorizon_years = 0.01\nsample_interval_days = 0.05\n{}\
             [sampling]\ndesign = \"monte-carlo\"\nruns = 2\n\
             [initial]\nomega_deg_s = 2.0\ndirection = \"isotropic\"\n",
            common::TYPICAL
        )
    };
    std::fs::write(dir.join("pair.toml"), text(4)).unwrap();
    std::fs::write(dir.join("other.toml"), text(5)).unwrap();
    for (scenario, run, stem) in
        [("pair.toml", "0", "a0"), ("pair.toml", "1", "a1"), ("other.toml", "0", "b0")]
    {
        let orbits = format!("{stem}-orbits.arrow");
        ok(&despin(&["simulate", scenario, "--run", run, "-o", stem, "--orbits", &orbits], &dir));
    }
    ok(&despin(&["plot", "a0.arrow", "--orbits", "a0-orbits.arrow", "-o", "same", "--format", "svg"], &dir));
    assert!(dir.join("same/a0.svg").is_file());
    for (orbits, of) in
        [("a1-orbits.arrow", "are of run 1 of pair, "), ("b0-orbits.arrow", "another scenario's text")]
    {
        let out = despin(&["plot", "a0.arrow", "--orbits", orbits, "-o", "mixed", "--format", "svg"], &dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(of) && err.contains("the trajectory is of run 0 of pair"), "{err}");
        assert!(!dir.join("mixed/a0.svg").exists(), "nothing drawn");
    }
}
