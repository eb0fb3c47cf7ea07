//! Results stand alone: a campaign stays analysable from runs.arrow alone,
//! correctly, when its scenario file is gone and the text in its metadata
//! would expand differently (a later despin's rules); a runs file that
//! cannot be read as this despin's format is refused, never re-paired.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::Schema;
use arrow::ipc::reader::FileReader;
use arrow::ipc::writer::FileWriter;
use common::{TYPICAL, despin, temp_dir};

fn monte_carlo() -> String {
    format!(
        r#"name = "alone"
seed = 3
horizon_years = 0.05
[sampling]
design = "monte-carlo"
runs = 24
{}
[initial]
omega_deg_s = {{ uniform = [1.5, 2.5] }}
direction = "isotropic"
"#,
        TYPICAL
            .replace("altitude_km = 770", "altitude_km = { uniform = [700, 900] }")
            .replace("direction = \"x\"", "direction = \"isotropic\"")
    )
}

fn saltelli() -> String {
    monte_carlo().replace("monte-carlo", "saltelli").replace("runs = 24", "runs = 8")
}

/// The batches of an Arrow file (metadata and all).
fn batches(path: &Path) -> Vec<RecordBatch> {
    let reader = FileReader::try_new(std::fs::File::open(path).unwrap(), None).unwrap();
    reader.map(Result::unwrap).collect()
}

/// Rewrites an Arrow file with its schema metadata edited by `edit` and
/// the columns named in `drop` left out.
fn rewrite(path: &Path, edit: impl Fn(&mut HashMap<String, String>), drop: &[&str]) {
    let old = batches(path);
    let schema = old[0].schema();
    let keep: Vec<usize> =
        (0..schema.fields().len()).filter(|&i| !drop.contains(&schema.field(i).name().as_str())).collect();
    let mut metadata: HashMap<String, String> = schema.metadata().clone().into_iter().collect();
    edit(&mut metadata);
    let projected = schema.project(&keep).unwrap();
    let schema = Arc::new(Schema::new(projected.fields().clone()).with_metadata(metadata));
    let mut writer = FileWriter::try_new(std::fs::File::create(path).unwrap(), &schema).unwrap();
    for b in old {
        writer
            .write(
                &RecordBatch::try_new(schema.clone(), b.project(&keep).unwrap().columns().to_vec()).unwrap(),
            )
            .unwrap();
    }
    writer.finish().unwrap();
}

/// The columns of every batch of a table (its metadata left aside).
fn contents(path: &Path) -> Vec<Vec<arrow::array::ArrayRef>> {
    batches(path).iter().map(|b| b.columns().to_vec()).collect()
}

const TABLES: [&str; 4] =
    ["regimes.arrow", "regimes_over_time.arrow", "deceleration.arrow", "rank_correlations.arrow"];

