//! The `despin` binary end to end: what a user types, what lands on disk.

use std::fs::File;
mod common;

use arrow::array::{Array, Float64Array};
use arrow::ipc::reader::FileReader;
use common::{despin, temp_dir};

const SHORT: &str = concat!(
    r#"name = "short"
description = "two days of the typical satellite"
seed = 11
horizon_years = 0.005476
sample_interval_days = 0.25
"#,
    include_str!("fixtures/typical_satellite.toml"),
    r#"[initial]
omega_deg_s = 2.0
direction = "dodecahedron"
[integrator]
averaging = "off"
"#
);

#[test]
fn scenarios_lists_the_embedded_scenarios() {
    let out = despin(&["scenarios"], &std::env::temp_dir());
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("typical-sso") && text.contains("40 years"), "{text}");
    // One line per scenario, every description in one column (past the
    // longest name and two spaces), whatever the name's length.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), sampling::embedded::EMBEDDED.len(), "{text}");
    let longest = sampling::embedded::EMBEDDED.iter().map(|(n, _)| n.len()).max().unwrap();
    for (line, (name, _)) in lines.iter().zip(sampling::embedded::EMBEDDED) {
        assert!(line.starts_with(name), "{line}");
        assert_eq!(line[name.len()..longest + 2].trim(), "", "{line}");
        assert_ne!(line.as_bytes()[longest + 2], b' ', "{line}");
    }
}

