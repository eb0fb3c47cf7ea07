//! End to end: runs built to land in known regimes, classified by `despin
//! run`; the aggregate files read back; `despin analyze` reproducing them.

mod common;

use analysis::regimes::Regime;
use analysis::runs::read_runs;
use analysis::stats::{Z95, wilson_interval};
use common::{counts, despin, read_table, reals, strings, temp_dir};
use engine::constants::{DIPOLE_CONSTANT, SECONDS_PER_DAY};
use engine::{Orbit, OrbitElements};

const KNOWN: &str = include_str!("fixtures/known_regimes.toml");

fn run_known(name: &str) -> common::TempDir {
    let dir = temp_dir(name);
    std::fs::write(dir.join("known.toml"), KNOWN).unwrap();
    let out = despin(&["run", "known.toml", "-o", "out", "--threads", "2"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir
}

#[test]
fn runs_built_for_known_regimes_are_classified_and_dated() {
    let dir = run_known("known");
    let (rows, _) = read_runs(&dir.join("out/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 2);
    let (eddy, magnetic) = (&rows[0], &rows[1]);
    assert_eq!((eddy.group.as_str(), magnetic.group.as_str()), ("eddy only", "magnetic lock"));

    // Pure eddy braking about the normal of a polar orbit: 9:5.
    let orbit = Orbit::new(&OrbitElements { inclination_deg: 90.0, ..OrbitElements::default() });
    let nine_fifths = 1.8 * orbit.draconic_rate / orbit.mean_motion;
    assert_eq!(eddy.regime, Some(Regime::EddyCurrentRotation));
    let w = eddy.final_omega_mean.unwrap();
    assert!((w - nine_fifths).abs() < 2e-3, "settled at {w}, 9:5 is {nine_fifths}");
    assert!(eddy.final_omega_std.unwrap() < 1e-3);
    // Its braking is analytic: omega - 9/5 u' decays at F <|B|^2> / J_z
    // (the field of a polar orbit lies in its plane, across the spin, with
    // orbit mean 2.5 B0^2), so omega/omega_0 crosses 3 at a known time.
    let b0 = DIPOLE_CONSTANT / orbit.radius_m.powi(3);
    let rate = 62.5e3 * 2.5 * b0 * b0 / 4.07;
    let start = 0.6f64.to_radians() / orbit.mean_motion;
    let crossing = ((start - nine_fifths) / (3.0 - nine_fifths)).ln() / rate / SECONDS_PER_DAY;
    let period = 2.0 * std::f64::consts::PI / orbit.draconic_rate / SECONDS_PER_DAY;
    let d = eddy.deceleration_days.unwrap();
    assert!((d - crossing).abs() < 1.5 * period, "deceleration ended at {d} days, analytic {crossing}");
    // ln(omega) falls at rate * (1 - (9/5 u')/omega), between 0.4 and 0.83
    // of the rate over the stage, so the fitted e-folding lies between.
    let tau = eddy.deceleration_efold_days.unwrap() * SECONDS_PER_DAY * rate;
    assert!(tau > 1.0 / 0.83 && tau < 1.0 / 0.4, "e-folding time * rate = {tau}");
    // Settled a few days after braking; the windows say so in order.
    let set = eddy.final_regime_days.unwrap();
    assert!(set > d && set < 10.0, "settled at {set} days");
    assert_eq!(eddy.regime_windows.last(), Some(&Regime::EddyCurrentRotation));
    assert_eq!(eddy.regime_windows.len(), 7, "{:?}", eddy.regime_windows);
    // Every window after the braking has a regime; those ending before the
    // settling time are not yet 9:5.
    let window = 0.005 * engine::constants::DAYS_PER_YEAR;
    for (k, r) in eddy.regime_windows.iter().enumerate() {
        if ((k + 1) as f64) * window < set {
            assert_ne!(*r, Regime::EddyCurrentRotation, "window {k}: {:?}", eddy.regime_windows);
        }
    }

    // A residual moment across the spin axis follows the field: 2 omega_0.
    assert_eq!(magnetic.regime, Some(Regime::MagneticRotation));
    let w = magnetic.final_omega_mean.unwrap();
    let two = 2.0 * orbit.draconic_rate / orbit.mean_motion;
    assert!((w - two).abs() < 2e-3, "settled at {w}, 2 u' is {two}");
    // m follows the field: delta_m stays well below 90 deg.
    assert!(magnetic.final_delta_m_mean_deg.unwrap() < 30.0, "{magnetic:?}");
    // No moment, no delta_m.
    assert_eq!(eddy.final_delta_m_mean_deg, None);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_aggregate_files_hold_what_the_runs_say() {
    let dir = run_known("aggregates");
    let out = dir.join("out");
    let (regimes, meta) = read_table(&out.join("regimes.arrow"));
    assert_eq!(meta["despin.seed"], "7");
    assert_eq!(meta["despin.scenario"], KNOWN);
    // A row for every regime name in every group, and the group all.
    let names = strings(&regimes, "regime");
    assert_eq!(regimes.num_rows(), 3 * 7);
    let groups = strings(&regimes, "group");
    assert_eq!(
        (groups[0].as_str(), groups[7].as_str(), groups[14].as_str()),
        ("eddy only", "magnetic lock", "all")
    );
    let (count, runs) = (counts(&regimes, "count"), counts(&regimes, "runs"));
    let (p, lo, hi) = (reals(&regimes, "probability"), reals(&regimes, "ci_low"), reals(&regimes, "ci_high"));
    for i in 0..regimes.num_rows() {
        let expected = match (groups[i].as_str(), names[i].as_str()) {
            ("eddy only", "eddy_current_rotation") | ("magnetic lock", "magnetic_rotation") => 1,
            ("all", "eddy_current_rotation" | "magnetic_rotation") => 1,
            _ => 0,
        };
        assert_eq!(count[i], expected, "{} {}", groups[i], names[i]);
        assert_eq!(runs[i], if groups[i] == "all" { 2 } else { 1 });
        assert_eq!(p[i], Some(count[i] as f64 / runs[i] as f64));
        let (l, h) = wilson_interval(count[i], runs[i], Z95);
        assert_eq!((lo[i], hi[i]), (Some(l), Some(h)));
    }
    // Over time: the reported times 0.01 and 0.02 years and the horizon.
    let (over, _) = read_table(&out.join("regimes_over_time.arrow"));
    let t = reals(&over, "t_years");
    assert_eq!(over.num_rows(), 3 * 3 * 7);
    assert_eq!((t[0], t[7], t[14]), (Some(0.01), Some(0.02), Some(0.033)));
    let (g, r, c) = (strings(&over, "group"), strings(&over, "regime"), counts(&over, "count"));
    let at = |group: &str, t_years: f64, regime: &str| {
        (0..over.num_rows())
            .find(|&i| g[i] == group && t[i] == Some(t_years) && r[i] == regime)
            .map(|i| c[i])
            .unwrap()
    };
    assert_eq!(at("magnetic lock", 0.02, "magnetic_rotation"), 1);
    assert_eq!(at("all", 0.033, "eddy_current_rotation"), 1);
    // Deceleration: README's columns, over the two runs whose stage ended.
    let (decel, _) = read_table(&out.join("deceleration.arrow"));
    let columns: Vec<String> = decel.schema().fields().iter().map(|f| f.name().clone()).collect();
    for name in [
        "group",
        "runs",
        "ended",
        "mean_days",
        "std_days",
        "min_days",
        "p05_days",
        "p25_days",
        "p50_days",
        "p75_days",
        "p95_days",
        "max_days",
    ] {
        assert!(columns.iter().any(|c| c == name), "deceleration.arrow lacks {name}: {columns:?}");
    }
    let (rows, _) = read_runs(&out.join("runs.arrow")).unwrap();
    let d: Vec<f64> = rows.iter().map(|r| r.deceleration_days.unwrap()).collect();
    assert_eq!(strings(&decel, "group"), ["eddy only", "magnetic lock", "all"]);
    assert_eq!(counts(&decel, "ended"), [1, 1, 2]);
    let mean = reals(&decel, "mean_days");
    assert_eq!(mean[2], Some((d[0] + d[1]) / 2.0));
    assert_eq!(reals(&decel, "min_days")[2], Some(d[0].min(d[1])));
    assert_eq!(reals(&decel, "max_days")[2], Some(d[0].max(d[1])));
    // The cross table: one orbit, no moment and 0.05 A m^2 along x.
    let (cross, _) = read_table(&out.join("cross_table.arrow"));
    let dirs = strings(&cross, "moment_direction");
    assert_eq!(cross.num_rows(), 2 * 7);
    assert_eq!((dirs[0].as_str(), dirs[7].as_str()), ("none", "x"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn analyze_recomputes_the_same_files_from_runs_arrow_alone() {
    let dir = run_known("analyze");
    let out = dir.join("out");
    let files = [
        "regimes.arrow",
        "regimes_over_time.arrow",
        "deceleration.arrow",
        "final_regime_times.arrow",
        "cross_table.arrow",
    ];
    let written: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(out.join(f)).unwrap()).collect();
    for f in files {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    // Only runs.arrow is needed: the campaign's other files go too.
    std::fs::remove_dir_all(out.join("chunks")).unwrap();
    std::fs::remove_file(out.join("scenario.toml")).unwrap();
    let result = despin(&["analyze", "out"], &dir);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    for (f, bytes) in files.iter().zip(&written) {
        assert_eq!(&std::fs::read(out.join(f)).unwrap(), bytes, "{f} differs");
    }
    let stdout = String::from_utf8_lossy(&result.stdout);
    for heading in
        ["Final regimes at", "Regimes over time", "Deceleration stage", "Time to the final regime", "m dir"]
    {
        assert!(stdout.contains(heading), "no {heading:?} in:\n{stdout}");
    }
    // Two runs: the probabilities of `all` with their wide intervals flagged.
    let all = stdout.lines().filter(|l| l.starts_with("  all ")).nth(1).unwrap_or_default();
    assert!(all.ends_with(" mag-rot 0.50 [0.09, 0.91]*, 9:5 0.50 [0.09, 0.91]*"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn analyze_refuses_a_directory_without_runs() {
    let dir = temp_dir("analyze-empty");
    let out = despin(&["analyze", "nothing-here"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nothing-here: no runs.arrow here"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The printed tables and the closing lines name a group as a reader does
/// (the cell's words, the tensor's scale in F0, with units), while the
/// files keep its key, which scripts select on.
#[test]
fn printed_groups_read_with_units_and_files_keep_the_key() {
    let dir = temp_dir("group-names");
    let scenario = r#"
name = "names"
seed = 3
horizon_years = 0.02
sample_interval_days = 1
[sampling]
design = "factorial"
[orbit]
altitude_km = 770
inclination_deg = 98.3
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = { levels = [3.125e5, 6.25e5] }
[body.residual_moment]
magnitude_a_m2 = 0
direction = "x"
[initial]
omega_deg_s = 2.0
direction = { fibonacci = 2 }
[analysis]
window_years = 0.005
[[cells]]
label = "no moment"
[[cells]]
label = "moment"
body.residual_moment.magnitude_a_m2 = 20
"#;
    std::fs::write(dir.join("names.toml"), scenario).unwrap();
    let out = despin(&["run", "names.toml", "-o", "out", "--threads", "2"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    for name in ["no moment, F = 5 F0", "no moment, F = 10 F0", "moment, F = 5 F0", "moment, F = 10 F0"] {
        // Once in each of the four per-group tables, and in the closing lines.
        let lines = stdout.lines().filter(|l| l.trim_start().starts_with(&format!("{name} "))).count();
        assert_eq!(lines, 5, "{name} in\n{stdout}");
        assert!(stderr.contains(&format!("  {name}: 2 ok")), "{stderr}");
    }
    assert!(stdout.lines().any(|l| l.trim_start().starts_with("all runs ")), "{stdout}");
    assert!(!stdout.contains("scale_s_m4="), "{stdout}");
    let (regimes, _) = read_table(&dir.join("out/regimes.arrow"));
    let groups = strings(&regimes, "group");
    assert!(groups.contains(&"no moment scale_s_m4=312500".to_string()), "{groups:?}");
    assert!(groups.contains(&"moment scale_s_m4=625000".to_string()), "{groups:?}");
}