#[test]
fn a_campaign_whose_scenario_is_gone_and_would_expand_differently_is_analysed_from_runs_arrow_alone() {
    let dir = temp_dir("alone");
    std::fs::write(dir.join("mc.toml"), monte_carlo()).unwrap();
    std::fs::write(dir.join("salt.toml"), saltelli()).unwrap();
    let out = despin(&["run", "mc.toml", "-o", "mc"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = despin(&["sensitivity", "salt.toml", "-o", "salt"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    // runs.arrow carries the factors (a direction as a unit vector) and the
    // design position.
    let runs = batches(&dir.join("mc/runs.arrow"));
    let names: Vec<String> = runs[0].schema().fields().iter().map(|f| f.name().clone()).collect();
    for column in [
        "cell",
        "design_point",
        "saltelli_base",
        "orbit.altitude_km",
        "initial.omega_deg_s",
        "body.residual_moment.direction.x",
        "body.residual_moment.direction.z",
        "initial.direction.n",
        "initial.direction.h",
    ] {
        assert!(names.iter().any(|n| n == column), "{column} in {names:?}");
    }

    let before: Vec<_> = TABLES.iter().map(|t| contents(&dir.join("mc").join(t))).collect();
    let sensitivity = contents(&dir.join("salt/sensitivity.arrow"));
    // The scenario is gone; the text in the metadata now expands to other
    // runs (another seed and run count), or cannot be parsed at all.
    std::fs::remove_file(dir.join("mc.toml")).unwrap();
    std::fs::remove_file(dir.join("salt.toml")).unwrap();
    for d in ["mc", "salt"] {
        std::fs::remove_file(dir.join(d).join("scenario.toml")).unwrap();
        for t in TABLES.iter().chain(&["sensitivity.arrow"]) {
            let _ = std::fs::remove_file(dir.join(d).join(t));
        }
    }
    let other = monte_carlo().replace("seed = 3", "seed = 4").replace("runs = 24", "runs = 30");
    rewrite(&dir.join("mc/runs.arrow"), |m| drop(m.insert("despin.scenario".into(), other.clone())), &[]);
    rewrite(
        &dir.join("salt/runs.arrow"),
        |m| drop(m.insert("despin.scenario".into(), "[a later format".into())),
        &[],
    );

    let out = despin(&["analyze", "mc"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let after: Vec<_> = TABLES.iter().map(|t| contents(&dir.join("mc").join(t))).collect();
    assert_eq!(before, after, "the same tables from runs.arrow alone");
    let out = despin(&["analyze", "salt"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(sensitivity, contents(&dir.join("salt/sensitivity.arrow")), "the same Sobol' indices");
    let out = despin(&["plot", "mc"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_runs_file_of_another_format_is_refused_naming_its_writer_and_what_is_missing() {
    let dir = temp_dir("formats");
    std::fs::write(dir.join("mc.toml"), monte_carlo().replace("runs = 24", "runs = 4")).unwrap();
    let out = despin(&["run", "mc.toml", "-o", "mc"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let runs = dir.join("mc/runs.arrow");
    let pristine = std::fs::read(&runs).unwrap();
    let version = env!("CARGO_PKG_VERSION");
    type Edit<'a> = &'a dyn Fn(&mut HashMap<String, String>);
    let cases: [(Edit, &[&str], String); 6] = [
        (
            &|m| {
                m.remove("despin.runs_format");
                m.insert("despin.version".into(), "0.3.0".into());
            },
            &["cell", "design_point"],
            "written by despin 0.3.0 in runs format 1, which lacks what despin".to_string(),
        ),
        (
            &|m| drop(m.insert("despin.runs_format".into(), "3".into())),
            &[],
            format!(
                "written by despin {version} in runs format 3; despin {version} reads runs format 2 only"
            ),
        ),
        (&|_| {}, &["cell"], format!("no column cell (written by despin {version})")),
        (&|_| {}, &["body.residual_moment.direction.y"], "not a unit vector".to_string()),
        // A window no campaign has: before anything lists 1e300 windows.
        (
            &|m| drop(m.insert("despin.window_days".into(), "1e-300".into())),
            &[],
            "run 0: horizon_days 18.2625 with windows of 1e-300 days: not a campaign's run".to_string(),
        ),
        // Windows that do not give the runs' regime_windows.
        (
            &|m| drop(m.insert("despin.window_days".into(), "1".into())),
            &[],
            "horizon_days 18.2625 makes 19 windows of 1.0 days, but regime_windows holds 1".to_string(),
        ),
    ];
    for (edit, drop, expected) in cases {
        std::fs::write(&runs, &pristine).unwrap();
        rewrite(&runs, edit, drop);
        for command in ["analyze", "plot"] {
            let out = despin(&[command, "mc"], &dir);
            assert_eq!(out.status.code(), Some(2), "{command} {drop:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains("mc/runs.arrow: ") && err.contains(&expected), "{command}: {err}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A table file's schema (with its metadata) and its rows in one batch.
fn table(path: &Path) -> RecordBatch {
    let (schema, batches) = analysis::io::read_table(path).unwrap();
    arrow::compute::concat_batches(&schema, &batches).unwrap()
}

#[test]
fn tables_are_written_as_parquet_with_the_same_columns_and_provenance() {
    let dir = temp_dir("parquet");
    std::fs::write(dir.join("s.toml"), saltelli()).unwrap();
    let out = despin(&["sensitivity", "s.toml", "-o", "c", "--format", "both"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let c = dir.join("c");
    let names = ["runs", "regimes", "regimes_over_time", "deceleration", "final_regime_times", "sensitivity"];
    for name in names {
        let arrow = table(&c.join(format!("{name}.arrow")));
        let parquet = table(&c.join(format!("{name}.parquet")));
        // The same schema (types, nullability, and the provenance in its
        // metadata) and the same values.
        assert_eq!(parquet, arrow, "{name}");
        assert_eq!(parquet.schema().metadata()["despin.seed"], "3", "{name}");
    }
    let regimes = table(&c.join("regimes.parquet"));
    // Parquet alone: the tables move to .parquet, with no stale .arrow
    // twin; runs.arrow, the campaign's record, stays, and so the campaign
    // can be analysed again.
    let out = despin(&["analyze", "c", "--format", "parquet"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("regimes.parquet"));
    for name in names.iter().skip(1) {
        assert!(!c.join(format!("{name}.arrow")).exists(), "{name}.arrow is left");
        assert!(c.join(format!("{name}.parquet")).is_file(), "{name}.parquet");
    }
    assert_eq!(table(&c.join("regimes.parquet")), regimes);
    assert!(c.join("runs.arrow").is_file() && c.join("runs.parquet").is_file());
    // A figure of the sensitivity study from its Parquet file.
    let out = despin(&["plot", "c", "--format", "svg"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(c.join("figures/sensitivity.svg").is_file());

    // One run as Parquet, by the output's name, and drawn from it.
    let out = despin(&["simulate", "s.toml", "-o", "t.parquet", "--orbits", "o.parquet", "--plots"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("t.svg").is_file() && !dir.join("t.arrow").exists());
    let t = table(&dir.join("t.parquet"));
    assert_eq!(t.schema().field(0).name(), "t_days");
    assert_eq!(t.schema().metadata()["despin.run_id"], "0");
    assert!(table(&dir.join("o.parquet")).num_rows() > 10);

    let out = despin(&["analyze", "c", "--format", "csv"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown table format 'csv': expected arrow, parquet or both"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
