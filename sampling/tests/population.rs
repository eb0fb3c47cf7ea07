//! Populations: a table of objects, each its own group of runs, numbered
//! draw by draw; relative distributions about each row's value; bad rows
//! refused at their row and column.

use sampling::Plan;
use sampling::seeds::run_stream;

/// A population of three objects with inline rows, `draws` runs each.
fn population(draws: u64, design: &str) -> String {
    format!(
        r#"name = "pop"
seed = 11
horizon_years = 1
[sampling]
design = "{design}"
[population]
draws_per_object = {draws}
objects = [
    {{ id = "a", name = "Object A", class = "stage", altitude_km = 700, mass_kg = 1200, length_m = 6, diameter_m = 2, moment_a_m2 = 10 }},
    {{ id = "b", name = "Object B", altitude_km = 800, inertia_x_kg_m2 = 1000, inertia_y_kg_m2 = 1500, inertia_z_kg_m2 = 2000, tensor_x_s_m4 = 1e5, tensor_y_s_m4 = 2e5, tensor_z_s_m4 = 3e5, moment_a_m2 = 10 }},
    {{ id = "c", altitude_km = 900, inclination_deg = 71, inertia_x_kg_m2 = 2750, inertia_y_kg_m2 = 2570, inertia_z_kg_m2 = 4070, moment_a_m2 = 5, omega_deg_s = 4 }},
]
[orbit]
altitude_km = 750
inclination_deg = 98
u0_deg = {{ uniform = [0, 360] }}
[body]
inertia_kg_m2 = [{{ relative_normal = 0.1 }}, {{ relative_normal = 0.1 }}, {{ relative_normal = 0.1 }}]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 62.5e3
[body.residual_moment]
magnitude_a_m2 = {{ relative_lognormal = 0.5 }}
direction = "isotropic"
[initial]
omega_deg_s = 2
direction = "isotropic"
"#
    )
}

#[test]
fn objects_are_groups_of_runs_numbered_draw_by_draw() {
    let s = Plan::parse(&population(4, "monte-carlo"), "pop.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(s.is_population());
    assert_eq!((s.run_count(), s.group_count()), (12, 3));
    let ids: Vec<&str> = s.objects().iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["a", "b", "c"]);
    assert_eq!(s.objects()[0].name, "Object A");
    assert_eq!(s.objects()[0].class, "stage");
    assert_eq!(s.objects()[2].name, "c", "the name defaults to the id");
    for run in s.runs() {
        // Run k * 3 + j is draw k of object j; its seed is the run index's.
        assert_eq!(run.group, ids[(run.run_id % 3) as usize]);
        assert_eq!(run.position.point, run.run_id / 3);
        assert_eq!(run.seed, run_stream(11, run.run_id).0);
    }
    let alt: Vec<f64> = (0..3).map(|j| s.run(j).unwrap().elements.altitude_km).collect();
    assert_eq!(alt, [700.0, 800.0, 900.0]);
    assert_eq!(s.run(2).unwrap().elements.inclination_deg, 71.0);
    assert_eq!(s.run(0).unwrap().elements.inclination_deg, 98.0, "what a row leaves out, the scenario gives");
    // b's diagonal tensor is the row's; a and c keep the scenario's sphere.
    let b = s.run(1).unwrap();
    assert_eq!(
        b.body.magnetic_tensor,
        nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1e5, 2e5, 3e5))
    );
    assert_eq!(s.run(0).unwrap().body.magnetic_tensor, nalgebra::Matrix3::identity() * 62.5e3);
    assert_eq!(s.run(2).unwrap().omega_initial_deg_s, 4.0);
}

#[test]
fn an_inline_rows_epoch_may_be_a_toml_date() {
    // `epoch = 2014-01-01`, unquoted, is TOML's own date: the same epoch as
    // its string, not "must be text".
    let text = population(1, "monte-carlo")
        .replacen("altitude_km = 700,", "altitude_km = 700, epoch = 2014-01-01,", 1)
        .replacen("altitude_km = 800,", "altitude_km = 800, epoch = \"2014-01-01\",", 1);
    let s = Plan::parse(&text, "pop.toml").unwrap_or_else(|e| panic!("{e}"));
    let epoch = |j| s.run(j).unwrap().elements.epoch.map(|e| engine::time::Epoch::parse(&e).unwrap());
    assert_eq!(epoch(0), Some(engine::time::Epoch::parse("2014-01-01").unwrap()));
    assert_eq!(epoch(0), epoch(1));
    assert_eq!(epoch(2), None, "a row without one has the scenario's (none)");
}

