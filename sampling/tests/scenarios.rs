//! Scenario files: the embedded ones parse and expand; broken ones get
//! messages that name the file, the line and the key.

use sampling::Plan;
use sampling::embedded::EMBEDDED;

#[test]
fn every_embedded_scenario_parses_and_expands() {
    // (A population or a shape with a table file is read by the runner's
    // loader, and tested there: tests/population.rs, tests/radiation.rs.)
    for (name, text) in
        EMBEDDED.iter().filter(|(_, t)| !t.contains("objects = \"") && !t.contains("facets = \""))
    {
        let s = Plan::parse(text, name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&s.file().name, name);
        let runs = s.runs();
        assert_eq!(runs.len() as u64, s.run_count());
        for (k, run) in runs.iter().enumerate() {
            assert_eq!(run.run_id, k as u64);
            assert_eq!(Some(run.clone()), s.run(k as u64), "run {k} alone equals row {k}");
        }
    }
}

#[test]
fn the_paper_sets_expand_exactly_as_model_md_lists_them() {
    let expected = [
        ("quick", 96, 6),
        ("typical-sso", 20, 1),
        ("paper-sso", 320, 16),
        ("paper-prograde", 60, 3),
        ("paper-polar", 20, 1),
        ("paper-no-moment", 40, 2),
        ("population", 1000, 1),
        ("screening", 130, 1),
        ("sensitivity", 1792, 1),
        ("envisat", 32, 1),
        ("envisat-radiation", 32, 1),
        ("envisat-history", 40, 40),
        ("envisat-forecast", 16, 1),
    ];
    assert_eq!(
        EMBEDDED.len(),
        expected.len() + 4,
        "and leo-population, leo-rocket-bodies, geodetic-spheres (tests/population.rs) and topex-radiation (tests/radiation.rs), whose tables the loader reads"
    );
    for (name, runs, groups) in expected {
        let s = Plan::parse(sampling::embedded::embedded(name).unwrap(), name).unwrap();
        assert_eq!((s.run_count(), s.group_count()), (runs, groups), "{name}");
        let all = s.runs();
        if name.starts_with("paper") {
            assert!(all.iter().all(|r| r.config.horizon_days == 40.0 * 365.25), "{name}: 40 years");
        }
        let mut labels: Vec<&str> = all.iter().map(|r| r.group.as_str()).collect();
        labels.dedup();
        assert_eq!(labels.len(), groups, "{name}: groups are contiguous and distinct");
    }
    let prograde = Plan::parse(sampling::embedded::embedded("paper-prograde").unwrap(), "p").unwrap();
    let first = prograde.run(0).unwrap();
    assert_eq!(first.body.residual_moment, nalgebra::Vector3::new(0.0, 20.0, 0.0));
    assert_eq!(first.elements.inclination_deg, 81.7);
    let second = prograde.run(20).unwrap();
    assert_eq!(second.body.magnetic_tensor[(1, 1)], 125e3);
    let polar = Plan::parse(sampling::embedded::embedded("paper-polar").unwrap(), "p").unwrap();
    assert_eq!(polar.run(5).unwrap().body.residual_moment, nalgebra::Vector3::new(0.0, 0.0, 20.0));
    let none = Plan::parse(sampling::embedded::embedded("paper-no-moment").unwrap(), "p").unwrap();
    assert_eq!(none.run(25).unwrap().body.residual_moment, nalgebra::Vector3::zeros());
}

#[test]
fn typical_sso_is_the_typical_satellite_over_the_dodecahedron() {
    let text = sampling::embedded::embedded("typical-sso").unwrap();
    let s = Plan::parse(text, "typical-sso").unwrap();
    assert_eq!(s.run_count(), 20);
    let run = s.run(3).unwrap();
    assert_eq!(run.body, engine::Body::default());
    assert_eq!(run.config.horizon_days, 40.0 * 365.25);
    let (rho, sigma) = engine::initial::dodecahedron_directions()[3];
    assert_eq!((run.rho0_deg, run.sigma0_deg), (rho, sigma));
    assert!(s.run(20).is_none());
}

const GOOD: &str = concat!(
    r#"name = "t"
horizon_years = 1
"#,
    include_str!("../../tests/fixtures/typical_satellite.toml"),
    r#"[initial]
omega_deg_s = 2.0
direction = { rho_deg = 30, sigma_deg = 120 }
"#
);

