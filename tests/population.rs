//! Populations end to end: an objects table (CSV or Arrow) read beside its
//! scenario and written into the campaign's scenario text; every table
//! grouped by object with its name; the population summary; bad rows
//! refused at their file, line and column; shards merging to the same
//! bytes.

mod common;

use std::path::Path;
use std::sync::Arc;

use analysis::runs::read_runs;
use arrow::array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Schema};
use common::{counts, despin, read_table, reals, strings, temp_dir};

const TABLE: &str = "\
# three objects, the second a box, the third given its moments
id,name,class,altitude_km,inclination_deg,mass_kg,length_m,diameter_m,size_x_m,size_y_m,size_z_m,inertia_x_kg_m2,inertia_y_kg_m2,inertia_z_kg_m2,moment_a_m2
s1,Stage one,stage,780,74,1400,6.5,2.4,,,,,,,1
b1,\"Bus, large\",satellite,700,98.2,3000,,,4,2.5,2,,,,10
t1,Typical,satellite,770,98.3,,,,,,,2750,2570,4070,10
";

/// A population of TABLE's objects, 3 draws each, about 0.4 years.
const SCENARIO: &str = r#"name = "pop"
seed = 3
horizon_years = 0.4
sample_interval_days = 2
[sampling]
design = "monte-carlo"
[population]
objects = "objects.csv"
draws_per_object = 3
[orbit]
altitude_km = 800
inclination_deg = 98
u0_deg = { uniform = [0, 360] }
[body]
inertia_kg_m2 = [{ relative_normal = 0.1 }, { relative_normal = 0.1 }, { relative_normal = 0.1 }]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 2e6
[body.residual_moment]
magnitude_a_m2 = { relative_lognormal = 0.5 }
direction = "isotropic"
[initial]
omega_deg_s = 1
direction = "isotropic"
[analysis]
window_years = 0.1
report_years = [0.2]
[integrator]
averaging = "off"
"#;

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

