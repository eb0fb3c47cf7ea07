//! Radiation end to end: a facet table beside its scenario, written into
//! the campaign's scenario so the campaign stands alone; the eclipse
//! fraction per orbit in `despin simulate --orbits`; a bad facet refused at
//! its table's file and line before anything runs.

mod common;

use common::{counts, despin, read_table, strings, temp_dir};

/// A box 2 m on a side with a panel on an arm, as a facet table (one
/// comment line, then the header on line 2).
const SHAPE: &str = "\
# a box and a panel
area_m2,normal_x,normal_y,normal_z,centroid_x,centroid_y,centroid_z,absorbed,specular,diffuse,emissivity_front,emissivity_back
4,1,0,0,1,0,0,0.6,0.2,0.2,0.8,0
4,-1,0,0,-1,0,0,0.6,0.2,0.2,0.8,0
4,0,1,0,0,1,0,0.6,0.2,0.2,0.8,0
4,0,-1,0,0,-1,0,0.6,0.2,0.2,0.8,0
4,0,0,1,0,0,1,0.6,0.2,0.2,0.8,0
4,0,0,-1,0,0,-1,0.6,0.2,0.2,0.8,0
20,0,0,1,0,8,0,0.8,0.15,0.05,0.8,0.8
20,0,0,-1,0,8,0,0.3,0.1,0.6,0.8,0.8
";

const SCENARIO: &str = r#"name = "panel"
seed = 11
horizon_years = 0.003
sample_interval_days = 0.1
[sampling]
design = "monte-carlo"
runs = 6
[orbit]
altitude_km = 700
inclination_deg = 98.2
ltan_hours = 22.5
epoch = "2013-06-01T00:00:00Z"
[body]
inertia_kg_m2 = [2000, 3000, 4000]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 1e4
[body.shape]
kind = "facets"
facets = "shape.csv"
[initial]
omega_deg_s = 0.5
direction = "isotropic"
[model]
radiation = true
thermal_reemission = true
[analysis]
window_years = 0.001
"#;