#[test]
fn simulate_writes_a_trajectory_with_the_contract_columns_and_metadata() {
    let dir = temp_dir("simulate");
    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    let out = despin(
        &["simulate", "short.toml", "--run", "7", "-o", "traj.arrow", "--orbits", "orbits.arrow"],
        &dir,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reader = FileReader::try_new(File::open(dir.join("traj.arrow")).unwrap(), None).unwrap();
    let schema = reader.schema();
    let meta = schema.metadata();
    assert_eq!(meta["despin.seed"], "11");
    assert_eq!(meta["despin.scenario"], SHORT);
    assert_eq!(meta["despin.run_id"], "7");
    assert_eq!(meta["despin.version"], env!("CARGO_PKG_VERSION"));
    for name in ["t_days", "omega_ratio", "rho_deg", "sigma_deg", "theta_deg", "delta_deg", "delta_m_deg"] {
        assert!(schema.field_with_name(name).is_ok(), "column {name}");
    }
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 9, "t = 0, 0.25, ..., 2.0 days");
    let col = |name: &str| {
        batches[0].column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone()
    };
    assert_eq!(col("t_days").value(8), 2.0);
    assert!((col("omega_ratio").value(0) - 33.4).abs() < 0.05);
    let (rho, sigma) = engine::initial::dodecahedron_directions()[7];
    assert!((col("rho_deg").value(0) - rho).abs() < 1e-9 && (col("sigma_deg").value(0) - sigma).abs() < 1e-9);
    // Braking in two days is slow but visible.
    assert!(col("omega_ratio").value(8) < col("omega_ratio").value(0));
    assert_eq!(col("delta_m_deg").null_count(), 0);
    let orbits = FileReader::try_new(File::open(dir.join("orbits.arrow")).unwrap(), None).unwrap();
    let n: usize = orbits.map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(n, 29, "two days are 28.7 draconic orbits");
    // A name with a dot but no table extension keeps its whole name: two
    // such names never write one file.
    for name in ["run_0.5", "run_0.25"] {
        let orbits = format!("{name}-orbits");
        let out = despin(
            &["simulate", "short.toml", "-o", name, "--orbits", &orbits, "--plots", "--torques"],
            &dir,
        );
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(said.contains(&format!("wrote {name}.arrow")), "{said}");
    }
    for file in [
        "run_0.5.arrow",
        "run_0.25.arrow",
        "run_0.5-orbits.arrow",
        "run_0.25-orbits.arrow",
        // The figures likewise: each name's own.
        "run_0.5.png",
        "run_0.25.png",
        "run_0.5-torques.svg",
        "run_0.25-torques.svg",
    ] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    assert!(!dir.join("run_0.arrow").exists() && !dir.join("run_0.png").exists());
    // The per-orbit file is said, as the trajectory is.
    let out = despin(&["simulate", "short.toml", "-o", "t2", "--orbits", "o2", "--format", "both"], &dir);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("wrote o2.arrow and o2.parquet (29 orbits)"), "{said}");
    // Names that would lose a file are refused before the run, exit 2:
    // the per-orbit statistics named as the trajectory (one would
    // overwrite the other), and a directory where a file belongs.
    std::fs::create_dir_all(dir.join("adir")).unwrap();
    for (args, expected) in [
        (
            &["-o", "same.arrow", "--orbits", "same.arrow"][..],
            "--orbits same.arrow: the trajectory's file too (same.arrow)",
        ),
        (&["-o", "same", "--orbits", "./same"][..], "the trajectory's file too"),
        (
            &["-o", "same", "--orbits", "same.parquet", "--format", "both"][..],
            "the trajectory's file too (same.arrow)",
        ),
        (&["-o", "."][..], "-o .: is a directory; -o names a file (e.g. ./trajectory.arrow)"),
        (&["-o", "adir"][..], "-o adir: is a directory"),
        (&["-o", "t3", "--orbits", "adir/"][..], "--orbits adir/: is a directory"),
    ] {
        let out = despin(&[&["simulate", "short.toml"][..], args].concat(), &dir);
        let said = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {said}");
        assert!(said.contains(expected) && !said.contains("simulating"), "{args:?}: {said}");
    }
    assert!(!dir.join("same.arrow").exists() && !dir.join("t3.arrow").exists());
    // The final omega/omega_0 said is the run's at its horizon (2.0001
    // days), not the last sample's: the same whatever the sample interval.
    let final_said = |interval: &str| {
        let text =
            SHORT.replace("sample_interval_days = 0.25", &format!("sample_interval_days = {interval}"));
        std::fs::write(dir.join("interval.toml"), text).unwrap();
        let out = despin(&["simulate", "interval.toml", "-o", "interval.arrow"], &dir);
        let said = String::from_utf8_lossy(&out.stderr).into_owned();
        let at = said.find("final omega/omega_0 ").unwrap_or_else(|| panic!("{said}")) + 20;
        assert!(said[at..].contains(" (at 2.000 days)"), "{said}");
        said[at..].split(' ').next().unwrap().parse::<f64>().unwrap()
    };
    let (fine, coarse) = (final_said("0.25"), final_said("1.5"));
    let reader = FileReader::try_new(File::open(dir.join("interval.arrow")).unwrap(), None).unwrap();
    let batch = reader.map(|b| b.unwrap()).next().unwrap();
    let omega = batch.column_by_name("omega_ratio").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    assert_eq!(omega.len(), 2, "t = 0 and 1.5 days");
    assert_eq!(fine, coarse);
    assert!(
        omega.value(1) - coarse > 0.005,
        "braked on after the last sample: {} then {coarse}",
        omega.value(1)
    );
    // And plot takes the name simulate was given.
    let out = despin(&["plot", "run_0.5", "--orbits", "run_0.5-orbits", "-o", "figs"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("figs/run_0.5.png").is_file() && dir.join("figs/run_0.5.svg").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_with_file_line_and_key_and_writes_nothing() {
    let dir = temp_dir("bad");
    let broken = SHORT.replace("[2750, 2570, 4070]", "[1000, 1000, 2500]");
    std::fs::write(dir.join("broken.toml"), broken).unwrap();
    let out = despin(&["simulate", "broken.toml", "-o", "traj.arrow"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("broken.toml:10: body.inertia_kg_m2:") && err.contains("triangle"), "{err}");

    let out = despin(&["simulate", "missing.toml"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml: no such file"));

    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    let out = despin(&["simulate", "short.toml", "--run", "20"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("runs 0..19"));

    let out = despin(&["simulate", "short.toml", "-o", "no/such/dir/t.arrow"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));

    let out = despin(&["simulate", "short.toml", "--bogus"], &dir);
    assert_eq!(out.status.code(), Some(2), "clap usage errors are 2 as well");

    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 2, "only the two scenario files: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scenarios_show_prints_an_embedded_scenario_that_parses_back() {
    let dir = temp_dir("show");
    let out = despin(&["scenarios", "--show", "quick"], &dir);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text, sampling::embedded::embedded("quick").unwrap());
    // The name alone says the same (`despin scenarios quick`), and an
    // objects table too.
    let out = despin(&["scenarios", "quick"], &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8(out.stdout).unwrap(), text);
    let out = despin(&["scenarios", "leo-objects.csv"], &dir);
    assert!(
        out.status.success() && out.stdout.starts_with(b"# The objects"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Two names at once are refused.
    let out = despin(&["scenarios", "quick", "--show", "paper-sso"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
    // Copied to a file, it is the same scenario.
    std::fs::write(dir.join("mine.toml"), &text).unwrap();
    let a = despin::load_scenario(dir.join("mine.toml").to_str().unwrap()).unwrap();
    let b = despin::load_scenario("quick").unwrap();
    assert_eq!(a.scenario.runs(), b.scenario.runs());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn small_mistakes_get_messages_that_say_what_to_do() {
    let dir = temp_dir("messages");
    let message = |args: &[&str]| {
        let out = despin(args, &dir);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    // A misspelt embedded name: the nearest is suggested.
    let err = message(&["scenarios", "--show", "paper-ssso"]);
    assert!(err.contains("did you mean `paper-sso`?"), "{err}");
    let err = message(&["run", "quik", "-o", "x"]);
    assert!(err.contains("quik: no such file") && err.contains("did you mean `quick`?"), "{err}");
    // A binary file is not a scenario.
    std::fs::write(dir.join("image.toml"), [0x89, b'P', b'N', b'G', 0, 0xff]).unwrap();
    let err = message(&["run", "image.toml", "-o", "x"]);
    assert!(err.contains("image.toml: not a TOML scenario"), "{err}");
    std::fs::write(dir.join("nul.toml"), "name = \"a\"\0\n").unwrap();
    let err = message(&["run", "nul.toml", "-o", "x"]);
    assert!(err.contains("nul.toml: not a TOML scenario (the file is binary)"), "{err}");
    // A broken table header is named.
    std::fs::write(dir.join("header.toml"), SHORT.replace("[body]", "[body")).unwrap();
    let err = message(&["run", "header.toml", "-o", "x"]);
    assert!(err.contains("header.toml:") && err.contains("(in the table header `[body`)"), "{err}");
    // runs.arrow given to plot: the campaign directory is meant.
    std::fs::create_dir_all(dir.join("c")).unwrap();
    std::fs::write(dir.join("c/runs.arrow"), "x").unwrap();
    let err = message(&["plot", "c/runs.arrow"]);
    assert!(err.contains("`despin plot c` draws the campaign"), "{err}");
    // A file where a directory is asked for, or above it, is named so.
    std::fs::write(dir.join("afile"), "mine").unwrap();
    std::fs::write(dir.join("short.toml"), SHORT).unwrap();
    assert!(despin(&["simulate", "short.toml", "-o", "t.arrow"], &dir).status.success());
    for args in [
        &["run", "quick", "-o", "afile"][..],
        &["run", "quick", "-o", "afile/sub"],
        &["slurm", "quick", "-o", "afile", "--tasks", "2"],
        &["plot", "t.arrow", "-o", "afile"],
    ] {
        let err = message(args);
        assert!(err.contains("afile: is a file, not a directory (-o names a directory)"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(dir.join("afile")).unwrap(), "mine");
    // A campaign directory that is not there, or is a file.
    assert!(message(&["status", "nowhere"]).contains("despin: nowhere: no such directory"));
    assert!(message(&["extend", "nowhere", "--runs", "5"]).contains("despin: nowhere: no such directory"));
    assert!(message(&["status", "afile"]).contains("despin: afile: is a file, not a campaign directory"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn field_prints_the_igrf_as_ppigrf_gives_it_and_refuses_bad_points() {
    let dir = temp_dir("field");
    // ppigrf 2.1.0 at 2013-06-01, 765 km, latitude 28.14, longitude -60:
    // north 17604.81064704, east -4374.16030762, down 23737.70054853 nT.
    let args =
        ["field", "--epoch", "2013-06-01T00:00:00Z", "--lat", "28.14", "--lon", "-60", "--alt-km", "765"];
    let out = despin(&[&args[..], &["--json"]].concat(), &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json = String::from_utf8_lossy(&out.stdout).to_string();
    let number = |key: &str| -> f64 {
        let at = json.find(&format!("\"{key}\": ")).unwrap_or_else(|| panic!("no {key} in {json}"));
        let rest = &json[at + key.len() + 4..];
        rest[..rest.find([',', '}']).unwrap()].trim().parse().unwrap()
    };
    for (key, expected) in
        [("north_nt", 17604.81064704), ("east_nt", -4374.16030762), ("down_nt", 23737.70054853)]
    {
        assert!((number(key) - expected).abs() < 1e-6, "{key}: {}", number(key));
    }
    let total = (17604.81064704f64.powi(2) + 4374.16030762f64.powi(2) + 23737.70054853f64.powi(2)).sqrt();
    assert!((number("total_nt") - total).abs() < 1e-6);
    assert!(json.contains("\"gradient_nt_per_km\": [["), "{json}");
    // The table says the same.
    let out = despin(&args, &dir);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("IGRF-14 degree 13") && text.contains("17604.8 nT"), "{text}");
    // The dipole: on the equator at the surface, B points north at C/a^3.
    let out = despin(
        &[
            "field",
            "--model",
            "dipole",
            "--epoch",
            "2013-06-01",
            "--lat",
            "0",
            "--lon",
            "10",
            "--alt-km",
            "0",
        ],
        &dir,
    );
    let c = engine::constants::DIPOLE_CONSTANT / 6371.2e3f64.powi(3) * 1e9;
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains(&format!("north  {c:>12.1} nT")), "{text}");
    // Its gradient: dB_north/d(down) = 3 B / r, the other terms zero there.
    assert!(text.contains(&format!("{:>10.4}\n", 3.0 * c / 6371.2)), "{text}");
    // After 2030, where IGRF-14 ends, the 2030 model, held as a run holds
    // it, and said so; at 2030 itself, the model without a word.
    let at = |epoch: &str| {
        let mut a: Vec<&str> = args.to_vec();
        a[2] = epoch;
        let out = despin(&a, &dir);
        assert!(out.status.success(), "{epoch}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let (end, later) = (at("2030-01-01"), at("2044-07-01"));
    assert!(!end.contains("its 2030 model") && later.contains("its 2030 model"), "{later}");
    let components = |t: &str| t.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(components(&end), components(&later));
    for (flag, value, message) in [
        ("--lat", "95", "--lat 95: a latitude is between -90 and 90 degrees"),
        ("--epoch", "1899-01-01", "IGRF-14 covers 1900-01-01 to 2030-01-01"),
        ("--epoch", "June", "`June`: an epoch is a UTC date and time"),
        ("--degree", "14", "degree 14: IGRF-14 has degrees 1 to 13"),
        // Beyond the Hill sphere (the field was NaN at 1e300 km).
        ("--alt-km", "1e300", "--alt-km 1e300: not an altitude the model holds at"),
        (
            "--alt-km",
            "2e6",
            "--alt-km 2000000.0: not an altitude the model holds at (above -3185.6 km and at most 1500000 km",
        ),
    ] {
        let mut a: Vec<&str> = args.to_vec();
        match a.iter().position(|x| *x == flag) {
            Some(i) => a[i + 1] = value,
            None => a.extend([flag, value]),
        }
        let out = despin(&a, &dir);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{flag} {value}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