#[test]
fn relative_distributions_spread_about_each_rows_value() {
    let s = Plan::parse(&population(400, "monte-carlo"), "pop.toml").unwrap();
    let runs = s.runs();
    let of = |j: u64| runs.iter().filter(move |r| r.run_id % 3 == j);
    // Object b's J_x: normal about 1000 with sd 100 (10%).
    let jx: Vec<f64> = of(1).map(|r| r.body.inertia.x).collect();
    let mean = jx.iter().sum::<f64>() / jx.len() as f64;
    let sd = (jx.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (jx.len() - 1) as f64).sqrt();
    assert!((mean - 1000.0).abs() < 4.0 * 100.0 / 20.0, "mean {mean}");
    assert!((sd - 100.0).abs() < 15.0, "sd {sd}");
    // Object a's J_x from its thin cylinder, m r^2 = 1200 kg m^2, spread likewise.
    let a: Vec<f64> = of(0).map(|r| r.body.inertia.x).collect();
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    assert!((mean - 1200.0).abs() < 4.0 * 120.0 / 20.0, "mean {mean}");
    // Object c's moment: lognormal with median 5 (the row's), sigma 0.5.
    let mut m: Vec<f64> = of(2).map(|r| r.body.residual_moment.norm()).collect();
    m.sort_by(f64::total_cmp);
    let median = m[m.len() / 2];
    assert!((median.ln() - 5f64.ln()).abs() < 4.0 * 0.5 * 1.25 / 20.0, "median {median}");
}

#[test]
fn more_draws_keep_every_run_as_it_was() {
    let small = Plan::parse(&population(4, "monte-carlo"), "pop.toml").unwrap();
    let large = Plan::parse(&population(7, "monte-carlo"), "pop.toml").unwrap();
    for k in 0..small.run_count() {
        assert_eq!(small.run(k), large.run(k), "run {k}");
    }
    assert_eq!(large.run_count(), 21);
    // Sobol' points do not depend on their count either.
    let small = Plan::parse(&population(4, "sobol"), "pop.toml").unwrap();
    let large = Plan::parse(&population(8, "sobol"), "pop.toml").unwrap();
    for k in 0..small.run_count() {
        assert_eq!(small.run(k), large.run(k), "run {k}");
    }
}

#[test]
fn a_latin_hypercube_stratifies_within_each_object() {
    let s = Plan::parse(&population(8, "latin-hypercube"), "pop.toml").unwrap();
    for j in 0..3 {
        let mut strata: Vec<usize> = s
            .runs()
            .iter()
            .filter(|r| r.run_id % 3 == j)
            .map(|r| (r.elements.u0_deg / 45.0) as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..8).collect::<Vec<_>>(), "object {j}: one u0 in each eighth");
    }
}

fn error(text: &str) -> sampling::ScenarioError {
    Plan::parse(text, "pop.toml").expect_err("refused")
}

#[test]
fn bad_rows_and_misplaced_keys_are_refused_with_their_row_and_column() {
    let good = population(4, "monte-carlo");
    let e = error(&good.replace("altitude_km = 800,", "altitude_km = -5,"));
    assert_eq!(e.key, "population.objects[1].altitude_km");
    assert_eq!(e.message, "row 2 (b): must be above the surface, got -5 km");
    assert_eq!(e.line, Some(8));
    let e = error(&good.replace("id = \"c\"", "id = \"a\""));
    assert_eq!(
        (e.key.as_str(), e.message.as_str()),
        ("population.objects[2].id", "row 3 (a): `a` is also the id of row 1")
    );
    // `all` names the aggregate of every object in the tables.
    let e = error(&good.replace("id = \"b\"", "id = \"all\""));
    assert_eq!(e.key, "population.objects[1].id");
    assert!(e.message.contains("`all` names the aggregate of every group"), "{}", e.message);
    let e = error(&good.replace("inertia_z_kg_m2 = 2000,", ""));
    assert_eq!(e.key, "population.objects[1].inertia_z_kg_m2");
    let e = error(&good.replace("inertia_z_kg_m2 = 2000", "inertia_z_kg_m2 = 9000"));
    assert_eq!(e.key, "population.objects[1].inertia_x_kg_m2");
    assert!(e.message.contains("triangle"), "{}", e.message);
    // A relative spread needs the row's value.
    let e = error(&good.replace("omega_deg_s = 2\n", "omega_deg_s = { relative_normal = 0.2 }\n"));
    assert_eq!(e.key, "initial.omega_deg_s");
    assert_eq!(
        e.message,
        "object a (row 1): relative_normal is relative to an object's value, which a [population] row must give"
    );
    // ... and a population to have rows.
    let plain = "name = \"t\"\nhorizon_years = 1\n[orbit]\naltitude_km = { relative_normal = 0.1 }\ninclination_deg = 98\n[body]\ninertia_kg_m2 = [2750, 2570, 4070]\n[body.magnetic_tensor]\nkind = \"spherical\"\nscale_s_m4 = 62.5e3\n[initial]\nomega_deg_s = 2\ndirection = \"isotropic\"\n";
    let e = error(plain);
    assert_eq!((e.key.as_str(), e.line), ("orbit.altitude_km", Some(4)));
    let e = error(&good.replace("[sampling]\n", "[sampling]\nruns = 5\n"));
    assert_eq!(e.key, "sampling.runs");
    let e = error(&good.replace("design = \"monte-carlo\"", "design = \"factorial\""));
    assert_eq!(e.key, "sampling.design");
    let e = error(&good.replace("draws_per_object = 4", "draws_per_object = 0"));
    assert_eq!(e.key, "population.draws_per_object");
    let e = error(&good.replace("draws_per_object = 4", "draws_per_object = 4\nobjects_file = 1"));
    assert!(e.message.contains("unknown field `objects_file`"), "{e}");
    let e = error(&(good.clone() + "[[cells]]\nlabel = \"x\"\n"));
    assert_eq!(e.key, "cells");
    // A table file is the loader's to read (the runner's tests/population.rs).
    let start = good.find("objects = [").unwrap();
    let end = start + good[start..].find("\n]\n").unwrap() + 3;
    let e = error(&format!("{}objects = \"objects.csv\"\n{}", &good[..start], &good[end..]));
    assert_eq!((e.key.as_str(), e.line), ("population.objects", Some(8)));
    assert!(e.message.starts_with("the table `objects.csv` is read by despin's loader"), "{e}");
}

