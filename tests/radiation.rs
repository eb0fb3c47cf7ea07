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