fn setup(name: &str) -> common::TempDir {
    let dir = temp_dir(name);
    std::fs::create_dir_all(dir.join("in")).unwrap();
    std::fs::write(dir.join("in/pop.toml"), SCENARIO).unwrap();
    std::fs::write(dir.join("in/objects.csv"), TABLE).unwrap();
    dir
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_population_runs_from_its_table_and_every_table_names_its_objects() {
    let dir = setup("population-csv");
    // The table is found beside the scenario, not in the working directory.
    ok(&despin(&["run", "in/pop.toml", "-o", "out", "--threads", "2"], &dir));
    let out = dir.join("out");
    // The campaign's scenario holds the rows: it stands alone.
    let kept = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(kept.contains("objects = [  # the 3 rows of objects.csv, written in by despin"), "{kept}");
    assert!(
        kept.contains("{ id = \"b1\", name = \"Bus, large\", class = \"satellite\", altitude_km = 700.0"),
        "{kept}"
    );
    let (rows, meta) = read_runs(&out.join("runs.arrow")).unwrap();
    assert_eq!(meta["despin.scenario"], kept);
    assert_eq!(
        meta["despin.objects"],
        "s1\tStage one\tstage\nb1\tBus, large\tsatellite\nt1\tTypical\tsatellite"
    );
    assert_eq!(rows.len(), 9);
    let groups: Vec<&str> = rows.iter().map(|r| r.group.as_str()).collect();
    assert_eq!(groups, ["s1", "b1", "t1", "s1", "b1", "t1", "s1", "b1", "t1"]);
    assert_eq!(rows[1].altitude_km, 700.0);
    // The box: J_z = m (x^2 + y^2) / 12 = 3000 * 22.25 / 12, spread by 10%.
    let jz = rows.iter().filter(|r| r.group == "b1").map(|r| r.inertia[2]);
    assert!(jz.clone().all(|j| (j / 5562.5 - 1.0).abs() < 0.5), "{:?}", jz.collect::<Vec<_>>());

    // Every grouped table has the object's name and class beside its id.
    let (regimes, _) = read_table(&out.join("regimes.arrow"));
    assert_eq!(&strings(&regimes, "group")[..3], ["s1", "s1", "s1"]);
    let names = strings(&regimes, "name");
    assert_eq!(names.iter().filter(|n| *n == "Bus, large").count(), 7, "one row per regime");
    assert_eq!(names.last().unwrap(), "", "all runs: no name");
    for table in ["regimes_over_time.arrow", "deceleration.arrow", "final_regime_times.arrow"] {
        let (t, _) = read_table(&out.join(table));
        assert_eq!(t.schema().field(1).name(), "name", "{table}");
        assert_eq!(t.schema().field(2).name(), "class", "{table}");
    }
    // The population summary: at each time, the expected number of objects
    // in each regime is the sum of the objects' probabilities.
    let (over, _) = read_table(&out.join("regimes_over_time.arrow"));
    let (population, _) = read_table(&out.join("population.arrow"));
    let (t, regime, expected) = (
        reals(&population, "t_years"),
        strings(&population, "regime"),
        reals(&population, "expected_objects"),
    );
    let (low, high) = (reals(&population, "expected_low"), reals(&population, "expected_high"));
    let (count_low, count_high) = (counts(&population, "count_low"), counts(&population, "count_high"));
    assert_eq!(t.len(), 2 * 7, "0.2 years and the horizon, every regime");
    let (og, ot, or, op) = (
        strings(&over, "group"),
        reals(&over, "t_years"),
        strings(&over, "regime"),
        reals(&over, "probability"),
    );
    let mut total = 0.0;
    for k in 0..t.len() {
        let sum: f64 = (0..og.len())
            .filter(|&i| og[i] != "all" && ot[i] == t[k] && or[i] == regime[k])
            .map(|i| op[i].unwrap_or(0.0))
            .sum();
        assert!((expected[k].unwrap() - sum).abs() < 1e-12, "{} {}", t[k].unwrap(), regime[k]);
        assert!(low[k].unwrap() <= sum && sum <= high[k].unwrap() && high[k].unwrap() <= 3.0);
        assert!(
            count_low[k] as f64 <= sum.ceil() && sum.floor() <= count_high[k] as f64 && count_high[k] <= 3
        );
        if t[k] == Some(0.4) || (t[k].unwrap() - 0.4).abs() < 1e-9 {
            total += expected[k].unwrap();
        }
    }
    assert!((total - 3.0).abs() < 1e-12, "the objects add up: {total}");
    assert!(counts(&population, "objects").iter().all(|n| *n == 3));
    let report = String::from_utf8_lossy(&despin(&["analyze", "out"], &dir).stdout).into_owned();
    assert!(report.contains("Population (3 objects): expected number in each regime"), "{report}");
    assert!(!out.join("rank_correlations.arrow").exists(), "no correlations across objects");
    let again = |name: &str| std::fs::read(out.join(name)).unwrap();
    let before = again("population.arrow");
    ok(&despin(&["analyze", "out"], &dir));
    assert_eq!(before, again("population.arrow"));

    // The kept scenario runs again, without the table, to the same bytes.
    std::fs::remove_file(dir.join("in/objects.csv")).unwrap();
    ok(&despin(&["run", "out/scenario.toml", "-o", "again", "--threads", "1"], &dir));
    assert_eq!(again("runs.arrow"), std::fs::read(dir.join("again/runs.arrow")).unwrap());

    // The figure: one row per object.
    ok(&despin(&["plot", "out", "--format", "png"], &dir));
    let png = std::fs::read(out.join("figures/population.png")).unwrap();
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (1200, 50 + 64 * 3 + 110));
}

fn arrow_table(path: &Path) {
    let text = |v: &[&str]| Arc::new(StringArray::from(v.to_vec())) as ArrayRef;
    let num = |v: &[Option<f64>]| Arc::new(Float64Array::from(v.to_vec())) as ArrayRef;
    let columns: Vec<(&str, ArrayRef)> = vec![
        ("id", text(&["s1", "b1", "t1"])),
        ("name", text(&["Stage one", "Bus, large", "Typical"])),
        ("class", text(&["stage", "satellite", "satellite"])),
        ("altitude_km", num(&[Some(780.0), Some(700.0), Some(770.0)])),
        ("inclination_deg", num(&[Some(74.0), Some(98.2), Some(98.3)])),
        ("mass_kg", num(&[Some(1400.0), Some(3000.0), None])),
        ("length_m", num(&[Some(6.5), None, None])),
        ("diameter_m", num(&[Some(2.4), None, None])),
        ("size_x_m", num(&[None, Some(4.0), None])),
        ("size_y_m", num(&[None, Some(2.5), None])),
        ("size_z_m", num(&[None, Some(2.0), None])),
        ("inertia_x_kg_m2", num(&[None, None, Some(2750.0)])),
        ("inertia_y_kg_m2", num(&[None, None, Some(2570.0)])),
        ("inertia_z_kg_m2", num(&[None, None, Some(4070.0)])),
        ("moment_a_m2", num(&[Some(1.0), Some(10.0), Some(10.0)])),
    ];
    let schema = Arc::new(Schema::new(
        columns.iter().map(|(n, a)| Field::new(*n, a.data_type().clone(), true)).collect::<Vec<_>>(),
    ));
    let batch = RecordBatch::try_new(schema.clone(), columns.into_iter().map(|(_, a)| a).collect()).unwrap();
    let mut w =
        arrow::ipc::writer::FileWriter::try_new(std::fs::File::create(path).unwrap(), &schema).unwrap();
    w.write(&batch).unwrap();
    w.finish().unwrap();
    assert_eq!(batch.column(0).data_type(), &DataType::Utf8);
    // The same table as Parquet, Snappy-compressed (pyarrow's default).
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .build();
    let file = std::fs::File::create(path.with_extension("parquet")).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(file, schema, Some(props)).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
}