fn error_of(text: &str) -> String {
    Plan::parse(text, "bad.toml").expect_err("should be refused").to_string()
}

#[test]
fn the_good_base_parses_to_one_run() {
    let s = Plan::parse(GOOD, "good.toml").unwrap();
    assert_eq!(s.run_count(), 1);
    assert_eq!(s.run(0).unwrap().rho0_deg, 30.0);
}

#[test]
fn broken_scenarios_get_messages_naming_file_line_and_key() {
    let cases: &[(&str, &str, &str)] = &[
        // (replace, with, expected fragments separated by '|')
        (
            "altitude_km = 770",
            "altitude_km = 770\naltitude_kn = 3",
            "bad.toml:5:|orbit.altitude_kn:|unknown field",
        ),
        ("inclination_deg = 98.3", "", "|orbit.inclination_deg:|missing field"),
        (
            "altitude_km = 770",
            "altitude_km = 770\naltitude_km = 800",
            "bad.toml:5:|orbit.altitude_km:|is given twice (first at line 4)",
        ),
        ("[body]", "[orbit]\n[body]", "|orbit:|the table [orbit] is given twice (first at line 3)"),
        (
            "altitude_km = 770",
            "altitude_km = 1e300",
            "bad.toml:4:|orbit.altitude_km:|must be at most 1500000 km|Hill sphere",
        ),
        (
            "inclination_deg = 98.3",
            "inclination_deg = \"high\"",
            "bad.toml:5:|inclination_deg|expected a number",
        ),
        ("[2750, 2570, 4070]", "[1000, 1000, 2500]", "bad.toml:7:|body.inertia_kg_m2|triangle inequality"),
        ("[2750, 2570, 4070]", "[2750, -1, 4070]", "bad.toml:7:|body.inertia_kg_m2|positive"),
        ("inclination_deg = 98.3", "inclination_deg = nan", "bad.toml:5:|orbit.inclination_deg|finite"),
        ("inclination_deg = 98.3", "inclination_deg = 200", "bad.toml:5:|orbit.inclination_deg|0..180"),
        ("horizon_years = 1", "horizon_years = -1", "bad.toml:2:|horizon_years|positive"),
        (
            "horizon_years = 1",
            "horizon_years = 1e5",
            "bad.toml:2:|horizon_years|at most 1000 years, got 100000",
        ),
        (
            "direction = \"x\"",
            "direction = \"w\"",
            "bad.toml:13:|body.residual_moment.direction|unknown direction",
        ),
        (
            "kind = \"spherical\"",
            "kind = \"round\"",
            "bad.toml:9:|body.magnetic_tensor.kind|unknown variant `round`",
        ),
        // A named value given as another type: the names it takes, and
        // what was written (toml alone says "wanted string or table").
        (
            "kind = \"spherical\"",
            "kind = 3",
            "bad.toml:9:|body.magnetic_tensor.kind|expected one of `spherical`, `diagonal`, `full`, got 3",
        ),
        (
            "scale_s_m4 = 62.5e3",
            "scale_s_m4 = -5.0",
            // At the value's own line, not its table's.
            "bad.toml:10:|body.magnetic_tensor.scale_s_m4|positive semi-definite",
        ),
        ("rho_deg = 30", "rho_deg = 190", "bad.toml:16:|initial.direction|rho_deg"),
        // An array left open: reported at the line that opened it, where
        // the parser stopped only at the next line's key.
        (
            "altitude_km = 770",
            "altitude_km = [770",
            "bad.toml:4:|orbit.altitude_km|the `[` opened here is not closed|stopped at line 5|missing comma",
        ),
        (
            "altitude_km = 770",
            "altitude_km = { levels = [700, 800 }",
            "bad.toml:4:|orbit.altitude_km|missing comma",
        ),
        ("name = \"t\"", "", "bad.toml:1:|name|missing field"),
        // A spin no structure survives (far past it, its square overflowed
        // and the run never ended).
        ("omega_deg_s = 2.0", "omega_deg_s = 2e5", "|initial.omega_deg_s: must be at most 100000 deg/s"),
        // Samples past what a run holds (1e-5 days over a year: 3.65e7).
        (
            "horizon_years = 1",
            "horizon_years = 1\nsample_interval_days = 1e-5",
            "|sample_interval_days: 0.00001 days make 3.652e7 samples over the 1-year horizon; a run takes at most 1e7 (sample_interval_days >= 3.653e-5)",
        ),
        // serde's type names in words.
        (
            "horizon_years = 1",
            "horizon_years = \"1\"",
            "bad.toml:2:|horizon_years: expected a number, got string \"1\"",
        ),
        (
            "horizon_years = 1",
            "horizon_years = 1\nseed = -3",
            "bad.toml:3:|seed: expected a whole number, 0 or more, got -3",
        ),
        // A table written only through its subtables lacks its own keys,
        // not the subtable's: at the subtable's header, the table's first.
        (
            "[body]\ninertia_kg_m2 = [2750, 2570, 4070]\n",
            "",
            "bad.toml:6:|body.inertia_kg_m2: missing field `inertia_kg_m2`",
        ),
        ("kind = \"spherical\"\n", "", "bad.toml:8:|body.magnetic_tensor.kind: missing field `kind`"),
        // A required key that is not written: at its table's line.
        (
            "scale_s_m4 = 62.5e3",
            "",
            "bad.toml:8:|body.magnetic_tensor.scale_s_m4: is required for kind = \"spherical\"",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(GOOD.contains(from), "{from}");
        let msg = error_of(&GOOD.replacen(from, to, 1));
        for fragment in expected.split('|').filter(|f| !f.is_empty()) {
            assert!(msg.contains(fragment), "for {to:?}: expected {fragment:?} in {msg:?}");
        }
    }
}

#[test]
fn levels_cross_with_each_other_and_the_directions_first_factor_slowest() {
    let text = GOOD
        .replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { levels = [62.5e3, 125e3] }")
        .replace("magnitude_a_m2 = 10", "magnitude_a_m2 = { levels = [10, 20] }")
        .replace("direction = \"x\"", "direction = { levels = [\"x\", \"y\", \"z\", \"d\"] }")
        .replace("direction = { rho_deg = 30, sigma_deg = 120 }", "direction = \"dodecahedron\"");
    let s = Plan::parse(&text, "f.toml").unwrap();
    assert_eq!((s.run_count(), s.group_count()), (320, 16));
    let runs = s.runs();
    // Directions fastest, then the moment direction, magnitude, tensor scale.
    assert_eq!(runs[0].group, "t scale_s_m4=62500 magnitude_a_m2=10 direction=x");
    assert_eq!(runs[19].group, runs[0].group);
    assert_eq!(runs[20].group, "t scale_s_m4=62500 magnitude_a_m2=10 direction=y");
    assert_eq!(runs[319].group, "t scale_s_m4=125000 magnitude_a_m2=20 direction=d");
    let d = runs[319].body.residual_moment;
    assert!((d - nalgebra::Vector3::new(1.0, 1.0, 1.0) * 20.0 / 3f64.sqrt()).norm() < 1e-12);
    assert_eq!(runs[160].body.magnetic_tensor[(0, 0)], 125e3);
    let (rho, sigma) = engine::initial::dodecahedron_directions()[7];
    assert_eq!((runs[27].rho0_deg, runs[27].sigma0_deg), (rho, sigma));
    for k in [0, 19, 20, 163, 319] {
        assert_eq!(Some(runs[k].clone()), s.run(k as u64));
    }
    assert!(s.run(320).is_none());
}

#[test]
fn a_direction_of_k_can_be_a_vector_in_the_semi_orbital_basis() {
    let text =
        GOOD.replace("direction = { rho_deg = 30, sigma_deg = 120 }", "direction = { vector = [0, 1, 1] }");
    let run = Plan::parse(&text, "v.toml").unwrap().run(0).unwrap();
    assert!((run.rho0_deg - 45.0).abs() < 1e-12 && (run.sigma0_deg - 90.0).abs() < 1e-12);
    let bad =
        GOOD.replace("direction = { rho_deg = 30, sigma_deg = 120 }", "direction = { vector = [0, 0, 0] }");
    assert!(error_of(&bad).contains("bad.toml:16: initial.direction: vector must be finite and nonzero"));
}

#[test]
fn output_options_select_the_runs_that_write_trajectories() {
    let dodeca =
        GOOD.replace("direction = { rho_deg = 30, sigma_deg = 120 }", "direction = \"dodecahedron\"");
    let s = Plan::parse(&format!("{dodeca}[output]\ntrajectories = [2, 5]\n"), "o.toml").unwrap();
    let chosen: Vec<u64> = s.runs().iter().filter(|r| r.write_trajectory).map(|r| r.run_id).collect();
    assert_eq!(chosen, vec![2, 5]);
    let s = Plan::parse(&format!("{dodeca}[output]\ntrajectories = \"all\"\n"), "o.toml").unwrap();
    assert!(s.runs().iter().all(|r| r.write_trajectory));
    assert!(Plan::parse(&dodeca, "o.toml").unwrap().runs().iter().all(|r| !r.write_trajectory));
    let msg = error_of(&format!("{dodeca}[output]\ntrajectories = \"some\"\n"));
    assert!(msg.contains("output.trajectories") && msg.contains("\"all\""), "{msg}");
    // A run the scenario does not have would write nothing, silently.
    let msg = error_of(&format!("{dodeca}[output]\ntrajectories = [2, 20]\n"));
    assert!(
        msg.contains(
            "bad.toml:18: output.trajectories: run 20 is not one of this scenario's runs, 0..19 (20 in all)"
        ),
        "{msg}"
    );
    // Where precision rounds grow the campaign, up to its max_runs.
    let growing = dodeca.replace("direction = \"dodecahedron\"", "direction = \"isotropic\"")
        + "[sampling]\ndesign = \"monte-carlo\"\nruns = 10\ntarget_halfwidth = 0.1\nmax_runs = 50\n";
    let s = Plan::parse(&format!("{growing}[output]\ntrajectories = [49]\n"), "o.toml").unwrap();
    assert_eq!(s.run_count(), 10);
    let msg = error_of(&format!("{growing}[output]\ntrajectories = [50]\n"));
    assert!(
        msg.contains(
            "run 50 is not one of this scenario's runs, 0..49 (10 in all, up to 50 as its rounds grow it)"
        ),
        "{msg}"
    );
}

#[test]
fn a_bad_level_is_refused_with_its_key_and_line() {
    let msg = error_of(&GOOD.replace("altitude_km = 770", "altitude_km = { levels = [770, -5] }"));
    assert!(msg.contains("bad.toml:4: orbit.altitude_km:") && msg.contains("-5"), "{msg}");
    let msg = error_of(&GOOD.replace("altitude_km = 770", "altitude_km = { levels = [] }"));
    assert!(msg.contains("orbit.altitude_km") && msg.contains("empty"), "{msg}");
    let msg = error_of(&GOOD.replace("altitude_km = 770", "altitude_km = \"high\""));
    assert!(msg.contains("bad.toml:4: orbit.altitude_km: expected a number or { levels"), "{msg}");
    let msg = error_of(&format!("{GOOD}[sampling]\ndesign = \"sobol\"\n"));
    assert!(msg.contains("sampling.runs") && msg.contains("required"), "{msg}");
}

#[test]
fn cells_override_the_base_and_label_their_groups() {
    let text = format!(
        "{}\n[[cells]]\nlabel = \"two-y\"\nbody.residual_moment.magnitude_a_m2 = 20\nbody.residual_moment.direction = \"y\"\n\n[[cells]]\nlabel = \"polar\"\norbit.inclination_deg = 90\n",
        GOOD
    );
    let s = Plan::parse(&text, "c.toml").unwrap();
    assert_eq!(s.run_count(), 2);
    let runs = s.runs();
    assert_eq!(runs[0].group, "two-y");
    assert_eq!(runs[0].body.residual_moment, nalgebra::Vector3::new(0.0, 20.0, 0.0));
    assert_eq!(runs[1].group, "polar");
    assert_eq!(runs[1].elements.inclination_deg, 90.0);
    assert_eq!(runs[1].body.residual_moment, nalgebra::Vector3::new(10.0, 0.0, 0.0));
    let bad = format!("{GOOD}\n[[cells]]\nlabel = \"x\"\norbit.inclination_deg = 200\n");
    let msg = error_of(&bad);
    assert!(msg.contains("cells[0]") && msg.contains("0..180"), "{msg}");
    // At the cell's line, where the value is written (it was the base's).
    let line = bad.lines().position(|l| l.contains("= 200")).unwrap() + 1;
    assert!(msg.starts_with(&format!("bad.toml:{line}: orbit.inclination_deg: cells[0]:")), "{msg}");
}

#[test]
fn the_igrf_needs_an_epoch_in_its_range_and_a_degree_it_has() {
    let with = |orbit_extra: &str, model: &str| {
        GOOD.replacen("inclination_deg = 98.3", &format!("inclination_deg = 98.3\n{orbit_extra}"), 1)
            + &format!("\n[model]\n{model}\n")
    };
    let epoch = "epoch = \"2013-06-01T00:00:00Z\"";
    let ok = Plan::parse(&with(epoch, "field = \"igrf\"\nigrf_degree = 8"), "ok.toml").unwrap();
    let field = &ok.run(0).unwrap().field;
    assert_eq!(field.igrf.as_ref().map(|c| (c.epoch.as_str(), c.degree)), Some(("2013-06-01T00:00:00Z", 8)));
    // The dipole stays the default, with or without an epoch.
    let dipole = Plan::parse(&with(epoch, ""), "ok.toml").unwrap();
    assert!(dipole.run(0).unwrap().field.igrf.is_none());
    // By the ephemeris unless the exact evaluation is asked for.
    use engine::field::IgrfEvaluation;
    assert_eq!(field.igrf.as_ref().unwrap().evaluation, IgrfEvaluation::Ephemeris);
    let exact =
        Plan::parse(&with(epoch, "field = \"igrf\"\nigrf_evaluation = \"exact\""), "ok.toml").unwrap();
    assert_eq!(exact.run(0).unwrap().field.igrf.unwrap().evaluation, IgrfEvaluation::Exact);
    // TOML's own dates, unquoted, are the same epochs as their strings.
    // An offset from UTC, quoted or TOML's, is the same instant.
    for date in [
        "epoch = 2013-06-01T00:00:00Z",
        "epoch = 2013-06-01",
        "epoch = 2013-06-01T00:00:00",
        "epoch = 2013-06-01T02:00:00+02:00",
        "epoch = \"2013-05-31T19:00:00-05:00\"",
    ] {
        let plan = Plan::parse(&with(date, "field = \"igrf\"\nigrf_degree = 8"), "ok.toml").unwrap();
        let field = plan.run(0).unwrap().field.igrf.unwrap();
        let parsed = engine::time::Epoch::parse(&field.epoch).unwrap();
        assert_eq!(parsed, engine::time::Epoch::parse("2013-06-01").unwrap(), "{date}");
    }
    for (orbit_extra, model, expected) in [
        (epoch, "igrf_evaluation = \"ephemeris\"", "|model.igrf_evaluation|applies to field = \"igrf\" only"),
        (
            epoch,
            "field = \"igrf\"\nigrf_evaluation = \"fast\"",
            "|model.igrf_evaluation|unknown variant `fast`",
        ),
        ("", "field = \"igrf\"", "bad.toml:|model.field|set [orbit] epoch"),
        ("epoch = \"2013-02-30\"", "field = \"igrf\"", "bad.toml:6:|orbit.epoch|no such date"),
        ("epoch = \"1890-01-01\"", "field = \"igrf\"", "|orbit.epoch|1900-01-01 to 2030-01-01"),
        (epoch, "field = \"igrf\"\nigrf_degree = 14", "|model.igrf_degree|degrees 1 to 13"),
        (epoch, "field = \"igr\"", "|model.field|unknown variant `igr`"),
        (epoch, "field = [1]", "|model.field|expected `dipole` or `igrf`, got [1]"),
        ("epoch = 2013", "field = \"igrf\"", "bad.toml:6:|orbit.epoch|expected a UTC date|got 2013"),
    ] {
        let msg = error_of(&with(orbit_extra, model));
        for fragment in expected.split('|').filter(|f| !f.is_empty()) {
            assert!(msg.contains(fragment), "{orbit_extra} {model}: expected {fragment:?} in {msg:?}");
        }
    }
}

#[test]
fn envisat_starts_from_its_measured_spin_and_axis() {
    let s = Plan::parse(sampling::embedded::embedded("envisat").unwrap(), "envisat").unwrap();
    let axis = nalgebra::Vector3::new(-0.4716, -0.0120, -0.8818).normalize();
    for run in s.runs() {
        let igrf = run.field.igrf.as_ref().expect("IGRF-14");
        assert_eq!((igrf.epoch.as_str(), igrf.degree), ("2013-06-01T00:00:00Z", 13));
        // K within 3 deg of the measured axis (in N, P, h).
        let k = sampling::directions::unit_vector(run.rho0_deg, run.sigma0_deg);
        let k = nalgebra::Vector3::new(k.x, k.y, k.z);
        let angle = k.dot(&axis).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(angle <= 3.0 + 1e-9, "run {}: {angle} deg off the axis", run.run_id);
        // The period of 134.74 s.
        let omega = run.initial_state[..3].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((2.0 * std::f64::consts::PI / omega - 134.74).abs() < 0.01, "{omega}");
    }
}

#[test]
fn a_tensor_scale_factor_multiplies_any_kind_of_tensor() {
    let diagonal = GOOD.replace(
        "kind = \"spherical\"\nscale_s_m4 = 62.5e3",
        "kind = \"diagonal\"\ndiagonal_s_m4 = [1e5, 2e5, 3e5]\nscale_factor = { levels = [0.5, 2] }",
    );
    let s = Plan::parse(&diagonal, "d.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.group_count(), 2);
    let f =
        |k: u64| s.run(k).unwrap().body.magnetic_tensor.diagonal().into_iter().copied().collect::<Vec<f64>>();
    assert_eq!(f(0), [0.5e5, 1e5, 1.5e5]);
    assert_eq!(f(1), [2e5, 4e5, 6e5]);
    assert_eq!(s.run(1).unwrap().group, "t scale_factor=2");
    // Drawn, it is a factor of the run under its key; a spherical tensor too.
    let drawn = GOOD
        .replace("scale_s_m4 = 62.5e3", "scale_s_m4 = 62.5e3\nscale_factor = { uniform = [0.5, 1.5] }")
        .replace("[initial]", "[sampling]\ndesign = \"monte-carlo\"\nruns = 20\n[initial]");
    let s = Plan::parse(&drawn, "s.toml").unwrap_or_else(|e| panic!("{e}"));
    for run in s.runs() {
        let factor =
            run.factors.iter().find(|v| v.factor.key() == "body.magnetic_tensor.scale_factor").unwrap();
        let sampling::Value::Number(x) = factor.value else { panic!("a number") };
        assert!((0.5..1.5).contains(&x));
        assert_eq!(run.body.magnetic_tensor, nalgebra::Matrix3::identity() * 62.5e3 * x);
    }
    // A factor that makes the tensor indefinite is refused at its table.
    let e =
        Plan::parse(&GOOD.replace("scale_s_m4 = 62.5e3", "scale_s_m4 = 62.5e3\nscale_factor = -1"), "n.toml")
            .unwrap_err();
    assert_eq!(e.key, "body.magnetic_tensor");
}

#[test]
fn a_window_too_short_for_the_horizon_is_refused_where_it_is_read() {
    // 1e-7 years over a 1-year horizon: 1e7 windows, which the
    // classification would allocate after the whole integration.
    let msg = error_of(&format!("{GOOD}[analysis]\nwindow_years = 1e-7\n"));
    assert!(msg.contains("bad.toml:") && msg.contains("analysis.window_years"), "{msg}");
    assert!(msg.contains("at most 1e6") && msg.contains("window_years >= 1e-6"), "{msg}");
    // Half a million windows are classified, as the reader allows.
    let s = Plan::parse(&format!("{GOOD}[analysis]\nwindow_years = 2e-6\n"), "ok.toml").unwrap();
    assert_eq!(s.run_count(), 1);
}

#[test]
fn a_report_time_before_the_first_window_ends_is_refused_for_its_empty_row() {
    // A year's windows over a year: a report at half a year has no
    // classified window, and its row counted no run.
    let msg = error_of(&format!("{GOOD}[analysis]\nreport_years = [0.5]\n"));
    assert!(
        msg.contains(
            "analysis.report_years: 0.5 years is before the first classification window ends, at 1 years"
        ),
        "{msg}"
    );
    // With half-year windows it is a window's end; past the horizon it is
    // left out, as the default's 5, 10 and 25 are.
    for ok in ["window_years = 0.5\nreport_years = [0.5]", "report_years = [1, 2]"] {
        Plan::parse(&format!("{GOOD}[analysis]\n{ok}\n"), "ok.toml").unwrap();
    }
}

/// A random design of `runs` runs under a drawn tensor and isotropic K.
fn monte_carlo(runs: u64) -> String {
    GOOD.replace("[orbit]", &format!("[sampling]\ndesign = \"monte-carlo\"\nruns = {runs}\n[orbit]"))
        .replace("direction = { rho_deg = 30, sigma_deg = 120 }", "direction = \"isotropic\"")
        .replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { uniform = [30e3, 90e3] }")
}

#[test]
fn a_scenario_at_the_run_cap_parses_without_expanding_its_runs_and_past_it_is_refused() {
    // Ten million runs: each is built when asked for, the last as the first.
    let s = Plan::parse(&monte_carlo(sampling::MAX_RUNS), "big.toml").unwrap();
    assert_eq!(s.run_count(), sampling::MAX_RUNS);
    let last = s.run(sampling::MAX_RUNS - 1).unwrap();
    assert_eq!(last.run_id, sampling::MAX_RUNS - 1);
    assert!(last.refused.is_none() && s.run(sampling::MAX_RUNS).is_none());
    let msg = error_of(&monte_carlo(sampling::MAX_RUNS + 1));
    assert!(
        msg.contains("bad.toml:") && msg.contains("sampling.runs") && msg.contains("10000000 runs"),
        "{msg}"
    );
    let msg = error_of(&monte_carlo(u64::MAX));
    assert!(msg.contains("sampling.runs"), "{msg}");
}

#[test]
fn a_large_direction_set_expands_linearly_and_past_the_cap_is_refused_at_its_key() {
    // 200,000 directions: every run used to rebuild the whole set.
    let fib = |n: u64| GOOD.replace("{ rho_deg = 30, sigma_deg = 120 }", &format!("{{ fibonacci = {n} }}"));
    let s = Plan::parse(&fib(200_000), "fib.toml").unwrap();
    assert_eq!(s.run_count(), 200_000);
    let runs: Vec<_> = (199_000..200_000).map(|k| s.run(k).unwrap()).collect();
    assert!(runs.windows(2).all(|w| (w[0].rho0_deg, w[0].sigma0_deg) != (w[1].rho0_deg, w[1].sigma0_deg)));
    let msg = error_of(&fib(20_000_000));
    assert!(msg.contains("initial.direction") && msg.contains("10000000 runs"), "{msg}");
    // Levels crossed past the cap: refused, never wrapped around.
    let levels = GOOD
        .replace(
            "altitude_km = 770",
            "altitude_km = { levels = [500, 600, 700, 800, 900, 1000, 1100, 1200] }",
        )
        .replace("{ rho_deg = 30, sigma_deg = 120 }", "{ fibonacci = 2000000 }");
    assert!(error_of(&levels).contains("initial.direction"), "{}", error_of(&levels));
}

#[test]
fn a_run_whose_draws_are_all_impossible_past_the_checked_points_is_refused_with_its_reason() {
    // J_x drawn so that about one draw in 145 keeps the triangle
    // inequality (J_x <= J_y + J_z = 6640, J_x >= |J_y - J_z| = 1500):
    // a run finds no valid draw in 1000 re-draws once in a thousand.
    let text = monte_carlo(6000).replace(
        "inertia_kg_m2 = [2750, 2570, 4070]",
        "inertia_kg_m2 = [{ uniform = [1500, 746500] }, 2570, 4070]",
    );
    let s = Plan::parse(&text, "draws.toml").unwrap();
    let refused: Vec<_> =
        (0..s.run_count()).map(|k| s.run(k).unwrap()).filter(|r| r.refused.is_some()).collect();
    assert!(!refused.is_empty(), "the case has impossible runs");
    let (key, why) = refused[0].refused.clone().unwrap();
    assert_eq!(key, "body.inertia_kg_m2");
    assert!(why.contains("1000 re-draws all impossible"), "{why}");
    assert!(refused.iter().all(|r| r.run_id >= 64), "the first points are checked when the scenario is read");
}

#[test]
fn a_runs_batch_kind_is_its_cells_model_without_building_the_run() {
    // Cells of two IGRF epochs and a switched-off torque: three kinds.
    let text = format!(
        "{}[model]\nfield = \"igrf\"\nigrf_degree = 2\n[[cells]]\nlabel = \"a\"\n[[cells]]\nlabel = \"b\"\n\
         orbit.epoch = \"2020-01-01\"\n[[cells]]\nlabel = \"c\"\nmodel.gravity_gradient = false\n",
        GOOD.replace("altitude_km = 770", "altitude_km = 770\nepoch = \"2013-06-01\"")
    );
    let s = Plan::parse(&text, "kinds.toml").unwrap();
    let mut kinds = Vec::new();
    for id in 0..s.run_count() {
        let run = s.run(id).unwrap();
        let kind = s.batch_kind(id).unwrap();
        assert_eq!(kind, engine::BatchKind::of(&run.field, &run.switches, run.body.shape.len()), "run {id}");
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    assert_eq!(kinds.len(), 3);
    assert_eq!(s.batch_kind(s.run_count()), None);
}

#[test]
fn a_nutated_spin_tilts_body_z_from_k_and_is_a_factor_like_any_number() {
    let text = GOOD.replace(
        "direction = { rho_deg = 30, sigma_deg = 120 }\n",
        "direction = { rho_deg = 30, sigma_deg = 120 }\nnutation_deg = { levels = [0, 40] }\nnutation_azimuth_deg = 25\n",
    );
    let s = Plan::parse(&text, "nutation.toml").unwrap();
    assert_eq!(s.run_count(), 2);
    let (flat, nutated) = (s.run(0).unwrap(), s.run(1).unwrap());
    let plain = Plan::parse(GOOD, "good.toml").unwrap().run(0).unwrap();
    // nutation 0 is the flat spin, bit for bit.
    assert_eq!(flat.initial_state.map(f64::to_bits), plain.initial_state.map(f64::to_bits));
    // At 40 deg: body z at 40 deg from K, K at azimuth 25 deg in body axes,
    // |K| the flat spin's, K where the flat spin's is (rho0 and sigma0 say so).
    let inertia = nutated.body.inertia;
    let w = |y: &[f64; 7]| nalgebra::Vector3::new(y[0], y[1], y[2]);
    let k_body = inertia.component_mul(&w(&nutated.initial_state));
    let k_flat = inertia.component_mul(&w(&flat.initial_state));
    assert!((k_body.norm() / k_flat.norm() - 1.0).abs() < 1e-14);
    assert!(((k_body.z / k_body.norm()).acos().to_degrees() - 40.0).abs() < 1e-9);
    assert!((k_body.y.atan2(k_body.x).to_degrees() - 25.0).abs() < 1e-9);
    assert_eq!((nutated.rho0_deg, nutated.sigma0_deg), (30.0, 120.0));
    let factors: Vec<_> = nutated.factors.iter().map(|f| (f.factor.key(), f.value.components())).collect();
    assert!(factors.contains(&("initial.nutation_deg", vec![40.0])), "{factors:?}");
    // A fixed number is no factor.
    assert!(!factors.iter().any(|(k, _)| *k == "initial.nutation_azimuth_deg"), "{factors:?}");
    // Refused, at the key's line: outside 0..180, an azimuth alone, and a
    // nutation beside a known state.
    let msg = error_of(&text.replace("[0, 40]", "[0, 190]"));
    assert!(msg.contains("initial.nutation_deg") && msg.contains("within 0..180, got 190"), "{msg}");
    let msg = error_of(&text.replace("nutation_deg = { levels = [0, 40] }\n", ""));
    assert!(
        msg.contains("bad.toml:17:")
            && msg.contains("initial.nutation_azimuth_deg")
            && msg.contains("needs nutation_deg"),
        "{msg}"
    );
    let known = text.replace(
        "omega_deg_s = 2.0\ndirection = { rho_deg = 30, sigma_deg = 120 }\n",
        "omega_body_deg_s = [0, 0, 2]\nattitude_quaternion = [1, 0, 0, 0]\n",
    );
    let msg = error_of(&known);
    assert!(msg.contains("give either omega_deg_s with direction (and nutation_deg)"), "{msg}");
}