#[test]
fn a_measured_spin_axis_is_placed_by_each_rows_node() {
    // Object c is given its node and a spin axis in inertial axes
    // (LAGEOS-2's of March 2000); its runs start with K along it.
    let text = population(2, "monte-carlo").replace(
        "omega_deg_s = 4 }",
        "omega_deg_s = 4, raan_deg = 214.87, spin_ra_deg = 272.36, spin_dec_deg = -65.78 }",
    );
    let s = Plan::parse(&text, "pop.toml").unwrap_or_else(|e| panic!("{e}"));
    for id in [2, 5] {
        let run = s.run(id).unwrap();
        let (rho, sigma) =
            sampling::directions::inertial_to_orbit(272.36, -65.78, &engine::Orbit::new(&run.elements));
        assert_eq!((run.rho0_deg, run.sigma0_deg), (rho, sigma), "run {id}");
        let params = engine::Params::new(
            &run.elements,
            run.body.clone(),
            engine::DipoleField::default(),
            Default::default(),
        )
        .unwrap();
        let obs = engine::observables::observe(&params, 0.0, &run.initial_state);
        assert!((obs.rho_deg - rho).abs() < 1e-9 && (obs.sigma_deg - sigma).abs() < 1e-9, "{obs:?}");
    }
    // The other objects keep the scenario's isotropic draws.
    assert_ne!(s.run(0).unwrap().rho0_deg, s.run(3).unwrap().rho0_deg);
    // Half of the pair, or a declination off the sphere, is refused at its row.
    let e = error(&text.replace(", spin_dec_deg = -65.78", ""));
    assert_eq!(e.key, "population.objects[2].spin_dec_deg");
    assert_eq!(e.message, "row 3 (c): is needed with spin_ra_deg, spin_dec_deg");
    let e = error(&text.replace("spin_dec_deg = -65.78", "spin_dec_deg = -95"));
    assert_eq!(e.key, "population.objects[2].spin_ra_deg");
    assert!(e.message.contains("the declination within -90..90 deg, got [272.36, -95]"), "{e}");
}

#[test]
fn a_row_may_start_its_object_tumbling() {
    // Object a (a stage) starts with body z at 60 deg from K, at an azimuth
    // drawn per run; the others keep the scenario's nutation of 0, their
    // flat spins.
    let text = population(2, "monte-carlo").replacen(
        "diameter_m = 2, moment_a_m2 = 10 }",
        "diameter_m = 2, moment_a_m2 = 10, nutation_deg = 60 }",
        1,
    ) + "nutation_deg = 0\nnutation_azimuth_deg = { uniform = [0, 360] }\n";
    let s = Plan::parse(&text, "pop.toml").unwrap_or_else(|e| panic!("{e}"));
    let tilt = |id: u64| {
        let run = s.run(id).unwrap();
        let k = run.body.inertia.component_mul(&nalgebra::Vector3::new(
            run.initial_state[0],
            run.initial_state[1],
            run.initial_state[2],
        ));
        ((k.z / k.norm()).acos().to_degrees(), k.y.atan2(k.x).to_degrees())
    };
    // Runs are numbered draw by draw: 0 and 3 are object a's.
    let ((nu0, psi0), (nu3, psi3)) = (tilt(0), tilt(3));
    assert!((nu0 - 60.0).abs() < 1e-9 && (nu3 - 60.0).abs() < 1e-9, "{nu0} {nu3}");
    assert!((psi0 - psi3).abs() > 1e-6, "the azimuth is drawn per run");
    for id in [1, 2, 4, 5] {
        assert!(tilt(id).0 < 1e-12, "run {id} starts flat");
    }
    // An azimuth with no nutation anywhere is refused; a nutation off its
    // range at its row and column.
    let e = error(&text.replace("nutation_deg = 0\n", ""));
    assert!(
        e.to_string().contains("initial.nutation_azimuth_deg: object b (row 2): needs nutation_deg"),
        "{e}"
    );
    let e = error(&text.replace("nutation_deg = 60", "nutation_deg = 200"));
    assert_eq!(e.key, "population.objects[0].nutation_deg", "{e}");
    assert!(e.message.contains("must be within 0..180, got 200"), "{e}");
}
