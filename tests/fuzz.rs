//! Bad input to every reader, generated: mutated scenario texts, and
//! truncated or bit-flipped Arrow files given to `analyze` and `plot`.
//! Whatever the bytes, a reader returns an input error naming the file
//! (exit status 2 on the command line), or reads what is still a valid
//! file; it never panics and never blames the run.

mod common;

use std::path::Path;
use std::sync::OnceLock;

use common::{despin, temp_dir};
use despin::Failure;
use proptest::prelude::*;

/// A scenario that uses most of the format.
const SCENARIO: &str = r#"name = "fuzz"
seed = 2
horizon_years = 0.02
sample_interval_days = 1
[sampling]
design = "monte-carlo"
runs = 6
[orbit]
altitude_km = { uniform = [700, 800] }
inclination_deg = 98.3
[body]
inertia_kg_m2 = [2750, { normal = { mean = 2570, sd = 10 } }, 4070]
[body.magnetic_tensor]
kind = "diagonal"
diagonal_s_m4 = [6e4, 6.5e4, { log_uniform = [5e4, 9e4] }]
orientation = "random"
[body.residual_moment]
magnitude_a_m2 = { levels = [0, 10] }
direction = "isotropic"
[initial]
omega_deg_s = 2.0
direction = { fibonacci = 3 }
[model]
dipole = "tilted"
[analysis]
window_years = 0.005
report_years = [0.01]
[output]
trajectories = [1]
"#;

/// A finished campaign, made once for all cases: (its directory, the
/// bytes of its runs.arrow). A static is never dropped, so the directory
/// is removed when the test process exits.
fn campaign() -> &'static (common::TempDir, Vec<u8>) {
    static CAMPAIGN: OnceLock<(common::TempDir, Vec<u8>)> = OnceLock::new();
    extern "C" fn remove_campaign() {
        if let Some((dir, _)) = CAMPAIGN.get() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
    CAMPAIGN.get_or_init(|| {
        // SAFETY: registers a plain function with no arguments to run at exit.
        unsafe { libc::atexit(remove_campaign) };
        let dir = temp_dir("fuzz-campaign");
        std::fs::write(dir.join("s.toml"), SCENARIO).unwrap();
        let out = despin(&["run", "s.toml", "-o", "c"], &dir);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let bytes = std::fs::read(dir.join("c/runs.arrow")).unwrap();
        (dir, bytes)
    })
}

/// `text` with `edits` applied: each replaces a span by a fragment that
/// often breaks TOML or the scenario's rules.
fn mutate(text: &str, edits: &[(usize, usize, usize)]) -> String {
    const FRAGMENTS: [&str; 16] = [
        "",
        "=",
        "[",
        "]",
        "{",
        "\"",
        "nan",
        "-1",
        "1e999",
        "0",
        "\n[body]\n",
        "levels = []",
        "x",
        "{ uniform = [5, 1] }",
        "\"isotropic\"",
        "kind = \"round\"",
    ];
    let mut s: Vec<char> = text.chars().collect();
    for &(at, len, fragment) in edits {
        let at = at % (s.len() + 1);
        let end = (at + len % 12).min(s.len());
        s.splice(at..end, FRAGMENTS[fragment % FRAGMENTS.len()].chars());
    }
    s.into_iter().collect()
}

