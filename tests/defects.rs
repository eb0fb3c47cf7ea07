//! Regression tests of the defects a review found on valid input (issue
//! 24), each named after what it pins: runs of different model kinds in one
//! campaign, closed pipes, and the other things a user met.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{TYPICAL, despin, temp_dir};

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// Three cells that cannot share lanes: two IGRF epochs, and a switched-off
/// torque; 20 runs each, a few days.
const MIXED_KINDS: &str = r#"name = "mixed"
seed = 3
horizon_years = 0.01
[orbit]
altitude_km = 770
inclination_deg = 98.3
epoch = "2013-06-01"
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 62.5e3
[body.residual_moment]
magnitude_a_m2 = 10
direction = "x"
[initial]
omega_deg_s = 2.0
direction = "dodecahedron"
[model]
field = "igrf"
igrf_degree = 2
[[cells]]
label = "2013"
[[cells]]
label = "2020"
orbit.epoch = "2020-01-01"
[[cells]]
label = "no-gg"
model.gravity_gradient = false
"#;

#[test]
fn runs_of_different_model_kinds_never_share_a_batch_and_print_no_panic() {
    let dir = temp_dir("mixed-kinds");
    std::fs::write(dir.join("mixed.toml"), MIXED_KINDS).unwrap();
    let lanes = despin(&["run", "mixed.toml", "-o", "lanes", "--threads", "2"], &dir);
    ok(&lanes);
    let err = String::from_utf8_lossy(&lanes.stderr);
    assert!(!err.contains("panicked") && !err.contains("internal error"), "{err}");
    // The scalar path, one run at a time, is the reference.
    ok(&despin(&["run", "mixed.toml", "-o", "scalar", "--lanes", "1", "--threads", "1"], &dir));
    let bytes = |d: &str| std::fs::read(dir.join(d).join("runs.arrow")).unwrap();
    assert_eq!(bytes("lanes"), bytes("scalar"), "lanes and the scalar path differ");
    let (rows, _) = analysis::runs::read_runs(&dir.join("lanes/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 60);
    assert!(rows.iter().all(|r| r.error.is_none()), "{:?}", rows.iter().find(|r| r.error.is_some()));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `despin args` in `dir` with its stdout and stderr pipes closed at
/// once (a pager quit, `| head`): its exit status and nothing else.
fn with_closed_pipes(args: &[&str], dir: &Path) -> std::process::ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_despin"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("despin runs");
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().expect("despin ends")
}

#[test]
fn a_closed_pipe_never_stops_a_campaign_or_a_printing_command() {
    let dir = temp_dir("closed-pipe");
    let text = format!(
        "name = \"pipe\"\nseed = 1\nhorizon_years = 0.02\n{TYPICAL}[initial]\nomega_deg_s = 2.0\n\
         direction = \"dodecahedron\"\n"
    );
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let status = with_closed_pipes(&["run", "s.toml", "-o", "out", "--chunk", "4"], &dir);
    assert!(status.success(), "{status:?}");
    let (rows, _) = analysis::runs::read_runs(&dir.join("out/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 20, "every run to its end");
    assert!(dir.join("out/regimes.arrow").exists());
    for args in
        [&["scenarios"][..], &["scenarios", "--show", "paper-sso"], &["status", "out"], &["analyze", "out"]]
    {
        let status = with_closed_pipes(args, &dir);
        assert!(status.success(), "{args:?}: {status:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// 20 runs of a few days.
fn small(seed: u64) -> String {
    format!(
        "name = \"small\"\nseed = {seed}\nhorizon_years = 0.02\n{TYPICAL}[initial]\nomega_deg_s = 2.0\n\
         direction = \"dodecahedron\"\n"
    )
}

fn refused(out: &std::process::Output) -> String {
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_campaign_keeps_the_formats_it_was_asked_for_until_told_otherwise() {
    let dir = temp_dir("formats");
    std::fs::write(dir.join("s.toml"), small(1)).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "c", "--format", "both", "--chunk", "4"], &dir));
    let parquet = ["runs.parquet", "regimes.parquet", "regimes_over_time.parquet", "deceleration.parquet"];
    let all_there = |d: &Path| parquet.iter().all(|f| d.join(f).is_file());
    assert!(all_there(&dir.join("c")));
    // Neither analyze nor a resume without --format drops them.
    ok(&despin(&["analyze", "c"], &dir));
    assert!(all_there(&dir.join("c")), "analyze removed the Parquet twins");
    ok(&despin(&["run", "s.toml", "-o", "c", "--resume", "--chunk", "4"], &dir));
    assert!(all_there(&dir.join("c")), "a resume removed the Parquet twins");
    let manifest = std::fs::read_to_string(dir.join("c/manifest.toml")).unwrap();
    assert!(manifest.contains("format = \"both\""), "{manifest}");
    // An explicit --format changes them, and says what went.
    let out = despin(&["analyze", "c", "--format", "arrow"], &dir);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("removed runs.parquet, regimes.parquet"), "{err}");
    assert!(parquet.iter().all(|f| !dir.join("c").join(f).exists()));
    assert!(dir.join("c/regimes.arrow").is_file() && dir.join("c/runs.arrow").is_file());
    assert!(std::fs::read_to_string(dir.join("c/manifest.toml")).unwrap().contains("format = \"arrow\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_directory_that_is_not_a_campaign_or_has_lost_its_manifest_is_never_written_over() {
    let dir = temp_dir("not-a-campaign");
    std::fs::write(dir.join("s.toml"), small(1)).unwrap();
    // A user's directory with files of its own.
    std::fs::create_dir_all(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/notes.txt"), "mine").unwrap();
    let err = refused(&despin(&["run", "s.toml", "-o", "mine"], &dir));
    assert!(err.contains("mine: not empty and not a campaign (it holds notes.txt)"), "{err}");
    assert_eq!(std::fs::read_dir(dir.join("mine")).unwrap().count(), 1, "nothing written beside it");
    // An empty directory takes a campaign.
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "empty", "--chunk", "4"], &dir));
    // A campaign whose manifest is damaged is refused, never restarted.
    std::fs::copy(dir.join("s.toml"), dir.join("t.toml")).unwrap();
    std::fs::write(dir.join("empty/manifest.toml"), "garbage = [").unwrap();
    let before = std::fs::read(dir.join("empty/runs.arrow")).unwrap();
    for args in [&["run", "s.toml", "-o", "empty"][..], &["run", "s.toml", "-o", "empty", "--resume"]] {
        let err = refused(&despin(args, &dir));
        assert!(err.contains("empty/manifest.toml: not a despin manifest (not TOML at line 1: "), "{err}");
    }
    // Which key is wrong, where the TOML is whole.
    let manifest =
        "scenario_hash = \"5fecd684d8a02b90\"\nseed = 1\nruns = \"many\"\nshard = \"1/1\"\nchunk = 4\n";
    std::fs::write(dir.join("empty/manifest.toml"), manifest).unwrap();
    let err = refused(&despin(&["status", "empty"], &dir));
    assert!(err.contains("not a despin manifest (runs = \"many\" is not what a manifest holds)"), "{err}");
    std::fs::write(dir.join("empty/manifest.toml"), manifest.replace("runs = \"many\"\n", "")).unwrap();
    let err = refused(&despin(&["analyze", "empty"], &dir));
    assert!(err.contains("not a despin manifest (it has no runs)"), "{err}");
    std::fs::remove_file(dir.join("empty/manifest.toml")).unwrap();
    let err = refused(&despin(&["run", "s.toml", "-o", "empty", "--resume"], &dir));
    assert!(err.contains("holds a campaign's chunks/ but no manifest.toml"), "{err}");
    assert_eq!(std::fs::read(dir.join("empty/runs.arrow")).unwrap(), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_chunk_of_another_campaign_is_refused_by_name_not_adopted() {
    let dir = temp_dir("foreign-chunk");
    std::fs::write(dir.join("a.toml"), small(1)).unwrap();
    std::fs::write(dir.join("b.toml"), small(2)).unwrap();
    ok(&despin(&["run", "a.toml", "-o", "a", "--chunk", "4"], &dir));
    ok(&despin(&["run", "b.toml", "-o", "b", "--chunk", "4"], &dir));
    // b's first chunk replaced by a's (the same run ids, another campaign).
    std::fs::copy(dir.join("a/chunks/chunk-000000.arrow"), dir.join("b/chunks/chunk-000000.arrow")).unwrap();
    let err = refused(&despin(&["run", "b.toml", "-o", "b", "--resume", "--chunk", "4"], &dir));
    assert!(err.contains("b/chunks/chunk-000000.arrow: belongs to another campaign"), "{err}");
    let status = despin(&["status", "b"], &dir);
    assert_eq!(status.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merge_names_a_bad_scenario_by_its_whole_path() {
    let dir = temp_dir("merge-path");
    std::fs::write(dir.join("s.toml"), small(1)).unwrap();
    for k in ["1/2", "2/2"] {
        ok(&despin(&["run", "s.toml", "-o", &format!("s{}", &k[..1]), "--shard", k], &dir));
    }
    let text = std::fs::read_to_string(dir.join("s1/scenario.toml")).unwrap();
    std::fs::write(dir.join("s1/scenario.toml"), text.replace("horizon_years = 0.02", "horizon_years = -1"))
        .unwrap();
    // Merge reads the runs, not the scenario: a scenario.toml changed since
    // its shard ran is refused by its whole path, and nothing is written.
    let err = refused(&despin(&["merge", "-o", "m", "s1", "s2"], &dir));
    assert!(err.contains("s1/scenario.toml: not the scenario its shard ran"), "{err}");
    assert!(!dir.join("m/runs.arrow").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_aggregate_group_name_is_reserved_for_it() {
    let dir = temp_dir("group-all");
    for (name, text) in [
        ("name.toml", small(1).replace("name = \"small\"", "name = \"all\"")),
        ("cell.toml", format!("{}\n[[cells]]\nlabel = \"a\"\n[[cells]]\nlabel = \"all\"\n", small(1))),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
        let err = refused(&despin(&["run", name, "-o", "out"], &dir));
        assert!(err.contains("`all` names the aggregate of every group"), "{err}");
        assert!(!dir.join("out").exists());
    }
    // Nor may a group's label be empty or break a table's row (the printed
    // tables had a blank or a broken row for it); a cell's at its line.
    for (name, text, expected) in [
        (
            "empty.toml",
            small(1).replace("name = \"small\"", "name = \" \""),
            "empty.toml:1: name: must not be empty",
        ),
        (
            "lines.toml",
            small(1).replace("name = \"small\"", "name = \"a\\nb\""),
            "lines.toml:1: name: must not hold tabs or line breaks",
        ),
        (
            "cell2.toml",
            format!("{}\n[[cells]]\nlabel = \"a\"\n[[cells]]\nlabel = \"b\\tc\"\n", small(1)),
            ": label: cells[1]: must not hold tabs or line breaks",
        ),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
        let err = refused(&despin(&["run", name, "-o", "out"], &dir));
        assert!(err.contains(expected), "{err}");
        assert!(!dir.join("out").exists());
    }
    assert_eq!(sampling::AGGREGATE_GROUP, analysis::tables::ALL);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn threads_0_is_refused_and_a_damaged_runs_arrow_says_how_to_rebuild_it() {
    let dir = temp_dir("messages");
    std::fs::write(dir.join("s.toml"), small(1)).unwrap();
    let out = despin(&["run", "s.toml", "-o", "c", "--threads", "0"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("must be at least 1 (leave --threads out for all cores)"), "{err}");
    assert!(!dir.join("c").exists());
    ok(&despin(&["run", "s.toml", "-o", "c"], &dir));
    let full = std::fs::read(dir.join("c/runs.arrow")).unwrap();
    std::fs::write(dir.join("c/runs.arrow"), &full[..full.len() / 2]).unwrap();
    let err = refused(&despin(&["analyze", "c"], &dir));
    assert!(err.contains("`despin run c/scenario.toml -o c --resume` writes it again from chunks/"), "{err}");
    // `despin status` says so too (it said "stopped", as of a campaign
    // never finished).
    let out = despin(&["status", "c"], &dir);
    ok(&out);
    let status = String::from_utf8_lossy(&out.stdout);
    assert!(status.contains("its runs.arrow cannot be read (damaged); `despin run c/scenario.toml -o c --resume` writes it again from chunks/"), "{status}");
    // And it does.
    ok(&despin(&["run", "c/scenario.toml", "-o", "c", "--resume"], &dir));
    assert_eq!(std::fs::read(dir.join("c/runs.arrow")).unwrap(), full);
}

/// An embedded scenario's name still means it when a directory of that
/// name is in the way (a campaign written under its own name, then run
/// again from the same place); a directory that names no embedded scenario
/// is refused as one.
#[test]
fn a_directory_named_like_an_embedded_scenario_does_not_hide_it() {
    let dir = temp_dir("dir-named-like-a-scenario");
    std::fs::create_dir_all(dir.join("quick")).unwrap();
    ok(&despin(&["run", "quick", "-o", "quick-last", "--shard", "96/96"], &dir));
    // The campaign kept the embedded scenario's text.
    let shown = despin(&["scenarios", "--show", "quick"], &dir);
    ok(&shown);
    let kept = std::fs::read(dir.join("quick-last/scenario.toml")).unwrap();
    assert_eq!(kept, shown.stdout, "the campaign's scenario.toml is the embedded quick");
    std::fs::create_dir_all(dir.join("nonesuch")).unwrap();
    let out = despin(&["run", "nonesuch", "-o", "x"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nonesuch: a directory, not a scenario file"), "{err}");
    assert!(!dir.join("x").exists(), "nothing written for a refused scenario");
    // A path names a file only: no list of embedded names after it.
    for path in ["nonesuch/", "scenarios/quik.toml", "quik.toml"] {
        let out = despin(&["run", path, "-o", "x"], &dir);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("{path}: ")) && !err.contains("embedded"), "{err}");
    }
    let out = despin(&["run", "quik", "-o", "x"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("quik: no such file, and no embedded scenario of that name (did you mean `quick`?)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