#[test]
fn an_arrow_table_gives_the_runs_of_the_same_csv_table_and_shards_merge_to_the_same_bytes() {
    let dir = setup("population-arrow");
    arrow_table(&dir.join("in/objects.arrow"));
    std::fs::write(dir.join("in/arrow.toml"), SCENARIO.replace("objects.csv", "objects.arrow")).unwrap();
    ok(&despin(&["run", "in/pop.toml", "-o", "csv", "--threads", "2"], &dir));
    ok(&despin(&["run", "in/arrow.toml", "-o", "arrow", "--threads", "2"], &dir));
    let (csv, _) = read_runs(&dir.join("csv/runs.arrow")).unwrap();
    let (arrow, _) = read_runs(&dir.join("arrow/runs.arrow")).unwrap();
    assert_eq!(csv, arrow);
    // And a Parquet table; a file cut short is refused, named.
    std::fs::write(dir.join("in/parquet.toml"), SCENARIO.replace("objects.csv", "objects.parquet")).unwrap();
    ok(&despin(&["run", "in/parquet.toml", "-o", "parquet", "--threads", "2"], &dir));
    assert_eq!(csv, read_runs(&dir.join("parquet/runs.arrow")).unwrap().0);
    let whole = std::fs::read(dir.join("in/objects.parquet")).unwrap();
    std::fs::write(dir.join("in/objects.parquet"), &whole[..whole.len() / 2]).unwrap();
    let out = despin(&["run", "in/parquet.toml", "-o", "cut"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let said = stderr(&out);
    assert!(said.contains("objects.parquet: not a Parquet file despin reads"), "{said}");
    assert!(!dir.join("cut").exists());
    // Shards of a population merge to the unsharded bytes.
    for k in ["1/2", "2/2"] {
        let shard = format!("shard{}", &k[..1]);
        ok(&despin(&["run", "in/pop.toml", "-o", &shard, "--shard", k, "--threads", "1"], &dir));
    }
    ok(&despin(&["merge", "-o", "merged", "shard1", "shard2"], &dir));
    for table in ["runs.arrow", "population.arrow", "regimes.arrow"] {
        assert_eq!(
            std::fs::read(dir.join("csv").join(table)).unwrap(),
            std::fs::read(dir.join("merged").join(table)).unwrap(),
            "{table}"
        );
    }
}

#[test]
fn a_bad_row_is_refused_at_its_file_line_and_column_before_anything_runs() {
    let dir = setup("population-bad");
    let table = dir.join("in/objects.csv");
    let shown = table.display().to_string().replace(&format!("{}/", dir.display()), "");
    let refused = |csv: &str, expected: &str| {
        std::fs::write(&table, csv).unwrap();
        let out = despin(&["run", "in/pop.toml", "-o", "out"], &dir);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert_eq!(stderr(&out).trim(), format!("despin: {expected}"));
        assert!(!dir.join("out").exists(), "nothing written");
    };
    refused(
        &TABLE.replace("700,98.2", "-5,98.2"),
        &format!("{shown}:4: altitude_km: row 2 (b1): must be above the surface, got -5 km"),
    );
    refused(
        &TABLE.replace("700,98.2", "high,98.2"),
        &format!("{shown}:4: altitude_km: row 2: `high` is not a number"),
    );
    refused(
        &TABLE.replace("780,74,1400", "780,74,-1400"),
        &format!("{shown}:3: mass_kg: row 1 (s1): must be > 0, got -1400"),
    );
    refused(
        &TABLE.replace(",1400,6.5,2.4,", ",1400,6.5,,"),
        &format!("{shown}:3: diameter_m: row 1 (s1): a cylinder needs length_m and diameter_m"),
    );
    refused(
        &TABLE.replace("2750,2570,4070", "2750,2570,9000"),
        &format!(
            "{shown}:5: inertia_x_kg_m2: row 3 (t1): the row's body: principal moments [2750, 2570, 9000] kg m^2 break the triangle inequality: each must be at most the sum of the other two"
        ),
    );
    refused(
        &TABLE.replace("780,74", "nan,74"),
        &format!("{shown}:3: altitude_km: row 1: must be a finite number, got nan"),
    );
    refused(&TABLE.replace("id,name", "ident,name"), &format!("{shown}: id: the table needs an id column"));
    // The header's faults, at the header's line (after the comment).
    refused(
        &TABLE.replace(",moment_a_m2", ",altitude_km"),
        &format!("{shown}:2: altitude_km: is the name of two columns (4 and 15)"),
    );
    refused(&TABLE.replace(",moment_a_m2", ","), &format!("{shown}:2: column 15 of the header has no name"));
    refused(
        &TABLE.replace(",moment_a_m2", ",moment_a_m3"),
        &format!(
            "{shown}:3: moment_a_m3: row 1 (s1): unknown column; the columns are id, name, class, epoch, altitude_km, inclination_deg, raan_deg, u0_deg, inertia_x_kg_m2, inertia_y_kg_m2, inertia_z_kg_m2, mass_kg, size_x_m, size_y_m, size_z_m, length_m, diameter_m, tensor_scale_s_m4, tensor_x_s_m4, tensor_y_s_m4, tensor_z_s_m4, moment_a_m2, omega_deg_s, spin_ra_deg, spin_dec_deg, nutation_deg, nutation_azimuth_deg, panel_tilt_deg, com_offset_m, specular, diffuse, panel_specular, panel_diffuse"
        ),
    );
    std::fs::remove_file(&table).unwrap();
    let out = despin(&["run", "in/pop.toml", "-o", "out"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with(
            "despin: in/pop.toml:8: population.objects: the objects table in/objects.csv: No such file"
        ),
        "{}",
        stderr(&out)
    );
}

#[test]
fn the_embedded_population_reads_its_embedded_table() {
    let loaded = despin::load::load_scenario("leo-population").unwrap();
    let s = &loaded.scenario;
    assert_eq!(s.objects().len(), 12);
    assert_eq!((s.run_count(), s.group_count()), (12 * 16, 12));
    let classes: std::collections::BTreeSet<&str> = s.objects().iter().map(|o| o.class.as_str()).collect();
    assert_eq!(classes.into_iter().collect::<Vec<_>>(), ["EO satellite", "SL-16", "SL-8"]);
    assert!(
        loaded.text.contains("written in by despin")
            && !loaded.text.contains("objects = \"leo-objects.csv\"")
    );
    // Under the real field, at each object's own epoch (Envisat's 2013,
    // the others' 2025), evaluated by the ephemeris.
    for id in 0..s.run_count() {
        let run = s.run(id).unwrap();
        let igrf = run.field.igrf.as_ref().expect("IGRF-14");
        assert_eq!((igrf.degree, igrf.evaluation), (13, engine::field::IgrfEvaluation::Ephemeris));
        let epoch = run.elements.epoch.as_deref().expect("an epoch");
        assert_eq!(igrf.epoch, epoch);
        let envisat = s.objects()[(id % 12) as usize].id == "envisat";
        assert_eq!(epoch.starts_with("2013-06-01"), envisat, "run {id}: {epoch}");
    }
    // `despin scenarios --show` prints the table too.
    let out = despin(&["scenarios", "--show", "leo-objects.csv"], &std::env::temp_dir());
    assert!(String::from_utf8_lossy(&out.stdout).contains("sl16-a,SL-16 (Zenit-2 stage) A"));
}

#[test]
fn the_embedded_rocket_bodies_are_their_rows_cylinders_along_x_with_and_without_radiation() {
    let loaded = despin::load::load_scenario("leo-rocket-bodies").unwrap();
    let s = &loaded.scenario;
    assert_eq!((s.objects().len(), s.run_count(), s.group_count()), (8, 8 * 16, 8));
    let off = despin::load::from_text(&loaded.text.replace("radiation = true", "radiation = false"), "off")
        .unwrap();
    for id in 0..s.run_count() {
        let run = s.run(id).unwrap();
        let object = &s.objects()[(id % 8) as usize];
        let (radius, length, offset) =
            if object.class == "SL-16" { (1.95, 11.0, 0.75) } else { (1.2, 6.5, 0.45) };
        // Smooth: the side along x in closed form, the caps two round
        // facets on it; the centre of mass off the middle along x within
        // 50% of the row's offset.
        let f = &run.body.shape;
        assert_eq!(f.len(), 2);
        let circle = std::f64::consts::PI * radius * radius;
        assert!(f.iter().all(|cap| (cap.area_m2 - circle).abs() < 1e-9), "{}: {f:?}", object.id);
        let (top, bottom) = (f[0].centroid_m[0], f[1].centroid_m[0]);
        assert!((top - bottom - length).abs() < 1e-9 && f[0].normal == [1.0, 0.0, 0.0]);
        let shift = -(top + bottom) / 2.0;
        assert!(shift >= 0.5 * offset && shift <= 1.5 * offset, "{}: {shift}", object.id);
        let [side] = run.body.sides[..] else { panic!("one smooth side: {:?}", run.body.sides) };
        assert_eq!((side.axis, side.radius_m, side.length_m), ([1.0, 0.0, 0.0], radius, length));
        assert!((side.offset_m + shift).abs() < 1e-9, "the side's middle where the caps' is");
        assert!(run.switches.radiation);
        assert_eq!(run.field.igrf.as_ref().map(|f| f.degree), Some(13));
        // The same inputs with radiation off.
        let plain = off.scenario.run(id).unwrap();
        assert!(!plain.switches.radiation);
        assert_eq!(
            (&plain.factors, plain.body.inertia, plain.initial_state),
            (&run.factors, run.body.inertia, run.initial_state)
        );
    }
    let out = despin(&["scenarios", "--show", "rocket-bodies.csv"], &std::env::temp_dir());
    assert!(String::from_utf8_lossy(&out.stdout).contains("com_offset_m"));
}

#[test]
fn the_embedded_geodetic_spheres_brake_as_measured_with_their_analytic_tensors() {
    let loaded = despin::load::load_scenario("geodetic-spheres").unwrap();
    let s = &loaded.scenario;
    let ids: Vec<&str> = s.objects().iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["lageos-2", "lares", "ajisai", "stella"]);
    for id in 0..s.run_count() {
        let run = s.run(id).unwrap();
        let j = run.body.inertia;
        assert!(j.x == j.y && (j.z / j.x - 1.0).abs() < 0.1, "a near-sphere spun about z: {j}");
        let f = run.body.magnetic_tensor;
        assert!(f[(0, 0)] == f[(2, 2)] && f[(0, 1)] == 0.0, "a sphere's tensor");
        assert!(run.config.averaging.is_some() && run.body.residual_moment.norm() == 0.0);
    }
    // The rows' tensors are the aluminium shells' closed forms.
    let tensor = |id: u64| s.run(id).unwrap().body.magnetic_tensor[(0, 0)];
    assert!((engine::averaged::sphere_tensor(2.459e7, 0.285, 0.30) / tensor(0) - 1.0).abs() < 1e-3);
    assert!((engine::averaged::sphere_tensor(2.459e7, 0.172, 0.182) / tensor(1) - 1.0).abs() < 0.02);
    // Stella's, two layers: a uranium core of 7.5 cm in an Al-Mg sphere.
    let layered = engine::averaged::sphere_tensor(3.6e6, 0.0, 0.075)
        + engine::averaged::sphere_tensor(2.0e7, 0.075, 0.12);
    assert!((layered / tensor(3) - 1.0).abs() < 2e-3, "{layered}");
    // Its axis is not in the sources: drawn, run by run.
    assert!((s.run(3).unwrap().rho0_deg - s.run(7).unwrap().rho0_deg).abs() > 1.0);
    // The measured axis: Ajisai's sits 131.9 deg from its orbit normal.
    assert!((s.run(2).unwrap().rho0_deg - 131.92).abs() < 0.01);
    // Run as a user would: each e-folding time within 5% of the measured
    // one (LAGEOS-2 about 803 days, LARES 310.1, Ajisai 25,040), but
    // Stella's: its structure read as continuous conductors brakes it in
    // 16-19 days against 231.9 measured (docs/results.md says why).
    let dir = temp_dir("geodetic-spheres");
    ok(&despin(&["run", "geodetic-spheres", "-o", "out"], &dir));
    let (runs, _) = read_table(&dir.join("out/runs.arrow"));
    let groups = strings(&runs, "group");
    let efold = reals(&runs, "deceleration_efold_days");
    for (group, measured) in [("lageos-2", 803.0), ("lares", 310.1), ("ajisai", 25040.0)] {
        for (g, e) in groups.iter().zip(&efold) {
            if g == group {
                let e = e.expect("a fitted e-folding time");
                assert!((e / measured - 1.0).abs() < 0.05, "{group}: {e} days against {measured}");
            }
        }
    }
    let stella: Vec<f64> =
        groups.iter().zip(&efold).filter(|(g, _)| *g == "stella").map(|(_, e)| e.expect("fitted")).collect();
    assert_eq!(stella.len(), 4);
    assert!(stella.iter().all(|e| (14.0..22.0).contains(e)), "Stella: {stella:?} days");
}

#[test]
fn a_population_grows_per_object_and_equals_the_larger_one_from_the_start() {
    let dir = setup("population-grow");
    std::fs::write(
        dir.join("in/five.toml"),
        SCENARIO.replace("draws_per_object = 3", "draws_per_object = 5"),
    )
    .unwrap();
    ok(&despin(&["run", "in/pop.toml", "-o", "grown", "--chunk", "4"], &dir));
    let wrong = despin(&["extend", "grown", "--runs", "15"], &dir);
    assert_eq!(wrong.status.code(), Some(2));
    assert_eq!(stderr(&wrong).trim(), "despin: grown is a population: give --draws-per-object N (it has 3)");
    ok(&despin(&["extend", "grown", "--draws-per-object", "5"], &dir));
    ok(&despin(&["run", "in/five.toml", "-o", "fresh", "--chunk", "4"], &dir));
    for f in ["scenario.toml", "runs.arrow", "regimes.arrow", "population.arrow", "regimes_over_time.arrow"] {
        assert_eq!(
            std::fs::read(dir.join("grown").join(f)).unwrap(),
            std::fs::read(dir.join("fresh").join(f)).unwrap(),
            "{f}"
        );
    }
    // Precision rounds grow every object's draws together.
    let rounds = SCENARIO.replace("[sampling]\n", "[sampling]\ntarget_halfwidth = 0.2\nmax_runs = 60\n");
    std::fs::write(dir.join("in/rounds.toml"), rounds).unwrap();
    let out = despin(&["run", "in/rounds.toml", "-o", "rounds"], &dir);
    ok(&out);
    let log = stderr(&out);
    assert!(log.contains("despin: round 1: 3 draws per object (9 runs), widest 95% half-width"), "{log}");
    // 3 draws are too few for 0.2; twice as many (0.28^2 / 0.2^2) are enough.
    assert!(
        log.contains("despin: round 2: 6 draws per object (18 runs), widest 95% half-width 0.1952"),
        "{log}"
    );
    let (rows, _) = read_runs(&dir.join("rounds/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 18);
    assert!(despin::campaign::grow::widest_halfwidth(&rows).0 <= 0.2);
}

#[test]
fn a_population_runs_as_a_slurm_array_without_its_table() {
    let dir = setup("population-slurm");
    ok(&despin(&["run", "in/pop.toml", "-o", "plain"], &dir));
    ok(&despin(&["slurm", "in/pop.toml", "-o", "c", "--tasks", "2"], &dir));
    let kept = std::fs::read_to_string(dir.join("c/scenario.toml")).unwrap();
    assert!(kept.contains("written in by despin"), "{kept}");
    // The array tasks read the copy alone: the table may be gone.
    std::fs::remove_file(dir.join("in/objects.csv")).unwrap();
    for k in 1..=2 {
        let (shard, out) = (format!("{k}/2"), format!("c/shards/shard-{k}"));
        ok(&despin(&["run", "c/scenario.toml", "-o", &out, "--shard", &shard, "--resume"], &dir));
    }
    ok(&despin(&["merge", "-o", "c", "c/shards/shard-1", "c/shards/shard-2"], &dir));
    for table in ["runs.arrow", "regimes.arrow", "population.arrow"] {
        assert_eq!(
            std::fs::read(dir.join("plain").join(table)).unwrap(),
            std::fs::read(dir.join("c").join(table)).unwrap(),
            "{table}"
        );
    }
}