/// The outcome of a reader on bad input: Ok, or an input error naming `file`.
fn check(result: Result<impl Sized, Failure>, file: &Path, what: &str) {
    match result {
        Ok(_) => {}
        Err(Failure::Input(message)) => {
            let name = file.file_name().unwrap().to_string_lossy();
            assert!(message.contains(&*name), "{what}: the message does not name {name}: {message}");
        }
        Err(Failure::Run(message) | Failure::Interrupted(message)) => {
            panic!("{what}: bad input reported as a run failure: {message}")
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_parse_or_are_refused_naming_the_file(
        edits in proptest::collection::vec((0usize..2000, 0usize..12, 0usize..16), 1..4)
    ) {
        let dir = common::temp_dir("fuzz-scenario");
        let path = dir.join("mutant.toml");
        std::fs::write(&path, mutate(SCENARIO, &edits)).unwrap();
        let loaded = std::panic::catch_unwind(|| despin::load_scenario(path.to_str().unwrap()));
        let loaded = loaded.unwrap_or_else(|_| panic!("parsing panicked on {:?}", mutate(SCENARIO, &edits)));
        // A scenario that parses expands without a panic, run by run.
        if let Ok(l) = &loaded {
            for k in 0..l.scenario.run_count().min(50) {
                prop_assert!(l.scenario.run(k).is_some());
            }
        }
        check(loaded, &path, "parse");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_runs_files_are_read_or_refused_naming_the_file(
        cut in proptest::option::of(0usize..100_000),
        flips in proptest::collection::vec((0usize..100_000, 0u8..8), 0..6),
    ) {
        let (dir, bytes) = campaign();
        let mut damaged = bytes.clone();
        if let Some(cut) = cut {
            damaged.truncate(cut % (bytes.len() + 1));
        }
        for &(at, bit) in &flips {
            if !damaged.is_empty() {
                let at = at % damaged.len();
                damaged[at] ^= 1 << bit;
            }
        }
        let case = dir.join(format!("case-{}", std::process::id()));
        std::fs::create_dir_all(&case).unwrap();
        let runs = case.join("runs.arrow");
        std::fs::write(&runs, &damaged).unwrap();
        let read = std::panic::catch_unwind(|| despin::aggregates::read_campaign(&case));
        let read = read.unwrap_or_else(|_| panic!("reading panicked (cut {cut:?}, flips {flips:?})"));
        if let Ok((rows, info, provenance)) = &read {
            // Still a valid file: its tables are computed without a panic.
            let tables = std::panic::catch_unwind(|| {
                despin::aggregates::write_aggregates(&case, rows, info, provenance, analysis::io::TableFormat::Arrow)
            });
            prop_assert!(tables.is_ok(), "the tables of a readable file panicked");
        }
        check(read, &runs, "read");
    }
}

#[test]
fn damaged_files_given_to_the_command_line_exit_with_status_2() {
    let (dir, bytes) = campaign();
    let trajectory = std::fs::read(dir.join("c/trajectories/run-000001.arrow")).unwrap();
    let cases: Vec<(&str, &[u8], Vec<u8>)> = vec![
        ("runs.arrow", bytes, bytes[..bytes.len() / 3].to_vec()),
        ("runs.arrow", bytes, b"ARROW1 but not really".to_vec()),
        ("runs.arrow", bytes, vec![]),
        ("trajectory.arrow", &trajectory, trajectory[..trajectory.len() - 9].to_vec()),
    ];
    for (k, (name, _, damaged)) in cases.into_iter().enumerate() {
        let case = dir.join(format!("cli-{k}"));
        std::fs::create_dir_all(&case).unwrap();
        std::fs::write(case.join(name), &damaged).unwrap();
        let commands: Vec<Vec<String>> = if name == "runs.arrow" {
            vec![vec!["analyze".into(), format!("cli-{k}")], vec!["plot".into(), format!("cli-{k}")]]
        } else {
            vec![vec!["plot".into(), format!("cli-{k}/{name}")]]
        };
        for args in commands {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let out = despin(&args, dir);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(err.contains(&format!("cli-{k}/{name}")) && !err.contains("panicked"), "{args:?}: {err}");
        }
    }
}

/// A population's scenario and its objects table.
const POPULATION: &str = r#"name = "pop"
horizon_years = 0.02
[sampling]
design = "monte-carlo"
[population]
objects = "objects.csv"
draws_per_object = 2
[orbit]
altitude_km = 800
inclination_deg = 98
[body]
inertia_kg_m2 = [{ relative_normal = 0.1 }, { relative_normal = 0.1 }, { relative_normal = 0.1 }]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = { relative_lognormal = 0.5 }
[initial]
omega_deg_s = { relative_uniform = 0.5 }
direction = "isotropic"
"#;
const OBJECTS: &str = "# objects\nid,name,class,epoch,altitude_km,mass_kg,length_m,diameter_m,inertia_x_kg_m2,inertia_y_kg_m2,inertia_z_kg_m2,tensor_scale_s_m4,omega_deg_s\ns1,Stage,stage,2025-01-01T00:00:00Z,780,1400,6.5,2.4,,,,2.6e5,3\nt1,\"Typical, one\",satellite,,770,,,,2750,2570,4070,6.25e4,2\n";

/// The outcome of loading a population: Ok, or an input error naming the
/// scenario or its table.
fn check_population(result: Result<despin::LoadedScenario, Failure>, what: &str) {
    match result {
        Ok(l) => {
            for k in 0..l.scenario.run_count().min(20) {
                assert!(l.scenario.run(k).is_some(), "{what}: run {k}");
            }
        }
        Err(Failure::Input(m)) => assert!(m.contains("pop.toml") || m.contains("objects."), "{what}: {m}"),
        Err(other) => panic!("{what}: bad input reported as a run failure: {other}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_objects_tables_load_or_are_refused_naming_the_table(
        edits in proptest::collection::vec((0usize..400, 0usize..12, 0usize..16), 1..4),
        arrow in any::<bool>(),
        flips in proptest::collection::vec((0usize..4000, 0u8..8), 1..4),
    ) {
        let dir = common::temp_dir("fuzz-objects");
        let path = dir.join("pop.toml");
        if arrow {
            // A valid Arrow table, bit-flipped.
            let mut damaged = arrow_table_bytes();
            for &(at, bit) in &flips {
                let at = at % damaged.len();
                damaged[at] ^= 1 << bit;
            }
            std::fs::write(dir.join("objects.arrow"), &damaged).unwrap();
            std::fs::write(&path, POPULATION.replace("objects.csv", "objects.arrow")).unwrap();
        } else {
            std::fs::write(dir.join("objects.csv"), mutate(OBJECTS, &edits)).unwrap();
            std::fs::write(&path, POPULATION).unwrap();
        }
        let loaded = std::panic::catch_unwind(|| despin::load_scenario(path.to_str().unwrap()));
        let loaded = loaded.unwrap_or_else(|_| panic!("loading panicked (arrow {arrow}, edits {edits:?}, flips {flips:?})"));
        check_population(loaded, "objects");
    }
}

/// OBJECTS's rows as an Arrow IPC file.
fn arrow_table_bytes() -> Vec<u8> {
    use arrow::array::{ArrayRef, Float64Array, RecordBatch, StringArray};
    use std::sync::Arc;
    let text = |v: [&str; 2]| Arc::new(StringArray::from(v.to_vec())) as ArrayRef;
    let num = |v: [Option<f64>; 2]| Arc::new(Float64Array::from(v.to_vec())) as ArrayRef;
    let batch = RecordBatch::try_from_iter([
        ("id", text(["s1", "t1"])),
        ("name", text(["Stage", "Typical, one"])),
        ("altitude_km", num([Some(780.0), Some(770.0)])),
        ("mass_kg", num([Some(1400.0), None])),
        ("length_m", num([Some(6.5), None])),
        ("diameter_m", num([Some(2.4), None])),
        ("inertia_x_kg_m2", num([None, Some(2750.0)])),
        ("inertia_y_kg_m2", num([None, Some(2570.0)])),
        ("inertia_z_kg_m2", num([None, Some(4070.0)])),
        ("tensor_scale_s_m4", num([Some(2.6e5), Some(6.25e4)])),
        ("omega_deg_s", num([Some(3.0), Some(2.0)])),
    ])
    .unwrap();
    let mut bytes = Vec::new();
    let mut w = arrow::ipc::writer::FileWriter::try_new(&mut bytes, &batch.schema()).unwrap();
    w.write(&batch).unwrap();
    w.finish().unwrap();
    drop(w);
    bytes
}

/// A bit-flipped objects table on which the Arrow reader itself panics
/// (found by the property test above): refused as not an Arrow IPC file,
/// naming the table, and the command line says so without an "internal
/// error" line (the panic is the reader's, on bad input, not despin's).
#[test]
fn an_objects_table_the_arrow_reader_falls_over_on_is_refused_by_name() {
    let dir = common::temp_dir("fuzz-objects-panic");
    let mut damaged = arrow_table_bytes();
    for (at, bit) in [(3395usize, 7u8), (633, 2), (454, 4)] {
        let at = at % damaged.len();
        damaged[at] ^= 1 << bit;
    }
    std::fs::write(dir.join("objects.arrow"), &damaged).unwrap();
    std::fs::write(dir.join("pop.toml"), POPULATION.replace("objects.csv", "objects.arrow")).unwrap();
    let loaded = std::panic::catch_unwind(|| despin::load_scenario(dir.join("pop.toml").to_str().unwrap()));
    check_population(loaded.expect("no panic escapes the loader"), "objects");
    // As a user runs it: without RUST_BACKTRACE (which asks for Rust's own
    // panic report instead of despin's one line).
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_despin"))
        .args(["run", "pop.toml", "-o", "out"])
        .current_dir(&dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("objects.arrow: not an Arrow IPC file: malformed contents"), "{err}");
    assert!(!err.contains("internal error") && !err.contains("panicked"), "{err}");
}