fn setup(name: &str) -> common::TempDir {
    let dir = temp_dir(name);
    std::fs::create_dir_all(dir.join("in")).unwrap();
    std::fs::write(dir.join("in/panel.toml"), SCENARIO).unwrap();
    std::fs::write(dir.join("in/shape.csv"), SHAPE).unwrap();
    dir
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_facet_table_is_written_into_the_campaign_which_then_stands_alone() {
    let dir = setup("radiation-table");
    let out = despin(&["run", "in/panel.toml", "-o", "out", "--threads", "1"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let kept = std::fs::read_to_string(dir.join("out/scenario.toml")).unwrap();
    assert!(kept.contains("the 8 rows of shape.csv, written in by despin"), "{kept}");
    assert!(!kept.contains("facets = \"shape.csv\""));
    let (runs, _) = read_table(&dir.join("out/runs.arrow"));
    assert!(strings(&runs, "status").iter().all(|s| s == "ok"), "{:?}", strings(&runs, "status"));
    // The kept scenario alone, with the table gone, gives the same runs.
    std::fs::remove_file(dir.join("in/shape.csv")).unwrap();
    std::fs::copy(dir.join("out/scenario.toml"), dir.join("again.toml")).unwrap();
    let out = despin(&["run", "again.toml", "-o", "again", "--threads", "1"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = |p: &str| {
        let (b, _) = read_table(&dir.join(p));
        (counts(&b, "steps"), counts(&b, "rhs_evaluations"), strings(&b, "status"))
    };
    assert_eq!(bytes("out/runs.arrow"), bytes("again/runs.arrow"));
}

#[test]
fn simulate_writes_each_orbit_s_eclipse_fraction() {
    let dir = setup("radiation-eclipse");
    let out =
        despin(&["simulate", "in/panel.toml", "--run", "2", "-o", "t.arrow", "--orbits", "o.arrow"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let (orbits, _) = read_table(&dir.join("o.arrow"));
    let eclipse = orbits.column_by_name("eclipse_fraction").expect("an eclipse_fraction column");
    let eclipse = eclipse.as_any().downcast_ref::<arrow::array::Float32Array>().unwrap();
    // A 22:30 node in June at 700 km: beta about 22 deg, so the Earth
    // hides the Sun for 0.35 of an orbit at most; every whole orbit has a
    // shadow, none is wholly dark.
    let whole = eclipse.len() - 1;
    assert!(whole >= 2);
    for i in 0..whole {
        let f = eclipse.value(i);
        assert!((0.25..0.37).contains(&f), "orbit {i}: {f}");
    }
    // Without radiation, no column.
    let plain = SCENARIO
        .replace("radiation = true\nthermal_reemission = true\n", "")
        .replace("[body.shape]\nkind = \"facets\"\nfacets = \"shape.csv\"\n", "");
    std::fs::write(dir.join("in/plain.toml"), plain).unwrap();
    let out = despin(&["simulate", "in/plain.toml", "-o", "p.arrow", "--orbits", "po.arrow"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let (orbits, _) = read_table(&dir.join("po.arrow"));
    assert!(orbits.column_by_name("eclipse_fraction").is_none());
}

#[test]
fn simulate_torques_adds_each_torque_the_sun_and_per_orbit_rms_and_draws_them() {
    let dir = setup("radiation-torques");
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["simulate", "in/panel.toml", "--run", "2", "-o"];
        let (t, o) = (format!("{out}.arrow"), format!("{out}-orbits.arrow"));
        args.extend([t.as_str(), "--orbits", o.as_str()]);
        args.extend(extra);
        let done = despin(&args, &dir);
        assert!(done.status.success(), "{}", stderr(&done));
        (read_table(&dir.join(&t)).0, read_table(&dir.join(&o)).0)
    };
    let (plain, plain_orbits) = run(&[], "plain");
    let (t, o) = run(&["--torques", "--plots"], "torques");
    // The same run: every column of the plain files, equal, then the new ones.
    for (a, b) in [(&plain, &t), (&plain_orbits, &o)] {
        for (i, f) in a.schema().fields().iter().enumerate() {
            assert_eq!(b.schema().field(i).name(), f.name());
            assert_eq!(a.column(i).as_ref(), b.column(i).as_ref(), "{}", f.name());
        }
    }
    let f64s = |name: &str| -> Vec<f64> {
        let c = t.column_by_name(name).unwrap_or_else(|| panic!("a {name} column"));
        c.as_any().downcast_ref::<arrow::array::Float64Array>().unwrap().values().to_vec()
    };
    let n = t.num_rows();
    assert!(n > 10);
    for torque in ["gravity_gradient", "residual_dipole", "eddy", "radiation"] {
        let magnitude: Vec<f64> = (0..n)
            .map(|i| ["x", "y", "z"].iter().map(|c| f64s(&format!("torque_{torque}_{c}"))[i].powi(2)).sum())
            .collect();
        let rms = o.column_by_name(&format!("torque_{torque}_rms")).expect("an RMS column");
        let rms = rms.as_any().downcast_ref::<arrow::array::Float32Array>().unwrap();
        // The scenario has no residual moment: its torque is zero throughout.
        if torque == "residual_dipole" {
            assert!(magnitude.iter().all(|m| *m == 0.0) && rms.values().iter().all(|x| *x == 0.0));
            continue;
        }
        assert!(magnitude.iter().any(|m| *m > 0.0), "{torque} acts");
        assert!(rms.values().iter().all(|x| x.is_finite() && *x > 0.0), "{torque}: {rms:?}");
    }
    // The quaternion and the Sun are unit vectors; the lit share is within 0..1
    // and zero where the radiation torque is.
    for i in 0..n {
        let q: f64 = ["q_w", "q_x", "q_y", "q_z"].iter().map(|c| f64s(c)[i].powi(2)).sum();
        let s: f64 = ["sun_x", "sun_y", "sun_z"].iter().map(|c| f64s(c)[i].powi(2)).sum();
        assert!((q - 1.0).abs() < 1e-12 && (s - 1.0).abs() < 1e-12, "sample {i}: {q}, {s}");
        let lit = f64s("sunlit")[i];
        assert!((0.0..=1.0).contains(&lit));
        if lit == 0.0 {
            assert!(["x", "y", "z"].iter().all(|c| f64s(&format!("torque_radiation_{c}"))[i] == 0.0));
        }
    }
    // The torques' figure beside the run's.
    for ext in ["png", "svg"] {
        assert!(dir.join(format!("torques.{ext}")).is_file());
        assert!(dir.join(format!("torques-torques.{ext}")).is_file(), "the torques' {ext}");
    }
    // Its key is a row under the plot, below the time axis's name (a box
    // in the corner hid the largest torque's line along the top).
    let svg = std::fs::read_to_string(dir.join("torques-torques.svg")).unwrap();
    let y_of = |label: &str| -> f64 {
        let at = svg.find(&format!("\n{label}\n")).unwrap_or_else(|| panic!("{label} in the figure"));
        let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
        tag.split("y=\"").nth(1).and_then(|v| v.split('"').next()).unwrap().parse().unwrap()
    };
    // (No residual moment here: its torque is zero, and not drawn on a log axis.)
    for label in ["gravity gradient", "eddy currents", "radiation"] {
        assert!(y_of(label) > y_of("t (days)"), "{label}'s key under the axis");
    }
    let svg = std::fs::read_to_string(dir.join("torques-torques.svg")).unwrap();
    assert!(
        svg.contains("RMS over each orbit") && svg.contains("eddy currents") && svg.contains("radiation")
    );
    assert!(!svg.contains("residual dipole"), "a torque that never acts is left out");
    assert!(!dir.join("plain-torques.png").exists());
}

#[test]
fn simulate_torques_on_a_spin_averaged_run_gives_the_averaged_torques_per_orbit_and_no_attitude() {
    // A fast spin (20 deg/s, 330 omega_0) with `averaging = "auto"`: the
    // run is averaged to its end, so it integrates K and no attitude. It
    // failed before with "all columns in a record batch must have the
    // same length": the averaged part's samples had no torques.
    let dir = setup("radiation-torques-averaged");
    let fast =
        SCENARIO.replace("omega_deg_s = 0.5", "omega_deg_s = 20") + "[integrator]\naveraging = \"auto\"\n";
    std::fs::write(dir.join("in/panel.toml"), fast).unwrap();
    let args = ["simulate", "in/panel.toml", "-o", "t.arrow", "--orbits", "o.arrow", "--torques", "--plots"];
    let done = despin(&args, &dir);
    assert!(done.status.success(), "{}", stderr(&done));
    let (t, o) = (read_table(&dir.join("t.arrow")).0, read_table(&dir.join("o.arrow")).0);
    let column = |name: &str| t.column_by_name(name).unwrap_or_else(|| panic!("a {name} column")).clone();
    assert!(t.num_rows() > 10);
    // No body axes while averaged: the torques' components and the
    // quaternion are null; the Sun and its lit share are there.
    let mut attitude: Vec<String> = ["q_w", "q_x", "q_y", "q_z"].map(String::from).to_vec();
    for torque in ["gravity_gradient", "residual_dipole", "eddy", "radiation"] {
        attitude.extend(["x", "y", "z"].map(|c| format!("torque_{torque}_{c}")));
    }
    for name in &attitude {
        assert_eq!(column(name).null_count(), t.num_rows(), "{name}");
    }
    for name in ["sun_x", "sun_y", "sun_z", "sunlit"] {
        assert_eq!(column(name).null_count(), 0, "{name}");
    }
    // Every torque that acts has its averaged RMS on every orbit; the
    // scenario has no residual moment.
    for torque in ["gravity_gradient", "eddy", "radiation"] {
        let rms = o.column_by_name(&format!("torque_{torque}_rms")).unwrap();
        let rms = rms.as_any().downcast_ref::<arrow::array::Float32Array>().unwrap();
        assert!(rms.values().iter().all(|x| x.is_finite() && *x > 0.0), "{torque}: {rms:?}");
    }
    let svg = std::fs::read_to_string(dir.join("t-torques.svg")).unwrap();
    assert!(svg.contains("RMS over each orbit") && svg.contains("radiation"));
}

#[test]
fn a_bad_facet_is_refused_at_its_table_s_line_before_anything_runs() {
    let dir = setup("radiation-bad");
    let table = dir.join("in/shape.csv");
    let refused = |csv: &str, expected: &str| {
        std::fs::write(&table, csv).unwrap();
        let out = despin(&["run", "in/panel.toml", "-o", "out"], &dir);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert_eq!(stderr(&out).trim(), format!("despin: {expected}"));
        assert!(!dir.join("out").exists(), "nothing written");
    };
    let shown = "in/shape.csv";
    refused(
        &SHAPE.replace("4,0,1,0,0,1,0,0.6,0.2,0.2", "4,0,1,0,0,1,0,0.9,0.2,0.2"),
        &format!("{shown}:5: facet 3: the absorbed, specular and diffuse fractions must sum to 1, got 1.3"),
    );
    refused(
        &SHAPE.replace("20,0,0,1,0,8,0", "20,0,0,2,0,8,0"),
        &format!("{shown}:9: facet 7: the normal must be a unit vector, got one of length 2"),
    );
    refused(
        &SHAPE.replace("20,0,0,1,0,8,0", "x,0,0,1,0,8,0"),
        &format!("{shown}:9: area_m2: row 7: `x` is not a number"),
    );
    // The table's columns, at the header's line or the row's (these were
    // "data did not match any variant of untagged enum FacetTable", at the
    // scenario's key).
    let columns = "area_m2, normal_x, normal_y, normal_z, centroid_x, centroid_y, centroid_z, absorbed, specular, diffuse, emissivity_front, emissivity_back";
    refused(
        &SHAPE.replace(",emissivity_back\n", ",emissivity_back,colour\n"),
        &format!("{shown}:2: colour: unknown column; the columns are {columns}"),
    );
    refused(
        "area_m2,normal_x,normal_y,normal_z,centroid_x,centroid_y,centroid_z,absorbed,specular\n4,1,0,0,1,0,0,0.8,0.2\n",
        &format!("{shown}:1: diffuse: the facet table needs this column (its columns are {columns})"),
    );
    refused(
        &SHAPE.replace("20,0,0,1,0,8,0", "20,0,,1,0,8,0"),
        &format!(
            "{shown}:9: normal_y: row 7: is empty; every row of the facet table gives area_m2, normal_x, normal_y, normal_z, centroid_x, centroid_y, centroid_z, absorbed, specular, diffuse"
        ),
    );
    // A key after the table is named at its line as written, not at its
    // line once the rows are in.
    std::fs::write(&table, SHAPE).unwrap();
    std::fs::write(dir.join("in/late.toml"), SCENARIO.replace("window_years = 0.001", "window_years = -1"))
        .unwrap();
    let out = despin(&["run", "in/late.toml", "-o", "out"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).starts_with("despin: in/late.toml:28: analysis.window_years: "), "{}", stderr(&out));
    std::fs::remove_file(&table).unwrap();
    let out = despin(&["run", "in/panel.toml", "-o", "out"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with(
            "despin: in/panel.toml:20: body.shape.facets: the facet table in/shape.csv: No such file"
        ),
        "{}",
        stderr(&out)
    );
}

/// A 2 m cube (quads) and a two-sided plate on an arm along +y, as an OBJ
/// file: the faces are on lines 12 to 18.
const OBJ: &str = "\
# a cube and a plate
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
g bus
usemtl grey
f 2 3 7 6
f 1 5 8 4
f 4 8 7 3
f 1 2 6 5
f 5 6 7 8
f 1 4 3 2
g panel
v -1 3 0
v 1 3 0
v 1 13 0
v -1 13 0
f -4/1/1 -3/2/1 -2/3/1 -1/4/1
";

#[test]
fn an_obj_file_is_written_into_the_campaign_and_its_faces_checked_at_their_lines() {
    let dir = setup("radiation-obj");
    let scenario = SCENARIO.replace(
        "kind = \"facets\"\nfacets = \"shape.csv\"\n",
        "kind = \"obj\"\nobj = \"shape.obj\"\nspecular = 0.2\ndiffuse = 0.2\nemissivity = 0.8\n\
         groups.panel = { specular = 0.15, diffuse = 0.05, emissivity = 0.8, back = { specular = 0.1, diffuse = 0.6, emissivity = 0.8 } }\n",
    );
    std::fs::write(dir.join("in/obj.toml"), &scenario).unwrap();
    std::fs::write(dir.join("in/shape.obj"), OBJ).unwrap();
    let out = despin(&["run", "in/obj.toml", "-o", "out", "--threads", "1"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let kept = std::fs::read_to_string(dir.join("out/scenario.toml")).unwrap();
    assert!(kept.contains("the 14 triangles of shape.obj, written in by despin"), "{kept}");
    assert!(
        kept.contains("{ group = \"panel\", v = [[-1.0, 3.0, 0.0], [1.0, 3.0, 0.0], [1.0, 13.0, 0.0]] }"),
        "{kept}"
    );
    let (runs, _) = read_table(&dir.join("out/runs.arrow"));
    assert!(strings(&runs, "status").iter().all(|s| s == "ok"));
    // The same shape as a facet table (setup's SHAPE: the same cube and
    // plate, the plate's optics the same) gives the same runs: the same
    // torques to rounding, so the same spin within the integrator's
    // tolerance over the run (a plate turned over would differ by tens of
    // percent).
    let out = despin(&["run", "in/panel.toml", "-o", "table", "--threads", "1"], &dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let (table, _) = read_table(&dir.join("table/runs.arrow"));
    assert_eq!(strings(&table, "status"), strings(&runs, "status"));
    let final_omega = |b: &arrow::array::RecordBatch| -> Vec<f64> {
        let c = b.column_by_name("final_omega_mean").unwrap();
        let c = c.as_any().downcast_ref::<arrow::array::Float64Array>().unwrap();
        c.values().to_vec()
    };
    for (a, b) in final_omega(&runs).iter().zip(final_omega(&table)) {
        assert!((a - b).abs() < 1e-4 * b.abs(), "{a} against {b}");
    }
    let refused = |obj: &str, expected: &str| {
        std::fs::write(dir.join("in/shape.obj"), obj).unwrap();
        let out = despin(&["run", "in/obj.toml", "-o", "bad"], &dir);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert_eq!(stderr(&out).trim(), format!("despin: {expected}"));
        assert!(!dir.join("bad").exists(), "nothing written");
    };
    refused(
        &OBJ.replace("f 1 5 8 4", "f 1 5 9 4"),
        "in/shape.obj:13: vertex 9 does not exist (8 vertices so far)",
    );
    refused(
        &OBJ.replace("f 5 6 7 8", "f 5 6 6"),
        "in/shape.obj:16: f: triangle 9: its corners are in a line (no area)",
    );
    refused(
        &OBJ.replace("g panel", "g plate"),
        "in/obj.toml:24: body.shape.groups.panel: no triangle of the OBJ file is in this group; its groups are bus, plate",
    );
    std::fs::remove_file(dir.join("in/shape.obj")).unwrap();
    let out = despin(&["run", "in/obj.toml", "-o", "bad"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out)
            .starts_with("despin: in/obj.toml:20: body.shape.obj: the OBJ file in/shape.obj: No such file"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn the_embedded_topex_scenario_reads_d_spose_s_shape_from_its_embedded_table() {
    let loaded = despin::load::load_scenario("topex-radiation").unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.text.contains("the 16 rows of topex-shape.csv, written in by despin"), "{}", loaded.text);
    let s = &loaded.scenario;
    assert_eq!((s.run_count(), s.group_count()), (32, 1));
    let run = s.run(0).unwrap();
    let shape = &run.body.shape;
    assert_eq!(shape.len(), 16);
    // D-SPOSE's areas: the bus's faces 4.71, 8.18 and 8.32 m^2, the array 25.5.
    let area = |f: &dyn Fn(&engine::radiation::Facet) -> bool| -> f64 {
        shape.iter().filter(|x| f(x)).map(|x| x.area_m2).sum()
    };
    assert!((area(&|f| f.normal[0] == 1.0) - 4.71).abs() < 0.01);
    assert!((area(&|f| f.normal[1] == 1.0) - 8.18).abs() < 0.01);
    assert!((area(&|f| f.normal[2] == 1.0) - 8.32).abs() < 0.01);
    assert!((area(&|f| f.normal[0] > 0.9 && f.normal[0] < 0.99) - 25.5).abs() < 0.01);
    run.params().expect("valid");
}

/// A rocket body with a smooth side: a campaign writes the same bytes in
/// every lane width, and spin-averaged about its axis its radiation torque
/// per orbit is a fine prism's (the average over a turn about another axis
/// is the engine's unit tests'; about an axis across the cylinder it
/// vanishes, by the symmetry of the swept body).
#[test]
fn a_smooth_cylinder_runs_alike_in_every_width_and_averaged_as_a_fine_prism() {
    let dir = setup("radiation-smooth-cylinder");
    let cylinder = "[body.shape]\nkind = \"cylinder\"\naxis = \"z\"\nradius_m = 1.2\nlength_m = 9\n\
                    com_offset_m = 0.8\nsegments = \"smooth\"\nspecular = 0.2\ndiffuse = 0.3\nemissivity = 0.8\n";
    let text = SCENARIO.replace("[body.shape]\nkind = \"facets\"\nfacets = \"shape.csv\"\n", cylinder);
    assert!(text.contains("\"smooth\""));
    std::fs::write(dir.join("in/smooth.toml"), &text).unwrap();
    for (out, lanes) in [("one", "1"), ("widest", "auto")] {
        let done = despin(&["run", "in/smooth.toml", "-o", out, "--lanes", lanes], &dir);
        assert!(done.status.success(), "{}", stderr(&done));
    }
    let one = std::fs::read(dir.join("one/runs.arrow")).unwrap();
    assert_eq!(one, std::fs::read(dir.join("widest/runs.arrow")).unwrap(), "every width, the same bytes");
    assert_eq!(strings(&read_table(&dir.join("one/runs.arrow")).0, "status"), vec!["ok"; 6]);
    // Spun fast about body z, its axis, averaged to the end: the side's
    // torque against a 400-sided prism's in closed form (the orbits'
    // trapezoids over other steps: 2e-3).
    let fast = |segments: &str| {
        text.replace("omega_deg_s = 0.5", "omega_deg_s = 20").replace("\"smooth\"", segments)
            + "[integrator]\naveraging = \"auto\"\n"
    };
    let mut rms = Vec::new();
    for (name, segments) in [("smooth", "\"smooth\""), ("prism", "400")] {
        std::fs::write(dir.join(format!("in/{name}-fast.toml")), fast(segments)).unwrap();
        let orbits = format!("{name}-o.arrow");
        let args = [
            "simulate",
            &format!("in/{name}-fast.toml"),
            "-o",
            &format!("{name}.arrow"),
            "--orbits",
            &orbits,
            "--torques",
        ];
        let done = despin(&args, &dir);
        assert!(done.status.success(), "{}", stderr(&done));
        let o = read_table(&dir.join(&orbits)).0;
        let column = o.column_by_name("torque_radiation_rms").unwrap();
        let column = column.as_any().downcast_ref::<arrow::array::Float32Array>().unwrap();
        rms.push(column.values().to_vec());
    }
    assert_eq!(rms[0].len(), rms[1].len());
    assert!(rms[0].len() > 10);
    for (smooth, prism) in rms[0].iter().zip(&rms[1]) {
        assert!(*smooth > 1e-5 && (smooth - prism).abs() < 2e-3 * prism, "{smooth} against {prism}");
    }
}
